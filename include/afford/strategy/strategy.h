// afford/strategy/strategy.h — the autonomous strategies of thesis §7.3 as
// library functions (SPEC §11, §12; docs/STRATEGIES.md): `afford run
// SCENARIO` perceives a simulated world, detects affordances, chooses OACs
// from the fused belief, validates, acts and perceives again. Every pose
// comes from the belief (oac::Session proposals), never from the world's
// ground truth; the world is only what the robot acts in.
//
// Scenarios (default world, robot):
//   valve       (valve, armar3)      bi-turn the valve wheel until its joint
//                                    turned >= 90 degrees in total
//   clear-path  (clear-path, armar3) remove the movable obstacles in the
//                                    corridor in front of the robot:
//                                    validate Lift / Push, then remove /
//                                    push-away, perceive again
//   door        (door, armar3)       validate Lean on both leaves
//   kitchen     (kitchen, armar3)    pull-open a drawer and a cupboard door
//   walkman     (walkman, walkman)   remove T1..T4, bi-turn T5; or a pilot
//                                    script (pilot.h)
// Output (RunOptions::out): report.json (afford.run/1), memory.db (the
// memory: scenes, actions, observations), topview.svg.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/geometry/primitive.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/strategy/report.h"

namespace afford::strategy {

// The scenario names, in the order above.
const std::vector<std::string>& Scenarios();

struct RunOptions {
  std::string scenario;
  std::string world;            // path or bundled name; "" = the scenario's world
  std::string robot;            // name or path; "" = the scenario's robot
  std::uint64_t seed = 1;       // camera noise of every perception
  std::string out;              // output folder (required; created)
  std::string pilot;            // walkman: a pilot script (afford.pilot-script/1) instead of the strategy
  std::vector<std::string> oacs;  // extra OAC files or folders (oac::Library::Load)
  int max_attempts = 25;        // executed OACs at most (validations and executions together)
  int threads = 0;              // capture and perception (0 = all cores)
  // One line per decision as it happens ("validate-push on primitive 7 ...").
  std::function<void(const std::string&)> print;
  Status Validate() const;
};

// Runs a scenario and writes OUT/report.json, OUT/memory.db, OUT/topview.svg
// (an existing OUT/memory.db is replaced: a run owns its memory). Errors
// (one line, nothing written): unknown scenario, world, robot; an unreadable
// or invalid pilot script; --pilot with a scenario other than walkman. A
// scenario that does not reach its goal is not an error: the report says
// success false and why.
Result<Report> Run(const RunOptions& options);

// The robot of a world when none is named: WALK-MAN in the walkman world,
// else ARMAR-III (strategy::Run with scenario names, PilotSession).
std::string DefaultRobot(const std::string& world);

// Base placement (SPEC §11: the base may be set anywhere on the floor
// between actions). Rule: face the target point c horizontally from where the
// robot stands (the base's x axis towards c), and stand at the horizontal
// distance at which the mean shoulder is at the middle of the reach range
// [min_reach, max_reach] from c (given the height difference; at least the
// shoulders' forward offset plus 0.1 m), keeping the base's height. Used when
// the chosen proposal is unreachable from where the robot stands.
sim::RigidPose PlaceBase(const Eigen::Vector3d& target, const hierarchy::ReachModel& reach,
                         const sim::RigidPose& current);

}  // namespace afford::strategy
