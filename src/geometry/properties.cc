#include "afford/geometry/properties.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "afford/geometry/grasp_volume.h"
#include "afford/geometry/polygon.h"

namespace afford::geometry {

double Width(const Primitive& p) { return p.box.extents[0]; }
double Height(const Primitive& p) { return p.box.extents[1]; }
double Depth(const Primitive& p) { return p.box.extents[2]; }

double UpAngle(const Primitive& p, const Vec3& up) {
  const Vec3 u = up.normalized();
  if (const Plane* pl = p.plane()) return std::acos(std::min(1.0, std::abs(pl->normal.dot(u))));
  if (const Cylinder* c = p.cylinder())
    return std::numbers::pi / 2 - std::acos(std::min(1.0, std::abs(c->axis.dot(u))));
  return std::numeric_limits<double>::quiet_NaN();  // a sphere has no orientation
}

double Area(const Primitive& p) {
  if (p.plane()) return p.frame.area;
  if (const Cylinder* c = p.cylinder()) return 2 * std::numbers::pi * c->radius * c->length;
  return 4 * std::numbers::pi * p.sphere()->radius * p.sphere()->radius;
}

double Circularity(const Primitive& p) { return p.circularity; }

namespace internal {
int DepthSlices(const Primitive& p, double beta_F, double w[kMaxSlices]) {
  int n = 0;
  double contact = std::min(kContactSlice, beta_F);
  if (const Plane* pl = p.plane()) contact = std::min(contact, 0.5 * pl->thickness);
  w[n++] = contact;
  for (double f : kDepthFractions) w[n++] = f * beta_F;
  double r = 0;
  if (const Cylinder* c = p.cylinder()) r = c->radius;
  if (const Sphere* s = p.sphere()) r = s->radius;
  if (r > 0 && r <= beta_F) w[n++] = r;
  return n;
}
}  // namespace internal

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Intersects [lo, hi] with the s-interval where q + s·a stays within the
// slab |n·(q + s a) − offset| ≤ h.
void ClipSlab(const Vec3& n, double offset, double h, const Vec3& q, const Vec3& a, double* lo,
              double* hi) {
  const double e = n.dot(q) - offset;
  const double na = n.dot(a);
  if (std::abs(na) < 1e-12) return;
  double s1 = (-h - e) / na, s2 = (h - e) / na;
  if (s1 > s2) std::swap(s1, s2);
  *lo = std::max(*lo, s1);
  *hi = std::min(*hi, s2);
}

// The interval of s (containing 0) along a from q inside primitive p, or
// false if q is outside.
bool SliceInterval(const Primitive& p, const Vec3& q, const Vec3& a, double* lo, double* hi) {
  *lo = -kInf;
  *hi = kInf;
  if (const Plane* pl = p.plane()) {
    const double h = 0.5 * pl->thickness;
    if (std::abs(pl->normal.dot(q) - pl->offset) > h + 1e-9) return false;
    const Vec3 r = q - p.frame.origin;
    const Vec2 q2(r.dot(p.frame.e1), r.dot(p.frame.e2));
    const Vec2 a2(a.dot(p.frame.e1), a.dot(p.frame.e2));
    if (!polygon::Contains(p.frame.polygon, q2)) return false;
    ClipSlab(pl->normal, pl->offset, h, q, a, lo, hi);
    if (a2.norm() > 1e-12) {
      double sp, sm;
      polygon::Chord(p.frame.polygon, q2, a2, &sp, &sm);
      *hi = std::min(*hi, sp);
      *lo = std::max(*lo, -sm);
    }
    return true;
  }
  if (const Cylinder* c = p.cylinder()) {
    const Vec3 v = q - c->point;
    const double va = v.dot(c->axis);
    const Vec3 vp = v - va * c->axis;
    if (vp.squaredNorm() > c->radius * c->radius + 1e-12 || std::abs(va) > 0.5 * c->length + 1e-9)
      return false;
    const double aa = a.dot(c->axis);
    const Vec3 ap = a - aa * c->axis;
    const double A = ap.squaredNorm();
    if (A > 1e-12) {
      const double B = 2 * vp.dot(ap), C = vp.squaredNorm() - c->radius * c->radius;
      const double disc = std::max(0.0, B * B - 4 * A * C);
      *lo = std::max(*lo, (-B - std::sqrt(disc)) / (2 * A));
      *hi = std::min(*hi, (-B + std::sqrt(disc)) / (2 * A));
    }
    if (std::abs(aa) > 1e-12) {
      double s1 = (-0.5 * c->length - va) / aa, s2 = (0.5 * c->length - va) / aa;
      if (s1 > s2) std::swap(s1, s2);
      *lo = std::max(*lo, s1);
      *hi = std::min(*hi, s2);
    }
    return true;
  }
  const Sphere& s = *p.sphere();
  const Vec3 v = q - s.center;
  if (v.squaredNorm() > s.radius * s.radius + 1e-12) return false;
  const double A = a.squaredNorm(), B = 2 * v.dot(a), C = v.squaredNorm() - s.radius * s.radius;
  const double disc = std::max(0.0, B * B - 4 * A * C);
  *lo = (-B - std::sqrt(disc)) / (2 * A);
  *hi = (-B + std::sqrt(disc)) / (2 * A);
  return true;
}

void AxisExtent(const Primitive& p, const Vec3& t, const Vec3& z, const Vec3& a, const double* w,
                int nw, double* vs, double* va) {
  double dp = 0, dm = 0;
  for (int k = 0; k < nw; ++k) {
    double lo, hi;
    if (!SliceInterval(p, t + w[k] * z, a, &lo, &hi)) continue;
    dp = std::max(dp, std::max(0.0, hi));
    dm = std::max(dm, std::max(0.0, -lo));
  }
  *va = dp + dm;
  *vs = 2 * std::min(dp, dm);
}

}  // namespace

GraspExtents ExtentsAt(const Primitive& p, const Eigen::Isometry3d& X_WE, double beta_F) {
  double w[internal::kMaxSlices];
  const int nw = internal::DepthSlices(p, beta_F, w);
  const Mat3 R = X_WE.linear();
  const Vec3 t = X_WE.translation();
  GraspExtents e;
  AxisExtent(p, t, R.col(2), R.col(0), w, nw, &e.vxs, &e.vxa);
  AxisExtent(p, t, R.col(2), R.col(1), w, nw, &e.vys, &e.vya);
  return e;
}

double PairDistance(const Eigen::Isometry3d& x1, const Eigen::Isometry3d& x2) {
  return (x1.translation() - x2.translation()).norm();
}

double PairAngle(const Eigen::Isometry3d& x1, const Eigen::Isometry3d& x2) {
  const double c = x1.linear().col(1).dot(x2.linear().col(1));
  return std::acos(std::clamp(c, -1.0, 1.0));
}

double PairUpAngle(const Eigen::Isometry3d& x1, const Eigen::Isometry3d& x2, const Vec3& up) {
  const Vec3 d = x1.translation() - x2.translation();
  const double n = d.norm();
  if (n < 1e-12) return std::numbers::pi / 2;
  const double a = std::acos(std::clamp(d.dot(up.normalized()) / n, -1.0, 1.0));
  return std::min(a, std::numbers::pi - a);
}

double SolidDistance(const Primitive& p, const Vec3& q) {
  struct Visit {
    const Vec3& q;
    double operator()(const Plane& s) const {
      return std::max(0.0, std::abs(s.normal.dot(q) - s.offset) - s.thickness / 2);
    }
    double operator()(const Cylinder& s) const {
      const Vec3 d = q - s.point;
      const double axial = s.axis.dot(d);
      const double radial = std::max(0.0, (d - axial * s.axis).norm() - s.radius);
      const double beyond = std::max(0.0, std::abs(axial) - s.length / 2);
      return std::hypot(radial, beyond);
    }
    double operator()(const Sphere& s) const { return std::max(0.0, (q - s.center).norm() - s.radius); }
  };
  return std::visit(Visit{q}, p.shape);
}

}  // namespace afford::geometry
