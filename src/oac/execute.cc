// Executing OACs in a simulated world (execute.h).
#include "afford/oac/execute.h"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>

#include "afford/core/file.h"
#include "afford/sim/hands.h"
#include "afford/sim/validate.h"

namespace afford::oac {
namespace {

using nlohmann::json;
using sim::RigidPose;

float E(float b, float d) { return belief::Expected(belief::Mass{b, d}); }


// b, d of node at the pose (pair: at the pair, from the retained best pairs;
// *bound = true when the pair is not among them and the weakest retained
// pair's value is given as an upper bound).
belief::Mass BeliefAt(const fusion::FusedScene& f, int node, std::size_t pi, const std::vector<std::size_t>& poses,
                      bool* bound) {
  *bound = false;
  const auto level = f.hierarchy().nodes()[static_cast<std::size_t>(node)].level;
  const auto& ev = f.evaluation(pi);
  if (level == hierarchy::Level::kPrimitive) return ev.primitive_values[static_cast<std::size_t>(node)];
  if (level == hierarchy::Level::kPose) {
    const belief::Field* fld = f.Field(node, pi);
    return fld ? belief::Mass{fld->b[poses[0]], fld->d[poses[0]]} : belief::Mass{0, 0};
  }
  const auto& best = ev.best_pairs[static_cast<std::size_t>(node)];
  const auto i = static_cast<std::uint32_t>(std::min(poses[0], poses[1]));
  const auto j = static_cast<std::uint32_t>(std::max(poses[0], poses[1]));
  for (const auto& bp : best)
    if (bp.i == i && bp.j == j) return {bp.b, bp.d};
  *bound = true;
  return best.empty() ? belief::Mass{0, 0} : belief::Mass{best.back().b, best.back().d};
}

double Measured(const Measure& m, const sim::ProgramResult& r) {
  if (m.quantity == "displacement") return r.displacement;
  if (m.quantity == "rotation") return r.rotation;
  if (m.quantity == "max_rise") return r.max_rise;
  if (m.quantity == "joint") return r.joint;
  if (m.quantity == "grasped") return r.grasped ? 1 : 0;
  if (m.quantity == "contact") return r.contact ? 1 : 0;
  return 0;
}

Eigen::Vector3d Center(const geometry::Primitive& p) {
  if (const auto* s = p.sphere()) return s->center;
  return p.box.center;
}

}  // namespace

struct Session::Impl {
  memory::Memory* memory = nullptr;
  const Library* library = nullptr;
  SessionOptions options;
  std::unique_ptr<sim::World> owned;
  sim::World* world = nullptr;
  std::unique_ptr<sim::ValidationSession> vs;
  std::unique_ptr<sim::ProgramRunner> programs;

  // The OAC's poses for the request, with the samples they are read at.
  Status ResolvePoses(const Oac& o, std::size_t pi, const RunRequest& q, std::vector<RigidPose>* X,
                      std::vector<std::size_t>* idx) const;
  Status CheckPreconditions(const Oac& o, std::size_t pi, const std::vector<std::size_t>& idx) const;
  Result<RunResult> RunValidation(const Oac& o, std::size_t pi, const RunRequest& q, RunResult r);
  Result<RunResult> RunExecution(const Oac& o, std::size_t pi, const RunRequest& q, RunResult r);
  void Progress(const std::string& line) const {
    if (options.progress) options.progress(line);
  }
  void Phase(const Oac& o, int index, int phases, std::string phase, double t) const {
    if (options.phase) options.phase(PhaseProgress{o.name, index, phases, std::move(phase), t});
  }
};

Session::Session() : impl_(std::make_unique<Impl>()) {}
Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;
Session::~Session() = default;

Result<Session> Session::Open(memory::Memory* memory, std::int64_t scene_id, sim::World* world, std::string world_path,
                              const Library* library, const SessionOptions& options) {
  if (auto s = options.proposals.Validate(); !s) return s.error();
  auto vs = sim::ValidationSession::Open(memory, scene_id, world, std::move(world_path), options.validation);
  if (!vs) return vs.error();
  sim::ActionOptions ao = options.validation.action;
  ao.hands.hands = 2;
  auto pr = sim::ProgramRunner::Create(world, vs->robot(), ao);
  if (!pr) return pr.error();
  Session s;
  s.impl_->memory = memory;
  s.impl_->library = library;
  s.impl_->options = options;
  s.impl_->world = world;
  s.impl_->vs = std::make_unique<sim::ValidationSession>(std::move(*vs));
  s.impl_->programs = std::make_unique<sim::ProgramRunner>(std::move(*pr));
  return s;
}

Result<Session> Session::Open(memory::Memory* memory, std::int64_t scene_id, const std::string& world,
                              const Library* library, const SessionOptions& options) {
  auto path = sim::ResolveWorld(world);
  if (!path) return path.error();
  auto record = memory->Scene(scene_id);
  if (!record) return record.error();
  auto robot = hierarchy::LoadEmbodiment(record->robot);
  if (!robot) return robot.error();
  sim::HandOptions ho = options.validation.action.hands;
  ho.hands = 2;
  auto w = sim::World::Load(*path, sim::HandsMjcf(*robot, ho));
  if (!w) return w.error();
  auto owned = std::make_unique<sim::World>(std::move(*w));
  auto s = Open(memory, scene_id, owned.get(), *path, library, options);
  if (!s) return s.error();
  s->impl_->owned = std::move(owned);
  return s;
}

void Session::SetBase(const RigidPose& X_WB) { impl_->vs->SetBase(X_WB); }
RigidPose Session::base() const { return impl_->world->RobotBase(); }
const fusion::FusedScene& Session::fused() const { return impl_->vs->scene().fused; }
const std::vector<fusion::Observation>& Session::log() const { return impl_->vs->scene().log; }
std::int64_t Session::scene_id() const { return impl_->vs->scene_id(); }
sim::World& Session::world() { return *impl_->world; }
const Library& Session::library() const { return *impl_->library; }

Result<std::vector<ProposalGroup>> Session::Propose(const ProposalOptions& options) const {
  return oac::Propose(fused(), log(), *impl_->library, &impl_->vs->reach(), options);
}
Result<std::vector<ProposalGroup>> Session::Propose() const { return Propose(impl_->options.proposals); }

Status Session::Impl::ResolvePoses(const Oac& o, std::size_t pi, const RunRequest& q, std::vector<RigidPose>* X,
                                   std::vector<std::size_t>* idx) const {
  const fusion::FusedScene& f = vs->scene().fused;
  const std::size_t hands = o.bimanual ? 2 : 1;
  if (!q.poses.empty()) {
    if (q.poses.size() != hands)
      return Fail(o.name, " takes ", hands, hands == 1 ? " pose" : " poses", ", got ", q.poses.size());
    *X = q.poses;
    if (!q.pose_indices.empty()) {
      if (q.pose_indices.size() != hands) return Fail("pose_indices: expected ", hands, ", got ", q.pose_indices.size());
      for (std::size_t j : q.pose_indices)
        if (j >= f.sampling(pi).size())
          return Fail("pose_indices: sample ", j, " is not in primitive ", f.primitive(pi).id, "'s ",
                      f.sampling(pi).size(), " samples");
      *idx = q.pose_indices;
    } else {
      for (const auto& P : q.poses) idx->push_back(NearestSample(f.sampling(pi), P));
    }
    if (hands == 2 && (*idx)[0] == (*idx)[1]) return Fail("the two poses are at the same sample");
    const auto r = hands == 2 ? vs->reach().Check(q.poses[0], q.poses[1]) : vs->reach().Check(q.poses[0]);
    if (!r.reachable) return Fail("the pose", hands == 2 ? " pair" : "", " is unreachable from the robot base: ", r.reason);
    return {};
  }
  if (q.proposal < 0) return Fail("proposal: expected an index >= 0, got ", q.proposal);
  ProposalOptions po = options.proposals;  // the proposals `afford oac propose --top K` shows
  po.primitive_id = f.primitive(pi).id;
  po.oacs = {o.name};
  Oac relaxed = o;  // with force, preconditions do not filter the proposals
  if (q.force) relaxed.preconditions.clear();
  auto lib = Library::FromOacs({relaxed});
  if (!lib) return lib.error();
  auto groups = oac::Propose(f, vs->scene().log, *lib, &vs->reach(), po);
  if (!groups) return groups.error();
  const ProposalGroup& g = groups->front();
  if (q.proposal >= static_cast<long>(g.proposals.size())) {
    std::string why;
    for (const auto& fc : g.filtered)
      why += (why.empty() ? "; filtered: " : ", ") + fc.filter + " " + std::to_string(fc.removed) + " (e.g. " +
             fc.example + ")";
    return Fail("proposal ", q.proposal, " of ", o.name, " on primitive ", g.primitive_id, " does not exist (",
                g.proposals.empty() ? std::string("none") : "0.." + std::to_string(g.proposals.size() - 1), ")", why);
  }
  *X = g.proposals[static_cast<std::size_t>(q.proposal)].X;
  *idx = g.proposals[static_cast<std::size_t>(q.proposal)].poses;
  return {};
}

Status Session::Impl::CheckPreconditions(const Oac& o, std::size_t pi, const std::vector<std::size_t>& idx) const {
  const fusion::FusedScene& f = vs->scene().fused;
  for (const Condition& k : o.preconditions) {
    const int node = f.hierarchy().Find(k.affordance);
    const bool pair_node = f.hierarchy().nodes()[static_cast<std::size_t>(node)].level == hierarchy::Level::kPair;
    // A pose-level condition of a bimanual OAC holds at both poses.
    for (std::size_t h = 0; h < (pair_node ? 1 : idx.size()); ++h) {
      bool bound = false;
      const std::vector<std::size_t> at = pair_node ? idx : std::vector<std::size_t>{idx[h]};
      const belief::Mass m = BeliefAt(f, node, pi, at, &bound);
      const double v = k.on == Condition::On::kE ? E(m.b, m.d) : m.b;
      if (v >= k.min && !bound) continue;
      char buf[240];
      std::snprintf(buf, sizeof buf, "precondition %s fails: %s %s %.2f at pose %zu%s (b %.2f, d %.2f); --force runs it anyway",
                    k.ToString().c_str(), k.on == Condition::On::kE ? "E" : "b", bound ? "<=" : "=", v, at[0],
                    at.size() > 1 ? (" / " + std::to_string(at[1])).c_str() : "", m.b, m.d);
      return Fail(buf);
    }
  }
  return {};
}

Result<RunResult> Session::Run(const RunRequest& q) {
  auto got = impl_->library->Get(q.oac);
  if (!got) return got.error();
  const Oac& o = **got;
  const fusion::FusedScene& f = fused();
  const int i = f.PrimitiveIndex(q.primitive_id);
  if (i < 0) return Fail("primitive ", q.primitive_id, " is not in scene ", scene_id());
  const auto pi = static_cast<std::size_t>(i);
  if (auto s = CheckPrimitive(o, f.primitive(pi)); !s) return s.error();
  if (auto v = o.Values(q.parameters); !v) return v.error();
  RunResult r;
  r.oac = o.name;
  r.kind = o.kind;
  r.primitive_id = q.primitive_id;
  r.affordance = o.affordance;
  r.base = base();
  if (auto s = impl_->ResolvePoses(o, pi, q, &r.poses, &r.pose_indices); !s) return s.error();
  if (!q.force)
    if (auto s = impl_->CheckPreconditions(o, pi, r.pose_indices); !s) return s.error();
  const int ev = f.hierarchy().Find(o.evidence == "none" ? o.affordance : o.evidence);
  bool bound = false;
  const belief::Mass before = BeliefAt(f, ev, pi, r.pose_indices, &bound);
  r.b_before = before.b;
  r.d_before = before.d;
  r.e_before = E(before.b, before.d);
  impl_->Progress(o.name + " on primitive " + std::to_string(q.primitive_id) + ": " + std::string(ToString(o.kind)) +
                  ", " + std::to_string(o.program.size()) + " phases");
  auto res = o.kind == Kind::kValidation ? impl_->RunValidation(o, pi, q, std::move(r))
                                         : impl_->RunExecution(o, pi, q, std::move(r));
  if (!res) return res.error();
  const belief::Mass after = BeliefAt(fused(), ev, pi, res->pose_indices, &bound);
  res->b_after = after.b;
  res->d_after = after.d;
  res->e_after = E(after.b, after.d);
  return res;
}

Result<RunResult> Session::Impl::RunValidation(const Oac& o, std::size_t pi, const RunRequest& q, RunResult r) {
  hierarchy::ActionLimits limits = vs->robot().actions;
  for (const auto& [name, value] : q.parameters)
    if (double* field = ActionLimit(limits, name)) *field = value;
  vs->SetLimits(limits);
  const RigidPose* X2 = r.poses.size() > 1 ? &r.poses[1] : nullptr;
  Phase(o, 0, 1, "validate", 0);
  auto st = vs->ValidateAt(o.affordance, r.primitive_id, r.poses[0], X2, r.pose_indices[0], o.name);
  vs->SetLimits(vs->robot().actions);
  if (!st) return st.error();
  r.outcome = st->result.stopped ? "stopped" : std::string(sim::ToString(st->result.outcome));
  r.reason = st->result.reason;
  r.measured = st->result.outcome == sim::Outcome::kConfirmed ? 1 : 0;
  r.touched = st->result.touched;
  r.moved = st->result.moved;
  r.action_id = st->action_id;
  r.observation_id = st->observation_id;
  r.ms = st->result.wall_ms;
  r.details = st->result.ToJson();
  Progress(o.name + ": " + r.outcome + " (" + r.reason + ")");
  return r;
}

Result<RunResult> Session::Impl::RunExecution(const Oac& o, std::size_t pi, const RunRequest& q, RunResult r) {
  const fusion::FusedScene& f = vs->scene().fused;
  auto phases = o.Bind(q.parameters);
  if (!phases) return phases.error();
  auto values = o.Values(q.parameters);
  sim::ProgramRequest pq;
  pq.poses = r.poses;
  pq.phases = std::move(*phases);
  sim::TurnAxis(f.primitive(pi), &pq.axis, &pq.center);
  if (!o.Has(sim::PhaseType::kRotate)) pq.center = Center(f.primitive(pi));
  pq.base = world->RobotBase();
  pq.path = q.path;
  pq.keep_effect = true;
  const int n = static_cast<int>(pq.phases.size());
  pq.on_phase = [&](int k, double t) { Phase(o, k, n, std::string(sim::ToString(pq.phases[static_cast<std::size_t>(k)].type)), t); };
  auto pr = programs->Run(pq);
  if (!pr) return pr.error();
  const sim::ProgramResult& p = *pr;
  double min = o.success.min;
  if (!o.success.parameter.empty()) min = o.success.factor * values->at(o.success.parameter);
  r.measured = Measured(o.success, p);
  // Nothing was tried when an approach was blocked before its pose, or the
  // simulation failed: inconclusive, no evidence (SPEC §11).
  const bool untried = p.unstable || p.blocked;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s = %.3f (need %s = %.3f)", o.success.quantity.c_str(), r.measured,
                o.success.ToString().c_str(), min);
  r.outcome = p.stopped ? "stopped" : untried ? "inconclusive" : r.measured >= min ? "success" : "failed";
  r.reason = p.reason.empty() ? std::string(buf) : p.reason + "; " + buf;
  r.touched = p.touched;
  r.moved = p.moved;
  r.ms = p.wall_ms;
  json details = json::parse(p.ToJson());
  details["oac"] = o.name;
  details["primitive"] = r.primitive_id;
  details["outcome"] = r.outcome;
  details["measure"] = o.success.ToString();
  details["measured"] = r.measured;
  details["required"] = min;
  details["parameters"] = *values;
  details["base"] = sim::PoseToJson(pq.base);
  details["hand_poses"] = json::array();
  for (const auto& X : r.poses) details["hand_poses"].push_back(sim::PoseToJson(X));
  details["world"] = vs->world_path();
  memory::ActionRecord a;
  a.name = o.name;
  a.outcome = r.outcome;
  a.details = details.dump();
  r.details = a.details;
  std::optional<fusion::Observation> obs;
  if (!untried && o.evidence != "none") {
    obs = fusion::Selective(o.evidence, r.primitive_id, sim::ObservationPose(r.poses[0]), r.outcome == "success",
                            options.validation.eta);
    const int ev = f.hierarchy().Find(o.evidence);
    if (f.hierarchy().nodes()[static_cast<std::size_t>(ev)].level == hierarchy::Level::kPair) {
      obs->kind = fusion::ObservationKind::kSelectivePair;
      obs->pose2 = sim::ObservationPose(r.poses.size() > 1 ? r.poses[1] : r.poses[0]);
    }
    obs->source = fusion::Source::kValidation;
  }
  auto ids = vs->Record(a, obs ? &*obs : nullptr);
  if (!ids) return ids.error();
  r.action_id = ids->first;
  r.observation_id = ids->second;
  Progress(o.name + ": " + r.outcome + " (" + r.reason + ")");
  return r;
}

Result<std::vector<OacStats>> Statistics(const memory::Memory& memory, std::int64_t scene_id) {
  std::vector<std::int64_t> scenes;
  if (scene_id > 0) {
    scenes.push_back(scene_id);
  } else {
    auto all = memory.Scenes();
    if (!all) return all.error();
    for (const auto& s : *all) scenes.push_back(s.id);
  }
  std::map<std::pair<std::string, int>, OacStats> acc;
  for (std::int64_t id : scenes) {
    auto actions = memory.Actions(id);
    if (!actions) return actions.error();
    for (const auto& a : *actions) {
      const json d = json::parse(a.details, nullptr, false);
      const int prim = d.is_object() && d.contains("primitive") && d["primitive"].is_number_integer()
                           ? d["primitive"].get<int>()
                           : 0;
      auto add = [&](int p) {
        OacStats& s = acc[{a.name, p}];
        s.oac = a.name;
        s.primitive_id = p;
        ++s.attempts;
        s.successes += a.outcome == "success" || a.outcome == "confirmed";
        s.inconclusive += a.outcome == "inconclusive";
      };
      add(0);  // all primitives
      if (prim != 0) add(prim);
    }
  }
  std::vector<OacStats> out;
  for (auto& [k, v] : acc) out.push_back(v);
  return out;
}

std::size_t NearestSample(const sampling::Sampling& s, const RigidPose& X) {
  const belief::KernelOptions k;
  const Eigen::Quaterniond q(X.R);
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < s.size(); ++j) {
    const Eigen::Isometry3d P = s.Pose(j);
    const double dt = (P.translation() - X.t).squaredNorm() / (k.sigma_pos * k.sigma_pos);
    const double dq = 1.0 - std::fabs(Eigen::Quaterniond(P.rotation()).dot(q));
    const double d = dt + 4.0 * dq / (k.sigma_rot * k.sigma_rot);
    if (d < best_d) {
      best_d = d;
      best = j;
    }
  }
  return best;
}

Result<std::vector<RigidPose>> ReadPoseFile(const std::string& path) {
  auto text = ReadFile(path);
  if (!text) return text.error();
  const json j = json::parse(*text, nullptr, false);
  if (j.is_discarded()) return Fail(path, ": not valid JSON");
  if (!j.is_object() || !j.contains("poses") || !j["poses"].is_array())
    return Fail(path, ": expected {\"poses\": [{\"position\": [x,y,z], \"rotation\": [w,x,y,z]}, ...]}");
  const json& ps = j["poses"];
  if (ps.empty() || ps.size() > 2) return Fail(path, ": poses: expected one or two poses, got ", ps.size());
  std::vector<RigidPose> out;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    auto X = sim::PoseFromJson(ps[k], path + ": poses[" + std::to_string(k) + "]");
    if (!X) return X.error();
    out.push_back(*X);
  }
  return out;
}

}  // namespace afford::oac
