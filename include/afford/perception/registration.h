// afford/perception/registration.h — S1: several clouds with known poses
// merged into one scene (RTAB-Map, which the thesis used, is not available;
// SPEC §10), with optional ICP refinement (PCL) and voxel de-duplication.
//
// Pose list file (JSON), poses are sensor-to-world (X_WS):
//   {"schema": "afford.poses/1", "clouds": [
//      {"file": "a.pcd", "pose": [tx,ty,tz,qw,qx,qy,qz]},
//      {"file": "b.pcd", "pose": [16 numbers, row-major 4x4]},
//      {"file": "c.pcd"}]}            // no pose: the file's VIEWPOINT
// Relative file names are resolved against the list file's folder.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/perception/cloud.h"

namespace afford::perception {

struct PosedFile {
  std::string file;
  std::optional<RigidPose> pose;
};
Result<std::vector<PosedFile>> LoadPoseList(const std::string& path);

struct RegistrationOptions {
  bool icp = false;                  // refine each cloud against the merged scene
  double icp_max_distance = 0.05;    // m, correspondence distance
  int icp_iterations = 30;
  double dedup_leaf = 0.005;         // m; voxel de-duplication of the merge (0: off)
  Status Validate() const;
};

// Merges clouds (already in W) into one unorganized cloud (colours and labels
// kept when every cloud has them). The first cloud is
// the reference for ICP. A single cloud is returned unchanged (organized).
// `refined` (optional) receives the ICP-corrected poses.
Result<Cloud> Register(std::vector<Cloud> clouds, const RegistrationOptions& options,
                       std::vector<RigidPose>* refined = nullptr);

}  // namespace afford::perception
