#include "afford/hierarchy/embodiment.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace afford::hierarchy {

namespace {
Result<double> Length(const nlohmann::json& j, const char* key, std::string_view src) {
  if (!j.contains(key))
    return Fail(std::string(src), ": missing field '", key, "' (a length in metres)");
  const auto& v = j.at(key);
  if (!v.is_number())
    return Fail(std::string(src), ": field '", key, "': expected a number (metres)");
  const double d = v.get<double>();
  if (!std::isfinite(d) || d <= 0 || d > 10)
    return Fail(std::string(src), ": field '", key, "': expected a length in (0, 10] m, got ", d);
  return d;
}

// An optional number in object j (absent: *out unchanged) within [lo, hi].
Status OptionalNumber(const nlohmann::json& j, const char* key, double lo, double hi,
                      double* out, const std::string& where) {
  if (!j.contains(key)) return {};
  const auto& v = j.at(key);
  if (!v.is_number()) return Fail(where, ".", key, ": expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi)
    return Fail(where, ".", key, ": expected a number in [", lo, ", ", hi, "], got ", d);
  *out = d;
  return {};
}

// An optional list of 3-vectors (absent: *out unchanged); unit ones normalised.
Status OptionalVectors(const nlohmann::json& j, const char* key, bool unit,
                       std::vector<std::array<double, 3>>* out, const std::string& where) {
  if (!j.contains(key)) return {};
  const auto& v = j.at(key);
  if (!v.is_array() || v.empty()) return Fail(where, ".", key, ": expected a non-empty list of [x, y, z]");
  std::vector<std::array<double, 3>> r;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& e = v[i];
    if (!e.is_array() || e.size() != 3 || !e[0].is_number() || !e[1].is_number() || !e[2].is_number())
      return Fail(where, ".", key, "[", i, "]: expected [x, y, z]");
    std::array<double, 3> a{e[0].get<double>(), e[1].get<double>(), e[2].get<double>()};
    const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (!std::isfinite(n) || std::fabs(a[0]) > 10 || std::fabs(a[1]) > 10 || std::fabs(a[2]) > 10 ||
        (unit && n < 1e-9))
      return Fail(where, ".", key, "[", i, "]: expected finite coordinates", unit ? " of a non-zero direction" : " within 10 m");
    if (unit)
      for (double& c : a) c /= n;
    r.push_back(a);
  }
  *out = std::move(r);
  return {};
}

Status ParseReach(const nlohmann::json& j, ReachModel* r, const std::string& src) {
  const std::string w = src + ": reach";
  if (!j.is_object()) return Fail(w, ": expected an object");
  if (auto s = OptionalVectors(j, "shoulders", false, &r->shoulders, w); !s) return s;
  if (auto s = OptionalVectors(j, "approach", true, &r->approach, w); !s) return s;
  struct F { const char* k; double lo, hi; double* out; } f[] = {
      {"min_reach", 0, 10, &r->min_reach}, {"max_reach", 0, 10, &r->max_reach},
      {"min_height", -10, 10, &r->min_height}, {"max_height", -10, 10, &r->max_height},
      {"approach_cone", 0, 3.14159265358979, &r->approach_cone}};
  for (auto& x : f)
    if (auto s = OptionalNumber(j, x.k, x.lo, x.hi, x.out, w); !s) return s;
  if (r->min_reach >= r->max_reach) return Fail(w, ": min_reach must be below max_reach");
  if (r->min_height >= r->max_height) return Fail(w, ": min_height must be below max_height");
  return {};
}

Status ParseActions(const nlohmann::json& j, ActionLimits* a, const std::string& src) {
  const std::string w = src + ": actions";
  if (!j.is_object()) return Fail(w, ": expected an object");
  struct F { const char* k; double lo, hi; double* out; } f[] = {
      {"weight", 1, 1000, &a->weight}, {"support_share", 0.01, 1, &a->support_share},
      {"lean_force", 1, 5000, &a->lean_force}, {"push_force", 1, 5000, &a->push_force},
      {"pull_force", 1, 5000, &a->pull_force}, {"turn_force", 1, 5000, &a->turn_force},
      {"grip_force", 1, 1000, &a->grip_force}, {"payload", 0.01, 500, &a->payload},
      {"hold_pull", 0.1, 1000, &a->hold_pull}, {"approach_distance", 0.01, 0.5, &a->approach_distance},
      {"push_distance", 0.001, 0.5, &a->push_distance}, {"lift_height", 0.005, 0.5, &a->lift_height},
      {"pull_distance", 0.005, 0.5, &a->pull_distance}, {"turn_angle", 0.01, 3.14159265358979, &a->turn_angle},
      {"support_yield", 0.0001, 0.2, &a->support_yield},
      {"normal_tolerance", 0.001, 1.5707963267949, &a->normal_tolerance}};
  for (auto& x : f)
    if (auto s = OptionalNumber(j, x.k, x.lo, x.hi, x.out, w); !s) return s;
  return {};
}
}  // namespace

ReachModel DefaultReach(const Embodiment& e) {
  const double s = e.beta_L / 0.1971;
  ReachModel r;
  r.shoulders = {{0, e.beta_sh / 2, 1.45 * s}, {0, -e.beta_sh / 2, 1.45 * s}};
  r.min_reach = 0.2 * s;
  r.max_reach = 0.75 * s;
  r.min_height = 0;
  r.max_height = 2.2 * s;
  r.approach = {{1, 0, 0}, {0, 0, -1}, {0, 0, 1}, {0, 1, 0}, {0, -1, 0}};
  return r;
}

Status Embodiment::Validate() const {
  const double v[] = {beta_L, beta_B, beta_A, beta_F, beta_sh};
  const char* n[] = {"hand_length", "hand_breadth", "hand_aperture", "forehand_length",
                     "shoulder_length"};
  for (int i = 0; i < 5; ++i)
    if (!std::isfinite(v[i]) || v[i] <= 0 || v[i] > 10)
      return Fail("robot '", name, "': ", n[i], ": expected a length in (0, 10] m, got ", v[i]);
  if (beta_sh <= beta_L)
    return Fail("robot '", name, "': shoulder_length (", beta_sh,
                ") must exceed hand_length (", beta_L, ") or no hand pair is ever feasible");
  return {};
}

std::vector<std::string> BuiltinRobots() { return {"human", "armar3", "armar4", "walkman"}; }

std::string DataDir() {
  if (const char* env = std::getenv("AFFORD_DATA_DIR"); env && *env) return env;
  return AFFORD_DATA_DIR;
}

namespace {
Result<Embodiment> ParseEmbodimentImpl(std::string_view text, std::string_view src) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return Fail(std::string(src), ": invalid JSON (", e.what(), ")");
  }
  if (!j.is_object()) return Fail(std::string(src), ": expected a JSON object");
  if (j.contains("schema")) {
    if (!j["schema"].is_string()) return Fail(std::string(src), ": schema: expected a string");
    const std::string s = j["schema"];
    if (s.rfind("afford.robot/", 0) != 0)
      return Fail(std::string(src), ": schema '", s, "' is not a robot file (expected afford.robot/1)");
    if (s != "afford.robot/1")
      return Fail(std::string(src), ": unsupported schema version '", s, "' (this build reads afford.robot/1)");
  }
  Embodiment e;
  e.name = j.value("name", std::string(src));
  struct F { const char* key; double* out; } fields[] = {
      {"hand_length", &e.beta_L}, {"hand_breadth", &e.beta_B}, {"hand_aperture", &e.beta_A},
      {"forehand_length", &e.beta_F}, {"shoulder_length", &e.beta_sh}};
  for (auto& f : fields) {
    auto v = Length(j, f.key, src);
    if (!v) return v.error();
    *f.out = *v;
  }
  if (auto st = e.Validate(); !st) return Fail(std::string(src), ": ", st.message());
  e.reach = DefaultReach(e);
  if (j.contains("reach"))
    if (auto st = ParseReach(j["reach"], &e.reach, std::string(src)); !st) return st.error();
  if (j.contains("actions"))
    if (auto st = ParseActions(j["actions"], &e.actions, std::string(src)); !st) return st.error();
  return e;
}

}  // namespace

Result<Embodiment> ParseEmbodiment(std::string_view text, std::string_view src) {
  try {
    return ParseEmbodimentImpl(text, src);
  } catch (const nlohmann::json::exception& e) {
    return Fail(std::string(src), ": unexpected JSON value (", e.what(), ")");
  }
}

Result<Embodiment> LoadEmbodiment(std::string_view name_or_path) {
  std::string path(name_or_path);
  bool builtin = false;
  for (const auto& b : BuiltinRobots()) {
    if (name_or_path == b) {
      path = DataDir() + "/robots/" + b + ".json";
      builtin = true;
    }
  }
  std::error_code ec;
  if (!builtin && !std::filesystem::is_regular_file(path, ec)) {
    std::string names;
    for (const auto& b : BuiltinRobots()) names += (names.empty() ? "" : ", ") + b;
    return Fail("unknown robot '", std::string(name_or_path), "' (expected ", names,
                " or a path to a robot file)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Fail(path, ": cannot open robot file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseEmbodiment(ss.str(), path);
}

}  // namespace afford::hierarchy
