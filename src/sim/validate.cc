// Validation in simulation into the memory (validate.h).
#include "afford/sim/validate.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "afford/hierarchy/embodiment.h"
#include "afford/selection/pose_candidates.h"

namespace afford::sim {

fusion::Pose ObservationPose(const RigidPose& X) {
  const Eigen::Quaterniond q(X.R);
  fusion::Pose p;
  p.t = {static_cast<float>(X.t.x()), static_cast<float>(X.t.y()), static_cast<float>(X.t.z())};
  p.q = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
  return p;
}

nlohmann::json PoseToJson(const RigidPose& X) {
  const Eigen::Quaterniond q(X.R);
  return {{"position", {X.t.x(), X.t.y(), X.t.z()}}, {"rotation", {q.w(), q.x(), q.y(), q.z()}}};
}

namespace {
bool Numbers(const nlohmann::json& j, std::size_t n, double* out) {
  if (!j.is_array() || j.size() != n) return false;
  for (std::size_t k = 0; k < n; ++k) {
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>())) return false;
    out[k] = j[k].get<double>();
  }
  return true;
}
}  // namespace

Result<RigidPose> PoseFromJson(const nlohmann::json& j, const std::string& at) {
  if (!j.is_object()) return Fail(at, ": expected {\"position\": [x,y,z], \"rotation\": [w,x,y,z]}");
  double t[3], q[4];
  if (!Numbers(j.value("position", nlohmann::json()), 3, t)) return Fail(at, ".position: expected 3 numbers (m)");
  if (!Numbers(j.value("rotation", nlohmann::json()), 4, q))
    return Fail(at, ".rotation: expected 4 numbers [w, x, y, z]");
  const Eigen::Quaterniond qq(q[0], q[1], q[2], q[3]);
  if (std::fabs(qq.norm() - 1) > 1e-3)
    return Fail(at, ".rotation: expected a unit quaternion [w, x, y, z], |q| = ", qq.norm());
  RigidPose X;
  X.t = {t[0], t[1], t[2]};
  X.R = qq.normalized().toRotationMatrix();
  return X;
}

Result<Eigen::Vector3d> Vec3FromJson(const nlohmann::json& j, const std::string& at) {
  double v[3];
  if (!Numbers(j, 3, v)) return Fail(at, ": expected [x, y, z] (finite numbers, m)");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Result<std::string> ResolveWorld(const std::string& w) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(w, ec)) return w;
  const std::string bundled = hierarchy::DataDir() + "/worlds/" + w + ".xml";
  if (w.find('/') == std::string::npos && std::filesystem::is_regular_file(bundled, ec)) return bundled;
  return Fail("unknown world '", w, "' (not a file, and no bundled world ", bundled, ")");
}

Status ValidationOptions::Validate() const {
  if (!(eta >= 0 && eta <= 1)) return Fail("eta: expected a number in [0, 1], got ", eta);
  if (best < 1) return Fail("best: expected a count >= 1, got ", best);
  return action.Validate();
}

ValidationSession::ValidationSession(ValidationSession&&) noexcept = default;
ValidationSession& ValidationSession::operator=(ValidationSession&&) noexcept = default;
ValidationSession::~ValidationSession() = default;

Result<ValidationSession> ValidationSession::Open(memory::Memory* memory, std::int64_t scene_id,
                                                  const std::string& world, const ValidationOptions& options) {
  if (auto s = options.Validate(); !s) return s.error();
  auto path = ResolveWorld(world);
  if (!path) return path.error();
  auto record = memory->Scene(scene_id);
  if (!record) return record.error();
  auto robot = hierarchy::LoadEmbodiment(record->robot);
  if (!robot) return robot.error();
  HandOptions ho = options.action.hands;
  ho.hands = 2;
  auto w = World::Load(*path, HandsMjcf(*robot, ho));
  if (!w) return w.error();
  auto owned = std::make_unique<World>(std::move(*w));
  auto s = OpenOn(memory, scene_id, owned.get(), *path, options);
  if (!s) return s.error();
  s->owned_world_ = std::move(owned);
  return s;
}

Result<ValidationSession> ValidationSession::Open(memory::Memory* memory, std::int64_t scene_id, World* world,
                                                  std::string world_path, const ValidationOptions& options) {
  if (auto s = options.Validate(); !s) return s.error();
  return OpenOn(memory, scene_id, world, std::move(world_path), options);
}

Result<ValidationSession> ValidationSession::OpenOn(memory::Memory* memory, std::int64_t scene_id, World* world,
                                                    std::string world_path, const ValidationOptions& options) {
  fusion::FusedScene::Options fo;
  fo.evaluation.bimanual = true;
  fo.evaluation.best = options.best;
  auto loaded = memory::LoadScene(*memory, scene_id, fo);
  if (!loaded) return loaded.error();
  auto robot = hierarchy::LoadEmbodiment(loaded->record.robot);
  if (!robot) return robot.error();
  ActionOptions ao = options.action;
  ao.hands.hands = 2;
  ValidationSession s;
  s.memory_ = memory;
  s.scene_id_ = scene_id;
  s.world_path_ = std::move(world_path);
  s.options_ = options;
  s.options_.action = ao;
  s.robot_ = *robot;
  s.scene_ = std::make_unique<memory::LoadedScene>(std::move(*loaded));
  s.world_ = world;
  auto runner = ActionRunner::Create(s.world_, s.robot_, ao);
  if (!runner) return runner.error();
  s.runner_ = std::make_unique<ActionRunner>(std::move(*runner));
  s.reach_ = std::make_unique<Reach>(s.robot_.reach, s.world_->RobotBase());
  return s;
}

void ValidationSession::SetBase(const RigidPose& X_WB) {
  world_->SetRobotBase(X_WB);
  reach_->SetBase(X_WB);
}

void ValidationSession::SetLimits(const hierarchy::ActionLimits& limits) { runner_->set_limits(limits); }

Status ValidationSession::CheckPose(int node, int primitive_id, long pose, long pose2, std::size_t* prim) const {
  const fusion::FusedScene& f = scene_->fused;
  const int i = f.PrimitiveIndex(primitive_id);
  if (i < 0) return Fail("primitive ", primitive_id, " is not in scene ", scene_id_);
  *prim = static_cast<std::size_t>(i);
  const auto n = static_cast<long>(f.sampling(*prim).size());
  const bool pair = f.hierarchy().nodes()[static_cast<std::size_t>(node)].level == hierarchy::Level::kPair;
  if (pose < 0 || pose >= n) return Fail("pose ", pose, " is not a pose of primitive ", primitive_id, " (0..", n - 1, ")");
  if (pair && (pose2 < 0 || pose2 >= n || pose2 == pose))
    return Fail("a pair affordance needs a second pose (0..", n - 1, ", not ", pose, "), got ", pose2);
  if (!pair && pose2 >= 0) return Fail("a single-pose affordance takes no second pose");
  return {};
}

Result<ValidationStep> ValidationSession::Validate(const std::string& affordance, int primitive_id, long pose,
                                                   long pose2) {
  const fusion::FusedScene& f = scene_->fused;
  const int node = f.hierarchy().Find(affordance);
  if (node < 0) return Fail("affordance '", affordance, "' is not a node of the hierarchy");
  std::size_t pi = 0;
  if (auto s = CheckPose(node, primitive_id, pose, pose2, &pi); !s) return s.error();
  const auto& s = f.sampling(pi);
  const RigidPose X = RigidPose::FromIsometry(s.Pose(static_cast<std::size_t>(pose)));
  const RigidPose X2 = pose2 >= 0 ? RigidPose::FromIsometry(s.Pose(static_cast<std::size_t>(pose2))) : RigidPose{};
  auto st = ValidateAt(affordance, primitive_id, X, pose2 >= 0 ? &X2 : nullptr, static_cast<std::size_t>(pose));
  if (st) st->pose2 = pose2;
  return st;
}

Result<ValidationStep> ValidationSession::ValidateAt(const std::string& affordance, int primitive_id,
                                                     const RigidPose& X_WE, const RigidPose* X_WE2, std::size_t pose,
                                                     const std::string& action_name) {
  fusion::FusedScene& f = scene_->fused;
  const int node = f.hierarchy().Find(affordance);
  if (node < 0) return Fail("affordance '", affordance, "' is not a node of the hierarchy");
  auto type = ActionForAffordance(affordance);
  if (!type) return type.error();
  const int i = f.PrimitiveIndex(primitive_id);
  if (i < 0) return Fail("primitive ", primitive_id, " is not in scene ", scene_id_);
  const auto pi = static_cast<std::size_t>(i);
  const bool pair = f.hierarchy().nodes()[static_cast<std::size_t>(node)].level == hierarchy::Level::kPair;
  if (pair != (X_WE2 != nullptr)) return Fail(affordance, pair ? " needs a pose pair" : " takes one pose");
  if (pose >= f.sampling(pi).size()) return Fail("pose ", pose, " is not a pose of primitive ", primitive_id);
  if (auto s = CheckPrimitiveType(*type, f.primitive(pi)); !s) return s.error();

  ValidationStep st;
  st.affordance = affordance;
  st.primitive_id = primitive_id;
  st.pose = pose;
  st.X_WE = X_WE;
  if (X_WE2) st.X_WE2 = *X_WE2;
  st.reach = X_WE2 ? reach_->Check(st.X_WE, st.X_WE2) : reach_->Check(st.X_WE);
  if (!st.reach.reachable)
    return Fail("the pose", X_WE2 ? " pair" : "", " on primitive ", primitive_id,
                " is unreachable from the robot base: ", st.reach.reason);

  ActionRequest q;
  q.type = *type;
  q.X_WE = st.X_WE;
  q.X_WE2 = st.X_WE2;
  q.keep_effect = options_.keep_effect;
  TurnAxis(f.primitive(pi), &q.axis, &q.center);
  auto r = runner_->Run(q);
  if (!r) return r.error();
  st.result = std::move(*r);

  // Provenance with the action; then the observation, linked to it.
  nlohmann::json details = nlohmann::json::parse(st.result.ToJson());
  details["affordance"] = affordance;
  details["primitive"] = primitive_id;
  details["pose"] = pose;
  details["world"] = world_path_;
  details["robot"] = robot_.name;
  details["base"] = PoseToJson(world_->RobotBase());
  details["hand_pose"] = PoseToJson(st.X_WE);
  if (X_WE2) details["hand_pose2"] = PoseToJson(st.X_WE2);
  memory::ActionRecord a;
  a.scene_id = scene_id_;
  a.name = action_name.empty() ? "validate-" + std::string(ToString(*type)) : action_name;
  a.outcome = std::string(ToString(st.result.outcome));
  a.details = details.dump();

  const belief::Field* fld = f.Field(node, pi);
  if (fld) {
    st.b_before = st.b_after = fld->b[st.pose];
    st.d_before = st.d_after = fld->d[st.pose];
  }
  fusion::Observation o = fusion::Selective(affordance, primitive_id, ObservationPose(st.X_WE),
                                            st.result.outcome == Outcome::kConfirmed, options_.eta);
  if (X_WE2) {
    o.kind = fusion::ObservationKind::kSelectivePair;
    o.pose2 = ObservationPose(st.X_WE2);
  }
  o.source = fusion::Source::kValidation;
  const bool evidence = st.result.outcome != Outcome::kInconclusive;
  auto ids = Record(a, evidence ? &o : nullptr);
  if (!ids) return ids.error();
  st.action_id = ids->first;
  st.observation_id = ids->second;
  if ((fld = f.Field(node, pi))) {
    st.b_after = fld->b[st.pose];
    st.d_after = fld->d[st.pose];
  }
  return st;
}

Result<std::pair<std::int64_t, std::int64_t>> ValidationSession::Record(memory::ActionRecord action,
                                                                        const fusion::Observation* o) {
  action.scene_id = scene_id_;
  if (o) {  // validate before anything is written
    fusion::Observation probe = *o;
    probe.action = action.name;
    if (auto s = scene_->fused.Check(probe); !s) return s.error();
  }
  auto aid = memory_->AddAction(action);
  if (!aid) return aid.error();
  if (!o) return std::pair<std::int64_t, std::int64_t>{*aid, 0};
  fusion::Observation obs = *o;
  obs.action = action.name;
  obs.action_id = *aid;
  auto oid = memory_->AddObservation(scene_id_, obs);
  if (!oid) return oid.error();
  auto stored = memory_->GetObservation(*oid);  // fuse exactly what the log holds
  if (!stored) return stored.error();
  if (auto fr = scene_->fused.Add(*stored); !fr) return fr.error();
  scene_->log.push_back(*stored);
  scene_->fused.Refresh();
  return std::pair<std::int64_t, std::int64_t>{*aid, *oid};
}

Result<std::vector<ValidationStep>> ValidationSession::Loop(const std::string& affordance, int primitive_id,
                                                            int rounds, const selection::Options& strategy,
                                                            std::uint64_t seed) {
  const fusion::FusedScene& f = scene_->fused;
  const int node = f.hierarchy().Find(affordance);
  if (node < 0) return Fail("affordance '", affordance, "' is not a node of the hierarchy");
  if (f.hierarchy().nodes()[static_cast<std::size_t>(node)].level != hierarchy::Level::kPose)
    return Fail("the validation loop chooses single poses; '", affordance, "' is not pose-level (validate pairs one by one)");
  if (auto t = ActionForAffordance(affordance); !t) return t.error();
  if (rounds < 0) return Fail("rounds: expected a count >= 0, got ", rounds);
  if (auto s = strategy.Validate(); !s) return s.error();
  selection::Options so = strategy;
  so.kernel_sigma = 1.0;  // the candidates' points are in kernel units
  std::mt19937_64 rng(seed);
  // Unreachable poses and poses tried without an observation are never chosen.
  std::vector<std::vector<char>> skip(f.primitive_count());
  for (std::size_t i = 0; i < f.primitive_count(); ++i) {
    const auto& s = f.sampling(i);
    const bool typed = CheckPrimitiveType(*ActionForAffordance(affordance), f.primitive(i)).ok();
    skip[i].assign(s.size(), 0);
    for (std::size_t j = 0; j < s.size(); ++j)
      skip[i][j] = !typed || !reach_->Check(RigidPose::FromIsometry(s.Pose(j))).reachable;
  }
  std::vector<ValidationStep> steps;
  for (int r = 0; r < rounds; ++r) {
    auto next = selection::ChoosePose(f, scene_->log, node, primitive_id,
                                      [&](std::size_t i, std::size_t j) { return skip[i][j] != 0; }, so, rng);
    if (!next) return next.error();
    if (!next->found) break;  // nothing left to try
    const std::size_t pi = next->primitive_index, j = next->pose;
    auto st = Validate(affordance, f.primitive(pi).id, static_cast<long>(j));
    if (!st) return st.error();
    st->why = next->choice.reason;
    if (st->observation_id == 0) skip[pi][j] = 1;
    steps.push_back(std::move(*st));
  }
  return steps;
}

}  // namespace afford::sim
