#include "afford/geometry/polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace afford::geometry::polygon {
namespace {
double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

double Perimeter(const std::vector<Vec2>& p) {
  double s = 0;
  for (std::size_t i = 0; i < p.size(); ++i) s += (p[(i + 1) % p.size()] - p[i]).norm();
  return s;
}

void RemoveDuplicates(std::vector<Vec2>* p, double tol) {
  std::vector<Vec2> out;
  out.reserve(p->size());
  for (const auto& v : *p)
    if (out.empty() || (v - out.back()).norm() > tol) out.push_back(v);
  while (out.size() > 1 && (out.front() - out.back()).norm() <= tol) out.pop_back();
  *p = std::move(out);
}

Rectangle MinAreaRectangle(const std::vector<Vec2>& p) {
  const std::vector<Vec2> hull = ConvexHull(p);
  Rectangle best;
  double best_area = std::numeric_limits<double>::infinity();
  const std::size_t n = hull.size();
  for (std::size_t i = 0; i < n; ++i) {
    Vec2 e = hull[(i + 1) % n] - hull[i];
    const double len = e.norm();
    if (len < 1e-12) continue;
    e /= len;
    const Vec2 f(-e.y(), e.x());
    double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
    for (const auto& v : hull) {
      const double a = v.dot(e), b = v.dot(f);
      a0 = std::min(a0, a); a1 = std::max(a1, a);
      b0 = std::min(b0, b); b1 = std::max(b1, b);
    }
    const double area = (a1 - a0) * (b1 - b0);
    if (area < best_area - 1e-12) {
      best_area = area;
      const Vec2 c = 0.5 * (a0 + a1) * e + 0.5 * (b0 + b1) * f;
      if (a1 - a0 >= b1 - b0) {
        best = {c, e, a1 - a0, b1 - b0};
      } else {
        best = {c, f, b1 - b0, a1 - a0};
      }
    }
  }
  // Canonical direction: first non-zero coordinate positive.
  if (best.axis.x() < -1e-12 || (std::abs(best.axis.x()) <= 1e-12 && best.axis.y() < 0))
    best.axis = -best.axis;
  return best;
}

namespace {
// Where edge a–b meets the line at height y (the edge straddles it).
inline double CrossingX(const Vec2& a, const Vec2& b, double y) {
  return (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x();
}
}  // namespace

bool Contains(const std::vector<Vec2>& p, const Vec2& q) {
  bool in = false;
  const std::size_t n = p.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = p[i];
    const Vec2& b = p[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < CrossingX(a, b, q.y())) in = !in;
  }
  return in;
}

void RowCrossings(const std::vector<Vec2>& p, double y, std::vector<double>* xs) {
  xs->clear();
  const std::size_t n = p.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++)
    if ((p[i].y() > y) != (p[j].y() > y)) xs->push_back(CrossingX(p[i], p[j], y));
  std::sort(xs->begin(), xs->end());
}

void Chord(const std::vector<Vec2>& p, const Vec2& q, const Vec2& dir, double* plus, double* minus) {
  double sp = std::numeric_limits<double>::infinity(), sm = sp;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = p[i] - q;
    const Vec2 b = p[(i + 1) % n] - q;
    const Vec2 e = b - a;
    const double den = Cross(dir, e);
    if (std::abs(den) < 1e-15) continue;
    // q + s·dir = a + t·e  →  s = cross(a, e)/cross(dir, e), t = cross(a, dir)/cross(dir, e)
    // Same slack as ChordSoA: a ray touching a vertex stops there.
    const double t = Cross(a, dir) / den;
    if (t < -1e-5 || t > 1 + 1e-5) continue;
    const double s = Cross(a, e) / den;
    if (s >= 0) sp = std::min(sp, s);
    if (s <= 0) sm = std::min(sm, -s);
  }
  *plus = sp;
  *minus = sm;
}

namespace {

// One edge (x0, y0)–(x1, y1) of ChordSoA: narrows the nearest crossings sp
// (along +d) and sm (along −d) of the line through q. ChordSoA and
// ChordIndex share it, so they give the same bits.
inline void ChordEdge(float x0, float y0, float x1, float y1, float qx, float qy, float dx, float dy,
                      float* sp, float* sm) {
  const float ax = x0 - qx, ay = y0 - qy;
  const float ex = x1 - x0, ey = y1 - y0;
  const float den = dx * ey - dy * ex;
  const float tn = ax * dy - ay * dx;   // t·den
  const float sn = ax * ey - ay * ex;   // s·den
  // t ∈ [0, 1]  ⇔  tn/den ∈ [0, 1]; a small slack so that a ray through a
  // vertex hits at least one of its two edges despite rounding.
  const float slack = 1e-5f * std::fabs(den);
  const bool hit = den != 0.0f && (den > 0 ? (tn >= -slack && tn <= den + slack)
                                           : (tn <= slack && tn >= den - slack));
  const float s = hit ? sn / den : 0.0f;
  if (hit && s >= 0) *sp = std::min(*sp, s);
  if (hit && s <= 0) *sm = std::min(*sm, -s);
}

}  // namespace

void ChordSoA(const float* x, const float* y, int n, float qx, float qy, float dx, float dy,
              float* plus, float* minus) {
  float sp = std::numeric_limits<float>::infinity(), sm = sp;
  for (int i = 0; i < n; ++i) ChordEdge(x[i], y[i], x[i + 1], y[i + 1], qx, qy, dx, dy, &sp, &sm);
  *plus = sp;
  *minus = sm;
}

ChordIndex::ChordIndex(const float* x, const float* y, int n, float dx, float dy) : dx_(dx), dy_(dy) {
  // w(p) = p × d: the line through q along d meets an edge only if w(q) lies
  // in the edge's w-span (ChordEdge's slack and float rounding allowed for).
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, scale = 0;
  std::vector<double> w(std::size_t(n) + 1);
  for (int i = 0; i <= n; ++i) {
    w[std::size_t(i)] = W(x[i], y[i]);
    lo = std::min(lo, w[std::size_t(i)]);
    hi = std::max(hi, w[std::size_t(i)]);
    scale = std::max({scale, double(std::fabs(x[i])), double(std::fabs(y[i]))});
  }
  buckets_ = n > 0 && hi > lo ? std::min(4 * n, 4096) : 1;
  lo_ = n > 0 ? lo : 0;
  inv_width_ = hi > lo ? buckets_ / (hi - lo) : 0;
  std::vector<std::pair<int, int>> span(std::size_t(std::max(n, 0)));  // buckets of edge i
  start_.assign(std::size_t(buckets_) + 1, 0);
  for (int i = 0; i < n; ++i) {
    const double a = std::min(w[std::size_t(i)], w[std::size_t(i) + 1]);
    const double b = std::max(w[std::size_t(i)], w[std::size_t(i) + 1]);
    const double margin = 1e-4 * (b - a) + 1e-5 * scale;  // ≫ slack 1e-5 and rounding
    span[std::size_t(i)] = {Bucket(a - margin), Bucket(b + margin)};
    for (int k = span[std::size_t(i)].first; k <= span[std::size_t(i)].second; ++k) ++start_[std::size_t(k) + 1];
  }
  for (int k = 0; k < buckets_; ++k) start_[std::size_t(k) + 1] += start_[std::size_t(k)];
  const std::size_t total = std::size_t(start_.back());
  x0_.resize(total); y0_.resize(total); x1_.resize(total); y1_.resize(total);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (int i = 0; i < n; ++i)  // edges in polygon order within each bucket
    for (int k = span[std::size_t(i)].first; k <= span[std::size_t(i)].second; ++k) {
      const std::size_t at = std::size_t(fill[std::size_t(k)]++);
      x0_[at] = x[i]; y0_[at] = y[i]; x1_[at] = x[i + 1]; y1_[at] = y[i + 1];
    }
}

int ChordIndex::Bucket(double w) const {
  const double b = std::floor((w - lo_) * inv_width_);
  return int(std::clamp(b, 0.0, double(buckets_ - 1)));
}

void ChordIndex::Chord(float qx, float qy, float* plus, float* minus) const {
  float sp = std::numeric_limits<float>::infinity(), sm = sp;
  const int k = Bucket(W(qx, qy));
  for (int i = start_[std::size_t(k)]; i < start_[std::size_t(k) + 1]; ++i)
    ChordEdge(x0_[std::size_t(i)], y0_[std::size_t(i)], x1_[std::size_t(i)], y1_[std::size_t(i)], qx, qy, dx_, dy_,
              &sp, &sm);
  *plus = sp;
  *minus = sm;
}

}  // namespace afford::geometry::polygon
