// The validation actions of actions.h: one control program per action on the
// hands of hands.h, on the motion toolkit of motion.h (approach, grasp,
// guarded motion; shared with the programs of program.cc).
#include "afford/sim/actions.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

#include <nlohmann/json.hpp>

#include "motion.h"

namespace afford::sim {
namespace {

using internal::Motion;
using internal::Tracker;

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

// One run of one action: the per-action programs on the motion toolkit.
class Program {
 public:
  Program(World* w, Hands* h, const hierarchy::ActionLimits& l, const ActionOptions& o, ActionResult* r)
      : w_(w), h_(h), lim_(l), opt_(o), r_(r), m_(w, h, l, o, o.max_time) {
    m_.on_abort = [this](const std::string& why) {
      r_->stopped = m_.stopped();
      Decide(Outcome::kInconclusive, why);
    };
  }

  void Run(const ActionRequest& q);

 private:
  using Approach = Motion::Approach;

  void Decide(Outcome o, const std::string& why) {
    if (decided_) return;
    decided_ = true;
    r_->outcome = o;
    r_->reason = why;
  }
  // Approach with open fingers and close them at X on `target`. False with
  // the outcome decided (refuted: the hand does not fit / no opposed surfaces).
  bool Grasp(int i, const RigidPose& X, int target) {
    std::string why;
    if (m_.Grasp(i, X, &why) && m_.CheckFingers(i, target, &why)) return true;
    if (!why.empty()) Decide(Outcome::kRefuted, why);
    return false;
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
  Motion m_;
  bool decided_ = false;
  std::vector<HandContact> cs_;
};

bool Program::PalmContact(const ActionRequest& q, const char* nothing, HandContact* c) {
  const Approach a = m_.ApproachTo(0, q.X_WE, lim_.approach_distance, false, 0.01, c);
  if (a == Approach::kAborted) return false;
  if (a == Approach::kBlocked) {
    Decide(Outcome::kInconclusive, "collision while approaching: " + m_.Blocked(*c, q.X_WE));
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
  m_.Move({0}, [&](int, double s) { RigidPose T = from; T.t += s * travel * z; return T; }, travel / opt_.act_speed,
       [&] {
         r_->displacement = tr.Delta().norm();
         reached = -m_.Force(0).dot(z) >= lim_.push_force;
         return r_->displacement >= lim_.push_distance || reached;
       });
  if (m_.aborted()) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s moved %.1f cm at up to %.0f N (F_max %.0f N)", m_.BodyName(c.body).c_str(),
                100 * r_->displacement, m_.max_force(), lim_.push_force);
  if (r_->displacement >= lim_.push_distance) return Decide(Outcome::kConfirmed, buf);
  if (reached) return Decide(Outcome::kRefuted, buf);
  Decide(Outcome::kInconclusive, std::string("neither moved nor reached F_max: ") + buf);
}

void Program::Press(const ActionRequest& q, bool support) {
  HandContact c;
  if (!PalmContact(q, "no surface at the pose to press on", &c)) return;
  Tracker tr;
  tr.Begin(w_, c.body, c.point);
  const double force = support ? lim_.support_share * lim_.weight * kGravity : lim_.lean_force;
  r_->limit = force;
  const Eigen::Vector3d z = q.X_WE.R.col(2);
  const RigidPose from = h_->Pose(0);
  const double travel = lim_.support_yield + 0.05;
  // Press until the force is reached, then hold still for settle_time: a
  // surface that bears it keeps pushing back (reached); one that gives way
  // (a free door leaf: the force was the spike of setting it in motion)
  // lets go, and the press goes on over the rest of the travel.
  bool reached = false;
  double done = 0;  // travel so far (m)
  while (!reached && done < travel - 1e-9) {
    bool hit = false;
    const double start = done;
    m_.Move({0}, [&](int, double s) { RigidPose T = from; T.t += (start + s * (travel - start)) * z; return T; },
            (travel - start) / opt_.act_speed, [&] { return hit = -m_.Force(0).dot(z) >= force; });
    if (m_.aborted()) return;
    done = std::clamp((h_->Pose(0).t - from.t).dot(z), start + 1e-4, travel);
    if (!hit) break;
    double held = force;
    for (int k = m_.Steps(opt_.settle_time); k > 0; --k) {
      if (!m_.Step()) return;
      held = std::min(held, -m_.Force(0).dot(z));
    }
    reached = held >= 0.5 * force;
  }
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
  std::snprintf(buf, sizeof buf, "%s yields %.1f mm at %.0f N (need %.0f N), normal %.0f deg from %s", m_.BodyName(c.body).c_str(),
                1000 * r_->yield, -m_.Force(0).dot(z), force, off * 180 / M_PI, support ? "up" : "horizontal");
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
  m_.Move({0}, [&](int, double s) { RigidPose T = from; T.t -= s * back * z; return T; }, back / opt_.act_speed,
       [&] { return (resisted = m_.Force(0).dot(z) >= lim_.hold_pull) || !m_.Holding(0, target); });
  if (m_.aborted()) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "both fingers on %s; pulled back with %.1f N (test %.0f N)", m_.BodyName(target).c_str(),
                std::max(0.0, m_.Force(0).dot(z)), lim_.hold_pull);
  if (!m_.Holding(0, target)) return Decide(Outcome::kRefuted, m_.BodyName(target) + " slipped out of the hand under the pull");
  // Hold = G-Prismatic ∧ Fixed: what follows the hand without resisting is no hold.
  if (q.type == ActionType::kHold && !resisted)
    return Decide(Outcome::kRefuted, m_.BodyName(target) + " follows the hand: graspable, but nothing to hold on to");
  Decide(Outcome::kConfirmed, buf);
}

void Program::Lift(const ActionRequest& q, const std::vector<int>& hands, const std::vector<RigidPose>& X,
                   int target) {
  for (std::size_t k = 0; k < hands.size(); ++k)
    if (!Grasp(hands[k], X[k], target)) return;
  Tracker tr;
  tr.Begin(w_, target, X[0].t);
  const double payload = lim_.payload * static_cast<double>(hands.size()) * kGravity;
  r_->limit = payload;
  std::vector<RigidPose> from;
  for (int i : hands) from.push_back(h_->Pose(i));
  bool heavy = false;
  double tare = 0;  // the wrist sensor is zeroed after the grasp
  for (int i : hands) tare -= m_.Force(i).dot(kUp);
  m_.Move(hands, [&](int i, double s) { RigidPose T = from[static_cast<std::size_t>(i)]; T.t += s * lim_.lift_height * kUp; return T; },
       lim_.lift_height / opt_.act_speed, [&] {
         double down = -tare;
         for (int i : hands) down -= m_.Force(i).dot(kUp);
         return heavy = down > payload;
       });
  if (m_.aborted()) return;
  r_->displacement = tr.Delta().dot(kUp);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s rose %.1f cm of %.1f cm, wrist force up to %.0f N (payload %.0f N)",
                m_.BodyName(target).c_str(), 100 * r_->displacement, 100 * lim_.lift_height, m_.max_force(), payload);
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
  m_.Move({0}, [&](int, double s) { RigidPose T = from; T.t -= s * lim_.pull_distance * z; return T; },
       lim_.pull_distance / opt_.act_speed, [&] { return reached = m_.Force(0).dot(z) >= lim_.pull_force; });
  if (m_.aborted()) return;
  r_->displacement = -tr.Delta().dot(z);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s followed %.1f cm of %.1f cm at up to %.0f N (F_max %.0f N)", m_.BodyName(target).c_str(),
                100 * r_->displacement, 100 * lim_.pull_distance, m_.max_force(), lim_.pull_force);
  const bool ok = !reached && r_->displacement >= lim_.pull_distance / 2 && m_.Holding(0, target);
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
  m_.Move(hands,
       [&](int i, double s) {
         const Eigen::Matrix3d Rz = Eigen::AngleAxisd(s * lim_.turn_angle, axis).toRotationMatrix();
         RigidPose T = from[static_cast<std::size_t>(i)];
         T.t = q.center + Rz * (T.t - q.center);
         T.R = Rz * T.R;
         return T;
       },
       lim_.turn_angle / opt_.turn_speed, [&] {
         for (int i : hands) reached = reached || m_.Force(i).norm() >= lim_.turn_force;
         return reached;
       });
  if (m_.aborted()) return;
  r_->rotation = tr.Rotation();
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s turned %.1f deg of %.1f deg at up to %.0f N (F_max %.0f N)", m_.BodyName(target).c_str(),
                r_->rotation * 180 / M_PI, lim_.turn_angle * 180 / M_PI, m_.max_force(), lim_.turn_force);
  Decide(r_->rotation >= lim_.turn_angle / 2 ? Outcome::kConfirmed : Outcome::kRefuted, buf);
}

void Program::Run(const ActionRequest& q) {
  const int target = m_.TargetAt(q.X_WE);
  const int target2 = IsBimanual(q.type) ? m_.TargetAt(q.X_WE2) : target;
  r_->target = target < 0 ? "" : m_.BodyName(target);
  const bool grasps = q.type != ActionType::kPush && q.type != ActionType::kSupport && q.type != ActionType::kLean;
  if (grasps && (target < 0 || target2 < 0)) {
    Decide(Outcome::kRefuted, "no opposed surfaces: nothing within 3 cm of the pose along its grasp direction");
  } else if (grasps && target != target2) {
    Decide(Outcome::kRefuted, "the two poses are on different bodies (" + m_.BodyName(target) + ", " + m_.BodyName(target2) + ")");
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
  m_.Report(r_);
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
  const double v[] = {approach_speed, act_speed,   turn_speed, touch_force,    reach_tolerance, close_time,
                      settle_time,    max_time,    force_filter, comply_damping, comply_reaim};
  const char* n[] = {"approach_speed", "act_speed",   "turn_speed",   "touch_force",    "reach_tolerance", "close_time",
                     "settle_time",    "max_time",    "force_filter", "comply_damping", "comply_reaim"};
  for (int k = 0; k < 11; ++k)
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
  const std::vector<RigidPose> poses = internal::BodyPoses(*world_);
  ActionResult r;
  r.type = request.type;
  Program(world_, &hands_, limits_, options_, &r).Run(request);
  r.moved = internal::MovedBodies(*world_, poses);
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
  if (stopped) j["stopped"] = true;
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
