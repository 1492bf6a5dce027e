// afford/sim/program.h — control programs of the simulated hands built from a
// small vocabulary of phases (SPEC §12; docs/OAC.md; docs/ACTIONS.md
// "Programs (OAC execution)"): what an OAC's execution program (E of an OAC)
// is run by. Plain data in, plain data out.
//
// Phases (each acts on the hands listed in Phase::hands; when empty, on
// every hand of the request that has not retreated; several hands move
// together in contact, close, open, move, rotate, hold, release, retreat;
// approach takes them one after the other):
//   approach  place the hand `distance` (0: ActionLimits::approach_distance)
//             before its pose along the pose's grasp direction z (SPEC §3)
//             and move straight to the pose at approach_speed until the hand
//             touches something (> touch_force; fingers open, or a flat palm
//             when fingers = false). Fails when the hand meets something more
//             than ActionOptions::reach_tolerance before the pose, or a
//             finger first when fingers are open ("blocked",
//             ProgramResult::blocked), or finds nothing within 1 cm beyond it.
//   contact   press along z at act_speed until the filtered wrist force along
//             z reaches `force` (N, > 0) or the hand has moved `distance`
//             (0: approach_distance); fails when the force is not reached.
//   close     back the palm 2 mm off its press and close the fingers
//             (close_time); fails unless both fingers of every hand touch the
//             target body (the body met along z at the first pose; when
//             none is, the body hand 0's approach touched) on opposed
//             sides. From then on the hand holds the target.
//   open      open the fingers (close_time; the hand stays where it is).
//   move      move the hands' targets `distance` (m) along `direction`
//             (below) over distance / ActionOptions::act_speed, then
//             settle_time; stops and fails when the norm of a hand's
//             filtered wrist force exceeds `force` (N, 0 = no limit; a held
//             object's weight counts). A hand that holds the target (after a
//             close) also fails the phase when both its fingers no longer
//             touch it ("slipped out of the hand").
//   rotate    rotate the hands `angle` (rad, signed, right-handed) about
//             ProgramRequest::axis through ProgramRequest::center over
//             |angle| / turn_speed; force limit and slip check as move.
//   hold      keep the hands still for `duration` s (slip check as move).
//   release   open the fingers and wait (close_time + settle_time).
//   retreat   move the hands `distance` (0: approach_distance) back along −z
//             of their current frame at approach_speed, then park them (they
//             take no further part).
// Directions of move: grasp (+z of the hand's current frame: the pose's z
// unless a rotate turned it), back (−z), up (world +z), down (world −z),
// forward (the robot's path's +x, made horizontal), aside (the path's y made
// horizontal, towards the side of ProgramRequest::center away from the
// path's x axis; +y when the centre is on it), vector (Phase::vector, W).
// The path is ProgramRequest::path, by default the robot base.
//
// Failure reasons are one line naming the phase by its index (0-based, as
// failed_phase and the OAC file's program[k]) and type:
// "phase 3 move: pipe slipped out of the hand after 4.2 cm (...)".
// Unstable simulation or a run past the time budget end the program with
// unstable = true. Time budget (simulated s): the sum of the phases' nominal
// durations (the times above; approach (distance + 1 cm) / approach_speed per
// hand) plus ActionOptions::max_time as a margin.
//
// After the last phase (or the first that fails) the hands are parked; the
// world keeps the program's effect unless ProgramRequest::keep_effect is
// false (then it is restored exactly: World::Save/Restore).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/sim/actions.h"
#include "afford/sim/hands.h"
#include "afford/sim/world.h"

namespace afford::sim {

enum class PhaseType { kApproach, kContact, kClose, kOpen, kMove, kRotate, kHold, kRelease, kRetreat };
std::string_view ToString(PhaseType p);  // "approach", "contact", ...
// Error: "phase 'grab' is not in the vocabulary (approach, contact, close,
// open, move, rotate, hold, release, retreat)".
Result<PhaseType> PhaseTypeFromString(std::string_view s);

enum class Direction { kGrasp, kBack, kUp, kDown, kForward, kAside, kVector };
std::string_view ToString(Direction d);  // "grasp", "back", "up", "down", "forward", "aside", "vector"
Result<Direction> DirectionFromString(std::string_view s);
// The aside direction (W, unit, horizontal) for a robot's path `path` and a
// target centred at `center`: the path's y made horizontal, towards the
// side of `center` away from the path's x axis; +y when it lies on it.
Eigen::Vector3d AsideDirection(const RigidPose& path, const Eigen::Vector3d& center);

struct Phase {
  PhaseType type = PhaseType::kApproach;
  std::vector<int> hands;          // hand indices (0, 1); empty = every hand of the request not retreated
  bool fingers = true;             // approach: fingers open (true) or flat palm (false)
  // approach, contact, move, retreat (m, ≥ 0; in approach, contact and
  // retreat 0 means ActionLimits::approach_distance)
  double distance = 0;
  double force = 0;                // contact: press force; move, rotate: limit (N, 0 = none)
  double angle = 0;                // rotate (rad, signed, right-handed about ProgramRequest::axis)
  double duration = 0;             // hold (s)
  Direction direction = Direction::kGrasp;  // move
  Eigen::Vector3d vector = Eigen::Vector3d::Zero();  // move with Direction::kVector (W, unit)
  // move: yield to a constraint on the moved part (a door on its hinge):
  // the hand complies across its direction with the wrist force and re-aims
  // along its own measured motion, turning with it (ActionOptions::comply_*);
  // `distance` is then the length of the path travelled.
  bool comply = false;
};

struct ProgramRequest {
  std::vector<RigidPose> poses;    // one end-effector pose per hand (1 or 2), W
  std::vector<Phase> phases;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // rotate: unit axis, W
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // rotate: a point on the axis; aside: the target centre
  RigidPose base;                  // robot base X_WB
  // The robot's path (forward, aside): where it came from, so that aside
  // carries away from it even when the base was turned to face the target.
  std::optional<RigidPose> path;   // default: base
  bool keep_effect = true;         // leave the world as the program left it
  // Called as phase `index` begins, with the simulated seconds since the
  // program started (progress of a pilot's execution); may be empty.
  std::function<void(int index, double t)> on_phase;
};

// One executed phase.
struct PhaseLog {
  PhaseType type = PhaseType::kApproach;
  bool ok = false;
  std::string note;                // one line, e.g. "box moved 9.2 cm along up (hand 10.0 cm), wrist force 5 N"
  double sim_time = 0;             // s of simulated time in this phase
};

struct ProgramResult {
  bool completed = false;          // every phase ran to its end
  int failed_phase = -1;           // index of the phase that failed, −1 none
  std::string reason;              // one line ("" when completed)
  bool unstable = false;           // the simulation went unstable / timed out (inconclusive)
  bool stopped = false;            // ended by ActionOptions::stop (with unstable: nothing concluded)
  bool blocked = false;            // an approach was blocked before its pose (nothing tried there)
  std::string target;              // body met along z at the first pose, else the body hand 0's approach touched ("" none)
  int target_body = -1;
  std::vector<std::string> touched;  // world bodies the hands touched
  std::vector<std::string> moved;    // bodies that moved > 1 mm or 0.01 rad
  double max_force = 0;            // largest filtered wrist force (N)
  // The target body (−1: none): final displacement of its origin and
  // rotation from the program's start; the largest rise of its origin
  // during the program (≥ 0); the summed absolute change (final − start)
  // of its own hinge/slide joints — those of the body it is welded to
  // (MuJoCo body_weldid: a handle without joints moves with its drawer's or
  // door's joint) — in m or rad (drawers, doors, valves).
  double displacement = 0, rotation = 0, max_rise = 0, joint = 0;
  bool grasped = false;            // after the last close: both fingers of its hands on the target
  // At the end of the last phase that is not a retreat: a hand (palm or
  // finger) touches the target.
  bool contact = false;
  std::vector<PhaseLog> phases;
  double sim_time = 0;
  int steps = 0;
  double wall_ms = 0;
  std::string ToJson() const;      // one JSON object (provenance)
};

// Runs programs in one World compiled with HandsMjcf(robot); shares the
// motion toolkit of the validation actions (actions.h).
class ProgramRunner {
 public:
  // Errors: hands missing, invalid options.
  static Result<ProgramRunner> Create(World* world, const hierarchy::Embodiment& robot,
                                      const ActionOptions& options = {});
  // Errors (nothing simulated): no phases, a pose count that is not 1 or 2
  // or exceeds the hands, a phase naming a hand the request has not, a
  // negative distance/force/duration, a contact without force, a non-unit
  // vector (move) or axis (rotate), a phase on a hand before its approach
  // or after its retreat. E.g. "program: phase 2 move: distance: expected a
  // number >= 0, got -0.1".
  Result<ProgramResult> Run(const ProgramRequest& request);
  Hands& hands() { return hands_; }

 private:
  double Budget(const ProgramRequest& request) const;  // simulated s (above)
  ProgramRunner(World* w, Hands h, hierarchy::ActionLimits l, ActionOptions o)
      : world_(w), hands_(std::move(h)), limits_(l), options_(o) {}
  World* world_;
  Hands hands_;
  hierarchy::ActionLimits limits_;
  ActionOptions options_;
};

}  // namespace afford::sim
