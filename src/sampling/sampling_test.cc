#include "afford/sampling/sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "afford/geometry/properties.h"
#include "afford/sampling/table42.h"

namespace afford::sampling {
namespace {

using geometry::Vec3;
constexpr double kPi = std::numbers::pi;

geometry::Primitive RectPlane(double hu, double hv, double thickness = 0.02, bool two_sided = false) {
  geometry::Plane p;
  p.normal = Vec3::UnitZ();
  p.polygon = {{-hu, -hv, 0}, {hu, -hv, 0}, {hu, hv, 0}, {-hu, hv, 0}};
  p.thickness = thickness;
  p.two_sided = two_sided;
  return *geometry::MakePrimitive(1, p);
}

// A concave L, rotated and offset so that no grid line or ray runs exactly
// through a vertex (those measure-zero touches are ambiguous by nature).
geometry::Primitive LPlane() {
  geometry::Plane p;
  p.normal = Vec3::UnitZ();
  const double a = 0.3, c = std::cos(a), s = std::sin(a);
  for (auto [x, y] : std::vector<std::pair<double, double>>{
           {0, 0}, {0.61, 0}, {0.61, 0.293}, {0.307, 0.293}, {0.307, 0.587}, {0, 0.587}})
    p.polygon.push_back({0.0123 + c * x - s * y, -0.0171 + s * x + c * y, 0});
  p.thickness = 0.03;
  return *geometry::MakePrimitive(2, p);
}

geometry::Primitive Disc(double r, double thickness) {
  geometry::Plane p;
  p.normal = -Vec3::UnitX();
  for (int i = 0; i < 32; ++i)
    p.polygon.push_back({2.9, r * std::cos(2 * kPi * i / 32), 1.2 + r * std::sin(2 * kPi * i / 32)});
  p.thickness = thickness;
  return *geometry::MakePrimitive(3, p);
}

TEST(Sampling, SizesOfAUnitSquare) {
  const auto p = RectPlane(0.5, 0.5);
  auto s = Sample(p, {});
  ASSERT_TRUE(s.ok());
  // Face grid: 40 × 40 cell-centred contacts at 2.5 cm; edges: 4 m / 2.5 cm = 160.
  std::size_t faces = 0, edges = 0;
  for (auto k : s->kind) (k == ContactKind::kEdge ? edges : faces)++;
  EXPECT_EQ(faces, 40u * 40u);
  EXPECT_EQ(edges, 160u);
  EXPECT_EQ(s->size(), (40u * 40u + 160u) * 16u);
  EXPECT_LT(s->MemoryBytes(), 4 * s->size());  // nothing per pose: < 4 bytes a pose, contacts included
  auto s2 = Sample(RectPlane(0.5, 0.5, 0.02, true), {});
  EXPECT_EQ(s2->size(), (2 * 40u * 40u + 160u) * 16u);  // both faces
  // Options::two_sided: every plane from both sides, the same poses as the flag.
  Options both;
  both.two_sided = true;
  auto s3 = Sample(p, both);
  EXPECT_EQ(s3->size(), s2->size());
  EXPECT_EQ(s3->frame, s2->frame);
  EXPECT_EQ(s3->fw, s2->fw);
  EXPECT_EQ(s3->fz, s2->fz);
  EXPECT_EQ(s3->fw.size(), 6u);  // frames: the front faces, the back faces, each of the 4 sides
  std::size_t back = 0;
  for (auto k : s3->kind) back += k == ContactKind::kBackFace;
  EXPECT_EQ(back, 40u * 40u);
  Options coarse;
  coarse.step = 0.1;
  coarse.rotations = 8;
  EXPECT_EQ(Sample(p, coarse)->size(), (10u * 10u + 40u) * 8u);
}

// The stand-ins of thesis Table 4.2 have the table's primitive areas, and a
// scene's count is 25,600 face poses per m² and side plus the edges.
TEST(Table42, StandInsHaveTheThesisAreasAndTheDensityOfTheSampling) {
  const auto scenes = Table42Scenes();
  ASSERT_EQ(scenes.size(), 9u);
  auto rows = MeasureTable42();
  ASSERT_TRUE(rows.ok()) << rows.message();
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const auto& r = (*rows)[i];
    EXPECT_NEAR(r.area, scenes[i].thesis_area, 1e-9 * scenes[i].thesis_area) << r.name;
    // Two-sided adds one grid of face contacts per plane: about 25,600 per m² of plane.
    double plane_area = 0;
    for (const auto& p : scenes[i].primitives) plane_area += p.plane() ? geometry::Area(p) : 0;
    EXPECT_NEAR(double(r.two_sided - r.one_sided), 25600 * plane_area, 0.08 * 25600 * plane_area) << r.name;
    EXPECT_GT(r.one_sided, std::size_t(25600 * 0.9 * r.area)) << r.name;
  }
}

TEST(Sampling, GraspDirectionPointsIntoThePrimitive) {
  std::vector<geometry::Primitive> prims = {RectPlane(0.4, 0.3), LPlane(), Disc(0.13, 0.025),
                                            *geometry::MakePrimitive(4, geometry::Cylinder{{0, 0, 1}, {0, 1, 0}, 0.03, 0.8}),
                                            *geometry::MakePrimitive(5, geometry::Sphere{{1, 1, 1}, 0.1})};
  for (const auto& p : prims) {
    auto s = Sample(p, {});
    ASSERT_TRUE(s.ok());
    ASSERT_GT(s->size(), 0u);
    for (std::size_t i = 0; i < s->size(); i += 7) {
      const auto X = s->Pose(i);
      const Eigen::Matrix3d R = X.linear();
      EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-5);
      EXPECT_NEAR(R.determinant(), 1, 1e-5);
      const Vec3 z = R.col(2);
      const Vec3 t = X.translation();
      // Moving 1 mm along z from the contact stays inside the primitive's solid.
      const Vec3 q = t + 0.001 * z;
      if (const auto* c = p.cylinder()) {
        const Vec3 v = q - c->point;
        EXPECT_LT((v - v.dot(c->axis) * c->axis).norm(), c->radius);
      } else if (const auto* sp = p.sphere()) {
        EXPECT_LT((q - sp->center).norm(), sp->radius);
      } else {
        const auto* pl = p.plane();
        EXPECT_LE(std::abs(pl->normal.dot(q) - pl->offset), 0.5 * pl->thickness + 1e-6);
      }
      // Pose i's y axis equals z × x.
      EXPECT_NEAR((R.col(1) - R.col(2).cross(R.col(0))).norm(), 0, 1e-5);
    }
  }
}

TEST(Sampling, RotationsAreEvenlySpacedAboutZ) {
  auto s = Sample(RectPlane(0.2, 0.2), {});
  const auto X0 = s->Pose(0), X1 = s->Pose(1), X4 = s->Pose(4);
  EXPECT_NEAR(std::acos(std::clamp(X0.linear().col(0).dot(X1.linear().col(0)), -1.0, 1.0)), kPi / 8, 1e-5);
  EXPECT_NEAR(X0.linear().col(0).dot(X4.linear().col(0)), 0, 1e-5);
  EXPECT_NEAR((X0.linear().col(2) - X4.linear().col(2)).norm(), 0, 1e-6);
}

// The per-sampling fast path equals the reference ExtentsAt on every pose.
TEST(Sampling, FastExtentsMatchReference) {
  std::vector<geometry::Primitive> prims = {RectPlane(0.4, 0.3, 0.02, true), LPlane(), Disc(0.13, 0.025),
                                            *geometry::MakePrimitive(4, geometry::Cylinder{{0, 0, 1}, {0, 1, 0}, 0.03, 0.8}),
                                            *geometry::MakePrimitive(6, geometry::Cylinder{{0, 0, 1}, {1, 1, 0}, 0.2, 0.5}),
                                            *geometry::MakePrimitive(5, geometry::Sphere{{1, 1, 1}, 0.1})};
  for (double beta_F : {0.0856, 0.11}) {
    for (const auto& p : prims) {
      Options o;
      o.step = 0.04;
      auto s = Sample(p, o);
      ASSERT_TRUE(s.ok());
      ExtentFields f;
      ComputeExtents(p, *s, beta_F, &f);
      for (std::size_t i = 0; i < s->size(); ++i) {
        const auto e = geometry::ExtentsAt(p, s->Pose(i), beta_F);
        ASSERT_NEAR(f.vxa[i], std::min(e.vxa, 2000.0), 2e-4) << "primitive " << p.id << " pose " << i;
        ASSERT_NEAR(f.vxs[i], std::min(e.vxs, 2000.0), 2e-4) << "primitive " << p.id << " pose " << i;
        ASSERT_NEAR(f.vya[i], std::min(e.vya, 2000.0), 2e-4) << "primitive " << p.id << " pose " << i;
        ASSERT_NEAR(f.vys[i], std::min(e.vys, 2000.0), 2e-4) << "primitive " << p.id << " pose " << i;
      }
    }
  }
}

TEST(Sampling, RejectsBadOptionsAndHugeSamplings) {
  Options o;
  o.step = 0;
  EXPECT_FALSE(Sample(RectPlane(1, 1), o).ok());
  o.step = 0.025;
  o.rotations = 0;
  EXPECT_FALSE(Sample(RectPlane(1, 1), o).ok());
  o.rotations = 16;
  o.step = 0.001;
  auto r = Sample(RectPlane(500, 500), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("larger step"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace afford::sampling
