// afford/geometry/polygon.h — 2-D polygon helpers (vertices as Eigen 2-vectors,
// any unit) shared by the primitives, sampling and the grasp-volume extents.
// perception's plane hulls are these too (one polygon module, DECISIONS 23):
// polygon_hull.cc (SignedArea, IsSimple, ConvexHull) is compiled without
// floating-point contraction, so they give the same bits in every library.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace afford::geometry::polygon {

using Vec2 = Eigen::Vector2d;

double SignedArea(const std::vector<Vec2>& p);  // > 0 for counter-clockwise
double Perimeter(const std::vector<Vec2>& p);
// Removes consecutive (and closing) duplicate vertices closer than tol.
void RemoveDuplicates(std::vector<Vec2>* p, double tol);
// True if no two non-adjacent edges cross. Edges cross when the endpoints of
// each lie strictly on both sides of the other, beyond `tol` in the cross
// product |e × (v − e0)| (units²; 0: exact signs; touching and collinear
// edges never cross). O(n²).
bool IsSimple(const std::vector<Vec2>& p, double tol = 0);
// Andrew's monotone chain, counter-clockwise, collinear and exactly
// duplicated points dropped; fewer than three distinct points come back
// sorted (x, then y).
std::vector<Vec2> ConvexHull(std::vector<Vec2> pts);

struct Rectangle {
  Vec2 center;          // in the polygon's coordinates
  Vec2 axis;            // unit direction of the long side
  double length = 0;    // long side
  double width = 0;     // short side
};
Rectangle MinAreaRectangle(const std::vector<Vec2>& p);

// Even-odd point-in-polygon test.
bool Contains(const std::vector<Vec2>& p, const Vec2& q);
// Contains for a whole row: the x of every edge crossing of the line at
// height y, sorted; Contains(p, (x, y)) holds exactly when an odd number of
// them are > x (the same arithmetic, so the same answer bit for bit).
void RowCrossings(const std::vector<Vec2>& p, double y, std::vector<double>* xs);

// Distances from q (inside) to the boundary along +dir and −dir (dir need not
// be unit; results are in units of |dir|⁻¹·length, i.e. parameters s with
// q + s·dir on the boundary). Infinity if there is no crossing.
void Chord(const std::vector<Vec2>& p, const Vec2& q, const Vec2& dir, double* plus, double* minus);

// Same on structure-of-arrays edges: edge k from (x[k], y[k]) to (x[k+1], y[k+1]),
// arrays of n+1 entries (closed). Float version for the sampling hot path.
void ChordSoA(const float* x, const float* y, int n, float qx, float qy, float dx, float dy,
              float* plus, float* minus);

// ChordSoA for many points along one fixed direction d: the edges are
// bucketed by their span across d (w = p × d), so a query tests only the
// few edges its line can meet. The same bits as ChordSoA for every q: the
// bucket holds every edge the line can hit, and min() does not depend on
// the order. Build O(n + entries), about 10n entries; immutable after.
class ChordIndex {
 public:
  ChordIndex(const float* x, const float* y, int n, float dx, float dy);
  void Chord(float qx, float qy, float* plus, float* minus) const;

 private:
  double W(float px, float py) const { return double(px) * dy_ - double(py) * dx_; }
  int Bucket(double w) const;
  float dx_, dy_;
  double lo_ = 0, inv_width_ = 0;
  int buckets_ = 1;
  std::vector<int> start_;                  // (buckets + 1): entries of bucket k
  std::vector<float> x0_, y0_, x1_, y1_;    // the entries' edges
};

}  // namespace afford::geometry::polygon
