// Free-space evidence: a prismatic grasp whose swept hand volume contains
// observed points of another surface is refuted (fusion/free_space.h).
#include "afford/fusion/free_space.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "afford/geometry/properties.h"

namespace afford::fusion {

Status FreeSpaceOptions::Validate() const {
  auto bad = [](float v) { return !std::isfinite(v) || v < 0; };
  if (bad(margin) || margin == 0) return Fail("free space: margin: expected > 0, got ", margin);
  if (bad(finger_width)) return Fail("free space: finger_width: expected >= 0, got ", finger_width);
  if (bad(finger_depth)) return Fail("free space: finger_depth: expected >= 0, got ", finger_depth);
  if (bad(palm_depth)) return Fail("free space: palm_depth: expected >= 0, got ", palm_depth);
  if (min_points < 1) return Fail("free space: min_points: expected >= 1, got ", min_points);
  if (!(eta >= 0 && eta <= 1)) return Fail("free space: eta: expected a number in [0, 1], got ", eta);
  return {};
}

namespace {
std::vector<float> Coordinate(std::span<const Eigen::Vector3f> points, int k) {
  std::vector<float> out;
  out.reserve(points.size());
  for (const Eigen::Vector3f& p : points)
    if (p.allFinite()) out.push_back(p[k]);
  return out;
}
}  // namespace

PointSet::PointSet(std::span<const Eigen::Vector3f> points, float cell)
    : x_(Coordinate(points, 0)), y_(Coordinate(points, 1)), z_(Coordinate(points, 2)),
      index_(x_, y_, z_, cell) {}

// The per-contact scan, with its scratch buffers.
int PointSet::CountInBox(const Eigen::Isometry3d& X, float hx, float hy, float z_lo, float z_hi,
                         const geometry::Primitive& p, float margin, int stop) const {
  const Eigen::Vector3d c = X * Eigen::Vector3d(0, 0, 0.5 * (z_lo + z_hi));
  const float hz = 0.5f * (z_hi - z_lo);
  const float radius = std::sqrt(hx * hx + hy * hy + hz * hz);
  std::vector<std::uint32_t> near;
  index_.Query(x_, y_, z_, {float(c.x()), float(c.y()), float(c.z())}, radius, &near);
  const Eigen::Isometry3d inv = X.inverse();
  int count = 0;
  for (std::uint32_t i : near) {
    const Eigen::Vector3d w(x_[i], y_[i], z_[i]);
    const Eigen::Vector3d e = inv * w;
    if (e.z() < z_lo || e.z() > z_hi || std::abs(e.x()) > hx || std::abs(e.y()) > hy) continue;
    if (geometry::SolidDistance(p, w) <= margin) continue;
    if (++count >= stop) break;
  }
  return count;
}

struct FreeSpaceScan {
  const geometry::Primitive& p;
  const sampling::Sampling& s;
  const PointSet& pts;
  float hx, hy, y_in, z_lo, z_hi, radius, margin;
  int min_points;
  std::vector<std::uint32_t> near;
  std::vector<Eigen::Vector3f> obstacles;  // relative to the contact
  std::vector<Eigen::Vector3f> own;        // the target's points, relative to the contact
  // Per point: 0 not classified yet, 1 the target itself, 2 an obstacle. A
  // point is near many contacts; its distance to the solid is computed once.
  std::vector<std::uint8_t> kind;

  // Collects the obstacle and target points around contact c.
  void Gather(std::size_t c) {
    near.clear();
    obstacles.clear();
    own.clear();
    const std::array<float, 3> q{s.cx[c], s.cy[c], s.cz[c]};
    const Eigen::Vector3f z(s.zx[c], s.zy[c], s.zz[c]);
    const float off_axis = 0.999f * y_in * y_in;  // a hair below, so rounding keeps every candidate
    pts.index_.Query(pts.x_, pts.y_, pts.z_, q, radius, &near);
    if (kind.empty()) kind.assign(pts.size(), 0);
    for (std::uint32_t i : near) {
      if (kind[i] == 0) {
        const Eigen::Vector3d w(pts.x_[i], pts.y_[i], pts.z_[i]);
        kind[i] = geometry::SolidDistance(p, w) <= margin ? 1 : 2;
      }
      const Eigen::Vector3f d(pts.x_[i] - q[0], pts.y_[i] - q[1], pts.z_[i] - q[2]);
      if (kind[i] == 2) {
        obstacles.push_back(d);
        continue;
      }
      // The target's point can lie in a finger at some rotation only when it
      // is level with the fingers and at least y_in off the grasp axis.
      const float ez = d.dot(z);
      if (ez >= -margin && ez <= z_hi && d.squaredNorm() - ez * ez >= off_axis) own.push_back(d);
    }
  }

  // Whether rotation k of contact c has min_points points in the hand's
  // volume: obstacles in the palm's box in front of the contact (z < 0), and
  // obstacles or the target's own points (within `margin` of the contact's
  // level and past it) in the two fingers (|y| ≥ y_in, the open aperture's
  // half) — an open finger must not come down on the target either. What
  // lies between the open fingers is what the hand closes on.
  bool Blocked(std::size_t c, int k) const {
    const Eigen::Vector3f z(s.zx[c], s.zy[c], s.zz[c]), x0(s.rx[c], s.ry[c], s.rz[c]);
    const float a = 2.0f * float(M_PI) * float(k) / float(s.rotations);
    const Eigen::Vector3f x = std::cos(a) * x0 + std::sin(a) * z.cross(x0);
    const Eigen::Vector3f y = z.cross(x);
    int count = 0;
    for (const Eigen::Vector3f& d : obstacles) {
      const float ez = d.dot(z), ey = std::abs(d.dot(y));
      if (ez < z_lo || ez > z_hi || std::abs(d.dot(x)) > hx || ey > hy) continue;
      if (ez >= 0 && ey < y_in) continue;
      if (++count >= min_points) return true;
    }
    for (const Eigen::Vector3f& d : own) {
      const float ez = d.dot(z), ey = std::abs(d.dot(y));
      if (ez < -margin || ez > z_hi || std::abs(d.dot(x)) > hx || ey > hy || ey < y_in) continue;
      if (++count >= min_points) return true;
    }
    return false;
  }
};

Result<FreeSpaceResult> CheckFreeSpace(const geometry::Primitive& p, const sampling::Sampling& s,
                                       const hierarchy::Embodiment& robot, const PointSet& points,
                                       const FreeSpaceOptions& o, const belief::Field* hypothesis) {
  if (Status st = o.Validate(); !st) return st.error();
  if (hypothesis && hypothesis->size() != s.size())
    return Fail("free space: hypothesis has ", hypothesis->size(), " values, the sampling ", s.size());
  const float margin = std::max(o.margin, 3.0f * static_cast<float>(p.fit.residual_rms));
  auto hypothesised = [&](std::size_t i) {
    return !hypothesis || hypothesis->b[i] > hypothesis->d[i];  // E > ½ ⇔ b > d
  };
  FreeSpaceScan scan{p, s, points,
                     float(robot.beta_B / 2), float(robot.beta_A / 2) + o.finger_width, float(robot.beta_A / 2),
                     -o.palm_depth, o.finger_depth, 0, margin, o.min_points, {}, {}, {}};
  scan.radius = std::sqrt(scan.hx * scan.hx + scan.hy * scan.hy +
                          std::max(o.palm_depth, o.finger_depth) * std::max(o.palm_depth, o.finger_depth));
  FreeSpaceResult r;
  Observation& obs = r.observation;
  obs.affordance = o.affordance;
  obs.primitive_id = p.id;
  obs.kind = ObservationKind::kExtensive;
  obs.source = Source::kFreeSpace;
  obs.eta = o.eta;
  obs.outcome = kFailure;
  obs.action = "free-space";
  obs.field_b.assign(s.size(), 0.0f);
  obs.field_d.assign(s.size(), 0.0f);
  const std::size_t R = static_cast<std::size_t>(s.rotations);
  for (std::size_t c = 0; c < s.contacts(); ++c) {
    std::size_t todo = 0;
    for (std::size_t k = 0; k < R; ++k) todo += hypothesised(c * R + k);
    if (todo == 0) continue;
    r.checked += todo;
    scan.Gather(c);
    if (static_cast<int>(scan.obstacles.size() + scan.own.size()) < o.min_points) continue;
    bool any = false;
    for (std::size_t k = 0; k < R; ++k) {
      if (!hypothesised(c * R + k) || !scan.Blocked(c, static_cast<int>(k))) continue;
      obs.field_d[c * R + k] = 1.0f;
      ++r.blocked;
      any = true;
    }
    r.contacts_blocked += any;
  }
  return r;
}

Result<FreeSpaceSummary> ApplyFreeSpace(const hierarchy::Hierarchy& h,
                                        const hierarchy::Embodiment& robot,
                                        const hierarchy::EvaluationOptions& evaluation,
                                        std::span<const geometry::Primitive> primitives,
                                        const PointSet& points, const FreeSpaceOptions& options,
                                        hierarchy::SceneEvaluation* eval) {
  const auto t0 = std::chrono::steady_clock::now();
  if (Status st = options.Validate(); !st) return st.error();
  const int node = h.Find(options.affordance);
  if (node < 0 || h.nodes()[static_cast<std::size_t>(node)].level != hierarchy::Level::kPose)
    return Fail("free space: '", options.affordance, "' is not a pose-level node of the hierarchy");
  auto evaluator = hierarchy::Evaluator::Create(h, robot, evaluation);
  if (!evaluator) return evaluator.error();
  if (!evaluator->active()[static_cast<std::size_t>(node)])
    return Fail("free space: '", options.affordance, "' is not evaluated (add it to --only)");
  FreeSpaceSummary sum;
  for (std::size_t i = 0; i < primitives.size(); ++i) {
    const sampling::Sampling& s = eval->samplings[i];
    const belief::Field& visual = eval->results[i].fields[static_cast<std::size_t>(node)];
    auto r = CheckFreeSpace(primitives[i], s, robot, points, options, &visual);
    if (!r) return r.error();
    sum.poses += s.size();
    sum.checked += r->checked;
    if (r->blocked == 0) continue;
    sum.blocked += r->blocked;
    ++sum.primitives;
    hierarchy::NodeEvidence evidence;
    evidence.pose.resize(h.nodes().size());
    belief::Field& f = evidence.pose[static_cast<std::size_t>(node)];
    f.assign(s.size(), {});
    for (std::size_t k = 0; k < s.size(); ++k) f.d[k] = options.eta * r->observation.field_d[k];
    evaluator->EvaluateInto(primitives[i], s, &evidence, &eval->results[i]);
  }
  sum.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace afford::fusion
