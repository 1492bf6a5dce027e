// afford/oac/execute.h — executing OACs in a simulated world, with their
// outcome stored as evidence and as M's statistics (thesis §6.1; SPEC §11,
// §12; docs/OAC.md "Execution").
//
// A Session binds a memory scene (its fused belief), a library and a world
// (compiled with the robot's two hands, sim::HandsMjcf). Run():
//   1. resolves the poses: proposal K of Propose() for (OAC, primitive), or
//      explicit poses (a pose file; they must lie on the primitive's
//      sampling only in that they are evaluated at the nearest sample);
//   2. checks the preconditions at those poses (refused with the failing
//      belief unless force) and the reachability from the current base;
//   3. executes: a validation OAC runs its validation action (sim/actions.h,
//      world restored afterwards) with the OAC's parameters as the action's
//      limits; an execution OAC runs its bound program (sim/program.h, the
//      world keeps the effect) and evaluates its success measure;
//   4. records an action row (name = OAC name, outcome, provenance JSON with
//      primitive, poses, base, parameters, measured value) and, unless the
//      outcome is inconclusive or the OAC's evidence is "none", one selective
//      (pair) observation on the evidence node: confirmed / success → (1, 0),
//      refuted / failed → (0, 1), η_validation; then refreshes the belief.
// Outcomes: validation OACs confirmed / refuted / inconclusive; execution
// OACs success / failed / inconclusive (the approach blocked before any
// contact, the simulation unstable: nothing was tried, no evidence); either
// kind "stopped" (SessionOptions: emergency stop; no evidence).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/memory/memory.h"
#include "afford/oac/oac.h"
#include "afford/oac/proposals.h"
#include "afford/sim/validate.h"

namespace afford::oac {

struct RunRequest {
  std::string oac;
  int primitive_id = 0;
  long proposal = 0;                        // index into Propose()'s proposals for (oac, primitive), < top_k
  std::vector<sim::RigidPose> poses;        // non-empty: use these instead of a proposal
  // With poses: the samples they stand for (a proposal's `poses`); empty:
  // the nearest samples. A proposal's pose on a bar is turned square to the
  // panel it is mounted on, so its nearest sample can be another one with
  // another belief; a caller that knows the samples passes them.
  std::vector<std::size_t> pose_indices;
  std::map<std::string, double> parameters; // overrides, within range
  bool force = false;                       // run even when a precondition fails
  std::optional<sim::RigidPose> path;       // the robot's path for forward and aside (sim::ProgramRequest)
};

struct RunResult {
  std::string oac;
  Kind kind = Kind::kExecution;
  int primitive_id = 0;
  std::string affordance;                   // the OAC's affordance
  std::string outcome;                      // confirmed, refuted, success, failed, inconclusive, stopped
  std::string reason;                       // one line
  std::vector<sim::RigidPose> poses;
  std::vector<std::size_t> pose_indices;    // samples the poses were evaluated at
  sim::RigidPose base;                      // robot base it ran from
  float e_before = 0, e_after = 0;          // E of the evidence node at the pose(s)
  float b_before = 0, d_before = 0, b_after = 0, d_after = 0;
  double measured = 0;                      // M's quantity
  std::vector<std::string> touched, moved;  // world bodies
  std::int64_t action_id = 0, observation_id = 0;
  double ms = 0;                            // wall time of the physics
  std::string details;                      // provenance JSON (stored with the action)
};

// Per OAC (and per primitive): attempts and successes, derived from the
// memory's actions table (every action whose name is an OAC's name).
struct OacStats {
  std::string oac;
  int primitive_id = 0;                     // 0 = all primitives
  std::size_t attempts = 0, successes = 0, inconclusive = 0;
};
// Over one scene (scene_id > 0) or every scene (0). Sorted by (oac, primitive).
Result<std::vector<OacStats>> Statistics(const memory::Memory& memory, std::int64_t scene_id = 0);

// A running OAC entered a phase (a validation OAC: its one action, index 0 of 1).
struct PhaseProgress {
  std::string oac;
  int index = 0, phases = 0;                // phase index of the program, phase count
  std::string phase;                        // "approach", ...; a validation OAC: "validate"
  double t = 0;                             // simulated s since the OAC began
};

struct SessionOptions {
  // η, action options; validation.action.stop is the emergency stop: a
  // running OAC ends within one physics step with outcome "stopped" (an
  // action row, no evidence).
  sim::ValidationOptions validation;
  ProposalOptions proposals;
  // Called with one progress line per phase/step ("approach", ...); may be empty.
  std::function<void(const std::string&)> progress;
  std::function<void(const PhaseProgress&)> phase;  // as each phase begins; may be empty
};

class Session {
 public:
  // `world` is borrowed (must outlive the session; compiled with two hands).
  // Errors: the scene does not exist, its robot cannot be loaded, no hands.
  static Result<Session> Open(memory::Memory* memory, std::int64_t scene_id, sim::World* world,
                              std::string world_path, const Library* library, const SessionOptions& options = {});
  // Opens the world from a path or bundled name itself (afford oac run).
  static Result<Session> Open(memory::Memory* memory, std::int64_t scene_id, const std::string& world,
                              const Library* library, const SessionOptions& options = {});
  Session(Session&&) noexcept;
  Session& operator=(Session&&) noexcept;
  ~Session();

  // Moves the robot base (reachability and the head views follow).
  void SetBase(const sim::RigidPose& X_WB);
  sim::RigidPose base() const;

  Result<std::vector<ProposalGroup>> Propose(const ProposalOptions& options) const;
  Result<std::vector<ProposalGroup>> Propose() const;  // with SessionOptions::proposals
  // Errors (nothing runs, nothing is written): unknown OAC or primitive, no
  // such proposal ("proposal 7 of push-away on primitive 3 does not exist (0..2)"),
  // a precondition that fails without force ("precondition E(Push) >= 0.5
  // fails: E = 0.31 at pose 118 (b 0.12, d 0.50)"), parameters out of range,
  // unreachable poses, a primitive type the action cannot take.
  Result<RunResult> Run(const RunRequest& request);

  const fusion::FusedScene& fused() const;
  const std::vector<fusion::Observation>& log() const;
  std::int64_t scene_id() const;
  sim::World& world();
  const Library& library() const;

 private:
  Session();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The sample of s nearest X by the observation kernel's distance (position
// / σ_pos, rotation through the quaternion dot; SPEC §4): where an explicit
// pose's belief is read.
std::size_t NearestSample(const sampling::Sampling& s, const sim::RigidPose& X);

// Poses from a file: {"poses": [{"position": [x,y,z], "rotation": [w,x,y,z]}, ...]}
// (one or two). Errors name the file and the field.
Result<std::vector<sim::RigidPose>> ReadPoseFile(const std::string& path);

}  // namespace afford::oac
