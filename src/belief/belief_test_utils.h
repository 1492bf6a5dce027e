// belief_test_utils.h — invariant checkers and generators for tests of any
// module that produces beliefs (fusion, hierarchy, memory).
#pragma once

#include <gtest/gtest.h>

#include <random>
#include <span>
#include <vector>

#include "afford/belief/belief.h"

namespace afford::belief {

// EXPECT_BELIEF_VALID(m): b, d, u ≥ 0 (to 1e-6), b + d + u = 1.
#define EXPECT_BELIEF_VALID(m)                                                           \
  do {                                                                                   \
    const auto _m = (m);                                                                 \
    EXPECT_TRUE(::afford::belief::IsValid(_m))                                           \
        << "invalid mass b=" << _m.b << " d=" << _m.d << " u=" << _m.u();                \
    EXPECT_FALSE(_m.b != _m.b || _m.d != _m.d) << "NaN in mass";                         \
  } while (0)

// A random valid mass: uniform on the simplex, with 10% of draws on its
// faces (vacuous, dogmatic or without uncertainty) to exercise edge cases.
template <class T>
MassT<T> RandomMass(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double r = U(rng);
  if (r < 0.03) return {T(0), T(0)};
  if (r < 0.06) {
    const double b = U(rng);
    return {T(b), T(1 - b)};  // no uncertainty
  }
  if (r < 0.10) return {T(U(rng)), T(0)};
  double x = U(rng), y = U(rng);
  if (x + y > 1) { x = 1 - x; y = 1 - y; }
  return {T(x), T(y)};
}

// Dempster's rule over N masses in one step (thesis eq. 4.18–4.19): the sum
// over all N-tuples of focal sets {a+}, {a−}, X. Exponential; tests only.
inline MassD BatchDempster(std::span<const MassD> ms) {
  const std::size_t n = ms.size();
  double pb = 0, pd = 0, pu = 0, k = 0;
  std::size_t total = 1;
  for (std::size_t i = 0; i < n; ++i) total *= 3;
  for (std::size_t code = 0; code < total; ++code) {
    std::size_t c = code;
    double prod = 1;
    bool has_pos = false, has_neg = false;
    for (std::size_t i = 0; i < n; ++i) {
      const int focal = int(c % 3);  // 0: a+, 1: a−, 2: X
      c /= 3;
      prod *= focal == 0 ? ms[i].b : focal == 1 ? ms[i].d : ms[i].u();
      has_pos |= focal == 0;
      has_neg |= focal == 1;
    }
    if (has_pos && has_neg) k += prod;
    else if (has_pos) pb += prod;
    else if (has_neg) pd += prod;
    else pu += prod;
  }
  const double norm = pb + pd + pu;  // = 1 − K
  (void)k;
  return {pb / norm, pd / norm};
}

}  // namespace afford::belief
