// primitives.cc — S3: least-squares model fitting per patch ("fit") and the
// thesis's Algorithm 1 with PCL's SACSegmentation ("ransac").
#include "afford/perception/primitives.h"

#include "afford/geometry/polygon.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/concave_hull.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <unordered_map>
#include <unordered_set>

#include "graph.h"
#include "organized.h"

namespace afford::perception {

using geometry::Vec2;
using geometry::Vec3;

// ---------------------------------------------------------------- hulls
// The convex hull, signed area and simplicity test are geometry's
// (geometry/polygon.h, one polygon module; DECISIONS 23).
std::vector<Vec2> ConvexHull2D(std::vector<Vec2> p) { return geometry::polygon::ConvexHull(std::move(p)); }

namespace {

using geometry::polygon::SignedArea;
// Edges cross only beyond 1e-15 m² in the cross product (sub-nanometre
// hull vertices are not taken for crossings).
bool IsSimple(const std::vector<Vec2>& poly) { return geometry::polygon::IsSimple(poly, 1e-15); }

// Douglas-Peucker on the open chain p[lo..hi]: marks the vertices to keep.
void DouglasPeucker(const std::vector<Vec2>& p, std::size_t lo, std::size_t hi, double tol,
                    std::vector<char>* keep) {
  if (hi <= lo + 1) return;
  const Vec2 a = p[lo], d = p[hi] - p[lo];
  const double len = d.norm();
  double worst = -1;
  std::size_t at = lo;
  for (std::size_t i = lo + 1; i < hi; ++i) {
    const Vec2 v = p[i] - a;
    const double dist = len > 1e-12 ? std::abs(d.x() * v.y() - d.y() * v.x()) / len : v.norm();
    if (dist > worst) { worst = dist; at = i; }
  }
  if (worst <= tol) return;
  (*keep)[at] = 1;
  DouglasPeucker(p, lo, at, tol, keep);
  DouglasPeucker(p, at, hi, tol, keep);
}

// A closed ring simplified: split at vertex 0 and the vertex farthest from it.
std::vector<Vec2> SimplifyRing(const std::vector<Vec2>& ring, double tol) {
  const std::size_t n = ring.size();
  std::size_t far = 0;
  for (std::size_t i = 1; i < n; ++i)
    if ((ring[i] - ring[0]).squaredNorm() > (ring[far] - ring[0]).squaredNorm()) far = i;
  std::vector<Vec2> p(ring);
  p.push_back(ring[0]);
  std::vector<char> keep(p.size(), 0);
  keep[0] = keep[far] = keep[n] = 1;
  DouglasPeucker(p, 0, far, tol, &keep);
  DouglasPeucker(p, far, n, tol, &keep);
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(p[i]);
  return out;
}

// Occupancy raster with a margin, row-major (x fastest).
struct Raster {
  int nx = 0, ny = 0;
  std::vector<char> on;
  char At(int x, int y) const { return x >= 0 && y >= 0 && x < nx && y < ny && on[static_cast<std::size_t>(y) * nx + x]; }
};

// Dilation (grow) or erosion (!grow) by a (2r+1)² square, separably with
// running counts along rows, then columns.
void Morph(Raster* g, int r, bool grow) {
  const int w = 2 * r + 1;
  std::vector<char> tmp(g->on.size());
  for (int pass = 0; pass < 2; ++pass) {
    const int n = pass == 0 ? g->nx : g->ny, lines = pass == 0 ? g->ny : g->nx;
    const std::size_t along = pass == 0 ? 1 : g->nx, across = pass == 0 ? g->nx : 1;
    std::vector<int> sum(n + 1);
    for (int l = 0; l < lines; ++l) {
      const char* in = g->on.data() + l * across;
      for (int i = 0; i < n; ++i) sum[i + 1] = sum[i] + in[i * along];
      char* out = tmp.data() + l * across;
      for (int i = 0; i < n; ++i) {
        const int c = sum[std::min(n, i + r + 1)] - sum[std::max(0, i - r)];
        out[i * along] = grow ? c > 0 : c == w;  // outside the raster counts as empty
      }
    }
    g->on.swap(tmp);
  }
}

// The largest 8-connected component of `g` (first: its first cell in raster
// order, −1 when `g` is empty).
Raster LargestComponent(const Raster& g, int* first) {
  std::vector<int> comp(g.on.size(), -1);
  int best = -1, best_size = 0;
  std::vector<int> stack;
  for (std::size_t s = 0; s < g.on.size(); ++s) {
    if (!g.on[s] || comp[s] >= 0) continue;
    int size = 0;
    stack.assign(1, static_cast<int>(s));
    comp[s] = static_cast<int>(s);
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      ++size;
      const int x = c % g.nx, y = c / g.nx;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!g.At(x + dx, y + dy)) continue;
          const int d = (y + dy) * g.nx + x + dx;
          if (comp[d] < 0) comp[d] = static_cast<int>(s), stack.push_back(d);
        }
    }
    if (size > best_size) best_size = size, best = static_cast<int>(s);
  }
  Raster in{g.nx, g.ny, std::vector<char>(g.on.size(), 0)};
  for (std::size_t c = 0; c < in.on.size(); ++c) in.on[c] = best >= 0 && comp[c] == best;
  *first = best;
  return in;
}

// Moore-neighbour tracing of the outer boundary of `in` from its first cell
// in raster order: the boundary cells in order, one turn, as (x, y).
std::vector<Eigen::Vector2i> TraceBoundary(const Raster& in, int start) {
  static const int kDx[8] = {-1, -1, 0, 1, 1, 1, 0, -1};  // W, NW, N, NE, E, SE, S, SW (y down)
  static const int kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};
  auto inside = [&](int x, int y) { return in.At(x, y); };
  const Eigen::Vector2i s(start % in.nx, start / in.nx);
  std::vector<Eigen::Vector2i> ring{s};
  Eigen::Vector2i c = s;
  int from = 0;  // direction from c of the background cell it was entered from (W of the first cell)
  const std::size_t limit = 4 * in.on.size() + 8;
  while (ring.size() < limit) {
    int k = 0;
    while (k < 8 && !inside(c.x() + kDx[(from + 1 + k) % 8], c.y() + kDy[(from + 1 + k) % 8])) ++k;
    if (k == 8) break;  // a single cell
    const int d = (from + 1 + k) % 8, back = (from + k) % 8;
    const Eigen::Vector2i next(c.x() + kDx[d], c.y() + kDy[d]);
    const Eigen::Vector2i b(c.x() + kDx[back], c.y() + kDy[back]);  // background, next to `next`
    if (c == s && ring.size() > 1 && next == ring[1]) break;     // Jacob's stop: the first step again
    for (int e = 0; e < 8; ++e)
      if (next.x() + kDx[e] == b.x() && next.y() + kDy[e] == b.y()) from = e;
    ring.push_back(next);
    c = next;
  }
  if (ring.size() > 1 && ring.back() == ring.front()) ring.pop_back();
  return ring;
}

// Douglas-Peucker (tolerance one raster cell) keeps a ring short, when it
// stays simple: the grasp-volume extents cost grows with its vertex count.
void Simplify(std::vector<Vec2>* ring, double cell) {
  if (ring->size() <= 8) return;
  std::vector<Vec2> simple = SimplifyRing(*ring, cell);
  if (simple.size() >= 3 && IsSimple(simple)) *ring = std::move(simple);
}

// A concave ring is kept when simple, of 3–400 vertices, and of an area
// (`area`, m²) of at least `least`; else the convex hull is better.
bool Acceptable(const std::vector<Vec2>& ring, double area, double least) {
  return ring.size() >= 3 && ring.size() <= 400 && area >= least && IsSimple(ring);
}

// The points of a plane rasterised (ConcaveHull2D): cells of side `cell`
// from `origin`, row-major, each with its first point (−1: none).
struct CellStats {
  int nx = 0, ny = 0;
  Vec2 origin = Vec2::Zero();
  double cell = 0;
  std::vector<int> first;
  std::size_t Of(const Vec2& p) const {
    const int ix = std::min(nx - 1, static_cast<int>((p.x() - origin.x()) / cell));
    const int iy = std::min(ny - 1, static_cast<int>((p.y() - origin.y()) / cell));
    return static_cast<std::size_t>(iy) * nx + ix;
  }
};

// The traced outer boundary of the largest part of `g` (CellStats' raster with
// `pad` cells of margin), simplified by Douglas–Peucker to one cell; empty
// when it is not a simple polygon of 3–400 vertices and at least `least` m².
std::vector<Vec2> Outline(const std::vector<Vec2>& pts, const CellStats& cs, const Raster& g, int pad,
                          double least) {
  int start = -1;
  const Raster in = LargestComponent(g, &start);
  if (start < 0) return {};
  std::vector<Eigen::Vector2i> cells;
  for (const Eigen::Vector2i& q : TraceBoundary(in, start))  // A P A (a one-cell spur) -> A P
    if (cells.size() < 2 || cells[cells.size() - 2] != q) cells.push_back(q);
  // Each boundary cell stands for its point farthest outwards: along the sum
  // of the offsets to its outside 8-neighbours (one pass over the points). So
  // every vertex is one of the points (a straight edge lies where its points
  // do, not on the cells' centres), except for cells only the closing filled,
  // which give their centre.
  std::vector<int> slot(cs.first.size(), -1);
  std::vector<Vec2> out(cells.size(), Vec2::Zero());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Eigen::Vector2i& q = cells[i];
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if ((dx || dy) && !in.At(q.x() + dx, q.y() + dy)) out[i] += Vec2(dx, dy);
    const int x = q.x() - pad, y = q.y() - pad;
    if (x >= 0 && y >= 0 && x < cs.nx && y < cs.ny) slot[static_cast<std::size_t>(y) * cs.nx + x] = static_cast<int>(i);
  }
  std::vector<int> far(cells.size(), -1);
  for (std::size_t j = 0; j < pts.size(); ++j) {
    const int k = slot[cs.Of(pts[j])];
    if (k >= 0 && (far[k] < 0 || out[k].dot(pts[j]) > out[k].dot(pts[far[k]]))) far[k] = static_cast<int>(j);
  }
  std::vector<Vec2> ring;
  ring.reserve(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const int x = cells[i].x() - pad, y = cells[i].y() - pad;
    // A cell met twice by the ring (a neck) kept its last slot: its centre the first time.
    const bool own = x >= 0 && y >= 0 && x < cs.nx && y < cs.ny &&
                     slot[static_cast<std::size_t>(y) * cs.nx + x] == static_cast<int>(i);
    ring.push_back(own && far[i] >= 0 ? pts[far[i]] : cs.origin + cs.cell * Vec2(x + 0.5, y + 0.5));
  }
  Simplify(&ring, cs.cell);
  return Acceptable(ring, std::abs(SignedArea(ring)), least) ? ring : std::vector<Vec2>{};
}

// Standard deviation of 2-D points (x, y) along their minor principal axis.
double MinorSpread(const pcl::PointCloud<pcl::PointXYZ>& pc) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : pc) mean += Eigen::Vector2d(q.x, q.y);
  mean /= static_cast<double>(pc.size());
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (const auto& q : pc) {
    const Eigen::Vector2d v = Eigen::Vector2d(q.x, q.y) - mean;
    C.noalias() += v * v.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
  es.computeDirect(C / static_cast<double>(pc.size()), Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues()[0]));
}

// Boundary::kAlphaShape: PCL's ConcaveHull (qhull) on every boundary cell's
// first point and the occupied cells of a lattice no coarser than alpha, its
// largest ring simplified as Outline's and judged by its area before that;
// empty when not Acceptable.
std::vector<Vec2> AlphaShapeRing(const std::vector<Vec2>& pts, const CellStats& cs, double alpha, double least) {
  const int nx = cs.nx, ny = cs.ny;
  const int stride = std::max(1, static_cast<int>(alpha / cs.cell));
  pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
  auto occupied = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < nx && y < ny && cs.first[static_cast<std::size_t>(y) * nx + x] >= 0;
  };
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const int f = cs.first[static_cast<std::size_t>(y) * nx + x];
      if (f < 0) continue;
      bool keep = x % stride == 0 && y % stride == 0;
      for (int dy = -1; dy <= 1 && !keep; ++dy)
        for (int dx = -1; dx <= 1 && !keep; ++dx) keep = !occupied(x + dx, y + dy);
      if (keep) pc->push_back(pcl::PointXYZ(static_cast<float>(pts[f].x()), static_cast<float>(pts[f].y()), 0.f));
    }
  // qhull (which PCL lets write to stderr) is never given degenerate input:
  // fewer than 8 points, or a strip under about two cells wide (a noise-free
  // row of points is exactly collinear).
  if (pc->size() < 8 || MinorSpread(*pc) < 0.5 * cs.cell) return {};
  pcl::ConcaveHull<pcl::PointXYZ> ch;
  ch.setInputCloud(pc);
  ch.setAlpha(alpha);
  ch.setDimension(2);
  pcl::PointCloud<pcl::PointXYZ> hull;
  std::vector<pcl::Vertices> polys;
  try {
    ch.reconstruct(hull, polys);
  } catch (...) {
    return {};
  }
  std::vector<Vec2> best;
  double best_area = 0;
  for (const auto& v : polys) {
    std::vector<Vec2> poly;
    for (auto idx : v.vertices) poly.emplace_back(hull[idx].x, hull[idx].y);
    if (poly.size() >= 2 && poly.front() == poly.back()) poly.pop_back();
    const double a = std::abs(SignedArea(poly));
    if (poly.size() >= 3 && a > best_area) { best_area = a; best = std::move(poly); }
  }
  Simplify(&best, cs.cell);
  return Acceptable(best, best_area, least) ? best : std::vector<Vec2>{};
}

}  // namespace

std::vector<Vec2> ConcaveHull2D(const std::vector<Vec2>& pts, double alpha, Boundary method) {
  std::vector<Vec2> convex = ConvexHull2D(pts);
  if (pts.size() < 8 || convex.size() < 3) return convex;
  // Occupancy raster of the points (cell alpha/4, ≤ 512² cells).
  const double area = std::abs(SignedArea(convex));
  Eigen::AlignedBox2d box;
  for (const Vec2& v : convex) box.extend(v);
  double cell = 0.25 * alpha, perimeter = 0;
  for (std::size_t i = 0; i < convex.size(); ++i) perimeter += (convex[(i + 1) % convex.size()] - convex[i]).norm();
  const Vec2 size = box.sizes();
  while (size.x() / cell * (size.y() / cell) > 262144.0) cell *= 2;
  const int nx = static_cast<int>(size.x() / cell) + 1, ny = static_cast<int>(size.y() / cell) + 1;
  CellStats cs;
  cs.nx = nx, cs.ny = ny, cs.origin = box.min(), cs.cell = cell;
  cs.first.assign(static_cast<std::size_t>(nx) * ny, -1);
  std::size_t n = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    int& f = cs.first[cs.Of(pts[i])];
    if (f < 0) { f = static_cast<int>(i); ++n; }
  }
  // Nearly convex point sets (most box faces and table tops) keep the convex
  // hull: the raster, less the half cell that rasterising adds along the
  // boundary, covers at least 90 % of it.
  if (static_cast<double>(n) * cell * cell - 0.5 * perimeter * cell >= 0.9 * area) return convex;
  const double least = 0.5 * area;  // a ring that lost half the area is worse than the convex hull
  if (method == Boundary::kAlphaShape) {
    std::vector<Vec2> ring = AlphaShapeRing(pts, cs, alpha, least);
    if (ring.empty()) return convex;
    if (SignedArea(ring) < 0) std::reverse(ring.begin(), ring.end());
    return ring;
  }
  // The outline at raster resolution: the occupied cells closed by alpha (gaps
  // narrower than 2·alpha bridged, as in an alpha shape); where its ring
  // folds or crosses itself (spurs one cell wide), the same opened by one cell.
  const int r = std::max(1, static_cast<int>(std::lround(alpha / cell))), pad = r + 2;
  Raster g;
  g.nx = nx + 2 * pad;
  g.ny = ny + 2 * pad;
  g.on.assign(static_cast<std::size_t>(g.nx) * g.ny, 0);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x)
      g.on[static_cast<std::size_t>(y + pad) * g.nx + x + pad] = cs.first[static_cast<std::size_t>(y) * nx + x] >= 0;
  Morph(&g, r, true);
  Morph(&g, r, false);
  std::vector<Vec2> best = Outline(pts, cs, g, pad, least);
  if (best.empty()) {
    Morph(&g, 1, false);
    Morph(&g, 1, true);
    best = Outline(pts, cs, g, pad, least);
  }
  if (best.empty()) return convex;
  if (SignedArea(best) < 0) std::reverse(best.begin(), best.end());
  return best;
}

namespace {

// ---------------------------------------------------------------- models
struct Model {
  geometry::PrimitiveType type = geometry::PrimitiveType::kPlane;
  Vec3 n = Vec3::UnitZ(), c = Vec3::Zero(), a = Vec3::UnitZ();  // plane normal / centre|point / axis
  double d = 0, r = 0;                                            // plane offset n·p = d; radius
};

double Distance(const Model& m, const Vec3& p) {
  switch (m.type) {
    case geometry::PrimitiveType::kPlane: return m.n.dot(p) - m.d;
    case geometry::PrimitiveType::kCylinder: {
      const Vec3 v = p - m.c;
      return (v - v.dot(m.a) * m.a).norm() - m.r;
    }
    case geometry::PrimitiveType::kSphere: return (p - m.c).norm() - m.r;
  }
  return 1e9;
}

struct Context {
  const Frame& f;
  const PrimitiveOptions& o;
  Vec3 eye;
  double tol1 = std::min<double>(o.distance_threshold, f.max_tolerance);  // m at 1 m
  bool patches = false;  // the groups are smooth patches (organized and graph segmentations)
  double Tol(int i) const {
    const double z2 = (f.points[i].cast<double>() - eye).squaredNorm();
    return tol1 * std::max(1.0, z2);
  }
};

bool FitPlane(const Context& cx, const std::vector<int>& idx, Model* m) {
  if (idx.size() < 3) return false;
  Vec3 mean = Vec3::Zero();
  for (int i : idx) mean += cx.f.points[i].cast<double>();
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Vec3 v = cx.f.points[i].cast<double>() - mean;
    C.noalias() += v * v.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  Vec3 n = es.eigenvectors().col(0).normalized();
  if (!n.allFinite()) return false;
  if (n.dot(cx.eye - mean) < 0) n = -n;
  m->type = geometry::PrimitiveType::kPlane;
  m->n = n;
  m->c = mean;
  m->d = n.dot(mean);
  return true;
}

// Cylinder: axis ⟂ to the normals (smallest eigenvector of Σ n nᵀ), then an
// algebraic circle fit of the points projected along the axis.
bool FitCylinder(const Context& cx, const std::vector<int>& idx, Model* m) {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  int cnt = 0;
  for (int i : idx) {
    const Eigen::Vector3f& nf = cx.f.normals[i];
    if (!nf.allFinite()) continue;
    const Vec3 n = nf.cast<double>();
    N.noalias() += n * n.transpose();
    ++cnt;
  }
  if (cnt < 10) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(N);
  const Vec3 a = es.eigenvectors().col(0).normalized();
  Vec3 e1 = a.unitOrthogonal(), e2 = a.cross(e1);
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Vec3 b = Vec3::Zero();
  Vec3 origin = cx.f.points[idx[0]].cast<double>();
  for (int i : idx) {
    const Vec3 q = cx.f.points[i].cast<double>() - origin;
    const double u = q.dot(e1), v = q.dot(e2);
    const Vec3 row(u, v, 1);
    A.noalias() += row * row.transpose();
    b += row * (-(u * u + v * v));
  }
  const Vec3 s = A.ldlt().solve(b);
  const double cu = -s[0] / 2, cv = -s[1] / 2;
  const double r2 = cu * cu + cv * cv - s[2];
  if (!(r2 > 0) || !s.allFinite()) return false;
  const double r = std::sqrt(r2);
  if (r < cx.o.min_radius || r > cx.o.max_radius) return false;
  m->type = geometry::PrimitiveType::kCylinder;
  m->a = a;
  m->c = origin + cu * e1 + cv * e2;
  m->r = r;
  return true;
}

bool FitSphere(const Context& cx, const std::vector<int>& idx, Model* m) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  const Vec3 origin = cx.f.points[idx[0]].cast<double>();
  for (int i : idx) {
    const Vec3 q = cx.f.points[i].cast<double>() - origin;
    const Eigen::Vector4d row(q.x(), q.y(), q.z(), 1);
    A.noalias() += row * row.transpose();
    b += row * (-q.squaredNorm());
  }
  const Eigen::Vector4d s = A.ldlt().solve(b);
  if (!s.allFinite()) return false;
  const Vec3 c = -0.5 * s.head<3>();
  const double r2 = c.squaredNorm() - s[3];
  if (!(r2 > 0)) return false;
  const double r = std::sqrt(r2);
  if (r < cx.o.min_radius || r > cx.o.max_radius) return false;
  m->type = geometry::PrimitiveType::kSphere;
  m->c = origin + c;
  m->r = r;
  return true;
}

// RMS distance of points idx from model m (summed in idx's order).
double Rms(const Context& cx, const Model& m, const std::vector<int>& idx) {
  double ss = 0;
  for (int i : idx) {
    const double e = Distance(m, cx.f.points[i].cast<double>());
    ss += e * e;
  }
  return idx.empty() ? 0 : std::sqrt(ss / static_cast<double>(idx.size()));
}

void Inliers(const Context& cx, const Model& m, const std::vector<int>& idx, std::vector<int>* in,
             double* rms) {
  in->clear();
  double ss = 0;
  for (int i : idx) {
    const double e = Distance(m, cx.f.points[i].cast<double>());
    if (std::abs(e) < cx.Tol(i)) {
      in->push_back(i);
      ss += e * e;
    }
  }
  *rms = in->empty() ? 0 : std::sqrt(ss / static_cast<double>(in->size()));
}

// One fitted model with its inliers, before conversion to a Primitive.
struct Fitted {
  Model m;
  std::vector<int> inliers;
  double rms = 0;
  int segment = -1;
};

// Builds the Primitive (descriptors via MakePrimitive); false if degenerate.
bool ToPrimitive(const Context& cx, const Fitted& ft, const Vec3& up, geometry::Primitive* out) {
  const auto& P = cx.f.points;
  geometry::Shape shape;
  switch (ft.m.type) {
    case geometry::PrimitiveType::kPlane: {
      geometry::Plane pl;
      pl.normal = ft.m.n;
      pl.offset = ft.m.d;
      const Vec3 e1 = ft.m.n.unitOrthogonal(), e2 = ft.m.n.cross(e1);
      const Vec3 o = ft.m.n * ft.m.d;
      std::vector<Vec2> uv;
      uv.reserve(ft.inliers.size());
      for (int i : ft.inliers) {
        const Vec3 q = P[i].cast<double>() - o;
        uv.emplace_back(q.dot(e1), q.dot(e2));
      }
      std::vector<Vec2> hull = cx.o.concave_boundary ? ConcaveHull2D(uv, cx.o.hull_alpha, cx.o.boundary) : ConvexHull2D(uv);
      if (hull.size() < 3) return false;
      for (const Vec2& h : hull) pl.polygon.push_back(o + h.x() * e1 + h.y() * e2);
      pl.thickness = std::max(0.004, 4 * ft.rms);
      shape = std::move(pl);
      break;
    }
    case geometry::PrimitiveType::kCylinder: {
      double lo = 1e18, hi = -1e18;
      for (int i : ft.inliers) {
        const double t = (P[i].cast<double>() - ft.m.c).dot(ft.m.a);
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
      const double len = hi - lo;
      if (!(len > 0.005) || len > cx.o.max_cylinder_length) return false;
      geometry::Cylinder cy;
      cy.axis = ft.m.a;
      cy.point = ft.m.c + 0.5 * (lo + hi) * ft.m.a;
      cy.radius = ft.m.r;
      cy.length = len;
      shape = cy;
      break;
    }
    case geometry::PrimitiveType::kSphere: {
      geometry::Sphere sp;
      sp.center = ft.m.c;
      sp.radius = ft.m.r;
      shape = sp;
      break;
    }
  }
  auto made = geometry::MakePrimitive(0, std::move(shape), up);
  if (!made.ok()) return false;
  *out = std::move(made).value();
  out->fit.inlier_count = ft.inliers.size();
  out->fit.residual_rms = ft.rms;
  out->fit.segment_id = ft.segment;
  out->inliers = ft.inliers;
  return true;
}

void ConsiderCurved(const Context& cx, const std::vector<int>& idx, Fitted* best);

// Best of plane / cylinder / sphere on `idx` (LS fits, one refit on inliers).
Fitted BestLsModel(const Context& cx, const std::vector<int>& idx) {
  Fitted best;
  std::vector<int> in;
  double rms = 0;
  Model m;
  if (FitPlane(cx, idx, &m)) {
    Inliers(cx, m, idx, &in, &rms);
    if (in.size() >= 3 && FitPlane(cx, in, &m)) Inliers(cx, m, idx, &in, &rms);
    best.m = m;
    best.inliers = in;
    best.rms = rms;
  }
  const double explained = static_cast<double>(best.inliers.size()) / std::max<std::size_t>(1, idx.size());
  if (explained > 0.95) return best;  // clearly planar: skip the curved models
  ConsiderCurved(cx, idx, &best);
  return best;
}

// Cylinder and sphere (LS fits) on `idx`; one replaces *best when it
// has plane_preference × more inliers than a plane *best (or more than a
// curved one).
void ConsiderCurved(const Context& cx, const std::vector<int>& idx, Fitted* best_out) {
  Fitted& best = *best_out;
  auto consider = [&](bool ok, const Model& cand) {
    if (!ok) return;
    std::vector<int> cin;
    double crms = 0;
    Inliers(cx, cand, idx, &cin, &crms);
    if (static_cast<double>(cin.size()) > cx.o.plane_preference * static_cast<double>(best.inliers.size()) ||
        (best.m.type != geometry::PrimitiveType::kPlane && cin.size() > best.inliers.size())) {
      best.m = cand;
      best.inliers = std::move(cin);
      best.rms = crms;
    }
  };
  for (const auto t : {geometry::PrimitiveType::kCylinder, geometry::PrimitiveType::kSphere}) {
    const bool cyl = t == geometry::PrimitiveType::kCylinder;
    if (!(cyl ? cx.o.fit_cylinders : cx.o.fit_spheres)) continue;
    Model m;
    consider(cyl ? FitCylinder(cx, idx, &m) : FitSphere(cx, idx, &m), m);
  }
}

// Seeded RANSAC plane on idx (own implementation for the fast path).
bool RansacPlane(const Context& cx, const std::vector<int>& idx, std::mt19937* rng, Fitted* out) {
  if (idx.size() < 3) return false;
  std::uniform_int_distribution<std::size_t> pick(0, idx.size() - 1);
  std::size_t best_count = 0;
  Model best;
  const int iters = std::min(cx.o.max_iterations, 100);
  for (int it = 0; it < iters; ++it) {
    const Vec3 a = cx.f.points[idx[pick(*rng)]].cast<double>();
    const Vec3 b = cx.f.points[idx[pick(*rng)]].cast<double>();
    const Vec3 c = cx.f.points[idx[pick(*rng)]].cast<double>();
    Vec3 n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    Model m;
    m.n = n;
    m.d = n.dot(a);
    std::size_t count = 0;
    for (int i : idx)
      if (std::abs(Distance(m, cx.f.points[i].cast<double>())) < cx.Tol(i)) ++count;
    if (count > best_count) { best_count = count; best = m; }
  }
  if (best_count < 3) return false;
  Inliers(cx, best, idx, &out->inliers, &out->rms);
  Model refined;
  if (FitPlane(cx, out->inliers, &refined)) {
    Inliers(cx, refined, idx, &out->inliers, &out->rms);
    best = refined;
  }
  out->m = best;
  return true;
}

// Connected parts of `idx` (sorted) along the frame's k-NN graph, in order
// of their first point, each sorted.
std::vector<std::vector<int>> GraphComponents(const Frame& f, const std::vector<int>& idx) {
  internal::UnionFind uf(static_cast<int>(idx.size()));
  const int k = f.neighbor_k;
  for (std::size_t q = 0; q < idx.size(); ++q)
    for (int j = 0; j < k; ++j) {
      const int b = f.neighbors[static_cast<std::size_t>(idx[q]) * k + j];
      if (b < 0) break;
      const auto it = std::lower_bound(idx.begin(), idx.end(), b);  // idx is sorted
      if (it != idx.end() && *it == b) uf.Join(static_cast<int>(q), static_cast<int>(it - idx.begin()));
    }
  std::vector<int> part(idx.size(), -1);
  std::vector<std::vector<int>> out;
  for (std::size_t q = 0; q < idx.size(); ++q) {
    int& p = part[uf.Find(static_cast<int>(q))];
    if (p < 0) p = static_cast<int>(out.size()), out.emplace_back();
    out[p].push_back(idx[q]);
  }
  return out;
}

// Splits `idx` into 4-connected components on the image grid (continuity
// `max_gap` m per m of range per cell); without a grid, into its connected
// parts on the k-NN graph when the groups are patches (the graph
// segmentation), else returns {idx}.
std::vector<std::vector<int>> Components(const Context& cx, const std::vector<int>& idx,
                                         const std::vector<int>& cell_of) {
  std::vector<std::vector<int>> out;
  const Frame& f = cx.f;
  if (!f.on_grid() || cell_of.empty()) {
    if (cx.patches && f.neighbor_k > 0 && f.neighbors.size() == f.size() * f.neighbor_k)
      return GraphComponents(f, idx);
    out.push_back(idx);
    return out;
  }
  const int gw = f.grid_width, gh = f.grid_height;
  std::vector<int> local(f.grid.size(), -1);  // cell -> position in idx (sparse use)
  std::vector<int> touched;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    local[cell_of[idx[k]]] = static_cast<int>(k);
  }
  std::vector<char> seen(idx.size(), 0);
  const float gap = 0.015f * f.grid_step;
  std::vector<int> stack;
  for (std::size_t k0 = 0; k0 < idx.size(); ++k0) {
    if (seen[k0]) continue;
    std::vector<int> comp;
    stack.assign(1, static_cast<int>(k0));
    seen[k0] = 1;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      comp.push_back(idx[k]);
      const int cell = cell_of[idx[k]];
      const int r = cell / gw, c = cell % gw;
      const int nb[4] = {c > 0 ? cell - 1 : -1, c + 1 < gw ? cell + 1 : -1, r > 0 ? cell - gw : -1,
                         r + 1 < gh ? cell + gw : -1};
      const Eigen::Vector3f& p = f.points[idx[k]];
      const float lim = gap * (p - f.sensor_origin).norm();
      for (int nc : nb) {
        if (nc < 0) continue;
        const int j = local[nc];
        if (j < 0 || seen[j]) continue;
        if ((f.points[idx[j]] - p).squaredNorm() > lim * lim) continue;
        seen[j] = 1;
        stack.push_back(j);
      }
    }
    std::sort(comp.begin(), comp.end());
    out.push_back(std::move(comp));
  }
  return out;
}

std::vector<int> Minus(const std::vector<int>& idx, const std::vector<int>& remove_sorted) {
  std::vector<int> rest;
  rest.reserve(idx.size());
  std::set_difference(idx.begin(), idx.end(), remove_sorted.begin(), remove_sorted.end(),
                      std::back_inserter(rest));
  return rest;
}

// Fast method for one group of points (sorted indices): the best LS model;
// what it leaves (or everything, if it explains < 80%) is peeled by RANSAC
// planes / LS curved models, each model's inliers split into connected pieces.
std::vector<Fitted> FitGroup(const Context& cx, std::vector<int> idx, int segment, unsigned seed,
                             const std::vector<int>& cell_of) {
  std::vector<Fitted> out;
  if (static_cast<int>(idx.size()) < cx.o.min_inliers) return out;
  Fitted best = BestLsModel(cx, idx);
  const double explained = static_cast<double>(best.inliers.size()) / static_cast<double>(idx.size());
  if (explained >= 0.8) {
    best.segment = segment;
    std::sort(best.inliers.begin(), best.inliers.end());
    idx = Minus(idx, best.inliers);
    out.push_back(std::move(best));
  }
  std::mt19937 rng(seed);
  for (int round = 0; round < 8 && static_cast<int>(idx.size()) >= cx.o.min_inliers; ++round) {
    Fitted f;
    if (!RansacPlane(cx, idx, &rng, &f)) break;
    Fitted ls = BestLsModel(cx, idx);
    if (ls.m.type != geometry::PrimitiveType::kPlane &&
        ls.inliers.size() > cx.o.plane_preference * f.inliers.size())
      f = std::move(ls);
    std::sort(f.inliers.begin(), f.inliers.end());
    bool any = false;
    for (auto& comp : Components(cx, f.inliers, cell_of)) {
      if (static_cast<int>(comp.size()) < cx.o.min_inliers) continue;
      Fitted piece;
      piece.m = f.m;
      piece.segment = segment;
      piece.rms = Rms(cx, f.m, comp);
      piece.inliers = std::move(comp);
      out.push_back(std::move(piece));
      any = true;
    }
    idx = Minus(idx, f.inliers);
    if (!any) break;
  }
  return out;
}

// ---------------------------------------------------------------- Algorithm 1
pcl::PointCloud<pcl::PointXYZ>::Ptr Subcloud(const Frame& f, const std::vector<int>& idx) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
  pc->resize(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) (*pc)[k].getVector3fMap() = f.points[idx[k]];
  return pc;
}

pcl::PointCloud<pcl::Normal>::Ptr SubNormals(const Frame& f, const std::vector<int>& idx) {
  pcl::PointCloud<pcl::Normal>::Ptr pc(new pcl::PointCloud<pcl::Normal>);
  pc->resize(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    Eigen::Vector3f n = f.normals[idx[k]];
    if (!n.allFinite()) n = Eigen::Vector3f::UnitZ();
    (*pc)[k].getNormalVector3fMap() = n;
  }
  return pc;
}

std::vector<Fitted> Algorithm1(const Context& cx, std::vector<int> O, int segment) {
  const auto& o = cx.o;
  std::vector<Fitted> out;
  while (static_cast<int>(O.size()) > o.tau_min && static_cast<int>(O.size()) < o.tau_max) {
    auto pc = Subcloud(cx.f, O);
    auto nc = SubNormals(cx.f, O);
    struct Cand { pcl::PointIndices in; pcl::ModelCoefficients c; geometry::PrimitiveType t; };
    std::vector<Cand> cands;
    {
      pcl::SACSegmentation<pcl::PointXYZ> seg;
      seg.setOptimizeCoefficients(true);
      seg.setModelType(pcl::SACMODEL_PLANE);
      seg.setMethodType(pcl::SAC_RANSAC);
      seg.setMaxIterations(o.max_iterations);
      seg.setDistanceThreshold(o.distance_threshold);
      seg.setInputCloud(pc);
      Cand c; c.t = geometry::PrimitiveType::kPlane;
      seg.segment(c.in, c.c);
      if (c.c.values.size() == 4) cands.push_back(std::move(c));
    }
    if (o.fit_cylinders) {
      pcl::SACSegmentationFromNormals<pcl::PointXYZ, pcl::Normal> seg;
      seg.setOptimizeCoefficients(true);
      seg.setModelType(pcl::SACMODEL_CYLINDER);
      seg.setMethodType(pcl::SAC_RANSAC);
      seg.setNormalDistanceWeight(o.normal_weight);
      seg.setMaxIterations(o.max_iterations);
      seg.setDistanceThreshold(o.distance_threshold);
      seg.setRadiusLimits(o.min_radius, o.max_radius);
      seg.setInputCloud(pc);
      seg.setInputNormals(nc);
      Cand c; c.t = geometry::PrimitiveType::kCylinder;
      seg.segment(c.in, c.c);
      if (c.c.values.size() == 7 && c.c.values[6] > 0) cands.push_back(std::move(c));
    }
    if (o.fit_spheres) {
      pcl::SACSegmentation<pcl::PointXYZ> seg;
      seg.setOptimizeCoefficients(true);
      seg.setModelType(pcl::SACMODEL_SPHERE);
      seg.setMethodType(pcl::SAC_RANSAC);
      seg.setMaxIterations(o.max_iterations);
      seg.setDistanceThreshold(o.distance_threshold);
      seg.setRadiusLimits(o.min_radius, o.max_radius);
      seg.setInputCloud(pc);
      Cand c; c.t = geometry::PrimitiveType::kSphere;
      seg.segment(c.in, c.c);
      if (c.c.values.size() == 4 && c.c.values[3] > 0) cands.push_back(std::move(c));
    }
    const Cand* best = nullptr;
    double best_score = 0;
    for (const auto& c : cands) {
      const double score = static_cast<double>(c.in.indices.size()) *
                           (c.t == geometry::PrimitiveType::kPlane ? o.plane_preference : 1.0);
      if (score > best_score) { best_score = score; best = &c; }
    }
    if (!best || best->in.indices.empty()) break;
    Model m;
    m.type = best->t;
    const auto& v = best->c.values;
    if (best->t == geometry::PrimitiveType::kPlane) {
      Vec3 n(v[0], v[1], v[2]);
      double d = -v[3] / n.norm();
      n.normalize();
      m.n = n; m.d = d;
      Vec3 any = cx.f.points[O[best->in.indices[0]]].cast<double>();
      if (n.dot(cx.eye - any) < 0) { m.n = -n; m.d = -d; }
    } else if (best->t == geometry::PrimitiveType::kCylinder) {
      m.c = Vec3(v[0], v[1], v[2]);
      m.a = Vec3(v[3], v[4], v[5]).normalized();
      m.r = v[6];
    } else {
      m.c = Vec3(v[0], v[1], v[2]);
      m.r = v[3];
    }
    // Split the inliers by Euclidean clustering.
    pcl::IndicesPtr inl(new pcl::Indices(best->in.indices.begin(), best->in.indices.end()));
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(o.cluster_tolerance);
    ec.setMinClusterSize(1);
    ec.setMaxClusterSize(std::numeric_limits<int>::max());
    ec.setSearchMethod(tree);
    ec.setInputCloud(pc);
    ec.setIndices(inl);
    std::vector<pcl::PointIndices> clusters;
    ec.extract(clusters);
    for (const auto& cl : clusters) {
      if (static_cast<int>(cl.indices.size()) < o.min_inliers) continue;
      Fitted f;
      f.m = m;
      f.segment = segment;
      for (int k : cl.indices) f.inliers.push_back(O[k]);
      f.rms = Rms(cx, m, f.inliers);  // before sorting: the sum in the order the points came
      std::sort(f.inliers.begin(), f.inliers.end());
      out.push_back(std::move(f));
    }
    std::vector<char> taken(O.size(), 0);
    for (int k : best->in.indices) taken[k] = 1;
    std::vector<int> rest;
    for (std::size_t k = 0; k < O.size(); ++k) if (!taken[k]) rest.push_back(O[k]);
    O.swap(rest);
  }
  return out;
}

// A curved surface whose normals turn faster than the patch threshold (a thin
// pipe, seen along its length) splits into several patches, each well fitted
// by a plane; the convex merge joins them into one segment. Per segment of ≥ 2
// patches, a cylinder or sphere fitted to the whole segment replaces the
// patches' primitives when it explains curved_segment_share of the segment's
// points and no fewer than they did together.
void CurvedSegments(const Context& cx, const Segmentation& seg, const std::vector<std::vector<int>>& members,
                    const Vec3& up, std::vector<std::vector<geometry::Primitive>>* prims,
                    std::vector<std::vector<std::vector<int>>>* extra) {
  std::map<int, std::vector<int>> groups_of;  // segment -> patches
  for (std::size_t g = 0; g < members.size(); ++g)
    if (!members[g].empty() && seg.segment[members[g][0]] >= 0) groups_of[seg.segment[members[g][0]]].push_back(g);
  for (const auto& [segment, groups] : groups_of) {
    if (groups.size() < 2) continue;
    std::vector<int> idx;
    std::size_t explained = 0;
    for (int g : groups) {
      idx.insert(idx.end(), members[g].begin(), members[g].end());
      for (const auto& p : (*prims)[g]) explained += p.inliers.size();
    }
    std::sort(idx.begin(), idx.end());
    Fitted curved;
    ConsiderCurved(cx, idx, &curved);
    if (curved.inliers.size() < static_cast<std::size_t>(cx.o.min_inliers) || curved.inliers.size() < explained ||
        static_cast<double>(curved.inliers.size()) < cx.o.curved_segment_share * static_cast<double>(idx.size()))
      continue;
    curved.segment = segment;
    geometry::Primitive p;
    if (!ToPrimitive(cx, curved, up, &p)) continue;
    for (int g : groups) { (*prims)[g].clear(); (*extra)[g].clear(); }
    (*prims)[groups[0]].push_back(std::move(p));
    (*extra)[groups[0]].emplace_back();
  }
}

// ---------------------------------------------------------------- thin cylinders
// A pipe, bar or handle (radius thin_min_radius..thin_max_radius) turns its
// normals faster than the patch threshold and is seen with a depth noise
// comparable to its radius: it breaks into narrow strips that planes fit
// within tolerance, or (voxel grid, k-NN normals) into many small segments
// that no model explains. This pass pools what no primitive explains and the
// inliers of narrow planes (in-plane width ≤ 2 · thin_max_radius), looks for
// an elongated cylinder in the pool by RANSAC on oriented point pairs (axis
// n₁ × n₂; inliers within min(tolerance, thin_band) whose normal points
// away from the axis), refines it by least squares and keeps it when its
// connected inliers run at least thin_elongation · r along the axis. Narrow
// planes that it covers by half or more are replaced by it.

// In-plane extent of points `idx` on a plane of normal n along their minor
// principal axis (m).
double InPlaneWidth(const Context& cx, const Vec3& n, const std::vector<int>& idx) {
  if (idx.size() < 3) return 1e9;
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> uv;
  uv.reserve(idx.size());
  for (int i : idx) {
    const Vec3 q = cx.f.points[i].cast<double>();
    uv.emplace_back(q.dot(e1), q.dot(e2));
    mean += uv.back();
  }
  mean /= static_cast<double>(uv.size());
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (const auto& v : uv) C.noalias() += (v - mean) * (v - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
  const Eigen::Vector2d minor = es.eigenvectors().col(0);
  double lo = 1e18, hi = -1e18;
  for (const auto& v : uv) { const double t = v.dot(minor); lo = std::min(lo, t); hi = std::max(hi, t); }
  return hi - lo;
}

// ... of a plane primitive's inliers (1e9 for other primitives).
double PlaneWidth(const Context& cx, const geometry::Primitive& p) {
  const auto* pl = p.plane();
  return pl ? InPlaneWidth(cx, pl->normal, p.inliers) : 1e9;
}

// Cylinder through two oriented points (axis n₁ × n₂); false if ill-posed.
bool CylinderFromPair(const Context& cx, int i, int j, Model* m) {
  const Vec3 p1 = cx.f.points[i].cast<double>(), p2 = cx.f.points[j].cast<double>();
  const Vec3 n1 = cx.f.normals[i].cast<double>(), n2 = cx.f.normals[j].cast<double>();
  Vec3 a = n1.cross(n2);
  if (a.norm() < 0.15) return false;  // normals within ~9°: axis undetermined
  a.normalize();
  const Vec3 e1 = a.unitOrthogonal(), e2 = a.cross(e1);
  const Eigen::Vector2d P1(p1.dot(e1), p1.dot(e2)), P2(p2.dot(e1), p2.dot(e2));
  const Eigen::Vector2d N1 = Eigen::Vector2d(n1.dot(e1), n1.dot(e2)).normalized();
  const Eigen::Vector2d N2 = Eigen::Vector2d(n2.dot(e1), n2.dot(e2)).normalized();
  // P1 − r1·N1 = P2 − r2·N2 (the normals point away from the axis).
  Eigen::Matrix2d A;
  A << N1, -N2;
  const Eigen::Vector2d r = A.colPivHouseholderQr().solve(P1 - P2);
  if (!(r[0] > 0 && r[1] > 0) || std::abs(r[0] - r[1]) > 0.3 * (r[0] + r[1])) return false;
  m->type = geometry::PrimitiveType::kCylinder;
  m->a = a;
  m->r = 0.5 * (r[0] + r[1]);
  const Eigen::Vector2d C = P1 - r[0] * N1;
  m->c = C.x() * e1 + C.y() * e2 + p1.dot(a) * a;
  return m->r >= cx.o.thin_min_radius && m->r <= cx.o.thin_max_radius;
}

// Whether pool point i supports thin cylinder m: near the surface, and its
// normal within 45° of the direction away from the axis.
bool ThinInlier(const Context& cx, const Model& m, int i) {
  const Vec3 v = cx.f.points[i].cast<double>() - m.c;
  const Vec3 radial = v - v.dot(m.a) * m.a;
  const double d = radial.norm();
  if (std::abs(d - m.r) > std::min(cx.Tol(i), cx.o.thin_band)) return false;
  const Eigen::Vector3f& n = cx.f.normals[i];
  return !n.allFinite() || n.cast<double>().dot(radial) > 0.7 * d;
}

// Connected parts of `idx` (sorted), largest first, each sorted: points in
// 26-adjacent cells of a cluster_tolerance grid are connected (linear time; a
// k-d tree's radius searches cost more than the rest of the thin-cylinder search).
long CellKey(long x, long y, long z) { return ((x & 0x1FFFFF) << 42) | ((y & 0x1FFFFF) << 21) | (z & 0x1FFFFF); }

std::array<long, 3> CellOf(const Eigen::Vector3f& p, double cell) {
  return {static_cast<long>(std::floor(p.x() / cell)), static_cast<long>(std::floor(p.y() / cell)),
          static_cast<long>(std::floor(p.z() / cell))};
}

// Calls f(key) for the 27 cells around c (c itself included) until f
// returns true; whether it did.
template <class F>
bool AnyNeighbourCell(const std::array<long, 3>& c, F&& f) {
  for (long dx = -1; dx <= 1; ++dx)
    for (long dy = -1; dy <= 1; ++dy)
      for (long dz = -1; dz <= 1; ++dz)
        if (f(CellKey(c[0] + dx, c[1] + dy, c[2] + dz))) return true;
  return false;
}

std::vector<std::vector<int>> Clusters(const Context& cx, const std::vector<int>& idx) {
  if (idx.empty()) return {};
  const double cell = cx.o.cluster_tolerance;
  std::unordered_map<long, int> id;
  std::vector<std::array<long, 3>> cells;
  std::vector<int> of(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const std::array<long, 3> c = CellOf(cx.f.points[idx[k]], cell);
    auto [it, fresh] = id.try_emplace(CellKey(c[0], c[1], c[2]), static_cast<int>(cells.size()));
    if (fresh) cells.push_back(c);
    of[k] = it->second;
  }
  std::vector<int> parent(cells.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) { while (parent[x] != x) x = parent[x] = parent[parent[x]]; return x; };
  for (std::size_t c = 0; c < cells.size(); ++c)
    AnyNeighbourCell(cells[c], [&](long key) {
      auto it = id.find(key);
      if (it == id.end()) return false;
      const int a = find(static_cast<int>(c)), b = find(it->second);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
      return false;
    });
  std::vector<int> part(cells.size(), -1);
  std::vector<std::vector<int>> out;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    int& q = part[find(of[k])];
    if (q < 0) q = static_cast<int>(out.size()), out.emplace_back();
    out[q].push_back(idx[k]);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return out;
}

std::vector<int> LargestCluster(const Context& cx, const std::vector<int>& idx) {
  auto parts = Clusters(cx, idx);
  return parts.empty() ? std::vector<int>{} : std::move(parts.front());
}

// Geometric least squares (Gauss-Newton, 8 steps) of a cylinder's axis,
// axis point and radius on `idx`, starting from *m. Kasa's algebraic circle
// fit underestimates the radius of a short, noisy arc (a thin pipe seen from
// one side), so thin cylinders are refined on the distances themselves.
bool RefineCylinder(const Context& cx, const std::vector<int>& idx, Model* m) {
  if (idx.size() < 10) return false;
  Vec3 a = m->a.normalized(), c = m->c;
  double r = m->r;
  Vec3 mean = Vec3::Zero();
  for (int i : idx) mean += cx.f.points[i].cast<double>();
  mean /= static_cast<double>(idx.size());
  c += (mean - c).dot(a) * a;  // axis point at the data's centre: a well-conditioned tilt
  for (int step = 0; step < 8; ++step) {
    const Vec3 e1 = a.unitOrthogonal(), e2 = a.cross(e1);
    Eigen::Matrix<double, 5, 5> H = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
    for (int i : idx) {
      const Vec3 v = cx.f.points[i].cast<double>() - c;
      const double t = v.dot(a);
      const Vec3 w = v - t * a;
      const double d = w.norm();
      if (!(d > 1e-9)) continue;
      const Vec3 u = w / d;
      Eigen::Matrix<double, 5, 1> J;
      J << -u.dot(e1), -u.dot(e2), -t * u.dot(e1), -t * u.dot(e2), -1;
      H.noalias() += J * J.transpose();
      g += J * (d - r);
    }
    H.diagonal() *= 1.0 + 1e-6;
    const Eigen::Matrix<double, 5, 1> delta = H.ldlt().solve(-g);
    if (!delta.allFinite()) return false;
    c += delta[0] * e1 + delta[1] * e2;
    a = (a + delta[2] * e1 + delta[3] * e2).normalized();
    r += delta[4];
    if (delta.head<2>().norm() < 1e-6 && delta.segment<2>(2).norm() < 1e-6 && std::abs(delta[4]) < 1e-6) break;
  }
  if (!(r > 0) || !a.allFinite() || !c.allFinite()) return false;
  m->type = geometry::PrimitiveType::kCylinder;
  m->a = a;
  m->c = c;
  m->r = r;
  return true;
}

// The angle (rad) the points wrap around cylinder m's axis: 2π less the
// largest gap between their angles about it.
double ArcSpan(const Context& cx, const Model& m, const std::vector<int>& points) {
  if (points.size() < 2) return 0;
  const Vec3 u = m.a.unitOrthogonal(), w = m.a.cross(u);
  std::vector<double> phi;
  phi.reserve(points.size());
  for (int i : points) {
    const Vec3 v = cx.f.points[i].cast<double>() - m.c;
    phi.push_back(std::atan2(v.dot(w), v.dot(u)));
  }
  std::sort(phi.begin(), phi.end());
  double gap = 2 * M_PI - (phi.back() - phi.front());
  for (std::size_t k = 1; k < phi.size(); ++k) gap = std::max(gap, phi[k] - phi[k - 1]);
  return 2 * M_PI - gap;
}

// Checks and refines one hypothesis against the whole pool: its largest
// connected set of inliers, geometric refinement, radius and length limits.
bool AcceptThinCylinder(const Context& cx, const std::vector<int>& pool, Model best, Fitted* out) {
  auto inliers_of = [&](const Model& m) {
    std::vector<int> in;
    for (int i : pool) if (ThinInlier(cx, m, i)) in.push_back(i);
    if (static_cast<int>(in.size()) < cx.o.min_inliers) in.clear();  // not worth clustering
    return LargestCluster(cx, in);
  };
  std::vector<int> in = inliers_of(best);
  for (int round = 0; round < 3; ++round) {  // geometric least squares on the inliers
    Model refined = best;
    if (!RefineCylinder(cx, in, &refined) || refined.r > cx.o.thin_max_radius || refined.r < cx.o.thin_min_radius)
      break;
    std::vector<int> rin = inliers_of(refined);
    if (10 * rin.size() < 9 * in.size()) break;
    best = refined;
    in = std::move(rin);
  }
  if (static_cast<int>(in.size()) < cx.o.min_inliers) return false;
  double lo = 1e18, hi = -1e18, ss = 0;
  for (int i : in) {
    const Vec3 q = cx.f.points[i].cast<double>();
    const double t = (q - best.c).dot(best.a);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
    const double e = Distance(best, q);
    ss += e * e;
  }
  if (hi - lo < cx.o.thin_elongation * best.r) return false;
  // The residual must look like depth noise, not like two planes meeting at
  // an edge (blended normals there mimic a cylinder of a few cm).
  double sn = 0;
  for (int i : in) {
    const Vec3 q = cx.f.points[i].cast<double>();
    const double e = Distance(best, q);
    sn += e * e / std::max(1.0, (q - cx.eye).squaredNorm());
  }
  const double rms_n = std::sqrt(sn / static_cast<double>(in.size()));
  const double limit = cx.f.noise >= 0 ? std::max(0.001, cx.o.thin_noise_factor * cx.f.noise) : 0.5 * cx.o.thin_band;
  if (rms_n > limit) return false;
  // Curvature must be observed: one plane through the inliers fits them
  // markedly worse (a wide, flat stretch or two blended faces fit a large
  // radius about as well as a plane), or the inliers wrap around the axis
  // by thin_wrap or more (on a 2 cm voxel grid a 2.5 cm pipe's centroids are
  // smeared enough that a plane fits them only 1.37× worse).
  Model plane;
  if (FitPlane(cx, in, &plane) && ArcSpan(cx, best, in) < cx.o.thin_wrap) {
    const double rms = std::sqrt(ss / static_cast<double>(in.size()));
    if (Rms(cx, plane, in) < cx.o.thin_plane_ratio * rms) return false;
  }
  out->m = best;
  out->inliers = std::move(in);
  out->rms = std::sqrt(ss / static_cast<double>(out->inliers.size()));
  return true;
}

// One thin cylinder in `pool` (sorted), or false. Hypotheses come from
// oriented pairs within 1.5 · thin_max_radius of a random seed and are scored
// on the seed's neighbourhood (its 64 nearest pool points there) (a pipe may be 1 % of a registered scene's
// pool); the best few distinct ones are checked against the whole pool.
bool FindThinCylinder(const Context& cx, const std::vector<int>& pool, std::mt19937* rng, Fitted* out) {
  if (static_cast<int>(pool.size()) < cx.o.min_inliers) return false;
  auto pc = Subcloud(cx.f, pool);
  pcl::search::KdTree<pcl::PointXYZ> tree;
  tree.setInputCloud(pc);
  std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
  std::vector<int> nb;
  std::vector<float> d2;
  struct Hypothesis { int count; int seed; Model m; };
  std::vector<Hypothesis> hyp;
  const int iterations = std::min(1000, std::max(cx.o.max_iterations, static_cast<int>(pool.size() / 50)));
  for (int it = 0; it < iterations; ++it) {
    const std::size_t k = pick(*rng);
    if (!cx.f.normals[pool[k]].allFinite()) continue;
    if (tree.radiusSearch(static_cast<int>(k), 1.5 * cx.o.thin_max_radius, nb, d2, 64) < 10) continue;
    const int j = pool[nb[std::uniform_int_distribution<std::size_t>(0, nb.size() - 1)(*rng)]];
    Model m;
    if (!cx.f.normals[j].allFinite() || !CylinderFromPair(cx, pool[k], j, &m)) continue;
    int count = 0;
    for (int q : nb) count += ThinInlier(cx, m, pool[q]);
    if (count >= 10) hyp.push_back({count, pool[static_cast<int>(k)], m});
  }
  std::stable_sort(hyp.begin(), hyp.end(), [](const Hypothesis& a, const Hypothesis& b) { return a.count > b.count; });
  std::vector<Model> tried;
  for (const Hypothesis& h : hyp) {
    if (tried.size() >= 4) break;
    bool same = false;  // a seed on a cylinder already tried
    for (const Model& m : tried) same = same || ThinInlier(cx, m, h.seed);
    if (same) continue;
    tried.push_back(h.m);
    if (AcceptThinCylinder(cx, pool, h.m, out)) return true;
  }
  return false;
}

void ThinCylinders(const Context& cx, const Segmentation& seg, const Vec3& up,
                   std::vector<std::vector<geometry::Primitive>>* prims,
                   std::vector<std::vector<std::vector<int>>>* extra) {
  const std::size_t n = cx.f.points.size();
  std::vector<char> explained(n, 0), narrow(n, 0);
  for (std::size_t g = 0; g < prims->size(); ++g)
    for (std::size_t j = 0; j < (*prims)[g].size(); ++j) {
      const auto& p = (*prims)[g][j];
      const bool thin = PlaneWidth(cx, p) <= 2 * cx.o.thin_max_radius;
      for (int i : p.inliers) (thin ? narrow : explained)[i] = 1;
      for (int i : (*extra)[g][j]) (thin ? narrow : explained)[i] = 1;
    }
  std::vector<int> pool;
  for (std::size_t i = 0; i < n; ++i)
    if (!explained[i] || narrow[i]) pool.push_back(static_cast<int>(i));
  std::mt19937 rng(cx.o.seed);
  for (int found = 0; found < 8; ++found) {
    Fitted cyl;
    if (!FindThinCylinder(cx, pool, &rng, &cyl)) break;
    std::vector<char> in(n, 0);
    for (int i : cyl.inliers) in[i] = 1;
    // Narrow planes it covers by half or more give way; the others keep their points.
    for (auto& gp : *prims)
      for (const auto& p : gp) {
        if (!p.plane()) continue;
        std::size_t covered = 0;
        for (int i : p.inliers) covered += in[i];
        if (covered == 0 || 2 * covered >= p.inliers.size()) continue;
        for (int i : p.inliers) in[i] = 0;
      }
    std::vector<int> kept;
    for (int i : cyl.inliers) if (in[i]) kept.push_back(i);
    std::sort(kept.begin(), kept.end());
    // Its points outside the inlier band (and the other side's) are no seed for another.
    std::vector<int> shadow;
    for (int i : pool) {
      const Vec3 v = cx.f.points[i].cast<double>() - cyl.m.c;
      const double t = v.dot(cyl.m.a);
      if ((v - t * cyl.m.a).norm() < cyl.m.r + 2 * cx.o.thin_band) shadow.push_back(i);
    }
    pool = Minus(pool, shadow);
    if (static_cast<int>(kept.size()) < cx.o.min_inliers) continue;
    cyl.inliers = std::move(kept);
    int group = -1;
    for (std::size_t g = 0; g < prims->size(); ++g)
      for (std::size_t j = 0; j < (*prims)[g].size();) {
        const auto& p = (*prims)[g][j];
        std::size_t covered = 0;
        for (int i : p.inliers) covered += in[i];
        if (p.plane() && 2 * covered >= p.inliers.size()) {
          if (group < 0) group = static_cast<int>(g);
          (*prims)[g].erase((*prims)[g].begin() + j);
          (*extra)[g].erase((*extra)[g].begin() + j);
        } else {
          ++j;
        }
      }
    cyl.segment = seg.segment[cyl.inliers[0]];
    geometry::Primitive p;
    if (!ToPrimitive(cx, cyl, up, &p)) continue;
    if (group < 0) group = 0;
    if (prims->empty()) { prims->emplace_back(); extra->emplace_back(); }
    (*prims)[group].push_back(std::move(p));
    (*extra)[group].emplace_back();
  }
}

// ---------------------------------------------------------------- thin planar assemblies
// A hand wheel (rim and spokes), a grille or a rack: thin parts in one plane
// whose normals turn faster than the segmentation's smoothness, so that they
// break into segments each too small for a primitive (min_inliers) and their
// points stay unexplained (docs/PERCEPTION.md, "Thin planar assemblies").

// Whether plane f's inliers are thin parts: ≥ thin_plane_parts segments
// whose inliers are at most 2 · thin_max_radius wide in the plane, holding
// half of the inliers or more.
bool ThinParts(const Context& cx, const Segmentation& seg, const Fitted& f) {
  std::map<int, std::vector<int>> parts;
  for (int i : f.inliers)
    if (seg.segment[i] >= 0) parts[seg.segment[i]].push_back(i);
  int thin = 0;
  std::size_t held = 0;
  for (const auto& [segment, idx] : parts)
    if (InPlaneWidth(cx, f.m.n, idx) <= 2 * cx.o.thin_max_radius) ++thin, held += idx.size();
  return thin >= cx.o.thin_plane_parts && 2 * held >= f.inliers.size();
}

// Whether a point lies in or next to (26-adjacent) a cluster_tolerance cell
// holding an explained point: boundary slivers between primitives lie there,
// a free-standing assembly does not.
class NearExplained {
 public:
  NearExplained(const Context& cx, const std::vector<char>& explained) : cx_(cx) {
    for (std::size_t i = 0; i < explained.size(); ++i)
      if (explained[i]) {
        const auto c = CellOf(cx.f.points[i], cx.o.cluster_tolerance);
        cells_.insert(CellKey(c[0], c[1], c[2]));
      }
  }
  bool operator()(int i) const {
    return AnyNeighbourCell(CellOf(cx_.f.points[i], cx_.o.cluster_tolerance),
                            [&](long key) { return cells_.count(key) > 0; });
  }

 private:
  const Context& cx_;
  std::unordered_set<long> cells_;
};

// Share of a plane's boundary (sampled every cm) within cluster_tolerance of
// its inliers: ≈ 1 where the parts run all round (a wheel's rim), less where
// the hull bridges an open side (two legs and the seat's edge between them).
double RimShare(const Context& cx, const geometry::Plane& pl, const std::vector<int>& inliers) {
  const double r2 = cx.o.cluster_tolerance * cx.o.cluster_tolerance;
  std::size_t samples = 0, covered = 0;
  for (std::size_t k = 0; k < pl.polygon.size(); ++k) {
    const Vec3 a = pl.polygon[k], b = pl.polygon[(k + 1) % pl.polygon.size()];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
    for (int t = 0; t < steps; ++t) {
      const Vec3 q = a + (b - a) * (static_cast<double>(t) / steps);
      ++samples;
      for (int i : inliers)
        if ((cx.f.points[i].cast<double>() - q).squaredNorm() <= r2) { ++covered; break; }
    }
  }
  return samples ? static_cast<double>(covered) / static_cast<double>(samples) : 0;
}

// Whether plane f (its largest connected part of inliers, ≥ min_inliers) is
// a thin assembly: its parts span the plane (a narrow column of parts fixes
// no plane: the thin cylinders' case), lie away from explained surfaces, are
// thin (ThinParts) and run round the boundary of its hull; *p is the plane.
bool AcceptThinPlane(const Context& cx, const Segmentation& seg, const NearExplained& near, const Vec3& up,
                     Fitted* f, geometry::Primitive* p) {
  std::size_t touching = 0;
  for (int i : f->inliers) touching += near(i);
  if (InPlaneWidth(cx, f->m.n, f->inliers) <= 2 * cx.o.thin_max_radius || 2 * touching > f->inliers.size() ||
      !ThinParts(cx, seg, *f))
    return false;
  f->rms = Rms(cx, f->m, f->inliers);
  f->segment = seg.segment[f->inliers[0]];
  return ToPrimitive(cx, *f, up, p) && RimShare(cx, *p->plane(), f->inliers) >= cx.o.thin_plane_rim;
}

// The points no primitive explains, in connected clusters (cluster_tolerance
// cells): RANSAC planes are peeled off them, what each leaves is split into
// clusters again (at most 64 planes), and each accepted one becomes a plane
// primitive. Its boundary, the outer ring of the concave
// hull, covers the assembly's extent (a wheel's disc), not only the parts.
void ThinPlanes(const Context& cx, const Segmentation& seg, const std::vector<int>& lab, const Vec3& up,
                std::vector<std::vector<geometry::Primitive>>* prims,
                std::vector<std::vector<std::vector<int>>>* extra) {
  const std::size_t n = cx.f.points.size();
  std::vector<char> explained(n, 0);
  for (std::size_t g = 0; g < prims->size(); ++g)
    for (std::size_t j = 0; j < (*prims)[g].size(); ++j) {
      for (int i : (*prims)[g][j].inliers) explained[i] = 1;
      for (int i : (*extra)[g][j]) explained[i] = 1;
    }
  std::vector<int> pool;
  for (std::size_t i = 0; i < n; ++i)
    if (!explained[i]) pool.push_back(static_cast<int>(i));
  const NearExplained near(cx, explained);
  std::mt19937 rng(cx.o.seed);
  std::vector<std::vector<int>> work = Clusters(cx, pool);
  for (int peeled = 0; !work.empty() && peeled < 64;) {
    std::vector<int> idx = std::move(work.back());
    work.pop_back();
    if (static_cast<int>(idx.size()) < cx.o.min_inliers) continue;
    ++peeled;  // a RANSAC attempt on a cluster large enough
    Fitted f;
    if (!RansacPlane(cx, idx, &rng, &f)) continue;
    std::sort(f.inliers.begin(), f.inliers.end());
    for (auto& rest : Clusters(cx, Minus(idx, f.inliers))) work.push_back(std::move(rest));
    f.inliers = LargestCluster(cx, f.inliers);
    geometry::Primitive p;
    if (static_cast<int>(f.inliers.size()) < cx.o.min_inliers || !AcceptThinPlane(cx, seg, near, up, &f, &p)) continue;
    const int g = lab[f.inliers[0]];
    const int group = g >= 0 && g < static_cast<int>(prims->size()) ? g : 0;
    if (prims->empty()) { prims->emplace_back(); extra->emplace_back(); }
    (*prims)[group].push_back(std::move(p));
    (*extra)[group].emplace_back();
  }
}

}  // namespace

Result<PrimitiveSet> ExtractPrimitives(const Frame& frame, const Segmentation& seg,
                                       const PrimitiveOptions& o, const Eigen::Vector3d& up) {
  if (Status s = o.Validate(); !s) return s.error();
  Context cx{frame, o, frame.sensor_origin.cast<double>()};
  // Groups: patches when the segmentation has them (fit method), else segments.
  const bool use_patch = o.method == PrimitiveMethod::kFit && !seg.patch.empty();
  cx.patches = use_patch;
  const std::vector<int>& lab = use_patch ? seg.patch : seg.segment;
  const int groups = use_patch ? seg.patches : seg.segments;
  std::vector<std::vector<int>> members(std::max(groups, 0));
  for (std::size_t i = 0; i < lab.size(); ++i)
    if (lab[i] >= 0 && lab[i] < groups) members[lab[i]].push_back(static_cast<int>(i));
  std::vector<int> cell_of;  // processed index -> grid cell (grid frames)
  if (frame.on_grid()) {
    cell_of.assign(frame.points.size(), -1);
    for (std::size_t c = 0; c < frame.grid.size(); ++c)
      if (frame.grid[c] >= 0) cell_of[frame.grid[c]] = static_cast<int>(c);
  }
  std::vector<std::vector<geometry::Primitive>> prims(members.size());
  std::vector<std::vector<std::vector<int>>> extra(members.size());  // (groups)(prims) assigned points
#pragma omp parallel for schedule(dynamic, 1) num_threads(internal::Threads(o.threads))
  for (int g = 0; g < groups; ++g) {
    const int segment = members[g].empty() ? -1 : seg.segment[members[g][0]];
    std::vector<Fitted> fs = o.method == PrimitiveMethod::kFit
                                 ? FitGroup(cx, members[g], segment, o.seed + 7919u * g, cell_of)
                                 : Algorithm1(cx, members[g], segment);
    std::vector<const Fitted*> kept;
    for (auto& ft : fs) {
      geometry::Primitive p;
      if (ToPrimitive(cx, ft, up, &p)) {
        prims[g].push_back(std::move(p));
        kept.push_back(&ft);
      }
    }
    extra[g].assign(kept.size(), {});
    if (o.method == PrimitiveMethod::kFit && o.assign_distance > 0 && !kept.empty()) {
      std::vector<char> in(members[g].size(), 0);
      for (const Fitted* ft : kept)
        for (int i : ft->inliers) {
          auto it = std::lower_bound(members[g].begin(), members[g].end(), i);
          if (it != members[g].end() && *it == i) in[it - members[g].begin()] = 1;
        }
      for (std::size_t k = 0; k < members[g].size(); ++k) {
        if (in[k]) continue;
        const Vec3 q = frame.points[members[g][k]].cast<double>();
        int best = -1;
        double bd = o.assign_distance;
        for (std::size_t j = 0; j < kept.size(); ++j) {
          const double d = std::abs(Distance(kept[j]->m, q));
          if (d < bd) { bd = d; best = static_cast<int>(j); }
        }
        if (best >= 0) extra[g][best].push_back(members[g][k]);
      }
    }
  }
  if (use_patch) CurvedSegments(cx, seg, members, up, &prims, &extra);
  if (o.method == PrimitiveMethod::kFit && o.thin_cylinders && o.fit_cylinders) ThinCylinders(cx, seg, up, &prims, &extra);
  if (o.method == PrimitiveMethod::kFit && o.thin_planes) ThinPlanes(cx, seg, lab, up, &prims, &extra);
  PrimitiveSet out;
  out.label.assign(frame.points.size(), -1);
  for (std::size_t g = 0; g < prims.size(); ++g)
    for (std::size_t j = 0; j < prims[g].size(); ++j) {
      auto& p = prims[g][j];
      p.id = static_cast<int>(out.primitives.size()) + 1;
      const int k = static_cast<int>(out.primitives.size());
      for (int i : p.inliers) out.label[i] = k;
      for (int i : extra[g][j]) out.label[i] = k;
      out.primitives.push_back(std::move(p));
      out.group.push_back(static_cast<int>(g));
    }
  return out;
}

}  // namespace afford::perception
