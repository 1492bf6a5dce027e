// organized.cc — fast path on the image grid: integral-image normals, smooth
// patch growing, convex patch merging (LCCP's convexity criterion, patch level).
#include "organized.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <Eigen/Eigenvalues>
#include <deque>
#include <limits>
#include <map>
#include <numeric>

#include "afford/core/threads.h"
#include "graph.h"

namespace afford::perception::internal {

int Threads(int requested) { return ResolveThreads(requested); }

namespace {

// Integral image of (x, y, z, count) over the grid, (gh+1)×(gw+1).
struct Integral {
  int w = 0, h = 0;
  std::vector<std::array<double, 4>> s;
  const std::array<double, 4>& at(int r, int c) const { return s[static_cast<std::size_t>(r) * (w + 1) + c]; }
  // Sum over rows [r0, r1], cols [c0, c1] (inclusive, clamped).
  std::array<double, 4> Sum(int r0, int r1, int c0, int c1) const {
    r0 = std::max(r0, 0); c0 = std::max(c0, 0);
    r1 = std::min(r1, h - 1); c1 = std::min(c1, w - 1);
    std::array<double, 4> out{0, 0, 0, 0};
    if (r0 > r1 || c0 > c1) return out;
    const auto& a = at(r1 + 1, c1 + 1);
    const auto& b = at(r0, c1 + 1);
    const auto& c = at(r1 + 1, c0);
    const auto& d = at(r0, c0);
    for (int k = 0; k < 4; ++k) out[k] = a[k] - b[k] - c[k] + d[k];
    return out;
  }
};

}  // namespace

void GridNormals(const PreprocessOptions& o, Frame* f) {
  const int gw = f->grid_width, gh = f->grid_height;
  Integral I;
  I.w = gw;
  I.h = gh;
  I.s.assign(static_cast<std::size_t>(gw + 1) * (gh + 1), {0, 0, 0, 0});
  for (int r = 0; r < gh; ++r) {
    std::array<double, 4> row{0, 0, 0, 0};
    for (int c = 0; c < gw; ++c) {
      const int id = f->grid[static_cast<std::size_t>(r) * gw + c];
      if (id >= 0) {
        const auto& p = f->points[id];
        row[0] += p.x(); row[1] += p.y(); row[2] += p.z(); row[3] += 1;
      }
      const auto& up = I.s[static_cast<std::size_t>(r) * (gw + 1) + c + 1];
      auto& cur = I.s[static_cast<std::size_t>(r + 1) * (gw + 1) + c + 1];
      for (int k = 0; k < 4; ++k) cur[k] = up[k] + row[k];
    }
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  f->normals.assign(f->points.size(), Eigen::Vector3f::Constant(nan));
  const Eigen::Vector3f eye = f->sensor_origin;
  const double jump = o.max_depth_change;
  const int W0 = o.normal_window;
#pragma omp parallel for schedule(static) num_threads(Threads(o.threads))
  for (int r = 0; r < gh; ++r) {
    for (int c = 0; c < gw; ++c) {
      const int id = f->grid[static_cast<std::size_t>(r) * gw + c];
      if (id < 0) continue;
      const Eigen::Vector3d p = f->points[id].cast<double>();
      const double rng = (p - eye.cast<double>()).norm();
      for (int w = W0; w >= 1; w = (w == 1 ? 0 : std::max(1, w / 2))) {
        auto mean = [&](int r0, int r1, int c0, int c1, Eigen::Vector3d* m) {
          auto s = I.Sum(r0, r1, c0, c1);
          if (s[3] < 1) return false;
          *m = Eigen::Vector3d(s[0], s[1], s[2]) / s[3];
          return std::abs((*m - eye.cast<double>()).norm() - rng) < jump * rng * w;
        };
        Eigen::Vector3d R, L, D, U;
        if (!mean(r - w, r + w, c + 1, c + w, &R) || !mean(r - w, r + w, c - w, c - 1, &L) ||
            !mean(r + 1, r + w, c - w, c + w, &D) || !mean(r - w, r - 1, c - w, c + w, &U))
          continue;
        Eigen::Vector3d n = (R - L).cross(D - U);
        const double len = n.norm();
        if (!(len > 0)) continue;
        n /= len;
        if (n.dot(eye.cast<double>() - p) < 0) n = -n;
        f->normals[id] = n.cast<float>();
        break;
      }
    }
  }
}

float GridNoise(const Frame& f) {
  const int gw = f.grid_width, gh = f.grid_height;
  std::vector<float> rms;
  rms.reserve(static_cast<std::size_t>(gw / 4 + 1) * (gh / 4 + 1));
  std::vector<Eigen::Vector3d> win;
  for (int r = 2; r + 2 < gh; r += 4)
    for (int c = 2; c + 2 < gw; c += 4) {
      const int id = f.grid[static_cast<std::size_t>(r) * gw + c];
      if (id < 0) continue;
      const double range = (f.points[id] - f.sensor_origin).norm();
      win.clear();
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int dr = -2; dr <= 2; ++dr)
        for (int dc = -2; dc <= 2; ++dc) {
          const int j = f.grid[static_cast<std::size_t>(r + dr) * gw + c + dc];
          if (j < 0 || std::abs((f.points[j] - f.sensor_origin).norm() - range) > 0.05 * range) continue;
          win.push_back((f.points[j] - f.points[id]).cast<double>());
          mean += win.back();
        }
      if (win.size() < 12) continue;
      mean /= static_cast<double>(win.size());
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      for (const auto& v : win) C.noalias() += (v - mean) * (v - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(C / static_cast<double>(win.size()), Eigen::EigenvaluesOnly);
      rms.push_back(static_cast<float>(std::sqrt(std::max(0.0, es.eigenvalues()[0])) /
                                       std::max(1.0, range * range)));
    }
  if (rms.empty()) return -1;
  std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
  return rms[rms.size() / 2];
}

namespace {


// The 4-neighbours of a grid cell (left, right, up, down), −1 off the grid.
inline void GridNeighbors(int cell, int gw, int gh, int nb[4]) {
  const int r = cell / gw, c = cell % gw;
  nb[0] = c > 0 ? cell - 1 : -1;
  nb[1] = c + 1 < gw ? cell + 1 : -1;
  nb[2] = r > 0 ? cell - gw : -1;
  nb[3] = r + 1 < gh ? cell + gw : -1;
}

}  // namespace

std::vector<int> FillAndMerge(const Frame& f, std::vector<int>* cell_label, int labels,
                              const std::vector<int>* group,
                              const std::vector<Eigen::Vector3f>* label_normal,
                              const SegmentationOptions& o, int* segments_out) {
  const int gw = f.grid_width, gh = f.grid_height;
  const std::size_t cells = static_cast<std::size_t>(gw) * gh;
  const Eigen::Vector3f eye = f.sensor_origin;
  const float dist_k = static_cast<float>(o.neighbor_distance * f.grid_step);
  auto id_at = [&](std::size_t cell) { return f.grid[cell]; };
  auto near = [&](int a, int b) {
    const float rng = (f.points[a] - eye).norm();
    return (f.points[a] - f.points[b]).squaredNorm() < (dist_k * rng) * (dist_k * rng);
  };
  auto has_normal = [&](int a) { return std::isfinite(f.normals[a].x()); };
  std::vector<int>& cell_patch = *cell_label;
  const int patches = labels;
  // 3. Fill unassigned cells (edges, small patches) from their neighbours,
  //    breadth first so that each side of an edge takes its half.
  {
    std::deque<int> q;
    for (std::size_t cell = 0; cell < cells; ++cell)
      if (cell_patch[cell] >= 0) q.push_back(static_cast<int>(cell));
    while (!q.empty()) {
      const int cell = q.front();
      q.pop_front();
      const int a = id_at(cell);
      int nb[4];
      GridNeighbors(cell, gw, gh, nb);
      for (int nc : nb) {
        if (nc < 0 || cell_patch[nc] >= 0) continue;
        const int b = id_at(nc);
        if (b < 0 || !near(a, b)) continue;
        cell_patch[nc] = cell_patch[cell];
        q.push_back(nc);
      }
    }
  }
  // 4. Convexity of patch boundaries, measured between cells `depth` cells
  //    away from the boundary on either side (edge cells have blended normals).
  const int depth = 4;
  std::map<std::pair<int, int>, std::array<int, 2>> votes;  // (a<b) -> {convex, total}
  const float tol = static_cast<float>(std::sin(o.convex_tolerance));
  for (int r = 0; r < gh; ++r) {
    for (int c = 0; c < gw; ++c) {
      const int cell = r * gw + c;
      const int pa = cell_patch[cell];
      if (pa < 0) continue;
      for (int dir = 0; dir < 2; ++dir) {  // right, down
        const int dr = dir, dc = 1 - dir;
        const int r2 = r + dr, c2 = c + dc;
        if (r2 >= gh || c2 >= gw) continue;
        const int cell2 = r2 * gw + c2;
        const int pb = cell_patch[cell2];
        if (pb < 0 || pb == pa) continue;
        if (!near(id_at(cell), id_at(cell2))) continue;
        // Deeper cells: step back on side a, forward on side b. A label with a
        // model normal (plane) uses it; others need a deeper cell's normal.
        const bool la = label_normal && (*label_normal)[pa].allFinite();
        const bool lb = label_normal && (*label_normal)[pb].allFinite();
        int ia = -1, ib = -1;
        for (int k = depth; k >= 1 && ia < 0; --k) {
          const int rr = r - k * dr, cc = c - k * dc;
          if (rr < 0 || cc < 0) continue;
          const int ce = rr * gw + cc;
          if (cell_patch[ce] == pa && id_at(ce) >= 0 && (la || has_normal(id_at(ce)))) ia = id_at(ce);
        }
        for (int k = depth; k >= 1 && ib < 0; --k) {
          const int rr = r2 + k * dr, cc = c2 + k * dc;
          if (rr >= gh || cc >= gw) continue;
          const int ce = rr * gw + cc;
          if (cell_patch[ce] == pb && id_at(ce) >= 0 && (lb || has_normal(id_at(ce)))) ib = id_at(ce);
        }
        if (ia < 0 && la) ia = id_at(cell);
        if (ib < 0 && lb) ib = id_at(cell2);
        if (ia < 0 || ib < 0) continue;
        Eigen::Vector3f d = f.points[ia] - f.points[ib];
        const float len = d.norm();
        if (!(len > 0)) continue;
        d /= len;
        const Eigen::Vector3f na = la ? (*label_normal)[pa] : f.normals[ia];
        const Eigen::Vector3f nb = lb ? (*label_normal)[pb] : f.normals[ib];
        const float s = (na - nb).dot(d);
        auto& v = votes[{std::min(pa, pb), std::max(pa, pb)}];
        v[0] += s > -tol ? 1 : 0;
        v[1] += 1;
      }
    }
  }
  UnionFind uf(patches);
  for (const auto& [key, v] : votes)
    if (v[1] >= 3 && 2 * v[0] > v[1]) uf.Join(key.first, key.second);
  if (group) {
    // Same group: merge unless the boundary is clearly concave.
    std::map<int, int> first;
    for (int l = 0; l < patches; ++l) {
      auto [it, ins] = first.try_emplace((*group)[l], l);
      if (ins) continue;
      for (int m = it->second; m < l; ++m) {
        if ((*group)[m] != (*group)[l]) continue;
        auto v = votes.find({m, l});
        if (v != votes.end() && v->second[1] >= 3 && 2 * v->second[0] <= v->second[1]) continue;
        uf.Join(m, l);
      }
    }
  }

  std::vector<int> seg_id(patches, -1);
  int segments = 0;
  for (int p = 0; p < patches; ++p) {
    const int root = uf.Find(p);
    if (seg_id[root] < 0) seg_id[root] = segments++;
    seg_id[p] = seg_id[root];
  }
  *segments_out = segments;
  return seg_id;
}

Segmentation OrganizedSegment(const Frame& f, const SegmentationOptions& o) {
  const int gw = f.grid_width, gh = f.grid_height;
  const std::size_t cells = static_cast<std::size_t>(gw) * gh;
  const Eigen::Vector3f eye = f.sensor_origin;
  const float cos_angle = static_cast<float>(std::cos(o.neighbor_angle));
  const float dist_k = static_cast<float>(o.neighbor_distance * f.grid_step);
  auto id_at = [&](std::size_t cell) { return f.grid[cell]; };
  // Continuity between two processed points.
  auto near = [&](int a, int b) {
    const float rng = (f.points[a] - eye).norm();
    return (f.points[a] - f.points[b]).squaredNorm() < (dist_k * rng) * (dist_k * rng);
  };
  auto has_normal = [&](int a) { return std::isfinite(f.normals[a].x()); };
  // Depth step: the chord a→b leaves the plane of the mean normal by more than
  // the tolerance (on a circle or sphere the chord is exactly ⟂ to the mean
  // normal, so curvature does not count; a step between parallel planes does).
  const float step = static_cast<float>(std::min<double>(o.step_tolerance, f.max_tolerance));
  auto level = [&](int a, int b) {
    const Eigen::Vector3f d = f.points[b] - f.points[a];
    const float r2 = std::max(1.f, (f.points[a] - eye).squaredNorm());
    return std::abs((f.normals[a] + f.normals[b]).normalized().dot(d)) < step * r2;
  };
  auto smooth = [&](int a, int b) {
    return has_normal(a) && has_normal(b) && f.normals[a].dot(f.normals[b]) > cos_angle &&
           near(a, b) && level(a, b);
  };

  // 1. Smooth patches: connected components of the "smooth" relation (grid 4-neighbourhood).
  std::vector<int> cell_patch(cells, -1);
  std::vector<int> stack;
  std::vector<int> patch_size;
  for (std::size_t start = 0; start < cells; ++start) {
    const int sid = id_at(start);
    if (sid < 0 || cell_patch[start] >= 0 || !has_normal(sid)) continue;
    const int label = static_cast<int>(patch_size.size());
    int size = 0;
    stack.assign(1, static_cast<int>(start));
    cell_patch[start] = label;
    while (!stack.empty()) {
      const int cell = stack.back();
      stack.pop_back();
      ++size;
      const int a = id_at(cell);
      int nb[4];
      GridNeighbors(cell, gw, gh, nb);
      for (int nc : nb) {
        if (nc < 0 || cell_patch[nc] >= 0) continue;
        const int b = id_at(nc);
        if (b < 0 || !smooth(a, b)) continue;
        cell_patch[nc] = label;
        stack.push_back(nc);
      }
    }
    patch_size.push_back(size);
  }
  // 2. Dissolve small patches; renumber the rest in scan order.
  std::vector<int> remap(patch_size.size(), -1);
  int patches = 0;
  for (std::size_t cell = 0; cell < cells; ++cell) {
    const int p = cell_patch[cell];
    if (p < 0) continue;
    if (patch_size[p] < o.min_patch_cells) { cell_patch[cell] = -1; continue; }
    if (remap[p] < 0) remap[p] = patches++;
    cell_patch[cell] = remap[p];
  }
  std::vector<int> seg_id;
  int segments = 0;
  seg_id = FillAndMerge(f, &cell_patch, patches, nullptr, nullptr, o, &segments);
  Segmentation seg;
  seg.segment.assign(f.points.size(), -1);
  seg.patch.assign(f.points.size(), -1);
  for (std::size_t cell = 0; cell < cells; ++cell) {
    const int id = id_at(cell);
    if (id < 0 || cell_patch[cell] < 0) continue;
    seg.patch[id] = cell_patch[cell];
    seg.segment[id] = seg_id[cell_patch[cell]];
  }
  seg.patches = patches;
  seg.segments = segments;
  return seg;
}

std::vector<int> RefineSegments(const Frame& f, const std::vector<int>& label, int labels,
                                const std::vector<int>& group,
                                const std::vector<Eigen::Vector3f>* label_normal,
                                const SegmentationOptions& o, int* segments) {
  std::vector<int> cell(f.grid.size(), -1);
  for (std::size_t c = 0; c < f.grid.size(); ++c)
    if (f.grid[c] >= 0) cell[c] = label[f.grid[c]];
  // Same-group merging (&group) was measured to re-merge leaked patches; off.
  (void)group;
  std::vector<int> seg_of_label = FillAndMerge(f, &cell, labels, nullptr, label_normal, o, segments);
  std::vector<int> out(f.points.size(), -1);
  for (std::size_t c = 0; c < f.grid.size(); ++c)
    if (f.grid[c] >= 0 && cell[c] >= 0) out[f.grid[c]] = seg_of_label[cell[c]];
  return out;
}

}  // namespace afford::perception::internal
