// The pilot service: afford.pilot/1 messages over a PilotSession (service.h).
#include "afford/pilot/service.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <exception>

#include "afford/sim/camera.h"
#include "afford/sim/validate.h"
#include "encode.h"

namespace afford::pilot {
namespace {

using internal::Vec;
using strategy::PilotCommand;

const char* const kTypes = "command, pipeline, evaluate, explain, field, cloud, image, undo";
const char* const kStages[] = {"captured", "transformed", "filtered", "segmented", "labelled"};

std::string IsoNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Json Poses(const std::vector<sim::RigidPose>& X) {
  Json j = Json::array();
  for (const auto& p : X) j.push_back(sim::PoseToJson(p));
  return j;
}

// An optional integer field in [lo, hi] (absent: fallback).
Result<int> Integer(const Json& m, const std::string& type, const char* key, int lo, int hi, int fallback) {
  if (!m.contains(key)) return fallback;
  const Json& v = m[key];
  if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi)
    return Fail(type, ".", key, ": expected an integer in [", lo, ", ", hi, "]");
  return v.get<int>();
}

// An optional string field (absent: fallback).
Result<std::string> String(const Json& m, const std::string& type, const char* key, std::string fallback) {
  if (!m.contains(key)) return fallback;
  if (!m[key].is_string()) return Fail(type, ".", key, ": expected a string");
  return m[key].get<std::string>();
}

// The crop box (absent or null: none, an empty box).
Result<Eigen::AlignedBox3d> Crop(const Json& m) {
  if (!m.contains("crop") || m["crop"].is_null()) return Eigen::AlignedBox3d();
  const Json& c = m["crop"];
  Eigen::Vector3d v[2];
  for (int e = 0; e < 2; ++e) {
    const char* k = e ? "max" : "min";
    auto x = sim::Vec3FromJson(c.is_object() ? c.value(k, Json()) : Json(), std::string("pipeline.crop.") + k);
    if (!x) return x.error();
    v[e] = *x;
  }
  if ((v[1] - v[0]).minCoeff() <= 0) return Fail("pipeline.crop: expected max > min on every axis");
  return Eigen::AlignedBox3d(v[0], v[1]);
}

}  // namespace

Result<std::unique_ptr<Service>> Service::Open(const ServiceOptions& o) {
  std::unique_ptr<Service> s(new Service);
  Service* self = s.get();
  strategy::PilotOptions po;
  po.world = o.world;
  po.robot = o.robot;
  po.db = o.db;
  po.seed = o.seed;
  po.out = o.out;
  po.threads = o.threads;
  po.print = [self](const std::string& line) { self->Log(line); };
  po.phase = [self](const oac::PhaseProgress& p) {
    self->Emit({{"type", "progress"}, {"oac", p.oac}, {"phase", p.phase}, {"index", p.index},
                {"phases", p.phases}, {"t", p.t}});
  };
  auto session = strategy::PilotSession::Open(po);
  if (!session) return session.error();
  s->session_ = std::move(*session);
  s->world_ = o.world;
  s->captured_ = IsoNow();
  return s;
}

void Service::Emit(const Json& message) const {
  if (send_ && *send_) (*send_)(kBroadcast, message);
}

void Service::Log(const std::string& line) const { Emit({{"type", "log"}, {"time", IsoNow()}, {"line", line}}); }

Json Service::Welcome() {
  Json oacs = Json::array(), affordances = Json::array();
  hierarchy::ActionLimits limits = session_->robot().actions;
  for (const auto& o : session_->library().oacs()) {
    Json params = Json::array();  // as in afford.oac/1; a "robot" value is this robot's action limit
    for (const auto& p : o.parameters) {
      const double* limit = p.from_robot ? oac::ActionLimit(limits, p.name) : nullptr;
      params.push_back({{"name", p.name}, {"value", limit ? *limit : p.value}, {"min", p.min}, {"max", p.max},
                        {"unit", p.unit}, {"description", p.description}, {"from_robot", p.from_robot}});
    }
    oacs.push_back({{"name", o.name}, {"kind", std::string(oac::ToString(o.kind))}, {"affordance", o.affordance},
                    {"parameters", params}});
  }
  for (const auto& n : session_->fused().hierarchy().nodes())
    if (n.affordance) affordances.push_back(n.name);
  return {{"world", world_}, {"robot", session_->robot().name}, {"oacs", oacs}, {"affordances", affordances},
          {"presets", Json::array({"default"})}, {"views", session_->world().HeadViews()}};
}

std::vector<Json> Service::Snapshot() { return {StateMessage(), SceneMessage(), SelectionMessage()}; }

Json Service::StateMessage() {
  return {{"type", "state"},
          {"control", nullptr},
          {"running", session_->running() ? Json(session_->oac()) : Json()},
          {"base", sim::PoseToJson(session_->base())},
          {"hands", Poses(session_->hands())},
          {"selection", SelectionMessage()},
          {"scene", session_->scene().scene_id}};
}

Json Service::SceneMessage() const {
  const fusion::FusedScene& f = session_->fused();
  const strategy::PerceivedScene& s = session_->scene();
  Json prims = Json::array();
  for (std::size_t i = 0; i < f.primitive_count(); ++i)
    prims.push_back(internal::PrimitiveJson(f.primitive(i), f.evaluation(i), f.hierarchy()));
  // The pipeline's stages (thesis Fig. 6.5): every one passed by the frame captured at `captured_`.
  Json stages = Json::array();
  for (const auto& [name, ms] : {std::pair<const char*, double>{"capture and registration", s.capture_ms},
                                 {"filter", s.stages.preprocess_ms}, {"segmentation", s.stages.segment_ms},
                                 {"primitives", s.stages.primitives_ms}, {"affordances", s.detection_ms}})
    stages.push_back({{"name", name}, {"ms", ms}, {"captured", captured_}});
  return {{"type", "scene"}, {"scene", s.scene_id}, {"captured", captured_}, {"stages", stages}, {"primitives", prims}};
}

Json Service::SelectionMessage() const {
  const oac::Proposal* p = session_->proposal();
  return {{"type", "selection"},
          {"primitive", session_->selected()},
          {"oac", session_->oac().empty() ? Json() : Json(session_->oac())},
          {"proposal", p ? Json(p->rank) : Json()},
          {"poses", Poses(session_->poses())},
          {"proposed", p ? Poses(p->X) : Json::array()},
          {"undo", session_->undo_depth()}};
}

Result<Json> Service::ProposalsMessage() {
  auto groups = session_->Proposals(session_->oac());
  if (!groups) return groups.error();
  Json list = Json::array(), filters = Json::array();
  for (const auto& g : *groups) {
    for (const auto& p : g.proposals)
      list.push_back({{"rank", p.rank}, {"poses", Poses(p.X)}, {"b", p.b}, {"d", p.d}, {"u", p.u}, {"e", p.e}});
    for (const auto& c : g.filtered) filters.push_back({{"name", c.filter}, {"removed", c.removed}, {"example", c.example}});
  }
  return Json{{"type", "proposals"}, {"primitive", session_->selected()}, {"oac", session_->oac()},
              {"list", list}, {"filters", filters}};
}

void Service::Broadcast(const strategy::PilotResult& r) {
  if (r.perceived) captured_ = IsoNow();
  if (r.step) {
    const strategy::Step& s = *r.step;
    Emit({{"type", "outcome"}, {"oac", s.oac}, {"primitive", s.primitive}, {"outcome", s.outcome},
          {"measured", s.measured}, {"e_before", s.e_before}, {"e_after", s.e_after}, {"reason", s.reason}});
  }
  if (r.perceived || r.step) Emit(SceneMessage());
  if (r.selection || r.step) Emit(SelectionMessage());
  if ((r.selection || r.step) && !session_->oac().empty())
    if (auto p = ProposalsMessage(); p) Emit(*p);
  Emit(StateMessage());  // the base and the hands may have moved (base, a choice's base placement, execute)
}

void Service::Handle(int client, const Json& m, const Send& send) {
  send_ = &send;
  Result<Json> r = Fail("internal error");
  try {
    r = Dispatch(m);
  } catch (const std::exception& e) {  // a bug, never the client's input: still an error reply
    r = Fail("internal error: ", e.what());
  }
  Json reply = r ? *r : Json{{"type", "error"}, {"message", r.message()}};
  if (m.is_object() && m.contains("id") && m["id"].is_number_integer()) reply["id"] = m["id"];
  send(client, reply);
  send_ = nullptr;
}

Result<Json> Service::Dispatch(const Json& m) {
  if (!m.is_object() || !m.contains("type") || !m["type"].is_string())
    return Fail("type: expected an object with a \"type\" string");
  const std::string type = m["type"].get<std::string>();
  if (type == "command") return Command(m);
  if (type == "pipeline") return Pipeline(m);
  if (type == "evaluate") return Evaluate(m);
  if (type == "explain") return Explain(m);
  if (type == "field") return Field(m);
  if (type == "cloud") return Cloud(m);
  if (type == "image") return Image(m);
  if (type == "undo") return Undo();
  return Fail("type: '", type, "' is not a message the service handles (", kTypes, ")");
}

Result<Json> Service::Command(const Json& m) {
  if (!m.contains("command")) return Fail("command.command: expected a pilot command object");
  auto k = strategy::ParsePilotCommand(m["command"], "command");
  if (!k) return k.error();
  auto r = session_->Apply(*k);
  if (!r) return r.error();
  if (!r->refused.empty()) return Fail("command: ", r->refused);
  Broadcast(*r);
  return Json{{"type", "ack"}};
}

Result<Json> Service::Pipeline(const Json& m) {
  auto source = String(m, "pipeline", "source", "camera");
  if (!source) return source.error();
  if (*source != "camera" && *source != "file") return Fail("pipeline.source: expected \"camera\" or \"file\"");
  auto file = String(m, "pipeline", "file", "");
  if (!file) return file.error();
  if (*source == "file" && file->empty()) return Fail("pipeline.file: expected a cloud file (PCD or PLY)");
  if (*source == "camera") file->clear();
  auto view = String(m, "pipeline", "view", "");
  if (!view) return view.error();
  const auto views = session_->world().HeadViews();
  if (!view->empty() && std::find(views.begin(), views.end(), *view) == views.end())
    return Fail("pipeline.view: '", *view, "' is not a head view of the world");
  auto preset = String(m, "pipeline", "preset", "default");
  if (!preset) return preset.error();
  if (*preset != "default") return Fail("pipeline.preset: '", *preset, "' is not a preset (default)");
  if (m.contains("continuous") && !m["continuous"].is_boolean()) return Fail("pipeline.continuous: expected true or false");
  auto crop = Crop(m);
  if (!crop) return crop.error();
  auto r = session_->Perceive(*view, *file, *crop);  // continuous: one perception per message
  if (!r) return Fail("pipeline: ", r.message());
  Broadcast(*r);
  return Json{{"type", "ack"}};
}

namespace {

// The node and sample of the chosen OAC at a hand's pose: evaluate, explain.
struct Target {
  std::size_t pi = 0, sample = 0;
  int node = -1, hand = 0;
  sim::RigidPose X;
};

// A pair-level affordance has no value at one pose: the pose-level node it
// uses for that hand (x1: hand 0, x2: hand 1), else the first it uses.
int PoseNode(const hierarchy::Hierarchy& h, const hierarchy::Expr& e, int slot) {
  if (e.kind == hierarchy::Expr::Kind::kNodeRef &&
      h.nodes()[static_cast<std::size_t>(e.node)].level == hierarchy::Level::kPose && (!slot || e.pose_slot == slot))
    return e.node;
  for (const auto& c : e.children)
    if (const int n = PoseNode(h, c, slot); n >= 0) return n;
  return -1;
}

Result<Target> FindTarget(strategy::PilotSession& s, const Json& m, const std::string& type, bool pose_required) {
  if (s.oac().empty()) return Fail(type, ": choose an OAC first");
  auto hand = Integer(m, type, "hand", 0, 1, 0);
  if (!hand) return hand.error();
  Target t;
  t.hand = *hand;
  if (m.contains("pose") || pose_required) {
    auto X = sim::PoseFromJson(m.value("pose", Json()), type + ".pose");
    if (!X) return X.error();
    t.X = *X;
  } else if (t.hand < static_cast<int>(s.poses().size())) {
    t.X = s.poses()[static_cast<std::size_t>(t.hand)];
  } else {
    return Fail(type, ".hand: the OAC has no hand ", t.hand);
  }
  const fusion::FusedScene& f = s.fused();
  const int pi = f.PrimitiveIndex(s.selected());
  if (pi < 0) return Fail(type, ": the chosen OAC's primitive is not in the scene");
  t.pi = static_cast<std::size_t>(pi);
  const auto* o = s.library().Find(s.oac());
  t.node = f.hierarchy().Find(o->affordance);
  const auto& h = f.hierarchy();
  if (h.nodes()[static_cast<std::size_t>(t.node)].level == hierarchy::Level::kPair) {
    const int n = PoseNode(h, h.nodes()[static_cast<std::size_t>(t.node)].expr, t.hand + 1);
    t.node = n >= 0 ? n : PoseNode(h, h.nodes()[static_cast<std::size_t>(t.node)].expr, 0);
  }
  t.sample = oac::NearestSample(f.sampling(t.pi), t.X);
  return t;
}

}  // namespace

Result<Json> Service::Evaluate(const Json& m) {
  auto t = FindTarget(*session_, m, "evaluate", true);
  if (!t) return t.error();
  const fusion::FusedScene& f = session_->fused();
  const belief::Field* fld = t->node >= 0 ? f.Field(t->node, t->pi) : nullptr;
  if (!fld || t->sample >= fld->b.size()) return Fail("evaluate: the OAC's affordance has no field on the primitive");
  const belief::Mass b{fld->b[t->sample], fld->d[t->sample]};
  const auto& s = f.sampling(t->pi);
  const std::size_t c = s.contact_of(t->sample);
  const double distance = (t->X.t - Eigen::Vector3d(s.cx[c], s.cy[c], s.cz[c])).norm();
  return Json{{"type", "belief"}, {"hand", t->hand}, {"node", f.hierarchy().nodes()[static_cast<std::size_t>(t->node)].name},
              {"sample", t->sample}, {"distance", distance}, {"b", b.b}, {"d", b.d}, {"u", b.u()},
              {"e", belief::Expected(b)}};
}

Result<Json> Service::Explain(const Json& m) {
  auto t = FindTarget(*session_, m, "explain", false);
  if (!t) return t.error();
  const fusion::FusedScene& f = session_->fused();
  const int node = f.hierarchy().Find(session_->library().Find(session_->oac())->affordance);
  return Json{{"type", "explanation"}, {"node", f.hierarchy().nodes()[static_cast<std::size_t>(node)].name},
              {"hand", t->hand}, {"sample", t->sample}, {"chain", internal::ExplainChain(f, t->pi, node, t->sample)}};
}

Result<Json> Service::Field(const Json& m) {
  auto id = Integer(m, "field", "primitive", 1, 1 << 30, 0);
  if (!id) return id.error();
  auto node = String(m, "field", "affordance", "");
  if (!node) return node.error();
  const fusion::FusedScene& f = session_->fused();
  const int pi = f.PrimitiveIndex(*id);
  if (pi < 0) return Fail("field.primitive: ", *id, " is not a primitive of the latest scene");
  const int n = f.hierarchy().Find(*node);
  if (n < 0) return Fail("field.affordance: '", *node, "' is not a node of the hierarchy");
  const belief::Field* fld = f.Field(n, static_cast<std::size_t>(pi));
  if (!fld) return Fail("field.affordance: ", *node, " has no per-pose field on primitive ", *id);
  Json j = internal::FieldJson(f.sampling(static_cast<std::size_t>(pi)), *fld);
  j["type"] = "field";
  j["primitive"] = *id;
  j["affordance"] = *node;
  return j;
}

Result<Json> Service::Cloud(const Json& m) {
  auto stage = String(m, "cloud", "stage", "");
  if (!stage) return stage.error();
  if (std::find(std::begin(kStages), std::end(kStages), *stage) == std::end(kStages))
    return Fail("cloud.stage: expected captured, transformed, filtered, segmented or labelled");
  // The session keeps the cloud (W) the latest scene's perception received
  // (registered, cropped); captured, transformed and filtered are sent from
  // it as they are, segmented labelled by segment (S2), labelled by the
  // primitive (its id) that explains each point (S3), −1 for none.
  const strategy::PerceivedScene& s = session_->scene();
  std::vector<int> labels;
  if (*stage == "segmented") labels = s.segment_of_point;
  if (*stage == "labelled") {
    labels = s.primitive_of_point;
    for (int& l : labels)
      l = l >= 0 && static_cast<std::size_t>(l) < s.primitives.size() ? s.primitives[static_cast<std::size_t>(l)].id : -1;
  }
  Json j = internal::CloudJson(s.cloud, labels);
  j["type"] = "cloud";
  j["stage"] = *stage;
  return j;
}

Result<Json> Service::Image(const Json&) {
  const auto views = session_->world().HeadViews();
  if (views.empty()) return Fail("image: the world has no head camera");
  sim::CaptureRequest q;
  q.view = views.front();
  auto v = sim::CaptureViews(session_->world(), q);
  if (!v) return v.error();
  Json j = internal::DepthImageJson(v->front().cloud, q.camera_options.min_range, q.camera_options.max_range, 2);
  j["type"] = "image";
  j["view"] = q.view;
  return j;
}

Result<Json> Service::Undo() {
  const strategy::PilotResult r = session_->Undo();
  if (!r.refused.empty()) return Fail("undo: ", r.refused);
  Emit(SelectionMessage());
  return Json{{"type", "ack"}};
}

}  // namespace afford::pilot
