#include "afford/hierarchy/engine.h"

#include <gtest/gtest.h>

#include <numbers>

#include "afford/geometry/properties.h"
#include "belief/belief_test_utils.h"

namespace afford::hierarchy {
namespace {

using geometry::Vec3;

geometry::Primitive Board(int id, double w, double h, double thickness, double z = 0.8) {
  geometry::Plane p;
  p.normal = Vec3::UnitZ();
  p.polygon = {{0, 0, z}, {w, 0, z}, {w, h, z}, {0, h, z}};
  p.thickness = thickness;
  return *geometry::MakePrimitive(id, p);
}

geometry::Primitive Rail(int id, double r = 0.02, double len = 2.0) {
  return *geometry::MakePrimitive(id, geometry::Cylinder{{0, 0, 1}, {1, 0, 0}, r, len});
}

struct Fixture : ::testing::Test {
  Hierarchy h = *Hierarchy::LoadDefault();
  Embodiment robot = *LoadEmbodiment("armar3");
  int Node(const char* n) const { return h.Find(n); }
};

TEST_F(Fixture, NodesAreTheCompositionOfTheirChildren) {
  const auto p = Board(1, 1.2, 0.8, 0.03);
  auto s = *sampling::Sample(p, {});
  auto ev = Evaluator::Create(h, robot, {});
  ASSERT_TRUE(ev.ok()) << ev.message();
  const auto r = ev->Evaluate(p, s);
  const auto& gpl = r.fields[Node("G-Platform")];
  const auto& gpr = r.fields[Node("G-Prismatic")];
  const auto& sup = r.fields[Node("Support")];
  const auto& grasp = r.fields[Node("Grasp")];
  const belief::Mass fixed = r.primitive_values[Node("Fixed")];
  const belief::Mass horiz = r.primitive_values[Node("Horizontal")];
  ASSERT_EQ(sup.size(), s.size());
  for (std::size_t i = 0; i < s.size(); i += 13) {
    const belief::Mass e = belief::And(belief::And(gpl.at(i), fixed), horiz);
    EXPECT_NEAR(sup.b[i], e.b, 1e-6);
    EXPECT_NEAR(sup.d[i], e.d, 1e-6);
    const belief::Mass g = belief::Or(gpl.at(i), gpr.at(i));
    EXPECT_NEAR(grasp.b[i], g.b, 1e-6);
    EXPECT_BELIEF_VALID(sup.at(i));
  }
  // The leaf thresholds: G-Platform from the extents, η = 0.9.
  const double lt = h.parameter("lambda_t", 1000);
  for (std::size_t i = 0; i < s.size(); i += 97) {
    const double gx = 1 / (1 + std::exp(-lt * (r.extents.vxs[i] - robot.beta_B)));
    const double gy = 1 / (1 + std::exp(-lt * (r.extents.vys[i] - robot.beta_L)));
    EXPECT_NEAR(gpl.b[i], 0.9 * gx * 0.9 * gy, 1e-5);
  }
  EXPECT_GT(r.stats[Node("Support")].above_half, 0u);
  EXPECT_NEAR(r.stats[Node("Support")].count, s.size(), 0);
}

TEST_F(Fixture, SerialAndParallelResultsAreIdentical) {
  // Large enough (≈ 150 k poses, ≈ 10⁶ pairs) that every stage runs in parallel.
  const auto p = Board(1, 3.0, 2.0, 0.02);
  auto s = *sampling::Sample(p, {});
  EvaluationOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  const auto r1 = Evaluator::Create(h, robot, o1)->Evaluate(p, s);
  const auto r2 = Evaluator::Create(h, robot, o2)->Evaluate(p, s);
  for (std::size_t k = 0; k < h.nodes().size(); ++k) {
    EXPECT_EQ(r1.fields[k].b, r2.fields[k].b) << h.nodes()[k].name;
    EXPECT_EQ(r1.stats[k].sum_e, r2.stats[k].sum_e) << h.nodes()[k].name;
    EXPECT_EQ(r1.stats[k].count, r2.stats[k].count);
    ASSERT_EQ(r1.best_pairs[k].size(), r2.best_pairs[k].size());
    for (std::size_t q = 0; q < r1.best_pairs[k].size(); ++q) {
      EXPECT_EQ(r1.best_pairs[k][q].i, r2.best_pairs[k][q].i);
      EXPECT_EQ(r1.best_pairs[k][q].j, r2.best_pairs[k][q].j);
    }
  }
  EXPECT_EQ(r1.pairs_evaluated, r2.pairs_evaluated);
}

TEST_F(Fixture, OnlyEvaluatesTheClosureOfTheRequestedNodes) {
  EvaluationOptions o;
  o.only = {"Support"};
  auto ev = Evaluator::Create(h, robot, o);
  ASSERT_TRUE(ev.ok());
  EXPECT_TRUE(ev->active()[Node("G-Platform")]);
  EXPECT_TRUE(ev->active()[Node("Fixed")]);
  EXPECT_FALSE(ev->active()[Node("G-Prismatic")]);
  EXPECT_FALSE(ev->active()[Node("Bi-Support")]);
  o.only = {"Nope"};
  EXPECT_FALSE(Evaluator::Create(h, robot, o).ok());
}

TEST_F(Fixture, BimanualPairsStayWithinTheBudgetAndTheFeasibleRange) {
  const auto p = Board(1, 1.0, 0.5, 0.02);
  auto s = *sampling::Sample(p, {});
  EvaluationOptions o;
  o.max_pairs = 50000;
  const auto r = Evaluator::Create(h, robot, o)->Evaluate(p, s);
  EXPECT_LE(r.pairs_evaluated, o.max_pairs);
  EXPECT_GT(r.pairs_evaluated, 1000u);
  EXPECT_GT(r.pair_step_used, s.contacts() > 0 ? 0.025 : 0);
  const int bg = Node("Bi-G-Platform");
  ASSERT_FALSE(r.best_pairs[bg].empty());
  for (const auto& bp : r.best_pairs[bg]) {
    const double d = geometry::PairDistance(s.Pose(bp.i), s.Pose(bp.j));
    EXPECT_GT(d, robot.beta_L);
    EXPECT_LT(d, robot.beta_sh);
  }
  // Best pairs come sorted by E, best first.
  const auto& bt = r.best_pairs[Node("Bi-Support")];
  for (std::size_t q = 1; q < bt.size(); ++q)
    EXPECT_GE(belief::Expected(belief::Mass{bt[q - 1].b, bt[q - 1].d}),
              belief::Expected(belief::Mass{bt[q].b, bt[q].d}));
}

TEST_F(Fixture, EvidenceOnALowerNodePropagatesUpward) {
  const auto rail = Rail(1);
  auto s = *sampling::Sample(rail, {});
  auto ev = std::move(*Evaluator::Create(h, robot, {}));
  const auto base = ev.Evaluate(rail, s);
  // Refute prismatic graspability everywhere (an extensive observation).
  NodeEvidence e;
  e.pose.resize(h.nodes().size());
  e.pose[Node("G-Prismatic")] = belief::Field(s.size(), {0.f, 0.8f});
  const auto refuted = ev.Evaluate(rail, s, &e);
  EXPECT_LT(refuted.stats[Node("Hold")].max_e, base.stats[Node("Hold")].max_e - 0.2f);
  EXPECT_LT(refuted.stats[Node("Bi-Hold")].max_e, base.stats[Node("Bi-Hold")].max_e);
  // G-Platform is not touched.
  EXPECT_EQ(refuted.stats[Node("G-Platform")].sum_e, base.stats[Node("G-Platform")].sum_e);
  // UpdatePoses over all poses equals a full evaluation with the evidence.
  auto inc = base;
  std::vector<std::uint32_t> all(s.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = std::uint32_t(i);
  ev.UpdatePoses(rail, s, all, &e, &inc);
  ev.RefreshStats(rail, s, &e, &inc);
  for (std::size_t k = 0; k < h.nodes().size(); ++k) {
    EXPECT_EQ(inc.fields[k].b, refuted.fields[k].b) << h.nodes()[k].name;
    EXPECT_NEAR(inc.stats[k].sum_e, refuted.stats[k].sum_e, 1e-6) << h.nodes()[k].name;
  }
  // Primitive-level evidence: asserting "not Fixed" removes Hold.
  NodeEvidence e2;
  e2.primitive.assign(h.nodes().size(), belief::Mass{});
  e2.primitive[Node("Fixed")] = {0.f, 0.95f};
  const auto movable = ev.Evaluate(rail, s, &e2);
  EXPECT_LT(movable.stats[Node("Hold")].max_e, 0.6f);
}

TEST_F(Fixture, PairObservationsSpreadOverNearbyPairs) {
  const auto rail = Rail(1);
  auto s = *sampling::Sample(rail, {});
  EvaluationOptions o;
  o.pair_rotation_stride = 4;
  auto ev = std::move(*Evaluator::Create(h, robot, o));
  const auto base = ev.Evaluate(rail, s);
  const int bh = Node("Bi-Hold");
  ASSERT_FALSE(base.best_pairs[bh].empty());
  const auto best = base.best_pairs[bh][0];
  NodeEvidence e;
  e.pair.resize(h.nodes().size());
  PairObservation obs;
  const auto x1 = s.Pose(best.i), x2 = s.Pose(best.j);
  for (int k = 0; k < 3; ++k) { obs.t1[k] = float(x1.translation()[k]); obs.t2[k] = float(x2.translation()[k]); }
  const Eigen::Quaterniond q1(x1.linear()), q2(x2.linear());
  obs.q1[0] = float(q1.w()); obs.q1[1] = float(q1.x()); obs.q1[2] = float(q1.y()); obs.q1[3] = float(q1.z());
  obs.q2[0] = float(q2.w()); obs.q2[1] = float(q2.x()); obs.q2[2] = float(q2.y()); obs.q2[3] = float(q2.z());
  obs.outcome = {0.f, 1.f};
  obs.eta = 0.9f;
  e.pair[bh] = {obs};
  const auto after = ev.Evaluate(rail, s, &e);
  EXPECT_LT(after.stats[bh].sum_e, base.stats[bh].sum_e);
  EXPECT_EQ(after.stats[Node("Bi-Lift")].sum_e, base.stats[Node("Bi-Lift")].sum_e);
}

TEST_F(Fixture, BodyScaling) {
  // A bar 11 cm across: inside a human's aperture (12.4 cm), not WALK-MAN's (10 cm).
  const auto bar = Rail(1, 0.055, 1.2);
  auto s = *sampling::Sample(bar, {});
  const auto human = Evaluator::Create(h, *LoadEmbodiment("human"), {})->Evaluate(bar, s);
  const auto walkman = Evaluator::Create(h, *LoadEmbodiment("walkman"), {})->Evaluate(bar, s);
  EXPECT_GT(human.stats[Node("Hold")].max_e, 0.8f);
  EXPECT_LT(walkman.stats[Node("Hold")].max_e, 0.1f);
}

// A 0.9 m x 0.6 m table top is Movable by its visible box; marked as leaving
// the observed region (open extents), its size is a lower bound: Fixed is
// believed (P(L > 1 m) = 0.9 per open axis) and it supports.
TEST_F(Fixture, OpenExtentsDecideSizeAsALowerBound) {
  auto top = Board(1, 0.9, 0.6, 0.03);
  auto s = *sampling::Sample(top, {});
  auto ev = Evaluator::Create(h, robot, {});
  ASSERT_TRUE(ev.ok());
  const auto closed = ev->Evaluate(top, s);
  EXPECT_GT(belief::Expected(closed.primitive_values[Node("Movable")]), 0.5f);
  EXPECT_LT(closed.stats[Node("Support")].max_e, 0.5f);
  for (int k = 0; k < 3; ++k)
    if (top.box.extents[k] > 0.5) top.open_extent[k] = true;
  const auto open = ev->Evaluate(top, s);
  const belief::Mass fixed = open.primitive_values[Node("Fixed")];
  // Or over the two open axes (b = 0.9·0.9 and 0.9·0.6) and the closed thickness.
  EXPECT_NEAR(fixed.b, 1 - (1 - 0.81) * (1 - 0.54), 1e-3);
  EXPECT_GT(open.stats[Node("Support")].max_e, 0.5f);
  EXPECT_LT(belief::Expected(open.primitive_values[Node("Movable")]), 0.5f);
}

TEST_F(Fixture, RejectsBadOptions) {
  EvaluationOptions o;
  o.pair_rotation_stride = 0;
  EXPECT_FALSE(Evaluator::Create(h, robot, o).ok());
  o = {};
  o.sampling.step = -1;
  EXPECT_FALSE(Evaluator::Create(h, robot, o).ok());
  Embodiment bad = robot;
  bad.beta_sh = 0.1;
  EXPECT_FALSE(Evaluator::Create(h, bad, {}).ok());
}

}  // namespace
}  // namespace afford::hierarchy
