// afford/sim/actions.h — the physical validation actions (thesis §6.1,
// §7.2.1, §7.3.2; SPEC §11; docs/ACTIONS.md).
//
// Each action is a short control program of the simulated hands (hands.h):
// approach along the pose's grasp direction z (SPEC §3: z from the hand into
// the primitive, y along the palm) from approach_distance before the pose,
// make contact, act, measure, retreat; the world is restored to the state
// before the action unless ActionRequest::keep_effect. Forces are the wrist
// wrench of the world on the hand; displacements are those of the material
// point of the touched body under the first contact. Limits and distances
// come from the robot (hierarchy::ActionLimits; robot file "actions").
//
//   push     flat palm; press along z. Confirmed when the touched body moves
//            ≥ push_distance before the pressing force reaches push_force;
//            refuted when push_force is reached first.
//   grasp    G-Prismatic (and hold, Hold): approach with the fingers open,
//            close them at the pose. Confirmed when both fingers touch the
//            target body (the body met along z at the pose) on opposed sides
//            and it stays between them while the hand pulls back with
//            hold_pull; refuted when the open hand collides before the pose
//            (it does not fit: corners, inner edges), a finger closes on
//            another body or on nothing (no opposed surfaces), or the body
//            slips out. Hold (= G-Prismatic ∧ Fixed) also needs the body to
//            resist: one that follows the pull below hold_pull refutes Hold.
//   lift     grasp, raise lift_height along world up. Confirmed when the body
//            rises ≥ lift_height/2 with the wrist force below payload·g.
//   pull     grasp, pull back pull_distance along −z. Confirmed when the body
//            (or its joint: drawer, door) follows ≥ pull_distance/2 below
//            pull_force.
//   turn     grasp the rim, rotate the hand turn_angle about the primitive's
//            axis (ActionRequest::axis through ::center). Confirmed when the
//            body turns ≥ turn_angle/2 below turn_force.
//   support  flat palm; press along z up to support_share·weight·g, then
//            hold settle_time: the surface must still bear at least half the
//            force (a free door leaf's resistance is only the spike of
//            setting it in motion; the press then goes on). Confirmed when
//            the surface yields < support_yield and the mean
//            contact normal is within normal_tolerance of up.
//   lean     the same with lean_force and a horizontal normal (within
//            normal_tolerance of perpendicular to up).
//   bi-lift, bi-turn: the two-hand versions on a pose pair (payload 2×).
//
// Outcomes: confirmed, refuted, inconclusive. Inconclusive: the approach
// collides before the pose (platform actions; for grasps that refutes), the
// simulation goes unstable, or the program times out. Unreachable poses are
// the caller's check (reach.h); the runner does not move a base.
//
// Costs: a few hundred to about a thousand steps of the world's timestep.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/geometry/primitive.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/sim/hands.h"
#include "afford/sim/world.h"

namespace afford::sim {

enum class ActionType { kPush, kGrasp, kHold, kLift, kPull, kTurn, kSupport, kLean, kBiLift, kBiTurn };
std::string_view ToString(ActionType a);  // "push", "grasp", "hold", ..., "bi-lift", "bi-turn"
bool IsBimanual(ActionType a);
// The validation action of an affordance: Push, G-Prismatic, Hold, Lift, Pull,
// Turn, Support, Lean, Bi-Lift, Bi-Turn. Error: "affordance 'Grasp' has no
// validation action (have: Push, G-Prismatic, ...)".
Result<ActionType> ActionForAffordance(std::string_view affordance);
// Whether a primitive of this type can take the action: turn / bi-turn need
// an axis (plane: its normal; cylinder: its axis; a sphere has none);
// support / lean need a flat palm contact (plane or cylinder, not a sphere).
// Error e.g. "turn needs a plane or a cylinder (an axis to turn about); primitive 3 is a sphere".
Status CheckPrimitiveType(ActionType a, const geometry::Primitive& p);
// Axis and centre a turn uses for primitive p (plane: normal and box centre;
// cylinder: axis and point). Pre-condition: CheckPrimitiveType passed.
void TurnAxis(const geometry::Primitive& p, Eigen::Vector3d* axis, Eigen::Vector3d* center);

enum class Outcome { kConfirmed, kRefuted, kInconclusive };
std::string_view ToString(Outcome o);  // "confirmed", "refuted", "inconclusive"

struct ActionRequest {
  ActionType type = ActionType::kPush;
  RigidPose X_WE;   // pose (bimanual: of hand 0)
  RigidPose X_WE2;  // bimanual: pose of hand 1
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // turn: unit, W
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // turn: a point on the axis, W
  bool keep_effect = false;  // leave the world as the action left it
};

struct ActionResult {
  ActionType type = ActionType::kPush;
  Outcome outcome = Outcome::kInconclusive;
  std::string reason;                 // one line
  std::string target;                 // body met at the pose ("world" for the world body)
  std::vector<std::string> touched;   // world bodies the hands touched
  std::vector<std::string> moved;     // bodies that moved > 1 mm or 0.01 rad
  double max_force = 0;               // largest wrist force during the action (N)
  double displacement = 0;            // of the touched point (m); lift: rise; pull: follow
  double rotation = 0;                // turn: body rotation (rad)
  double yield = 0;                   // support/lean: surface yield (m)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // mean contact normal at the palm (W)
  double limit = 0;                   // the force limit that applied (N)
  double sim_time = 0;                // simulated seconds
  int steps = 0;
  double wall_ms = 0;
  bool stopped = false;               // ended by ActionOptions::stop
  // The provenance as one JSON object (stored with the action in the memory).
  std::string ToJson() const;
};

inline constexpr double kGravity = 9.81;  // m/s²: a payload (kg) as a wrist force, a weight share as a press

struct ActionOptions {
  double approach_speed = 0.3;  // m/s
  double act_speed = 0.1;       // m/s (press, lift, pull)
  double turn_speed = 1.0;      // rad/s
  double touch_force = 1.0;     // N: contact is made
  double reach_tolerance = 0.02;  // m: contact this far before the pose counts as blocked
  double close_time = 0.3;      // s to close the fingers
  double force_filter = 0.01;   // s, time constant of the wrist force low-pass
  double settle_time = 0.05;    // s of holding after a motion
  double max_time = 5.0;        // s of simulated time per action
  // A compliant move (Phase::comply): the hand yields across its direction
  // at wrist force / comply_damping (m/s per N), and re-aims along its own
  // measured motion over the last comply_reaim (m).
  double comply_damping = 1000;  // N·s/m
  double comply_reaim = 0.03;    // m
  HandOptions hands;
  // Emergency stop (borrowed, may be null): checked after every physics
  // step; once true the action or program ends at once, inconclusive, with
  // ActionResult::stopped / ProgramResult::stopped set ("stopped").
  const std::atomic<bool>* stop = nullptr;
  Status Validate() const;      // every value positive, hands valid
};

// Runs validation actions in one World compiled with HandsMjcf(robot).
class ActionRunner {
 public:
  // Errors: hands missing in the world, invalid options.
  static Result<ActionRunner> Create(World* world, const hierarchy::Embodiment& robot,
                                     const ActionOptions& options = {});
  // Runs one action. Errors (nothing simulated): bimanual action with one hand.
  Result<ActionResult> Run(const ActionRequest& request);
  Hands& hands() { return hands_; }
  const hierarchy::ActionLimits& limits() const { return limits_; }
  void set_limits(const hierarchy::ActionLimits& l) { limits_ = l; }

 private:
  ActionRunner(World* w, Hands h, hierarchy::ActionLimits l, ActionOptions o)
      : world_(w), hands_(std::move(h)), limits_(l), options_(o) {}
  World* world_;
  Hands hands_;
  hierarchy::ActionLimits limits_;
  ActionOptions options_;
};

}  // namespace afford::sim
