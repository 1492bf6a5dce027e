#include "afford/hierarchy/embodiment.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "afford/core/file.h"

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
}  // namespace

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
  auto text = ReadFile(path, "robot file");
  if (!text) return text.error();
  return ParseEmbodiment(*text, path);
}

}  // namespace afford::hierarchy
