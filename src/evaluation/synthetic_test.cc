#include "afford/evaluation/synthetic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "afford/belief/belief.h"

namespace afford::evaluation::synthetic {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Grid, PositionGridCoversTheSquareWithBothEnds) {
  const Grid g = MakePositionGrid();
  ASSERT_EQ(g.size(), 40000u);
  EXPECT_EQ(g.rows, 200);
  EXPECT_DOUBLE_EQ(g.x[0], -1.0);
  EXPECT_DOUBLE_EQ(g.x[199], 1.0);
  EXPECT_DOUBLE_EQ(g.y[199 * 200], 1.0);
  EXPECT_NEAR(g.x[1] - g.x[0], 2.0 / 199, 1e-12);
}

TEST(Grid, OrientationGridIsHalfOpenInPhiAndUnit) {
  const Grid g = MakeOrientationGrid();
  ASSERT_EQ(g.size(), 20000u);
  EXPECT_EQ(g.rows, 100);
  EXPECT_EQ(g.cols, 200);
  EXPECT_DOUBLE_EQ(g.axis_row.front(), 0.0);
  EXPECT_NEAR(g.axis_row.back(), kPi, 1e-12);
  EXPECT_DOUBLE_EQ(g.axis_col.front(), 0.0);
  EXPECT_NEAR(g.axis_col.back(), 2 * kPi * 199 / 200, 1e-12);
  for (std::size_t i = 0; i < g.size(); i += 997)
    EXPECT_NEAR(g.ux[i] * g.ux[i] + g.uy[i] * g.uy[i] + g.uz[i] * g.uz[i], 1.0, 1e-12);
}

// Algorithm 2: both classes ≥ 20%, 1–4 half-spaces, and the label is exactly
// the intersection of the recorded half-spaces.
void CheckAlgorithm2(const Grid& g, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const GroundTruth gt = GenerateGroundTruth(g, {}, rng);
  const double n = static_cast<double>(g.size());
  EXPECT_GE(gt.positives / n, 0.2);
  EXPECT_GE((g.size() - gt.positives) / n, 0.2);
  ASSERT_GE(gt.half_spaces.size(), 1u);
  ASSERT_LE(gt.half_spaces.size(), 4u);
  std::size_t pos = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    bool in = true;
    for (const HalfSpace& h : gt.half_spaces) {
      const bool below = h.nx * g.x[i] + h.ny * g.y[i] <= h.c;
      // Points within rounding of a line may go either way.
      if (std::fabs(h.nx * g.x[i] + h.ny * g.y[i] - h.c) < 1e-9) { in = gt.label[i]; break; }
      in = in && (below == h.s);
    }
    EXPECT_EQ(in, gt.label[i] == 1) << "sample " << i;
    pos += gt.label[i];
  }
  EXPECT_EQ(pos, gt.positives);
  // The lines pass through grid points: c·n is a grid coordinate pair.
  for (const HalfSpace& h : gt.half_spaces) {
    EXPECT_NEAR(h.nx * h.nx + h.ny * h.ny, 1.0, 1e-12);
    const double px = h.nx * h.c, py = h.ny * h.c;
    bool found = false;
    for (std::size_t i = 0; i < g.size() && !found; ++i)
      found = std::fabs(g.x[i] - px) < 1e-9 && std::fabs(g.y[i] - py) < 1e-9;
    EXPECT_TRUE(found);
  }
}

TEST(GroundTruth, Algorithm2OnPositions) {
  const Grid g = MakePositionGrid();
  for (std::uint64_t s = 1; s <= 12; ++s) CheckAlgorithm2(g, s);
}

TEST(GroundTruth, Algorithm2OnOrientationsUsesPlainThetaPhi) {
  const Grid g = MakeOrientationGrid();
  for (std::uint64_t s = 1; s <= 12; ++s) CheckAlgorithm2(g, s);
}

TEST(GroundTruth, UsesEveryNumberOfHalfSpaces) {
  const Grid g = MakePositionGrid(60);
  std::mt19937_64 rng(5);
  std::vector<int> seen(5, 0);
  for (int t = 0; t < 200; ++t) ++seen[GenerateGroundTruth(g, {}, rng).half_spaces.size()];
  for (int k = 1; k <= 4; ++k) EXPECT_GT(seen[k], 0) << k;
}

TEST(Equidistant, CellCentresSnappedToTheGrid) {
  const Grid g = MakePositionGrid();
  auto one = EquidistantLocations(g, 1);
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one->size(), 1u);
  // Centre (0, 0) lies halfway between samples 99 and 100: ties go up.
  EXPECT_EQ((*one)[0], 100u * 200 + 100);
  auto four = EquidistantLocations(g, 4);
  ASSERT_TRUE(four.ok());
  // Quadrant centres ±0.5 → samples 50 (−0.497) and 149 (+0.497).
  const std::vector<std::size_t> want = {50 * 200 + 50, 50 * 200 + 149, 149 * 200 + 50,
                                         149 * 200 + 149};
  EXPECT_EQ(*four, want);
  for (std::size_t i : *four) {
    EXPECT_NEAR(std::fabs(g.x[i]), 0.5, 1.0 / 199);
    EXPECT_NEAR(std::fabs(g.y[i]), 0.5, 1.0 / 199);
  }
  auto hundred = EquidistantLocations(g, 100);
  ASSERT_TRUE(hundred.ok());
  EXPECT_EQ(hundred->size(), 100u);
  EXPECT_NEAR(g.x[(*hundred)[0]], -0.9, 1.0 / 199);
  EXPECT_FALSE(EquidistantLocations(g, 3).ok());
  EXPECT_FALSE(EquidistantLocations(g, 0).ok());
}

TEST(Equidistant, OrientationCentres) {
  const Grid g = MakeOrientationGrid();
  auto one = EquidistantLocations(g, 1);
  ASSERT_TRUE(one.ok());
  // θ = π/2 → row 49.5 → 50; φ = π → column 100.
  EXPECT_EQ((*one)[0], 50u * 200 + 100);
}

TEST(Kernel, PositionIsAGaussianInUnitsOfTheSquare) {
  const Grid g = MakePositionGrid();
  std::vector<double> k(g.size());
  const std::size_t ref = 100 * 200 + 100;
  KernelRow(g, ref, 0.2, k.data());
  EXPECT_DOUBLE_EQ(k[ref], 1.0);
  for (std::size_t i = 0; i < g.size(); i += 331) {
    const double dx = g.x[i] - g.x[ref], dy = g.y[i] - g.y[ref];
    EXPECT_NEAR(k[i], std::exp(-(dx * dx + dy * dy) / (2 * 0.2 * 0.2)), 1e-12);
  }
}

TEST(Kernel, OrientationIsVonMisesFisherOnTheSphere) {
  const Grid g = MakeOrientationGrid();
  std::vector<double> k(g.size());
  const double sigma = 0.3;
  const std::size_t ref = 30 * 200 + 20;
  KernelRow(g, ref, sigma, k.data());
  EXPECT_DOUBLE_EQ(k[ref], 1.0);
  for (std::size_t i = 0; i < g.size(); i += 401) {
    const double dot = g.ux[i] * g.ux[ref] + g.uy[i] * g.uy[ref] + g.uz[i] * g.uz[ref];
    EXPECT_NEAR(k[i], std::exp((std::min(dot, 1.0) - 1.0) / (sigma * sigma)), 1e-12);
  }
  // Small angle α: δ ≈ exp(−α²/(2σ²)); one row step is α = π/99.
  const double a = kPi / 99;
  EXPECT_NEAR(k[ref + 200], std::exp(-a * a / (2 * sigma * sigma)), 1e-4);
  // φ wraps: columns 199 and 1 are equally far from column 0.
  KernelRow(g, 30 * 200 + 0, sigma, k.data());
  EXPECT_NEAR(k[30 * 200 + 199], k[30 * 200 + 1], 1e-12);
  // All samples at the pole are the same direction.
  KernelRow(g, 0, sigma, k.data());
  for (int c = 0; c < 200; ++c) EXPECT_NEAR(k[c], 1.0, 1e-12);
}

TEST(F1, KnownCases) {
  Confusion perfect;
  perfect.count[1][1] = 30;
  perfect.count[0][0] = 70;
  EXPECT_DOUBLE_EQ(MacroF1(perfect), 1.0);
  // Everything predicted a+ on a 50/50 truth: P = (0.5 + 0)/2, R = (1 + 0)/2.
  Confusion all_pos;
  all_pos.count[1][1] = 50;
  all_pos.count[1][0] = 50;
  EXPECT_NEAR(MacroF1(all_pos), 2 * 0.25 * 0.5 / 0.75, 1e-12);
  // Macro averaging of precision and recall, then F1 = 2PR/(P + R).
  Confusion m;
  m.count[1][1] = 30;  // TP+
  m.count[1][0] = 10;  // FP+ = FN−
  m.count[0][1] = 20;  // FN+ = FP−
  m.count[0][0] = 40;  // TP−
  const double p = 0.5 * (30.0 / 40 + 40.0 / 60), r = 0.5 * (30.0 / 50 + 40.0 / 50);
  EXPECT_NEAR(MacroF1(m), 2 * p * r / (p + r), 1e-12);
  EXPECT_NEAR(MacroF1(m), 0.704142, 1e-6);
  EXPECT_DOUBLE_EQ(MacroF1(Confusion{}), 0.0);
}

TEST(ScoreField, BinarisesWithBGreaterOrEqualD) {
  const std::vector<double> b = {0.5, 0.0, 0.2, 0.0};
  const std::vector<double> d = {0.1, 0.0, 0.3, 0.6};
  const std::vector<std::uint8_t> truth = {1, 1, 0, 0};  // b = d = 0 decides a+
  const FieldScore s = ScoreField(b.data(), d.data(), truth.data(), 4);
  EXPECT_DOUBLE_EQ(s.f1, 1.0);
  EXPECT_NEAR(s.uncertainty, (0.4 + 1.0 + 0.5 + 0.4) / 4, 1e-12);
  EXPECT_NEAR(s.conflict, (0.05 + 0.06) / 4, 1e-12);
}

// Same operations in the same order as belief::Dempster<double>; only the
// compiler's contraction into fused multiply-adds may differ (a few ulps).
TEST(Fusion, MatchesBeliefDempsterToRounding) {
  const Grid g = MakePositionGrid(40);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> U(0.0, 0.45);
  std::vector<double> b(g.size()), d(g.size()), b0, d0, k(g.size()), scratch(g.size() + 80);
  for (std::size_t i = 0; i < g.size(); ++i) { b[i] = U(rng); d[i] = U(rng); }
  b0 = b;
  d0 = d;
  for (bool positive : {true, false}) {
    b = b0;
    d = d0;
    const std::size_t ref = 17 * 40 + 5;
    FuseObservation(g, ref, 0.3, 1.0, positive, b.data(), d.data(), scratch.data());
    KernelRow(g, ref, 0.3, k.data());
    for (std::size_t i = 0; i < g.size(); ++i) {
      const belief::MassD obs = positive ? belief::MassD{k[i], 0.0} : belief::MassD{0.0, k[i]};
      const auto want = belief::Dempster(belief::MassD{b0[i], d0[i]}, obs).m;
      ASSERT_NEAR(b[i], want.b, 1e-15) << i;
      ASSERT_NEAR(d[i], want.d, 1e-15) << i;
    }
  }
}

TEST(Fusion, EqualsTheClosedFormOfSimpleSupportFunctions) {
  // Fusing positives w_k and negatives v_k gives B = 1 − Π(1 − w_k),
  // D = 1 − Π(1 − v_k), then b = B(1 − D)/(1 − BD), d = D(1 − B)/(1 − BD).
  const Grid g = MakePositionGrid(50);
  const std::size_t n = g.size();
  std::vector<double> b(n, 0.0), d(n, 0.0), k(n), scratch(n + 100);
  std::vector<double> pp(n, 1.0), pn(n, 1.0);
  const double eta = 0.8, sigma = 0.4;
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::size_t> any(0, g.size() - 1);
  for (int t = 0; t < 12; ++t) {
    const std::size_t ref = any(rng);
    const bool positive = t % 3 != 0;
    FuseObservation(g, ref, sigma, eta, positive, b.data(), d.data(), scratch.data());
    KernelRow(g, ref, sigma, k.data());
    double* prod = positive ? pp.data() : pn.data();
    for (std::size_t i = 0; i < g.size(); ++i) prod[i] *= 1.0 - eta * k[i];
  }
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double B = 1 - pp[i], D = 1 - pn[i];
    EXPECT_NEAR(b[i], B * (1 - D) / (1 - B * D), 1e-9);
    EXPECT_NEAR(d[i], D * (1 - B) / (1 - B * D), 1e-9);
  }
}

TEST(Fusion, TotalConflictKeepsTheBeliefAndNeverMakesNaN) {
  const Grid g = MakePositionGrid(20);
  std::vector<double> b(g.size(), 0.0), d(g.size(), 0.0), scratch(g.size() + 40);
  const std::size_t ref = 5 * 20 + 5;
  EXPECT_EQ(FuseObservation(g, ref, 0.2, 1.0, true, b.data(), d.data(), scratch.data()), 0u);
  EXPECT_EQ(b[ref], 1.0);
  // A contradicting certain observation at the same pose: K = 1 there.
  EXPECT_EQ(FuseObservation(g, ref, 0.2, 1.0, false, b.data(), d.data(), scratch.data()), 1u);
  EXPECT_EQ(b[ref], 1.0);
  EXPECT_EQ(d[ref], 0.0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    ASSERT_TRUE(std::isfinite(b[i]) && std::isfinite(d[i]));
    ASSERT_GE(b[i], 0.0);
    ASSERT_GE(d[i], 0.0);
    ASSERT_LE(b[i] + d[i], 1.0 + 1e-12);
  }
}

TEST(Options, ValidateRejectsBadInput) {
  Options o;
  EXPECT_TRUE(o.Validate().ok());
  o.sigmas = {0.1, -1};
  EXPECT_NE(o.Validate().message().find("sigma"), std::string::npos);
  o = {};
  o.runs = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.eta = 1.5;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.ks = {3};
  EXPECT_FALSE(o.Validate().ok());  // not a perfect square
  o = {};
  o.strategies = {selection::Strategy::kPaper};
  EXPECT_FALSE(o.Validate().ok());  // grid has no strategies
  o.experiment = Experiment::kActive;
  EXPECT_TRUE(o.Validate().ok());
  o.strategies = {selection::Strategy::kPaper, selection::Strategy::kPaper};
  EXPECT_FALSE(o.Validate().ok());
  Options bad;
  bad.runs = -2;
  EXPECT_FALSE(RunExperiment(bad).ok());
}

TEST(Names, ExperimentsRoundTrip) {
  for (Experiment e : {Experiment::kGrid, Experiment::kActive, Experiment::kOrientation})
    EXPECT_EQ(ExperimentFromString(ToString(e)), e);
  EXPECT_FALSE(ExperimentFromString("grids").has_value());
}

Options Small(Experiment e) {
  Options o;
  o.experiment = e;
  o.runs = 6;
  o.seed = 42;
  o.sigmas = {0.2};
  o.ks = e == Experiment::kGrid ? std::vector<int>{1, 4, 16} : std::vector<int>{1, 3, 6};
  if (e != Experiment::kGrid)
    o.strategies = {selection::Strategy::kPaper, selection::Strategy::kBoundary,
                    selection::Strategy::kSpread};
  return o;
}

TEST(Run, DeterministicAndIndependentOfThreads) {
  for (Experiment e : {Experiment::kGrid, Experiment::kActive, Experiment::kOrientation}) {
    Options o = Small(e);
    o.threads = 1;
    auto a = RunExperiment(o);
    auto b = RunExperiment(o);
    o.threads = 2;
    auto c = RunExperiment(o);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    EXPECT_EQ(ToCsv(*a), ToCsv(*b));
    EXPECT_EQ(ToCsv(*a), ToCsv(*c));
    o.seed = 43;
    auto other = RunExperiment(o);
    ASSERT_TRUE(other.ok());
    EXPECT_NE(ToCsv(*a), ToCsv(*other));
  }
}

TEST(Run, CsvContractAndSvg) {
  auto r = RunExperiment(Small(Experiment::kActive));
  ASSERT_TRUE(r.ok());
  const std::string csv = ToCsv(*r);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "strategy,sigma,k,runs,f1_mean,f1_std,uncertainty_mean,conflict_mean");
  EXPECT_NE(csv.find("\npaper,0.2,3,6,"), std::string::npos);
  EXPECT_NE(csv.find("\nboundary,0.2,6,6,"), std::string::npos);
  EXPECT_EQ(r->rows.size(), 9u);
  const std::string svg = ToSvg(*r);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("mean F1"), std::string::npos);
  EXPECT_NE(svg.find("boundary sigma=0.2"), std::string::npos);
  auto g = RunExperiment(Small(Experiment::kGrid));
  ASSERT_TRUE(g.ok());
  EXPECT_NE(ToCsv(*g).find("\ngrid,0.2,16,6,"), std::string::npos);
}

TEST(Run, FirstPickIsSharedByAllStrategies) {
  Options o = Small(Experiment::kActive);
  o.ks = {1};
  auto r = RunExperiment(o);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->rows.size(), 3u);
  EXPECT_EQ(r->rows[0].f1, r->rows[1].f1);
  EXPECT_EQ(r->rows[0].f1, r->rows[2].f1);
}

// kernel_aware_selection hands each run's σ to `boundary` (its kernel
// footprint variant); `paper` does not look at it.
TEST(Run, KernelAwareSelectionChangesOnlyBoundary) {
  Options o = Small(Experiment::kActive);
  o.sigmas = {0.5};
  o.strategies = {selection::Strategy::kPaper, selection::Strategy::kBoundary};
  auto aware = RunExperiment(o);
  o.kernel_aware_selection = false;
  auto plain = RunExperiment(o);
  ASSERT_TRUE(aware.ok() && plain.ok());
  const Row* pa = FindRow(*aware, "paper", 0.5, 6);
  const Row* pp = FindRow(*plain, "paper", 0.5, 6);
  const Row* ba = FindRow(*aware, "boundary", 0.5, 6);
  const Row* bp = FindRow(*plain, "boundary", 0.5, 6);
  ASSERT_TRUE(pa && pp && ba && bp);
  EXPECT_EQ(pa->f1, pp->f1);
  EXPECT_NE(ba->f1, bp->f1);
  // An explicit selection.kernel_sigma is kept when the run's σ is not passed.
  o.selection.kernel_sigma = 0.5;
  auto given = RunExperiment(o);
  ASSERT_TRUE(given.ok());
  EXPECT_EQ(FindRow(*given, "boundary", 0.5, 6)->f1, ba->f1);
}

TEST(Paired, DifferenceAndStandardError) {
  Row a, b;
  a.f1 = {0.9, 0.8, 0.7, 0.6};
  b.f1 = {0.8, 0.8, 0.6, 0.6};
  auto p = PairedDifference(a, b);
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(p->mean, 0.05, 1e-6);
  EXPECT_NEAR(p->se, std::sqrt(4 * 0.05 * 0.05 / 3) / 2, 1e-6);  // sd of {.1,0,.1,0} / √4
  b.f1.pop_back();
  EXPECT_FALSE(PairedDifference(a, b).ok());
}

// Qualitative thesis behaviour (§7.1.3): more observations help at σ = 0.2;
// σ = 0.05 leaves high uncertainty even with 100 observations.
TEST(Smoke, GridExperimentBehavesLikeTheThesis) {
  Options o;
  o.runs = 24;
  o.seed = 7;
  o.sigmas = {0.05, 0.2};
  o.ks = {1, 16, 100};
  auto r = RunExperiment(o);
  ASSERT_TRUE(r.ok());
  const Row* k1 = FindRow(*r, "grid", 0.2, 1);
  const Row* k16 = FindRow(*r, "grid", 0.2, 16);
  const Row* k100 = FindRow(*r, "grid", 0.2, 100);
  ASSERT_TRUE(k1 && k16 && k100);
  EXPECT_LT(k1->f1_mean, k16->f1_mean);
  EXPECT_LT(k16->f1_mean, k100->f1_mean);
  EXPECT_GT(k100->f1_mean, 0.9);
  EXPECT_GT(FindRow(*r, "grid", 0.05, 100)->uncertainty_mean, 0.5);
  EXPECT_LT(k100->uncertainty_mean, 0.05);
  EXPECT_GT(k1->uncertainty_mean, k100->uncertainty_mean);
}

// §7.1.4: driven observations exceed F1 0.8 after few observations, and
// F1 grows with the number of observations, for positions and orientations.
TEST(Smoke, DrivenExperimentsBehaveLikeTheThesis) {
  for (Experiment e : {Experiment::kActive, Experiment::kOrientation}) {
    Options o;
    o.experiment = e;
    o.runs = 24;
    o.seed = 9;
    o.sigmas = {0.3};
    o.ks = {1, 15};
    o.strategies = {selection::Strategy::kPaper, selection::Strategy::kBoundary};
    auto r = RunExperiment(o);
    ASSERT_TRUE(r.ok());
    for (const char* s : {"paper", "boundary"}) {
      const Row* a = FindRow(*r, s, 0.3, 1);
      const Row* b = FindRow(*r, s, 0.3, 15);
      ASSERT_TRUE(a && b);
      EXPECT_LT(a->f1_mean, b->f1_mean) << s;
      EXPECT_GT(b->f1_mean, 0.8) << s << " " << ToString(e);
      EXPECT_LT(b->uncertainty_mean, a->uncertainty_mean) << s;
    }
  }
}

}  // namespace
}  // namespace afford::evaluation::synthetic
