// Run reports: afford.run/1 JSON and the top-view SVG (report.h).
#include "afford/strategy/report.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "afford/geometry/polygon.h"
#include "afford/sim/validate.h"

namespace afford::strategy {
namespace {

using geometry::polygon::Vec2;
using nlohmann::json;


double Round(double v, double unit) { return std::round(v / unit) * unit; }

// Points on the surface of geom g (its own frame), enough for its xy hull.
std::vector<Eigen::Vector3d> GeomOutline(const mjModel* m, int g) {
  const mjtNum* s = m->geom_size + 3 * g;
  std::vector<Eigen::Vector3d> p;
  auto ring = [&](double r, double z) {
    for (int k = 0; k < 16; ++k) {
      const double a = 2 * M_PI * k / 16;
      p.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  };
  switch (m->geom_type[g]) {
    case mjGEOM_BOX:
      for (int k = 0; k < 8; ++k) p.emplace_back(k & 1 ? s[0] : -s[0], k & 2 ? s[1] : -s[1], k & 4 ? s[2] : -s[2]);
      break;
    case mjGEOM_CYLINDER:
      ring(s[0], -s[1]), ring(s[0], s[1]);
      break;
    case mjGEOM_CAPSULE:  // ends as rings of the radius around both end points, and their caps
      for (double z : {-s[1], s[1]}) {
        ring(s[0], z);
        for (int k = 0; k < 16; ++k) {
          const double a = 2 * M_PI * k / 16;
          p.emplace_back(s[0] * std::cos(a), 0, z + s[0] * std::sin(a));
          p.emplace_back(0, s[0] * std::cos(a), z + s[0] * std::sin(a));
        }
      }
      break;
    case mjGEOM_ELLIPSOID:
      for (int k = 0; k < 8; ++k) p.emplace_back(k & 1 ? s[0] : -s[0], k & 2 ? s[1] : -s[1], k & 4 ? s[2] : -s[2]);
      break;
    default:  // sphere, mesh and the rest: the bounding sphere's equator
      ring(m->geom_type[g] == mjGEOM_SPHERE ? s[0] : m->geom_rbound[g], 0);
  }
  return p;
}

struct Footprint {
  std::vector<Vec2> hull;
  std::string rgb;
};

std::string Hex(const float* rgba) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(rgba[0] * 255), static_cast<int>(rgba[1] * 255),
                static_cast<int>(rgba[2] * 255));
  return buf;
}

// Footprints of every visible geom in the world's current state.
std::vector<Footprint> Footprints(const sim::World& w) {
  const mjModel* m = w.model();
  const mjData* d = w.data();
  std::vector<Footprint> out;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_type[g] == mjGEOM_PLANE || m->geom_type[g] == mjGEOM_HFIELD) continue;
    if (w.bodies()[static_cast<std::size_t>(m->geom_bodyid[g])].own || m->geom_rgba[4 * g + 3] == 0) continue;
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
    const Eigen::Map<const Eigen::Vector3d> t(d->geom_xpos + 3 * g);
    std::vector<Vec2> pts;
    for (const auto& p : GeomOutline(m, g)) {
      const Eigen::Vector3d q = R * p + t;
      pts.emplace_back(q.x(), q.y());
    }
    out.push_back({geometry::polygon::ConvexHull(std::move(pts)), Hex(m->geom_rgba + 4 * g)});
  }
  return out;
}

// Page coordinates: x of the world up the page, y to the left.
struct Page {
  double xmin, xmax, ymin, ymax, scale = 150, margin = 20;
  double U(double y) const { return margin + (ymax - y) * scale; }
  double V(double x) const { return margin + (xmax - x) * scale; }
  double width() const { return 2 * margin + (ymax - ymin) * scale; }
  double height() const { return 2 * margin + (xmax - xmin) * scale; }
};

std::string Polygon(const Page& pg, const std::vector<Vec2>& h, const std::string& style) {
  std::string s = "<polygon points=\"";
  char buf[64];
  for (const auto& v : h) {
    std::snprintf(buf, sizeof buf, "%.1f,%.1f ", pg.U(v.y()), pg.V(v.x()));
    s += buf;
  }
  return s + "\" " + style + "/>\n";
}

std::string Color(const std::string& outcome) {
  if (outcome == "confirmed" || outcome == "success") return "#1a9641";
  if (outcome == "refuted" || outcome == "failed") return "#d7191c";
  return "#777777";
}

}  // namespace

void MeasureWorld(const sim::World& w, Report* r) {
  for (const auto& b : w.bodies())
    if (b.id > 0 && !b.own && (b.free || b.jointed) && !b.name.empty())
      r->bodies[b.name] = {w.Moved(b.id), w.Rotated(b.id)};
  const mjModel* m = w.model();
  const mjData* d = w.data();
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) continue;
    if (w.bodies()[static_cast<std::size_t>(m->jnt_bodyid[j])].own) continue;
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    const int a = m->jnt_qposadr[j];
    r->joints[name ? name : "joint" + std::to_string(j)] = d->qpos[a] - w.Initial().qpos[static_cast<std::size_t>(a)];
  }
}

std::string ReportJson(const Report& r) {
  json steps = json::array();
  for (const auto& s : r.steps) {
    json poses = json::array();
    for (const auto& X : s.poses) poses.push_back(sim::PoseToJson(X));
    steps.push_back({{"oac", s.oac},
                     {"primitive", s.primitive},
                     {"scene", s.scene},
                     {"affordance", s.affordance},
                     {"e_before", Round(s.e_before, 1e-4)},
                     {"e_after", Round(s.e_after, 1e-4)},
                     {"outcome", s.outcome},
                     {"bodies", s.bodies},
                     {"ms", Round(s.ms, 0.1)},
                     {"measured", Round(s.measured, 1e-4)},
                     {"action", s.action},
                     {"observation", s.observation},
                     {"base", sim::PoseToJson(s.base)},
                     {"poses", poses},
                     {"reason", s.reason}});
  }
  json per = json::array();
  for (const auto& p : r.perceptions)
    per.push_back({{"scene", p.scene},
                   {"base", sim::PoseToJson(p.base)},
                   {"views", p.views},
                   {"primitives", p.primitives},
                   {"free_space_blocked", p.free_space_blocked},
                   {"perception_ms", Round(p.perception_ms, 0.1)},
                   {"detection_ms", Round(p.detection_ms, 0.1)}});
  json bodies = json::object(), joints = json::object();
  for (const auto& [n, b] : r.bodies) bodies[n] = {{"moved", Round(b.moved, 1e-4)}, {"rotated", Round(b.rotated, 1e-4)}};
  for (const auto& [n, v] : r.joints) joints[n] = Round(v, 1e-4);
  const json j = {{"schema", "afford.run/1"},
                  {"scenario", r.scenario},
                  {"world", r.world},
                  {"robot", r.robot},
                  {"seed", r.seed},
                  {"success", r.success},
                  {"summary", r.summary},
                  {"steps", steps},
                  {"perceptions", per},
                  {"bodies", bodies},
                  {"joints", joints},
                  {"time",
                   {{"perception_ms", Round(r.time.perception_ms, 0.1)},
                    {"detection_ms", Round(r.time.detection_ms, 0.1)},
                    {"proposal_ms", Round(r.time.proposal_ms, 0.1)},
                    {"physics_ms", Round(r.time.physics_ms, 0.1)},
                    {"total_ms", Round(r.time.total_ms, 0.1)}}}};
  return j.dump(2) + "\n";
}

std::string TopViewSvg(sim::World& w, const Report& r) {
  const sim::Snapshot now = w.Save();
  w.Restore(w.Initial());
  w.Forward();
  const auto before = Footprints(w);
  w.Restore(now);
  w.Forward();
  const auto after = Footprints(w);
  // Bounds: the bases, the poses and every footprint within 4 m of a base.
  std::vector<Eigen::Vector2d> keep;
  std::vector<sim::RigidPose> bases;
  for (const auto& p : r.perceptions) bases.push_back(p.base);
  for (const auto& s : r.steps) bases.push_back(s.base);
  if (bases.empty()) bases.push_back(w.RobotBase());
  for (const auto& b : bases) keep.emplace_back(b.t.x(), b.t.y());
  auto near = [&](const Vec2& v) {
    for (const auto& b : bases)
      if ((v - Vec2(b.t.x(), b.t.y())).norm() < 4) return true;
    return false;
  };
  for (const auto* fps : {&before, &after})
    for (const auto& f : *fps)
      for (const auto& v : f.hull)
        if (near(v)) keep.push_back(v);
  Page pg{1e9, -1e9, 1e9, -1e9};
  for (const auto& v : keep) {
    pg.xmin = std::min(pg.xmin, v.x() - 0.3), pg.xmax = std::max(pg.xmax, v.x() + 0.3);
    pg.ymin = std::min(pg.ymin, v.y() - 0.3), pg.ymax = std::max(pg.ymax, v.y() + 0.3);
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" font-family=\"sans-serif\" "
                "font-size=\"11\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"#ffffff\"/>\n",
                std::max(pg.width(), 420.0), pg.height() + 44);
  std::string s = buf;
  for (const auto& f : after) s += Polygon(pg, f.hull, "fill=\"" + f.rgb + "\" fill-opacity=\"0.55\" stroke=\"none\"");
  for (const auto& f : before)
    s += Polygon(pg, f.hull, "fill=\"none\" stroke=\"#555555\" stroke-width=\"1\" stroke-dasharray=\"4 3\"");
  for (const auto& b : bases) {  // triangle pointing along the base's x
    const Eigen::Vector3d x = b.R.col(0), y = b.R.col(1);
    const Eigen::Vector3d a = b.t + 0.15 * x, c = b.t - 0.08 * x + 0.09 * y, e = b.t - 0.08 * x - 0.09 * y;
    s += Polygon(pg, {{a.x(), a.y()}, {c.x(), c.y()}, {e.x(), e.y()}},
                 "fill=\"#2b83ba\" fill-opacity=\"0.4\" stroke=\"#2b83ba\"");
  }
  int k = 0;
  for (const auto& st : r.steps) {
    ++k;
    for (const auto& X : st.poses) {  // arrow: from 12 cm before the pose to the pose, along z
      const Eigen::Vector3d z = X.R.col(2), a = X.t - 0.12 * z;
      const std::string c = Color(st.outcome);
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2.5\"/>\n"
                    "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" fill=\"%s\"/>\n"
                    "<text x=\"%.1f\" y=\"%.1f\" fill=\"%s\">%d</text>\n",
                    pg.U(a.y()), pg.V(a.x()), pg.U(X.t.y()), pg.V(X.t.x()), c.c_str(), pg.U(X.t.y()), pg.V(X.t.x()),
                    c.c_str(), pg.U(a.y()) + 4, pg.V(a.x()) - 4, c.c_str(), k);
      s += buf;
    }
  }
  std::snprintf(buf, sizeof buf,
                "<text x=\"%.0f\" y=\"%.0f\">%s (%s, seed %llu): %s; top view, x up the page.</text>\n"
                "<text x=\"%.0f\" y=\"%.0f\">dashed: before; filled: after; blue: robot bases; arrows: hand poses by "
                "step</text>\n</svg>\n",
                pg.margin, pg.height() + 16, r.scenario.c_str(), r.robot.c_str(),
                static_cast<unsigned long long>(r.seed), r.success ? "success" : "not achieved", pg.margin,
                pg.height() + 32);
  return s + buf;
}

}  // namespace afford::strategy
