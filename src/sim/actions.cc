// The validation actions of actions.h: one control program per action on the
// hands of hands.h, with a shared toolkit (approach, grasp, guarded motion).
#include "afford/sim/actions.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <set>

#include <nlohmann/json.hpp>

namespace afford::sim {
namespace {

constexpr double kG = 9.81;
const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

struct Entry {
  ActionType type;
  const char* name;
  const char* affordance;
};
constexpr Entry kActions[] = {
    {ActionType::kPush, "push", "Push"},          {ActionType::kGrasp, "grasp", "G-Prismatic"},
    {ActionType::kHold, "hold", "Hold"},          {ActionType::kLift, "lift", "Lift"},
    {ActionType::kPull, "pull", "Pull"},          {ActionType::kTurn, "turn", "Turn"},
    {ActionType::kSupport, "support", "Support"}, {ActionType::kLean, "lean", "Lean"},
    {ActionType::kBiLift, "bi-lift", "Bi-Lift"},  {ActionType::kBiTurn, "bi-turn", "Bi-Turn"}};

double Angle(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0));
}

// A material point of a body: where it was when tracking began, where it is.
struct Tracker {
  World* w = nullptr;
  int body = 0;
  Eigen::Vector3d local, start;
  Eigen::Matrix3d R0;
  void Begin(World* world, int b, const Eigen::Vector3d& p_W) {
    w = world;
    body = b;
    const RigidPose X = w->BodyPose(b);
    local = X.inverse() * p_W;
    start = p_W;
    R0 = X.R;
  }
  Eigen::Vector3d Now() const { return w->BodyPose(body) * local; }
  Eigen::Vector3d Delta() const { return Now() - start; }
  double Rotation() const { return Angle(R0.transpose() * w->BodyPose(body).R); }
};

// One run of one action: the shared toolkit and the per-action programs.
class Program {
 public:
  Program(World* w, Hands* h, const hierarchy::ActionLimits& l, const ActionOptions& o, ActionResult* r)
      : w_(w), h_(h), lim_(l), opt_(o), r_(r), dt_(w->model()->opt.timestep), t0_(w->data()->time) {}

  void Run(const ActionRequest& q);

 private:
  enum class Approach { kTouched, kBlocked, kNothing, kAborted };

  // One simulation step with the bookkeeping; false: unstable or out of time.
  bool Step() {
    w_->Step();
    ++r_->steps;
    const mjData* d = w_->data();
    for (int k = 0; k < w_->model()->nv; ++k)
      if (!std::isfinite(d->qacc[k])) return Abort("simulation unstable (non-finite acceleration)");
    if (d->warning[mjWARN_BADQACC].number > 0) return Abort("simulation unstable (bad acceleration)");
    if (d->time - t0_ > opt_.max_time) return Abort("timed out");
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
      r_->max_force = std::max(r_->max_force, force_[i].norm());
    }
    return true;
  }
  bool Abort(const std::string& why) {
    aborted_ = true;
    Decide(Outcome::kInconclusive, why);
    return false;
  }
  void Decide(Outcome o, const std::string& why) {
    if (decided_) return;
    decided_ = true;
    r_->outcome = o;
    r_->reason = why;
  }
  // Filtered wrist force of the world on hand i (W).
  Eigen::Vector3d Force(int i) const { return force_[static_cast<std::size_t>(i)]; }
  std::string BodyName(int b) const {
    const std::string& n = w_->bodies()[static_cast<std::size_t>(b)].name;
    return b == 0 ? "world" : (n.empty() ? "body" + std::to_string(b) : n);
  }
  int Steps(double seconds) const { return std::max(1, static_cast<int>(std::ceil(seconds / dt_))); }

  // Body met along the grasp direction at X (ray from 5 cm before it), −1 none.
  int TargetAt(const RigidPose& X) const {
    const Eigen::Vector3d z = X.R.col(2), p = X.t - 0.05 * z;
    int geom = -1;
    const mjtNum dist = mj_ray(w_->model(), w_->data(), p.data(), z.data(), nullptr, 1, -1, &geom);
    if (geom < 0 || dist < 0 || dist > 0.05 + opt_.reach_tolerance + 0.01) return -1;
    return w_->model()->geom_bodyid[geom];
  }

  // Straight approach of hand i to X from approach_distance before it, up to
  // `overshoot` beyond. *first: the first contact (kTouched, kBlocked).
  Approach ApproachTo(int i, const RigidPose& X, bool fingers, double overshoot, HandContact* first) {
    const Eigen::Vector3d z = X.R.col(2);
    RigidPose start = X;
    start.t -= lim_.approach_distance * z;
    h_->SetFingersActive(i, fingers);
    h_->Place(i, start);
    force_[i].setZero();
    const double travel = lim_.approach_distance + overshoot;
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
  void HoldHere(int i) { h_->SetTarget(i, h_->Pose(i)); }
  std::string Blocked(const HandContact& c, const RigidPose& X) const {
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.1f cm before the pose", 100 * (X.t - c.point).dot(X.R.col(2)));
    return BodyName(c.body) + buf;
  }

  // Moves the targets of `hands` along path(i, s), s from 0 to 1 over
  // `seconds`, then holds settle_time. stop() is checked every step; returns
  // false when it fired or the run aborted.
  bool Move(const std::vector<int>& hands, const std::function<RigidPose(int, double)>& path, double seconds,
            const std::function<bool()>& stop) {
    const int n = Steps(seconds), settle = Steps(opt_.settle_time);
    for (int k = 1; k <= n + settle; ++k) {
      for (int i : hands) h_->SetTarget(i, path(i, std::min(1.0, double(k) / n)));
      if (!Step() || stop()) return false;
    }
    return true;
  }

  // Approach with open fingers and close them at X on `target`. False with
  // the outcome decided (refuted: the hand does not fit / no opposed surfaces).
  bool Grasp(int i, const RigidPose& X, int target) {
    HandContact c;
    const Approach a = ApproachTo(i, X, true, 0.005, &c);
    if (a == Approach::kAborted) return false;
    if (a == Approach::kBlocked) {
      Decide(Outcome::kRefuted, "the open hand does not fit: it meets " + Blocked(c, X));
      return false;
    }
    // Release the palm's press (the hand stops where it touched, 2 mm back).
    RigidPose back = h_->Pose(i);
    back.t -= 0.002 * X.R.col(2);
    h_->SetTarget(i, back);
    h_->CloseFingers(i, true);
    for (int k = Steps(opt_.close_time); k > 0; --k)
      if (!Step()) return false;
    return CheckFingers(i, X, target);
  }
  bool CheckFingers(int i, const RigidPose& X, int target) {
    h_->Contacts(i, &cs_);
    const Eigen::Vector3d y = h_->Pose(i).R.col(1);
    for (int f = 1; f <= 2; ++f) {
      bool on_target = false, opposed = false;
      for (const auto& c : cs_) {
        if (c.part != f) continue;
        if (c.body != target) {
          Decide(Outcome::kRefuted, "closing the fingers meets " + BodyName(c.body) + ", not " + BodyName(target));
          return false;
        }
        on_target = true;
        opposed = opposed || c.normal.dot(f == 1 ? y : Eigen::Vector3d(-y)) > 0.3;
      }
      if (!on_target || !opposed) {
        Decide(Outcome::kRefuted, std::string("no opposed surfaces: finger ") + char('0' + f) +
                                      (on_target ? " touches no opposed side" : " closes on nothing"));
        return false;
      }
    }
    return true;
  }
  bool Holding(int i, int target) {
    h_->Contacts(i, &cs_);
    bool f1 = false, f2 = false;
    for (const auto& c : cs_) {
      f1 = f1 || (c.part == 1 && c.body == target);
      f2 = f2 || (c.part == 2 && c.body == target);
    }
    return f1 && f2;
  }

  // The programs.
  void Push(const ActionRequest& q);
  void Press(const ActionRequest& q, bool support);
  // Flat-palm approach of hand 0 to the pose; false when that already
  // decided the outcome (aborted, blocked, or nothing there: `nothing`).
  bool PalmContact(const ActionRequest& q, const char* nothing, HandContact* c);
  void Hold(const ActionRequest& q, int target);
  void Lift(const ActionRequest& q, const std::vector<int>& hands, const std::vector<RigidPose>& X, int target);
  void Pull(const ActionRequest& q, int target);
  void Turn(const ActionRequest& q, const std::vector<int>& hands, const std::vector<RigidPose>& X, int target);

  World* w_;
  Hands* h_;
  const hierarchy::ActionLimits& lim_;
  const ActionOptions& opt_;
  ActionResult* r_;
  double dt_, t0_;
  bool aborted_ = false, decided_ = false;
  std::vector<HandContact> cs_;
  std::set<int> touched_;
  Eigen::Vector3d force_[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

bool Program::PalmContact(const ActionRequest& q, const char* nothing, HandContact* c) {
  const Approach a = ApproachTo(0, q.X_WE, false, 0.01, c);
  if (a == Approach::kAborted) return false;
  if (a == Approach::kBlocked) {
    Decide(Outcome::kInconclusive, "collision while approaching: " + Blocked(*c, q.X_WE));
    return false;
  }
  if (a == Approach::kNothing) {
    Decide(Outcome::kRefuted, nothing);
    return false;
  }
  return true;
}

void Program::Push(const ActionRequest& q) {
  HandContact c;
  if (!PalmContact(q, "no surface at the pose to push", &c)) return;
  Tracker tr;
  tr.Begin(w_, c.body, c.point);
  r_->limit = lim_.push_force;
  const Eigen::Vector3d z = q.X_WE.R.col(2);
  const RigidPose from = h_->Pose(0);
  const double travel = lim_.push_distance + 0.1;
  bool reached = false;
  Move({0}, [&](int, double s) { RigidPose T = from; T.t += s * travel * z; return T; }, travel / opt_.act_speed,
       [&] {
         r_->displacement = tr.Delta().norm();
         reached = -Force(0).dot(z) >= lim_.push_force;
         return r_->displacement >= lim_.push_distance || reached;
       });
  if (aborted_) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s moved %.1f cm at up to %.0f N (F_max %.0f N)", BodyName(c.body).c_str(),
                100 * r_->displacement, r_->max_force, lim_.push_force);
  if (r_->displacement >= lim_.push_distance) return Decide(Outcome::kConfirmed, buf);
  if (reached) return Decide(Outcome::kRefuted, buf);
  Decide(Outcome::kInconclusive, std::string("neither moved nor reached F_max: ") + buf);
}

void Program::Press(const ActionRequest& q, bool support) {
  HandContact c;
  if (!PalmContact(q, "no surface at the pose to press on", &c)) return;
  Tracker tr;
  tr.Begin(w_, c.body, c.point);
  const double force = support ? lim_.support_share * lim_.weight * kG : lim_.lean_force;
  r_->limit = force;
  const Eigen::Vector3d z = q.X_WE.R.col(2);
  const RigidPose from = h_->Pose(0);
  const double travel = lim_.support_yield + 0.05;
  bool reached = false;
  Move({0}, [&](int, double s) { RigidPose T = from; T.t += s * travel * z; return T; }, travel / opt_.act_speed,
       [&] { return reached = -Force(0).dot(z) >= force; });
  if (aborted_) return;
  if (reached)
    for (int k = Steps(opt_.settle_time); k > 0; --k)
      if (!Step()) return;
  h_->Contacts(0, &cs_);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (const auto& k : cs_)
    if (k.part == 0) n += k.force.norm() * k.normal;
  r_->normal = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : n;
  r_->yield = tr.Delta().norm();
  r_->displacement = r_->yield;
  const double up = std::acos(std::clamp(r_->normal.dot(kUp), -1.0, 1.0));
  const double off = support ? up : std::fabs(up - M_PI / 2);
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s yields %.1f mm at %.0f N (need %.0f N), normal %.0f deg from %s", BodyName(c.body).c_str(),
                1000 * r_->yield, -Force(0).dot(z), force, off * 180 / M_PI, support ? "up" : "horizontal");
  const bool ok = reached && r_->yield < lim_.support_yield && off <= lim_.normal_tolerance;
  Decide(ok ? Outcome::kConfirmed : Outcome::kRefuted, buf);
}

void Program::Hold(const ActionRequest& q, int target) {
  if (!Grasp(0, q.X_WE, target)) return;
  const Eigen::Vector3d z = q.X_WE.R.col(2);
  const RigidPose from = h_->Pose(0);
  r_->limit = lim_.hold_pull;
  const double back = 0.03;
  bool resisted = false;
  Move({0}, [&](int, double s) { RigidPose T = from; T.t -= s * back * z; return T; }, back / opt_.act_speed,
       [&] { return (resisted = Force(0).dot(z) >= lim_.hold_pull) || !Holding(0, target); });
  if (aborted_) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "both fingers on %s; pulled back with %.1f N (test %.0f N)", BodyName(target).c_str(),
                std::max(0.0, Force(0).dot(z)), lim_.hold_pull);
  if (!Holding(0, target)) return Decide(Outcome::kRefuted, BodyName(target) + " slipped out of the hand under the pull");
  // Hold = G-Prismatic ∧ Fixed: what follows the hand without resisting is no hold.
  if (q.type == ActionType::kHold && !resisted)
    return Decide(Outcome::kRefuted, BodyName(target) + " follows the hand: graspable, but nothing to hold on to");
  Decide(Outcome::kConfirmed, buf);
}

void Program::Lift(const ActionRequest& q, const std::vector<int>& hands, const std::vector<RigidPose>& X,
                   int target) {
  for (std::size_t k = 0; k < hands.size(); ++k)
    if (!Grasp(hands[k], X[k], target)) return;
  Tracker tr;
  tr.Begin(w_, target, X[0].t);
  const double payload = lim_.payload * static_cast<double>(hands.size()) * kG;
  r_->limit = payload;
  std::vector<RigidPose> from;
  for (int i : hands) from.push_back(h_->Pose(i));
  bool heavy = false;
  double tare = 0;  // the wrist sensor is zeroed after the grasp
  for (int i : hands) tare -= Force(i).dot(kUp);
  Move(hands, [&](int i, double s) { RigidPose T = from[static_cast<std::size_t>(i)]; T.t += s * lim_.lift_height * kUp; return T; },
       lim_.lift_height / opt_.act_speed, [&] {
         double down = -tare;
         for (int i : hands) down -= Force(i).dot(kUp);
         return heavy = down > payload;
       });
  if (aborted_) return;
  r_->displacement = tr.Delta().dot(kUp);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s rose %.1f cm of %.1f cm, wrist force up to %.0f N (payload %.0f N)",
                BodyName(target).c_str(), 100 * r_->displacement, 100 * lim_.lift_height, r_->max_force, payload);
  if (heavy) return Decide(Outcome::kRefuted, std::string("heavier than the payload: ") + buf);
  Decide(r_->displacement >= lim_.lift_height / 2 ? Outcome::kConfirmed : Outcome::kRefuted, buf);
}

void Program::Pull(const ActionRequest& q, int target) {
  if (!Grasp(0, q.X_WE, target)) return;
  Tracker tr;
  tr.Begin(w_, target, q.X_WE.t);
  const Eigen::Vector3d z = q.X_WE.R.col(2);
  const RigidPose from = h_->Pose(0);
  r_->limit = lim_.pull_force;
  bool reached = false;
  Move({0}, [&](int, double s) { RigidPose T = from; T.t -= s * lim_.pull_distance * z; return T; },
       lim_.pull_distance / opt_.act_speed, [&] { return reached = Force(0).dot(z) >= lim_.pull_force; });
  if (aborted_) return;
  r_->displacement = -tr.Delta().dot(z);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s followed %.1f cm of %.1f cm at up to %.0f N (F_max %.0f N)", BodyName(target).c_str(),
                100 * r_->displacement, 100 * lim_.pull_distance, r_->max_force, lim_.pull_force);
  const bool ok = !reached && r_->displacement >= lim_.pull_distance / 2 && Holding(0, target);
  Decide(ok ? Outcome::kConfirmed : Outcome::kRefuted, buf);
}

void Program::Turn(const ActionRequest& q, const std::vector<int>& hands, const std::vector<RigidPose>& X,
                   int target) {
  for (std::size_t k = 0; k < hands.size(); ++k)
    if (!Grasp(hands[k], X[k], target)) return;
  Tracker tr;
  tr.Begin(w_, target, X[0].t);
  const Eigen::Vector3d axis = q.axis.normalized();
  r_->limit = lim_.turn_force;
  std::vector<RigidPose> from;
  for (int i : hands) from.push_back(h_->Pose(i));
  bool reached = false;
  Move(hands,
       [&](int i, double s) {
         const Eigen::Matrix3d Rz = Eigen::AngleAxisd(s * lim_.turn_angle, axis).toRotationMatrix();
         RigidPose T = from[static_cast<std::size_t>(i)];
         T.t = q.center + Rz * (T.t - q.center);
         T.R = Rz * T.R;
         return T;
       },
       lim_.turn_angle / opt_.turn_speed, [&] {
         for (int i : hands) reached = reached || Force(i).norm() >= lim_.turn_force;
         return reached;
       });
  if (aborted_) return;
  r_->rotation = tr.Rotation();
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s turned %.1f deg of %.1f deg at up to %.0f N (F_max %.0f N)", BodyName(target).c_str(),
                r_->rotation * 180 / M_PI, lim_.turn_angle * 180 / M_PI, r_->max_force, lim_.turn_force);
  Decide(r_->rotation >= lim_.turn_angle / 2 ? Outcome::kConfirmed : Outcome::kRefuted, buf);
}

void Program::Run(const ActionRequest& q) {
  const int target = TargetAt(q.X_WE);
  const int target2 = IsBimanual(q.type) ? TargetAt(q.X_WE2) : target;
  r_->target = target < 0 ? "" : BodyName(target);
  const bool grasps = q.type != ActionType::kPush && q.type != ActionType::kSupport && q.type != ActionType::kLean;
  if (grasps && (target < 0 || target2 < 0)) {
    Decide(Outcome::kRefuted, "no opposed surfaces: nothing within 3 cm of the pose along its grasp direction");
  } else if (grasps && target != target2) {
    Decide(Outcome::kRefuted, "the two poses are on different bodies (" + BodyName(target) + ", " + BodyName(target2) + ")");
  } else {
    switch (q.type) {
      case ActionType::kPush: Push(q); break;
      case ActionType::kSupport: Press(q, true); break;
      case ActionType::kLean: Press(q, false); break;
      case ActionType::kGrasp:
      case ActionType::kHold: Hold(q, target); break;
      case ActionType::kLift: Lift(q, {0}, {q.X_WE}, target); break;
      case ActionType::kBiLift: Lift(q, {0, 1}, {q.X_WE, q.X_WE2}, target); break;
      case ActionType::kPull: Pull(q, target); break;
      case ActionType::kTurn: Turn(q, {0}, {q.X_WE}, target); break;
      case ActionType::kBiTurn: Turn(q, {0, 1}, {q.X_WE, q.X_WE2}, target); break;
    }
  }
  for (int b : touched_) r_->touched.push_back(BodyName(b));
  r_->sim_time = w_->data()->time - t0_;
}

}  // namespace

std::string_view ToString(ActionType a) {
  for (const auto& e : kActions)
    if (e.type == a) return e.name;
  return "?";
}
std::string_view ToString(Outcome o) {
  switch (o) {
    case Outcome::kConfirmed: return "confirmed";
    case Outcome::kRefuted: return "refuted";
    case Outcome::kInconclusive: return "inconclusive";
  }
  return "?";
}
bool IsBimanual(ActionType a) { return a == ActionType::kBiLift || a == ActionType::kBiTurn; }

Result<ActionType> ActionForAffordance(std::string_view affordance) {
  std::string have;
  for (const auto& e : kActions) {
    if (affordance == e.affordance) return e.type;
    have += (have.empty() ? "" : ", ") + std::string(e.affordance);
  }
  return Fail("affordance '", affordance, "' has no validation action (have: ", have, ")");
}

Status CheckPrimitiveType(ActionType a, const geometry::Primitive& p) {
  const bool sphere = p.type() == geometry::PrimitiveType::kSphere;
  if ((a == ActionType::kTurn || a == ActionType::kBiTurn) && sphere)
    return Fail(ToString(a), " needs a plane or a cylinder (an axis to turn about); primitive ", p.id, " is a sphere");
  if ((a == ActionType::kSupport || a == ActionType::kLean) && sphere)
    return Fail(ToString(a), " needs a plane or a cylinder (a flat palm contact); primitive ", p.id, " is a sphere");
  return {};
}

void TurnAxis(const geometry::Primitive& p, Eigen::Vector3d* axis, Eigen::Vector3d* center) {
  if (const auto* c = p.cylinder()) {
    *axis = c->axis;
    *center = c->point;
  } else if (const auto* pl = p.plane()) {
    *axis = pl->normal;
    *center = p.box.center;
  } else {
    *axis = Eigen::Vector3d::UnitZ();
    *center = p.sphere()->center;
  }
}

Status ActionOptions::Validate() const {
  const double v[] = {approach_speed, act_speed,   turn_speed, touch_force, reach_tolerance,
                      close_time,     settle_time, max_time,   force_filter};
  const char* n[] = {"approach_speed", "act_speed",   "turn_speed", "touch_force", "reach_tolerance",
                     "close_time",     "settle_time", "max_time",   "force_filter"};
  for (int k = 0; k < 9; ++k)
    if (!std::isfinite(v[k]) || v[k] <= 0) return Fail("action options: ", n[k], ": expected a positive number, got ", v[k]);
  return hands.Validate();
}

Result<ActionRunner> ActionRunner::Create(World* world, const hierarchy::Embodiment& robot, const ActionOptions& options) {
  if (auto s = options.Validate(); !s) return s.error();
  auto h = Hands::Attach(world, robot, options.hands);
  if (!h) return h.error();
  for (int i = 0; i < h->count(); ++i) h->Park(i);
  return ActionRunner(world, std::move(*h), robot.actions, options);
}

Result<ActionResult> ActionRunner::Run(const ActionRequest& request) {
  if (IsBimanual(request.type) && hands_.count() < 2)
    return Fail(ToString(request.type), " needs two hands; the world was compiled with one");
  const auto t0 = std::chrono::steady_clock::now();
  const Snapshot before = world_->Save();
  std::vector<RigidPose> poses;
  for (const auto& b : world_->bodies()) poses.push_back(world_->BodyPose(b.id));
  ActionResult r;
  r.type = request.type;
  Program(world_, &hands_, limits_, options_, &r).Run(request);
  for (const auto& b : world_->bodies()) {
    if (b.id == 0 || b.own) continue;
    const RigidPose X = world_->BodyPose(b.id), &X0 = poses[static_cast<std::size_t>(b.id)];
    if ((X.t - X0.t).norm() > 1e-3 || Angle(X0.R.transpose() * X.R) > 0.01) r.moved.push_back(b.name);
  }
  if (request.keep_effect) {
    for (int i = 0; i < hands_.count(); ++i) hands_.Park(i);
    world_->Forward();
  } else {
    world_->Restore(before);
  }
  r.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string ActionResult::ToJson() const {
  nlohmann::json j;
  j["action"] = std::string(sim::ToString(type));
  j["outcome"] = std::string(sim::ToString(outcome));
  j["reason"] = reason;
  j["target"] = target;
  j["touched"] = touched;
  j["moved"] = moved;
  j["max_force"] = max_force;
  j["limit"] = limit;
  j["displacement"] = displacement;
  j["rotation"] = rotation;
  j["yield"] = yield;
  j["normal"] = {normal.x(), normal.y(), normal.z()};
  j["sim_time"] = sim_time;
  j["steps"] = steps;
  j["wall_ms"] = wall_ms;
  return j.dump();
}

}  // namespace afford::sim
