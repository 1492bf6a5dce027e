// Encoding of the pilot protocol's payloads (encode.h).
#include "encode.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>

#include "afford/sim/camera.h"

namespace afford::pilot::internal {
namespace {

using hierarchy::Expr;
using hierarchy::Level;
using hierarchy::Property;

Json Mat(const Eigen::Matrix3d& R) {  // columns (the box axes)
  return Json::array({Vec(R.col(0)), Vec(R.col(1)), Vec(R.col(2))});
}

Json ShapeJson(const geometry::Primitive& p) {
  if (const auto* pl = p.plane()) {
    Json poly = Json::array();
    for (const auto& v : pl->polygon) poly.push_back(Vec(v));
    return {{"normal", Vec(pl->normal)}, {"offset", pl->offset}, {"polygon", poly}, {"thickness", pl->thickness}};
  }
  if (const auto* c = p.cylinder())
    return {{"point", Vec(c->point)}, {"axis", Vec(c->axis)}, {"radius", c->radius}, {"height", c->length}};
  const auto* s = p.sphere();
  return {{"center", Vec(s->center)}, {"radius", s->radius}};
}

// Quantisation of values in [lo, lo + 65535 · scale].
struct Grid {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  void Add(const Eigen::Vector3d& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
  double Scale(double steps) const { return std::max((hi - lo).maxCoeff() / steps, 1e-9); }
};

void Put16(std::string* out, int v) {
  out->push_back(static_cast<char>(v & 255));
  out->push_back(static_cast<char>((v >> 8) & 255));
}

std::uint32_t Colour(double s) {  // s in [0, 1]: red → yellow → green → cyan → blue
  static const double stops[5][3] = {{1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};
  const double x = std::clamp(s, 0.0, 1.0) * 4;
  const int k = std::min(3, static_cast<int>(x));
  std::uint32_t c = 0;
  for (int j = 0; j < 3; ++j) {
    const double v = stops[k][j] + (x - k) * (stops[k + 1][j] - stops[k][j]);
    c = c << 8 | static_cast<std::uint32_t>(std::lround(255 * v));
  }
  return c;
}

const char* UnitName(Property p) {
  switch (hierarchy::UnitOf(p)) {
    case hierarchy::Unit::kLength: return "m";
    case hierarchy::Unit::kAngle: return "rad";
    default: return "";
  }
}

// The quantity a pose-level leaf thresholds at `sample` (null: pair level).
Json PoseProperty(const fusion::FusedScene& f, std::size_t pi, Property p, std::size_t sample) {
  const auto& x = f.evaluation(pi).extents;
  const std::vector<float>* v = p == Property::kVxs   ? &x.vxs
                                : p == Property::kVxa ? &x.vxa
                                : p == Property::kVys ? &x.vys
                                : p == Property::kVya ? &x.vya
                                                      : nullptr;
  if (v) return sample < v->size() ? Json((*v)[sample]) : Json();
  if (p != Property::kPoseZ) return Json();
  const auto& s = f.sampling(pi);
  const std::size_t c = s.contact_of(sample);
  const double* up = f.evaluator().options().up;
  return up[0] * s.cx[c] + up[1] * s.cy[c] + up[2] * s.cz[c];
}

struct Explainer {
  const fusion::FusedScene& f;
  std::size_t pi, sample;
  Json out = Json::array();
  std::set<int> seen;

  void Node(int n, int depth) {
    const auto& node = f.hierarchy().nodes()[static_cast<std::size_t>(n)];
    Json j = {{"node", node.name}, {"depth", depth}, {"rule", node.rule}, {"b", nullptr}, {"d", nullptr},
              {"e", nullptr}, {"threshold", nullptr}, {"measured", nullptr}, {"unit", ""}};
    belief::Mass m{0, 0};
    bool known = true;
    if (node.level == Level::kPrimitive) {
      m = f.evaluation(pi).primitive_values[static_cast<std::size_t>(n)];
    } else if (const belief::Field* fld = node.level == Level::kPose ? f.Field(n, pi) : nullptr;
               fld && sample < fld->b.size()) {
      m = {fld->b[sample], fld->d[sample]};
    } else {
      known = false;  // pair level: no value at one pose
    }
    if (known) j["b"] = m.b, j["d"] = m.d, j["e"] = belief::Expected(m);
    out.push_back(j);
    if (seen.insert(n).second) Walk(node.expr, depth + 1);
  }

  void Leaf(const Expr& e, int depth) {
    const auto& robot = f.evaluator().robot();
    const double v1 = f.hierarchy().Resolve(*e.v1, robot);
    const double v2 = e.v2 ? f.hierarchy().Resolve(*e.v2, robot) : 0;
    const std::string prop(hierarchy::ToString(e.property));
    Json threshold = v1;
    std::string rule = prop + (e.comparison == 0 ? " > " : " < ") + std::to_string(v1);
    if (e.comparison == 2) {
      threshold = e.approx ? Json::array({v1 - v2, v1 + v2}) : Json::array({v1, v2});
      rule = prop + (e.approx ? " ~ " + std::to_string(v1) + " +- " + std::to_string(v2)
                              : " in [" + std::to_string(v1) + ", " + std::to_string(v2) + "]");
    }
    Json measured = hierarchy::LevelOf(e.property) == Level::kPrimitive
                        ? Json(hierarchy::PrimitiveProperty(f.primitive(pi), e.property))
                        : PoseProperty(f, pi, e.property, sample);
    out.push_back({{"node", prop}, {"depth", depth}, {"rule", rule}, {"b", nullptr}, {"d", nullptr},
                   {"e", nullptr}, {"threshold", threshold}, {"measured", measured}, {"unit", UnitName(e.property)}});
  }

  void Walk(const Expr& e, int depth) {
    if (e.kind == Expr::Kind::kNodeRef) return Node(e.node, depth);
    if (e.kind == Expr::Kind::kLeaf) return Leaf(e, depth);
    for (const Expr& c : e.children) Walk(c, depth);
  }
};

}  // namespace

std::string Base64(const void* data, std::size_t n) {
  static const char k[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t v = std::uint32_t(p[i]) << 16 | (i + 1 < n ? std::uint32_t(p[i + 1]) << 8 : 0) |
                            (i + 2 < n ? std::uint32_t(p[i + 2]) : 0);
    out.push_back(k[v >> 18 & 63]);
    out.push_back(k[v >> 12 & 63]);
    out.push_back(i + 1 < n ? k[v >> 6 & 63] : '=');
    out.push_back(i + 2 < n ? k[v & 63] : '=');
  }
  return out;
}

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json PrimitiveJson(const geometry::Primitive& p, const hierarchy::PrimitiveEvaluation& ev,
                   const hierarchy::Hierarchy& h) {
  Json aff = Json::array();
  for (std::size_t n = 0; n < h.nodes().size(); ++n) {
    if (!h.nodes()[n].affordance || n >= ev.stats.size() || (n < ev.evaluated.size() && !ev.evaluated[n])) continue;
    const auto& st = ev.stats[n];
    if (h.nodes()[n].level == Level::kPrimitive) {
      const float e = belief::Expected(ev.primitive_values[n]);
      aff.push_back({{"node", h.nodes()[n].name}, {"max_e", e}, {"above_half", e > 0.5f ? 1 : 0}});
    } else if (st.count > 0) {
      aff.push_back({{"node", h.nodes()[n].name}, {"max_e", st.max_e}, {"above_half", st.above_half}});
    }
  }
  return {{"id", p.id},
          {"type", std::string(geometry::ToString(p.type()))},
          {"box", {{"center", Vec(p.box.center)}, {"axes", Mat(p.box.axes)}, {"half", Vec(0.5 * p.box.extents)}}},
          {"shape", ShapeJson(p)},
          {"affordances", aff}};
}

Json FieldJson(const sampling::Sampling& s, const belief::Field& f) {
  Grid g;
  const std::size_t C = s.contacts(), R = static_cast<std::size_t>(s.rotations);
  for (std::size_t c = 0; c < C; ++c) g.Add(Eigen::Vector3d(s.cx[c], s.cy[c], s.cz[c]));
  const double scale = g.Scale(65535);
  std::string pos, val;
  pos.reserve(6 * C), val.reserve(C);
  for (std::size_t c = 0; c < C; ++c) {
    const Eigen::Vector3d p(s.cx[c], s.cy[c], s.cz[c]);
    for (int k = 0; k < 3; ++k) Put16(&pos, static_cast<int>(std::lround((p[k] - g.lo[k]) / scale)));
    float best = 0;
    for (std::size_t r = 0; r < R && c * R + r < f.b.size(); ++r)
      best = std::max(best, belief::Expected(belief::Mass{f.b[c * R + r], f.d[c * R + r]}));
    val.push_back(static_cast<char>(std::lround(255 * std::clamp(best, 0.0f, 1.0f))));
  }
  return {{"contacts", C}, {"origin", C ? Vec(g.lo) : Vec(Eigen::Vector3d::Zero())}, {"scale", scale},
          {"positions", Base64(pos.data(), pos.size())}, {"values", Base64(val.data(), val.size())}};
}

Json CloudJson(const perception::Cloud& c, const std::vector<int>& labels) {
  Grid g;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i)) g.Add(c.points[i].cast<double>());
  const Eigen::Vector3d mid = 0.5 * (g.lo + g.hi);
  const double scale = 2 * g.Scale(65534);
  std::string pts, lab;
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.valid(i)) continue;
    for (int k = 0; k < 3; ++k) Put16(&pts, static_cast<int>(std::lround((c.points[i][k] - mid[k]) / scale)));
    if (labels.size() == c.size()) Put16(&lab, labels[i]);
    ++n;
  }
  Json j = {{"count", n}, {"origin", n ? Vec(mid) : Vec(Eigen::Vector3d::Zero())}, {"scale", scale},
            {"points", Base64(pts.data(), pts.size())}};
  if (labels.size() == c.size()) j["labels"] = Base64(lab.data(), lab.size());
  return j;
}

Json DepthImageJson(const perception::Cloud& c, double min_range, double max_range, int step) {
  const int w = c.width / step, h = c.height / step;
  std::vector<std::uint32_t> rgb(static_cast<std::size_t>(std::max(w, 0)) * static_cast<std::size_t>(std::max(h, 0)));
  const perception::RigidPose X_SW = c.X_WS.inverse();
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v * step) * static_cast<std::size_t>(c.width) +
                            static_cast<std::size_t>(u * step);
      const double z = c.valid(i) ? (X_SW * c.points[i].cast<double>()).z() : -1;
      rgb[static_cast<std::size_t>(v * w + u)] = z > 0 ? Colour((z - min_range) / (max_range - min_range)) : 0;
    }
  const std::string png = sim::EncodePng(w, h, rgb);
  return {{"width", w}, {"height", h}, {"png", Base64(png.data(), png.size())}};
}

Json ExplainChain(const fusion::FusedScene& f, std::size_t pi, int node, std::size_t sample) {
  Explainer e{f, pi, sample, Json::array(), {}};
  e.Node(node, 0);
  return e.out;
}

}  // namespace afford::pilot::internal
