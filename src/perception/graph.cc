// graph.cc — segmentation of clouds without an image grid: smooth patches on
// the k-NN graph, adjacent coplanar patches joined, patches merged into
// segments across convex boundaries (the organized path's criteria, on a graph).
#include "graph.h"

#include <nanoflann.hpp>
#include <omp.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <deque>

#include "organized.h"

namespace afford::perception::internal {

namespace {
// Point i's row of the k-NN graph from a search result nearest first that
// may hold i itself (duplicates at distance 0 can come before it).
template <class Index>
void KeepOthers(const Index* found, std::size_t n, int i, int k, int* row) {
  int m = 0;
  for (std::size_t j = 0; j < n && m < k; ++j)
    if (int(found[j]) != i) row[m++] = int(found[j]);
}
}  // namespace

std::vector<int> KnnGraphPcl(const std::vector<Eigen::Vector3f>& points, int k, int threads) {
  const int M = static_cast<int>(points.size());
  std::vector<int> nb(static_cast<std::size_t>(M) * k, -1);
  if (M < 2) return nb;
  pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
  pc->resize(points.size());
  for (int i = 0; i < M; ++i) (*pc)[i].getVector3fMap() = points[i];
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(pc);
#pragma omp parallel num_threads(threads)
  {
    pcl::Indices idx;
    std::vector<float> d2;
#pragma omp for schedule(static)
    for (int i = 0; i < M; ++i) {
      const int found = tree.nearestKSearch((*pc)[i], k + 1, idx, d2);
      KeepOthers(idx.data(), std::size_t(found), i, k, nb.data() + static_cast<std::size_t>(i) * k);
    }
  }
  return nb;
}

namespace {
// The processed points as a nanoflann dataset.
struct PointsAdaptor {
  const std::vector<Eigen::Vector3f>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};
}  // namespace

std::vector<int> KnnGraph(const std::vector<Eigen::Vector3f>& points, int k, int threads) {
  const int M = static_cast<int>(points.size());
  std::vector<int> nb(static_cast<std::size_t>(M) * k, -1);
  if (M < 2) return nb;
  // nanoflann's k-d tree (exact; leaf size 10): per query no allocation.
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>, PointsAdaptor, 3,
                                                   std::uint32_t>;
  const PointsAdaptor data{points};
  const Tree tree(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  const std::size_t kq = static_cast<std::size_t>(std::min(k + 1, M));
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::uint32_t> idx(kq);
    std::vector<float> d2(kq);
#pragma omp for schedule(static)
    for (int i = 0; i < M; ++i) {
      nanoflann::KNNResultSet<float, std::uint32_t> found(kq);
      found.init(idx.data(), d2.data());
      tree.findNeighbors(found, points[static_cast<std::size_t>(i)].data(), nanoflann::SearchParams());
      KeepOthers(idx.data(), found.size(), i, k, nb.data() + static_cast<std::size_t>(i) * k);
    }
  }
  return nb;
}

namespace {

// The offsets (dy, dx) of the smallest square window with at least 3k cells
// besides its centre, nearest first (ties in row order).
std::vector<std::pair<int, int>> NearestFirstWindow(int k, int* radius) {
  int R = 1;
  while ((2 * R + 1) * (2 * R + 1) - 1 < 3 * k) ++R;
  std::vector<std::pair<int, int>> offsets;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx)
      if (dy != 0 || dx != 0) offsets.push_back({dy, dx});
  std::stable_sort(offsets.begin(), offsets.end(), [](const auto& p, const auto& q) {
    return p.first * p.first + p.second * p.second < q.first * q.first + q.second * q.second;
  });
  *radius = R;
  return offsets;
}

}  // namespace

std::vector<int> GridKnnGraph(const Frame& f, int k, int threads) {
  const int M = static_cast<int>(f.size());
  std::vector<int> nb(static_cast<std::size_t>(M) * k, -1);
  // Offsets nearest first: after the first k candidates most of the others
  // are turned away by one comparison with the k-th best.
  int R = 0;
  const std::vector<std::pair<int, int>> offsets = NearestFirstWindow(k, &R);
  const int W = f.grid_width, H = f.grid_height;
  std::vector<std::ptrdiff_t> step;  // the offsets as cell index differences
  for (const auto& [dy, dx] : offsets) step.push_back(static_cast<std::ptrdiff_t>(dy) * W + dx);
#pragma omp parallel num_threads(threads)
  {
    std::vector<float> best_d(k);
    std::vector<int> best(k);
#pragma omp for schedule(static)
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) {
        const std::ptrdiff_t cell = static_cast<std::ptrdiff_t>(r) * W + c;
        const int a = f.grid[cell];
        if (a < 0) continue;
        const bool inside = r >= R && r < H - R && c >= R && c < W - R;
        const Eigen::Vector3f p = f.points[a];
        int m = 0;  // best[0, m) sorted by distance
        for (std::size_t i = 0; i < step.size(); ++i) {
          if (!inside) {
            const int y = r + offsets[i].first, x = c + offsets[i].second;
            if (y < 0 || y >= H || x < 0 || x >= W) continue;
          }
          const int b = f.grid[cell + step[i]];
          if (b < 0) continue;
          const float d = (f.points[b] - p).squaredNorm();
          if (m == k && d >= best_d[k - 1]) continue;
          int j = m < k ? m++ : k - 1;
          for (; j > 0 && best_d[j - 1] > d; --j) best_d[j] = best_d[j - 1], best[j] = best[j - 1];
          best_d[j] = d;
          best[j] = b;
        }
        std::copy(best.begin(), best.begin() + m, nb.begin() + static_cast<std::ptrdiff_t>(a) * k);
      }
  }
  return nb;
}

namespace {

struct Graph {
  const Frame& f;
  const std::vector<int>& nb;
  int k;
  int M() const { return static_cast<int>(f.size()); }
  // Neighbour j of a, −1 past the end of its list.
  int At(int a, int j) const { return nb[static_cast<std::size_t>(a) * k + j]; }
};

// A patch whose normals average to at least this length (they agree within
// about 35°) counts as flat whatever its noise: laser scans of rooms carry
// centimetres of range noise.
constexpr double kFlatNormals = 0.8;
// Graph steps into each patch for the convexity votes (the organized path
// steps 4 cells).
constexpr int kDepth = 4;

struct PatchStats {
  Eigen::Vector3f c = Eigen::Vector3f::Zero();  // centroid
  Eigen::Vector3f n = Eigen::Vector3f::Zero();  // plane normal, on the side of the points' normals
  float rms = 0;                                // plane residual RMS (m)
  bool planar = false;                          // flat: RMS within the tolerance or normals agreeing
};

std::vector<PatchStats> Stats(const Frame& f, const std::vector<int>& label, int labels, double planar_rms) {
  std::vector<Eigen::Vector3d> sum(labels, Eigen::Vector3d::Zero()), nsum(labels, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> sq(labels, Eigen::Matrix3d::Zero());
  std::vector<int> count(labels, 0);
  for (std::size_t i = 0; i < label.size(); ++i) {
    const int l = label[i];
    if (l < 0) continue;
    const Eigen::Vector3d p = f.points[i].cast<double>();
    sum[l] += p;
    sq[l].noalias() += p * p.transpose();
    count[l] += 1;
    if (f.normals[i].allFinite()) nsum[l] += f.normals[i].cast<double>();
  }
  std::vector<PatchStats> out(labels);
  for (int l = 0; l < labels; ++l) {
    if (count[l] < 3) continue;
    const Eigen::Vector3d mean = sum[l] / count[l];
    const Eigen::Matrix3d C = sq[l] / count[l] - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(C);
    Eigen::Vector3d n = es.eigenvectors().col(0).normalized();
    if (!n.allFinite()) continue;
    if (n.dot(nsum[l]) < 0) n = -n;
    out[l].c = mean.cast<float>();
    out[l].n = n.cast<float>();
    out[l].rms = static_cast<float>(std::sqrt(std::max(0.0, es.eigenvalues()[0])));
    out[l].planar = out[l].rms <= planar_rms || nsum[l].norm() >= kFlatNormals * count[l];
  }
  return out;
}

// Unlabelled points take a labelled graph neighbour's label: breadth first
// along the lists, then from their own lists until nothing changes.
void Fill(const Graph& g, std::vector<int>* label) {
  std::vector<int>& L = *label;
  std::deque<int> q;
  for (int a = 0; a < g.M(); ++a)
    if (L[a] >= 0) q.push_back(a);
  while (!q.empty()) {
    const int a = q.front();
    q.pop_front();
    for (int j = 0; j < g.k; ++j) {
      const int b = g.At(a, j);
      if (b < 0) break;
      if (L[b] >= 0) continue;
      L[b] = L[a];
      q.push_back(b);
    }
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (int a = 0; a < g.M(); ++a) {
      if (L[a] >= 0) continue;
      for (int j = 0; j < g.k && L[a] < 0; ++j) {
        const int b = g.At(a, j);
        if (b < 0) break;
        if (L[b] >= 0) L[a] = L[b], changed = true;
      }
    }
  }
}

// Dense labels from disjoint sets over labels: roots numbered in order.
std::vector<int> Roots(UnionFind* uf, int labels, int* count) {
  std::vector<int> id(labels, -1);
  *count = 0;
  for (int l = 0; l < labels; ++l) {
    const int r = uf->Find(l);
    if (id[r] < 0) id[r] = (*count)++;
    id[l] = id[r];
  }
  return id;
}

std::uint64_t Key(int a, int b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}

// Graph edges between different labels as (pair key, edge) in key order.
std::vector<std::pair<std::uint64_t, std::pair<int, int>>> Boundary(const Graph& g, const std::vector<int>& L) {
  std::vector<std::pair<std::uint64_t, std::pair<int, int>>> e;
  for (int a = 0; a < g.M(); ++a) {
    if (L[a] < 0) continue;
    for (int j = 0; j < g.k; ++j) {
      const int b = g.At(a, j);
      if (b < 0) break;
      if (L[b] >= 0 && L[b] != L[a]) e.push_back({Key(L[a], L[b]), {a, b}});
    }
  }
  std::sort(e.begin(), e.end());
  return e;
}

// 1.–2. Smooth patches of min_patch_cells points or more (−1: none).
std::vector<int> SmoothPatches(const Graph& g, const SegmentationOptions& o, int* patches) {
  const Frame& f = g.f;
  const float cos_a = static_cast<float>(std::cos(o.graph_angle));
  const float sin_a = static_cast<float>(std::sin(o.graph_angle));
  // A point takes part when its normal is known and it lies on no crease.
  std::vector<char> usable(g.M());
  for (int a = 0; a < g.M(); ++a)
    usable[a] = f.normals[a].allFinite() && (f.curvature.empty() || f.curvature[a] <= o.graph_curvature);
  const float sin2 = sin_a * sin_a;
  auto smooth = [&](int a, int b) {
    const Eigen::Vector3f& na = f.normals[a];
    const Eigen::Vector3f& nb = f.normals[b];
    const float c = na.dot(nb);
    if (std::abs(c) < cos_a) return false;
    const Eigen::Vector3f m = c >= 0 ? Eigen::Vector3f(na + nb) : Eigen::Vector3f(na - nb);
    const Eigen::Vector3f d = f.points[b] - f.points[a];
    const float md = m.dot(d);
    return md * md <= sin2 * m.squaredNorm() * d.squaredNorm();
  };
  // Edges judged in parallel, joined in order (the same sets for any thread count).
  std::vector<char> edge(static_cast<std::size_t>(g.M()) * g.k, 0);
#pragma omp parallel for schedule(static) num_threads(Threads(o.threads))
  for (int a = 0; a < g.M(); ++a) {
    if (!usable[a]) continue;
    for (int j = 0; j < g.k; ++j) {
      const int b = g.At(a, j);
      if (b < 0) break;
      edge[static_cast<std::size_t>(a) * g.k + j] = usable[b] && smooth(a, b);
    }
  }
  UnionFind uf(g.M());
  for (int a = 0; a < g.M(); ++a)
    for (int j = 0; j < g.k; ++j)
      if (edge[static_cast<std::size_t>(a) * g.k + j]) uf.Join(a, g.At(a, j));
  std::vector<int> size(g.M(), 0), id(g.M(), -1), label(g.M(), -1);
  for (int a = 0; a < g.M(); ++a) size[uf.Find(a)] += 1;
  *patches = 0;
  for (int a = 0; a < g.M(); ++a) {
    const int r = uf.Find(a);
    if (size[r] < o.min_patch_cells) continue;
    if (id[r] < 0) id[r] = (*patches)++;
    label[a] = id[r];
  }
  return label;
}

// 3. Adjacent planar patches on one plane become one patch.
std::vector<int> JoinCoplanar(const Graph& g, const SegmentationOptions& o, std::vector<int> label,
                              int* patches) {
  const double pd = o.graph_plane_distance;
  if (!(pd > 0)) return label;
  const auto st = Stats(g.f, label, *patches, 0.5 * pd);
  const float cos_a = static_cast<float>(std::cos(o.graph_angle));
  UnionFind uf(*patches);
  const auto edges = Boundary(g, label);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (e > 0 && edges[e].first == edges[e - 1].first) continue;
    const int A = label[edges[e].second.first], B = label[edges[e].second.second];
    const PatchStats &a = st[A], &b = st[B];
    if (!a.planar || !b.planar || std::abs(a.n.dot(b.n)) < cos_a) continue;
    const float tol = std::max<float>(pd, 2 * std::max(a.rms, b.rms));
    if (std::abs(a.n.dot(b.c - a.c)) < tol && std::abs(b.n.dot(a.c - b.c)) < tol) uf.Join(A, B);
  }
  const std::vector<int> id = Roots(&uf, *patches, patches);
  for (int& l : label)
    if (l >= 0) l = id[l];
  return label;
}

// The point `steps` graph steps from a into its own label, each step to the
// neighbour farthest from `away`: boundary points have blended normals and
// their positions say little about the angle between the two surfaces.
int Deeper(const Graph& g, const std::vector<int>& L, int a, const Eigen::Vector3f& away, int steps) {
  float best = (g.f.points[a] - away).squaredNorm();
  for (int s = 0; s < steps; ++s) {
    int next = a;
    for (int j = 0; j < g.k; ++j) {
      const int b = g.At(a, j);
      if (b < 0) break;
      const float d = (g.f.points[b] - away).squaredNorm();
      if (L[b] == L[a] && d > best) best = d, next = b;
    }
    if (next == a) break;
    a = next;
  }
  return a;
}

// 4. Segments: patches joined across boundaries that are convex in most of
//    their edges (LCCP's criterion between points a few steps inside either
//    patch; a planar patch votes with its plane normal).
std::vector<int> ConvexSegments(const Graph& g, const SegmentationOptions& o, const std::vector<int>& patch,
                                int patches, int* segments) {
  const Frame& f = g.f;
  const auto st = Stats(f, patch, patches, 0.5 * o.graph_plane_distance);
  const float step = static_cast<float>(0.5 * o.step_tolerance);
  auto normal = [&](int a) { return st[patch[a]].planar ? st[patch[a]].n : f.normals[a]; };
  UnionFind uf(patches);
  const auto edges = Boundary(g, patch);
  for (std::size_t e = 0; e < edges.size();) {
    std::size_t end = e;
    int convex = 0, total = 0;
    for (; end < edges.size() && edges[end].first == edges[e].first; ++end) {
      const auto [a0, b0] = edges[end].second;
      const int a = Deeper(g, patch, a0, f.points[b0], kDepth), b = Deeper(g, patch, b0, f.points[a0], kDepth);
      const Eigen::Vector3f na = normal(a), nb = normal(b);
      if (!na.allFinite() || !nb.allFinite()) continue;
      // Convex (or flat): each side lies on or behind the other's tangent
      // plane. Unlike the normals' angle alone, this also parts a step
      // between parallel surfaces (a box top above its table).
      convex += na.dot(f.points[b] - f.points[a]) <= step && nb.dot(f.points[a] - f.points[b]) <= step ? 1 : 0;
      total += 1;
    }
    if (total >= 3 && 2 * convex > total) uf.Join(patch[edges[e].second.first], patch[edges[e].second.second]);
    e = end;
  }
  return Roots(&uf, patches, segments);
}

}  // namespace

Segmentation GraphSegment(const Frame& f, const SegmentationOptions& o) {
  std::vector<int> own;
  int k = f.neighbor_k;
  if (k <= 0 || f.neighbors.size() != f.size() * static_cast<std::size_t>(k)) {
    k = 16;
    own = KnnGraph(f.points, k, Threads(o.threads));
  }
  const Graph g{f, own.empty() ? f.neighbors : own, k};
  Segmentation seg;
  std::vector<int> label = SmoothPatches(g, o, &seg.patches);
  Fill(g, &label);
  seg.patch = JoinCoplanar(g, o, std::move(label), &seg.patches);
  const std::vector<int> seg_of = ConvexSegments(g, o, seg.patch, seg.patches, &seg.segments);
  seg.segment.assign(f.size(), -1);
  for (std::size_t i = 0; i < f.size(); ++i)
    if (seg.patch[i] >= 0) seg.segment[i] = seg_of[seg.patch[i]];
  return seg;
}

}  // namespace afford::perception::internal
