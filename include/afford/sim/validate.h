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
#include <nlohmann/json_fwd.hpp>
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

// An end-effector pose as an observation stores it (float position and a
// unit quaternion w, x, y, z).
fusion::Pose ObservationPose(const RigidPose& X);
// A pose as JSON (provenance, reports): {"position": [x, y, z], "rotation": [w, x, y, z]}.
nlohmann::json PoseToJson(const RigidPose& X);
// The inverse, from an object with those two fields (others ignored): finite
// numbers, |q| = 1 within 1e-3 (normalised). Errors name `at` and the field:
// "p.json: poses[0].rotation: expected a unit quaternion [w, x, y, z], |q| = 2".
Result<RigidPose> PoseFromJson(const nlohmann::json& j, const std::string& at);
// [x, y, z] of finite numbers (metres); errors "<at>: expected [x, y, z] (finite numbers, m)".
Result<Eigen::Vector3d> Vec3FromJson(const nlohmann::json& j, const std::string& at);

struct ValidationOptions {
  float eta = fusion::kEtaValidation;  // certainty of each validation observation
  bool keep_effect = false;            // leave the world as each action left it
  int best = 50;                       // best poses / pairs kept per node (pair proposals)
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
  // The same on a borrowed world (compiled with HandsMjcf(robot, 2 hands);
  // it must outlive the session): a strategy keeps one world across scenes,
  // so what its actions did stays done. `world_path` is for provenance.
  static Result<ValidationSession> Open(memory::Memory* memory, std::int64_t scene_id, World* world,
                                        std::string world_path, const ValidationOptions& options = {});
  ValidationSession(ValidationSession&&) noexcept;
  ValidationSession& operator=(ValidationSession&&) noexcept;
  ~ValidationSession();

  // Moves the robot base: reachability and the world's head views follow.
  void SetBase(const RigidPose& X_WB);
  // Limits of the validation actions (default: the robot's "actions").
  void SetLimits(const hierarchy::ActionLimits& limits);
  const hierarchy::Embodiment& robot() const { return robot_; }

  // Validation at explicit poses (a pilot's adjusted pose): the action runs
  // at X_WE (pair: and X_WE2); the observation is stored at those poses; b, d
  // before and after are read at sample `pose` (the nearest sample). The
  // action row is named `action_name` ("" = "validate-<action>").
  Result<ValidationStep> ValidateAt(const std::string& affordance, int primitive_id, const RigidPose& X_WE,
                                    const RigidPose* X_WE2, std::size_t pose, const std::string& action_name = "");

  // Stores an action row and (when `o` is given) its observation, linked to
  // it, and fuses the observation into the belief. Returns (action id,
  // observation id or 0). The one path by which actions enter the memory.
  Result<std::pair<std::int64_t, std::int64_t>> Record(memory::ActionRecord action, const fusion::Observation* o);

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
  std::int64_t scene_id() const { return scene_id_; }
  const std::string& world_path() const { return world_path_; }
  World& world() { return *world_; }
  ActionRunner& runner() { return *runner_; }
  const Reach& reach() const { return *reach_; }

 private:
  ValidationSession() = default;
  Status CheckPose(int node, int primitive_id, long pose, long pose2, std::size_t* prim) const;
  static Result<ValidationSession> OpenOn(memory::Memory* memory, std::int64_t scene_id, World* world,
                                          std::string world_path, const ValidationOptions& options);
  memory::Memory* memory_ = nullptr;
  std::int64_t scene_id_ = 0;
  std::string world_path_;
  ValidationOptions options_;
  hierarchy::Embodiment robot_;
  std::unique_ptr<memory::LoadedScene> scene_;
  std::unique_ptr<World> owned_world_;  // Open(path): the session's own world
  World* world_ = nullptr;
  std::unique_ptr<ActionRunner> runner_;
  std::unique_ptr<Reach> reach_;
};

}  // namespace afford::sim
