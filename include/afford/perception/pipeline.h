// afford/perception/pipeline.h — S1..S3 as one call: cloud in memory ->
// segments and primitives, with per-stage timings. `afford detect`,
// `afford eval segmentation` and `afford bench perception` all run this.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/geometry/primitive.h"
#include "afford/perception/cloud.h"
#include "afford/perception/preprocess.h"
#include "afford/perception/primitives.h"
#include "afford/perception/segmentation.h"

namespace afford::perception {

struct PipelineOptions {
  std::string name = "default";    // preset name (reports)
  PreprocessOptions preprocess;
  SegmentationOptions segmentation;
  PrimitiveOptions primitives;
  // World up vector. Unset ("auto"): the normal of the largest plane within
  // 60° of a prior, else the prior: for organized clouds the sensor's image-up
  // direction (X_WS · (0,−1,0), the optical-frame convention of PCD/Kinect
  // data), for unorganized ones (laser scans, registered scenes) SPEC's +z.
  // An organized cloud without a sensor rotation (X_WS.R = I) gets both
  // priors, as its points may already be in a z-up world frame; where their
  // planes differ, the one with ≥ 95 % of the points on its side (a floor, a
  // table) wins, then the larger.
  std::optional<Eigen::Vector3d> up;
  // Labels of input points: each input point takes the segment and primitive
  // of the processed point that stands for it (Frame::of_input).
  // Organized input: mark box extents that are only lower bounds (the
  // primitive leaves the observed region), Primitive::open_extent. The thesis
  // preset turns it off.
  bool open_extents = true;
  int threads = 0;  // applied to every stage (0: all hardware threads)
  Status Validate() const;
};

// The shipped default (every cloud; data/presets/default.json) and the thesis reference.
PipelineOptions DefaultOptions();    // k-NN normals + graph segmentation + fit (data/presets/default.json)
// The default until 2026-12-18 (data/presets/organized.json): 2-px grid,
// integral-image normals, the organized segmentation. The autonomous
// strategies perceive single simulated views with it: their scenarios were
// tuned on its segments (docs/DECISIONS.md 37).
PipelineOptions OrganizedOptions();
PipelineOptions ThesisOptions();     // voxel 2 cm, k-NN normals, LCCP, Algorithm 1, 1 thread
// Registered (unorganized) scenes of several simulated head views: the
// default preset on PCL's 2 cm voxel grid, region segmentation, up = +z
// (the kitchen experiment and the autonomous strategies).
PipelineOptions RegisteredSceneOptions(int threads = 0);

struct StageTimes {
  double preprocess_ms = 0, segment_ms = 0, primitives_ms = 0;
  double total_ms() const { return preprocess_ms + segment_ms + primitives_ms; }
};

struct Perception {
  std::vector<geometry::Primitive> primitives;  // ids 1..n
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  std::vector<int> segment_of_point;    // (N input points) segment id or −1
  std::vector<int> primitive_of_point;  // (N input points) index into primitives or −1
  int segments = 0;
  std::size_t processed_points = 0;
  StageTimes times;
};

// Runs pre-processing, segmentation and primitive extraction. Falls back to
// the "region" segmentation when "organized" is asked for an unorganized
// cloud (or when a voxel grid is on); the fallback is reported in `note`.
Result<Perception> Perceive(const Cloud& cloud, const PipelineOptions& options,
                            std::string* note = nullptr);

// Diagnostics of the libraries underneath (process-wide). Off (the default):
// PCL's console prints nothing, and qhull is never handed input it would
// complain about (see ConcaveHull2D). On (`--verbose`): PCL's warnings and
// errors reach stderr.
void SetLibraryDiagnostics(bool verbose);

}  // namespace afford::perception
