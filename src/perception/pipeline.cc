// pipeline.cc — S1..S3 in one call, timed per stage.
#include "afford/perception/pipeline.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <pcl/console/print.h>

#include "organized.h"
#include "pcl_console.h"
#include "visibility.h"

namespace afford::perception {
namespace {
double Ms(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
}  // namespace

void SetLibraryDiagnostics(bool verbose) {
  internal::QuietPcl();  // its one-time setup must not undo what is set here
  pcl::console::setVerbosityLevel(verbose ? pcl::console::L_WARN : pcl::console::L_ALWAYS);
}

Result<Perception> Perceive(const Cloud& cloud, const PipelineOptions& in, std::string* note) {
  if (Status s = in.Validate(); !s) return s.error();
  internal::QuietPcl();
  PipelineOptions o = in;
  if (o.threads > 0) {
    o.preprocess.threads = o.segmentation.threads = o.primitives.threads = o.threads;
  }
  if (o.segmentation.method == SegmentationMethod::kOrganized &&
      !(cloud.organized() && o.preprocess.voxel_leaf == 0)) {
    o.segmentation.method = SegmentationMethod::kRegion;
    if (note) *note = "segmentation 'organized' needs an organized cloud without voxel grid; used 'region'";
  }
  using Clock = std::chrono::steady_clock;
  Perception out;
  auto t0 = Clock::now();
  auto frame = Preprocess(cloud, o.preprocess);
  if (!frame.ok()) return frame.error();
  auto t1 = Clock::now();
  auto seg = Segment(*frame, o.segmentation);
  if (!seg.ok()) return seg.error();
  auto t2 = Clock::now();

  // World up: the largest near-horizontal segment's mean normal (see header).
  Eigen::Vector3d up;
  if (o.up) {
    up = o.up->normalized();
  } else {
    // Prior: an organized cloud is a camera frame (image up, X_WS·(0,−1,0));
    // an unorganized one (laser scan, registered scene) is in SPEC's z-up world.
    const Eigen::Vector3d prior =
        cloud.organized() ? Eigen::Vector3d(cloud.X_WS.R * Eigen::Vector3d(0, -1, 0)) : Eigen::Vector3d::UnitZ();
    const auto& lab = seg->patch.empty() ? seg->segment : seg->patch;
    const int groups = seg->patch.empty() ? seg->segments : seg->patches;
    std::vector<Eigen::Vector3d> sum(std::max(groups, 0), Eigen::Vector3d::Zero());
    std::vector<int> count(sum.size(), 0);
    for (std::size_t i = 0; i < lab.size(); ++i) {
      if (lab[i] < 0 || !frame->normals[i].allFinite()) continue;
      sum[lab[i]] += frame->normals[i].cast<double>();
      count[lab[i]] += 1;
    }
    up = prior;
    int best = 0;
    for (std::size_t g = 0; g < sum.size(); ++g) {
      if (count[g] <= best) continue;
      const double len = sum[g].norm();
      if (len < 0.9 * count[g]) continue;  // not planar enough
      Eigen::Vector3d n = sum[g] / len;
      if (n.dot(prior) < std::cos(60.0 * M_PI / 180)) continue;
      best = count[g];
      up = n;
    }
  }
  out.up = up;
  auto prims = ExtractPrimitives(*frame, *seg, o.primitives, up);
  if (!prims.ok()) return prims.error();
  auto t3 = Clock::now();

  // Organized path: segments are re-derived from the primitives (a patch that
  // leaked over an edge is split by the fit; convex merging then sees faces).
  std::vector<int> segment = std::move(seg->segment);
  int segments = seg->segments;
  if (o.segmentation.method == SegmentationMethod::kOrganized && !prims->primitives.empty()) {
    std::vector<Eigen::Vector3f> normal(prims->primitives.size(),
                                        Eigen::Vector3f::Constant(std::nanf("")));
    for (std::size_t k = 0; k < prims->primitives.size(); ++k)
      if (const auto* pl = prims->primitives[k].plane()) normal[k] = pl->normal.cast<float>();
    segment = internal::RefineSegments(*frame, prims->label, static_cast<int>(prims->primitives.size()),
                                       prims->group, &normal, o.segmentation, &segments);
    for (auto& p : prims->primitives)
      if (!p.inliers.empty()) p.fit.segment_id = segment[p.inliers[0]];
  }
  auto t4 = Clock::now();
  const std::size_t n = cloud.size();
  out.segment_of_point.assign(n, -1);
  out.primitive_of_point.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const int k = frame->of_input[i];
    if (k < 0) continue;
    out.segment_of_point[i] = segment[k];
    out.primitive_of_point[i] = prims->label[k];
  }
  out.primitives = std::move(prims->primitives);
  if (o.open_extents) internal::MarkOpenExtents(cloud, *frame, out.primitive_of_point, &out.primitives);
  auto t5 = Clock::now();
  out.segments = segments;
  out.processed_points = frame->size();
  out.times.preprocess_ms = Ms(t0, t1);
  out.times.segment_ms = Ms(t1, t2);
  out.times.primitives_ms = Ms(t2, t3);
  out.times.segment_ms += Ms(t3, t4);
  out.times.primitives_ms += Ms(t4, t5);
  return out;
}

}  // namespace afford::perception
