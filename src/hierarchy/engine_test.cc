#include "afford/hierarchy/engine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <string>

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

// Without kept fields and pairs, the blocks are evaluated in scratch memory,
// each computing its own extents (also where a block cuts a contact's
// rotations: 12 rotations do not divide kBlock): the same statistics and
// best poses, bit for bit, and no (N) fields or extents at all.
TEST_F(Fixture, StatisticsWithoutKeptFieldsAreTheSame) {
  const auto p = Board(1, 1.4, 0.8, 0.02);
  for (int rotations : {16, 12}) {
    SCOPED_TRACE(rotations);
    sampling::Options so;
    so.rotations = rotations;
    auto s = *sampling::Sample(p, so);
    EvaluationOptions kept, scratch;
    kept.bimanual = scratch.bimanual = false;
    kept.threads = 1;
    scratch.threads = 2;
    scratch.keep_fields = false;
    const auto a = Evaluator::Create(h, robot, kept)->Evaluate(p, s);
    const auto b = Evaluator::Create(h, robot, scratch)->Evaluate(p, s);
    ASSERT_GT(s.size(), 64 * kBlock / 8);
    EXPECT_EQ(a.extents.vxs.size(), s.size());
    EXPECT_TRUE(b.extents.vxs.empty());
    for (std::size_t k = 0; k < h.nodes().size(); ++k) {
      EXPECT_TRUE(b.fields[k].b.empty()) << h.nodes()[k].name;
      EXPECT_EQ(a.stats[k].sum_e, b.stats[k].sum_e) << h.nodes()[k].name;
      EXPECT_EQ(a.stats[k].max_e, b.stats[k].max_e) << h.nodes()[k].name;
      EXPECT_EQ(a.stats[k].above_half, b.stats[k].above_half) << h.nodes()[k].name;
      ASSERT_EQ(a.best_poses[k].size(), b.best_poses[k].size());
      for (std::size_t q = 0; q < a.best_poses[k].size(); ++q)
        EXPECT_EQ(a.best_poses[k][q].index, b.best_poses[k][q].index);
    }
  }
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
  for (int k = 0; k < 3; ++k) { obs.x1.t[k] = float(x1.translation()[k]); obs.x2.t[k] = float(x2.translation()[k]); }
  const Eigen::Quaterniond q1(x1.linear()), q2(x2.linear());
  obs.x1.q = {float(q1.w()), float(q1.x()), float(q1.y()), float(q1.z())};
  obs.x2.q = {float(q2.w()), float(q2.x()), float(q2.y()), float(q2.z())};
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

// ---- Composition (engine.h "Composition", DECISIONS 16) -------------------

// AND by hand in the product form of SPEC §4: b = Π b_k, 1 − d = Π (1 − d_k).
belief::Mass AndAll(std::initializer_list<belief::Mass> ms) {
  double b = 1, p = 1;
  for (const auto& m : ms) {
    b *= m.b;
    p *= 1.0 - m.d;
  }
  return {float(b), float(1 - p)};
}

// The two leaves of Feasible for a pair of poses (η·Γ, η·(1 − Γ)).
std::pair<belief::Mass, belief::Mass> FeasibleLeaves(const Hierarchy& h, const Embodiment& r,
                                                     const sampling::Sampling& s, std::uint32_t i,
                                                     std::uint32_t j) {
  const double lt = h.parameter("lambda_t", 1000), eta = h.parameter("eta_property", 0.9);
  const double d = (s.Position(i) - s.Position(j)).norm();
  const double g1 = 1 / (1 + std::exp(-lt * (d - r.beta_L))), g2 = 1 / (1 + std::exp(lt * (d - r.beta_sh)));
  return {{float(eta * g1), float(eta * (1 - g1))}, {float(eta * g2), float(eta * (1 - g2))}};
}

struct CompositionFixture : Fixture {
  geometry::Primitive rail = Rail(1);
  sampling::Sampling s = *sampling::Sample(rail, {});
  PrimitiveEvaluation Run(Composition c, const NodeEvidence* e, int threads = 1) const {
    EvaluationOptions o;
    o.composition = c;
    o.threads = threads;
    return Evaluator::Create(h, robot, o)->Evaluate(rail, s, e);
  }
  // A validated prismatic grasp everywhere on the handrail (η_validation = 0.7).
  NodeEvidence Validated(const char* node) const {
    NodeEvidence e;
    e.pose.resize(h.nodes().size());
    e.pose[Node(node)] = belief::Field(s.size(), {0.7f, 0.f});
    return e;
  }
};

// Bi-Hold = Bi-G-Prismatic ∧ Hold(x1) ∧ Hold(x2). Distinct: G-Prismatic(x1) ∧
// G-Prismatic(x2) ∧ (d > β_L) ∧ (d < β_sh) ∧ Fixed, each once; literal: as
// written, so G-Prismatic and Fixed enter squared.
TEST_F(CompositionFixture, ValidatedPrismaticGraspRaisesBiHoldAsOneCompositionSays) {
  const NodeEvidence ev = Validated("G-Prismatic");
  const int bh = Node("Bi-Hold"), gp = Node("G-Prismatic");
  const belief::Mass fixed = Run(Composition::kDistinct, nullptr).primitive_values[Node("Fixed")];
  for (Composition c : {Composition::kDistinct, Composition::kLiteral}) {
    const auto before = Run(c, nullptr), after = Run(c, &ev);
    ASSERT_EQ(after.best_pairs[bh].size(), 5u);
    for (const auto& bp : after.best_pairs[bh]) {
      const auto [f1, f2] = FeasibleLeaves(h, robot, s, bp.i, bp.j);
      for (const auto* r : {&before, &after}) {
        const belief::Mass g1 = r->fields[gp].at(bp.i), g2 = r->fields[gp].at(bp.j);
        const belief::Mass want = c == Composition::kDistinct
                                      ? AndAll({g1, g2, f1, f2, fixed})
                                      : AndAll({g1, g2, f1, f2, g1, fixed, g2, fixed});
        if (r == &after) {
          EXPECT_NEAR(bp.b, want.b, 2e-6) << ToString(c);
          EXPECT_NEAR(bp.d, want.d, 2e-6) << ToString(c);
        }
      }
      // The validation raised G-Prismatic at both poses: b grew by the factor
      // g_after/g_before once per pose (distinct) or twice (literal).
      const float r1 = after.fields[gp].b[bp.i] / before.fields[gp].b[bp.i];
      const float r2 = after.fields[gp].b[bp.j] / before.fields[gp].b[bp.j];
      EXPECT_GT(r1, 1.05f);
      const belief::Mass g1b = before.fields[gp].at(bp.i), g2b = before.fields[gp].at(bp.j);
      const float b_before = c == Composition::kDistinct ? AndAll({g1b, g2b, f1, f2, fixed}).b
                                                         : AndAll({g1b, g2b, f1, f2, g1b, fixed, g2b, fixed}).b;
      const float power = c == Composition::kDistinct ? 1.f : 2.f;
      EXPECT_NEAR(bp.b / b_before, std::pow(r1 * r2, power), 1e-4f * std::pow(r1 * r2, power)) << ToString(c);
    }
  }
}

// Default and literal agree where no operand repeats (every pose-level node,
// Bi-Turn, Bi-Support, ...) and differ exactly in Bi-Hold, Bi-Lift, Bi-Push,
// Bi-Pull, where the distinct composition is higher (an AND never raises b).
TEST_F(CompositionFixture, DefaultAndLiteralDifferOnlyWhereOperandsRepeat) {
  const auto d = Run(Composition::kDistinct, nullptr), l = Run(Composition::kLiteral, nullptr);
  const std::set<std::string> repeated = {"Bi-Hold", "Bi-Lift", "Bi-Push", "Bi-Pull"};
  for (std::size_t k = 0; k < h.nodes().size(); ++k) {
    const std::string& n = h.nodes()[k].name;
    if (repeated.count(n)) {
      EXPECT_GT(d.stats[k].sum_e, l.stats[k].sum_e) << n;
      EXPECT_GE(d.stats[k].max_e, l.stats[k].max_e) << n;
    } else {
      EXPECT_EQ(d.fields[k].b, l.fields[k].b) << n;
      EXPECT_EQ(d.stats[k].sum_e, l.stats[k].sum_e) << n;
    }
  }
  EXPECT_GT(d.stats[Node("Bi-Hold")].max_e, 0.7f);   // ceiling 0.739 for a rail (Fixed = 0.9)
  EXPECT_LT(l.stats[Node("Bi-Hold")].max_e, 0.65f);  // ceiling 0.641
}

// Evidence on an expanded node (Hold inside Bi-Hold) enters once, through its
// factor Θ_Hold ⊘ rule_Hold: Bi-Hold = Feasible ∧ Θ_Hold(x1) ∧ Θ_Hold(x2) ⊘ Fixed,
// i.e. b = b_F·b_H1·b_H2 / b_Fixed. A vacuous evidence field changes nothing.
TEST_F(CompositionFixture, EvidenceOnAnExpandedNodeEntersOnce) {
  const int bh = Node("Bi-Hold"), hold = Node("Hold");
  const belief::Mass fixed = Run(Composition::kDistinct, nullptr).primitive_values[Node("Fixed")];
  NodeEvidence ev = Validated("Hold");
  const auto after = Run(Composition::kDistinct, &ev);
  ASSERT_FALSE(after.best_pairs[bh].empty());
  for (const auto& bp : after.best_pairs[bh]) {
    const auto [f1, f2] = FeasibleLeaves(h, robot, s, bp.i, bp.j);
    const belief::Mass h1 = after.fields[hold].at(bp.i), h2 = after.fields[hold].at(bp.j);
    const belief::Mass num = AndAll({f1, f2, h1, h2});
    EXPECT_NEAR(bp.b, num.b / fixed.b, 2e-6);
    EXPECT_NEAR(1 - bp.d, (1 - num.d) / (1 - fixed.d), 2e-6);
    EXPECT_BELIEF_VALID((belief::Mass{bp.b, bp.d}));
  }
  ev.pose[hold] = belief::Field(s.size(), {0.f, 0.f});
  const auto vac = Run(Composition::kDistinct, &ev), none = Run(Composition::kDistinct, nullptr);
  EXPECT_EQ(vac.stats[bh].sum_e, none.stats[bh].sum_e);
  EXPECT_EQ(vac.best_pairs[bh][0].b, none.best_pairs[bh][0].b);
}

TEST_F(CompositionFixture, BothCompositionsAreIndependentOfTheThreadCount) {
  const NodeEvidence ev = Validated("Hold");
  for (Composition c : {Composition::kDistinct, Composition::kLiteral}) {
    const auto r1 = Run(c, &ev, 1), r2 = Run(c, &ev, 2);
    for (std::size_t k = 0; k < h.nodes().size(); ++k) {
      EXPECT_EQ(r1.stats[k].sum_e, r2.stats[k].sum_e) << h.nodes()[k].name;
      ASSERT_EQ(r1.best_pairs[k].size(), r2.best_pairs[k].size());
      for (std::size_t q = 0; q < r1.best_pairs[k].size(); ++q) EXPECT_EQ(r1.best_pairs[k][q].b, r2.best_pairs[k][q].b);
    }
  }
}

// Ceilings (every leaf certain true, b = η = 0.9): Bi-Hold distinct
// 0.9⁶·Fixed, literal 0.9¹⁰·Fixed², Fixed = 1 − 0.1³.
TEST_F(CompositionFixture, SymbolicCeilingsMatchTheCountOfDistinctLeaves) {
  auto leaf = [](const Expr& e) { return belief::Mass{e.eta, 0.f}; };
  const auto d = EvaluateSymbolic(h, Composition::kDistinct, leaf);
  const auto l = EvaluateSymbolic(h, Composition::kLiteral, leaf);
  const double fixed = 1 - 0.1 * 0.1 * 0.1;
  EXPECT_NEAR(d[Node("Bi-Hold")].b, std::pow(0.9, 6) * fixed, 1e-5);
  EXPECT_NEAR(l[Node("Bi-Hold")].b, std::pow(0.9, 10) * fixed * fixed, 1e-5);
  EXPECT_NEAR(d[Node("Hold")].b, l[Node("Hold")].b, 0);
  EXPECT_NEAR(d[Node("Bi-Turn")].b, l[Node("Bi-Turn")].b, 1e-7);
}

// A user rule that names an operand twice: distinct composes it once (A ∧ A
// = A), literal squares it; a disjunction likewise (A ∨ A = A).
TEST_F(Fixture, RepeatedOperandOfAUserRuleIsComposedOnce) {
  auto uh = Hierarchy::Parse(R"j({"schema": "afford.hierarchy/1", "nodes": [
      {"name": "P", "layer": "A0", "rule": "v_x^s > beta_B & v_y^s > beta_L"},
      {"name": "Twice", "layer": "A1", "rule": "P & v_x^s > beta_B & P"},
      {"name": "Either", "layer": "A1", "rule": "P | v_x^s < 0.01 | P"}]})j", "user.json");
  ASSERT_TRUE(uh.ok()) << uh.message();
  const auto top = Board(1, 1.2, 0.8, 0.03);
  auto s = *sampling::Sample(top, {});
  EvaluationOptions o;
  o.bimanual = false;
  const auto d = Evaluator::Create(*uh, robot, o)->Evaluate(top, s);
  o.composition = Composition::kLiteral;
  const auto l = Evaluator::Create(*uh, robot, o)->Evaluate(top, s);
  const int p = uh->Find("P"), twice = uh->Find("Twice"), either = uh->Find("Either");
  for (std::size_t i = 0; i < s.size(); i += 31) {
    const belief::Mass m = d.fields[p].at(i);
    // Distinct: P already holds the leaf v_x^s > β_B, so Twice = P exactly.
    EXPECT_EQ(d.fields[twice].b[i], m.b);
    EXPECT_EQ(d.fields[twice].d[i], m.d);
    // Literal: P ∧ (v_x^s > β_B) ∧ P, b = b_P²·b_leaf.
    const belief::Mass leaf = belief::Decide({belief::Comparison::kGreater, float(robot.beta_B), 0, 1000, 0.9f},
                                             d.extents.vxs[i]);
    EXPECT_NEAR(l.fields[twice].b[i], m.b * m.b * leaf.b, 1e-6);
    // Disjunctions: distinct P ∨ small, literal with d_P squared.
    const belief::Mass small = belief::Decide({belief::Comparison::kLess, 0.01f, 0, 1000, 0.9f}, d.extents.vxs[i]);
    const belief::Mass want = belief::Or(m, small);
    EXPECT_NEAR(d.fields[either].b[i], want.b, 1e-6);
    EXPECT_NEAR(d.fields[either].d[i], want.d, 1e-6);
    EXPECT_NEAR(l.fields[either].d[i], want.d * m.d, 1e-6);
  }
}

// A sphere has no orientation (DECISIONS 17): a large sphere gets no Support
// and no Lean from orientation, though it is Fixed and graspable as a platform.
TEST_F(Fixture, ALargeSphereIsNeitherHorizontalNorVertical) {
  const auto ball = *geometry::MakePrimitive(1, geometry::Sphere{{0, 0, 2}, 1.5});
  auto s = *sampling::Sample(ball, {});
  const auto r = Evaluator::Create(h, robot, {})->Evaluate(ball, s);
  for (const char* n : {"Horizontal", "Vertical"}) {
    EXPECT_EQ(r.primitive_values[Node(n)].b, 0.f) << n;
    EXPECT_EQ(r.primitive_values[Node(n)].d, 0.f) << n;
  }
  EXPECT_GT(belief::Expected(r.primitive_values[Node("Fixed")]), 0.9f);
  EXPECT_GT(r.stats[Node("G-Platform")].max_e, 0.7f);
  EXPECT_LE(r.stats[Node("Support")].max_e, 0.5f);
  EXPECT_EQ(r.stats[Node("Support")].above_half, 0u);
  EXPECT_EQ(r.stats[Node("Lean")].above_half, 0u);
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
