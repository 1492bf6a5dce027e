// afford/belief/belief.h — Dempster–Shafer belief on the binary frame {a+, a−},
// subjective-logic operators, sigmoid threshold decisions and the spatial
// generalisation kernel (thesis §4.2–4.5, appendix A.1; SPEC §4).
//
// A belief value is a mass triple (b, d, u) = (m(a+), m(a−), m(X)) with
// b, d, u ≥ 0 and b + d + u = 1. Only b and d are stored; u = 1 − b − d.
//
//   bel(a+) = b          pl(a+) = b + u
//   E(a+)   = b + u/2    E(a−)  = d + u/2
//   decision value v = (E(a+) − E(a−) + 1)/2 = (b − d + 1)/2
//
// Every operator exists for single values (Mass) and for whole belief fields
// stored as structure of arrays (b[N], d[N]); the field versions are plain
// loops that the compiler vectorises and that never allocate.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

namespace afford::belief {

// ---------------------------------------------------------------------------
// Single values
// ---------------------------------------------------------------------------

template <class T>
struct MassT {
  T b = 0;  // m(a+): belief that the affordance exists
  T d = 0;  // m(a−): belief that it does not exist
  constexpr T u() const { return T(1) - b - d; }  // m(X): uncertainty
};
using Mass = MassT<float>;
using MassD = MassT<double>;

template <class T> constexpr MassT<T> Vacuous() { return {T(0), T(0)}; }

template <class T> constexpr T Belief(MassT<T> m) { return m.b; }
template <class T> constexpr T Plausibility(MassT<T> m) { return m.b + m.u(); }
template <class T> constexpr T Expected(MassT<T> m) { return m.b + T(0.5) * m.u(); }
template <class T> constexpr T ExpectedNegative(MassT<T> m) { return m.d + T(0.5) * m.u(); }
template <class T> constexpr T DecisionValue(MassT<T> m) { return (m.b - m.d + T(1)) * T(0.5); }

// True when m is a valid mass (all three ≥ −tol and b + d ≤ 1 + tol).
template <class T>
constexpr bool IsValid(MassT<T> m, T tol = T(1e-6)) {
  return m.b >= -tol && m.d >= -tol && m.u() >= -tol && m.b <= T(1) + tol && m.d <= T(1) + tol;
}

// Result of one application of Dempster's rule.
template <class T>
struct Combination {
  MassT<T> m;
  T conflict = 0;              // K = b1·d2 + d1·b2
  bool total_conflict = false; // K = 1: no Dempster result exists
};

// Dempster's rule on the binary frame, closed form (SPEC §4):
//   K = b1·d2 + d1·b2,
//   b = (b1b2 + b1u2 + u1b2)/N,  d = (d1d2 + d1u2 + u1d2)/N,  u = u1u2/N,
// with the normaliser N computed as the sum of the non-conflicting products
// (equal to 1 − K, but free of cancellation).
// Total conflict (N = 0, i.e. one operand says b = 1 and the other d = 1):
// Dempster's rule is undefined; we keep the first operand (the accumulated
// prior) unchanged and report total_conflict = true so callers can count the
// event. No NaN is ever produced.
template <class T>
constexpr Combination<T> Dempster(MassT<T> m1, MassT<T> m2) {
  // Clamp at 0: when b + d rounds to just above 1, a negative u would let the
  // normaliser cancel and the quotients leave [0, 1].
  if (m2.b == T(0) && m2.d == T(0)) return {m1, T(0), false};  // vacuous: the identity, exactly
  if (m1.b == T(0) && m1.d == T(0)) return {m2, T(0), false};
  const T u1 = std::max(T(0), m1.u()), u2 = std::max(T(0), m2.u());
  const T pb = m1.b * m2.b + m1.b * u2 + u1 * m2.b;
  const T pd = m1.d * m2.d + m1.d * u2 + u1 * m2.d;
  const T pu = u1 * u2;
  const T n = pb + pd + pu;
  Combination<T> r;
  r.conflict = m1.b * m2.d + m1.d * m2.b;
  if (!(n > T(0))) {
    r.m = m1;
    r.total_conflict = true;
    return r;
  }
  r.m = {pb / n, pd / n};
  return r;
}

// N-ary Dempster combination, folded left to right (associativity makes the
// order irrelevant up to rounding; thesis appendix A.2). total_conflicts
// receives the number of K = 1 events skipped.
template <class T>
MassT<T> DempsterAll(std::span<const MassT<T>> masses, int* total_conflicts = nullptr) {
  MassT<T> acc = Vacuous<T>();
  int events = 0;
  for (const auto& m : masses) {
    auto c = Dempster(acc, m);
    acc = c.m;
    events += c.total_conflict ? 1 : 0;
  }
  if (total_conflicts) *total_conflicts = events;
  return acc;
}

// Subjective-logic operators (Jøsang 2001; thesis eq. 4.30 ff.).
template <class T> constexpr MassT<T> And(MassT<T> x, MassT<T> y) {
  return {x.b * y.b, x.d + y.d - x.d * y.d};
}
template <class T> constexpr MassT<T> Or(MassT<T> x, MassT<T> y) {
  return {x.b + y.b - x.b * y.b, x.d * y.d};
}
template <class T> constexpr MassT<T> Not(MassT<T> x) { return {x.d, x.b}; }

// ---------------------------------------------------------------------------
// Sigmoid threshold decisions (thesis §4.5)
// ---------------------------------------------------------------------------

// exp(x) for float without branches or library calls, so that loops over
// fields vectorise: Cody–Waite range reduction x = n·ln2 + r, |r| ≤ ln2/2,
// a degree-6 polynomial for e^r, and 2^n through the exponent bits. Relative
// error below 2e-7 on [−87, 88]; arguments outside are clamped (exp(−87) ≈ 0
// and exp(88) ≈ 1.6e38 are all a sigmoid needs).
inline float FastExp(float x) {
  x = x < -87.0f ? -87.0f : (x > 88.0f ? 88.0f : x);
  const float n = __builtin_floorf(x * 1.44269504088896341f + 0.5f);
  float r = x - n * 0.693359375f;
  r = r - n * -2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  p = p * r * r + r + 1.0f;
  const int e = static_cast<int>(n) + 127;
  float scale;
  const unsigned bits = static_cast<unsigned>(e) << 23;
  __builtin_memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}
inline double FastExp(double x) { return std::exp(x); }

// sigm_{λ,β}(x) = 1 / (1 + exp(−λ(x − β)))
template <class T>
inline T Sigmoid(T lambda, T beta, T x) {
  return T(1) / (T(1) + FastExp(-lambda * (x - beta)));
}

enum class Comparison { kGreater, kLess, kInterval };

// A threshold decision on a scalar property, turned into a belief with
// certainty η:  b = η·Γ(x),  d = η·(1 − Γ(x)),  u = 1 − η, where
//   Γ>β(x) = sigm_{λ,β}(x), Γ<β(x) = sigm_{−λ,β}(x),
//   Γ∈[β1,β2](x) = sigm_{λ,β1}(x)·sigm_{−λ,β2}(x).
// λ is per metre for lengths (default 1000), per radian for angles (20).
struct Decision {
  Comparison op = Comparison::kGreater;
  float beta1 = 0;   // threshold (or lower interval bound)
  float beta2 = 0;   // upper interval bound (kInterval only)
  float lambda = 1000;
  float eta = 0.9f;  // certainty of the property observation
};

float Gamma(const Decision& dec, float x);
Mass Decide(const Decision& dec, float x);

// The same decision when x is only a lower bound of the true length L (a
// primitive that runs out of the observed region along that axis). Model: the
// visible part is a random window of L, x/L ~ U(0, 1), so P(L > β) = min(1, x/β);
// with G(β) = max(sigm_{λ,β}(x), min(1, x/β)):
//   Γ>β = G(β),  Γ<β = 1 − G(β),  Γ∈[β1,β2] = max(0, G(β1) − G(β2)).
// For β ≤ 0 it is Gamma(). docs/FORMULAS.md ("Open extents").
float GammaLowerBound(const Decision& dec, float x);
Mass DecideLowerBound(const Decision& dec, float x);

// ---------------------------------------------------------------------------
// Belief fields (structure of arrays)
// ---------------------------------------------------------------------------

// A belief field over N samples: b[N], d[N]; u is implied.
struct Field {
  std::vector<float> b;  // (N)
  std::vector<float> d;  // (N)
  Field() = default;
  explicit Field(std::size_t n, Mass init = {}) : b(n, init.b), d(n, init.d) {}
  std::size_t size() const { return b.size(); }
  void assign(std::size_t n, Mass m) { b.assign(n, m.b); d.assign(n, m.d); }
  Mass at(std::size_t i) const { return {b[i], d[i]}; }
};

// Non-owning views used by the kernels below.
struct FieldRef {
  float* b;
  float* d;
  std::size_t n;
};
struct ConstFieldRef {
  const float* b;
  const float* d;
  std::size_t n;
  ConstFieldRef(const float* b_, const float* d_, std::size_t n_) : b(b_), d(d_), n(n_) {}
  ConstFieldRef(const Field& f) : b(f.b.data()), d(f.d.data()), n(f.size()) {}  // NOLINT
};
inline FieldRef Ref(Field& f) { return {f.b.data(), f.d.data(), f.size()}; }

// Statistics of a fusion over a field.
struct FusionStats {
  double conflict_sum = 0;      // Σ K over the samples touched
  std::size_t total_conflicts = 0;  // samples where K = 1 (kept unchanged)
};

// out = x ∧ y, x ∨ y, ¬x, sample-wise. out may alias x or y.
void AndFields(ConstFieldRef x, ConstFieldRef y, FieldRef out);
void OrFields(ConstFieldRef x, ConstFieldRef y, FieldRef out);
void NotField(ConstFieldRef x, FieldRef out);
// out = x ∧ m, x ∨ m with a constant m broadcast over the field.
void AndConstant(ConstFieldRef x, Mass m, FieldRef out);
void OrConstant(ConstFieldRef x, Mass m, FieldRef out);

// acc ← acc ⊕ obs, sample-wise (Dempster). Total conflicts keep acc.
void DempsterInPlace(FieldRef acc, ConstFieldRef obs, FusionStats* stats = nullptr);
// acc ← acc ⊕ m for one constant mass.
void DempsterConstantInPlace(FieldRef acc, Mass m, FusionStats* stats = nullptr);

// b[i] = η·Γ(x[i]), d[i] = η·(1 − Γ(x[i])) for i < n.
void DecideField(const Decision& dec, const float* x, FieldRef out);

// E(a+) for every sample: out[i] = b[i] + (1 − b[i] − d[i])/2.
void ExpectedField(ConstFieldRef x, float* out);

// ---------------------------------------------------------------------------
// Spatial generalisation of selective observations (thesis §4.3.2, A.1)
// ---------------------------------------------------------------------------

// δ(x_ref, x) = exp(−|t − t_ref|² / (2σ_pos²)) · exp(κ(|⟨q, q_ref⟩| − 1)),
// κ = 4/σ_rot², so the rotational factor ≈ exp(−θ²/(2σ_rot²)) for a small
// rotation angle θ. Both factors have a maximum of 1. Quaternions are unit
// (w, x, y, z); q and −q give the same value.
struct KernelOptions {
  double sigma_pos = 0.05;          // metres
  double sigma_rot = 0.39269908;    // radians (π/8)
};

inline float KernelKappa(const KernelOptions& o) {
  return static_cast<float>(4.0 / (o.sigma_rot * o.sigma_rot));
}

inline float Kernel(const KernelOptions& o, const float t[3], const float q[4],
                    const float t_ref[3], const float q_ref[4]) {
  const float dx = t[0] - t_ref[0], dy = t[1] - t_ref[1], dz = t[2] - t_ref[2];
  const float d2 = dx * dx + dy * dy + dz * dz;
  const float dot = std::fabs(q[0] * q_ref[0] + q[1] * q_ref[1] + q[2] * q_ref[2] + q[3] * q_ref[3]);
  const float inv2s2 = static_cast<float>(0.5 / (o.sigma_pos * o.sigma_pos));
  return FastExp(-d2 * inv2s2 + KernelKappa(o) * (std::fmin(dot, 1.0f) - 1.0f));
}

// A selective observation spread by the kernel: at pose x,
//   b = η·δ·b0, d = η·δ·d0.
inline Mass SpreadObservation(float delta, Mass outcome, float eta) {
  const float w = eta * delta;
  return {w * outcome.b, w * outcome.d};
}

}  // namespace afford::belief
