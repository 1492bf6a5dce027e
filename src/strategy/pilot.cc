// Pilot commands: parsing afford.pilot-script/1 and running a script
// (pilot.h; docs/FORMATS.md).
#include "afford/strategy/pilot.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "afford/core/data_dir.h"
#include "afford/geometry/properties.h"
#include "afford/io/primitives_json.h"
#include "afford/sim/camera.h"
#include "afford/sim/hands.h"
#include "afford/sim/validate.h"
#include "context.h"

namespace afford::strategy {
namespace {

using nlohmann::json;
using Type = PilotCommand::Type;

const std::pair<const char*, Type> kTypes[] = {{"perceive", Type::kPerceive}, {"select", Type::kSelect},
                                               {"oac", Type::kOac},           {"proposal", Type::kProposal},
                                               {"shift", Type::kShift},       {"pose", Type::kPose},
                                               {"base", Type::kBase},         {"execute", Type::kExecute}};

}  // namespace

Result<PilotCommand> ParsePilotCommand(const json& j, const std::string& at) {
  if (!j.is_object() || !j.contains("command") || !j["command"].is_string())
    return Fail(at, ": expected an object with a \"command\" string");
  const std::string name = j["command"].get<std::string>();
  PilotCommand c;
  bool known = false;
  for (const auto& [n, t] : kTypes)
    if (name == n) c.type = t, known = true;
  if (!known)
    return Fail(at, ".command: '", name, "' is not a pilot command (perceive, select, oac, proposal, shift, pose, base, execute)");
  auto integer = [&](const char* key, int* out, int min) -> Status {
    if (!j.contains(key)) return {};
    if (!j[key].is_number_integer() || j[key].get<long long>() < min) return Fail(at, ".", key, ": expected an integer >= ", min);
    *out = j[key].get<int>();
    return {};
  };
  switch (c.type) {
    case Type::kSelect:
      if (auto s = integer("primitive", &c.primitive, 1); !s) return s.error();
      if (j.contains("point")) {
        auto v = sim::Vec3FromJson(j["point"], at + ".point");
        if (!v) return v.error();
        c.point = *v;
      }
      if ((c.primitive > 0) == c.point.has_value()) return Fail(at, ": select needs \"primitive\" or \"point\" (one of them)");
      break;
    case Type::kOac:
      if (!j.contains("name") || !j["name"].is_string()) return Fail(at, ".name: expected an OAC name");
      c.name = j["name"].get<std::string>();
      break;
    case Type::kProposal:
      if (auto s = integer("index", &c.index, 0); !s) return s.error();
      break;
    case Type::kShift: {
      if (auto s = integer("hand", &c.hand, 0); !s) return s.error();
      if (c.hand > 1) return Fail(at, ".hand: expected 0 or 1");
      auto v = sim::Vec3FromJson(j.value("delta", json()), at + ".delta");
      if (!v) return v.error();
      if (v->norm() > 0.5) return Fail(at, ".delta: a shift of at most 0.5 m, got ", v->norm());
      c.delta = *v;
      break;
    }
    case Type::kPose: {
      if (auto s = integer("hand", &c.hand, 0); !s) return s.error();
      if (c.hand > 1) return Fail(at, ".hand: expected 0 or 1");
      auto X = sim::PoseFromJson(j, at);
      if (!X) return X.error();
      const Eigen::Quaterniond q(X->R);
      c.point = X->t;
      c.rotation = {q.w(), q.x(), q.y(), q.z()};
      break;
    }
    case Type::kBase:
      if (j.contains("position")) {
        auto v = sim::Vec3FromJson(j["position"], at + ".position");
        if (!v) return v.error();
        c.point = *v;
      }
      if (j.contains("yaw") && !j["yaw"].is_number()) return Fail(at, ".yaw: expected radians");
      c.yaw = j.value("yaw", 0.0);
      break;
    case Type::kExecute:
      if (j.contains("parameters")) {
        if (!j["parameters"].is_object()) return Fail(at, ".parameters: expected an object of numbers");
        for (const auto& [k, v] : j["parameters"].items()) {
          if (!v.is_number()) return Fail(at, ".parameters.", k, ": expected a number");
          c.parameters[k] = v.get<double>();
        }
      }
      if (j.contains("force") && !j["force"].is_boolean()) return Fail(at, ".force: expected true or false");
      c.force = j.value("force", false);
      break;
    case Type::kPerceive:
      break;
  }
  return c;
}

namespace internal {

// How far a click is from a primitive: from its solid (a plane's slab is
// unbounded) and from its bounding box (the plane's extent), the larger.
double ClickDistance(const geometry::Primitive& p, const Eigen::Vector3d& q) {
  const Eigen::Vector3d local = p.box.axes.transpose() * (q - p.box.center);
  const Eigen::Vector3d out = (local.cwiseAbs() - 0.5 * p.box.extents).cwiseMax(0.0);
  return std::max(geometry::SolidDistance(p, q), out.norm());
}

}  // namespace internal

Result<std::vector<PilotCommand>> ParsePilotScript(std::string_view text, std::string_view source) {
  json j = json::parse(text, nullptr, false);
  const std::string src(source);
  if (j.is_discarded()) return Fail(src, ": not valid JSON");
  if (j.is_object()) {
    if (j.value("schema", "") != "afford.pilot-script/1")
      return Fail(src, ": schema: expected \"afford.pilot-script/1\"");
    j = j.value("commands", json());
  }
  if (!j.is_array()) return Fail(src, ": commands: expected a list of pilot commands");
  std::vector<PilotCommand> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    auto c = ParsePilotCommand(j[i], src + ": commands[" + std::to_string(i) + "]");
    if (!c) return c.error();
    out.push_back(std::move(*c));
  }
  return out;
}


// ---------------------------------------------------------------------------
// PilotSession

namespace {

PilotResult Refused(std::string why) {
  PilotResult r;
  r.refused = std::move(why);
  return r;
}

bool SamePoses(const std::vector<sim::RigidPose>& a, const std::vector<sim::RigidPose>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t h = 0; h < a.size(); ++h)
    if ((a[h].t - b[h].t).norm() > 0 || (a[h].R - b[h].R).norm() > 0) return false;
  return true;
}

}  // namespace

std::string DefaultRobot(const std::string& world) { return world == "walkman" ? "walkman" : "armar3"; }

PilotSession::PilotSession(internal::Context& c, std::function<void(const oac::PhaseProgress&)> phase) : c_(&c) {
  c_->SetHooks(&stop_, std::move(phase));
}

PilotSession::~PilotSession() = default;

Result<std::unique_ptr<PilotSession>> PilotSession::Open(const PilotOptions& o) {
  if (o.out.empty()) return Fail("out: an output folder is required");
  RunOptions ro;
  ro.scenario = "pilot";
  ro.world = o.world;
  ro.robot = o.robot.empty() ? DefaultRobot(o.world) : o.robot;
  ro.seed = o.seed;
  ro.out = o.out;
  ro.threads = o.threads;
  ro.oacs = o.oacs;
  ro.print = o.print;
  auto path = sim::ResolveWorldPath(o.world, DataDir());
  if (!path) return path.error();
  auto c = internal::Context::Open(ro, *path, ro.robot, o.db);
  if (!c) return c.error();
  std::unique_ptr<PilotSession> s(new PilotSession(**c, o.phase));
  s->owned_ = std::move(*c);
  if (auto p = s->Perceive(); !p) return p.error();
  return s;
}

Result<PilotResult> PilotSession::Perceive(const std::string& view, const std::string& file,
                                          const Eigen::AlignedBox3d& crop) {
  if (auto s = c_->Perceive({}, view, file, crop); !s) return s.error();
  chosen_ = false, selected_ = 0, oac_.clear(), poses_.clear(), undo_.clear();
  PilotResult r;
  r.perceived = r.selection = true;
  r.line = "perceived scene " + std::to_string(c_->scene().scene_id);
  return r;
}

PilotResult PilotSession::Select(const PilotCommand& k) {
  int best_id = 0;
  double best = 1e9;
  for (const auto& p : c_->scene().primitives) {
    const double d = k.point ? internal::ClickDistance(p, *k.point) : (p.id == k.primitive ? 0 : 1e9);
    if (d < best) best = d, best_id = p.id;
  }
  if (!best_id) return Refused("no primitive " + std::to_string(k.primitive) + " in the latest scene");
  if (best_id != selected_) chosen_ = false, oac_.clear(), poses_.clear(), undo_.clear();
  selected_ = best_id;
  PilotResult r;
  r.selection = true;
  r.line = "pilot: select " + internal::Describe(*c_->Primitive(selected_));
  c_->Say(r.line);
  return r;
}

Result<PilotResult> PilotSession::Choose(const PilotCommand& k) {
  if (!selected_) return Refused("select a primitive first");
  const std::string oac = k.type == PilotCommand::Type::kOac ? k.name : oac_;
  if (oac.empty()) return Refused("choose an OAC first");
  std::string why;
  auto ch = c_->Choose(oac, selected_, &why);
  if (!ch) return ch.error();
  if (!*ch)
    return Refused(oac + " has no reachable proposal on primitive " + std::to_string(selected_) + ": " + why);
  if (k.type == PilotCommand::Type::kProposal) {
    auto groups = c_->Propose({oac}, selected_);
    if (!groups) return groups.error();
    const auto& props = groups->front().proposals;
    if (k.index >= static_cast<int>(props.size()))
      return Refused("proposal " + std::to_string(k.index) + " of " + oac + " does not exist (0.." +
                     std::to_string(props.size() - 1) + ")");
    (*ch)->proposal = props[static_cast<std::size_t>(k.index)];
  }
  chosen_ = true;
  oac_ = oac;
  proposal_ = (*ch)->proposal;
  why_ = "pilot: " + (*ch)->why;
  poses_ = proposal_.X;
  undo_.clear();
  PilotResult r;
  r.selection = true;
  r.line = "pilot: " + oac + " proposal " + std::to_string(proposal_.rank) + " on primitive " + std::to_string(selected_);
  c_->Say(r.line);
  return r;
}

PilotResult PilotSession::Adjust(const PilotCommand& k) {
  if (!chosen_) return Refused("choose an OAC first");
  if (k.hand >= static_cast<int>(poses_.size())) return Refused("the OAC has no hand " + std::to_string(k.hand));
  undo_.push_back(poses_);
  sim::RigidPose& X = poses_[static_cast<std::size_t>(k.hand)];
  if (k.type == PilotCommand::Type::kShift) {
    X.t += k.delta;
  } else {
    X.t = *k.point;
    X.R = Eigen::Quaterniond(k.rotation[0], k.rotation[1], k.rotation[2], k.rotation[3]).normalized().toRotationMatrix();
  }
  const std::string what = k.type == PilotCommand::Type::kShift ? "shifted" : "set";
  why_ += "; pilot " + what + " hand " + std::to_string(k.hand);
  PilotResult r;
  r.selection = true;
  r.line = "pilot: " + what + " hand " + std::to_string(k.hand);
  c_->Say(r.line);
  return r;
}

PilotResult PilotSession::Undo() {
  if (undo_.empty()) return Refused("nothing to undo");
  poses_ = std::move(undo_.back());
  undo_.pop_back();
  PilotResult r;
  r.selection = true;
  r.line = "pilot: undo (" + std::to_string(undo_.size()) + " left)";
  c_->Say(r.line);
  return r;
}

PilotResult PilotSession::Base(const PilotCommand& k) {
  sim::RigidPose b = c_->base();
  if (k.point) {
    b.t = *k.point;
    b.R = Eigen::AngleAxisd(k.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else if (selected_) {
    b = PlaceBase(c_->Primitive(selected_)->box.center, c_->robot().reach, c_->base());
  }
  c_->SetBase(b);
  PilotResult r;
  char buf[120];
  std::snprintf(buf, sizeof buf, "pilot: base at (%.2f, %.2f)", b.t.x(), b.t.y());
  r.line = buf;
  c_->Say(r.line);
  return r;
}

Result<PilotResult> PilotSession::Execute(const PilotCommand& k) {
  if (!chosen_) return Refused("choose an OAC first");
  const internal::Choice choice{oac_, selected_, proposal_, why_};
  const bool adjusted = !SamePoses(poses_, proposal_.X);
  stop_.store(false);
  running_.store(true);
  auto st = c_->Execute(choice, k.parameters, adjusted ? poses_ : std::vector<sim::RigidPose>{}, k.force);
  running_.store(false);
  if (!st) return Refused(st.message());
  ++executed_;
  succeeded_ += st->outcome == "success" || st->outcome == "confirmed";
  PilotResult r;
  r.line = st->oac + " on primitive " + std::to_string(st->primitive) + ": " + st->outcome;
  r.step = *st;
  return r;
}

Result<PilotResult> PilotSession::Apply(const PilotCommand& k) {
  using T = PilotCommand::Type;
  switch (k.type) {
    case T::kPerceive: return Perceive();
    case T::kSelect: return Select(k);
    case T::kOac:
    case T::kProposal: return Choose(k);
    case T::kShift:
    case T::kPose: return Adjust(k);
    case T::kBase: return Base(k);
    case T::kExecute: return Execute(k);
  }
  return Refused("unknown command");
}

Result<std::vector<oac::ProposalGroup>> PilotSession::Proposals(const std::string& oac, int top_k) {
  if (!selected_) return std::vector<oac::ProposalGroup>{};
  return c_->Propose({oac}, selected_, true, top_k);
}

Status PilotSession::Finish(bool success, const std::string& summary) { return c_->Finish(success, summary); }
const PerceivedScene& PilotSession::scene() const { return c_->scene(); }
const fusion::FusedScene& PilotSession::fused() const { return c_->fused(); }
const geometry::Primitive* PilotSession::primitive(int id) const { return c_->Primitive(id); }
sim::RigidPose PilotSession::base() const { return c_->base(); }
sim::World& PilotSession::world() { return c_->world(); }
memory::Memory& PilotSession::memory() { return c_->memory(); }
const oac::Library& PilotSession::library() const { return c_->library(); }
const hierarchy::Embodiment& PilotSession::robot() const { return c_->robot(); }
const Report& PilotSession::report() const { return c_->report(); }

std::vector<sim::RigidPose> PilotSession::hands() {
  std::vector<sim::RigidPose> out;
  auto h = sim::Hands::Attach(&c_->world(), c_->robot());
  for (int i = 0; h && i < h->count(); ++i) out.push_back(h->Pose(i));
  return out;
}

namespace internal {

// The script runner: one PilotSession, one command at a time; a command
// that does not apply ends the run (success false, the report says why).
Status Pilot(Context& c, const std::string& path) {
  auto text = io::ReadTextFile(path);
  if (!text) return text.error();
  auto cmds = ParsePilotScript(*text, path);
  if (!cmds) return cmds.error();
  PilotSession s(c);
  if (auto p = s.Perceive(); !p) return p.error();
  for (std::size_t i = 0; i < cmds->size(); ++i) {
    auto r = s.Apply((*cmds)[i]);
    if (!r) return r.error();
    if (!r->refused.empty()) return c.Finish(false, "pilot command " + std::to_string(i) + ": " + r->refused);
  }
  return c.Finish(s.executed() > 0 && s.succeeded() == s.executed(),
                  std::to_string(s.succeeded()) + " of " + std::to_string(s.executed()) +
                      " pilot executions succeeded");
}

}  // namespace internal
}  // namespace afford::strategy
