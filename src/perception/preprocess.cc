// preprocess.cc — crop, voxel grid / grid subsampling, normals.
#include "afford/perception/preprocess.h"

#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "graph.h"
#include "organized.h"

namespace afford::perception {

namespace {

// k-NN normals: PCL's plane fit (computePointNormal) to each point and its k
// nearest neighbours (PCL's NormalEstimation with k = knn − 1 others), kept
// as the frame's k-NN graph for the "graph" segmentation. Grid frames find
// their neighbours in the image, other frames in a k-d tree.
void KnnNormals(const PreprocessOptions& o, Frame* f) {
  const int k = o.knn - 1;
  const int threads = internal::Threads(o.threads);
  f->neighbor_k = k;
  f->neighbors = f->on_grid()                       ? internal::GridKnnGraph(*f, k, threads)
                 : o.knn_search == KnnSearch::kPcl ? internal::KnnGraphPcl(f->points, k, threads)
                                                   : internal::KnnGraph(f->points, k, threads);
  pcl::PointCloud<pcl::PointXYZ> pc;
  pc.resize(f->points.size());
  for (std::size_t i = 0; i < f->points.size(); ++i) pc[i].getVector3fMap() = f->points[i];
  f->normals.resize(f->points.size());
  f->curvature.assign(f->points.size(), 1.f);
  const Eigen::Vector3f eye = f->sensor_origin;
  const std::ptrdiff_t M = static_cast<std::ptrdiff_t>(f->points.size());
#pragma omp parallel num_threads(internal::Threads(o.threads))
  {
    pcl::Indices idx;
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < M; ++i) {
      idx.assign(1, static_cast<int>(i));
      for (int j = 0; j < k; ++j) {
        const int b = f->neighbors[static_cast<std::size_t>(i) * k + j];
        if (b >= 0) idx.push_back(b);
      }
      Eigen::Vector4f plane;
      float curvature = 0;
      Eigen::Vector3f n = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
      if (idx.size() >= 3 && pcl::computePointNormal(pc, idx, plane, curvature) && plane.allFinite()) {
        n = plane.head<3>();
        if (n.dot(eye - f->points[i]) < 0) n = -n;
        f->curvature[i] = curvature;
      }
      f->normals[i] = n;
    }
  }
}

}  // namespace

Result<Frame> Preprocess(const Cloud& cloud, const PreprocessOptions& o) {
  if (Status s = o.Validate(); !s) return s.error();
  Frame f;
  f.sensor_origin = cloud.sensor_origin();
  const std::size_t n = cloud.size();
  auto keep = [&](std::size_t i) {
    if (!cloud.valid(i)) return false;
    return !o.crop || o.crop->contains(cloud.points[i]);
  };
  f.of_input.assign(n, -1);
  const bool grid = cloud.organized() && o.voxel_leaf == 0;
  if (grid) {
    const int s = o.grid_step;
    const int W = cloud.width, H = cloud.height;
    f.grid_step = s;
    f.grid_width = (W + s - 1) / s;
    f.grid_height = (H + s - 1) / s;
    f.grid.assign(static_cast<std::size_t>(f.grid_width) * f.grid_height, -1);
    f.points.reserve(f.grid.size());
    // Each cell takes its anchor pixel (r·s, c·s), else the first valid pixel of its block.
    std::vector<int> cell_pixel(f.grid.size(), -1);
    for (int r = 0; r < f.grid_height; ++r) {
      for (int c = 0; c < f.grid_width; ++c) {
        int pix = -1;
        for (int dy = 0; dy < s && pix < 0; ++dy)
          for (int dx = 0; dx < s && pix < 0; ++dx) {
            const int y = r * s + dy, x = c * s + dx;
            if (y >= H || x >= W) continue;
            const std::size_t i = static_cast<std::size_t>(y) * W + x;
            if (keep(i)) pix = static_cast<int>(i);
          }
        if (pix < 0) continue;
        const std::size_t cell = static_cast<std::size_t>(r) * f.grid_width + c;
        f.grid[cell] = static_cast<int>(f.points.size());
        cell_pixel[cell] = pix;
        f.points.push_back(cloud.points[pix]);
      }
    }
    // Every kept input point maps to the nearest (3-D) of the up to 4 cells around it.
#pragma omp parallel for schedule(static) num_threads(internal::Threads(o.threads))
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * W + x;
        if (!keep(i)) continue;
        const int r0 = y / s, c0 = x / s;
        int best = -1;
        float best_d = std::numeric_limits<float>::infinity();
        for (int r = r0; r <= std::min(r0 + 1, f.grid_height - 1); ++r)
          for (int c = c0; c <= std::min(c0 + 1, f.grid_width - 1); ++c) {
            const int id = f.grid[static_cast<std::size_t>(r) * f.grid_width + c];
            if (id < 0) continue;
            const float d = (f.points[id] - cloud.points[i]).squaredNorm();
            if (d < best_d) { best_d = d; best = id; }
          }
        f.of_input[i] = best;
      }
    }
  } else if (const double leaf = o.voxel_leaf > 0 ? o.voxel_leaf : (cloud.organized() ? 0 : o.unorganized_leaf);
             leaf > 0) {
    // Voxel grid: centroid per occupied voxel, voxels in order of first appearance.
    const double inv = 1.0 / leaf;
    std::unordered_map<std::uint64_t, int> voxel;
    voxel.reserve(n / 4 + 16);
    std::vector<Eigen::Vector3d> sum;
    std::vector<int> count;
    for (std::size_t i = 0; i < n; ++i) {
      if (!keep(i)) continue;
      const auto& p = cloud.points[i];
      const auto ix = static_cast<std::int64_t>(std::floor(p.x() * inv)) & 0x1FFFFF;
      const auto iy = static_cast<std::int64_t>(std::floor(p.y() * inv)) & 0x1FFFFF;
      const auto iz = static_cast<std::int64_t>(std::floor(p.z() * inv)) & 0x1FFFFF;
      const std::uint64_t key = (static_cast<std::uint64_t>(ix) << 42) |
                                (static_cast<std::uint64_t>(iy) << 21) | static_cast<std::uint64_t>(iz);
      auto [it, inserted] = voxel.try_emplace(key, static_cast<int>(sum.size()));
      if (inserted) { sum.emplace_back(Eigen::Vector3d::Zero()); count.push_back(0); }
      sum[it->second] += p.cast<double>();
      count[it->second] += 1;
      f.of_input[i] = it->second;
    }
    f.points.resize(sum.size());
    for (std::size_t v = 0; v < sum.size(); ++v) f.points[v] = (sum[v] / count[v]).cast<float>();
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      if (!keep(i)) continue;
      f.of_input[i] = static_cast<int>(f.points.size());
      f.points.push_back(cloud.points[i]);
    }
  }
  if (f.points.size() < 3)
    return Fail(cloud.source, ": no points left after pre-processing (", f.points.size(), ")");

  const bool integral = f.on_grid() && o.normals != NormalMethod::kKnn;
  if (o.normals == NormalMethod::kIntegralImage && !f.on_grid())
    return Fail("preprocess.normals: integral images need an organized cloud without voxel grid");
  if (integral) internal::GridNormals(o, &f);
  else KnnNormals(o, &f);
  if (f.on_grid()) f.noise = internal::GridNoise(f);
  if (f.noise >= 0)
    f.max_tolerance = static_cast<float>(std::max(o.min_tolerance, o.noise_factor * f.noise));
  return f;
}

}  // namespace afford::perception
