// afford/perception/cloud.h — point clouds as the perception stage sees them,
// and loading them from PCD / PLY files through PCL.
//
// A Cloud keeps every input point in input order (an organized cloud keeps its
// width × height image grid), so that per-point results (labels files,
// evaluation) can be reported against the file. Non-finite points (NaN or
// ±Inf in any coordinate) are stored as NaN and counted in `dropped`; every
// algorithm skips them. So are points farther than kMaxCoordinate from the
// world origin in any coordinate (after the sensor pose): no scene is a
// thousand kilometres wide, and such values (up to 3e38 in corrupt files)
// overflow the squared distances of kd-trees and voxel grids inside PCL. Coordinates are metres in the world frame W: the file's
// sensor pose (PCD VIEWPOINT, PLY obj_info viewpoint) or an explicit pose is
// applied on load (p_W = X_WS · p_S).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "afford/core/result.h"

namespace afford::perception {

// Rigid transform X_AB (p_A = R·p_B + t). Stored as a 3×3 matrix and a
// vector, which have no SIMD alignment requirement, so the struct has the same
// layout in every translation unit whatever its -march flags (PCL is built
// without them; see docs/PERCEPTION.md "Eigen alignment").
struct RigidPose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return R * p + t; }
  RigidPose operator*(const RigidPose& o) const { return {R * o.R, R * o.t + t}; }
  RigidPose inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
  bool IsIdentity() const { return R.isIdentity(0) && t.isZero(0); }
  static RigidPose FromIsometry(const Eigen::Isometry3d& X) { return {X.rotation(), X.translation()}; }
  Eigen::Isometry3d ToIsometry() const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = R;
    X.translation() = t;
    return X;
  }
};

// |x|, |y|, |z| above this (metres, in W) make a point invalid on load.
inline constexpr float kMaxCoordinate = 1e6f;

struct Cloud {
  std::string source;                  // file name (for messages), may be empty
  int width = 0;                       // points per row (organized) or N (unorganized)
  int height = 1;                      // rows; > 1 means organized (image grid)
  std::vector<Eigen::Vector3f> points; // (width·height) p_W in metres; NaN where invalid
  std::vector<std::uint32_t> rgb;      // (N) 0x00RRGGBB, or empty when the file has no colour
  std::vector<std::int32_t> labels;    // (N) the file's `label` field, or empty
  RigidPose X_WS;                      // sensor-to-world transform
  std::size_t dropped = 0;             // non-finite or beyond-kMaxCoordinate input points (stored as NaN)

  std::size_t size() const { return points.size(); }
  bool organized() const { return height > 1; }
  bool has_rgb() const { return !rgb.empty(); }
  bool has_labels() const { return !labels.empty(); }
  std::size_t finite() const { return points.size() - dropped; }
  bool valid(std::size_t i) const { return std::isfinite(points[i].x()); }
  // Sensor origin in W.
  Eigen::Vector3f sensor_origin() const { return X_WS.t.cast<float>(); }
};

struct LoadOptions {
  // Sensor-to-world transform to use instead of the file's viewpoint
  // (`--pose`). The file's viewpoint is ignored when this is set.
  std::optional<RigidPose> pose;
  Status Validate() const;
};

// Loads a PCD (ascii, binary, binary_compressed) or PLY file (ascii or binary)
// by its extension (.pcd / .ply, case-insensitive). Fields used: x y z
// (required, float or double), rgb or rgba (optional, packed 4 bytes), label
// (optional, any integer type). Errors are one line naming the file:
//   "scan.pcd: cannot open (No such file or directory)"
//   "scan.pcd: not a PCD file (bad or truncated header)"
//   "scan.pcd: truncated data (expected 307200 points)"
//   "scan.pcd: no x/y/z fields"          "scan.pcd: empty cloud (0 points)"
//   "scan.pcd: no finite points ..."     "scan.xyz: unknown extension (expected .pcd or .ply)"
// Headers are checked strictly before PCL reads the file (sizes, counts and
// claimed points against the file's size; no list properties on PLY vertices):
//   "scan.pcd: PCD header: SIZE: expected 1, 2, 4 or 8 per field, got '-4'"
//   "scan.ply: PLY header: element vertex: list properties are not supported"
Result<Cloud> LoadCloud(const std::string& path, const LoadOptions& options = {});

// Parses a pose given as 7 numbers "tx ty tz qw qx qy qz" (PCD VIEWPOINT
// order; commas or spaces), or 16 numbers (row-major 4×4 matrix). The
// quaternion is normalised; a zero quaternion is an error.
Result<RigidPose> ParsePose(const std::string& text);

// Writes a cloud as binary PCD (x y z [rgba] [label]) in the sensor frame,
// with the VIEWPOINT set from X_WS — used by tests to make files in every
// encoding. `encoding` is "ascii", "binary" or "binary_compressed".
Status SavePcd(const Cloud& cloud, const std::string& path, const std::string& encoding);

}  // namespace afford::perception
