// Stand-in scenes for thesis Table 4.2 (table42.h). Sample counts do not
// depend on where a primitive is, only on its shape and size, so every part
// is built at the origin.
#include "afford/sampling/table42.h"

#include <cmath>
#include <numbers>

#include "afford/geometry/properties.h"

namespace afford::sampling {

namespace {

using geometry::Vec3;

// A part before scaling: a w × h rectangle (thickness 2 cm), a cylinder of
// radius r and length l, or a 32-gon disc of radius r.
struct Part {
  enum Kind { kRect, kCylinder, kDisc } kind;
  double a, b;
  int count = 1;
};
Part R(double w, double h, int n = 1) { return {Part::kRect, w, h, n}; }
Part C(double r, double l, int n = 1) { return {Part::kCylinder, r, l, n}; }
Part D(double r) { return {Part::kDisc, r, 0, 1}; }

double PartArea(const Part& p) {
  switch (p.kind) {
    case Part::kRect: return p.a * p.b * p.count;
    case Part::kCylinder: return 2 * std::numbers::pi * p.a * p.b * p.count;
    case Part::kDisc: return 0.5 * 32 * p.a * p.a * std::sin(2 * std::numbers::pi / 32);
  }
  return 0;
}

geometry::Primitive Build(const Part& p, double s, int id) {
  if (p.kind == Part::kCylinder)
    return *geometry::MakePrimitive(id, geometry::Cylinder{{0, 0, 0}, {1, 0, 0}, s * p.a, s * p.b});
  geometry::Plane pl;
  pl.normal = Vec3::UnitZ();
  pl.thickness = 0.02;
  if (p.kind == Part::kRect) {
    const double w = s * p.a, h = s * p.b;
    pl.polygon = {{0, 0, 0}, {w, 0, 0}, {w, h, 0}, {0, h, 0}};
  } else {
    for (int i = 0; i < 32; ++i)
      pl.polygon.push_back({s * p.a * std::cos(2 * std::numbers::pi * i / 32),
                            s * p.a * std::sin(2 * std::numbers::pi * i / 32), 0});
  }
  return *geometry::MakePrimitive(id, pl);
}

Table42Scene Make(std::string name, std::string description, double area, std::size_t samples,
                  const std::vector<Part>& parts) {
  Table42Scene t{std::move(name), std::move(description), area, samples, {}};
  double a0 = 0;
  for (const Part& p : parts) a0 += PartArea(p);
  const double s = std::sqrt(area / a0);  // uniform scale to the table's area
  int id = 1;
  for (const Part& p : parts)
    for (int k = 0; k < p.count; ++k) t.primitives.push_back(Build(p, s, id++));
  return t;
}

// Steps of w × 0.30 m treads and w × 0.17 m risers, a handrail (r = 2 cm) per
// ten steps along the flight.
std::vector<Part> Stairs(int steps, double w) {
  const int rails = std::max(1, steps / 10);
  return {R(w, 0.30, steps), R(w, 0.17, steps), C(0.02, std::hypot(0.30, 0.17) * steps / rails, rails)};
}

}  // namespace

std::vector<Table42Scene> Table42Scenes() {
  std::vector<Table42Scene> t;
  t.push_back(Make("Chair", "seat, backrest, 4 legs and 2 back posts (r 1.5 cm), the floor around it", 2.47, 277952,
                   {R(0.45, 0.45), R(0.45, 0.35), C(0.015, 0.45, 6), R(1.4, 1.2)}));
  t.push_back(Make("Sm. Staircase", "5 steps 1 m wide and a handrail", 2.95, 173536, Stairs(5, 1.0)));
  t.push_back(Make("(unnamed, 61,100 points)", "three faces of a 0.45 m box and a floor patch", 1.15, 79584,
                   {R(0.45, 0.45, 3), R(0.8, 0.6)}));
  t.push_back(Make("Bar", "task table, a pipe (r 2.5 cm), two blocks (3 faces each), a board", 1.26, 78112,
                   {R(1.0, 0.8), C(0.025, 0.8), R(0.12, 0.12, 6), R(0.5, 0.3)}));
  t.push_back(Make("Board", "task table, a wooden board (front and two rims), two blocks", 1.47, 89008,
                   {R(1.0, 0.8), R(0.6, 0.4), R(0.6, 0.03, 2), R(0.12, 0.12, 6)}));
  t.push_back(Make("Valve", "a wall and the 32-gon valve wheel", 1.35, 85936, {R(1.2, 1.0), D(0.13)}));
  t.push_back(Make("Lg. Staircase", "100 steps 1.2 m wide, a handrail per 10 steps", 58.45, 3281200,
                   Stairs(100, 1.2)));
  t.push_back(Make("Kitchen", "floor, two walls, counter tops, 14 cupboard doors, 12 drawer fronts, fridge, shelves",
                   37.0, 2111540,
                   {R(4.0, 3.0), R(4.0, 1.2), R(3.0, 1.2), R(3.0, 0.6), R(1.8, 0.6), R(0.5, 0.7, 14),
                    R(0.5, 0.15, 12), R(0.6, 1.8), R(1.0, 0.3, 6)}));
  t.push_back(Make("Kitchen Ctr.", "counter top, 4 doors, 4 drawer fronts, the wall behind, a floor strip", 11.78,
                   672752, {R(2.4, 0.6), R(0.6, 0.7, 4), R(0.6, 0.15, 4), R(2.4, 1.2), R(2.4, 1.5)}));
  return t;
}

Result<std::vector<Table42Row>> MeasureTable42(const Options& options) {
  if (auto st = options.Validate(); !st) return st.error();
  std::vector<Table42Row> rows;
  for (const auto& scene : Table42Scenes()) {
    Table42Row r{scene.name, 0, scene.primitives.size(), scene.thesis_samples, 0, 0};
    for (const auto& p : scene.primitives) {
      r.area += geometry::Area(p);
      for (bool two : {false, true}) {
        Options o = options;
        o.two_sided = two;
        auto s = Sample(p, o);
        if (!s) return s.error();
        (two ? r.two_sided : r.one_sided) += s->size();
      }
    }
    rows.push_back(r);
  }
  return rows;
}

}  // namespace afford::sampling
