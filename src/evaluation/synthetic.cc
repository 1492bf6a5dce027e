#include "afford/evaluation/synthetic.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

#include "afford/belief/belief.h"
#include "afford/core/threads.h"
#include "afford/evaluation/plot.h"

namespace afford::evaluation::synthetic {

namespace {

constexpr double kPi = std::numbers::pi;

// SplitMix64 finaliser: decorrelates (seed, run, stream) into a generator seed.
std::uint64_t Mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t run, std::uint64_t stream) {
  return Mix(Mix(Mix(seed) ^ run) ^ (stream * 0x632be59bd9b4e019ULL));
}

const std::vector<double>& DefaultSigmas(Experiment e) {
  static const std::vector<double> grid = {0.05, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8};
  static const std::vector<double> active = {0.1, 0.2, 0.3, 0.5};
  return e == Experiment::kGrid ? grid : active;
}
std::vector<int> DefaultKs(Experiment e) {
  if (e == Experiment::kGrid) return {1, 4, 16, 25, 36, 49, 64, 81, 100};
  std::vector<int> k;
  for (int i = 1; i <= 15; ++i) k.push_back(i);
  return k;
}

int SquareRoot(int k) {
  int m = static_cast<int>(std::lround(std::sqrt(static_cast<double>(k))));
  return (m >= 1 && m * m == k) ? m : 0;
}

// Index of the nearest axis sample for a fractional position t ∈ [0, 1)
// measured in samples (ties to the larger index).
int Snap(double t, int n, bool periodic) {
  int i = static_cast<int>(std::floor(t + 0.5));
  if (periodic) return ((i % n) + n) % n;
  return std::clamp(i, 0, n - 1);
}

// acc ← acc ⊕ (w, 0) (kPositive) or acc ⊕ (0, w), w = scale·k[i], for i < n.
// This is belief::Dempster<double> written branch-free so that it vectorises:
// the same operations in the same order (u = 1 − b − d, the three products
// per focal element, normaliser = sum of the non-conflicting products, two
// divisions), hence the same results for valid masses up to the compiler's
// fused-multiply-add contraction (synthetic_test checks agreement to 1e-15). One addition: the accumulated u = 1 − b − d is clamped at 0,
// because once b + d rounds to just above 1 a negative u lets the normaliser
// cancel to a tiny number and the division produces masses far outside
// [0, 1] (seen at σ ≥ 0.6 with η = 1 before the clamp).
// Samples with w < kMinKernel are left unchanged; a total conflict (normaliser
// 0) keeps the accumulated belief, as belief::Dempster does.
template <bool kPositive>
unsigned FuseSpan(double* __restrict b, double* __restrict d, const double* __restrict k, double scale,
                  int n) {
  unsigned tc = 0;
  for (int i = 0; i < n; ++i) {
    const double w = scale * k[i];
    const double ob = kPositive ? w : 0.0;
    const double od = kPositive ? 0.0 : w;
    const double b1 = b[i], d1 = d[i];
    const double u1 = std::max(0.0, 1.0 - b1 - d1), u2 = 1.0 - ob - od;
    const double pb = b1 * ob + b1 * u2 + u1 * ob;
    const double pd = d1 * od + d1 * u2 + u1 * od;
    const double pu = u1 * u2;
    const double nrm = pb + pd + pu;
    const unsigned use = w >= kMinKernel ? 1u : 0u;
    const unsigned ok = nrm > 0.0 ? 1u : 0u;
    tc += use & (ok ^ 1u);
    const double safe = ok ? nrm : 1.0;
    const double nb = pb / safe, nd = pd / safe;
    b[i] = (use & ok) ? nb : b1;
    d[i] = (use & ok) ? nd : d1;
  }
  return tc;
}

unsigned FuseSpan(bool positive, double* b, double* d, const double* k, double scale, int n) {
  return positive ? FuseSpan<true>(b, d, k, scale, n) : FuseSpan<false>(b, d, k, scale, n);
}

// Position kernel factors: k_col[c] = exp(−(x_c − x_ref)²/(2σ²)), same for rows.
void PositionFactors(const Grid& g, std::size_t ref, double sigma, double* k_col, double* k_row) {
  const double inv = static_cast<double>(0.5 / (sigma * sigma));
  const double xr = g.x[ref], yr = g.y[ref];
  for (int c = 0; c < g.cols; ++c) {
    const double t = g.axis_col[c] - xr;
    k_col[c] = std::exp(-t * t * inv);
  }
  for (int r = 0; r < g.rows; ++r) {
    const double t = g.axis_row[r] - yr;
    k_row[r] = std::exp(-t * t * inv);
  }
}

void OrientationKernel(const Grid& g, std::size_t ref, double sigma, double* out) {
  const double kappa = static_cast<double>(1.0 / (sigma * sigma));
  const double rx = g.ux[ref], ry = g.uy[ref], rz = g.uz[ref];
  const std::size_t n = g.size();
  const double* ux = g.ux.data();
  const double* uy = g.uy.data();
  const double* uz = g.uz.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double dot = std::fmin(ux[i] * rx + uy[i] * ry + uz[i] * rz, 1.0);
    out[i] = std::exp(kappa * (dot - 1.0));
  }
}

}  // namespace

std::string_view ToString(Experiment e) {
  switch (e) {
    case Experiment::kGrid: return "grid";
    case Experiment::kActive: return "active";
    case Experiment::kOrientation: return "orientation";
  }
  return "?";
}

std::optional<Experiment> ExperimentFromString(std::string_view name) {
  for (Experiment e : {Experiment::kGrid, Experiment::kActive, Experiment::kOrientation})
    if (ToString(e) == name) return e;
  return std::nullopt;
}

Grid MakePositionGrid(int n) {
  Grid g;
  g.space = Space::kPosition;
  g.rows = g.cols = n;
  g.axis_col.resize(n);
  for (int i = 0; i < n; ++i) g.axis_col[i] = static_cast<double>(-1.0 + 2.0 * i / (n - 1));
  g.axis_row = g.axis_col;
  g.x.resize(static_cast<std::size_t>(n) * n);
  g.y.resize(g.x.size());
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      g.x[static_cast<std::size_t>(r) * n + c] = g.axis_col[c];
      g.y[static_cast<std::size_t>(r) * n + c] = g.axis_row[r];
    }
  return g;
}

Grid MakeOrientationGrid(int n_theta, int n_phi) {
  Grid g;
  g.space = Space::kOrientation;
  g.rows = n_theta;
  g.cols = n_phi;
  g.axis_row.resize(n_theta);
  g.axis_col.resize(n_phi);
  for (int r = 0; r < n_theta; ++r) g.axis_row[r] = static_cast<double>(kPi * r / (n_theta - 1));
  for (int c = 0; c < n_phi; ++c) g.axis_col[c] = static_cast<double>(2.0 * kPi * c / n_phi);
  const std::size_t n = static_cast<std::size_t>(n_theta) * n_phi;
  g.x.resize(n); g.y.resize(n); g.ux.resize(n); g.uy.resize(n); g.uz.resize(n);
  for (int r = 0; r < n_theta; ++r)
    for (int c = 0; c < n_phi; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * n_phi + c;
      const double th = kPi * r / (n_theta - 1), ph = 2.0 * kPi * c / n_phi;
      g.x[i] = static_cast<double>(th);
      g.y[i] = static_cast<double>(ph);
      g.ux[i] = static_cast<double>(std::sin(th) * std::cos(ph));
      g.uy[i] = static_cast<double>(std::sin(th) * std::sin(ph));
      g.uz[i] = static_cast<double>(std::cos(th));
    }
  return g;
}

Status GroundTruthOptions::Validate() const {
  if (max_half_spaces < 1) return Fail("max_half_spaces must be >= 1, got ", max_half_spaces);
  if (!(min_class_fraction >= 0.0 && min_class_fraction <= 0.5))
    return Fail("min_class_fraction must be in [0, 0.5], got ", min_class_fraction);
  return Status::Ok();
}

GroundTruth GenerateGroundTruth(const Grid& grid, const GroundTruthOptions& options,
                                std::mt19937_64& rng) {
  const std::size_t n = grid.size();
  GroundTruth gt;
  gt.label.resize(n);
  std::uniform_int_distribution<int> count(1, options.max_half_spaces);
  std::uniform_int_distribution<std::size_t> point(0, n - 1);
  std::uniform_int_distribution<int> side(0, 1);
  const double need = options.min_class_fraction * static_cast<double>(n);
  while (true) {
    ++gt.attempts;
    std::fill(gt.label.begin(), gt.label.end(), std::uint8_t{1});
    gt.half_spaces.clear();
    const int nh = count(rng);
    for (int h = 0; h < nh; ++h) {
      // r ← uniformChoice(D), redrawn when |r| = 0 (n = r/|r| undefined).
      double rx = 0, ry = 0, norm = 0;
      while (norm == 0.0) {
        const std::size_t i = point(rng);
        rx = grid.x[i];
        ry = grid.y[i];
        norm = std::hypot(rx, ry);
      }
      const bool s = side(rng) == 1;
      const double nx = rx / norm, ny = ry / norm, c = norm;
      gt.half_spaces.push_back({static_cast<double>(nx), static_cast<double>(ny),
                                static_cast<double>(c), s});
      for (std::size_t i = 0; i < n; ++i) {
        const bool below = nx * grid.x[i] + ny * grid.y[i] <= c;
        const bool keep = below ? s : !s;
        gt.label[i] = static_cast<std::uint8_t>(gt.label[i] & (keep ? 1 : 0));
      }
    }
    std::size_t pos = 0;
    for (std::size_t i = 0; i < n; ++i) pos += gt.label[i];
    const double neg = static_cast<double>(n - pos);
    if (static_cast<double>(pos) >= need && neg >= need) {
      gt.positives = pos;
      return gt;
    }
  }
}

Result<std::vector<std::size_t>> EquidistantLocations(const Grid& grid, int k) {
  const int m = SquareRoot(k);
  if (m == 0) return Fail("equidistant observations need a perfect square K >= 1, got ", k);
  const bool orient = grid.space == Space::kOrientation;
  std::vector<std::size_t> out;
  out.reserve(static_cast<std::size_t>(k));
  for (int i = 0; i < m; ++i) {      // partition row (y or θ)
    for (int j = 0; j < m; ++j) {    // partition column (x or φ)
      const double fr = (i + 0.5) / m, fc = (j + 0.5) / m;
      const int r = Snap(fr * (grid.rows - 1), grid.rows, false);
      const int c = orient ? Snap(fc * grid.cols, grid.cols, true)
                           : Snap(fc * (grid.cols - 1), grid.cols, false);
      out.push_back(static_cast<std::size_t>(r) * grid.cols + c);
    }
  }
  return out;
}

void KernelRow(const Grid& grid, std::size_t ref, double sigma, double* out) {
  if (grid.space == Space::kOrientation) {
    OrientationKernel(grid, ref, sigma, out);
    return;
  }
  std::vector<double> kc(grid.cols), kr(grid.rows);
  PositionFactors(grid, ref, sigma, kc.data(), kr.data());
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c) out[static_cast<std::size_t>(r) * grid.cols + c] = kr[r] * kc[c];
}

MacroScores Macro(const Confusion& m) {
  // count[pred][truth]; class c: TP = [c][c], FP = [c][!c], FN = [!c][c].
  MacroScores s;
  for (int c = 0; c < 2; ++c) {
    const double tp = static_cast<double>(m.count[c][c]);
    const double fp = static_cast<double>(m.count[c][1 - c]);
    const double fn = static_cast<double>(m.count[1 - c][c]);
    s.precision += (tp + fp) > 0 ? tp / (tp + fp) : 0.0;
    s.recall += (tp + fn) > 0 ? tp / (tp + fn) : 0.0;
  }
  s.precision *= 0.5;
  s.recall *= 0.5;
  s.f1 = (s.precision + s.recall) > 0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  return s;
}

double MacroF1(const Confusion& m) { return Macro(m).f1; }

std::size_t FuseObservation(const Grid& grid, std::size_t ref, double sigma, double eta,
                            bool positive, double* b, double* d, double* scratch) {
  std::size_t tc = 0;
  if (grid.space == Space::kOrientation) {
    OrientationKernel(grid, ref, sigma, scratch);
    return FuseSpan(positive, b, d, scratch, eta, static_cast<int>(grid.size()));
  }
  // Separable Gaussian: δ = k_row[r]·k_col[c]; only the rows and columns
  // whose factor reaches kMinKernel can carry evidence.
  double* kc = scratch;
  double* kr = scratch + grid.cols;
  PositionFactors(grid, ref, sigma, kc, kr);
  int c0 = 0, c1 = grid.cols;
  while (c0 < c1 && eta * kc[c0] < kMinKernel) ++c0;
  while (c1 > c0 && eta * kc[c1 - 1] < kMinKernel) --c1;
  for (int r = 0; r < grid.rows; ++r) {
    const double wr = eta * kr[r];
    if (wr < kMinKernel) continue;
    double* br = b + static_cast<std::size_t>(r) * grid.cols;
    double* dr = d + static_cast<std::size_t>(r) * grid.cols;
    tc += FuseSpan(positive, br + c0, dr + c0, kc + c0, wr, c1 - c0);
  }
  return tc;
}

FieldScore ScoreField(const double* b, const double* d, const std::uint8_t* label, std::size_t n) {
  Confusion m;
  std::uint64_t pred_pos = 0, pred_pos_true = 0, truth_pos = 0;
  double usum = 0, csum = 0;
  // Sums in double over blocks of 256 samples, blocks added in double.
  for (std::size_t i0 = 0; i0 < n; i0 += 256) {
    const std::size_t i1 = std::min(n, i0 + 256);
    unsigned pp = 0, ppt = 0, tp = 0;
    double us = 0, cs = 0;
    for (std::size_t i = i0; i < i1; ++i) {
      const unsigned p = b[i] >= d[i] ? 1u : 0u;
      const unsigned t = label[i];
      pp += p;
      ppt += p & t;
      tp += t;
      us += 1.0 - b[i] - d[i];
      cs += b[i] * d[i];
    }
    pred_pos += pp; pred_pos_true += ppt; truth_pos += tp;
    usum += us; csum += cs;
  }
  m.count[1][1] = pred_pos_true;
  m.count[1][0] = pred_pos - pred_pos_true;
  m.count[0][1] = truth_pos - pred_pos_true;
  m.count[0][0] = n - pred_pos - m.count[0][1];
  FieldScore s;
  s.f1 = MacroF1(m);
  s.uncertainty = usum / static_cast<double>(n);
  s.conflict = csum / static_cast<double>(n);
  return s;
}

Status Options::Validate() const {
  if (runs < 1) return Fail("runs must be >= 1, got ", runs);
  if (!(eta >= 0.0 && eta <= 1.0)) return Fail("eta must be in [0, 1], got ", eta);
  if (threads < 0) return Fail("threads must be >= 0, got ", threads);
  for (double s : sigmas)
    if (!(s > 0.0 && std::isfinite(s))) return Fail("sigma must be > 0, got ", s);
  for (int k : ks) {
    if (experiment == Experiment::kGrid && SquareRoot(k) == 0)
      return Fail("the grid experiment needs perfect-square K >= 1, got ", k);
    if (k < 1 || k > 10000) return Fail("K must be in [1, 10000], got ", k);
  }
  if (experiment == Experiment::kGrid && !strategies.empty())
    return Fail("strategies apply to the active and orientation experiments only");
  std::set<selection::Strategy> seen;
  for (auto s : strategies)
    if (!seen.insert(s).second) return Fail("strategy '", ToString(s), "' given twice");
  if (Status s = selection.Validate(); !s) return s;
  if (Status s = ground_truth.Validate(); !s) return s;
  return Status::Ok();
}

Result<Report> RunExperiment(const Options& opt) {
  if (Status s = opt.Validate(); !s) return s.error();
  const auto t0 = std::chrono::steady_clock::now();
  const Experiment exp = opt.experiment;
  const bool grid_exp = exp == Experiment::kGrid;
  const Grid grid = exp == Experiment::kOrientation ? MakeOrientationGrid() : MakePositionGrid();
  const std::size_t n = grid.size();
  const std::vector<double> sigmas = opt.sigmas.empty() ? DefaultSigmas(exp) : opt.sigmas;
  std::vector<int> ks = opt.ks.empty() ? DefaultKs(exp) : opt.ks;
  std::sort(ks.begin(), ks.end());
  ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
  std::vector<selection::Strategy> strategies = opt.strategies;
  if (!grid_exp && strategies.empty()) strategies = selection::AllStrategies();
  const int n_strat = grid_exp ? 1 : static_cast<int>(strategies.size());
  const int n_sigma = static_cast<int>(sigmas.size());
  const int n_k = static_cast<int>(ks.size());
  const int k_max = ks.back();
  if (!grid_exp && static_cast<std::size_t>(k_max) > n)
    return Fail("K = ", k_max, " exceeds the number of grid samples");

  // Equidistant locations per K (grid experiment).
  std::vector<std::vector<std::size_t>> locations;
  if (grid_exp)
    for (int k : ks) locations.push_back(EquidistantLocations(grid, k).value());

  // Candidate points for `spread`: 2-D coordinates on positions, unit
  // vectors on orientations.
  std::vector<float> points;
  int dim = 0;
  if (grid.space == Space::kPosition) {
    dim = 2;
    points.resize(2 * n);
    for (std::size_t i = 0; i < n; ++i) { points[2 * i] = grid.x[i]; points[2 * i + 1] = grid.y[i]; }
  } else {
    dim = 3;
    points.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      points[3 * i] = grid.ux[i]; points[3 * i + 1] = grid.uy[i]; points[3 * i + 2] = grid.uz[i];
    }
  }

  // Per-run results: [run][strategy][sigma][k] × {f1, u, conflict}.
  const std::size_t per_run = static_cast<std::size_t>(n_strat) * n_sigma * n_k;
  std::vector<double> res(static_cast<std::size_t>(opt.runs) * per_run * 3);
  auto slot = [&](int run, int st, int si, int ki) -> double* {
    return &res[((static_cast<std::size_t>(run) * n_strat + st) * n_sigma * n_k +
                 static_cast<std::size_t>(si) * n_k + ki) * 3];
  };
  std::atomic<int> done{0};
  std::atomic<std::size_t> total_conflicts{0};
  const double eta = static_cast<double>(opt.eta);
  const int threads = ResolveThreads(opt.threads);
  std::string failure;

#pragma omp parallel num_threads(threads)
  {
    // Per-thread workspace, allocated once.
    std::vector<double> b(n), d(n), scratch(n + grid.rows + grid.cols);
    std::vector<float> fb(n), fd(n);  // float copy of the field for selection
    std::vector<std::size_t> observed;
    observed.reserve(static_cast<std::size_t>(k_max));
    selection::Workspace ws;
    std::size_t tc = 0;
#pragma omp for schedule(dynamic, 1)
    for (int run = 0; run < opt.runs; ++run) {
      std::mt19937_64 gt_rng(StreamSeed(opt.seed, static_cast<std::uint64_t>(run), 0));
      const GroundTruth gt = GenerateGroundTruth(grid, opt.ground_truth, gt_rng);
      const std::uint8_t* label = gt.label.data();
      for (int si = 0; si < n_sigma; ++si) {
        const double sigma = sigmas[si];
        if (grid_exp) {
          for (int ki = 0; ki < n_k; ++ki) {
            std::fill(b.begin(), b.end(), 0.0);
            std::fill(d.begin(), d.end(), 0.0);
            for (std::size_t ref : locations[ki])
              tc += FuseObservation(grid, ref, sigma, eta, label[ref] != 0, b.data(), d.data(),
                                    scratch.data());
            const FieldScore s = ScoreField(b.data(), d.data(), label, n);
            double* o = slot(run, 0, si, ki);
            o[0] = s.f1; o[1] = s.uncertainty; o[2] = s.conflict;
          }
          continue;
        }
        for (int st = 0; st < n_strat; ++st) {
          // Same selection stream for every strategy: identical first pick.
          std::mt19937_64 sel_rng(StreamSeed(opt.seed, static_cast<std::uint64_t>(run),
                                             1 + static_cast<std::uint64_t>(si)));
          selection::Options so = opt.selection;
          so.strategy = strategies[st];
          so.explain = false;
          // The real caller knows the kernel width too (SPEC §8): hand it to
          // the kernel-aware boundary variant unless disabled.
          if (opt.kernel_aware_selection) so.kernel_sigma = sigma;
          std::fill(b.begin(), b.end(), 0.0);
          std::fill(d.begin(), d.end(), 0.0);
          observed.clear();
          int ki = 0;
          for (int k = 1; k <= k_max; ++k) {
            selection::Candidates cand;
            for (std::size_t i = 0; i < n; ++i) {
              fb[i] = static_cast<float>(b[i]);
              fd[i] = static_cast<float>(d[i]);
            }
            cand.b = fb;
            cand.d = fd;
            cand.points = points;
            cand.dim = dim;
            cand.observed = observed;
            auto choice = selection::SelectNext(so, cand, sel_rng, &ws);
            if (!choice) {
#pragma omp critical(synthetic_failure)
              failure = choice.message();
              break;
            }
            const std::size_t ref = choice->index;
            observed.push_back(ref);
            tc += FuseObservation(grid, ref, sigma, eta, label[ref] != 0, b.data(), d.data(),
                                  scratch.data());
            if (k == ks[ki]) {
              const FieldScore s = ScoreField(b.data(), d.data(), label, n);
              double* o = slot(run, st, si, ki);
              o[0] = s.f1; o[1] = s.uncertainty; o[2] = s.conflict;
              if (++ki == n_k) break;
            }
          }
        }
      }
      const int finished = ++done;
      if (opt.progress) {
#pragma omp critical(synthetic_progress)
        opt.progress(finished, opt.runs);
      }
    }
    total_conflicts += tc;
  }
  if (!failure.empty()) return Fail(failure);

  // Reduce in run order (independent of scheduling).
  Report rep;
  rep.experiment = exp;
  rep.seed = opt.seed;
  rep.eta = opt.eta;
  rep.total_conflicts = total_conflicts.load();
  for (int st = 0; st < n_strat; ++st)
    for (int si = 0; si < n_sigma; ++si)
      for (int ki = 0; ki < n_k; ++ki) {
        Row row;
        row.strategy = grid_exp ? "grid" : std::string(selection::ToString(strategies[st]));
        row.sigma = sigmas[si];
        row.k = ks[ki];
        row.runs = opt.runs;
        row.f1.resize(opt.runs);
        double f = 0, u = 0, c = 0;
        for (int run = 0; run < opt.runs; ++run) {
          const double* o = slot(run, st, si, ki);
          row.f1[run] = static_cast<double>(o[0]);
          f += o[0]; u += o[1]; c += o[2];
        }
        row.f1_mean = f / opt.runs;
        row.uncertainty_mean = u / opt.runs;
        row.conflict_mean = c / opt.runs;
        double ss = 0;
        for (int run = 0; run < opt.runs; ++run) {
          const double t = slot(run, st, si, ki)[0] - row.f1_mean;
          ss += t * t;
        }
        row.f1_std = opt.runs > 1 ? std::sqrt(ss / (opt.runs - 1)) : 0.0;
        rep.rows.push_back(std::move(row));
      }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

std::string ToCsv(const Report& report) {
  std::string s = "strategy,sigma,k,runs,f1_mean,f1_std,uncertainty_mean,conflict_mean\n";
  char buf[256];
  for (const Row& r : report.rows) {
    std::snprintf(buf, sizeof buf, "%s,%g,%d,%d,%.6f,%.6f,%.6f,%.6f\n", r.strategy.c_str(), r.sigma,
                  r.k, r.runs, r.f1_mean, r.f1_std, r.uncertainty_mean, r.conflict_mean);
    s += buf;
  }
  return s;
}

Result<Paired> PairedDifference(const Row& a, const Row& b) {
  if (a.f1.size() != b.f1.size() || a.f1.empty())
    return Fail("paired difference needs rows over the same runs (", a.f1.size(), " vs ",
                b.f1.size(), ")");
  const std::size_t n = a.f1.size();
  double m = 0;
  for (std::size_t i = 0; i < n; ++i) m += static_cast<double>(a.f1[i]) - b.f1[i];
  m /= static_cast<double>(n);
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(a.f1[i]) - b.f1[i] - m;
    ss += t * t;
  }
  Paired p;
  p.mean = m;
  p.n = static_cast<int>(n);
  p.se = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1)) / std::sqrt(static_cast<double>(n)) : 0.0;
  return p;
}

const Row* FindRow(const Report& report, std::string_view strategy, double sigma, int k) {
  for (const Row& r : report.rows)
    if (r.strategy == strategy && std::fabs(r.sigma - sigma) < 1e-12 && r.k == k) return &r;
  return nullptr;
}

// ---------------------------------------------------------------------------
// SVG plot
// ---------------------------------------------------------------------------

std::string ToSvg(const Report& report) {
  // Series = (strategy, σ) in row order; colour by σ, dash by strategy.
  std::vector<std::string> strategies;
  std::vector<double> sigmas;
  double c_max = 0;
  plot::Figure fig;
  const auto label = [](const Row& r) {
    char b[96];
    std::snprintf(b, sizeof b, "%s sigma=%g", r.strategy.c_str(), r.sigma);
    return std::string(b);
  };
  for (const Row& r : report.rows) {
    if (fig.series.empty() || fig.series.back().label != label(r)) {
      if (std::find(strategies.begin(), strategies.end(), r.strategy) == strategies.end())
        strategies.push_back(r.strategy);
      if (std::find(sigmas.begin(), sigmas.end(), r.sigma) == sigmas.end()) sigmas.push_back(r.sigma);
      plot::Series se;
      se.label = label(r);
      se.color = static_cast<int>(std::find(sigmas.begin(), sigmas.end(), r.sigma) - sigmas.begin());
      se.dash = static_cast<int>(std::find(strategies.begin(), strategies.end(), r.strategy) - strategies.begin());
      se.y.resize(3);
      fig.series.push_back(std::move(se));
    }
    plot::Series& se = fig.series.back();
    se.x.push_back(r.k);
    se.y[0].push_back(r.f1_mean);
    se.y[1].push_back(r.uncertainty_mean);
    se.y[2].push_back(r.conflict_mean);
    c_max = std::max(c_max, r.conflict_mean);
  }
  const char* title = report.experiment == Experiment::kGrid ? "equidistant observations, positions"
                      : report.experiment == Experiment::kActive
                          ? "selected observations, positions"
                          : "selected observations, orientations";
  char buf[256];
  std::snprintf(buf, sizeof buf, "afford eval synthetic --exp %s: %s (%d runs, seed %llu, eta %g)",
                std::string(ToString(report.experiment)).c_str(), title,
                report.rows.empty() ? 0 : report.rows[0].runs,
                static_cast<unsigned long long>(report.seed), report.eta);
  fig.title = buf;
  fig.x_label = "number of observations K";
  fig.panels = {{"mean F1", 1.0}, {"mean uncertainty u", 1.0}, {"mean conflict b*d", plot::RoundTop(c_max, 0.05)}};
  return plot::ToSvg(fig);
}

}  // namespace afford::evaluation::synthetic
