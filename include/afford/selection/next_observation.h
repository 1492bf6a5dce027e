// afford/selection/next_observation.h — where to validate next: choose the
// next selective observation (haptic validation pose) from a belief field
// (thesis §7.1.4, eq. 7.7, Algorithm 3; SPEC §8).
//
// The interface is generic so that the same code serves the synthetic grids
// of the §7.1 experiments and real pose samplings (`afford validate-next`):
//
//   candidates  N poses, described by their belief b[N], d[N] (u = 1 − b − d)
//               and, optionally, a point array of dimension D (row-major
//               N × D: 2-D grid positions, 3-D unit vectors for orientations,
//               or a 7-D pose with position and quaternion scaled as the
//               caller wishes). Points are only needed by strategies that
//               measure distances (`spread`).
//   observed    indices of the candidates already observed; they are never
//               chosen again (a second validation of the same pose is wasted).
//   rng         the caller's seeded generator (never a global one).
//
// SelectNext returns the chosen index and a short human-readable reason with
// the score components, e.g.
//   "paper: C = u + b·d = 1.000 (u 1.000, b 0.000, d 0.000); uniform among
//    10000 top-25% candidates (C ≥ 1.000)".
//
// Strategies (see docs/SYNTHETIC.md for the design and the measurements):
//
//   paper     Thesis eq. 7.7 / Algorithm 3: C(x) = u(x) + b(x)·d(x); choose
//             uniformly among the top 25% of poses ranked by C. Ties at the
//             cut are all included, so the vacuous belief (C = 1 everywhere)
//             gives a uniform first pick. (Algorithm 3 draws an index from
//             {0, …, ⌈0.25·N⌉}, one more than 25%; we take exactly the
//             ⌈0.25·N⌉ best, plus ties.)
//
//   boundary  Ours. Seek the decision boundary where evidence is still weak:
//               a(x) = 1 − |b − d|/(b + d)   (ambiguity; a = 1 when b = d = 0)
//               S(x) = u(x)^p · (α + (1 − α)·a(x)^γ)
//             and take the argmax (ties uniformly at random, so the vacuous
//             belief again gives a uniform first pick). a(x) is 1 where the
//             positive and negative evidence balance — the binarised decision
//             b ≥ d flips there — and 0 where only one outcome was seen; the
//             factor u^p keeps picks away from earlier observations (u ≈ 0
//             next to an η = 1 observation), and α keeps exploring
//             uncertain regions before any contradicting evidence exists.
//             Defaults α = 0.1, p = 1, γ = 2 (tuned on seed 1001, checked
//             on seed 1002; reported results use seed 1; docs/SYNTHETIC.md).
//
//             Kernel footprint (when the caller passes the kernel width
//             Options::kernel_sigma = σ > 0 and points): a wide kernel spreads
//             one observation over many poses, so the best place is not the
//             single most ambiguous pose but the one whose kernel covers the
//             most uncertain-and-ambiguous poses. Among the
//             `footprint_candidates` (64) best free candidates by S take the
//             argmax of
//               F(x) = S(x)^(1 − λ) · G(x)^λ,
//               G(x) = Σ_y S(y) · exp(−|x − y|²/(2σ²))   (λ = footprint_mix = 1),
//             y over every ⌊N/footprint_samples⌋-th candidate (2048 samples;
//             terms beyond 5σ are dropped). G also discounts poses near
//             earlier observations (S ≈ 0 there) and near the border of the
//             sampled region (part of the kernel would fall outside it).
//             The footprint is used only when the kernel is wide for the
//             sampling: when one kernel at the best pointwise candidate covers
//             at least `footprint_min_coverage` (5%) of the candidates,
//             Σ_y δ / #samples; otherwise (narrow kernels, where the decision
//             is a nearest-neighbour vote and G would only blur the boundary)
//             the plain argmax of S. When the best S is tied among ≥ 64
//             candidates (vacuous belief) the pick stays uniform among the
//             tied ones. Distances are Euclidean on the given points: use
//             [−1, 1]² coordinates or unit vectors (then the kernel
//             exp(κ(r·r' − 1)), κ = 1/σ², is exactly exp(−|r − r'|²/(2σ²))),
//             or a scaled pose in which the real kernel is ≈ exp(−|·|²/(2σ²)).
//
//   spread    Ours, geometric baseline: farthest-point sampling weighted by
//             uncertainty, S(x) = u(x) · min_k |x − x_k| over the observed
//             points x_k (Euclidean distance on the given points; with no
//             observation yet, uniform). Needs points.
//
// Complexity: O(N) per call for paper (nth_element) and boundary,
// + O(footprint_candidates · footprint_samples · D) with the kernel footprint,
// O(N·|observed|·D) for spread. No allocation when a Workspace is reused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"

namespace afford::selection {

enum class Strategy { kPaper, kBoundary, kSpread };

// "paper", "boundary", "spread" (as on the command line and in CSV files).
std::string_view ToString(Strategy s);
std::optional<Strategy> StrategyFromString(std::string_view name);
// Every strategy, paper first.
std::vector<Strategy> AllStrategies();

// Non-owning description of the candidate poses. b and d have N entries with
// b, d ≥ 0 and b + d ≤ 1 (a belief field, SPEC §4). points is empty or holds
// N·dim floats (row-major); observed indices must be < N.
struct Candidates {
  std::span<const float> b;               // (N)
  std::span<const float> d;               // (N)
  std::span<const float> points;          // (N × dim) or empty
  int dim = 0;                            // D, 0 when points is empty
  std::span<const std::size_t> observed;  // indices already observed
  std::size_t size() const { return b.size(); }
};

struct Options {
  // Default boundary (it reaches a given F1 with fewer validations,
  // docs/SYNTHETIC.md, and on a whole scene paper's top 25% by C is mostly
  // tied, irrelevant surfaces); kPaper is the thesis's rule.
  Strategy strategy = Strategy::kBoundary;
  // paper: fraction of the ranking to draw from (thesis: 25%). In (0, 1].
  double top_fraction = 0.25;
  // boundary: exploration weight α ∈ [0, 1] and uncertainty exponent p ≥ 0.
  double boundary_alpha = 0.1;
  double boundary_power = 1.0;
  // boundary: ambiguity exponent γ > 0 (a is replaced by a^γ; γ < 1 widens
  // the band around the decision boundary that attracts observations).
  double boundary_gamma = 2.0;
  // boundary: draw uniformly among this top fraction of S (0: the argmax).
  double boundary_top_fraction = 0.0;
  // boundary, kernel-aware (footprint) variant: the width σ of the kernel
  // that spreads an observation, in the units of Candidates::points (the
  // kernel is taken as exp(−|x − y|²/(2σ²)) on the points; for unit
  // direction vectors this is exactly exp(κ(r·r' − 1)) with κ = 1/σ²).
  // 0 (default): off, plain pointwise S. > 0 needs points: the choice is the
  // argmax over the `footprint_candidates` best candidates by S of
  //   F(x) = S(x)^(1 − λ) · G(x)^λ,  G(x) = Σ_y S(y)·exp(−|x − y|²/(2σ²)),
  // y over a fixed stride subsample of `footprint_samples` candidates
  // (observed ones included, their S is ≈ 0), λ = footprint_mix.
  double kernel_sigma = 0.0;
  double footprint_mix = 1.0;
  int footprint_candidates = 64;
  int footprint_samples = 2048;
  // Use the footprint only for kernels that are wide for the sampling: when
  // one kernel at the best pointwise candidate covers at least this fraction
  // of the candidates (Σ_y δ(x, y) / #samples); below it, plain S.
  double footprint_min_coverage = 0.05;
  // Build the human-readable reason string (turn off in hot loops).
  bool explain = true;
  // Says what is wrong, e.g. "top_fraction must be in (0, 1], got 0".
  Status Validate() const;
};

// Scratch memory reused between calls (avoids allocating per call).
struct Workspace {
  std::vector<float> score;   // (N)
  std::vector<float> sorted;  // (N)
  std::vector<std::uint8_t> excluded;  // (N)
  std::vector<std::size_t> pool;       // footprint candidates
};

struct Choice {
  std::size_t index = 0;    // chosen candidate
  double score = 0;         // the strategy's score at index
  double b = 0, d = 0, u = 1;  // belief at index
  std::size_t pool = 0;     // number of candidates the choice was drawn from
  std::string reason;       // one line, empty when Options::explain is false
};

// Chooses the next observation. Errors (never crashes) when b and d differ in
// length, N = 0, every candidate is observed, points are malformed, an
// observed index is out of range, or `spread` gets no points.
Result<Choice> SelectNext(const Options& options, const Candidates& candidates,
                          std::mt19937_64& rng, Workspace* workspace = nullptr);

// Score of one candidate under a strategy that scores beliefs alone
// (paper: C = u + b·d; boundary: S as above). For tests and reports.
double PaperScore(float b, float d);
double BoundaryScore(float b, float d, double alpha, double power, double gamma = 1.0);

}  // namespace afford::selection
