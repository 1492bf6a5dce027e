#include "afford/io/affordances_json.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "afford/geometry/properties.h"

namespace afford::io {

using nlohmann::json;

namespace {

double Round(double v, double q = 1e-4) { return std::round(v / q) * q; }

json PoseJson(const sampling::Sampling& s, std::uint32_t i) {
  const std::size_t c = s.contact_of(i);
  const auto q = s.Quaternion(i);
  return {{"position", {Round(s.cx[c], 1e-5), Round(s.cy[c], 1e-5), Round(s.cz[c], 1e-5)}},
          {"rotation", {Round(q[0], 1e-6), Round(q[1], 1e-6), Round(q[2], 1e-6), Round(q[3], 1e-6)}}};
}

}  // namespace

std::string AffordanceSummaryJson(const hierarchy::Hierarchy& h, const PrimitiveScene& scene,
                                  const hierarchy::SceneEvaluation& eval) {
  json j;
  j["schema"] = "afford.affordances/1";
  j["robot"] = eval.robot;
  j["hierarchy"] = h.source();
  json prims = json::array();
  const auto& nodes = h.nodes();
  for (std::size_t pi = 0; pi < scene.primitives.size(); ++pi) {
    const auto& p = scene.primitives[pi];
    const auto& s = eval.samplings[pi];
    const auto& r = eval.results[pi];
    json o;
    o["id"] = p.id;
    o["type"] = std::string(geometry::ToString(p.type()));
    if (pi < scene.names.size() && !scene.names[pi].empty()) o["name"] = scene.names[pi];
    o["samples"] = s.size();
    o["contacts"] = s.contacts();
    o["pair_candidate_poses"] = r.pair_candidate_poses;
    o["pairs_evaluated"] = r.pairs_evaluated;
    o["pair_step"] = Round(r.pair_step_used, 1e-4);
    json props = json::object();
    json affs = json::object();
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const auto& n = nodes[k];
      if (n.level == hierarchy::Level::kPrimitive) {
        const belief::Mass m = r.primitive_values.size() > k ? r.primitive_values[k] : belief::Mass{};
        props[n.name] = {{"b", Round(m.b)}, {"d", Round(m.d)}, {"e", Round(belief::Expected(m))}};
        continue;
      }
      if (!n.affordance) continue;
      const auto& st = r.stats[k];
      json a;
      const bool pair = n.level == hierarchy::Level::kPair;
      a[pair ? "pairs" : "samples"] = st.count;
      a["max_e"] = Round(st.max_e);
      a["mean_e"] = Round(st.mean_e());
      a["above_half"] = st.above_half;
      if (!r.evaluated[k]) a["evaluated"] = false;
      json best = json::array();
      if (pair) {
        for (const auto& bp : r.best_pairs[k]) {
          const auto x1 = s.Pose(bp.i), x2 = s.Pose(bp.j);
          best.push_back({{"poses", {PoseJson(s, bp.i), PoseJson(s, bp.j)}},
                          {"b", Round(bp.b)}, {"d", Round(bp.d)},
                          {"distance_m", Round(geometry::PairDistance(x1, x2))},
                          {"angle_rad", Round(geometry::PairAngle(x1, x2))}});
        }
      } else {
        for (const auto& bp : r.best_poses[k]) {
          json e = PoseJson(s, bp.index);
          e["b"] = Round(bp.b);
          e["d"] = Round(bp.d);
          best.push_back(e);
        }
      }
      a["best"] = best;
      affs[n.name] = a;
    }
    o["properties"] = props;
    o["affordances"] = affs;
    prims.push_back(o);
  }
  j["primitives"] = prims;
  return j.dump(1) + "\n";
}

namespace {
std::string Compact(std::size_t n) {
  char buf[32];
  if (n < 1000) std::snprintf(buf, sizeof buf, "%zu", n);
  else if (n < 100000) std::snprintf(buf, sizeof buf, "%.1fk", n / 1e3);
  else if (n < 1000000) std::snprintf(buf, sizeof buf, "%.0fk", n / 1e3);
  else std::snprintf(buf, sizeof buf, "%.1fM", n / 1e6);
  return buf;
}

std::string Short(const std::string& name) {
  // Column headers: drop the "Bi-G-" / "G-" prefixes' letters where long.
  std::string s = name;
  auto rep = [&](const std::string& a, const std::string& b) {
    for (std::size_t p; (p = s.find(a)) != std::string::npos;) s.replace(p, a.size(), b);
  };
  rep("Platform", "Plat");
  rep("Prismatic", "Prism");
  rep("Aligned", "Al");
  rep("Opposed", "Op");
  return s;
}
}  // namespace

std::string FormatAffordanceTable(const hierarchy::Hierarchy& h, const PrimitiveScene& scene,
                                  const hierarchy::SceneEvaluation& eval,
                                  const std::vector<std::string>& columns) {
  const auto& nodes = h.nodes();
  std::string out;
  for (hierarchy::Level level : {hierarchy::Level::kPose, hierarchy::Level::kPair}) {
    std::vector<int> cols;
    for (int k : h.Affordances(level)) {
      bool want = columns.empty();
      for (const auto& c : columns) want |= c == nodes[k].name;
      bool any = false;
      for (const auto& r : eval.results) any |= r.evaluated.size() > std::size_t(k) && r.evaluated[k];
      if (want && any) cols.push_back(k);
    }
    if (cols.empty()) continue;
    const int w = level == hierarchy::Level::kPose ? 10 : 11;
    char buf[256];
    out += level == hierarchy::Level::kPose
               ? "Unimanual affordances per primitive: max E(a+) and the number of poses with E > 0.5\n"
               : "Bimanual affordances per primitive: max E(a+) and the number of pose pairs with E > 0.5\n";
    std::snprintf(buf, sizeof buf, "%4s %-8s %-16s %8s", "id", "type", "name",
                  level == hierarchy::Level::kPose ? "poses" : "pairs");
    out += buf;
    for (int k : cols) {
      std::snprintf(buf, sizeof buf, " %*s", w, Short(nodes[k].name).substr(0, w).c_str());
      out += buf;
    }
    out += "\n";
    for (std::size_t pi = 0; pi < scene.primitives.size(); ++pi) {
      const auto& p = scene.primitives[pi];
      const auto& r = eval.results[pi];
      const std::string name = pi < scene.names.size() ? scene.names[pi].substr(0, 16) : "";
      const std::size_t count = level == hierarchy::Level::kPose ? eval.samplings[pi].size() : r.pairs_evaluated;
      std::snprintf(buf, sizeof buf, "%4d %-8s %-16s %8s", p.id,
                    std::string(geometry::ToString(p.type())).c_str(), name.c_str(), Compact(count).c_str());
      out += buf;
      for (int k : cols) {
        const auto& st = r.stats[k];
        std::string cell;
        if (st.count == 0) {
          cell = "-";
        } else {
          std::snprintf(buf, sizeof buf, "%.2f %s", st.max_e, st.above_half ? Compact(st.above_half).c_str() : "·");
          cell = buf;
        }
        std::snprintf(buf, sizeof buf, " %*s", w + (st.above_half || st.count == 0 ? 0 : 1), cell.c_str());
        out += buf;
      }
      out += "\n";
    }
    out += "\n";
  }
  return out;
}

}  // namespace afford::io
