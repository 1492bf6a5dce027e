// afford/geometry/primitive.h — geometric primitives (plane, cylinder,
// sphere) with their derived descriptors (SPEC §5, thesis §3.1 and §5.1).
//
// Units are metres and radians; all coordinates are in the world frame W
// (z up unless the scene says otherwise). A primitive is built with
// MakePrimitive(), which validates the shape (finite numbers, unit directions,
// positive sizes, non-degenerate polygon) and computes the descriptors that
// the affordance layer uses: object-aligned box, circularity and orientation.
// The perception stage fills in the optional fit information.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "afford/core/result.h"

namespace afford::geometry {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// A plane patch: the part of the plane {p : n·p = offset} inside a simple
// boundary polygon, as a slab of the given thickness centred on the plane.
struct Plane {
  Vec3 normal = Vec3::UnitZ();  // unit; points to the visible (free) side
  double offset = 0;            // n·p = offset for points p on the plane
  std::vector<Vec3> polygon;    // boundary in W, ≥ 3 vertices, simple; any winding
  double thickness = 0.01;      // slab thickness (m), > 0
  bool two_sided = false;       // also sample face poses from the back side
};

// A finite cylinder (surface): axis through `point` along `axis`, covering
// [−length/2, +length/2] around `point` along the axis.
struct Cylinder {
  Vec3 point = Vec3::Zero();   // midpoint of the covered axis segment
  Vec3 axis = Vec3::UnitZ();   // unit
  double radius = 0.05;        // > 0
  double length = 1.0;         // > 0
};

struct Sphere {
  Vec3 center = Vec3::Zero();
  double radius = 0.05;  // > 0
};

enum class PrimitiveType { kPlane, kCylinder, kSphere };
std::string_view ToString(PrimitiveType t);
Result<PrimitiveType> PrimitiveTypeFromString(std::string_view s);

using Shape = std::variant<Plane, Cylinder, Sphere>;

// Object-aligned bounding box: centre, orthonormal axes (columns) and full
// edge lengths along each axis. Edge order carries no meaning (SPEC §5).
struct OrientedBox {
  Vec3 center = Vec3::Zero();
  Mat3 axes = Mat3::Identity();
  Vec3 extents = Vec3::Zero();  // full edge lengths (m)
};

// A plane's local 2-D frame: p = origin + x·e1 + y·e2, with e1 × e2 = normal.
struct PlaneFrame {
  Vec3 origin = Vec3::Zero();
  Vec3 e1 = Vec3::UnitX();
  Vec3 e2 = Vec3::UnitY();
  std::vector<Vec2> polygon;  // boundary in (e1, e2) coordinates, counter-clockwise
  double area = 0;            // m²
  double perimeter = 0;       // m
};

// What the perception stage knows about how the primitive was fitted.
struct FitInfo {
  std::size_t inlier_count = 0;
  double residual_rms = 0;   // RMS point-to-surface distance of the inliers (m)
  int segment_id = -1;       // segment it came from (-1: none / given by hand)
};

struct Primitive {
  int id = 0;
  Shape shape;

  // Derived by MakePrimitive (do not edit by hand; call MakePrimitive again).
  OrientedBox box;
  double circularity = 0;  // circular(p) ∈ [0, 1]
  double up_angle = 0;     // up(p) ∈ [0, π/2], see properties.h; NaN for spheres (no orientation)
  PlaneFrame frame;        // planes only

  // Optional: filled by perception.
  FitInfo fit;
  // open_extent[k]: box.extents[k] is only a lower bound — the primitive runs
  // out of the observed region (image border, no data, or an occluder in
  // front) at an end of box axis k. The property functions width/height/depth
  // then decide with belief::DecideLowerBound. Perception sets it for
  // organized clouds; primitives JSON keeps it as "open_axes".
  std::array<bool, 3> open_extent{};
  std::vector<int> inliers;  // indices into the cloud the primitive was fitted to

  PrimitiveType type() const { return static_cast<PrimitiveType>(shape.index()); }
  const Plane* plane() const { return std::get_if<Plane>(&shape); }
  const Cylinder* cylinder() const { return std::get_if<Cylinder>(&shape); }
  const Sphere* sphere() const { return std::get_if<Sphere>(&shape); }
};

// Validates `shape` and computes the derived descriptors. `up` is the world
// up vector (unit). Directions are normalised. For planes the polygon decides
// where the patch is: `offset` is recomputed from the polygon's centroid and
// the vertices are projected onto the plane (a vertex farther than
// 2 cm + thickness from it is an error). Errors name the field, e.g.
// "radius: expected a positive finite number, got 0".
Result<Primitive> MakePrimitive(int id, Shape shape, const Vec3& up = Vec3::UnitZ());

}  // namespace afford::geometry
