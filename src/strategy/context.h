// The state of one autonomous run, shared by the scenarios (internal to
// src/strategy; strategy.h is the public interface).
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "afford/fusion/free_space.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/hierarchy/hierarchy.h"
#include "afford/memory/memory.h"
#include "afford/oac/execute.h"
#include "afford/oac/oac.h"
#include "afford/oac/proposals.h"
#include "afford/sim/world.h"
#include "afford/strategy/perceive.h"
#include "afford/strategy/report.h"
#include "afford/strategy/strategy.h"

namespace afford::strategy::internal {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a);

// A proposal chosen for execution: the group it came from and its rank.
struct Choice {
  std::string oac;
  int primitive = 0;
  oac::Proposal proposal;
  std::string why;  // how it was chosen (and where the base went)
  // Aside carries away from this path (sim::ProgramRequest::path); default:
  // the base the choice runs from.
  std::optional<sim::RigidPose> path;
};

// An observation to carry into the next perceived scene: its primitive
// there is the one of the same type whose centre lies within kMatch of
// `centre` (the same surface, seen again; the object did not move).
struct Carried {
  std::int64_t observation = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  geometry::PrimitiveType type = geometry::PrimitiveType::kPlane;
};
inline constexpr double kMatch = 0.15;  // m

// The area in front of the start base (its frame) that a scenario clears:
// 0 < x ≤ length, |y| ≤ half_width.
struct Corridor {
  double length = 2.0, half_width = 0.35;
  bool Contains(const sim::RigidPose& base, const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = base.inverse() * p;
    return q.x() > 0 && q.x() <= length && std::fabs(q.y()) <= half_width;
  }
};
inline constexpr double kTie = 0.02;    // E: proposals this close to the best are equally good

class Context {
 public:
  // Loads everything a run needs (world with two hands, robot, hierarchy,
  // OAC library) and opens a fresh OUT/memory.db (or, `db` given, that
  // memory as it is); writes nothing before that.
  static Result<std::unique_ptr<Context>> Open(const RunOptions& o, const std::string& world_path,
                                               const std::string& robot, const std::string& db = "");
  // The emergency stop and per-phase progress of the OAC sessions opened
  // by later Perceive() calls (oac::SessionOptions); both may be null.
  void SetHooks(const std::atomic<bool>* stop, std::function<void(const oac::PhaseProgress&)> phase) {
    stop_ = stop;
    phase_ = std::move(phase);
  }

  // Perceives from the current base into a new memory scene, adds the
  // carried observations (re-targeted, without their action link) and opens
  // an OAC session on it. Prints one line.
  // `file`, `crop`: PerceiveOptions (a cloud file instead of the head views; a crop box).
  Status Perceive(const std::vector<Carried>& carry = {}, const std::string& view = "", const std::string& file = "",
                  const Eigen::AlignedBox3d& crop = {});
  // The primitive of the latest scene matching (type, centre), or nullptr.
  const geometry::Primitive* Match(geometry::PrimitiveType type, const Eigen::Vector3d& centre) const;
  // Moves the base (the session's reachability and head views follow).
  void SetBase(const sim::RigidPose& X_WB);
  sim::RigidPose base() const { return base_; }
  const sim::RigidPose& start() const { return start_; }

  // Proposals of `oacs` for `primitive` (0 = every primitive); with reach
  // filtering from the current base, or without (reach = false: what the
  // belief says wherever the robot stands).
  Result<std::vector<oac::ProposalGroup>> Propose(const std::vector<std::string>& oacs, int primitive = 0,
                                                  bool reach = true, int top_k = 5);
  // The best reachable proposal of (oac, primitive) (among those `keep`
  // accepts, when given). Proposals within kTie of the best E count as
  // equally good; of those, the one whose contact point (a pair: midpoint)
  // is nearest `towards` (default: the primitive's centre) is taken — away
  // from the surface's edges, where the hand meets the neighbours. When
  // nothing is reachable from here, the base is placed by PlaceBase in front
  // of the proposal the belief would choose anywhere and the proposals are
  // asked again (the base stays there only when that helped). nullopt with
  // `why` when nothing is proposed.
  using Keep = std::function<bool(const oac::Proposal&)>;
  Result<std::optional<Choice>> Choose(const std::string& oac, int primitive, std::string* why,
                                       const Keep& keep = nullptr,
                                       const std::optional<Eigen::Vector3d>& towards = std::nullopt);
  // Runs a choice at its proposal's poses (or explicit ones) and records the step.
  Result<Step> Execute(const Choice& c, const std::map<std::string, double>& parameters = {},
                       const std::vector<sim::RigidPose>& poses = {}, bool force = false);

  const fusion::FusedScene& fused() const { return session_->fused(); }
  const std::vector<fusion::Observation>& log() const { return session_->log(); }
  const PerceivedScene& scene() const { return scene_; }
  const geometry::Primitive* Primitive(int id) const;
  sim::World& world() { return *world_; }
  memory::Memory& memory() { return *memory_; }
  const oac::Library& library() const { return *library_; }
  const hierarchy::Embodiment& robot() const { return robot_; }
  Report& report() { return report_; }
  const RunOptions& options() const { return o_; }
  void Say(const std::string& line) const;
  // Steps executed so far (validations and executions).
  int attempts() const { return static_cast<int>(report_.steps.size()); }
  // Fills the report's bodies, joints and total time and writes OUT.
  Status Finish(bool success, const std::string& summary);

 private:
  Context() = default;
  RunOptions o_;
  std::string world_path_;
  hierarchy::Embodiment robot_;
  std::unique_ptr<hierarchy::Hierarchy> hierarchy_;
  std::unique_ptr<oac::Library> library_;
  std::unique_ptr<memory::Memory> memory_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<oac::Session> session_;
  PerceivedScene scene_;
  std::unique_ptr<fusion::PointSet> points_;  // scene_.cloud indexed: approaches through points are not chosen
  sim::RigidPose start_, base_;
  Report report_;
  Clock::time_point t0_ = Clock::now();
  const std::atomic<bool>* stop_ = nullptr;
  std::function<void(const oac::PhaseProgress&)> phase_;
};

// Best E of an affordance node over the poses of primitive index i of a fused
// scene (b + u/2), 0 when the node has no field there.
double BestE(const fusion::FusedScene& f, const std::string& affordance, std::size_t i);
// Distance of a pilot's click from a primitive (pilot.cc).
double ClickDistance(const geometry::Primitive& p, const Eigen::Vector3d& q);
// "primitive 7 (cylinder)" — the belief's own words for a primitive.
std::string Describe(const geometry::Primitive& p);

// The scenarios (scenarios.cc, pilot.cc).
Status Valve(Context& c);
Status ClearPath(Context& c);
Status Door(Context& c);
Status Kitchen(Context& c);
Status Walkman(Context& c);
Status Pilot(Context& c, const std::string& script_path);

}  // namespace afford::strategy::internal
