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

// The largest planar group (mean normal length ≥ 0.9 of its count) whose
// normal lies within 60° of prior; -1 if none.
int LargestPlaneNear(const std::vector<Eigen::Vector3d>& sum, const std::vector<int>& count,
                     const Eigen::Vector3d& prior) {
  int best = -1;
  for (std::size_t g = 0; g < sum.size(); ++g) {
    if (count[g] == 0 || (best >= 0 && count[g] <= count[best])) continue;
    const double len = sum[g].norm();
    if (len < 0.9 * count[g] || (sum[g] / len).dot(prior) < std::cos(60.0 * M_PI / 180)) continue;
    best = static_cast<int>(g);
  }
  return best;
}

// Share of the frame's points (every 7th) on the normal's side of the plane
// through the group's mean point, 2 cm of noise allowed: a floor or a table
// has nearly everything above it.
double OneSided(const Frame& f, const std::vector<int>& label, int group, const Eigen::Vector3d& n) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::size_t m = 0;
  for (std::size_t i = 0; i < label.size(); ++i)
    if (label[i] == group && f.points[i].allFinite()) c += f.points[i].cast<double>(), ++m;
  if (m == 0) return 0;
  c /= double(m);
  std::size_t above = 0, all = 0;
  for (std::size_t i = 0; i < f.points.size(); i += 7) {
    if (!f.points[i].allFinite()) continue;
    ++all;
    above += n.dot(f.points[i].cast<double>() - c) > -0.02;
  }
  return all ? double(above) / double(all) : 0;
}

// Whether (nearly) every finite point lies in front of the sensor, along its
// +z: an unorganized cloud still in a camera's frame (a Kinect frame stored
// as one row), not a scan around its scanner or a scene in a world frame.
bool InFrontOfSensor(const Cloud& c) {
  std::size_t front = 0, all = 0;
  const Eigen::Vector3f eye = c.sensor_origin();
  for (std::size_t i = 0; i < c.size(); i += 7) {
    if (!c.valid(i)) continue;
    ++all;
    front += c.points[i].z() - eye.z() > 0;
  }
  return all > 0 && front >= 0.99 * double(all);
}

// World up from the largest planar group near each prior (PipelineOptions::up).
Eigen::Vector3d EstimateUp(const Frame& f, const std::vector<int>& label, int groups,
                           const std::vector<Eigen::Vector3d>& priors) {
  std::vector<Eigen::Vector3d> sum(std::max(groups, 0), Eigen::Vector3d::Zero());
  std::vector<int> count(sum.size(), 0);
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (label[i] < 0 || !f.normals[i].allFinite()) continue;
    sum[label[i]] += f.normals[i].cast<double>();
    count[label[i]] += 1;
  }
  // One plane per prior; where the priors disagree, a plane with (nearly)
  // everything on its side beats one without, then the larger one wins.
  Eigen::Vector3d up = priors.front();
  int chosen = -1;
  double chosen_side = 0;
  for (const Eigen::Vector3d& prior : priors) {
    const int g = LargestPlaneNear(sum, count, prior);
    if (g < 0 || g == chosen) continue;
    const Eigen::Vector3d n = sum[g].normalized();
    if (chosen < 0) {
      chosen = g, up = n;
      if (priors.size() > 1) chosen_side = OneSided(f, label, g, n);
      continue;
    }
    const double side = OneSided(f, label, g, n);
    const bool a = chosen_side >= 0.95, b = side >= 0.95;
    if (b > a || (a == b && count[g] > count[chosen])) chosen = g, up = n, chosen_side = side;
  }
  return up;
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
    o.segmentation.method = SegmentationMethod::kGraph;
    if (note) *note = "segmentation 'organized' needs an organized cloud without voxel grid; used 'graph'";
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
    // Priors: an organized cloud is a camera frame (image up, X_WS·(0,−1,0));
    // an unorganized one (laser scan, registered scene) is in SPEC's z-up
    // world. An organized cloud without a sensor pose may be either (points
    // already turned into a z-up world frame), so it gets both priors, and so
    // does an unorganized one without a sensor pose whose points all lie in
    // front of the sensor (a camera frame stored as one row).
    const bool unposed = cloud.X_WS.R.isIdentity(0);
    std::vector<Eigen::Vector3d> priors;
    if (cloud.organized() || (unposed && InFrontOfSensor(cloud)))
      priors.push_back(cloud.X_WS.R * Eigen::Vector3d(0, -1, 0));
    if (!cloud.organized() || unposed) priors.push_back(Eigen::Vector3d::UnitZ());
    up = EstimateUp(*frame, seg->patch.empty() ? seg->segment : seg->patch,
                    seg->patch.empty() ? seg->segments : seg->patches, priors);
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
