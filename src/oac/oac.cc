// OAC files (afford.oac/1) and the library (oac.h).
#include "afford/oac/oac.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "afford/core/data_dir.h"
#include "afford/core/file.h"

namespace afford::oac {
namespace {

using nlohmann::json;

// Where in the file a value is: "file.json: program[2].distance: ...".
struct Ctx {
  std::string src;
  Error Err(const std::string& field, const std::string& what) const { return Fail(src, ": ", field, ": ", what); }
};

// The phase fields a parameter may be bound to.
constexpr const char* kBindable[] = {"distance", "force", "angle", "duration"};

double* PhaseField(sim::Phase& p, std::string_view f) {
  if (f == "distance") return &p.distance;
  if (f == "force") return &p.force;
  if (f == "angle") return &p.angle;
  if (f == "duration") return &p.duration;
  return nullptr;
}

Result<std::string> String(const json& o, const char* key, const Ctx& c, bool required = true) {
  if (!o.contains(key)) {
    if (required) return c.Err(key, "missing (expected a string)");
    return std::string();
  }
  if (!o[key].is_string()) return c.Err(key, std::string("expected a string, got ") + o[key].type_name());
  return o[key].get<std::string>();
}

Result<double> Finite(const json& v, const std::string& field, const Ctx& c) {
  if (!v.is_number()) return c.Err(field, std::string("expected a number, got ") + v.type_name());
  const double d = v.get<double>();
  if (!std::isfinite(d)) return c.Err(field, "expected a finite number");
  return d;
}

Status CheckNode(const std::string& name, const std::string& field, const hierarchy::Hierarchy& h, const Ctx& c) {
  if (h.Find(name) < 0) return c.Err(field, "'" + name + "' is not a node of the hierarchy");
  return {};
}

Result<Condition> ParseCondition(const json& o, const std::string& at, const hierarchy::Hierarchy& h, const Ctx& c) {
  if (!o.is_object()) return c.Err(at, "expected an object {\"affordance\": NAME, \"E\" or \"b\": min}");
  Condition k;
  auto a = String(o, "affordance", Ctx{c.src + ": " + at});
  if (!a) return a.error();
  k.affordance = *a;
  if (auto s = CheckNode(k.affordance, at + ".affordance", h, c); !s) return s.error();
  const bool e = o.contains("E"), b = o.contains("b");
  if (e == b) return c.Err(at, "expected exactly one of \"E\" (E(a+) at least) or \"b\" (belief at least)");
  k.on = e ? Condition::On::kE : Condition::On::kBelief;
  auto m = Finite(o[e ? "E" : "b"], at + (e ? ".E" : ".b"), c);
  if (!m) return m.error();
  if (*m < 0 || *m > 1) return c.Err(at + (e ? ".E" : ".b"), "expected a number in [0, 1]");
  k.min = *m;
  return k;
}

Result<Parameter> ParseParameter(const json& o, const std::string& at, const Oac& oac, const Ctx& c) {
  if (!o.is_object()) return c.Err(at, "expected an object {\"name\", \"value\", \"min\", \"max\"}");
  Parameter p;
  auto n = String(o, "name", Ctx{c.src + ": " + at});
  if (!n) return n.error();
  p.name = *n;
  if (p.name.empty()) return c.Err(at + ".name", "expected a non-empty name");
  if (o.contains("value") && o["value"] == "robot") {
    if (oac.kind != Kind::kValidation || !IsActionLimit(p.name))
      return c.Err(at + ".value", "\"robot\" (the robot file's action limit) is for validation OACs' action limits only");
    p.from_robot = true;
  }
  for (const char* key : {"value", "min", "max"}) {
    if (p.from_robot && key[0] == 'v') continue;
    if (!o.contains(key)) return c.Err(at + "." + key, "missing (expected a number)");
    auto v = Finite(o[key], at + "." + key, c);
    if (!v) return v.error();
    (key[0] == 'v' ? p.value : key[1] == 'i' ? p.min : p.max) = *v;
  }
  if (p.min > p.max) return c.Err(at, "min > max");
  if (!p.from_robot && (p.value < p.min || p.value > p.max)) return c.Err(at + ".value", "the default lies outside [min, max]");
  auto unit = String(o, "unit", c, false);
  auto desc = String(o, "description", c, false);
  if (!unit) return unit.error();
  if (!desc) return desc.error();
  p.unit = *unit;
  p.description = *desc;
  return p;
}

Result<int> HandIndex(const json& v, const std::string& field, const Ctx& c) {
  if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 1)
    return c.Err(field, "expected a hand index 0 or 1");
  return static_cast<int>(v.get<long long>());
}

// One program phase: {"phase": "move", "direction": "up", "distance": "lift_height", ...}.
Result<PhaseSpec> ParsePhase(const json& o, const std::string& at, const Oac& oac, const Ctx& c) {
  if (!o.is_object()) return c.Err(at, "expected an object {\"phase\": NAME, ...}");
  PhaseSpec ps;
  auto name = String(o, "phase", Ctx{c.src + ": " + at});
  if (!name) return name.error();
  auto type = sim::PhaseTypeFromString(*name);
  if (!type) return c.Err(at + ".phase", type.message());
  ps.phase.type = *type;
  for (const auto& [key, v] : o.items()) {
    const std::string field = at + "." + key;
    if (key == "phase" || key == "comment") continue;
    if (key == "fingers") {
      if (!v.is_string() || (v != "open" && v != "palm")) return c.Err(field, "expected \"open\" or \"palm\"");
      ps.phase.fingers = v == "open";
    } else if (key == "comply") {
      if (!v.is_boolean() || ps.phase.type != sim::PhaseType::kMove)
        return c.Err(field, "expected true or false, in a move phase");
      ps.phase.comply = v.get<bool>();
    } else if (key == "hands") {
      if (!v.is_array()) return c.Err(field, "expected a list of hand indices");
      for (std::size_t k = 0; k < v.size(); ++k) {
        auto h = HandIndex(v[k], field + "[" + std::to_string(k) + "]", c);
        if (!h) return h.error();
        if (*h >= (oac.bimanual ? 2 : 1)) return c.Err(field, "hand 1 in a unimanual OAC");
        ps.phase.hands.push_back(*h);
      }
    } else if (key == "direction") {
      if (!v.is_string()) return c.Err(field, "expected a direction name");
      auto d = sim::DirectionFromString(v.get<std::string>());
      if (!d) return c.Err(field, d.message());
      ps.phase.direction = *d;
    } else if (key == "vector") {
      if (!v.is_array() || v.size() != 3) return c.Err(field, "expected [x, y, z]");
      for (int k = 0; k < 3; ++k) {
        auto x = Finite(v[k], field, c);
        if (!x) return x.error();
        ps.phase.vector[k] = *x;
      }
      if (std::fabs(ps.phase.vector.norm() - 1) > 1e-3) return c.Err(field, "expected a unit vector");
    } else if (double* dst = PhaseField(ps.phase, key)) {
      if (v.is_string()) {
        const Parameter* p = oac.FindParameter(v.get<std::string>());
        if (!p) return c.Err(field, "'" + v.get<std::string>() + "' is not a declared parameter");
        ps.bound[key] = p->name;
        *dst = p->value;
      } else {
        auto x = Finite(v, field, c);
        if (!x) return x.error();
        *dst = *x;
      }
      if (key != "angle" && *dst < 0) return c.Err(field, "expected a number >= 0");
    } else {
      return c.Err(field, "unknown phase field (have: phase, hands, fingers, direction, vector, comply, distance, "
                          "force, angle, duration, comment)");
    }
  }
  if (ps.phase.direction == sim::Direction::kVector && ps.phase.vector.norm() == 0)
    return c.Err(at + ".vector", "direction \"vector\" needs a unit \"vector\"");
  return ps;
}

constexpr const char* kQuantities[] = {"displacement", "rotation", "max_rise", "joint", "grasped", "contact",
                                       "confirmed"};

Result<Measure> ParseMeasure(const json& o, const Oac& oac, const Ctx& c) {
  if (!o.is_object()) return c.Err("success", "expected an object {\"quantity\": NAME, \"min\": number or parameter}");
  Measure m;
  auto q = String(o, "quantity", Ctx{c.src + ": success"});
  if (!q) return q.error();
  m.quantity = *q;
  if (std::find_if(std::begin(kQuantities), std::end(kQuantities), [&](const char* k) { return m.quantity == k; }) ==
      std::end(kQuantities))
    return c.Err("success.quantity", "'" + m.quantity +
                                         "' is not a measure (have: displacement, rotation, max_rise, joint, grasped, "
                                         "contact, confirmed)");
  if ((m.quantity == "confirmed") != (oac.kind == Kind::kValidation))
    return c.Err("success.quantity", oac.kind == Kind::kValidation ? "a validation OAC is measured by \"confirmed\""
                                                                   : "\"confirmed\" measures validation OACs only");
  if (!o.contains("min")) return c.Err("success.min", "missing (a number or a parameter's name)");
  if (o["min"].is_string()) {
    m.parameter = o["min"].get<std::string>();
    const Parameter* p = oac.FindParameter(m.parameter);
    if (!p) return c.Err("success.min", "'" + m.parameter + "' is not a declared parameter");
    if (o.contains("factor")) {
      auto f = Finite(o["factor"], "success.factor", c);
      if (!f) return f.error();
      m.factor = *f;
    }
    m.min = m.factor * p->value;
  } else {
    auto v = Finite(o["min"], "success.min", c);
    if (!v) return v.error();
    m.min = *v;
  }
  return m;
}

Result<std::vector<std::string>> ParseEffects(const json& o, const Ctx& c) {
  std::vector<std::string> out;
  if (!o.contains("effects")) return out;
  if (!o["effects"].is_array()) return c.Err("effects", "expected a list of facts such as \"moved(p)\"");
  for (std::size_t k = 0; k < o["effects"].size(); ++k) {
    const json& v = o["effects"][k];
    const std::string field = "effects[" + std::to_string(k) + "]";
    if (!v.is_string()) return c.Err(field, "expected a fact such as \"moved(p)\"");
    std::string s = v.get<std::string>();
    const bool neg = s.rfind("not ", 0) == 0;
    const std::string atom = neg ? s.substr(4) : s;
    const auto open = atom.find('(');
    if (open == 0 || open == std::string::npos || atom.back() != ')' || atom.substr(open) != "(p)" ||
        atom.find_first_not_of("abcdefghijklmnopqrstuvwxyz_-") < open)
      return c.Err(field, "expected NAME(p) or not NAME(p) with a lower-case name, got \"" + s + "\"");
    out.push_back(s);
  }
  return out;
}

Status ParseHeader(const json& o, const hierarchy::Hierarchy& h, const Ctx& c, Oac* oac) {
  auto schema = String(o, "schema", c);
  if (!schema) return schema.error();
  if (*schema != "afford.oac/1") return c.Err("schema", "expected \"afford.oac/1\", got \"" + *schema + "\"");
  auto name = String(o, "name", c);
  auto kind = String(o, "kind", c);
  auto aff = String(o, "affordance", c);
  auto desc = String(o, "description", c, false);
  auto ev = String(o, "evidence", c, false);
  for (auto* r : {&name, &kind, &aff, &desc, &ev})
    if (!*r) return r->error();
  oac->name = *name;
  if (oac->name.empty() || oac->name.find_first_of(" \t()") != std::string::npos)
    return c.Err("name", "expected a non-empty name without spaces or parentheses");
  if (*kind != "validation" && *kind != "execution")
    return c.Err("kind", "expected \"validation\" or \"execution\", got \"" + *kind + "\"");
  oac->kind = *kind == "validation" ? Kind::kValidation : Kind::kExecution;
  oac->description = *desc;
  oac->affordance = *aff;
  const int node = h.Find(oac->affordance);
  if (node < 0) return c.Err("affordance", "'" + oac->affordance + "' is not a node of the hierarchy");
  const auto level = h.nodes()[static_cast<std::size_t>(node)].level;
  if (level == hierarchy::Level::kPrimitive)
    return c.Err("affordance", "'" + oac->affordance + "' is primitive-level: an OAC needs end-effector poses");
  oac->bimanual = level == hierarchy::Level::kPair;
  if (oac->kind == Kind::kValidation)
    if (auto a = sim::ActionForAffordance(oac->affordance); !a) return c.Err("affordance", a.message());
  oac->evidence = ev->empty() ? oac->affordance : *ev;
  if (oac->evidence != "none")
    if (auto s = CheckNode(oac->evidence, "evidence", h, c); !s) return s.error();
  return {};
}

template <class T, class F>
Status ParseList(const json& o, const char* key, bool required, const Ctx& c, std::vector<T>* out, F parse) {
  if (!o.contains(key)) return required ? Status(c.Err(key, "missing (expected a list)")) : Status();
  if (!o[key].is_array()) return c.Err(key, "expected a list");
  for (std::size_t k = 0; k < o[key].size(); ++k) {
    auto v = parse(o[key][k], std::string(key) + "[" + std::to_string(k) + "]");
    if (!v) return v.error();
    out->push_back(std::move(*v));
  }
  return {};
}

}  // namespace

double* ActionLimit(hierarchy::ActionLimits& l, std::string_view name) {
  struct F {
    const char* name;
    double hierarchy::ActionLimits::*field;
  };
  static constexpr F kFields[] = {
      {"weight", &hierarchy::ActionLimits::weight},
      {"support_share", &hierarchy::ActionLimits::support_share},
      {"lean_force", &hierarchy::ActionLimits::lean_force},
      {"push_force", &hierarchy::ActionLimits::push_force},
      {"pull_force", &hierarchy::ActionLimits::pull_force},
      {"turn_force", &hierarchy::ActionLimits::turn_force},
      {"grip_force", &hierarchy::ActionLimits::grip_force},
      {"payload", &hierarchy::ActionLimits::payload},
      {"hold_pull", &hierarchy::ActionLimits::hold_pull},
      {"approach_distance", &hierarchy::ActionLimits::approach_distance},
      {"push_distance", &hierarchy::ActionLimits::push_distance},
      {"lift_height", &hierarchy::ActionLimits::lift_height},
      {"pull_distance", &hierarchy::ActionLimits::pull_distance},
      {"turn_angle", &hierarchy::ActionLimits::turn_angle},
      {"support_yield", &hierarchy::ActionLimits::support_yield},
      {"normal_tolerance", &hierarchy::ActionLimits::normal_tolerance}};
  for (const auto& f : kFields)
    if (name == f.name) return &(l.*f.field);
  return nullptr;
}

bool IsActionLimit(std::string_view name) {
  hierarchy::ActionLimits l;
  return ActionLimit(l, name) != nullptr;
}

std::string_view ToString(Kind k) { return k == Kind::kValidation ? "validation" : "execution"; }

std::string Condition::ToString() const {
  std::ostringstream s;
  s << (on == On::kE ? "E(" : "b(") << affordance << ") >= " << min;
  return s.str();
}

std::string Measure::ToString() const {
  std::ostringstream s;
  s << quantity << " >= ";
  if (parameter.empty()) s << min;
  else if (factor == 1) s << parameter;
  else s << factor << " * " << parameter;
  return s.str();
}

bool Oac::Has(sim::PhaseType t) const {
  return std::any_of(program.begin(), program.end(), [&](const PhaseSpec& p) { return p.phase.type == t; });
}

Status CheckPrimitive(const Oac& o, const geometry::Primitive& p) {
  if (o.kind == Kind::kValidation) {
    auto a = sim::ActionForAffordance(o.affordance);
    if (!a) return a.error();
    return sim::CheckPrimitiveType(*a, p);
  }
  if (o.Has(sim::PhaseType::kRotate) && p.type() == geometry::PrimitiveType::kSphere)
    return Fail(o.name, " rotates about an axis; primitive ", p.id, " is a sphere");
  return {};
}

const Parameter* Oac::FindParameter(std::string_view n) const {
  for (const auto& p : parameters)
    if (p.name == n) return &p;
  return nullptr;
}

Result<std::map<std::string, double>> Oac::Values(const std::map<std::string, double>& overrides) const {
  std::map<std::string, double> v;
  for (const auto& p : parameters)
    if (!p.from_robot) v[p.name] = p.value;
  for (const auto& [n, x] : overrides) {
    const Parameter* p = FindParameter(n);
    if (!p) {
      std::string have;
      for (const auto& q : parameters) have += (have.empty() ? "" : ", ") + q.name;
      return Fail(name, ": no parameter '", n, "' (have: ", have.empty() ? "none" : have, ")");
    }
    if (!std::isfinite(x) || x < p->min || x > p->max)
      return Fail(name, ": parameter ", n, " = ", x, " is outside [", p->min, ", ", p->max, "]",
                  p->unit.empty() ? "" : " " + p->unit);
    v[n] = x;
  }
  return v;
}

Result<std::vector<sim::Phase>> Oac::Bind(const std::map<std::string, double>& overrides) const {
  auto v = Values(overrides);
  if (!v) return v.error();
  std::vector<sim::Phase> out;
  for (const PhaseSpec& ps : program) {
    sim::Phase p = ps.phase;
    for (const auto& [field, param] : ps.bound)
      if (v->count(param)) *PhaseField(p, field) = v->at(param);
    out.push_back(p);
  }
  return out;
}

Result<Oac> ParseOac(std::string_view text, std::string_view source, const hierarchy::Hierarchy& h) {
  const Ctx c{std::string(source)};
  json o = json::parse(text, nullptr, false);
  if (o.is_discarded()) return Fail(source, ": not valid JSON");
  if (!o.is_object()) return Fail(source, ": expected one JSON object (an afford.oac/1 OAC)");
  static const std::set<std::string> kKeys = {"schema",  "name",    "kind",    "description", "affordance",
                                              "preconditions", "parameters", "program", "effects", "success",
                                              "evidence", "comment"};
  for (const auto& [key, v] : o.items())
    if (!kKeys.count(key)) return c.Err(key, "unknown field");
  Oac oac;
  oac.source = std::string(source);
  if (auto s = ParseHeader(o, h, c, &oac); !s) return s.error();
  auto cond = [&](const json& v, const std::string& at) { return ParseCondition(v, at, h, c); };
  if (auto s = ParseList(o, "preconditions", false, c, &oac.preconditions, cond); !s) return s.error();
  auto param = [&](const json& v, const std::string& at) { return ParseParameter(v, at, oac, c); };
  if (auto s = ParseList(o, "parameters", false, c, &oac.parameters, param); !s) return s.error();
  std::set<std::string> names;
  for (const auto& p : oac.parameters)
    if (!names.insert(p.name).second) return c.Err("parameters", "'" + p.name + "' is declared twice");
  auto phase = [&](const json& v, const std::string& at) { return ParsePhase(v, at, oac, c); };
  if (auto s = ParseList(o, "program", true, c, &oac.program, phase); !s) return s.error();
  if (oac.program.empty()) return c.Err("program", "expected at least one phase");
  auto effects = ParseEffects(o, c);
  if (!effects) return effects.error();
  oac.effects = std::move(*effects);
  if (!o.contains("success")) return c.Err("success", "missing (the success measure M)");
  auto m = ParseMeasure(o["success"], oac, c);
  if (!m) return m.error();
  oac.success = *m;
  return oac;
}

Result<Library> Library::FromOacs(std::vector<Oac> oacs) {
  std::set<std::string> names;
  for (const auto& o : oacs)
    if (!names.insert(o.name).second) return Fail(o.source, ": OAC '", o.name, "' is already defined");
  Library l;
  l.oacs_ = std::move(oacs);
  std::sort(l.oacs_.begin(), l.oacs_.end(), [](const Oac& a, const Oac& b) { return a.name < b.name; });
  return l;
}

Result<Library> Library::Load(const hierarchy::Hierarchy& h, const std::vector<std::string>& extra) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  auto add = [&](const std::string& path, bool bundled) -> Status {
    std::error_code ec;
    if (fs::is_regular_file(path, ec)) {
      files.push_back(path);
      return {};
    }
    if (!fs::is_directory(path, ec))
      return Fail(path, bundled ? ": the bundled OAC library is missing" : ": no such OAC file or folder");
    std::vector<std::string> here;
    for (const auto& e : fs::directory_iterator(path, ec))
      if (e.path().extension() == ".json") here.push_back(e.path().string());
    std::sort(here.begin(), here.end());
    files.insert(files.end(), here.begin(), here.end());
    return {};
  };
  if (auto s = add(DataDir() + "/oacs", true); !s) return s.error();
  for (const auto& e : extra)
    if (auto s = add(e, false); !s) return s.error();
  std::vector<Oac> oacs;
  for (const auto& f : files) {
    auto text = ReadFile(f);
    if (!text) return text.error();
    auto o = ParseOac(*text, f, h);
    if (!o) return o.error();
    oacs.push_back(std::move(*o));
  }
  return FromOacs(std::move(oacs));
}

const Oac* Library::Find(std::string_view n) const {
  for (const auto& o : oacs_)
    if (o.name == n) return &o;
  return nullptr;
}

Result<const Oac*> Library::Get(std::string_view n) const {
  if (const Oac* o = Find(n)) return o;
  std::string have;
  for (const auto& o : oacs_) have += (have.empty() ? "" : ", ") + o.name;
  return Fail("unknown OAC '", n, "' (have: ", have, ")");
}

}  // namespace afford::oac
