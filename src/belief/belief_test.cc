#include "afford/belief/belief.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "belief/belief_test_utils.h"

namespace afford::belief {
namespace {

constexpr int kTrials = 20000;

TEST(Belief, MeasuresOfOneMass) {
  const Mass m{0.5f, 0.2f};
  EXPECT_FLOAT_EQ(m.u(), 0.3f);
  EXPECT_FLOAT_EQ(Belief(m), 0.5f);
  EXPECT_FLOAT_EQ(Plausibility(m), 0.8f);
  EXPECT_FLOAT_EQ(Expected(m), 0.65f);
  EXPECT_FLOAT_EQ(ExpectedNegative(m), 0.35f);
  EXPECT_FLOAT_EQ(DecisionValue(m), 0.65f);  // (b − d + 1)/2
  EXPECT_FLOAT_EQ(DecisionValue(Vacuous<float>()), 0.5f);
}

TEST(Belief, DempsterHandComputed) {
  // m1 = (0.6, 0.1, 0.3), m2 = (0.2, 0.5, 0.3):
  // K = 0.6·0.5 + 0.1·0.2 = 0.32; b = (0.12 + 0.18 + 0.06)/0.68; d = (0.05 + 0.03 + 0.15)/0.68
  const auto c = Dempster(MassD{0.6, 0.1}, MassD{0.2, 0.5});
  EXPECT_NEAR(c.conflict, 0.32, 1e-12);
  EXPECT_NEAR(c.m.b, 0.36 / 0.68, 1e-12);
  EXPECT_NEAR(c.m.d, 0.23 / 0.68, 1e-12);
  EXPECT_NEAR(c.m.u(), 0.09 / 0.68, 1e-12);
  EXPECT_FALSE(c.total_conflict);
}

TEST(Belief, DempsterPropertiesOnRandomMasses) {
  std::mt19937_64 rng(42);
  for (int t = 0; t < kTrials; ++t) {
    const MassD a = RandomMass<double>(rng), b = RandomMass<double>(rng), c = RandomMass<double>(rng);
    const MassD ab = Dempster(a, b).m, ba = Dempster(b, a).m;
    EXPECT_BELIEF_VALID(ab);
    EXPECT_NEAR(ab.b, ba.b, 1e-6);
    EXPECT_NEAR(ab.d, ba.d, 1e-6);
    const MassD left = Dempster(Dempster(a, b).m, c).m;
    const MassD right = Dempster(a, Dempster(b, c).m).m;
    EXPECT_NEAR(left.b, right.b, 1e-6);
    EXPECT_NEAR(left.d, right.d, 1e-6);
    const MassD id = Dempster(a, Vacuous<double>()).m;
    EXPECT_NEAR(id.b, a.b, 1e-12);
    EXPECT_NEAR(id.d, a.d, 1e-12);
    const MassD id2 = Dempster(Vacuous<double>(), a).m;
    EXPECT_NEAR(id2.b, a.b, 1e-12);
    EXPECT_NEAR(id2.d, a.d, 1e-12);
  }
}

TEST(Belief, DempsterFloatMatchesDouble) {
  std::mt19937_64 rng(7);
  for (int t = 0; t < kTrials; ++t) {
    const MassD a = RandomMass<double>(rng), b = RandomMass<double>(rng);
    const Mass af{float(a.b), float(a.d)}, bf{float(b.b), float(b.d)};
    const Mass r = Dempster(af, bf).m;
    const MassD rd = Dempster(a, b).m;
    EXPECT_BELIEF_VALID(r);
    EXPECT_NEAR(r.b, rd.b, 1e-5);
    EXPECT_NEAR(r.d, rd.d, 1e-5);
  }
}

TEST(Belief, TotalConflictKeepsPriorAndNeverNaN) {
  const auto c = Dempster(Mass{1.f, 0.f}, Mass{0.f, 1.f});
  EXPECT_TRUE(c.total_conflict);
  EXPECT_FLOAT_EQ(c.conflict, 1.f);
  EXPECT_FLOAT_EQ(c.m.b, 1.f);
  EXPECT_FLOAT_EQ(c.m.d, 0.f);
  const auto c2 = Dempster(Mass{0.f, 1.f}, Mass{1.f, 0.f});
  EXPECT_TRUE(c2.total_conflict);
  EXPECT_FLOAT_EQ(c2.m.d, 1.f);
  // Near-total conflict stays finite and valid.
  const auto c3 = Dempster(Mass{1.f - 1e-7f, 0.f}, Mass{0.f, 1.f - 1e-7f});
  EXPECT_FALSE(std::isnan(c3.m.b));
  EXPECT_BELIEF_VALID(c3.m);
  // Field version counts the events.
  Field acc(3, {1.f, 0.f});
  Field obs(3, {0.f, 1.f});
  obs.b[1] = 0.5f;
  obs.d[1] = 0.f;
  FusionStats st;
  DempsterInPlace(Ref(acc), obs, &st);
  EXPECT_EQ(st.total_conflicts, 2u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_FALSE(std::isnan(acc.b[i]));
    EXPECT_BELIEF_VALID(acc.at(i));
  }
}

TEST(Belief, IncrementalEqualsBatchFusion) {
  std::mt19937_64 rng(3);
  for (int t = 0; t < 2000; ++t) {
    const int n = 2 + int(rng() % 8);
    std::vector<MassD> ms;
    for (int k = 0; k < n; ++k) ms.push_back(RandomMass<double>(rng));
    // Batch: eq. 4.18 over all N-tuples of focal sets.
    const MassD batch = BatchDempster(ms);
    const MassD inc = DempsterAll<double>(ms);
    EXPECT_NEAR(inc.b, batch.b, 1e-6);
    EXPECT_NEAR(inc.d, batch.d, 1e-6);
    // Any order gives the same result.
    std::vector<MassD> rev(ms.rbegin(), ms.rend());
    const MassD inc2 = DempsterAll<double>(rev);
    EXPECT_NEAR(inc.b, inc2.b, 1e-6);
    EXPECT_NEAR(inc.d, inc2.d, 1e-6);
  }
}

TEST(Belief, LogicOperatorsAndDeMorgan) {
  std::mt19937_64 rng(11);
  for (int t = 0; t < kTrials; ++t) {
    const MassD x = RandomMass<double>(rng), y = RandomMass<double>(rng);
    const MassD a = And(x, y), o = Or(x, y), n = Not(x);
    EXPECT_BELIEF_VALID(a);
    EXPECT_BELIEF_VALID(o);
    EXPECT_BELIEF_VALID(n);
    // ¬(x ∧ y) = ¬x ∨ ¬y and ¬(x ∨ y) = ¬x ∧ ¬y, exactly up to rounding.
    const MassD l1 = Not(And(x, y)), r1 = Or(Not(x), Not(y));
    EXPECT_NEAR(l1.b, r1.b, 1e-12);
    EXPECT_NEAR(l1.d, r1.d, 1e-12);
    const MassD l2 = Not(Or(x, y)), r2 = And(Not(x), Not(y));
    EXPECT_NEAR(l2.b, r2.b, 1e-12);
    EXPECT_NEAR(l2.d, r2.d, 1e-12);
    // Double negation and the neutral elements.
    EXPECT_EQ(Not(Not(x)).b, x.b);
    const MassD t1 = And(x, MassD{1, 0});
    EXPECT_NEAR(t1.b, x.b, 1e-12);
    EXPECT_NEAR(t1.d, x.d, 1e-12);
    const MassD f1 = Or(x, MassD{0, 1});
    EXPECT_NEAR(f1.b, x.b, 1e-12);
    EXPECT_NEAR(f1.d, x.d, 1e-12);
  }
}

TEST(Belief, FieldOperatorsMatchScalarOperators) {
  std::mt19937_64 rng(5);
  const std::size_t n = 1000;
  Field x(n), y(n), out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Mass a = RandomMass<float>(rng), b = RandomMass<float>(rng);
    x.b[i] = a.b; x.d[i] = a.d; y.b[i] = b.b; y.d[i] = b.d;
  }
  AndFields(x, y, Ref(out));
  for (std::size_t i = 0; i < n; ++i) {
    const Mass e = And(x.at(i), y.at(i));
    EXPECT_FLOAT_EQ(out.b[i], e.b);
    EXPECT_FLOAT_EQ(out.d[i], e.d);
  }
  OrFields(x, y, Ref(out));
  for (std::size_t i = 0; i < n; ++i) EXPECT_FLOAT_EQ(out.b[i], Or(x.at(i), y.at(i)).b);
  NotField(x, Ref(out));
  for (std::size_t i = 0; i < n; ++i) EXPECT_FLOAT_EQ(out.b[i], x.d[i]);
  const Mass c{0.3f, 0.4f};
  AndConstant(x, c, Ref(out));
  for (std::size_t i = 0; i < n; ++i) EXPECT_FLOAT_EQ(out.d[i], And(x.at(i), c).d);
  OrConstant(x, c, Ref(out));
  for (std::size_t i = 0; i < n; ++i) EXPECT_FLOAT_EQ(out.b[i], Or(x.at(i), c).b);
  Field acc = x;
  DempsterInPlace(Ref(acc), y);
  for (std::size_t i = 0; i < n; ++i) {
    const Mass e = Dempster(x.at(i), y.at(i)).m;
    EXPECT_NEAR(acc.b[i], e.b, 1e-6);
    EXPECT_NEAR(acc.d[i], e.d, 1e-6);
    EXPECT_BELIEF_VALID(acc.at(i));
  }
}

TEST(Belief, SigmoidDecisions) {
  Decision g{Comparison::kGreater, 0.1f, 0.f, 1000.f, 0.9f};
  EXPECT_NEAR(Gamma(g, 0.1f), 0.5f, 1e-6);
  EXPECT_GT(Gamma(g, 0.11f), 0.99f);
  EXPECT_LT(Gamma(g, 0.09f), 0.01f);
  const Mass m = Decide(g, 0.2f);
  EXPECT_NEAR(m.b, 0.9f, 1e-6);
  EXPECT_NEAR(m.d, 0.f, 1e-6);
  EXPECT_NEAR(m.u(), 0.1f, 1e-6);
  Decision l{Comparison::kLess, 0.1f, 0.f, 1000.f, 1.f};
  EXPECT_NEAR(Gamma(l, 0.09f) + Gamma(g, 0.09f), 1.f, 1e-6);  // Γ< = 1 − Γ>
  Decision in{Comparison::kInterval, -0.26f, 0.26f, 20.f, 0.9f};
  EXPECT_GT(Gamma(in, 0.f), 0.98f);
  EXPECT_LT(Gamma(in, 0.6f), 0.01f);
  EXPECT_LT(Gamma(in, -0.6f), 0.01f);
  // d = η·(1 − Γ) for every kind, so b + d = η.
  for (const Decision& dec : {g, l, in}) {
    for (float x : {-1.f, 0.f, 0.05f, 0.1f, 0.3f}) {
      const Mass r = Decide(dec, x);
      EXPECT_NEAR(r.b + r.d, dec.eta, 1e-6);
      EXPECT_BELIEF_VALID(r);
    }
  }
  // Field version equals scalar version.
  std::vector<float> xs = {-0.5f, 0.f, 0.099f, 0.1f, 0.101f, 0.5f};
  Field f(xs.size());
  for (const Decision& dec : {g, l, in}) {
    DecideField(dec, xs.data(), Ref(f));
    for (std::size_t i = 0; i < xs.size(); ++i) {
      EXPECT_NEAR(f.b[i], Decide(dec, xs[i]).b, 1e-6);
      EXPECT_NEAR(f.d[i], Decide(dec, xs[i]).d, 1e-6);
    }
  }
}

// A length seen only in part (x is a lower bound): P(L > β) = x/β below β,
// certain above it; never less than the closed decision for ">".
TEST(Belief, LowerBoundDecisions) {
  Decision g{Comparison::kGreater, 1.f, 0.f, 1000.f, 0.9f};
  EXPECT_NEAR(GammaLowerBound(g, 0.5f), 0.5f, 1e-6);
  EXPECT_NEAR(GammaLowerBound(g, 0.98f), 0.98f, 1e-6);
  EXPECT_GT(GammaLowerBound(g, 1.2f), 0.999f);
  EXPECT_NEAR(GammaLowerBound(g, 0.f), 0.f, 1e-6);
  Decision l{Comparison::kLess, 1.f, 0.f, 1000.f, 0.9f};
  EXPECT_NEAR(GammaLowerBound(l, 0.3f), 0.7f, 1e-6);
  Decision in{Comparison::kInterval, 0.2f, 0.8f, 1000.f, 0.9f};
  EXPECT_NEAR(GammaLowerBound(in, 0.4f), 0.5f, 1e-6);  // 1 − 0.4/0.8
  EXPECT_NEAR(GammaLowerBound(in, 0.9f), 0.f, 1e-6);   // known to exceed 0.8
  for (const Decision& dec : {g, l, in})
    for (float x : {0.f, 0.1f, 0.5f, 0.99f, 1.f, 2.f}) {
      const Mass m = DecideLowerBound(dec, x);
      EXPECT_BELIEF_VALID(m);
      EXPECT_NEAR(m.b + m.d, dec.eta, 1e-6);
      if (dec.op == Comparison::kGreater) {
        EXPECT_GE(GammaLowerBound(dec, x), Gamma(dec, x) - 1e-6f);
      }
    }
  Decision zero{Comparison::kGreater, 0.f, 0.f, 1000.f, 0.9f};
  EXPECT_NEAR(GammaLowerBound(zero, 0.01f), Gamma(zero, 0.01f), 1e-6);
}

TEST(Belief, KernelConventions) {
  KernelOptions o;
  const float t[3] = {0, 0, 0}, q[4] = {1, 0, 0, 0};
  EXPECT_FLOAT_EQ(Kernel(o, t, q, t, q), 1.f);
  // q and −q are the same rotation.
  const float qn[4] = {-1, 0, 0, 0};
  EXPECT_FLOAT_EQ(Kernel(o, t, q, t, qn), 1.f);
  // Position: Gaussian with σ_pos.
  const float t1[3] = {0.05f, 0, 0};
  EXPECT_NEAR(Kernel(o, t1, q, t, q), std::exp(-0.5f), 1e-5);
  // Rotation by θ about z: ≈ exp(−θ²/(2σ_rot²)) for small θ.
  const double th = 0.1;
  const float qr[4] = {float(std::cos(th / 2)), 0, 0, float(std::sin(th / 2))};
  const double expect = std::exp(-th * th / (2 * o.sigma_rot * o.sigma_rot));
  EXPECT_NEAR(Kernel(o, t, q, t, qr), expect, 2e-3);
  // The spread observation is a valid mass that vanishes far away.
  const float t_far[3] = {1, 0, 0};
  const Mass far = SpreadObservation(Kernel(o, t, q, t_far, q), {1, 0}, 0.7f);
  EXPECT_LT(far.b, 1e-6f);
  const Mass near = SpreadObservation(1.f, {1, 0}, 0.7f);
  EXPECT_FLOAT_EQ(near.b, 0.7f);
}

}  // namespace
}  // namespace afford::belief
