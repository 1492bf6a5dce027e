// afford/strategy/pilot.h — pilot commands (thesis §6.2; docs/FORMATS.md
// "afford.pilot-script/1"): the vocabulary with which a pilot drives the
// robot through the affordance system — the same commands the browser pilot
// sends. A script is a JSON list of them, run in order by `afford run walkman
// --pilot FILE` (or any scenario's world with --pilot).
//
//   {"command": "perceive"}                       perceive again from the current base
//   {"command": "select", "primitive": 3}         select a primitive of the latest scene by id,
//   {"command": "select", "point": [x, y, z]}     or the one whose surface is nearest a point (a click)
//   {"command": "oac", "name": "remove"}          choose an OAC for the selected primitive
//   {"command": "proposal", "index": 0}           choose one of its proposals (default 0, the best)
//   {"command": "shift", "delta": [dx, dy, dz], "hand": 0}
//                                                 shift the chosen pose of a hand (W, metres)
//   {"command": "pose", "hand": 0, "position": [x, y, z], "rotation": [w, x, y, z]}
//                                                 set the chosen pose of a hand (W; a unit quaternion)
//   {"command": "base", "position": [x, y, z], "yaw": 0.0}
//                                                 set the robot base (SPEC §11); omitted: placed by rule
//   {"command": "execute", "parameters": {"lift_height": 0.2}, "force": false}
//                                                 run the chosen OAC (proposal or shifted poses)
//
// PilotSession is the state a pilot drives (the browser pilot, docs/PILOT.md,
// and a script): the world, the memory, the latest perceived scene and its
// OAC session, the selection, the chosen OAC and proposal, and the current
// (shifted or set) poses with an undo stack. It applies one command at a
// time; a script is a loop over it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "afford/core/result.h"
#include "afford/fusion/fusion.h"
#include "afford/memory/memory.h"
#include "afford/oac/execute.h"
#include "afford/oac/proposals.h"
#include "afford/sim/world.h"
#include "afford/strategy/perceive.h"
#include "afford/strategy/report.h"
#include "afford/strategy/strategy.h"

namespace afford::strategy {
namespace internal {
class Context;
}

struct PilotCommand {
  enum class Type { kPerceive, kSelect, kOac, kProposal, kShift, kPose, kBase, kExecute } type = Type::kPerceive;
  int primitive = 0;                           // select by id (0: by point)
  std::optional<Eigen::Vector3d> point;        // select by point; base position; pose position
  Eigen::Vector4d rotation{1, 0, 0, 0};        // pose (w, x, y, z; unit)
  std::string name;                            // oac
  int index = 0;                               // proposal
  int hand = 0;                                // shift, pose
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();  // shift
  double yaw = 0;                              // base
  std::map<std::string, double> parameters;    // execute
  bool force = false;                          // execute
};

// {"schema": "afford.pilot-script/1", "commands": [...]} or a bare list.
// Errors name the source and the command: "p.json: commands[2].command:
// 'grab' is not a pilot command (perceive, select, oac, proposal, shift,
// base, execute)".
Result<std::vector<PilotCommand>> ParsePilotScript(std::string_view json_text, std::string_view source);
// One command object; errors start with `where` ("command: ...").
Result<PilotCommand> ParsePilotCommand(const nlohmann::json& command, const std::string& where);

// What one applied command did.
struct PilotResult {
  // Non-empty: the command does not apply now (nothing changed), one line:
  // "select a primitive first", "nothing to undo", an execute's refusal.
  std::string refused;
  std::string line;                 // what was done
  bool perceived = false;           // a new scene (and its OAC session)
  bool selection = false;           // selection, choice or poses changed
  std::optional<Step> step;         // execute: what happened (outcome "stopped" after Stop())
};

struct PilotOptions {
  std::string world = "walkman";    // bundled name or path
  std::string robot;                // "" = DefaultRobot(world)
  std::string db;                   // "" = a fresh OUT/memory.db; else that memory, kept
  std::uint64_t seed = 1;
  std::string out;                  // required (report.json, topview.svg, memory.db)
  int threads = 0;
  std::vector<std::string> oacs;    // extra OAC files or folders
  std::function<void(const std::string&)> print;           // decision lines
  std::function<void(const oac::PhaseProgress&)> phase;    // a running OAC entered a phase
};

class PilotSession {
 public:
  // Loads world, robot, hierarchy, OACs and memory, and perceives once
  // (all head views, registered). Errors: those of strategy::Run.
  static Result<std::unique_ptr<PilotSession>> Open(const PilotOptions& options);
  // Over a scenario's context (the script runner); perceives nothing.
  explicit PilotSession(internal::Context& context,
                        std::function<void(const oac::PhaseProgress&)> phase = nullptr);
  ~PilotSession();
  PilotSession(const PilotSession&) = delete;
  PilotSession& operator=(const PilotSession&) = delete;

  // One command. Errors: what the system could not do (perception fails, an
  // unknown OAC); a command that does not apply now is PilotResult::refused.
  Result<PilotResult> Apply(const PilotCommand& command);
  // Perceives again from the current base: one head view ("" = all,
  // registered), or a cloud file instead (PerceiveOptions::file), cropped
  // to a box when one is given; clears the selection and choice.
  Result<PilotResult> Perceive(const std::string& view = "", const std::string& file = "",
                               const Eigen::AlignedBox3d& crop = {});
  // Reverts the last shift or pose (refused when there is none).
  PilotResult Undo();
  // Emergency stop, any thread: a running execute ends within one physics
  // step with outcome "stopped". Cleared when the next execute begins.
  void Stop() { stop_.store(true); }
  bool running() const { return running_.load(); }
  // Writes the report (Context::Finish).
  Status Finish(bool success, const std::string& summary);

  int selected() const { return selected_; }               // primitive id, 0 none
  const std::string& oac() const { return oac_; }          // chosen OAC, "" none
  const oac::Proposal* proposal() const { return chosen_ ? &proposal_ : nullptr; }
  const std::vector<sim::RigidPose>& poses() const { return poses_; }  // current (after shifts)
  std::size_t undo_depth() const { return undo_.size(); }
  // Proposals of `oac` for the selection (reach-filtered, best first).
  Result<std::vector<oac::ProposalGroup>> Proposals(const std::string& oac, int top_k = 10);
  const PerceivedScene& scene() const;
  const fusion::FusedScene& fused() const;
  const geometry::Primitive* primitive(int id) const;
  sim::RigidPose base() const;
  std::vector<sim::RigidPose> hands();                     // palm frames now (W)
  sim::World& world();
  memory::Memory& memory();
  const oac::Library& library() const;
  const hierarchy::Embodiment& robot() const;
  const Report& report() const;
  int executed() const { return executed_; }
  int succeeded() const { return succeeded_; }

 private:
  Result<PilotResult> Choose(const PilotCommand& k);
  Result<PilotResult> Execute(const PilotCommand& k);
  PilotResult Select(const PilotCommand& k);
  PilotResult Adjust(const PilotCommand& k);
  PilotResult Base(const PilotCommand& k);
  std::unique_ptr<internal::Context> owned_;
  internal::Context* c_;
  std::atomic<bool> stop_{false}, running_{false};
  int selected_ = 0, executed_ = 0, succeeded_ = 0;
  bool chosen_ = false;
  std::string oac_, why_;
  oac::Proposal proposal_;
  std::vector<sim::RigidPose> poses_;
  std::vector<std::vector<sim::RigidPose>> undo_;
};

}  // namespace afford::strategy
