// The run of a scenario: options, the shared context, base placement (strategy.h).
#include "afford/strategy/strategy.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "afford/core/data_dir.h"
#include "afford/io/primitives_json.h"
#include "afford/sim/camera.h"
#include "afford/sim/hands.h"
#include "afford/strategy/pilot.h"
#include "context.h"

namespace afford::strategy {
namespace internal {

double Ms(Clock::time_point a) { return std::chrono::duration<double, std::milli>(Clock::now() - a).count(); }

double BestE(const fusion::FusedScene& f, const std::string& affordance, std::size_t i) {
  const int node = f.hierarchy().Find(affordance);
  const belief::Field* fld = node >= 0 ? f.Field(node, i) : nullptr;
  double best = 0;
  for (std::size_t j = 0; fld && j < fld->b.size(); ++j)
    best = std::max(best, fld->b[j] + 0.5 * (1.0 - fld->b[j] - fld->d[j]));
  return best;
}

std::string Describe(const geometry::Primitive& p) {
  return "primitive " + std::to_string(p.id) + " (" + std::string(geometry::ToString(p.type())) + ")";
}

Result<std::unique_ptr<Context>> Context::Open(const RunOptions& o, const std::string& world_path,
                                               const std::string& robot, const std::string& db_path) {
  std::unique_ptr<Context> c(new Context);
  c->o_ = o;
  c->world_path_ = world_path;
  auto emb = hierarchy::LoadEmbodiment(robot);
  if (!emb) return emb.error();
  c->robot_ = std::move(*emb);
  auto h = hierarchy::Hierarchy::LoadDefault();
  if (!h) return h.error();
  c->hierarchy_ = std::make_unique<hierarchy::Hierarchy>(std::move(*h));
  auto lib = oac::Library::Load(*c->hierarchy_, o.oacs);
  if (!lib) return lib.error();
  c->library_ = std::make_unique<oac::Library>(std::move(*lib));
  sim::HandOptions ho;
  ho.hands = 2;
  auto w = sim::World::Load(world_path, sim::HandsMjcf(c->robot_, ho));
  if (!w) return w.error();
  c->world_ = std::make_unique<sim::World>(std::move(*w));
  c->start_ = c->base_ = c->world_->RobotBase();
  // Everything loaded: now the output folder and a fresh memory.
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return Fail(o.out, ": cannot create the output folder (", ec.message(), ")");
  const std::string db = db_path.empty() ? o.out + "/memory.db" : db_path;
  if (db_path.empty())
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix, ec);
  auto mem = memory::Memory::Open(db);
  if (!mem) return mem.error();
  c->memory_ = std::make_unique<memory::Memory>(std::move(*mem));
  c->report_.scenario = o.scenario;
  c->report_.world = world_path;
  c->report_.robot = c->robot_.name;
  c->report_.seed = o.seed;
  return c;
}

void Context::Say(const std::string& line) const {
  if (o_.print) o_.print(line);
}

const geometry::Primitive* Context::Match(geometry::PrimitiveType type, const Eigen::Vector3d& centre) const {
  const geometry::Primitive* best = nullptr;
  double dmin = kMatch;
  for (const auto& p : scene_.primitives) {
    const double d = (p.box.center - centre).norm();
    if (p.type() == type && d <= dmin) best = &p, dmin = d;
  }
  return best;
}

Status Context::Perceive(const std::vector<Carried>& carry, const std::string& view, const std::string& file,
                         const Eigen::AlignedBox3d& crop) {
  PerceiveOptions po;
  po.view = view;
  po.file = file;
  po.crop = crop;
  po.seed = o_.seed + 1000 * report_.perceptions.size();  // each perception its own noise
  po.threads = o_.threads;
  po.name = o_.scenario + " #" + std::to_string(report_.perceptions.size() + 1);
  world_->SetRobotBase(base_);
  auto ps = PerceiveIntoMemory(*world_, robot_.name, memory_.get(), po);
  if (!ps) return ps.error();
  scene_ = std::move(*ps);
  points_ = std::make_unique<fusion::PointSet>(scene_.cloud.points);
  std::size_t carried = 0;
  for (const Carried& k : carry) {
    const geometry::Primitive* p = Match(k.type, k.centre);
    auto ob = memory_->GetObservation(k.observation);
    if (!p || !ob) continue;
    ob->primitive_id = p->id;
    ob->action_id = 0;  // the action belongs to the earlier scene (its name stays)
    if (auto id = memory_->AddObservation(scene_.scene_id, *ob); !id) return id.error();
    ++carried;
  }
  session_.reset();
  const auto t0 = Clock::now();  // the session evaluates the hierarchy on the scene: detection
  oac::SessionOptions so;
  so.validation.action.stop = stop_;
  so.phase = phase_;
  auto s = oac::Session::Open(memory_.get(), scene_.scene_id, world_.get(), world_path_, library_.get(), so);
  if (!s) return s.error();
  session_ = std::make_unique<oac::Session>(std::move(*s));
  scene_.detection_ms += Ms(t0);
  session_->SetBase(base_);
  PerceptionStep p;
  p.scene = scene_.scene_id;
  p.base = base_;
  p.views = scene_.views;
  p.primitives = scene_.primitives.size();
  p.free_space_blocked = scene_.free_space_blocked;
  p.perception_ms = scene_.perception_ms;
  p.detection_ms = scene_.detection_ms;
  report_.perceptions.push_back(p);
  report_.time.perception_ms += p.perception_ms;
  report_.time.detection_ms += p.detection_ms;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "perceive from base (%.2f, %.2f): %zu views, %zu primitives, %zu grasps refuted by free space "
                "(scene %lld, %.0f + %.0f ms)%s",
                base_.t.x(), base_.t.y(), p.views, p.primitives, p.free_space_blocked,
                static_cast<long long>(p.scene), p.perception_ms, p.detection_ms,
                carried ? ("; " + std::to_string(carried) + " earlier validations carried over").c_str() : "");
  Say(buf);
  return {};
}

void Context::SetBase(const sim::RigidPose& X_WB) {
  base_ = X_WB;
  world_->SetRobotBase(X_WB);
  if (session_) session_->SetBase(X_WB);
}

const geometry::Primitive* Context::Primitive(int id) const {
  for (const auto& p : scene_.primitives)
    if (p.id == id) return &p;
  return nullptr;
}

Result<std::vector<oac::ProposalGroup>> Context::Propose(const std::vector<std::string>& oacs, int primitive,
                                                         bool reach, int top_k) {
  const auto t0 = Clock::now();
  oac::ProposalOptions po;
  po.oacs = oacs;
  po.primitive_id = primitive;
  po.top_k = top_k;
  Result<std::vector<oac::ProposalGroup>> r =
      reach ? session_->Propose(po) : oac::Propose(session_->fused(), session_->log(), *library_, nullptr, po);
  report_.time.proposal_ms += Ms(t0);
  return r;
}

namespace {

const oac::FilterCount* Filtered(const oac::ProposalGroup& g, const std::string& filter) {
  for (const auto& f : g.filtered)
    if (f.filter == filter) return &f;
  return nullptr;
}

std::string Explain(const oac::ProposalGroup& g) {
  std::string s = std::to_string(g.candidates) + " candidates";
  for (const auto& f : g.filtered) s += ", " + std::to_string(f.removed) + " removed by " + f.filter;
  if (!g.filtered.empty() && !g.filtered.back().example.empty()) s += " (" + g.filtered.back().example + ")";
  return s;
}

}  // namespace

Result<std::optional<Choice>> Context::Choose(const std::string& oac, int primitive, std::string* why,
                                              const Keep& keep, const std::optional<Eigen::Vector3d>& towards) {
  constexpr int top_k = 1 << 20;  // every survivor: ties and `keep` look past the first few
  const std::optional<Choice> none;
  const geometry::Primitive* prim = Primitive(primitive);
  const Eigen::Vector3d goal = towards ? *towards : prim ? prim->box.center : base_.t;
  // Among the proposals tied with the best E, the one nearest the goal whose
  // palm approach is free of observed points (oac::ApproachBlocked).
  auto first = [&](const std::vector<oac::ProposalGroup>& gs) -> const oac::Proposal* {
    if (gs.empty()) return nullptr;
    std::vector<std::pair<double, const oac::Proposal*>> ties;
    double top = -1;
    for (const auto& p : gs.front().proposals) {
      if ((keep && !keep(p)) || p.X.empty()) continue;
      if (top < 0) top = p.e;
      if (p.e < top - kTie) break;  // best first: the rest are worse
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& X : p.X) c += X.t / static_cast<double>(p.X.size());
      ties.emplace_back((c - goal).norm(), &p);
    }
    std::stable_sort(ties.begin(), ties.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    const int pi = session_->fused().PrimitiveIndex(gs.front().primitive_id);
    oac::ProposalOptions po;
    po.points = points_.get();
    for (const auto& [d, p] : ties)
      if (pi < 0 || !oac::ApproachBlocked(session_->fused(), static_cast<std::size_t>(pi), *p, po)) return p;
    return nullptr;
  };
  auto groups = Propose({oac}, primitive, true, top_k);
  if (!groups) return groups.error();
  if (groups->empty()) return (*why = oac + " does not apply to primitive " + std::to_string(primitive)), none;
  if (const oac::Proposal* p = first(*groups)) return std::optional<Choice>(Choice{oac, primitive, *p, "best reachable proposal from here"});
  const oac::ProposalGroup& g = groups->front();
  if (!Filtered(g, "reach")) return (*why = Explain(g)), none;
  auto anywhere = Propose({oac}, primitive, false, top_k);
  if (!anywhere) return anywhere.error();
  const oac::Proposal* target = first(*anywhere);
  if (!target || target->X.empty()) return (*why = Explain(g)), none;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& X : target->X) c += X.t;
  c /= static_cast<double>(target->X.size());
  const sim::RigidPose here = base_;
  SetBase(PlaceBase(c, robot_.reach, here));
  auto again = Propose({oac}, primitive, true, top_k);
  if (!again) return again.error();
  const oac::Proposal* p = first(*again);
  if (!p) {
    *why = Explain(g) + "; from a base in front of it: " + (again->empty() ? "none" : Explain(again->front()));
    SetBase(here);
    return none;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "unreachable from (%.2f, %.2f); base moved to (%.2f, %.2f) facing it", here.t.x(),
                here.t.y(), base_.t.x(), base_.t.y());
  return std::optional<Choice>(Choice{oac, primitive, *p, buf});
}

Result<Step> Context::Execute(const Choice& c, const std::map<std::string, double>& parameters,
                              const std::vector<sim::RigidPose>& poses, bool force) {
  oac::RunRequest q;
  q.oac = c.oac;
  q.primitive_id = c.primitive;
  q.proposal = static_cast<long>(c.proposal.rank);
  q.poses = poses.empty() ? c.proposal.X : poses;  // explicit: the rank depends on Propose's top_k
  if (poses.empty()) q.pose_indices = c.proposal.poses;  // a squared pose's nearest sample may be another
  q.parameters = parameters;
  q.force = force;
  q.path = c.path;
  auto r = session_->Run(q);
  if (!r) return r.error();
  Step s;
  s.oac = r->oac;
  s.primitive = r->primitive_id;
  s.scene = scene_.scene_id;
  s.affordance = r->affordance;
  s.e_before = r->e_before;
  s.e_after = r->e_after;
  s.outcome = r->outcome;
  s.bodies = r->touched;
  s.ms = r->ms;
  s.base = r->base;
  s.poses = r->poses;
  s.measured = r->measured;
  s.action = r->action_id;
  s.observation = r->observation_id;
  s.reason = c.why + "; " + r->reason;
  report_.time.physics_ms += r->ms;
  report_.steps.push_back(s);
  const std::string body = s.bodies.empty() ? "touching nothing" : s.bodies.front();
  char buf[320];
  std::snprintf(buf, sizeof buf, "%s on primitive %d (%s, E %.2f): %s, E %.2f → %.2f — %s", s.oac.c_str(),
                s.primitive, body.c_str(), s.e_before, s.outcome.c_str(), s.e_before, s.e_after, r->reason.c_str());
  Say(buf);
  return s;
}

Status Context::Finish(bool success, const std::string& summary) {
  report_.success = success;
  report_.summary = summary;
  MeasureWorld(*world_, &report_);
  report_.time.total_ms = Ms(t0_);
  Say(std::string(success ? "success: " : "not achieved: ") + summary);
  if (auto s = io::WriteTextFile(o_.out + "/report.json", ReportJson(report_)); !s) return s;
  return io::WriteTextFile(o_.out + "/topview.svg", TopViewSvg(*world_, report_));
}

}  // namespace internal

const std::vector<std::string>& Scenarios() {
  static const std::vector<std::string> k = {"valve", "clear-path", "door", "kitchen", "walkman"};
  return k;
}

Status RunOptions::Validate() const {
  bool known = false;
  for (const auto& s : Scenarios()) known |= s == scenario;
  if (!known) {
    std::string have;
    for (const auto& s : Scenarios()) have += (have.empty() ? "" : ", ") + s;
    return Fail("unknown scenario '", scenario, "' (have: ", have, ")");
  }
  if (out.empty()) return Fail("--out: an output folder is required");
  if (max_attempts < 1) return Fail("max_attempts: expected >= 1, got ", max_attempts);
  if (threads < 0) return Fail("threads: expected >= 0, got ", threads);
  return {};
}

sim::RigidPose PlaceBase(const Eigen::Vector3d& c, const hierarchy::ReachModel& m, const sim::RigidPose& cur) {
  Eigen::Vector3d d = c - cur.t;
  d.z() = 0;
  if (d.norm() < 1e-6) d = Eigen::Vector3d(cur.R(0, 0), cur.R(1, 0), 0);
  d.normalize();
  Eigen::Vector3d s = Eigen::Vector3d::Zero();  // mean shoulder in B
  for (const auto& p : m.shoulders) s += Eigen::Vector3d(p[0], p[1], p[2]);
  if (!m.shoulders.empty()) s /= static_cast<double>(m.shoulders.size());
  const double h = c.z() - cur.t.z() - s.z(), r = 0.5 * (m.min_reach + m.max_reach);
  const double horizontal = std::max(std::sqrt(std::max(r * r - h * h, 0.0)) + s.x(), s.x() + 0.1);
  sim::RigidPose b;
  b.R.col(0) = d;
  b.R.col(2) = Eigen::Vector3d::UnitZ();
  b.R.col(1) = b.R.col(2).cross(d);
  b.t = c - horizontal * d;
  b.t.z() = cur.t.z();
  return b;
}

Result<Report> Run(const RunOptions& o) {
  if (auto s = o.Validate(); !s) return s.error();
  if (!o.pilot.empty() && o.scenario != "walkman")
    return Fail("--pilot: pilot scripts run in the walkman scenario (got '", o.scenario, "')");
  if (!o.pilot.empty()) {  // check the script before anything is written
    auto text = io::ReadTextFile(o.pilot);
    if (!text) return text.error();
    if (auto cmds = ParsePilotScript(*text, o.pilot); !cmds) return cmds.error();
  }
  // Defaults: the bundled world of the scenario's name; WALK-MAN for walkman, else ARMAR-III.
  const std::string robot = !o.robot.empty() ? o.robot : DefaultRobot(o.scenario);
  auto path = sim::ResolveWorldPath(o.world.empty() ? o.scenario : o.world, DataDir());
  if (!path) return path.error();
  auto c = internal::Context::Open(o, *path, robot);
  if (!c) return c.error();
  internal::Context& ctx = **c;
  Status st;
  if (!o.pilot.empty()) st = internal::Pilot(ctx, o.pilot);
  else if (o.scenario == "valve") st = internal::Valve(ctx);
  else if (o.scenario == "clear-path") st = internal::ClearPath(ctx);
  else if (o.scenario == "door") st = internal::Door(ctx);
  else if (o.scenario == "kitchen") st = internal::Kitchen(ctx);
  else st = internal::Walkman(ctx);
  if (!st) return st.error();
  return ctx.report();
}

}  // namespace afford::strategy
