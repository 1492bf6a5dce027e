// afford/hierarchy/bench_scenes.h — deterministic synthetic scenes for benchmarks:
// a staircase of rectangular treads and risers with handrails, sized to a
// requested number of poses (thesis Table 4.2's large staircase has 3,281,200),
// the 26 cm valve wheel and a 1 m × 0.5 m board of the bimanual experiments.
#pragma once

#include <cmath>
#include <numbers>
#include <vector>

#include "afford/geometry/primitive.h"
#include "afford/sampling/sampling.h"

namespace afford::bench {

inline geometry::Primitive Rect(int id, geometry::Vec3 c, geometry::Vec3 u, geometry::Vec3 v, double hu,
                                double hv, double thickness = 0.03) {
  geometry::Plane p;
  p.normal = u.cross(v).normalized();
  p.polygon = {c - hu * u - hv * v, c + hu * u - hv * v, c + hu * u + hv * v, c - hu * u + hv * v};
  p.thickness = thickness;
  return *geometry::MakePrimitive(id, p);
}

// Steps of 1.2 m × 0.30 m treads and 1.2 m × 0.17 m risers plus a handrail per
// 10 steps, until the sampling holds at least `poses` poses.
inline std::vector<geometry::Primitive> Staircase(std::size_t poses, const sampling::Options& o = {}) {
  std::vector<geometry::Primitive> out;
  std::size_t n = 0;
  int id = 1;
  for (int k = 0; n < poses; ++k) {
    const double x = 0.3 * k, z = 0.17 * (k + 1);
    out.push_back(Rect(id++, {x + 0.15, 0, z}, {1, 0, 0}, {0, 1, 0}, 0.15, 0.6));
    n += sampling::Sample(out.back(), o)->size();
    out.push_back(Rect(id++, {x, 0, z - 0.085}, {0, 1, 0}, {0, 0, 1}, 0.6, 0.085));
    n += sampling::Sample(out.back(), o)->size();
    if (k % 10 == 9) {
      const double s = std::hypot(3.0, 1.7);
      out.push_back(*geometry::MakePrimitive(
          id++, geometry::Cylinder{{x - 1.35, 0.65, z + 0.9 - 0.765}, {3.0 / s, 0, 1.7 / s}, 0.02, s}));
      n += sampling::Sample(out.back(), o)->size();
    }
  }
  return out;
}

inline geometry::Primitive Valve(int id = 1) {
  geometry::Plane p;
  p.normal = -geometry::Vec3::UnitX();
  for (int i = 0; i < 32; ++i)
    p.polygon.push_back({2.9, 0.13 * std::cos(2 * std::numbers::pi * i / 32),
                         1.2 + 0.13 * std::sin(2 * std::numbers::pi * i / 32)});
  p.thickness = 0.025;
  return *geometry::MakePrimitive(id, p);
}

inline geometry::Primitive Board(int id = 1) {
  return Rect(id, {0, 0, 1.0}, {1, 0, 0}, {0, 0, 1}, 0.5, 0.25, 0.02);  // upright 1 m × 0.5 m
}

}  // namespace afford::bench
