#include "afford/selection/next_observation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace afford::selection {

std::string_view ToString(Strategy s) {
  switch (s) {
    case Strategy::kPaper: return "paper";
    case Strategy::kBoundary: return "boundary";
    case Strategy::kSpread: return "spread";
  }
  return "?";
}

std::optional<Strategy> StrategyFromString(std::string_view name) {
  for (Strategy s : AllStrategies())
    if (ToString(s) == name) return s;
  return std::nullopt;
}

std::vector<Strategy> AllStrategies() {
  return {Strategy::kPaper, Strategy::kBoundary, Strategy::kSpread};
}

Status Options::Validate() const {
  if (!(top_fraction > 0.0 && top_fraction <= 1.0))
    return Fail("top_fraction must be in (0, 1], got ", top_fraction);
  if (!(boundary_alpha >= 0.0 && boundary_alpha <= 1.0))
    return Fail("boundary_alpha must be in [0, 1], got ", boundary_alpha);
  if (!(boundary_power >= 0.0 && std::isfinite(boundary_power)))
    return Fail("boundary_power must be finite and >= 0, got ", boundary_power);
  if (!(boundary_top_fraction >= 0.0 && boundary_top_fraction <= 1.0))
    return Fail("boundary_top_fraction must be in [0, 1], got ", boundary_top_fraction);
  if (!(boundary_gamma > 0.0 && std::isfinite(boundary_gamma)))
    return Fail("boundary_gamma must be finite and > 0, got ", boundary_gamma);
  if (!(kernel_sigma >= 0.0 && std::isfinite(kernel_sigma)))
    return Fail("kernel_sigma must be finite and >= 0, got ", kernel_sigma);
  if (!(footprint_min_coverage >= 0.0 && footprint_min_coverage <= 1.0))
    return Fail("footprint_min_coverage must be in [0, 1], got ", footprint_min_coverage);
  if (!(footprint_mix >= 0.0 && footprint_mix <= 1.0))
    return Fail("footprint_mix must be in [0, 1], got ", footprint_mix);
  if (footprint_candidates < 1)
    return Fail("footprint_candidates must be >= 1, got ", footprint_candidates);
  if (footprint_samples < 1)
    return Fail("footprint_samples must be >= 1, got ", footprint_samples);
  return Status::Ok();
}

double PaperScore(float b, float d) {
  const float u = 1.0f - b - d;
  return static_cast<double>(u + b * d);
}

namespace {

// a(x) = 1 − |b − d|/(b + d), 1 when there is no evidence at all.
inline float Ambiguity(float b, float d) {
  const float s = b + d;
  return s > 0.0f ? 1.0f - std::fabs(b - d) / s : 1.0f;
}

inline float BoundaryScoreF(float b, float d, float alpha, float power, float q) {
  const float u = std::max(0.0f, 1.0f - b - d);
  const float up = power == 1.0f ? u : std::pow(u, power);
  const float a = Ambiguity(b, d);
  const float ag = q == 1.0f ? a : std::pow(a, q);
  return up * (alpha + (1.0f - alpha) * ag);
}

Status CheckCandidates(const Candidates& c) {
  if (c.b.size() != c.d.size())
    return Fail("candidates: b has ", c.b.size(), " entries but d has ", c.d.size());
  if (c.b.empty()) return Fail("candidates: no candidate poses");
  if (!c.points.empty()) {
    if (c.dim <= 0) return Fail("candidates: points given but dim = ", c.dim);
    if (c.points.size() != c.b.size() * static_cast<std::size_t>(c.dim))
      return Fail("candidates: points has ", c.points.size(), " floats, expected N*dim = ",
                  c.b.size() * static_cast<std::size_t>(c.dim));
  }
  for (std::size_t i : c.observed)
    if (i >= c.b.size())
      return Fail("candidates: observed index ", i, " out of range (N = ", c.b.size(), ")");
  return Status::Ok();
}

// The m-th largest score among free candidates, m = ⌈fraction · free⌉ (≥ 1):
// everything at or above it forms the top fraction.
float TopFractionThreshold(const float* score, Workspace& ws, std::size_t n, std::size_t free,
                           double fraction) {
  const std::size_t m =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(free))));
  ws.sorted.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (!ws.excluded[i]) ws.sorted.push_back(score[i]);
  std::nth_element(ws.sorted.begin(), ws.sorted.begin() + (m - 1), ws.sorted.end(), std::greater<float>());
  return ws.sorted[m - 1];
}

// Uniform choice among the indices i with score[i] >= threshold and not
// excluded; returns the pool size through *pool.
std::size_t DrawAtLeast(const std::vector<float>& score, const std::vector<std::uint8_t>& excluded,
                        float threshold, std::mt19937_64& rng, std::size_t* pool) {
  const std::size_t n = score.size();
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) count += (!excluded[i] && score[i] >= threshold) ? 1 : 0;
  *pool = count;
  std::uniform_int_distribution<std::size_t> pick(0, count - 1);
  std::size_t r = pick(rng);
  for (std::size_t i = 0; i < n; ++i) {
    if (excluded[i] || !(score[i] >= threshold)) continue;
    if (r == 0) return i;
    --r;
  }
  return n - 1;  // unreachable: count > 0
}

std::string Fmt(const char* fmt, double a, double b = 0, double c = 0, double d = 0,
                double e = 0, double f = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d, e, f);
  return buf;
}

// Footprint variant of `boundary`: ws.score holds S for all N candidates.
// Pool = the m best free candidates by S (ties broken by index); eval set =
// every stride-th candidate; returns argmax of S^(1−λ)·G^λ over the pool
// (ties: first in pool order, i.e. highest S then lowest index).
std::size_t FootprintChoice(const Options& o, const Candidates& c, Workspace& ws,
                            std::size_t free, std::mt19937_64& rng, std::size_t* pool_size,
                            double* g_out) {
  const std::size_t n = c.size();
  const float* score = ws.score.data();
  const std::size_t m = std::min<std::size_t>(free, static_cast<std::size_t>(o.footprint_candidates));
  ws.pool.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (!ws.excluded[i]) ws.pool.push_back(i);
  auto better = [&](std::size_t a, std::size_t b) {
    return score[a] > score[b] || (score[a] == score[b] && a < b);
  };
  if (m < ws.pool.size()) {
    std::nth_element(ws.pool.begin(), ws.pool.begin() + (m - 1), ws.pool.end(), better);
    ws.pool.resize(m);
  }
  std::sort(ws.pool.begin(), ws.pool.end(), better);
  // If the best S is tied among more than m candidates (vacuous belief),
  // keep the pick uniform: draw among all tied ones, as plain `boundary`.
  const float top = score[ws.pool.front()];
  std::size_t tied = 0;
  for (std::size_t i = 0; i < n; ++i) tied += (!ws.excluded[i] && score[i] >= top) ? 1 : 0;
  if (tied >= m) {
    *g_out = -1;
    return DrawAtLeast(ws.score, ws.excluded, top, rng, pool_size);
  }
  *pool_size = m;
  const std::size_t stride =
      std::max<std::size_t>(1, n / static_cast<std::size_t>(o.footprint_samples));
  const int dim = c.dim;
  const float* p = c.points.data();
  const float inv = static_cast<float>(1.0 / (2.0 * o.kernel_sigma * o.kernel_sigma));
  const float cutoff = 12.5f;  // beyond 5σ: exp(−12.5) ≈ 4e-6, negligible
  const double lambda = o.footprint_mix;
  // Coverage of one kernel at the best pointwise candidate.
  {
    const float* x = p + ws.pool.front() * dim;
    double mass = 0;
    std::size_t count = 0;
    for (std::size_t y = 0; y < n; y += stride, ++count) {
      const float* py = p + y * dim;
      float s2 = 0;
      for (int j = 0; j < dim; ++j) {
        const float t = x[j] - py[j];
        s2 += t * t;
      }
      const float e = s2 * inv;
      if (e < cutoff) mass += std::exp(-e);
    }
    if (mass < o.footprint_min_coverage * static_cast<double>(count)) {
      *g_out = -1;
      return DrawAtLeast(ws.score, ws.excluded, top, rng, pool_size);
    }
  }
  double best = -1;
  std::size_t best_i = ws.pool.front();
  double best_g = 0;
  for (std::size_t ci : ws.pool) {
    const float* x = p + ci * dim;
    double g = 0;
    for (std::size_t y = 0; y < n; y += stride) {
      const float* py = p + y * dim;
      float s2 = 0;
      for (int j = 0; j < dim; ++j) {
        const float t = x[j] - py[j];
        s2 += t * t;
      }
      const float e = s2 * inv;
      if (e < cutoff) {
        g += static_cast<double>(score[y]) * std::exp(-e);
      }
    }
    const double f = std::pow(static_cast<double>(score[ci]), 1.0 - lambda) * std::pow(g, lambda);
    if (f > best) { best = f; best_i = ci; best_g = g; }
  }
  *g_out = best_g;
  return best_i;
}

}  // namespace

double BoundaryScore(float b, float d, double alpha, double power, double gamma) {
  return BoundaryScoreF(b, d, static_cast<float>(alpha), static_cast<float>(power),
                        static_cast<float>(gamma));
}

Result<Choice> SelectNext(const Options& options, const Candidates& c, std::mt19937_64& rng,
                          Workspace* workspace) {
  if (Status s = options.Validate(); !s) return s.error();
  if (Status s = CheckCandidates(c); !s) return s.error();
  if (options.strategy == Strategy::kSpread && c.points.empty())
    return Fail("strategy 'spread' needs candidate points");
  if (options.strategy == Strategy::kBoundary && options.kernel_sigma > 0 && c.points.empty())
    return Fail("strategy 'boundary' with kernel_sigma > 0 needs candidate points");

  Workspace local;
  Workspace& ws = workspace ? *workspace : local;
  const std::size_t n = c.size();
  ws.score.resize(n);
  ws.excluded.assign(n, 0);
  std::size_t n_excluded = 0;
  for (std::size_t i : c.observed) {
    n_excluded += ws.excluded[i] ? 0 : 1;
    ws.excluded[i] = 1;
  }
  if (n_excluded >= n) return Fail("candidates: every candidate pose is already observed");
  const std::size_t free = n - n_excluded;
  const float* b = c.b.data();
  const float* d = c.d.data();
  float* score = ws.score.data();

  Choice out;
  float threshold = 0;
  double footprint = -1;  // G at the choice (footprint variant only)
  switch (options.strategy) {
    case Strategy::kPaper: {
      // C = u + b·d; threshold = the m-th largest C among free candidates.
      for (std::size_t i = 0; i < n; ++i) score[i] = (1.0f - b[i] - d[i]) + b[i] * d[i];
      threshold = TopFractionThreshold(score, ws, n, free, options.top_fraction);
      out.index = DrawAtLeast(ws.score, ws.excluded, threshold, rng, &out.pool);
      break;
    }
    case Strategy::kBoundary: {
      const float alpha = static_cast<float>(options.boundary_alpha);
      const float power = static_cast<float>(options.boundary_power);
      const float q = static_cast<float>(options.boundary_gamma);
      float best = -1.0f;
      for (std::size_t i = 0; i < n; ++i) {
        score[i] = BoundaryScoreF(b[i], d[i], alpha, power, q);
        if (!ws.excluded[i] && score[i] > best) best = score[i];
      }
      threshold = best;
      if (options.kernel_sigma > 0.0) {
        out.index = FootprintChoice(options, c, ws, free, rng, &out.pool, &footprint);
        break;
      }
      if (options.boundary_top_fraction > 0.0) {
        threshold = TopFractionThreshold(score, ws, n, free, options.boundary_top_fraction);
      }
      out.index = DrawAtLeast(ws.score, ws.excluded, threshold, rng, &out.pool);
      break;
    }
    case Strategy::kSpread: {
      const int dim = c.dim;
      const float* p = c.points.data();
      float best = -1.0f;
      for (std::size_t i = 0; i < n; ++i) {
        float dmin = c.observed.empty() ? 1.0f : std::numeric_limits<float>::infinity();
        for (std::size_t k : c.observed) {
          float s2 = 0;
          for (int j = 0; j < dim; ++j) {
            const float t = p[i * dim + j] - p[k * dim + j];
            s2 += t * t;
          }
          dmin = std::min(dmin, s2);
        }
        const float u = std::max(0.0f, 1.0f - b[i] - d[i]);
        score[i] = u * std::sqrt(dmin);
        if (!ws.excluded[i] && score[i] > best) best = score[i];
      }
      threshold = best;
      out.index = DrawAtLeast(ws.score, ws.excluded, threshold, rng, &out.pool);
      break;
    }
  }
  const std::size_t i = out.index;
  out.score = score[i];
  out.b = b[i];
  out.d = d[i];
  out.u = 1.0 - out.b - out.d;
  if (options.explain) {
    std::string s(ToString(options.strategy));
    switch (options.strategy) {
      case Strategy::kPaper:
        s += Fmt(": C = u + b*d = %.3f (u %.3f, b %.3f, d %.3f); uniform among ", out.score,
                 out.u, out.b, out.d);
        s += std::to_string(out.pool) + Fmt(" top-%.0f%% candidates (C >= %.3f)",
                                            100.0 * options.top_fraction, threshold);
        break;
      case Strategy::kBoundary: {
        const double a = Ambiguity(b[i], d[i]);
        s += Fmt(": S = u^%.2g*(%.2g + (1-%.2g)*a) = %.3f (u %.3f, ambiguity a %.3f", options.boundary_power,
                 options.boundary_alpha, options.boundary_alpha, out.score, out.u, a);
        s += Fmt(", b %.3f, d %.3f); ", out.b, out.d);
        if (footprint >= 0)
          s += Fmt("kernel footprint G = %.3f (sigma %.3g, mix %.2g); best of the ", footprint,
                   options.kernel_sigma, options.footprint_mix) +
               std::to_string(out.pool) + " best by S of " + std::to_string(free);
        else
          s += "best of " + std::to_string(free) + " (" + std::to_string(out.pool) + " tied)";
        break;
      }
      case Strategy::kSpread:
        s += Fmt(": S = u*dist = %.3f (u %.3f, b %.3f, d %.3f, distance to nearest observation %.3f)",
                 out.score, out.u, out.b, out.d, out.u > 0 ? out.score / out.u : 0.0);
        s += "; best of " + std::to_string(free) + " (" + std::to_string(out.pool) + " tied)";
        break;
    }
    out.reason = std::move(s);
  }
  return out;
}

}  // namespace afford::selection
