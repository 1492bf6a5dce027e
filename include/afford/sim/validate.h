// afford/sim/validate.h — validation in simulation, into the memory (thesis
// §6.1, SPEC §8, §11; docs/ACTIONS.md): run the validation action of an
// affordance at a sampled pose of a memory scene in a world, record the
// action (outcome, provenance) and its observation, and update the fused
// belief; or let a next-observation strategy choose the poses, N rounds.
//
// Each outcome becomes one observation: a selective one (pair: selective
// pair) on the affordance's node, source validation, certainty eta
// (η_validation 0.7), outcome (1, 0) confirmed or (0, 1) refuted, linked to an
// ActionRecord "validate-<action>" whose details hold the provenance JSON
// (ActionResult::ToJson plus affordance, primitive, pose, world, base pose).
// Inconclusive outcomes record the action and add no observation.
//
// Bad input writes nothing: unknown affordance / primitive / pose index, an
// affordance without a validation action, an action the primitive's type
// cannot take, a pose (pair) unreachable from the world's robot_base. Each is
// a one-line error.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/memory/memory.h"
#include "afford/selection/next_observation.h"
#include "afford/sim/actions.h"
#include "afford/sim/reach.h"
#include "afford/sim/world.h"

namespace afford::sim {

// A world argument: an existing file path, or a bundled name under
// DataDir()/worlds/NAME.xml. Error: "unknown world 'x' (not a file, and no
// bundled world DIR/worlds/x.xml)".
Result<std::string> ResolveWorld(const std::string& path_or_name);

struct ValidationOptions {
  float eta = fusion::kEtaValidation;  // certainty of each validation observation
  bool keep_effect = false;            // leave the world as each action left it
  ActionOptions action;
  Status Validate() const;
};

// One validation: where, what happened, what was stored.
struct ValidationStep {
  std::string affordance;
  int primitive_id = 0;
  std::size_t pose = 0;
  long pose2 = -1;                      // pair actions
  RigidPose X_WE, X_WE2;
  Reachability reach;
  ActionResult result;
  std::int64_t action_id = 0;           // memory row of the action
  std::int64_t observation_id = 0;      // 0: inconclusive, no observation
  double b_before = 0, d_before = 0, b_after = 0, d_after = 0;  // fused belief at the pose
  std::string why;                      // the strategy's reason (loop only)
};

class ValidationSession {
 public:
  // Opens scene `scene_id` of `memory` (fused belief rebuilt from its log)
  // and the world (its robot's hands compiled in, robot from the scene).
  static Result<ValidationSession> Open(memory::Memory* memory, std::int64_t scene_id, const std::string& world,
                                        const ValidationOptions& options = {});

  // Validates `affordance` at pose `pose` (pair affordances: and `pose2`) of
  // primitive `primitive_id`.
  Result<ValidationStep> Validate(const std::string& affordance, int primitive_id, long pose, long pose2 = -1);

  // `rounds` validations of a pose-level affordance, each at the pose the
  // strategy chooses among the reachable, not yet validated poses (of
  // primitive_id, 0 = every primitive). Stops early (no error) when no
  // candidate is left. Errors: as Validate, pair affordances.
  Result<std::vector<ValidationStep>> Loop(const std::string& affordance, int primitive_id, int rounds,
                                           const selection::Options& strategy, std::uint64_t seed);

  const memory::LoadedScene& scene() const { return *scene_; }
  World& world() { return *world_; }
  const Reach& reach() const { return *reach_; }

 private:
  ValidationSession() = default;
  Status CheckPose(int node, int primitive_id, long pose, long pose2, std::size_t* prim) const;
  memory::Memory* memory_ = nullptr;
  std::int64_t scene_id_ = 0;
  std::string world_path_;
  ValidationOptions options_;
  hierarchy::Embodiment robot_;
  std::unique_ptr<memory::LoadedScene> scene_;
  std::unique_ptr<World> world_;
  std::unique_ptr<ActionRunner> runner_;
  std::unique_ptr<Reach> reach_;
};

}  // namespace afford::sim
