#include "afford/geometry/primitive.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "afford/geometry/properties.h"
#include "afford/geometry/polygon.h"

namespace afford::geometry {

std::string_view ToString(PrimitiveType t) {
  switch (t) {
    case PrimitiveType::kPlane: return "plane";
    case PrimitiveType::kCylinder: return "cylinder";
    case PrimitiveType::kSphere: return "sphere";
  }
  return "?";
}

Result<PrimitiveType> PrimitiveTypeFromString(std::string_view s) {
  if (s == "plane") return PrimitiveType::kPlane;
  if (s == "cylinder") return PrimitiveType::kCylinder;
  if (s == "sphere") return PrimitiveType::kSphere;
  return Fail("unknown primitive type '", std::string(s), "' (expected plane, cylinder or sphere)");
}

namespace {

constexpr double kMaxExtent = 1e4;  // m; anything larger is a unit or parse mistake

bool Finite(const Vec3& v) { return v.allFinite(); }

Status CheckPositive(const char* field, double v) {
  if (!std::isfinite(v) || v <= 0)
    return Fail(field, ": expected a positive finite number, got ", v);
  if (v > kMaxExtent) return Fail(field, ": ", v, " m is larger than the supported ", kMaxExtent, " m");
  return {};
}

Status CheckPoint(const char* field, const Vec3& v) {
  if (!Finite(v)) return Fail(field, ": expected finite coordinates");
  if (v.cwiseAbs().maxCoeff() > kMaxExtent)
    return Fail(field, ": coordinates beyond ", kMaxExtent, " m");
  return {};
}

Result<Vec3> UnitDirection(const char* field, const Vec3& v) {
  if (!Finite(v)) return Fail(field, ": expected finite coordinates");
  const double n = v.norm();
  if (!(n > 1e-9)) return Fail(field, ": expected a non-zero direction");
  return Vec3(v / n);
}

// A unit vector perpendicular to a.
Vec3 AnyPerpendicular(const Vec3& a) {
  const Vec3 ref = std::abs(a.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  return a.cross(ref).normalized();
}

Status FinishPlane(Primitive& p, Plane& pl, const Vec3& up) {
  auto n = UnitDirection("normal", pl.normal);
  if (!n) return n.error();
  pl.normal = *n;
  if (auto s = CheckPositive("thickness", pl.thickness); !s) return s;
  if (pl.polygon.size() < 3)
    return Fail("polygon: expected at least 3 vertices, got ", pl.polygon.size());
  Vec3 centroid = Vec3::Zero();
  for (std::size_t i = 0; i < pl.polygon.size(); ++i) {
    if (!Finite(pl.polygon[i]))
      return Fail("polygon[", i, "]: expected finite coordinates");
    if (pl.polygon[i].cwiseAbs().maxCoeff() > kMaxExtent)
      return Fail("polygon[", i, "]: coordinates beyond ", kMaxExtent, " m");
    centroid += pl.polygon[i];
  }
  centroid /= static_cast<double>(pl.polygon.size());
  // The polygon defines where the patch is: the offset follows its centroid.
  pl.offset = pl.normal.dot(centroid);
  const double tol = 0.02 + pl.thickness;
  for (std::size_t i = 0; i < pl.polygon.size(); ++i) {
    const double dev = pl.normal.dot(pl.polygon[i]) - pl.offset;
    if (std::abs(dev) > tol)
      return Fail("polygon[", i, "]: vertex lies ", dev, " m off the plane (tolerance ", tol, " m)");
    pl.polygon[i] -= dev * pl.normal;
  }
  // Provisional frame, then the minimum-area rectangle fixes e1 and the origin.
  const Vec3 a = AnyPerpendicular(pl.normal);
  const Vec3 b = pl.normal.cross(a);
  std::vector<Vec2> poly2(pl.polygon.size());
  for (std::size_t i = 0; i < poly2.size(); ++i) {
    const Vec3 r = pl.polygon[i] - centroid;
    poly2[i] = {r.dot(a), r.dot(b)};
  }
  polygon::RemoveDuplicates(&poly2, 1e-9);
  if (poly2.size() < 3) return Fail("polygon: fewer than 3 distinct vertices");
  const double signed_area = polygon::SignedArea(poly2);
  if (!(std::abs(signed_area) > 1e-8))
    return Fail("polygon: zero area (degenerate or collinear vertices)");
  if (poly2.size() <= 4000 && !polygon::IsSimple(poly2))
    return Fail("polygon: edges cross each other (expected a simple polygon)");
  const polygon::Rectangle rect = polygon::MinAreaRectangle(poly2);
  // Frame: e1 along the rectangle's long side, origin at its centre.
  Vec2 dir = rect.axis;  // unit, long side
  PlaneFrame& f = p.frame;
  f.e1 = (dir.x() * a + dir.y() * b).normalized();
  f.e2 = pl.normal.cross(f.e1);
  f.origin = centroid + rect.center.x() * a + rect.center.y() * b;
  f.polygon.resize(poly2.size());
  for (std::size_t i = 0; i < poly2.size(); ++i) {
    const Vec3 w = centroid + poly2[i].x() * a + poly2[i].y() * b - f.origin;
    f.polygon[i] = {w.dot(f.e1), w.dot(f.e2)};
  }
  if (polygon::SignedArea(f.polygon) < 0) std::reverse(f.polygon.begin(), f.polygon.end());
  f.area = std::abs(signed_area);
  f.perimeter = polygon::Perimeter(f.polygon);
  p.box.center = f.origin;
  p.box.axes.col(0) = f.e1;
  p.box.axes.col(1) = f.e2;
  p.box.axes.col(2) = pl.normal;
  p.box.extents = {rect.length, rect.width, pl.thickness};
  p.circularity = std::clamp(4.0 * std::numbers::pi * f.area / (f.perimeter * f.perimeter), 0.0, 1.0);
  p.up_angle = std::acos(std::min(1.0, std::abs(pl.normal.dot(up))));
  return {};
}

Status FinishCylinder(Primitive& p, Cylinder& c, const Vec3& up) {
  if (auto s = CheckPoint("point", c.point); !s) return s;
  auto a = UnitDirection("axis", c.axis);
  if (!a) return a.error();
  c.axis = *a;
  if (auto s = CheckPositive("radius", c.radius); !s) return s;
  if (auto s = CheckPositive("length", c.length); !s) return s;
  p.box.center = c.point;
  p.box.axes.col(0) = c.axis;
  p.box.axes.col(1) = AnyPerpendicular(c.axis);
  p.box.axes.col(2) = c.axis.cross(p.box.axes.col(1));
  p.box.extents = {c.length, 2 * c.radius, 2 * c.radius};
  p.circularity = std::min(1.0, 2 * c.radius / c.length);
  p.up_angle = std::numbers::pi / 2 - std::acos(std::min(1.0, std::abs(c.axis.dot(up))));
  return {};
}

Status FinishSphere(Primitive& p, Sphere& s, const Vec3&) {
  if (auto st = CheckPoint("center", s.center); !st) return st;
  if (auto st = CheckPositive("radius", s.radius); !st) return st;
  p.box.center = s.center;
  p.box.axes.setIdentity();
  p.box.extents = Vec3::Constant(2 * s.radius);
  p.circularity = 1.0;
  // A sphere has no orientation: neither Vertical nor Horizontal is evidenced
  // (the engine decides a NaN property as vacuous; DECISIONS 17).
  p.up_angle = std::numeric_limits<double>::quiet_NaN();
  return {};
}

}  // namespace

Result<Primitive> MakePrimitive(int id, Shape shape, const Vec3& up_in) {
  auto up = UnitDirection("up", up_in);
  if (!up) return up.error();
  Primitive p;
  p.id = id;
  p.shape = std::move(shape);
  Status st = std::visit(
      [&](auto& s) -> Status {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Plane>) return FinishPlane(p, s, *up);
        else if constexpr (std::is_same_v<T, Cylinder>) return FinishCylinder(p, s, *up);
        else return FinishSphere(p, s, *up);
      },
      p.shape);
  if (!st) return st.error();
  return p;
}

}  // namespace afford::geometry
