// afford/strategy/report.h — what an autonomous run did (SPEC §12,
// "afford.run/1"; docs/FORMATS.md, docs/STRATEGIES.md): its steps (one per
// executed OAC, with the base it ran from and why it was chosen), the
// perceptions, the final displacement of every free or jointed body and the
// change of every hinge or slide joint; a top view of the world before and
// after with the chosen poses drawn.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/sim/world.h"

namespace afford::strategy {

// One executed OAC.
struct Step {
  std::string oac;
  int primitive = 0;
  std::int64_t scene = 0;                 // memory scene the primitive belongs to
  std::string affordance;
  double e_before = 0, e_after = 0;       // E of the evidence node at the pose (pair)
  std::string outcome;                    // confirmed, refuted, success, failed, inconclusive
  std::vector<std::string> bodies;        // world bodies the hands touched
  double ms = 0;                          // physics wall time
  sim::RigidPose base;                    // robot base it ran from
  std::vector<sim::RigidPose> poses;      // end-effector pose(s)
  double measured = 0;                    // the success measure's quantity
  std::int64_t action = 0, observation = 0;  // memory rows (observation 0: none)
  std::string reason;                     // why it was chosen, then what happened
};

// One perception of the world.
struct PerceptionStep {
  std::int64_t scene = 0;
  sim::RigidPose base;
  std::size_t views = 0, primitives = 0, free_space_blocked = 0;
  double perception_ms = 0, detection_ms = 0;
};

struct BodyChange {
  double moved = 0, rotated = 0;          // m, rad from the initial pose
};

struct Timings {
  double perception_ms = 0, detection_ms = 0, proposal_ms = 0, physics_ms = 0, total_ms = 0;
};

struct Report {
  std::string scenario, world, robot;
  std::uint64_t seed = 1;
  bool success = false;
  std::string summary;                    // one line: why success or not
  std::vector<Step> steps;
  std::vector<PerceptionStep> perceptions;
  std::map<std::string, BodyChange> bodies;  // every free or jointed body
  std::map<std::string, double> joints;      // every hinge / slide joint: final change
  Timings time;
};

// Fills Report::bodies and ::joints from the world's state against its
// initial state (afford's own bodies and joints left out).
void MeasureWorld(const sim::World& world, Report* report);

// "afford.run/1" (SPEC §12): the fields of SPEC plus base, poses, reason,
// scene, measured per step, and perceptions, summary, time at the top.
std::string ReportJson(const Report& report);

// Top view (x up the page, y to the left, as the robot sees it from above):
// every geom's footprint (the convex hull of its xy projection) in the
// world's initial state (grey outline) and now (filled), the robot bases
// (triangles) and the end-effector poses of the steps (arrows along the grasp
// direction, green for confirmed/success, red for refuted/failed, grey for
// inconclusive), numbered in order.
std::string TopViewSvg(sim::World& world, const Report& report);

}  // namespace afford::strategy
