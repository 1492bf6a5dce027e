#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <numbers>

#include "afford/geometry/primitive.h"
#include "afford/geometry/properties.h"
#include "afford/geometry/polygon.h"

namespace afford::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

Plane Rect(Vec3 c, Vec3 u, Vec3 v, double hu, double hv, double thickness = 0.02) {
  Plane p;
  p.normal = u.cross(v).normalized();
  p.polygon = {c - hu * u - hv * v, c + hu * u - hv * v, c + hu * u + hv * v, c - hu * u + hv * v};
  p.thickness = thickness;
  return p;
}

Eigen::Isometry3d PoseXYZ(Vec3 t, Vec3 x, Vec3 y, Vec3 z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = z;
  X.translation() = t;
  return X;
}

TEST(Primitive, TableTopDescriptors) {
  auto p = MakePrimitive(1, Rect({0, 0, 0.75}, Vec3::UnitX(), Vec3::UnitY(), 0.6, 0.4, 0.03));
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_NEAR(Width(*p), 1.2, 1e-9);
  EXPECT_NEAR(Height(*p), 0.8, 1e-9);
  EXPECT_NEAR(Depth(*p), 0.03, 1e-12);
  EXPECT_NEAR(p->frame.area, 0.96, 1e-9);
  EXPECT_NEAR(p->up_angle, 0.0, 1e-9);  // Horizontal
  EXPECT_NEAR(Circularity(*p), 4 * kPi * 0.96 / (4.0 * 4.0), 1e-9);
}

TEST(Primitive, MinimumAreaRectangleOfRotatedPlate) {
  // A 1.0 × 0.2 plate rotated by 30° in the floor plane.
  const double a = kPi / 6;
  auto p = MakePrimitive(1, Rect({1, 2, 0}, {std::cos(a), std::sin(a), 0}, {-std::sin(a), std::cos(a), 0}, 0.5, 0.1));
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(Width(*p), 1.0, 1e-9);
  EXPECT_NEAR(Height(*p), 0.2, 1e-9);
  EXPECT_NEAR(std::abs(p->frame.e1.dot(Vec3(std::cos(a), std::sin(a), 0))), 1.0, 1e-9);
}

TEST(Primitive, OrientationMeaningIsCorrected) {
  // SPEC §5: a wall (normal ⟂ up) is Vertical: up(p) ≈ π/2; a floor is Horizontal: ≈ 0.
  auto wall = MakePrimitive(1, Rect({3, 0, 1}, Vec3::UnitY(), Vec3::UnitZ(), 1, 1));
  auto floor = MakePrimitive(2, Rect({0, 0, 0}, Vec3::UnitX(), -Vec3::UnitY(), 1, 1));  // normal −z
  ASSERT_TRUE(wall.ok() && floor.ok());
  EXPECT_NEAR(wall->up_angle, kPi / 2, 1e-9);
  EXPECT_NEAR(floor->up_angle, 0.0, 1e-9);  // upside-down normal: still horizontal
  Cylinder vpipe{{0, 0, 1}, {0, 0, 1}, 0.03, 1.0};
  Cylinder hpipe{{0, 0, 1}, {1, 0, 0}, 0.03, 1.0};
  EXPECT_NEAR(MakePrimitive(3, vpipe)->up_angle, kPi / 2, 1e-9);  // vertical pipe is Vertical
  EXPECT_NEAR(MakePrimitive(4, hpipe)->up_angle, 0.0, 1e-9);
  EXPECT_NEAR(UpAngle(*wall), kPi / 2, 1e-9);
  // A sphere has no orientation (DECISIONS 17): up(p) is undefined.
  EXPECT_TRUE(std::isnan(MakePrimitive(5, Sphere{{0, 0, 1}, 0.5})->up_angle));
  EXPECT_TRUE(std::isnan(UpAngle(*MakePrimitive(6, Sphere{{0, 0, 1}, 0.5}))));
}

// FORMULAS.md: the 32-gon valve wheel (bench scenes, demo scene) has the
// isoperimetric quotient of a regular 32-gon, π/(32·tan(π/32)) = 0.99679.
TEST(Primitive, CircularityOfTheValve32Gon) {
  Plane valve;
  valve.normal = -Vec3::UnitX();
  for (int i = 0; i < 32; ++i)
    valve.polygon.push_back({2.9, 0.13 * std::cos(2 * kPi * i / 32), 1.2 + 0.13 * std::sin(2 * kPi * i / 32)});
  valve.thickness = 0.025;
  auto v = MakePrimitive(1, valve);
  ASSERT_TRUE(v.ok()) << v.message();
  const double expected = kPi / (32 * std::tan(kPi / 32));
  EXPECT_NEAR(expected, 0.99679, 5e-6);
  EXPECT_NEAR(v->circularity, expected, 1e-9);
}

TEST(Primitive, CircularityOfDiscSquareAndCylinders) {
  Plane disc;
  disc.normal = Vec3::UnitX();
  for (int i = 0; i < 64; ++i)
    disc.polygon.push_back({0, 0.13 * std::cos(2 * kPi * i / 64), 0.13 * std::sin(2 * kPi * i / 64)});
  auto d = MakePrimitive(1, disc);
  ASSERT_TRUE(d.ok());
  EXPECT_GT(d->circularity, 0.99);
  auto sq = MakePrimitive(2, Rect({0, 0, 0}, Vec3::UnitX(), Vec3::UnitY(), 0.5, 0.5));
  EXPECT_NEAR(sq->circularity, kPi / 4, 1e-9);
  EXPECT_NEAR(MakePrimitive(3, Cylinder{{0, 0, 0}, {0, 0, 1}, 0.03, 1.0})->circularity, 0.06, 1e-9);
  EXPECT_NEAR(MakePrimitive(4, Cylinder{{0, 0, 0}, {0, 0, 1}, 0.05, 0.04})->circularity, 1.0, 1e-9);
  EXPECT_NEAR(MakePrimitive(5, Sphere{{0, 0, 0}, 0.1})->circularity, 1.0, 1e-12);
}

TEST(Primitive, RejectsDegenerateInput) {
  Plane line;
  line.normal = Vec3::UnitZ();
  line.polygon = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  auto r = MakePrimitive(1, line);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("zero area"), std::string::npos) << r.message();

  Plane nan = Rect({0, 0, 0}, Vec3::UnitX(), Vec3::UnitY(), 1, 1);
  nan.polygon[2].x() = std::nan("");
  r = MakePrimitive(1, nan);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("polygon[2]"), std::string::npos) << r.message();

  r = MakePrimitive(1, Cylinder{{0, 0, 0}, {0, 0, 1}, 0.0, 1.0});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("radius"), std::string::npos);
  r = MakePrimitive(1, Cylinder{{0, 0, 0}, {0, 0, 0}, 0.1, 1.0});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("axis"), std::string::npos);
  r = MakePrimitive(1, Sphere{{0, std::numeric_limits<double>::infinity(), 0}, 0.1});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("center"), std::string::npos);
  r = MakePrimitive(1, Sphere{{0, 0, 0}, -1});
  ASSERT_FALSE(r.ok());

  Plane bowtie;
  bowtie.normal = Vec3::UnitZ();
  bowtie.polygon = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  r = MakePrimitive(1, bowtie);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("cross"), std::string::npos) << r.message();

  Plane thick = Rect({0, 0, 0}, Vec3::UnitX(), Vec3::UnitY(), 1, 1, 0.0);
  EXPECT_FALSE(MakePrimitive(1, thick).ok());
  Plane offplane = Rect({0, 0, 0}, Vec3::UnitX(), Vec3::UnitY(), 1, 1);
  offplane.polygon[1].z() = 0.5;
  EXPECT_FALSE(MakePrimitive(1, offplane).ok());
}

// SPEC §5 consequence 1: the middle of a large table top approached from
// above has large symmetric extents (platform grasp).
TEST(GraspExtents, TableTopMiddleFromAbove) {
  auto p = MakePrimitive(1, Rect({0, 0, 0.75}, Vec3::UnitX(), Vec3::UnitY(), 0.6, 0.4, 0.03));
  ASSERT_TRUE(p.ok());
  const auto X = PoseXYZ({0, 0, 0.765}, Vec3::UnitX(), -Vec3::UnitY(), -Vec3::UnitZ());
  const GraspExtents e = ExtentsAt(*p, X, 0.095);
  EXPECT_NEAR(e.vxs, 1.2, 1e-6);
  EXPECT_NEAR(e.vxa, 1.2, 1e-6);
  EXPECT_NEAR(e.vys, 0.8, 1e-6);
  EXPECT_NEAR(e.vya, 0.8, 1e-6);
  // Off-centre: absolute stays the chord, symmetric shrinks to twice the nearer edge.
  const auto X2 = PoseXYZ({0.5, 0, 0.765}, Vec3::UnitX(), -Vec3::UnitY(), -Vec3::UnitZ());
  const GraspExtents e2 = ExtentsAt(*p, X2, 0.095);
  EXPECT_NEAR(e2.vxa, 1.2, 1e-6);
  EXPECT_NEAR(e2.vxs, 0.2, 1e-6);
}

// SPEC §5 consequence 2: at a plate's edge, approached in the plate's plane,
// v_y^a equals the plate's thickness (prismatic grasp).
TEST(GraspExtents, PlateEdgeInPlaneGivesThickness) {
  auto p = MakePrimitive(1, Rect({0, 0, 1}, Vec3::UnitX(), Vec3::UnitY(), 0.5, 0.3, 0.025));
  ASSERT_TRUE(p.ok());
  // Contact on the edge y = −0.3, grasp direction +y (into the plate), palm
  // length (y axis) along the normal, x along the edge.
  const auto X = PoseXYZ({0, -0.3, 1}, Vec3::UnitX(), -Vec3::UnitZ(), Vec3::UnitY());
  const GraspExtents e = ExtentsAt(*p, X, 0.095);
  EXPECT_NEAR(e.vya, 0.025, 1e-6);
  EXPECT_NEAR(e.vys, 0.025, 1e-6);
  EXPECT_NEAR(e.vxa, 1.0, 1e-6);  // along the edge
  EXPECT_NEAR(e.vxs, 1.0, 1e-6);
}

// SPEC §5 consequence 3: a cylinder of radius r approached radially has v_y^a ≈ 2r.
TEST(GraspExtents, CylinderRadialGivesDiameter) {
  auto p = MakePrimitive(1, Cylinder{{0, 0, 1}, {1, 0, 0}, 0.02, 2.0});
  ASSERT_TRUE(p.ok());
  // Contact on top of the rail, z down towards the axis, x along the axis.
  const auto X = PoseXYZ({0.3, 0, 1.02}, Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitZ());
  const GraspExtents e = ExtentsAt(*p, X, 0.095);
  EXPECT_NEAR(e.vya, 0.04, 1e-6);
  EXPECT_NEAR(e.vxa, 2.0, 1e-6);
  EXPECT_NEAR(e.vxs, 2 * 0.7, 1e-6);  // nearer end at 0.7 m
  // A cylinder wider than the forehand: the chord at depth β_F.
  auto big = MakePrimitive(2, Cylinder{{0, 0, 0}, {1, 0, 0}, 0.2, 1.0});
  const auto Xb = PoseXYZ({0, 0, 0.2}, Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitZ());
  const double bf = 0.095;
  EXPECT_NEAR(ExtentsAt(*big, Xb, bf).vya, 2 * std::sqrt(0.2 * 0.2 - (0.2 - bf) * (0.2 - bf)), 1e-6);
}

TEST(GraspExtents, SphereIsRoundInEveryDirection) {
  auto p = MakePrimitive(1, Sphere{{0, 0, 0}, 0.04});
  const auto X = PoseXYZ({0, 0, 0.04}, Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitZ());
  const GraspExtents e = ExtentsAt(*p, X, 0.095);
  EXPECT_NEAR(e.vxa, 0.08, 1e-6);
  EXPECT_NEAR(e.vya, 0.08, 1e-6);
  EXPECT_NEAR(e.vxs, 0.08, 1e-6);
}

TEST(PairFunctions, DistanceAngleAndArrangement) {
  const auto a = PoseXYZ({0, 0, 0}, Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ());
  const auto b = PoseXYZ({0, 0, 0.3}, -Vec3::UnitX(), -Vec3::UnitY(), Vec3::UnitZ());
  const auto c = PoseXYZ({0.4, 0, 0}, Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ());
  EXPECT_NEAR(PairDistance(a, b), 0.3, 1e-12);
  EXPECT_NEAR(PairAngle(a, b), kPi, 1e-9);   // opposed
  EXPECT_NEAR(PairAngle(a, c), 0.0, 1e-9);   // aligned
  EXPECT_NEAR(PairUpAngle(a, b), 0.0, 1e-9);     // one above the other: vertical
  EXPECT_NEAR(PairUpAngle(a, c), kPi / 2, 1e-9); // side by side: horizontal
}

TEST(Polygon, ChordAndContainment) {
  using polygon::Vec2;
  // An L shape (concave).
  std::vector<Vec2> L = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  EXPECT_TRUE(polygon::Contains(L, {0.5, 1.5}));
  EXPECT_FALSE(polygon::Contains(L, {1.5, 1.5}));
  double p, m;
  polygon::Chord(L, {0.5, 0.5}, {1, 0}, &p, &m);
  EXPECT_NEAR(p, 1.5, 1e-12);
  EXPECT_NEAR(m, 0.5, 1e-12);
  polygon::Chord(L, {0.5, 1.5}, {1, 0}, &p, &m);
  EXPECT_NEAR(p, 0.5, 1e-12);
  EXPECT_NEAR(polygon::SignedArea(L), 3.0, 1e-12);
  EXPECT_TRUE(polygon::IsSimple(L));
}

// The bucketed chords give ChordSoA's bits for every query: random star
// polygons (3–300 vertices, far from the origin, some with repeated and
// collinear vertices), the sampling's directions and random ones, points
// inside and outside, and lines through vertices (the slack's case).
TEST(Polygon, ChordIndexGivesTheSameBitsAsChordSoA) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  int hits = 0, queries = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 3 + int(rng() % 298);
    const float cx = 20 * unit(rng) - 10, cy = 20 * unit(rng) - 10, r0 = 0.05f + 5 * unit(rng);
    std::vector<float> x(std::size_t(n) + 1), y(std::size_t(n) + 1);
    for (int i = 0; i < n; ++i) {
      const float a = 2 * float(std::numbers::pi) * float(i) / float(n);
      const float r = trial % 5 == 0 ? r0 : r0 * (0.2f + unit(rng));  // every 5th convex
      x[std::size_t(i)] = cx + r * std::cos(a);
      y[std::size_t(i)] = cy + r * std::sin(a);
      if (trial % 7 == 0 && i > 0 && i % 3 == 0) { x[std::size_t(i)] = x[std::size_t(i) - 1]; y[std::size_t(i)] = y[std::size_t(i) - 1]; }
    }
    x[std::size_t(n)] = x[0];
    y[std::size_t(n)] = y[0];
    for (int d = 0; d < 12; ++d) {
      const float th = d < 8 ? float(std::numbers::pi) * float(d) / 8 : 2 * float(std::numbers::pi) * unit(rng);
      const float dx = std::cos(th), dy = (trial % 2 ? -1.f : 1.f) * std::sin(th);
      const polygon::ChordIndex index(x.data(), y.data(), n, dx, dy);
      for (int k = 0; k < 60; ++k) {
        float qx = cx + 2.4f * r0 * (unit(rng) - 0.5f), qy = cy + 2.4f * r0 * (unit(rng) - 0.5f);
        if (k % 4 == 0) {  // on the line through a vertex along d
          const int v = int(rng() % std::uint32_t(n));
          const float t = r0 * (unit(rng) - 0.5f);
          qx = x[std::size_t(v)] + t * dx;
          qy = y[std::size_t(v)] + t * dy;
        }
        float p0, m0, p1, m1;
        polygon::ChordSoA(x.data(), y.data(), n, qx, qy, dx, dy, &p0, &m0);
        index.Chord(qx, qy, &p1, &m1);
        ASSERT_EQ(std::bit_cast<std::uint32_t>(p0), std::bit_cast<std::uint32_t>(p1))
            << "trial " << trial << " direction " << d << " query " << k;
        ASSERT_EQ(std::bit_cast<std::uint32_t>(m0), std::bit_cast<std::uint32_t>(m1));
        hits += std::isfinite(p0) && std::isfinite(m0);
        ++queries;
      }
    }
  }
  EXPECT_GT(hits, queries / 3);  // most lines do meet the polygon
}

// A row's crossings answer Contains for every point of the row, also for
// rows through vertices and points on edges.
TEST(Polygon, RowCrossingsAgreeWithContains) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<double> xs;
  int inside = 0, points = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 3 + int(rng() % 60);
    std::vector<polygon::Vec2> p;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * i / n, r = trial % 4 == 0 ? 1.0 : 0.3 + unit(rng);
      p.push_back({std::round(8 * r * std::cos(a)) / 8, std::round(8 * r * std::sin(a)) / 8});  // on a 1/8 grid
    }
    for (int row = -12; row <= 12; ++row) {
      const double y = row / 8.0 + (row % 3 == 0 ? 0.0 : 0.01 * unit(rng));  // every 3rd row through grid vertices
      polygon::RowCrossings(p, y, &xs);
      std::size_t right = 0;
      for (int col = -100; col <= 100; ++col) {
        const double x = col / 64.0;
        while (right < xs.size() && xs[right] <= x) ++right;
        const bool in = (xs.size() - right) % 2 == 1;
        ASSERT_EQ(in, polygon::Contains(p, {x, y})) << "trial " << trial << " at " << x << ", " << y;
        inside += in;
        ++points;
      }
    }
  }
  EXPECT_GT(inside, points / 10);
}

TEST(Properties, SolidDistanceIsZeroInsideAndEuclideanOutside) {
  auto bar = MakePrimitive(1, Cylinder{{0, 0, 1}, {1, 0, 0}, 0.02, 1.0});
  auto ball = MakePrimitive(2, Sphere{{0, 0, 0}, 0.1});
  auto slab = MakePrimitive(3, Plane{Vec3::UnitZ(), 0.5, {{0, 0, 0.5}, {1, 0, 0.5}, {1, 1, 0.5}}, 0.02});
  ASSERT_TRUE(bar.ok() && ball.ok() && slab.ok());
  EXPECT_EQ(SolidDistance(*bar, {0.3, 0.0, 1.01}), 0.0);           // inside the bar
  EXPECT_NEAR(SolidDistance(*bar, {0.3, 0.0, 1.05}), 0.03, 1e-12);  // above it
  EXPECT_NEAR(SolidDistance(*bar, {0.8, 0.0, 1.0}), 0.3, 1e-12);    // beyond its end cap
  EXPECT_NEAR(SolidDistance(*bar, {0.8, 0.0, 1.06}), std::hypot(0.3, 0.04), 1e-12);
  EXPECT_EQ(SolidDistance(*ball, {0.05, 0, 0}), 0.0);
  EXPECT_NEAR(SolidDistance(*ball, {0, 0.3, 0}), 0.2, 1e-12);
  EXPECT_EQ(SolidDistance(*slab, {5, 5, 0.505}), 0.0);  // unbounded in the plane
  EXPECT_NEAR(SolidDistance(*slab, {0.5, 0.5, 0.45}), 0.04, 1e-12);
}

}  // namespace
}  // namespace afford::geometry
