#include "afford/fusion/free_space.h"

#include <gtest/gtest.h>

#include <cmath>

#include "afford/hierarchy/engine.h"
#include "afford/hierarchy/hierarchy.h"

namespace afford::fusion {
namespace {

using geometry::Plane;
using geometry::Vec3;

// A horizontal plate A (0.4 m × 0.3 m, 2 cm thick, top at z = 0.5) and,
// optionally, a vertical panel B meeting A's edge x = 0.4 from the side.
struct Corner {
  geometry::Primitive plate;
  std::vector<Eigen::Vector3f> points;
};

Corner MakeCorner(bool with_panel) {
  Plane a;
  a.normal = Vec3::UnitZ();
  a.offset = 0.5;
  a.polygon = {{0, 0, 0.5}, {0.4, 0, 0.5}, {0.4, 0.3, 0.5}, {0, 0.3, 0.5}};
  a.thickness = 0.02;
  auto plate = geometry::MakePrimitive(1, a);
  EXPECT_TRUE(plate.ok()) << plate.message();
  Corner c{*plate, {}};
  for (float x = 0; x <= 0.4f; x += 0.005f)
    for (float y = 0; y <= 0.3f; y += 0.005f) c.points.emplace_back(x, y, 0.5f);
  if (with_panel)
    for (float y = 0; y <= 0.3f; y += 0.005f)
      for (float z = 0.3f; z <= 0.7f; z += 0.005f) c.points.emplace_back(0.405f, y, z);
  // Sensor dropouts must be ignored.
  c.points.emplace_back(NAN, 0, 0);
  return c;
}

// The closing axis y of pose i.
Eigen::Vector3f ClosingAxis(const sampling::Sampling& s, std::size_t i) {
  const auto q = s.Quaternion(i);
  return Eigen::Quaternionf(q[0], q[1], q[2], q[3]).toRotationMatrix().col(1);
}

// Fraction of refuted poses among the edge poses whose contact has x ≈ x_edge
// and whose fingers close across the plate (y within 25° of its normal z: a
// plate edge's prismatic grasps; turned further, a finger lies in the plate).
double RefutedOnEdge(const sampling::Sampling& s, const FreeSpaceResult& r, float x_edge) {
  std::size_t n = 0, refuted = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t c = s.contact_of(i);
    if (s.kind[c] != sampling::ContactKind::kEdge || std::abs(s.cx[c] - x_edge) > 1e-3f ||
        s.cy[c] < 0.06f || s.cy[c] > 0.24f || std::fabs(ClosingAxis(s, i).z()) < 0.9f)
      continue;
    ++n;
    refuted += r.observation.field_d[i] > 0;
  }
  EXPECT_GT(n, 0u);
  return n ? double(refuted) / double(n) : 0;
}

TEST(FreeSpaceTest, RefutesTheInnerEdgeAndKeepsTheFreeEdge) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  ASSERT_TRUE(robot.ok()) << robot.message();
  for (bool panel : {false, true}) {
    Corner c = MakeCorner(panel);
    auto s = sampling::Sample(c.plate);
    ASSERT_TRUE(s.ok());
    PointSet pts(c.points);
    auto r = CheckFreeSpace(c.plate, *s, *robot, pts);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r->observation.field_d.size(), s->size());
    EXPECT_TRUE(ValidateObservation(r->observation).ok());
    // The free edge x = 0 is never refuted; the edge against the panel always is.
    EXPECT_EQ(RefutedOnEdge(*s, *r, 0.0f), 0.0);
    EXPECT_EQ(RefutedOnEdge(*s, *r, 0.4f), panel ? 1.0 : 0.0) << "panel " << panel;
    // A face pose's fingers come down on the plate itself, panel or not (a
    // plate this wide is no prismatic grasp: the visual belief never
    // hypothesises one there, ApplyFreeSpace checks only hypotheses).
    for (std::size_t i = 0; i < s->size(); ++i) {
      const std::size_t k = s->contact_of(i);
      if (s->kind[k] == sampling::ContactKind::kFace && s->cx[k] > 0.1f && s->cx[k] < 0.25f &&
          s->cy[k] > 0.1f && s->cy[k] < 0.2f) {
        ASSERT_EQ(r->observation.field_d[i], 1.0f);
      }
    }
  }
}

// A block 30 × 6 × 15 cm whose top face (z = 0.5) is the target, with its
// four sides observed too (they are other primitives to perception). A hand
// from above closing across the 6 cm side straddles the block: the sides lie
// between its open fingers (WALK-MAN: 10 cm aperture), they are what it
// grasps, not obstacles. Turned 45°, an open finger comes down on the top face
// itself: refuted although no other surface is near.
TEST(FreeSpaceTest, AHandStraddlesASlimBlockButNoFingerLandsOnIt) {
  auto robot = hierarchy::LoadEmbodiment("walkman");
  ASSERT_TRUE(robot.ok()) << robot.message();
  Plane top;
  top.normal = Vec3::UnitZ();
  top.offset = 0.5;
  top.polygon = {{0, -0.03, 0.5}, {0.3, -0.03, 0.5}, {0.3, 0.03, 0.5}, {0, 0.03, 0.5}};
  auto block = geometry::MakePrimitive(1, top);
  ASSERT_TRUE(block.ok()) << block.message();
  std::vector<Eigen::Vector3f> points;
  for (float x = 0; x <= 0.3f; x += 0.005f) {
    for (float y = -0.03f; y <= 0.03f; y += 0.005f) points.emplace_back(x, y, 0.5f);
    for (float z = 0.35f; z < 0.5f; z += 0.005f) points.emplace_back(x, -0.03f, z), points.emplace_back(x, 0.03f, z);
  }
  for (float y = -0.03f; y <= 0.03f; y += 0.005f)
    for (float z = 0.35f; z < 0.5f; z += 0.005f) points.emplace_back(0.0f, y, z), points.emplace_back(0.3f, y, z);
  sampling::Options so;
  so.edges = false;
  auto s = sampling::Sample(*block, so);
  ASSERT_TRUE(s.ok());
  auto r = CheckFreeSpace(*block, *s, *robot, PointSet(points));
  ASSERT_TRUE(r.ok()) << r.message();
  float row = 1;  // the contact row nearest the block's centre line
  for (std::size_t c = 0; c < s->contacts(); ++c) row = std::min(row, std::fabs(s->cy[c]));
  std::size_t across = 0, turned = 0;
  for (std::size_t i = 0; i < s->size(); ++i) {
    const std::size_t c = s->contact_of(i);
    if (std::fabs(std::fabs(s->cy[c]) - row) > 1e-4f || s->cx[c] < 0.1f || s->cx[c] > 0.2f) continue;
    const Eigen::Vector3f y = ClosingAxis(*s, i);
    if (std::fabs(y.y()) > 0.99f) {
      ++across;
      EXPECT_EQ(r->observation.field_d[i], 0.0f) << "pose " << i << " across the slim side";
    } else if (std::fabs(std::fabs(y.y()) - std::sqrt(0.5f)) < 0.01f) {
      ++turned;
      EXPECT_GT(r->observation.field_d[i], 0.0f) << "pose " << i << " turned 45°";
    }
  }
  EXPECT_GT(across, 0u);
  EXPECT_GT(turned, 0u);
}

TEST(FreeSpaceTest, FusedRefutationLowersGPrismaticOnlyWhereBlocked) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  auto h = hierarchy::Hierarchy::LoadDefault();
  ASSERT_TRUE(robot.ok() && h.ok());
  Corner c = MakeCorner(true);
  auto scene = FusedScene::Create(*h, *robot, {c.plate});
  ASSERT_TRUE(scene.ok()) << scene.message();
  PointSet pts(c.points);
  auto r = CheckFreeSpace(c.plate, scene->sampling(0), *robot, pts);
  ASSERT_TRUE(r.ok());
  const int gp = scene->hierarchy().Find("G-Prismatic");
  const belief::Field before = *scene->Field(gp, 0);
  ASSERT_TRUE(scene->Add(r->observation).ok());
  const belief::Field& after = *scene->Field(gp, 0);
  std::size_t lowered = 0;
  for (std::size_t i = 0; i < before.b.size(); ++i) {
    if (r->observation.field_d[i] > 0) {
      EXPECT_LE(after.b[i], before.b[i]);
      EXPECT_GE(after.d[i], before.d[i]);
      lowered += after.b[i] < before.b[i];
    } else {
      EXPECT_EQ(after.b[i], before.b[i]);  // vacuous elsewhere: the exact identity
      EXPECT_EQ(after.d[i], before.d[i]);
    }
  }
  EXPECT_GT(lowered, 0u);
}

// Highest E(a+) of a field over the edge poses at x ≈ x_edge.
float MaxEOnEdge(const sampling::Sampling& s, const belief::Field& f, float x_edge) {
  float best = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t c = s.contact_of(i);
    if (s.kind[c] == sampling::ContactKind::kEdge && std::abs(s.cx[c] - x_edge) < 1e-3f &&
        s.cy[c] > 0.06f && s.cy[c] < 0.24f)
      best = std::max(best, belief::Expected(f.at(i)));
  }
  return best;
}

TEST(FreeSpaceTest, SceneEvaluationLosesOnlyTheInnerEdge) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  auto h = hierarchy::Hierarchy::LoadDefault();
  ASSERT_TRUE(robot.ok() && h.ok());
  Corner c = MakeCorner(true);
  hierarchy::EvaluationOptions opts;
  opts.bimanual = false;
  auto eval = hierarchy::EvaluateScene(*h, *robot, std::span(&c.plate, 1), opts);
  ASSERT_TRUE(eval.ok());
  const int hold = h->Find("Hold"), gp = h->Find("G-Prismatic");
  const sampling::Sampling& s = eval->samplings[0];
  const belief::Field hold_before = eval->results[0].fields[hold];
  // Visually both edges are prismatic grasps.
  ASSERT_GT(MaxEOnEdge(s, eval->results[0].fields[gp], 0.4f), 0.5f);
  auto sum = ApplyFreeSpace(*h, *robot, opts, std::span(&c.plate, 1), PointSet(c.points), {}, &*eval);
  ASSERT_TRUE(sum.ok()) << sum.message();
  EXPECT_GT(sum->blocked, 0u);
  EXPECT_LE(sum->checked, sum->poses);
  EXPECT_LT(MaxEOnEdge(s, eval->results[0].fields[gp], 0.4f), 0.5f);
  EXPECT_LT(MaxEOnEdge(s, eval->results[0].fields[hold], 0.4f), MaxEOnEdge(s, hold_before, 0.4f));
  EXPECT_EQ(MaxEOnEdge(s, eval->results[0].fields[hold], 0.0f), MaxEOnEdge(s, hold_before, 0.0f));
  FreeSpaceOptions bad;
  bad.affordance = "Nope";
  EXPECT_FALSE(ApplyFreeSpace(*h, *robot, opts, std::span(&c.plate, 1), PointSet(c.points), bad, &*eval).ok());
}

TEST(FreeSpaceTest, RejectsBadOptions) {
  FreeSpaceOptions o;
  o.margin = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.eta = 1.5f;
  EXPECT_NE(o.Validate().message().find("eta"), std::string::npos);
}

}  // namespace
}  // namespace afford::fusion
