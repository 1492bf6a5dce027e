// Pilot commands: parsing afford.pilot-script/1 and running a script
// (pilot.h; docs/FORMATS.md).
#include "afford/strategy/pilot.h"

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>

#include "afford/geometry/properties.h"
#include "afford/io/primitives_json.h"
#include "context.h"

namespace afford::strategy {
namespace {

using nlohmann::json;
using Type = PilotCommand::Type;

const std::pair<const char*, Type> kTypes[] = {{"perceive", Type::kPerceive}, {"select", Type::kSelect},
                                               {"oac", Type::kOac},           {"proposal", Type::kProposal},
                                               {"shift", Type::kShift},       {"base", Type::kBase},
                                               {"execute", Type::kExecute}};

Result<Eigen::Vector3d> Vec(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) return Fail(where, ": expected [x, y, z]");
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>())) return Fail(where, ": expected [x, y, z] in metres");
    v[k] = j[k].get<double>();
  }
  return v;
}

Result<PilotCommand> ParseCommand(const json& j, const std::string& at) {
  if (!j.is_object() || !j.contains("command") || !j["command"].is_string())
    return Fail(at, ": expected an object with a \"command\" string");
  const std::string name = j["command"].get<std::string>();
  PilotCommand c;
  bool known = false;
  for (const auto& [n, t] : kTypes)
    if (name == n) c.type = t, known = true;
  if (!known)
    return Fail(at, ".command: '", name, "' is not a pilot command (perceive, select, oac, proposal, shift, base, execute)");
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
        auto v = Vec(j["point"], at + ".point");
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
      auto v = Vec(j.value("delta", json()), at + ".delta");
      if (!v) return v.error();
      if (v->norm() > 0.5) return Fail(at, ".delta: a shift of at most 0.5 m, got ", v->norm());
      c.delta = *v;
      break;
    }
    case Type::kBase:
      if (j.contains("position")) {
        auto v = Vec(j["position"], at + ".position");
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

}  // namespace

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
    auto c = ParseCommand(j[i], src + ": commands[" + std::to_string(i) + "]");
    if (!c) return c.error();
    out.push_back(std::move(*c));
  }
  return out;
}

namespace internal {

Status Pilot(Context& c, const std::string& path) {
  auto text = io::ReadTextFile(path);
  if (!text) return text.error();
  auto cmds = ParsePilotScript(*text, path);
  if (!cmds) return cmds.error();
  if (auto s = c.Perceive(); !s) return s;
  int selected = 0, executed = 0, succeeded = 0;
  std::optional<Choice> choice;
  std::vector<sim::RigidPose> poses;  // shifted poses of the choice
  auto fail = [&](std::size_t i, const std::string& why) {
    return c.Finish(false, "pilot command " + std::to_string(i) + ": " + why);
  };
  for (std::size_t i = 0; i < cmds->size(); ++i) {
    const PilotCommand& k = (*cmds)[i];
    switch (k.type) {
      case Type::kPerceive:
        if (auto s = c.Perceive(); !s) return s;
        choice.reset(), selected = 0;
        break;
      case Type::kSelect: {
        selected = 0;
        double best = 1e9;
        for (const auto& p : c.scene().primitives) {
          const double d = k.point ? ClickDistance(p, *k.point) : (p.id == k.primitive ? 0 : 1e9);
          if (d < best) best = d, selected = p.id;
        }
        if (!selected) return fail(i, "no primitive " + std::to_string(k.primitive) + " in the latest scene");
        c.Say("pilot: select " + Describe(*c.Primitive(selected)));
        break;
      }
      case Type::kOac:
      case Type::kProposal: {
        if (!selected) return fail(i, "select a primitive first");
        const std::string oac = k.type == Type::kOac ? k.name : choice ? choice->oac : "";
        if (oac.empty()) return fail(i, "choose an OAC first");
        std::string why;
        auto ch = c.Choose(oac, selected, &why);
        if (!ch) return ch.error();
        if (!*ch) return fail(i, oac + " has no reachable proposal on primitive " + std::to_string(selected) + ": " + why);
        if (k.type == Type::kProposal) {
          auto groups = c.Propose({oac}, selected);
          if (!groups) return groups.error();
          const auto& props = groups->front().proposals;
          if (k.index >= static_cast<int>(props.size()))
            return fail(i, "proposal " + std::to_string(k.index) + " of " + oac + " does not exist (0.." +
                               std::to_string(props.size() - 1) + ")");
          (*ch)->proposal = props[static_cast<std::size_t>(k.index)];
        }
        (*ch)->why = "pilot: " + (*ch)->why;
        choice = **ch;
        poses = choice->proposal.X;
        c.Say("pilot: " + oac + " proposal " + std::to_string(choice->proposal.rank) + " on primitive " +
              std::to_string(selected));
        break;
      }
      case Type::kShift:
        if (!choice) return fail(i, "choose an OAC first");
        if (k.hand >= static_cast<int>(poses.size())) return fail(i, "the OAC has no hand " + std::to_string(k.hand));
        poses[static_cast<std::size_t>(k.hand)].t += k.delta;
        choice->why += "; pilot shifted hand " + std::to_string(k.hand);
        break;
      case Type::kBase: {
        sim::RigidPose b = c.base();
        if (k.point) {
          b.t = *k.point;
          b.R = Eigen::AngleAxisd(k.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        } else if (selected) {
          b = PlaceBase(c.Primitive(selected)->box.center, c.robot().reach, c.base());
        }
        c.SetBase(b);
        break;
      }
      case Type::kExecute: {
        if (!choice) return fail(i, "choose an OAC first");
        const bool shifted = poses.size() == choice->proposal.X.size() &&
                             [&] {
                               for (std::size_t h = 0; h < poses.size(); ++h)
                                 if ((poses[h].t - choice->proposal.X[h].t).norm() > 0) return true;
                               return false;
                             }();
        auto st = c.Execute(*choice, k.parameters, shifted ? poses : std::vector<sim::RigidPose>{}, k.force);
        if (!st) return fail(i, st.message());
        ++executed;
        succeeded += st->outcome == "success" || st->outcome == "confirmed";
        break;
      }
    }
  }
  return c.Finish(executed > 0 && succeeded == executed,
                  std::to_string(succeeded) + " of " + std::to_string(executed) + " pilot executions succeeded");
}

}  // namespace internal
}  // namespace afford::strategy
