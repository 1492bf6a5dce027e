// Reach: the shoulder-sphere, height-band and approach-cone model of reach.h.
#include "afford/sim/reach.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace afford::sim {
namespace {
std::string Format(const char* fmt, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}
}  // namespace

Reachability Reach::CheckBy(int s, const RigidPose& X_WE) const {
  Reachability r;
  r.shoulder = s;
  const RigidPose X_BW = X_WB_.inverse();
  const Eigen::Vector3d t_B = X_BW * X_WE.t;
  const auto& sh = model_.shoulders[static_cast<std::size_t>(s)];
  r.distance = (t_B - Eigen::Vector3d(sh[0], sh[1], sh[2])).norm();
  if (t_B.z() < model_.min_height) {
    r.reason = Format("contact %.2f m above the base, below min_height %.2f m", t_B.z(), model_.min_height);
  } else if (t_B.z() > model_.max_height) {
    r.reason = Format("contact %.2f m above the base, above max_height %.2f m", t_B.z(), model_.max_height);
  } else if (r.distance > model_.max_reach) {
    r.reason = Format("contact %.2f m from the shoulder, beyond max_reach %.2f m", r.distance, model_.max_reach);
  } else if (r.distance < model_.min_reach) {
    r.reason = Format("contact %.2f m from the shoulder, within min_reach %.2f m", r.distance, model_.min_reach);
  } else {
    const Eigen::Vector3d z_B = X_BW.R * X_WE.R.col(2);
    double best = M_PI;
    for (const auto& a : model_.approach)
      best = std::min(best, std::acos(std::clamp(z_B.dot(Eigen::Vector3d(a[0], a[1], a[2])), -1.0, 1.0)));
    if (best > model_.approach_cone)
      r.reason = Format("approach direction %.0f° from every allowed one (cone %.0f°)", best * 180 / M_PI,
                        model_.approach_cone * 180 / M_PI);
    else
      r.reachable = true;
  }
  return r;
}

Reachability Reach::Check(const RigidPose& X_WE) const {
  Reachability best;
  best.reason = "the robot has no shoulders";
  for (std::size_t s = 0; s < model_.shoulders.size(); ++s) {
    Reachability r = CheckBy(static_cast<int>(s), X_WE);
    if (r.reachable) return r;
    if (s == 0 || r.distance < best.distance) best = r;
  }
  best.shoulder = -1;
  return best;
}

Reachability Reach::Check(const RigidPose& X_WE1, const RigidPose& X_WE2) const {
  Reachability out;
  out.reason = "the pair needs two shoulders";
  const int n = static_cast<int>(model_.shoulders.size());
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      if (a == b) continue;
      Reachability r1 = CheckBy(a, X_WE1), r2 = CheckBy(b, X_WE2);
      if (r1.reachable && r2.reachable) {
        r1.shoulder2 = b;
        return r1;
      }
      out.reason = !r1.reachable ? "first pose: " + r1.reason : "second pose: " + r2.reason;
      out.distance = std::max(r1.distance, r2.distance);
    }
  }
  return out;
}

}  // namespace afford::sim
