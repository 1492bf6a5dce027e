#include "afford/sampling/sampling.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "afford/geometry/polygon.h"

namespace afford::sampling {

using geometry::Vec2;
using geometry::Vec3;

namespace {
constexpr double kMaxPosesPerPrimitive = 2.0e8;  // ~11 GB of fields: refuse beyond

Vec3 AnyPerpendicular(const Vec3& a) {
  const Vec3 ref = std::abs(a.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  return a.cross(ref).normalized();
}
}  // namespace

std::string_view ToString(ContactKind k) {
  switch (k) {
    case ContactKind::kFace: return "face";
    case ContactKind::kBackFace: return "back face";
    case ContactKind::kEdge: return "edge";
    case ContactKind::kSurface: return "surface";
  }
  return "?";
}

Status Options::Validate() const {
  if (!std::isfinite(step) || step < 0.001 || step > 10)
    return Fail("sampling step: expected a length in [0.001, 10] m, got ", step);
  if (rotations < 1 || rotations > 360)
    return Fail("sampling rotations: expected 1..360, got ", rotations);
  if (!faces && !edges) return Fail("sampling: faces and edges both disabled");
  return {};
}

std::array<float, 4> Sampling::Quaternion(std::size_t i) const {
  const std::size_t f = frame[contact_of(i)];
  const int k = rotation_of(i);
  // q_frame ⊗ (cos, 0, 0, sin): the product with qz's zero terms dropped.
  const double w0 = fw[f], x0 = fx[f], y0 = fy[f], z0 = fz[f];
  const double ch = half_cos[std::size_t(k)], sh = half_sin[std::size_t(k)];
  double w = w0 * ch - z0 * sh, x = x0 * ch + y0 * sh, y = y0 * ch - x0 * sh, z = z0 * ch + w0 * sh;
  if (w < 0) { w = -w; x = -x; y = -y; z = -z; }
  return {float(w), float(x), float(y), float(z)};
}

std::size_t Sampling::MemoryBytes() const {
  std::size_t bytes = kind.size() * sizeof(ContactKind) + segment.size() * sizeof(std::int32_t) +
                      frame.size() * sizeof(std::uint32_t);
  for (const auto* a : {&cx, &cy, &cz, &zx, &zy, &zz, &rx, &ry, &rz, &u, &v, &axial}) bytes += a->size() * sizeof(float);
  for (const auto* a : {&fw, &fx, &fy, &fz, &half_cos, &half_sin}) bytes += a->size() * sizeof(double);
  return bytes;
}

Eigen::Isometry3d Sampling::Pose(std::size_t i) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const auto q = Quaternion(i);
  X.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  X.translation() = Position(i);
  return X;
}

Eigen::Vector3d Sampling::Position(std::size_t i) const {
  const std::size_t c = contact_of(i);
  return {cx[c], cy[c], cz[c]};
}

Eigen::Vector3d Sampling::AxisY(std::size_t i) const {
  const auto q = Quaternion(i);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix().col(1);
}

namespace {

// Room for about `contacts` contacts (an estimate: only touched pages cost).
void Reserve(std::size_t contacts, Sampling* s) {
  for (auto* v : {&s->cx, &s->cy, &s->cz, &s->zx, &s->zy, &s->zz, &s->rx, &s->ry, &s->rz, &s->u, &s->v, &s->axial})
    v->reserve(contacts);
  s->kind.reserve(contacts);
  s->segment.reserve(contacts);
}

struct Builder {
  Sampling* s;
  void Contact(const Vec3& c, const Vec3& z, const Vec3& x0, ContactKind k, float u, float v,
               int seg, float axial) {
    s->cx.push_back(float(c.x())); s->cy.push_back(float(c.y())); s->cz.push_back(float(c.z()));
    s->zx.push_back(float(z.x())); s->zy.push_back(float(z.y())); s->zz.push_back(float(z.z()));
    s->rx.push_back(float(x0.x())); s->ry.push_back(float(x0.y())); s->rz.push_back(float(x0.z()));
    s->kind.push_back(k);
    s->u.push_back(u); s->v.push_back(v); s->segment.push_back(seg); s->axial.push_back(axial);
  }
};

void SamplePlane(const geometry::Primitive& p, const Options& o, Sampling* s) {
  const geometry::Plane& pl = *p.plane();
  const geometry::PlaneFrame& f = p.frame;
  const double h = 0.5 * pl.thickness;
  Builder b{s};
  if (o.faces) {
    double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
    for (const auto& q : f.polygon) {
      u0 = std::min(u0, q.x()); u1 = std::max(u1, q.x());
      v0 = std::min(v0, q.y()); v1 = std::max(v1, q.y());
    }
    // Cell-centred grid over the polygon's box, aligned with the frame
    // (min-area rectangle): each contact stands for one step × step cell, so
    // no contact falls on the boundary of a rectangle.
    const int nu = std::max(1, int(std::ceil((u1 - u0) / o.step - 1e-9)));
    const int nv = std::max(1, int(std::ceil((v1 - v0) / o.step - 1e-9)));
    const double su = u0 + 0.5 * ((u1 - u0) - (nu - 1) * o.step);
    const double sv = v0 + 0.5 * ((v1 - v0) - (nv - 1) * o.step);
    for (int side = 0; side < (pl.two_sided || o.two_sided ? 2 : 1); ++side) {
      const Vec3 z = side == 0 ? Vec3(-pl.normal) : pl.normal;
      const double lift = side == 0 ? h : -h;
      std::vector<double> xs;
      for (int j = 0; j < nv; ++j) {
        geometry::polygon::RowCrossings(f.polygon, sv + j * o.step, &xs);
        std::size_t right = 0;  // crossings ≤ q.x: the rest lie to its right
        for (int i = 0; i < nu; ++i) {
          const Vec2 q(su + i * o.step, sv + j * o.step);
          while (right < xs.size() && xs[right] <= q.x()) ++right;
          if ((xs.size() - right) % 2 == 0) continue;  // outside (polygon::Contains)
          const Vec3 c = f.origin + q.x() * f.e1 + q.y() * f.e2 + lift * pl.normal;
          b.Contact(c, z, f.e1, side == 0 ? ContactKind::kFace : ContactKind::kBackFace,
                    float(q.x()), float(q.y()), -1, 0.f);
        }
      }
    }
  }
  if (o.edges) {
    // Evenly along the perimeter by arc length, at mid-positions.
    const std::size_t n = f.polygon.size();
    const double per = f.perimeter;
    const int count = std::max(1, int(std::lround(per / o.step)));
    const double ds = per / count;
    std::size_t seg = 0;
    double seg_start = 0;
    for (int j = 0; j < count; ++j) {
      const double at = (j + 0.5) * ds;
      double len = (f.polygon[(seg + 1) % n] - f.polygon[seg]).norm();
      while (at > seg_start + len && seg + 1 < n) {
        seg_start += len;
        ++seg;
        len = (f.polygon[(seg + 1) % n] - f.polygon[seg]).norm();
      }
      if (len < 1e-12) continue;
      const Vec2 a = f.polygon[seg], e2 = (f.polygon[(seg + 1) % n] - a) / len;
      const Vec2 q = a + std::clamp(at - seg_start, 0.0, len) * e2;
      const Vec2 m(-e2.y(), e2.x());  // inward for a counter-clockwise polygon
      const Vec3 e3 = e2.x() * f.e1 + e2.y() * f.e2;
      const Vec3 m3 = m.x() * f.e1 + m.y() * f.e2;
      const Vec3 c = f.origin + q.x() * f.e1 + q.y() * f.e2;
      b.Contact(c, m3, e3, ContactKind::kEdge, float(q.x()), float(q.y()), int(seg), 0.f);
    }
  }
}

void SampleCylinder(const geometry::Primitive& p, const Options& o, Sampling* s) {
  const geometry::Cylinder& cy = *p.cylinder();
  const Vec3 b1 = p.box.axes.col(1), b2 = p.box.axes.col(2);
  const int na = std::max(1, int(std::lround(cy.length / o.step)));
  const int nc = std::max(4, int(std::lround(2 * std::numbers::pi * cy.radius / o.step)));
  Builder b{s};
  for (int i = 0; i < na; ++i) {
    const double ax = -0.5 * cy.length + (i + 0.5) * cy.length / na;
    for (int j = 0; j < nc; ++j) {
      const double psi = 2 * std::numbers::pi * j / nc;
      const Vec3 r = std::cos(psi) * b1 + std::sin(psi) * b2;
      b.Contact(cy.point + ax * cy.axis + cy.radius * r, -r, cy.axis, ContactKind::kSurface, 0.f,
                0.f, -1, float(ax));
    }
  }
}

void SampleSphere(const geometry::Primitive& p, const Options& o, Sampling* s) {
  const geometry::Sphere& sp = *p.sphere();
  const int n = std::max(8, int(std::lround(4 * std::numbers::pi * sp.radius * sp.radius /
                                            (o.step * o.step))));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  Builder b{s};
  for (int i = 0; i < n; ++i) {
    const double zc = 1.0 - 2.0 * (i + 0.5) / n;
    const double rr = std::sqrt(std::max(0.0, 1 - zc * zc));
    const double th = golden * i;
    const Vec3 r(rr * std::cos(th), rr * std::sin(th), zc);
    b.Contact(sp.center + sp.radius * r, -r, AnyPerpendicular(r), ContactKind::kSurface, 0.f, 0.f,
              -1, 0.f);
  }
}

double EstimatePoses(const geometry::Primitive& p, const Options& o) {
  const double s2 = o.step * o.step;
  double contacts = 0;
  if (const auto* pl = p.plane()) {
    contacts = (o.faces ? (pl->two_sided || o.two_sided ? 2 : 1) * (p.box.extents[0] / o.step + 2) *
                              (p.box.extents[1] / o.step + 2)
                        : 0) +
               (o.edges ? p.frame.perimeter / o.step + 1 : 0);
  } else if (const auto* c = p.cylinder()) {
    contacts = (c->length / o.step + 1) * (2 * std::numbers::pi * c->radius / o.step + 4);
  } else {
    const auto* sp = p.sphere();
    contacts = 4 * std::numbers::pi * sp->radius * sp->radius / s2 + 8;
  }
  return contacts * o.rotations;
}

}  // namespace

Result<Sampling> Sample(const geometry::Primitive& p, const Options& o) {
  if (auto st = o.Validate(); !st) return st.error();
  const double est = EstimatePoses(p, o);
  if (est > kMaxPosesPerPrimitive)
    return Fail("primitive ", p.id, ": sampling would need about ", est,
                " poses (limit ", kMaxPosesPerPrimitive, "); use a larger step");
  Sampling s;
  s.primitive_id = p.id;
  s.rotations = o.rotations;
  Reserve(std::size_t(est / o.rotations) + 1, &s);
  switch (p.type()) {
    case geometry::PrimitiveType::kPlane: SamplePlane(p, o, &s); break;
    case geometry::PrimitiveType::kCylinder: SampleCylinder(p, o, &s); break;
    case geometry::PrimitiveType::kSphere: SampleSphere(p, o, &s); break;
  }
  // Contact frames [x0 y0 z] with y0 = z × x0; pose k turns it by θ_k about z
  // (x = cos θ·x0 + sin θ·y0, y = z × x): see Quaternion().
  const std::size_t C = s.contacts(), R = std::size_t(o.rotations);
  s.frame.reserve(C);
  for (std::size_t c = 0; c < C; ++c) {
    // A run of contacts with the same axes (a plane's faces, an edge) shares one frame.
    if (c > 0 && s.zx[c] == s.zx[c - 1] && s.zy[c] == s.zy[c - 1] && s.zz[c] == s.zz[c - 1] &&
        s.rx[c] == s.rx[c - 1] && s.ry[c] == s.ry[c - 1] && s.rz[c] == s.rz[c - 1]) {
      s.frame.push_back(s.frame.back());
      continue;
    }
    const Vec3 z(s.zx[c], s.zy[c], s.zz[c]);
    const Vec3 x0 = Vec3(s.rx[c], s.ry[c], s.rz[c]).normalized();
    geometry::Mat3 M;
    M.col(0) = x0;
    M.col(1) = z.cross(x0);
    M.col(2) = z;
    const Eigen::Quaterniond q0 = Eigen::Quaterniond(M).normalized();
    s.frame.push_back(std::uint32_t(s.fw.size()));
    s.fw.push_back(q0.w()); s.fx.push_back(q0.x()); s.fy.push_back(q0.y()); s.fz.push_back(q0.z());
  }
  s.half_cos.resize(R); s.half_sin.resize(R);
  for (std::size_t k = 0; k < R; ++k) {
    const double half = std::numbers::pi * double(k) / double(R);
    s.half_cos[k] = std::cos(half);
    s.half_sin[k] = std::sin(half);
  }
  return s;
}

}  // namespace afford::sampling
