// visibility.cc — open (lower-bound) extents of primitives on organized clouds.
#include "visibility.h"

#include <array>
#include <cmath>

namespace afford::perception::internal {

void MarkOpenExtents(const Cloud& cloud, const Frame& frame, const std::vector<int>& primitive_of_point,
                     std::vector<geometry::Primitive>* primitives, const VisibilityOptions& o) {
  const int W = cloud.width, H = cloud.height;
  const std::size_t K = primitives->size();
  if (!cloud.organized() || K == 0 || primitive_of_point.size() != cloud.size() ||
      frame.of_input.size() != cloud.size())
    return;
  struct Axes {
    Eigen::Matrix3f a;
    Eigen::Vector3f c, half;
    std::array<bool, 3> thin{};
    std::array<std::array<int, 2>, 3> total{}, open{};
  };
  std::vector<Axes> ax(K);
  for (std::size_t k = 0; k < K; ++k) {
    const auto& b = (*primitives)[k].box;
    ax[k].a = b.axes.transpose().cast<float>();
    ax[k].c = b.center.cast<float>();
    ax[k].half = (0.5 * b.extents).cast<float>();
    for (int d = 0; d < 3; ++d) ax[k].thin[d] = b.extents[d] < 2 * o.end_band;
  }
  const Eigen::Vector3f origin = frame.sensor_origin;
  const float band = static_cast<float>(o.end_band), margin = static_cast<float>(o.occluder_margin);
  const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t i = std::size_t(v) * W + u;
      const int lab = primitive_of_point[i];
      if (lab < 0 || std::size_t(lab) >= K) continue;
      const Eigen::Vector3f& p = cloud.points[i];
      const float r = (p - origin).norm();
      bool boundary = false, open = false;
      for (int n = 0; n < 4 && !open; ++n) {
        const int uu = u + dx[n], vv = v + dy[n];
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) { boundary = open = true; break; }
        const std::size_t j = std::size_t(vv) * W + uu;
        if (primitive_of_point[j] == lab) continue;
        boundary = true;
        if (frame.of_input[j] < 0 || !cloud.valid(j)) { open = true; break; }
        const float rj = (cloud.points[j] - origin).norm();
        if (rj < r - margin * std::max(1.f, r * r)) open = true;
      }
      if (!boundary) continue;
      Axes& a = ax[lab];
      const Eigen::Vector3f t = a.a * (p - a.c);
      for (int d = 0; d < 3; ++d) {
        if (a.thin[d]) continue;
        const int end = t[d] > a.half[d] - band ? 1 : t[d] < -a.half[d] + band ? 0 : -1;
        if (end < 0) continue;
        ++a.total[d][end];
        if (open) ++a.open[d][end];
      }
    }
  }
  for (std::size_t k = 0; k < K; ++k)
    for (int d = 0; d < 3; ++d)
      for (int end = 0; end < 2; ++end) {
        const int n = ax[k].total[d][end];
        if (n >= 3 && ax[k].open[d][end] >= o.open_fraction * n) (*primitives)[k].open_extent[d] = true;
      }
}

}  // namespace afford::perception::internal
