// The phase interpreter of program.h: each phase a short guarded motion of
// the hands on the motion toolkit of motion.h (shared with the validation
// actions), the target body tracked throughout.
#include "afford/sim/program.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include <nlohmann/json.hpp>

#include "motion.h"

namespace afford::sim {
namespace {

using internal::Motion;
using internal::Tracker;

constexpr std::pair<PhaseType, const char*> kPhases[] = {
    {PhaseType::kApproach, "approach"}, {PhaseType::kContact, "contact"}, {PhaseType::kClose, "close"},
    {PhaseType::kOpen, "open"},         {PhaseType::kMove, "move"},       {PhaseType::kRotate, "rotate"},
    {PhaseType::kHold, "hold"},         {PhaseType::kRelease, "release"}, {PhaseType::kRetreat, "retreat"}};
constexpr std::pair<Direction, const char*> kDirections[] = {
    {Direction::kGrasp, "grasp"},     {Direction::kBack, "back"},   {Direction::kUp, "up"},
    {Direction::kDown, "down"},       {Direction::kForward, "forward"}, {Direction::kAside, "aside"},
    {Direction::kVector, "vector"}};

template <class E, std::size_t N>
Result<E> FromString(const std::pair<E, const char*> (&table)[N], std::string_view s, const char* what) {
  std::string have;
  for (const auto& [e, name] : table) {
    if (s == name) return e;
    have += (have.empty() ? "" : ", ") + std::string(name);
  }
  return Fail(what, " '", s, "' is not in the vocabulary (", have, ")");
}

std::string Cm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f cm", 100 * m);
  return buf;
}

// The approach and contact distance when the phase gives none.
double OrDefault(double distance, const hierarchy::ActionLimits& lim) {
  return distance > 0 ? distance : lim.approach_distance;
}

// Hands a phase acts on: Phase::hands, or every hand of the request that
// has not retreated.
std::vector<int> HandsOf(const Phase& p, int poses, const std::vector<bool>& retreated) {
  if (!p.hands.empty()) {
    std::vector<int> h = p.hands;
    std::sort(h.begin(), h.end());
    h.erase(std::unique(h.begin(), h.end()), h.end());
    return h;
  }
  std::vector<int> h;
  for (int i = 0; i < poses; ++i)
    if (!retreated[static_cast<std::size_t>(i)]) h.push_back(i);
  return h;
}

// Nominal simulated duration of a phase (s) — the program's time budget is
// their sum plus ActionOptions::max_time.
double Nominal(const Phase& p, std::size_t hands, const hierarchy::ActionLimits& lim, const ActionOptions& o) {
  switch (p.type) {
    case PhaseType::kApproach: return double(hands) * (OrDefault(p.distance, lim) + 0.01) / o.approach_speed;
    case PhaseType::kContact: return OrDefault(p.distance, lim) / o.act_speed + o.settle_time;
    case PhaseType::kClose:
    case PhaseType::kOpen: return o.close_time;
    case PhaseType::kMove: return p.distance / o.act_speed + o.settle_time;
    case PhaseType::kRotate: return std::fabs(p.angle) / o.turn_speed + o.settle_time;
    case PhaseType::kHold: return p.duration + o.settle_time;
    case PhaseType::kRelease: return o.close_time + o.settle_time;
    case PhaseType::kRetreat: return OrDefault(p.distance, lim) / o.approach_speed + o.settle_time;
  }
  return 0;
}

// Checks a request before anything is simulated.
Status CheckRequest(const ProgramRequest& q, int hands) {
  const int n = static_cast<int>(q.poses.size());
  if (q.phases.empty()) return Fail("program: no phases");
  if (n < 1 || n > 2) return Fail("program: expected 1 or 2 poses (one per hand), got ", n);
  if (n > hands) return Fail("program: ", n, " poses, but the world was compiled with ", hands, " hand");
  std::vector<bool> approached(2, false), retreated(2, false);
  for (std::size_t k = 0; k < q.phases.size(); ++k) {
    const Phase& p = q.phases[k];
    const std::string at = "program: phase " + std::to_string(k) + " " + std::string(ToString(p.type)) + ": ";
    for (int i : p.hands)
      if (i < 0 || i >= n) return Fail(at, "hand ", i, ", but the request has ", n, " pose", n == 1 ? "" : "s");
    const std::pair<const char*, double> values[] = {
        {"distance", p.distance}, {"force", p.force}, {"duration", p.duration}};
    for (const auto& [name, v] : values)
      if (!std::isfinite(v) || v < 0) return Fail(at, name, ": expected a number >= 0, got ", v);
    if (!std::isfinite(p.angle)) return Fail(at, "angle: expected a finite number, got ", p.angle);
    if (p.type == PhaseType::kContact && p.force <= 0) return Fail(at, "force: expected the press force > 0");
    if (p.type == PhaseType::kMove && p.direction == Direction::kVector &&
        !(std::fabs(p.vector.norm() - 1) < 1e-6))
      return Fail(at, "vector: expected a unit vector, its norm is ", p.vector.norm());
    if (p.type == PhaseType::kRotate && !(std::fabs(q.axis.norm() - 1) < 1e-6))
      return Fail(at, "the request's axis: expected a unit vector, its norm is ", q.axis.norm());
    const std::vector<int> h = HandsOf(p, n, retreated);
    if (h.empty()) return Fail(at, "acts on no hand (every hand has retreated)");
    for (int i : h) {
      const auto u = static_cast<std::size_t>(i);
      if (retreated[u]) return Fail(at, "hand ", i, " retreated before");
      if (!approached[u] && p.type != PhaseType::kApproach) return Fail(at, "hand ", i, " has not approached");
      approached[u] = approached[u] || p.type == PhaseType::kApproach;
      retreated[u] = p.type == PhaseType::kRetreat;
    }
  }
  return {};
}

// qpos address and value of each hinge/slide joint of the body that body b
// is welded to (b itself, or the drawer its handle is fixed on); none for
// bodies welded to the world.
std::vector<std::pair<int, double>> WeldJoints(const World& w, int b) {
  const mjModel* m = w.model();
  const int weld = m->body_weldid[b];
  std::vector<std::pair<int, double>> joints;
  for (int j = 0; j < m->njnt; ++j)
    if (weld > 0 && m->jnt_bodyid[j] == weld && (m->jnt_type[j] == mjJNT_HINGE || m->jnt_type[j] == mjJNT_SLIDE))
      joints.emplace_back(m->jnt_qposadr[j], w.data()->qpos[m->jnt_qposadr[j]]);
  return joints;
}

// One run of one program.
class Interpreter {
 public:
  Interpreter(World* w, Hands* h, const hierarchy::ActionLimits& l, const ActionOptions& o, const ProgramRequest& q,
              ProgramResult* r, double budget)
      : w_(w), h_(h), lim_(l), opt_(o), q_(q), r_(r), m_(w, h, l, o, budget),
        n_(static_cast<int>(q.poses.size())), grasping_(2, false), retreated_(2, false) {
    m_.on_abort = [this](const std::string& why) {
      r_->unstable = true;
      r_->stopped = m_.stopped();
      note_ = why;
    };
  }
  void Run();

 private:
  // Each phase: true when it ran to its end; else note_ says why (or the
  // run aborted). On success note_ is the log line.
  bool Approach(const Phase& p, const std::vector<int>& hands);
  bool Contact(const Phase& p, const std::vector<int>& hands);
  bool Close(const std::vector<int>& hands);
  bool Open(const std::vector<int>& hands, bool release);
  bool MoveAlong(const Phase& p, const std::vector<int>& hands);
  bool Rotate(const Phase& p, const std::vector<int>& hands);
  bool Hold(const Phase& p, const std::vector<int>& hands);
  bool Retreat(const Phase& p, const std::vector<int>& hands);
  bool RunPhase(const Phase& p, const std::vector<int>& hands);

  // Moves `hands` along path over `seconds` with the force limit `force`
  // (N, 0: none) and, for hands holding the target, the slip check. False
  // with note_ set (or aborted); progress() in `unit` goes into the note.
  bool Guarded(const std::vector<int>& hands, const std::function<RigidPose(int, double)>& path, double seconds,
               double force, const std::function<double()>& progress, const char* unit);
  bool Fail(std::string why) {
    note_ = std::move(why);
    return false;
  }
  // The phase's log line `summary`; on failure after the reason in note_.
  bool Finish(bool ok, const std::string& summary) {
    if (!ok) return Fail(note_ + " (" + summary + ")");
    note_ = summary;
    return true;
  }
  // The hands' targets now (indexed by hand; others default).
  std::vector<RigidPose> Targets(const std::vector<int>& hands) const {
    std::vector<RigidPose> T(2);
    for (int i : hands) T[static_cast<std::size_t>(i)] = h_->Target(i);
    return T;
  }
  Eigen::Vector3d DirectionOf(const Phase& p, int i) const;
  bool Touching();  // a hand that has not retreated touches the target
  std::string Target() const { return m_.BodyName(target_); }

  World* w_;
  Hands* h_;
  const hierarchy::ActionLimits& lim_;
  const ActionOptions& opt_;
  const ProgramRequest& q_;
  ProgramResult* r_;
  Motion m_;
  int n_;
  int target_ = -1;
  RigidPose X0_;                                // the target's pose when it became the target
  std::vector<std::pair<int, double>> joints_;  // its welded hinge/slide joints: (qpos address, start)
  // Makes `body` the tracked target (its origin, joints and rise from now).
  void Track(int body);
  std::vector<bool> grasping_, retreated_;
  std::vector<HandContact> cs_;
  std::string note_;
};

Eigen::Vector3d Horizontal(Eigen::Vector3d v) {
  v.z() = 0;
  return v.norm() > 1e-9 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::UnitX();
}

Eigen::Vector3d Interpreter::DirectionOf(const Phase& p, int i) const {
  const Eigen::Vector3d z = h_->Target(i).R.col(2);
  switch (p.direction) {
    case Direction::kGrasp: return z;
    case Direction::kBack: return -z;
    case Direction::kUp: return Eigen::Vector3d::UnitZ();
    case Direction::kDown: return -Eigen::Vector3d::UnitZ();
    case Direction::kForward: return Horizontal(q_.path.value_or(q_.base).R.col(0));
    case Direction::kAside: return AsideDirection(q_.path.value_or(q_.base), q_.center);
    case Direction::kVector: return p.vector;
  }
  return z;
}

bool Interpreter::Approach(const Phase& p, const std::vector<int>& hands) {
  std::string touched;
  for (int i : hands) {
    const RigidPose& X = q_.poses[static_cast<std::size_t>(i)];
    HandContact c;
    const auto a = m_.ApproachTo(i, X, OrDefault(p.distance, lim_), p.fingers, 0.01, &c);
    grasping_[static_cast<std::size_t>(i)] = false;
    if (a == Motion::Approach::kAborted) return false;
    const std::string hand = "hand " + std::to_string(i);
    if (a == Motion::Approach::kBlocked) {
      r_->blocked = true;
      return Fail(hand + " is blocked: it meets " + m_.Blocked(c, X));
    }
    if (a == Motion::Approach::kNothing) return Fail(hand + " finds nothing within 1 cm beyond its pose");
    // No body along z at the first pose (a perceived pose a little off the
    // surface): the body the first hand touched is the target.
    if (target_ < 0 && i == 0 && c.body > 0) Track(c.body);
    touched += (touched.empty() ? "" : "; ") + hand + " touches " + m_.BodyName(c.body) + " " +
               Cm((h_->Pose(i).t - X.t).dot(X.R.col(2))) + " from the pose";
  }
  note_ = touched;
  return true;
}

bool Interpreter::Contact(const Phase& p, const std::vector<int>& hands) {
  const double travel = OrDefault(p.distance, lim_);
  const std::vector<RigidPose> from = Targets(hands);
  std::vector<RigidPose> frozen(2);
  std::vector<bool> reached(2, false);
  auto pressing = [&](int i) { return -m_.Force(i).dot(from[static_cast<std::size_t>(i)].R.col(2)); };
  m_.Move(hands,
          [&](int i, double s) {
            const auto u = static_cast<std::size_t>(i);
            if (reached[u]) return frozen[u];
            RigidPose T = from[u];
            T.t += s * travel * T.R.col(2);
            return T;
          },
          travel / opt_.act_speed, [&] {
            bool all = true;
            for (int i : hands) {
              const auto u = static_cast<std::size_t>(i);
              if (!reached[u] && pressing(i) >= p.force) {
                reached[u] = true;
                frozen[u] = h_->Target(i);
              }
              all = all && reached[u];
            }
            return all;
          });
  if (m_.aborted()) return false;
  const int i = hands[0];
  const RigidPose& X = from[static_cast<std::size_t>(i)];
  char buf[160];
  std::snprintf(buf, sizeof buf, "hand %d pressed %.1f N of %.1f N after %s", i, pressing(i), p.force,
                Cm((h_->Pose(i).t - X.t).dot(X.R.col(2))).c_str());
  for (int k : hands)
    if (!reached[static_cast<std::size_t>(k)]) return Fail(std::string(buf) + ": the force was not reached");
  note_ = buf;
  return true;
}

bool Interpreter::Close(const std::vector<int>& hands) {
  r_->grasped = false;
  if (target_ < 0) return Fail("no target body at the first pose to close on");
  std::vector<Eigen::Vector3d> z;
  for (int i : hands) z.push_back(h_->Target(i).R.col(2));
  if (!m_.Close(hands, z)) return false;
  std::string why;
  for (int i : hands)
    if (!m_.CheckFingers(i, target_, &why)) return Fail("hand " + std::to_string(i) + ": " + why);
  for (int i : hands) grasping_[static_cast<std::size_t>(i)] = true;
  r_->grasped = true;
  note_ = "both fingers on " + Target() + " (gap " + Cm(h_->FingerGap(hands[0])) + ")";
  return true;
}

bool Interpreter::Open(const std::vector<int>& hands, bool release) {
  for (int i : hands) {
    h_->CloseFingers(i, false);
    grasping_[static_cast<std::size_t>(i)] = false;
  }
  const double seconds = opt_.close_time + (release ? opt_.settle_time : 0);
  for (int k = m_.Steps(seconds); k > 0; --k)
    if (!m_.Step()) return false;
  note_ = "fingers open (gap " + Cm(h_->FingerGap(hands[0])) + ")";
  return true;
}

bool Interpreter::Guarded(const std::vector<int>& hands, const std::function<RigidPose(int, double)>& path,
                          double seconds, double force, const std::function<double()>& progress, const char* unit) {
  // A held target has slipped out when a finger has lost it for settle_time
  // (contacts flicker for a step where a finger passes from one geom of the
  // target to the next: a valve rim of capsules).
  bool limit = false, slipped = false;
  int lost[2] = {0, 0};
  const int patience = m_.Steps(opt_.settle_time);
  m_.Move(hands, path, seconds, [&] {
    for (int i : hands) {
      limit = limit || (force > 0 && m_.Force(i).norm() > force);
      const bool held = !grasping_[static_cast<std::size_t>(i)] || m_.Holding(i, target_);
      lost[i] = held ? 0 : lost[i] + 1;
      slipped = slipped || lost[i] >= patience;
    }
    return limit || slipped;
  });
  if (m_.aborted()) return false;
  char buf[160];
  if (limit) {
    std::snprintf(buf, sizeof buf, "force limit %.0f N reached after %.1f %s", force, progress(), unit);
    return Fail(buf);
  }
  if (slipped) {
    std::snprintf(buf, sizeof buf, "%s slipped out of the hand after %.1f %s", Target().c_str(), progress(), unit);
    return Fail(buf);
  }
  return true;
}

// The targets of a compliant move (Phase::comply), one hand's state: each
// step the target advances along its direction d by the path's increment
// and yields across d with the wrist force (admittance: force /
// comply_damping); d is the direction of the hand's own measured motion
// over its last comply_reaim, as a rope towing a point that trails the hand
// by that length (a door's handle swings on its arc; a drawer's runs
// straight, and d stays). The hand turns with d, as the part it holds does.
struct Compliant {
  RigidPose from, T;
  Eigen::Vector3d d0, d, last, trail;
  double s = 0, path = 0;  // path fraction commanded; hand path travelled (m)
  void Begin(const RigidPose& X, const Eigen::Vector3d& dir, const Eigen::Vector3d& hand) {
    from = T = X;
    d0 = d = dir;
    last = trail = hand;
  }
  const RigidPose& Next(double s_now, double distance, const Eigen::Vector3d& hand, const Eigen::Vector3d& force,
                        double dt, const ActionOptions& o) {
    const double ds = (s_now - s) * distance;
    s = s_now;
    path += (hand - last).norm();
    last = hand;
    if (ds <= 0) return T;  // settling
    const Eigen::Vector3d rope = hand - trail;
    if (rope.norm() >= o.comply_reaim) {
      trail = hand - o.comply_reaim * rope.normalized();
      if (rope.normalized().dot(d0) > 0) d = rope.normalized();  // never back against the move
    }
    T.t += ds * d + dt / o.comply_damping * (force - force.dot(d) * d);
    T.R = Eigen::Quaterniond::FromTwoVectors(d0, d).toRotationMatrix() * from.R;
    return T;
  }
};

bool Interpreter::MoveAlong(const Phase& p, const std::vector<int>& hands) {
  const std::vector<RigidPose> from = Targets(hands);
  std::vector<Eigen::Vector3d> dir(2);
  for (int i : hands) dir[static_cast<std::size_t>(i)] = DirectionOf(p, i);
  const int i0 = hands[0];
  const Eigen::Vector3d d0 = dir[static_cast<std::size_t>(i0)];
  Tracker tr;
  if (target_ >= 0) tr.Begin(w_, target_, h_->Pose(i0).t);
  std::vector<Compliant> cm(2);
  const double dt = w_->model()->opt.timestep;
  for (int i : hands) {
    const auto u = static_cast<std::size_t>(i);
    cm[u].Begin(from[u], dir[u], h_->Pose(i).t);
  }
  // Progress: along the direction, or (complying) along the hand's path.
  auto hand = [&] {
    const auto u = static_cast<std::size_t>(i0);
    return 100 * (p.comply ? cm[u].path : (h_->Pose(i0).t - from[u].t).dot(d0));
  };
  const bool ok = Guarded(
      hands,
      [&](int i, double s) {
        const auto u = static_cast<std::size_t>(i);
        if (p.comply) return cm[u].Next(s, p.distance, h_->Pose(i).t, m_.Force(i), dt, opt_);
        RigidPose T = from[u];
        T.t += s * p.distance * dir[u];
        return T;
      },
      p.distance / opt_.act_speed, p.force, hand, "cm");
  if (m_.aborted()) return false;
  char buf[200];
  const double moved = target_ < 0 ? 0 : p.comply ? tr.Delta().norm() : tr.Delta().dot(d0);
  std::snprintf(buf, sizeof buf, "%s moved %s %s %s (hand %.1f cm), wrist force %.0f N",
                target_ < 0 ? "nothing" : Target().c_str(), Cm(moved).c_str(), p.comply ? "complying, from" : "along",
                std::string(ToString(p.direction)).c_str(), hand(), m_.Force(i0).norm());
  return Finish(ok, buf);
}

bool Interpreter::Rotate(const Phase& p, const std::vector<int>& hands) {
  const std::vector<RigidPose> from = Targets(hands);
  const int i0 = hands[0];
  Tracker tr;
  if (target_ >= 0) tr.Begin(w_, target_, h_->Pose(i0).t);
  auto turned = [&] {
    return 180 / M_PI * internal::Angle(from[static_cast<std::size_t>(i0)].R.transpose() * h_->Pose(i0).R);
  };
  const bool ok = Guarded(
      hands,
      [&](int i, double s) {
        const Eigen::Matrix3d Rz = Eigen::AngleAxisd(s * p.angle, q_.axis).toRotationMatrix();
        RigidPose T = from[static_cast<std::size_t>(i)];
        T.t = q_.center + Rz * (T.t - q_.center);
        T.R = Rz * T.R;
        return T;
      },
      std::fabs(p.angle) / opt_.turn_speed, p.force, turned, "deg");
  if (m_.aborted()) return false;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s turned %.1f deg of %.1f deg (hand %.1f deg), wrist force %.0f N",
                target_ < 0 ? "nothing" : Target().c_str(), target_ < 0 ? 0.0 : tr.Rotation() * 180 / M_PI,
                p.angle * 180 / M_PI, turned(), m_.Force(i0).norm());
  return Finish(ok, buf);
}

bool Interpreter::Hold(const Phase& p, const std::vector<int>& hands) {
  const std::vector<RigidPose> at = Targets(hands);
  const double t0 = m_.elapsed();
  if (!Guarded(hands, [&](int i, double) { return at[static_cast<std::size_t>(i)]; }, p.duration, 0,
               [&] { return m_.elapsed() - t0; }, "s"))
    return false;
  char buf[64];
  std::snprintf(buf, sizeof buf, "held %.2f s", p.duration);
  note_ = buf;
  return true;
}

bool Interpreter::Retreat(const Phase& p, const std::vector<int>& hands) {
  const double travel = OrDefault(p.distance, lim_);
  const std::vector<RigidPose> from = Targets(hands);
  if (!m_.Move(hands,
               [&](int i, double s) {
                 RigidPose T = from[static_cast<std::size_t>(i)];
                 T.t -= s * travel * T.R.col(2);
                 return T;
               },
               travel / opt_.approach_speed, [] { return false; }))
    return false;
  for (int i : hands) {
    h_->Park(i);
    grasping_[static_cast<std::size_t>(i)] = false;
    retreated_[static_cast<std::size_t>(i)] = true;
  }
  note_ = "retreated " + Cm(travel) + " and parked";
  return true;
}

bool Interpreter::Touching() {
  for (int i = 0; i < n_; ++i) {
    if (retreated_[static_cast<std::size_t>(i)] || h_->Parked(i)) continue;
    h_->Contacts(i, &cs_);
    for (const auto& c : cs_)
      if (c.body == target_) return true;
  }
  return false;
}

bool Interpreter::RunPhase(const Phase& p, const std::vector<int>& hands) {
  switch (p.type) {
    case PhaseType::kApproach: return Approach(p, hands);
    case PhaseType::kContact: return Contact(p, hands);
    case PhaseType::kClose: return Close(hands);
    case PhaseType::kOpen: return Open(hands, false);
    case PhaseType::kMove: return MoveAlong(p, hands);
    case PhaseType::kRotate: return Rotate(p, hands);
    case PhaseType::kHold: return Hold(p, hands);
    case PhaseType::kRelease: return Open(hands, true);
    case PhaseType::kRetreat: return Retreat(p, hands);
  }
  return false;
}

void Interpreter::Track(int body) {
  target_ = body;
  r_->target_body = target_;
  r_->target = Target();
  // Its origin, and the hinge/slide joints of the body it is welded to (a
  // handle moves with its drawer's joint).
  X0_ = w_->BodyPose(target_);
  joints_ = WeldJoints(*w_, target_);
  m_.on_step = [this] { r_->max_rise = std::max(r_->max_rise, w_->BodyPose(target_).t.z() - X0_.t.z()); };
}

void Interpreter::Run() {
  if (const int t = m_.TargetAt(q_.poses[0]); t >= 0) Track(t);
  for (std::size_t k = 0; k < q_.phases.size(); ++k) {
    const Phase& p = q_.phases[k];
    const double t0 = m_.elapsed();
    if (q_.on_phase) q_.on_phase(static_cast<int>(k), t0);
    note_.clear();
    const bool ok = RunPhase(p, HandsOf(p, n_, retreated_));
    if (p.type != PhaseType::kRetreat && !m_.aborted()) r_->contact = Touching();
    r_->phases.push_back({p.type, ok, note_, m_.elapsed() - t0});
    if (!ok) {
      r_->failed_phase = static_cast<int>(k);
      r_->reason = "phase " + std::to_string(k) + " " + std::string(ToString(p.type)) + ": " + note_;
      break;
    }
  }
  r_->completed = r_->failed_phase < 0;
  m_.on_step = nullptr;
  if (target_ >= 0) {
    const RigidPose X = w_->BodyPose(target_);
    r_->displacement = (X.t - X0_.t).norm();
    r_->rotation = internal::Angle(X0_.R.transpose() * X.R);
    for (const auto& [adr, q0] : joints_) r_->joint += std::fabs(w_->data()->qpos[adr] - q0);
  }
  m_.Report(r_);
}

}  // namespace

std::string_view ToString(PhaseType p) {
  for (const auto& [e, name] : kPhases)
    if (e == p) return name;
  return "?";
}
std::string_view ToString(Direction d) {
  for (const auto& [e, name] : kDirections)
    if (e == d) return name;
  return "?";
}
Result<PhaseType> PhaseTypeFromString(std::string_view s) { return FromString(kPhases, s, "phase"); }
Result<Direction> DirectionFromString(std::string_view s) { return FromString(kDirections, s, "direction"); }

Eigen::Vector3d AsideDirection(const RigidPose& path, const Eigen::Vector3d& center) {
  const Eigen::Vector3d y = Horizontal(path.R.col(1));
  return (center - path.t).dot(y) < 0 ? Eigen::Vector3d(-y) : y;
}

Result<ProgramRunner> ProgramRunner::Create(World* world, const hierarchy::Embodiment& robot,
                                            const ActionOptions& options) {
  if (auto s = options.Validate(); !s) return s.error();
  auto h = Hands::Attach(world, robot, options.hands);
  if (!h) return h.error();
  for (int i = 0; i < h->count(); ++i) h->Park(i);
  return ProgramRunner(world, std::move(*h), robot.actions, options);
}

double ProgramRunner::Budget(const ProgramRequest& request) const {
  double t = options_.max_time;
  std::vector<bool> retreated(2, false);
  for (const Phase& p : request.phases) {
    const std::vector<int> h = HandsOf(p, static_cast<int>(request.poses.size()), retreated);
    t += Nominal(p, h.size(), limits_, options_);
    for (int i : h) retreated[static_cast<std::size_t>(i)] = p.type == PhaseType::kRetreat;
  }
  return t;
}

Result<ProgramResult> ProgramRunner::Run(const ProgramRequest& request) {
  if (auto s = CheckRequest(request, hands_.count()); !s) return s.error();
  const auto t0 = std::chrono::steady_clock::now();
  const Snapshot before = world_->Save();
  const std::vector<RigidPose> poses = internal::BodyPoses(*world_);
  ProgramResult r;
  Interpreter(world_, &hands_, limits_, options_, request, &r, Budget(request)).Run();
  r.moved = internal::MovedBodies(*world_, poses);
  for (int i = 0; i < hands_.count(); ++i) hands_.Park(i);
  if (request.keep_effect)
    world_->Forward();
  else
    world_->Restore(before);
  r.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string ProgramResult::ToJson() const {
  nlohmann::json j;
  j["completed"] = completed;
  j["failed_phase"] = failed_phase;
  j["reason"] = reason;
  j["unstable"] = unstable;
  j["blocked"] = blocked;
  if (stopped) j["stopped"] = true;
  j["target"] = target;
  j["touched"] = touched;
  j["moved"] = moved;
  j["max_force"] = max_force;
  j["displacement"] = displacement;
  j["rotation"] = rotation;
  j["max_rise"] = max_rise;
  j["joint"] = joint;
  j["grasped"] = grasped;
  j["contact"] = contact;
  nlohmann::json log = nlohmann::json::array();
  for (const auto& p : phases)
    log.push_back({{"phase", std::string(ToString(p.type))}, {"ok", p.ok}, {"note", p.note}, {"sim_time", p.sim_time}});
  j["phases"] = log;
  j["sim_time"] = sim_time;
  j["steps"] = steps;
  j["wall_ms"] = wall_ms;
  return j.dump();
}

}  // namespace afford::sim
