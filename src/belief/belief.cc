#include "afford/belief/belief.h"

#include <algorithm>

namespace afford::belief {

float Gamma(const Decision& dec, float x) {
  switch (dec.op) {
    case Comparison::kGreater: return Sigmoid(dec.lambda, dec.beta1, x);
    case Comparison::kLess: return Sigmoid(-dec.lambda, dec.beta1, x);
    case Comparison::kInterval:
      return Sigmoid(dec.lambda, dec.beta1, x) * Sigmoid(-dec.lambda, dec.beta2, x);
  }
  return 0.5f;
}

Mass Decide(const Decision& dec, float x) {
  const float g = Gamma(dec, x);
  return {dec.eta * g, dec.eta * (1.0f - g)};
}

namespace {
// P(L > beta) under the random-window model, softened by the sigmoid.
float AtLeast(const Decision& dec, float beta, float x) {
  const float s = Sigmoid(dec.lambda, beta, x);
  if (!(beta > 0.f)) return s;
  return std::max(s, std::clamp(x / beta, 0.f, 1.f));
}
}  // namespace

float GammaLowerBound(const Decision& dec, float x) {
  switch (dec.op) {
    case Comparison::kGreater: return AtLeast(dec, dec.beta1, x);
    case Comparison::kLess: return 1.f - AtLeast(dec, dec.beta1, x);
    case Comparison::kInterval:
      return std::max(0.f, AtLeast(dec, dec.beta1, x) - AtLeast(dec, dec.beta2, x));
  }
  return 0.5f;
}

Mass DecideLowerBound(const Decision& dec, float x) {
  const float g = GammaLowerBound(dec, x);
  return {dec.eta * g, dec.eta * (1.0f - g)};
}

void AndFields(ConstFieldRef x, ConstFieldRef y, FieldRef out) {
  const float* xb = x.b; const float* xd = x.d;
  const float* yb = y.b; const float* yd = y.d;
  float* ob = out.b; float* od = out.d;
  for (std::size_t i = 0; i < out.n; ++i) {
    const float b = xb[i] * yb[i];
    const float d = xd[i] + yd[i] - xd[i] * yd[i];
    ob[i] = b;
    od[i] = d;
  }
}

void OrFields(ConstFieldRef x, ConstFieldRef y, FieldRef out) {
  const float* xb = x.b; const float* xd = x.d;
  const float* yb = y.b; const float* yd = y.d;
  float* ob = out.b; float* od = out.d;
  for (std::size_t i = 0; i < out.n; ++i) {
    const float b = xb[i] + yb[i] - xb[i] * yb[i];
    const float d = xd[i] * yd[i];
    ob[i] = b;
    od[i] = d;
  }
}

void NotField(ConstFieldRef x, FieldRef out) {
  for (std::size_t i = 0; i < out.n; ++i) {
    const float b = x.d[i], d = x.b[i];
    out.b[i] = b;
    out.d[i] = d;
  }
}

void AndConstant(ConstFieldRef x, Mass m, FieldRef out) {
  for (std::size_t i = 0; i < out.n; ++i) {
    const float b = x.b[i] * m.b;
    const float d = x.d[i] + m.d - x.d[i] * m.d;
    out.b[i] = b;
    out.d[i] = d;
  }
}

void OrConstant(ConstFieldRef x, Mass m, FieldRef out) {
  for (std::size_t i = 0; i < out.n; ++i) {
    const float b = x.b[i] + m.b - x.b[i] * m.b;
    const float d = x.d[i] * m.d;
    out.b[i] = b;
    out.d[i] = d;
  }
}

namespace {
inline void FuseOne(float& ab, float& ad, float ob, float od, double& ksum, std::size_t& tc) {
  if (ob == 0.0f && od == 0.0f) return;  // vacuous: the identity, bit for bit
  const float au = std::max(0.0f, 1.0f - ab - ad), ou = std::max(0.0f, 1.0f - ob - od);
  const float pb = ab * ob + ab * ou + au * ob;
  const float pd = ad * od + ad * ou + au * od;
  const float pu = au * ou;
  const float n = pb + pd + pu;
  ksum += static_cast<double>(ab * od + ad * ob);
  if (n > 0.0f) {  // same operations as the scalar Dempster(): bitwise equal results
    ab = pb / n;
    ad = pd / n;
  } else {
    ++tc;
  }
}
}  // namespace

void DempsterInPlace(FieldRef acc, ConstFieldRef obs, FusionStats* stats) {
  double ksum = 0;
  std::size_t tc = 0;
  for (std::size_t i = 0; i < acc.n; ++i) FuseOne(acc.b[i], acc.d[i], obs.b[i], obs.d[i], ksum, tc);
  if (stats) { stats->conflict_sum += ksum; stats->total_conflicts += tc; }
}

void DempsterConstantInPlace(FieldRef acc, Mass m, FusionStats* stats) {
  double ksum = 0;
  std::size_t tc = 0;
  for (std::size_t i = 0; i < acc.n; ++i) FuseOne(acc.b[i], acc.d[i], m.b, m.d, ksum, tc);
  if (stats) { stats->conflict_sum += ksum; stats->total_conflicts += tc; }
}

void DecideField(const Decision& dec, const float* x, FieldRef out) {
  const float eta = dec.eta;
  switch (dec.op) {
    case Comparison::kGreater:
    case Comparison::kLess: {
      const float lam = dec.op == Comparison::kGreater ? dec.lambda : -dec.lambda;
      const float beta = dec.beta1;
      for (std::size_t i = 0; i < out.n; ++i) {
        const float g = 1.0f / (1.0f + FastExp(-lam * (x[i] - beta)));
        out.b[i] = eta * g;
        out.d[i] = eta - eta * g;
      }
      break;
    }
    case Comparison::kInterval: {
      const float lam = dec.lambda, b1 = dec.beta1, b2 = dec.beta2;
      for (std::size_t i = 0; i < out.n; ++i) {
        const float g = (1.0f / (1.0f + FastExp(-lam * (x[i] - b1)))) * (1.0f / (1.0f + FastExp(lam * (x[i] - b2))));
        out.b[i] = eta * g;
        out.d[i] = eta - eta * g;
      }
      break;
    }
  }
}

void ExpectedField(ConstFieldRef x, float* out) {
  for (std::size_t i = 0; i < x.n; ++i) out[i] = 0.5f * (1.0f + x.b[i] - x.d[i]);
}

}  // namespace afford::belief
