#include "afford/selection/next_observation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

namespace afford::selection {
namespace {

// A random valid belief field with distinct values.
void RandomField(std::size_t n, std::uint64_t seed, std::vector<float>* b, std::vector<float>* d) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> U(0.0f, 1.0f);
  b->resize(n);
  d->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float m = U(rng), s = U(rng);
    (*b)[i] = m * s;
    (*d)[i] = m * (1.0f - s);
  }
}

Candidates Make(const std::vector<float>& b, const std::vector<float>& d,
                const std::vector<std::size_t>& observed = {}) {
  Candidates c;
  c.b = b;
  c.d = d;
  c.observed = observed;
  return c;
}

// The thesis's rule (eq. 7.7); the default strategy is boundary.
Options PaperOptions() {
  Options o;
  o.strategy = Strategy::kPaper;
  return o;
}

TEST(Options, DefaultStrategyIsBoundary) { EXPECT_EQ(Options{}.strategy, Strategy::kBoundary); }

TEST(Strategy, NamesRoundTrip) {
  for (Strategy s : AllStrategies()) EXPECT_EQ(StrategyFromString(ToString(s)), s);
  EXPECT_EQ(AllStrategies().front(), Strategy::kPaper);
  EXPECT_FALSE(StrategyFromString("random").has_value());
  EXPECT_EQ(ToString(Strategy::kBoundary), "boundary");
}

TEST(Options, ValidateSaysWhatIsWrong) {
  EXPECT_TRUE(Options{}.Validate().ok());
  Options o;
  o.top_fraction = 0;
  EXPECT_NE(o.Validate().message().find("top_fraction"), std::string::npos);
  o = {};
  o.boundary_alpha = 1.5;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.boundary_gamma = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.boundary_top_fraction = -0.1;
  EXPECT_FALSE(o.Validate().ok());
}

TEST(SelectNext, RejectsMalformedCandidates) {
  std::mt19937_64 rng(1);
  std::vector<float> b(4, 0.0f), d(3, 0.0f), d4(4, 0.0f);
  EXPECT_FALSE(SelectNext(PaperOptions(), Make(b, d), rng).ok());
  std::vector<float> empty;
  EXPECT_FALSE(SelectNext(PaperOptions(), Make(empty, empty), rng).ok());
  EXPECT_FALSE(SelectNext(PaperOptions(), Make(b, d4, {7}), rng).ok());           // index out of range
  EXPECT_FALSE(SelectNext(PaperOptions(), Make(b, d4, {0, 1, 2, 3}), rng).ok());  // all observed
  Options spread;
  spread.strategy = Strategy::kSpread;
  auto r = SelectNext(spread, Make(b, d4), rng);  // no points
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("points"), std::string::npos);
  Candidates c = Make(b, d4);
  std::vector<float> pts(7, 0.0f);  // not N*dim
  c.points = pts;
  c.dim = 2;
  EXPECT_FALSE(SelectNext(PaperOptions(), c, rng).ok());
}

TEST(Paper, VacuousBeliefGivesUniformFirstPick) {
  const std::size_t n = 100;
  std::vector<float> b(n, 0.0f), d(n, 0.0f);
  std::mt19937_64 rng(7);
  std::vector<int> hits(n, 0);
  Workspace ws;
  for (int t = 0; t < 3000; ++t) {
    auto r = SelectNext(PaperOptions(), Make(b, d), rng, &ws);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->pool, n);  // every pose ties at C = 1
    ++hits[r->index];
  }
  // Uniform: every index is drawn (P(miss) ≈ 1e-13 each) and none dominates.
  for (int h : hits) {
    EXPECT_GT(h, 0);
    EXPECT_LT(h, 90);
  }
}

TEST(Paper, PicksOnlyFromTheTopQuarter) {
  const std::size_t n = 1000;
  std::vector<float> b, d;
  RandomField(n, 11, &b, &d);
  std::vector<float> c(n);
  for (std::size_t i = 0; i < n; ++i) c[i] = static_cast<float>(PaperScore(b[i], d[i]));
  std::vector<float> sorted = c;
  std::sort(sorted.begin(), sorted.end(), std::greater<float>());
  const float cut = sorted[249];  // ⌈0.25·1000⌉ = 250 best
  std::mt19937_64 rng(3);
  std::set<std::size_t> seen;
  for (int t = 0; t < 2000; ++t) {
    auto r = SelectNext(PaperOptions(), Make(b, d), rng);
    ASSERT_TRUE(r.ok());
    EXPECT_GE(c[r->index], cut);
    EXPECT_EQ(r->pool, 250u);
    EXPECT_NEAR(r->score, c[r->index], 1e-6);
    seen.insert(r->index);
  }
  EXPECT_GT(seen.size(), 200u);  // it really draws among them, not always the best
}

TEST(Paper, TiesAtTheCutAreIncludedAndObservedExcluded) {
  // 8 poses: 2 with C = 1 (vacuous), 6 with C = 0.5; top 25% = 2 poses.
  std::vector<float> b = {0, 0, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f};
  std::vector<float> d(8, 0.0f);
  std::mt19937_64 rng(5);
  for (int t = 0; t < 50; ++t) {
    auto r = SelectNext(PaperOptions(), Make(b, d), rng);
    ASSERT_TRUE(r.ok());
    EXPECT_LT(r->index, 2u);
  }
  // Observing pose 0 leaves 7 free poses: ⌈0.25·7⌉ = 2, the cut is C = 0.5,
  // so every free pose ties into the pool.
  auto r = SelectNext(PaperOptions(), Make(b, d, {0}), rng);
  ASSERT_TRUE(r.ok());
  EXPECT_NE(r->index, 0u);
  EXPECT_EQ(r->pool, 7u);
}

TEST(Paper, ConflictRaisesTheScore) {
  EXPECT_DOUBLE_EQ(PaperScore(0, 0), 1.0);
  EXPECT_NEAR(PaperScore(0.5f, 0.5f), 0.25, 1e-7);  // u = 0, conflict b·d
  EXPECT_NEAR(PaperScore(0.9f, 0.0f), 0.1, 1e-6);
}

TEST(Boundary, ScoreFavoursBalancedUncertainEvidence) {
  // a = 1 where b = d; a = 0 where only one outcome was seen.
  EXPECT_NEAR(BoundaryScore(0.2f, 0.2f, 0.1, 1.0, 1.0), 0.6, 1e-6);
  EXPECT_NEAR(BoundaryScore(0.4f, 0.0f, 0.1, 1.0, 1.0), 0.6 * 0.1, 1e-6);
  EXPECT_NEAR(BoundaryScore(0.0f, 0.0f, 0.1, 1.0, 2.0), 1.0, 1e-6);
  EXPECT_GT(BoundaryScore(0.1f, 0.1f, 0.1, 1.0, 2.0), BoundaryScore(0.1f, 0.0f, 0.1, 1.0, 2.0));
  EXPECT_GT(BoundaryScore(0.1f, 0.1f, 0.1, 1.0, 2.0), BoundaryScore(0.4f, 0.4f, 0.1, 1.0, 2.0));
}

TEST(Boundary, PicksTheArgmaxAndExplains) {
  std::vector<float> b = {0.9f, 0.3f, 0.05f, 0.0f, 0.2f};
  std::vector<float> d = {0.0f, 0.3f, 0.05f, 0.6f, 0.1f};
  Options o;
  o.strategy = Strategy::kBoundary;
  std::mt19937_64 rng(1);
  auto r = SelectNext(o, Make(b, d), rng);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->index, 2u);  // b = d and u = 0.9: the most uncertain balanced pose
  EXPECT_NE(r->reason.find("boundary"), std::string::npos);
  EXPECT_NE(r->reason.find("ambiguity"), std::string::npos);
  // With pose 2 observed the next best balanced pose is 1.
  auto r2 = SelectNext(o, Make(b, d, {2}), rng);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->index, 1u);
}

TEST(Boundary, VacuousBeliefGivesUniformFirstPick) {
  std::vector<float> b(50, 0.0f), d(50, 0.0f);
  Options o;
  o.strategy = Strategy::kBoundary;
  std::mt19937_64 rng(2);
  std::set<std::size_t> seen;
  for (int t = 0; t < 500; ++t) {
    auto r = SelectNext(o, Make(b, d), rng);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->pool, 50u);
    seen.insert(r->index);
  }
  EXPECT_EQ(seen.size(), 50u);
}

TEST(Boundary, FootprintOptionsAreValidated) {
  Options o;
  o.kernel_sigma = -0.1;
  EXPECT_FALSE(o.Validate().ok());
  o = Options{};
  o.footprint_mix = 1.5;
  EXPECT_FALSE(o.Validate().ok());
  o = Options{};
  o.footprint_candidates = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = Options{};
  o.footprint_samples = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = Options{};
  o.footprint_min_coverage = -1;
  EXPECT_FALSE(o.Validate().ok());
  // kernel_sigma > 0 needs points.
  std::vector<float> b(5, 0.0f), d(5, 0.0f);
  o = Options{};
  o.strategy = Strategy::kBoundary;
  o.kernel_sigma = 1.0;
  std::mt19937_64 rng(1);
  auto r = SelectNext(o, Make(b, d), rng);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("points"), std::string::npos);
}

// 100 points on a line (spacing 1): an isolated balanced pose at 10 (S = 0.8)
// and a band of slightly less uncertain balanced poses at 60..70 (S = 0.76);
// elsewhere only positive evidence (S = 0.05).
struct FootprintField {
  std::vector<float> b = std::vector<float>(100, 0.5f), d = std::vector<float>(100, 0.0f),
                     pts = std::vector<float>(100);
  FootprintField() {
    for (int i = 0; i < 100; ++i) pts[i] = static_cast<float>(i);
    b[10] = d[10] = 0.1f;
    for (int i = 60; i <= 70; ++i) b[i] = d[i] = 0.12f;
  }
  Candidates Get() const {
    Candidates c = Make(b, d);
    c.points = pts;
    c.dim = 1;
    return c;
  }
};

TEST(Boundary, KernelFootprintPrefersWhereAKernelCoversMoreAmbiguity) {
  FootprintField f;
  Options o;
  o.strategy = Strategy::kBoundary;
  std::mt19937_64 rng(1);
  auto pointwise = SelectNext(o, f.Get(), rng);  // kernel_sigma = 0: plain S
  ASSERT_TRUE(pointwise.ok());
  EXPECT_EQ(pointwise->index, 10u);
  o.kernel_sigma = 5.0;  // one kernel covers ≈ 12% of the candidates
  auto wide = SelectNext(o, f.Get(), rng);
  ASSERT_TRUE(wide.ok()) << wide.message();
  EXPECT_GE(wide->index, 62u);
  EXPECT_LE(wide->index, 68u);
  EXPECT_EQ(wide->pool, 64u);
  EXPECT_NE(wide->reason.find("footprint"), std::string::npos);
  // footprint_mix = 0 is the pointwise S again (within the pool).
  o.footprint_mix = 0.0;
  auto mix0 = SelectNext(o, f.Get(), rng);
  ASSERT_TRUE(mix0.ok());
  EXPECT_EQ(mix0->index, 10u);
  // A kernel that covers less than footprint_min_coverage: plain S.
  o.footprint_mix = 1.0;
  o.footprint_min_coverage = 0.5;
  auto narrow = SelectNext(o, f.Get(), rng);
  ASSERT_TRUE(narrow.ok());
  EXPECT_EQ(narrow->index, 10u);
  EXPECT_EQ(narrow->reason.find("footprint"), std::string::npos);
}

TEST(Boundary, KernelFootprintKeepsTheVacuousFirstPickUniform) {
  std::vector<float> b(50, 0.0f), d(50, 0.0f), pts(50);
  for (int i = 0; i < 50; ++i) pts[i] = static_cast<float>(i);
  Options o;
  o.strategy = Strategy::kBoundary;
  o.kernel_sigma = 10.0;
  o.footprint_candidates = 8;
  std::mt19937_64 rng(3);
  std::set<std::size_t> seen;
  for (int t = 0; t < 500; ++t) {
    Candidates c = Make(b, d);
    c.points = pts;
    c.dim = 1;
    auto r = SelectNext(o, c, rng);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->pool, 50u);
    seen.insert(r->index);
  }
  EXPECT_EQ(seen.size(), 50u);
}

TEST(Spread, PicksTheFarthestUncertainPoint) {
  // Points on a line at 0..9; observed 0 and 3.
  std::vector<float> pts(10), b(10, 0.0f), d(10, 0.0f);
  for (int i = 0; i < 10; ++i) pts[i] = static_cast<float>(i);
  Options o;
  o.strategy = Strategy::kSpread;
  Candidates c = Make(b, d);
  std::vector<std::size_t> obs = {0, 3};
  c.observed = obs;
  c.points = pts;
  c.dim = 1;
  std::mt19937_64 rng(1);
  auto r = SelectNext(o, c, rng);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->index, 9u);
  // A certain far point loses to an uncertain nearer one.
  b[9] = 0.9f;
  r = SelectNext(o, c, rng);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->index, 8u);
}

TEST(SelectNext, DeterministicForASeed) {
  std::vector<float> b, d;
  RandomField(500, 4, &b, &d);
  for (Strategy s : {Strategy::kPaper, Strategy::kBoundary}) {
    Options o;
    o.strategy = s;
    std::mt19937_64 r1(99), r2(99);
    for (int t = 0; t < 20; ++t) {
      auto a = SelectNext(o, Make(b, d), r1);
      auto c = SelectNext(o, Make(b, d), r2);
      ASSERT_TRUE(a.ok() && c.ok());
      EXPECT_EQ(a->index, c->index);
    }
  }
}

TEST(SelectNext, ReasonNamesTheScoreComponents) {
  std::vector<float> b(10, 0.0f), d(10, 0.0f);
  std::mt19937_64 rng(1);
  auto r = SelectNext(PaperOptions(), Make(b, d), rng);
  ASSERT_TRUE(r.ok());
  EXPECT_NE(r->reason.find("paper: C = u + b*d = 1.000"), std::string::npos) << r->reason;
  EXPECT_NE(r->reason.find("10 top-25%"), std::string::npos) << r->reason;
  Options quiet;
  quiet.explain = false;
  auto q = SelectNext(quiet, Make(b, d), rng);
  ASSERT_TRUE(q.ok());
  EXPECT_TRUE(q->reason.empty());
}

}  // namespace
}  // namespace afford::selection
