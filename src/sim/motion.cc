// The motion toolkit of motion.h.
#include "motion.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace afford::sim::internal {

double Angle(const Eigen::Matrix3d& R) { return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0)); }

void Tracker::Begin(const World* world, int b, const Eigen::Vector3d& p_W) {
  w = world;
  body = b;
  const RigidPose X = w->BodyPose(b);
  local = X.inverse() * p_W;
  start = p_W;
  R0 = X.R;
}
Eigen::Vector3d Tracker::Now() const { return w->BodyPose(body) * local; }
double Tracker::Rotation() const { return Angle(R0.transpose() * w->BodyPose(body).R); }

std::vector<RigidPose> BodyPoses(const World& w) {
  std::vector<RigidPose> poses;
  for (const auto& b : w.bodies()) poses.push_back(w.BodyPose(b.id));
  return poses;
}

std::vector<std::string> MovedBodies(const World& w, const std::vector<RigidPose>& before) {
  std::vector<std::string> moved;
  for (const auto& b : w.bodies()) {
    if (b.id == 0 || b.own) continue;
    const RigidPose X = w.BodyPose(b.id), &X0 = before[static_cast<std::size_t>(b.id)];
    if ((X.t - X0.t).norm() > 1e-3 || Angle(X0.R.transpose() * X.R) > 0.01) moved.push_back(b.name);
  }
  return moved;
}

Motion::Motion(World* w, Hands* h, const hierarchy::ActionLimits& l, const ActionOptions& o, double max_time)
    : w_(w), h_(h), lim_(l), opt_(o), dt_(w->model()->opt.timestep), t0_(w->data()->time), max_time_(max_time) {}

double Motion::elapsed() const { return w_->data()->time - t0_; }

bool Motion::Step() {
  w_->Step();
  ++steps_;
  const mjData* d = w_->data();
  for (int k = 0; k < w_->model()->nv; ++k)
    if (!std::isfinite(d->qacc[k])) return Abort("simulation unstable (non-finite acceleration)");
  if (d->warning[mjWARN_BADQACC].number > 0) return Abort("simulation unstable (bad acceleration)");
  if (d->time - t0_ > max_time_) return Abort("timed out");
  if (opt_.stop && opt_.stop->load(std::memory_order_relaxed)) {
    stopped_ = true;
    return Abort("stopped");
  }
  // Wrist force low-passed (time constant force_filter), as a sensor's filter.
  const double alpha = dt_ / (opt_.force_filter + dt_);
  for (int i = 0; i < h_->count(); ++i) {
    if (h_->Parked(i)) continue;
    h_->Contacts(i, &cs_);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (const auto& c : cs_) {
      touched_.insert(c.body);
      f += c.force;
    }
    force_[i] += alpha * (f - force_[i]);
    max_force_ = std::max(max_force_, force_[i].norm());
  }
  if (on_step) on_step();
  return true;
}

bool Motion::Abort(const std::string& why) {
  aborted_ = true;
  if (on_abort) on_abort(why);
  return false;
}

std::string Motion::BodyName(int b) const {
  const std::string& n = w_->bodies()[static_cast<std::size_t>(b)].name;
  return b == 0 ? "world" : (n.empty() ? "body" + std::to_string(b) : n);
}

int Motion::Steps(double seconds) const { return std::max(1, static_cast<int>(std::ceil(seconds / dt_))); }

int Motion::TargetAt(const RigidPose& X) const {
  const Eigen::Vector3d z = X.R.col(2), p = X.t - 0.05 * z;
  int geom = -1;
  const mjtNum dist = mj_ray(w_->model(), w_->data(), p.data(), z.data(), nullptr, 1, -1, &geom);
  if (geom < 0 || dist < 0 || dist > 0.05 + opt_.reach_tolerance + 0.01) return -1;
  return w_->model()->geom_bodyid[geom];
}

Motion::Approach Motion::ApproachTo(int i, const RigidPose& X, double distance, bool fingers, double overshoot,
                                    HandContact* first) {
  const Eigen::Vector3d z = X.R.col(2);
  RigidPose start = X;
  start.t -= distance * z;
  h_->SetFingersActive(i, fingers);
  h_->Place(i, start);
  force_[i].setZero();
  const double travel = distance + overshoot;
  const int n = Steps(travel / opt_.approach_speed);
  for (int k = 0; k <= n; ++k) {
    RigidPose T = start;
    T.t += travel * std::min(1.0, double(k) / n) * z;
    h_->SetTarget(i, T);
    if (k > 0 && !Step()) return Approach::kAborted;
    if (k == 0) w_->Forward();
    h_->Contacts(i, &cs_);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (const auto& c : cs_) f += c.force;
    if (cs_.empty() || (k > 0 && f.norm() < opt_.touch_force)) continue;
    *first = *std::max_element(cs_.begin(), cs_.end(), [](const HandContact& a, const HandContact& b) {
      return a.force.norm() < b.force.norm();
    });
    const double progress = (h_->Pose(i).t - X.t).dot(z);
    const bool palm = first->part == 0;
    HoldHere(i);
    return (progress < -opt_.reach_tolerance || (!palm && fingers)) ? Approach::kBlocked : Approach::kTouched;
  }
  HoldHere(i);
  return Approach::kNothing;
}

void Motion::HoldHere(int i) { h_->SetTarget(i, h_->Pose(i)); }

std::string Motion::Blocked(const HandContact& c, const RigidPose& X) const {
  char buf[64];
  std::snprintf(buf, sizeof buf, " %.1f cm before the pose", 100 * (X.t - c.point).dot(X.R.col(2)));
  return BodyName(c.body) + buf;
}

bool Motion::Move(const std::vector<int>& hands, const std::function<RigidPose(int, double)>& path, double seconds,
                  const std::function<bool()>& stop) {
  const int n = Steps(seconds), settle = Steps(opt_.settle_time);
  for (int k = 1; k <= n + settle; ++k) {
    for (int i : hands) h_->SetTarget(i, path(i, std::min(1.0, double(k) / n)));
    if (!Step() || stop()) return false;
  }
  return true;
}

bool Motion::Grasp(int i, const RigidPose& X, std::string* why) {
  HandContact c;
  const Approach a = ApproachTo(i, X, lim_.approach_distance, true, 0.005, &c);
  if (a == Approach::kAborted) return false;
  if (a == Approach::kBlocked) {
    *why = "the open hand does not fit: it meets " + Blocked(c, X);
    return false;
  }
  return Close({i}, {X.R.col(2)});
}

bool Motion::Close(const std::vector<int>& hands, const std::vector<Eigen::Vector3d>& z) {
  // Release the palm's press (the hand stops where it touched, 2 mm back).
  for (std::size_t k = 0; k < hands.size(); ++k) {
    RigidPose back = h_->Pose(hands[k]);
    back.t -= 0.002 * z[k];
    h_->SetTarget(hands[k], back);
    h_->CloseFingers(hands[k], true);
  }
  for (int k = Steps(opt_.close_time); k > 0; --k)
    if (!Step()) return false;
  return true;
}

bool Motion::CheckFingers(int i, int target, std::string* why) {
  h_->Contacts(i, &cs_);
  const Eigen::Vector3d y = h_->Pose(i).R.col(1);
  for (int f = 1; f <= 2; ++f) {
    bool on_target = false, opposed = false;
    for (const auto& c : cs_) {
      if (c.part != f) continue;
      if (c.body != target) {
        *why = "closing the fingers meets " + BodyName(c.body) + ", not " + BodyName(target);
        return false;
      }
      on_target = true;
      opposed = opposed || c.normal.dot(f == 1 ? y : Eigen::Vector3d(-y)) > 0.3;
    }
    if (!on_target || !opposed) {
      *why = std::string("no opposed surfaces: finger ") + char('0' + f) +
             (on_target ? " touches no opposed side" : " closes on nothing");
      return false;
    }
  }
  return true;
}

bool Motion::Holding(int i, int target) {
  h_->Contacts(i, &cs_);
  bool f1 = false, f2 = false;
  for (const auto& c : cs_) {
    f1 = f1 || (c.part == 1 && c.body == target);
    f2 = f2 || (c.part == 2 && c.body == target);
  }
  return f1 && f2;
}

}  // namespace afford::sim::internal
