// afford/evaluation/synthetic.h — the synthetic evaluation of evidence fusion
// (thesis §7.1, Algorithm 2; SPEC §8): random convex ground-truth affordances
// on a 2-D grid, selective observations spread by a kernel and fused with
// Dempster's rule, binarised and scored with the macro-averaged F1.
//
// Definition spaces (N = rows × cols samples, index = row·cols + col):
//   positions     200 × 200 grid on [−1, 1]²: x = −1 + 2·col/199 (col ↔ x),
//                 y = −1 + 2·row/199 (row ↔ y); both ends included.
//   orientations  100 × 200 grid on (θ, φ) ∈ [0, π] × [0, 2π):
//                 θ = π·row/99 (both poles included), φ = 2π·col/200.
//
// Ground truth (Algorithm 2): g ≡ 1; draw N_h ∈ {1..4} uniformly; for each
// half-space draw a grid point r uniformly (its plain 2-D coordinates (x, y)
// or (θ, φ); points with |r| = 0 are redrawn), s ∈ {0, 1}, n = r/|r|,
// c = |r|, and set g_x ← g_x ∧ (s if n·x ≤ c else 1 − s). Reject and redraw
// unless both classes cover ≥ 20% of the grid.
//
// Kernel (SPEC §4, §8), maximum 1 at the reference:
//   positions     δ = exp(−|x − x_ref|² / (2σ²)), σ in units of [−1, 1]²
//   orientations  δ = exp(κ(r·r_ref − 1)), κ = 1/σ², r the unit vector
//                 (sinθ cosφ, sinθ sinφ, cosθ); ≈ exp(−α²/(2σ²)) for a
//                 small angle α between the two directions.
// Weights η·δ below kMinKernel are treated as 0 (no evidence, the sample is
// left unchanged), which keeps the fusion out of denormal arithmetic; this
// only matters more than ≈ 11.7σ from every observation.
//
// Observation at grid index x_ref: outcome (b0, d0) = (1, 0) where g = 1,
// else (0, 1); spread as b = η·δ·b0, d = η·δ·d0; fused into the field with
// Dempster's rule (belief::Dempster<double> in a vectorised loop; normaliser
// = sum of the non-conflicting products; the accumulated u = 1 − b − d is
// clamped at 0 so that rounding cannot make the normaliser cancel). Fields
// are double, b[N] and d[N]. A total conflict keeps the accumulated belief.
// Binarisation: a+ where b ≥ d (exact comparison; E(a+) ≥ ½ ⇔ b ≥ d).
//
// Macro-averaged F1 (thesis eq. 7.4–7.6 with the typo fixed):
//   P = ½(TP+/(TP+ + FP+) + TP−/(TP− + FP−)),
//   R = ½(TP+/(TP+ + FN+) + TP−/(TP− + FN−)),   F1 = 2PR/(P + R).
// A class that is never predicted contributes precision 0 (its ratio is 0/0);
// F1 = 0 when P + R = 0.
//
// Experiments (400 runs each by default; each run draws one ground truth):
//   grid         positions; σ ∈ {0.05, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8};
//                K ∈ {1, 4, 16, 25, 36, 49, 64, 81, 100} observations at the
//                cell centres of a √K × √K partition, snapped to the nearest
//                grid point (ties to the larger index); every K is fused from
//                scratch on the run's ground truth.
//   active       positions; σ ∈ {0.1, 0.2, 0.3, 0.5}; K = 1…15 observations
//                chosen one by one by each selection strategy; the first pick
//                is uniform (vacuous belief) and identical for all strategies.
//   orientation  as active on the orientation grid.
// All strategies and σ of one run see the same ground truth (paired runs).
//
// Determinism: run r uses generators seeded from (seed, r) only, results are
// stored per run and reduced in run order, so the output does not depend on
// the number of threads or their scheduling. Parallel over runs (OpenMP).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/selection/next_observation.h"

namespace afford::evaluation::synthetic {

inline constexpr double kMinKernel = 1e-30;

enum class Experiment { kGrid, kActive, kOrientation };
std::string_view ToString(Experiment e);  // "grid", "active", "orientation"
std::optional<Experiment> ExperimentFromString(std::string_view name);

enum class Space { kPosition, kOrientation };

// A discretised 2-D definition space (structure of arrays).
struct Grid {
  Space space = Space::kPosition;
  int rows = 0, cols = 0;
  std::vector<double> x, y;       // (N) plain 2-D coordinates: (x, y) or (θ, φ)
  std::vector<double> ux, uy, uz; // (N) unit direction, orientation grids only
  std::vector<double> axis_col;   // (cols) coordinate along a row: x or φ
  std::vector<double> axis_row;   // (rows) coordinate along a column: y or θ
  std::size_t size() const { return x.size(); }
};
Grid MakePositionGrid(int n = 200);
Grid MakeOrientationGrid(int n_theta = 100, int n_phi = 200);

// One half-space of Algorithm 2: keeps (n·x ≤ c) == s.
struct HalfSpace {
  double nx = 0, ny = 0, c = 0;
  bool s = true;
};
struct GroundTruthOptions {
  int max_half_spaces = 4;          // thesis: 4
  double min_class_fraction = 0.2;  // both classes must cover at least this
  Status Validate() const;
};
struct GroundTruth {
  std::vector<std::uint8_t> label;   // (N) 1 = affordance exists
  std::vector<HalfSpace> half_spaces;
  std::size_t positives = 0;         // number of samples with label 1
  int attempts = 0;                  // draws until accepted (≥ 1)
};
GroundTruth GenerateGroundTruth(const Grid& grid, const GroundTruthOptions& options,
                                std::mt19937_64& rng);

// Indices of the K equidistant observation locations; K must be a perfect
// square ≥ 1 (error otherwise). Order: row-major over the partition cells.
Result<std::vector<std::size_t>> EquidistantLocations(const Grid& grid, int k);

// δ(x_ref, x) for every sample x (see the kernel above); out has N entries.
void KernelRow(const Grid& grid, std::size_t ref, double sigma, double* out);

// Counts of (predicted, true) pairs: count[pred][truth], 1 = a+.
struct Confusion {
  std::uint64_t count[2][2] = {{0, 0}, {0, 0}};
};
struct MacroScores {
  double precision = 0, recall = 0, f1 = 0;  // P, R, 2PR/(P+R) as above
};
MacroScores Macro(const Confusion& c);
double MacroF1(const Confusion& c);  // Macro(c).f1

// acc ← acc ⊕ ω for one observation at ref with outcome `positive` and
// certainty eta (weights η·δ < kMinKernel skip the sample). b, d have N
// entries; kernel_scratch needs N + rows + cols. Returns the number of
// total-conflict samples (K = 1; the accumulated belief is kept there).
std::size_t FuseObservation(const Grid& grid, std::size_t ref, double sigma, double eta,
                            bool positive, double* b, double* d, double* kernel_scratch);

// Scores the field against the ground truth: macro F1 of the decision b ≥ d,
// mean uncertainty and mean conflict b·d over the grid.
struct FieldScore {
  double f1 = 0, uncertainty = 0, conflict = 0;
};
FieldScore ScoreField(const double* b, const double* d, const std::uint8_t* label, std::size_t n);

struct Options {
  Experiment experiment = Experiment::kGrid;
  std::vector<double> sigmas;  // empty: the experiment's default list
  std::vector<int> ks;         // empty: grid {1,4,16,...,100}; active 1..15 (max used)
  std::vector<selection::Strategy> strategies;  // empty: all (active/orientation)
  selection::Options selection;  // strategy field is overwritten per strategy
  // Set selection.kernel_sigma to each run's σ (the kernel width, in the
  // units of the candidate points: [−1, 1]² on positions, chordal distance
  // of unit vectors on orientations), which turns on the kernel-aware
  // (footprint) variant of `boundary`. false: selection.kernel_sigma as given.
  bool kernel_aware_selection = true;
  int runs = 400;
  std::uint64_t seed = 1;
  double eta = 1.0;   // observation certainty η ∈ [0, 1]
  int threads = 0;    // 0: OpenMP default
  GroundTruthOptions ground_truth;
  // Called with (finished runs, total runs) after each run, from the worker
  // threads but never concurrently (inside a critical section); may be empty.
  std::function<void(int, int)> progress;
  Status Validate() const;  // e.g. "sigma must be > 0, got -1"
};

// One line of the result table (one strategy × σ × K).
struct Row {
  std::string strategy;  // "grid" for the grid experiment, else the strategy name
  double sigma = 0;
  int k = 0;
  int runs = 0;
  double f1_mean = 0, f1_std = 0, uncertainty_mean = 0, conflict_mean = 0;
  std::vector<double> f1;  // (runs) per-run F1, run order (for paired statistics)
};

struct Report {
  Experiment experiment = Experiment::kGrid;
  std::vector<Row> rows;  // ordered by strategy, σ, K
  std::uint64_t seed = 0;
  double eta = 1;
  std::size_t total_conflicts = 0;  // K = 1 events over all fusions
  double seconds = 0;               // wall time of RunExperiment
};

Result<Report> RunExperiment(const Options& options);

// Exactly: header "strategy,sigma,k,runs,f1_mean,f1_std,uncertainty_mean,conflict_mean"
// then one line per row.
std::string ToCsv(const Report& report);
// Three panels (mean F1, mean uncertainty, mean conflict over K), one curve
// per strategy × σ, axes and legend; a self-contained SVG document.
std::string ToSvg(const Report& report);

// Paired comparison of two rows over the same runs: mean of a.f1 − b.f1 and
// its standard error sd/√n. Error when the rows have different run counts.
struct Paired {
  double mean = 0, se = 0;
  int n = 0;
};
Result<Paired> PairedDifference(const Row& a, const Row& b);

// Finds a row; nullptr when absent.
const Row* FindRow(const Report& report, std::string_view strategy, double sigma, int k);

}  // namespace afford::evaluation::synthetic
