// metrics.cc — segmentation scores of /shared/EVALUATION.md.
#include "afford/perception/metrics.h"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <unordered_map>

namespace afford::perception {
namespace {

// Contingency table between dense ground-truth ids and predicted ids.
struct Table {
  std::vector<std::size_t> gt_size;                        // (G)
  std::unordered_map<int, std::size_t> pred_size;          // s -> |s| (evaluation points)
  std::vector<std::unordered_map<int, std::size_t>> inter; // (G): s -> |g ∩ s|
};

Table Build(const std::vector<int>& gid, int G, std::span<const int> pred) {
  Table t;
  t.gt_size.assign(G, 0);
  t.inter.resize(G);
  for (std::size_t i = 0; i < gid.size(); ++i) {
    const int g = gid[i];
    if (g < 0) continue;
    t.gt_size[g] += 1;
    const int s = pred[i];
    if (s < 0) continue;
    t.pred_size[s] += 1;
    t.inter[g][s] += 1;
  }
  return t;
}

double BestIou(const Table& t, int g, std::size_t* best_inter) {
  double best = 0;
  std::size_t bi = 0;
  for (const auto& [s, n] : t.inter[g]) {
    const double iou = static_cast<double>(n) /
                       static_cast<double>(t.gt_size[g] + t.pred_size.at(s) - n);
    best = std::max(best, iou);
    bi = std::max(bi, n);
  }
  if (best_inter) *best_inter = bi;
  return best;
}

}  // namespace

SegmentationScores ScoreSegmentation(std::span<const std::int32_t> gt,
                                     std::span<const std::uint8_t> finite,
                                     std::span<const int> segment, std::span<const int> primitive) {
  SegmentationScores sc;
  const std::size_t n = gt.size();
  std::unordered_map<std::int32_t, int> dense;
  std::vector<std::int32_t> label_of;
  std::vector<int> gid(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite[i] || gt[i] == 0) continue;
    auto [it, ins] = dense.try_emplace(gt[i], static_cast<int>(label_of.size()));
    if (ins) label_of.push_back(gt[i]);
    gid[i] = it->second;
    ++sc.eval_points;
  }
  const int G = static_cast<int>(label_of.size());
  sc.gt_segments = G;
  if (G == 0) return sc;
  const Table ts = Build(gid, G, segment);
  const Table tp = Build(gid, G, primitive);
  double wsum = 0, wtot = 0, osum = 0, otot = 0;
  for (int g = 0; g < G; ++g) {
    std::size_t bi = 0;
    const double iou = BestIou(ts, g, &bi);
    const double size = static_cast<double>(ts.gt_size[g]);
    wsum += size * iou;
    wtot += size;
    if (static_cast<double>(bi) < 0.5 * size) ++sc.over_segmented;
    if (label_of[g] >= 10) {
      ++sc.gt_objects;
      osum += size * iou;
      otot += size;
      if (BestIou(tp, g, nullptr) >= 0.5) ++sc.objects_matched;
    }
  }
  sc.wov = wtot > 0 ? wsum / wtot : 0;
  sc.wov_objects = otot > 0 ? osum / otot : 0;
  // Under-segmentation: predicted segments holding ≥ 20% of ≥ 2 gt segments.
  std::unordered_map<int, int> holds;
  for (int g = 0; g < G; ++g)
    for (const auto& [s, k] : ts.inter[g])
      if (static_cast<double>(k) >= 0.2 * static_cast<double>(ts.gt_size[g])) holds[s] += 1;
  for (const auto& [s, k] : holds)
    if (k >= 2) ++sc.under_segmented;
  sc.primitive_match_rate = sc.gt_objects ? static_cast<double>(sc.objects_matched) / sc.gt_objects : 0;
  // Coverage: object points in a primitive that is ≥ 80% from one gt segment.
  std::unordered_map<int, std::size_t> best_in_prim;
  for (int g = 0; g < G; ++g)
    for (const auto& [p, k] : tp.inter[g]) best_in_prim[p] = std::max(best_in_prim[p], k);
  for (std::size_t i = 0; i < n; ++i) {
    const int g = gid[i];
    if (g < 0 || label_of[g] < 10) continue;
    ++sc.object_points;
    const int p = primitive[i];
    if (p < 0) continue;
    if (static_cast<double>(best_in_prim[p]) >= 0.8 * static_cast<double>(tp.pred_size.at(p)))
      ++sc.object_points_covered;
  }
  sc.primitive_coverage =
      sc.object_points ? static_cast<double>(sc.object_points_covered) / sc.object_points : 0;
  return sc;
}

SegmentationScores ScoreSegmentation(const Cloud& cloud, std::span<const int> segment,
                                     std::span<const int> primitive) {
  std::vector<std::uint8_t> finite(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) finite[i] = cloud.valid(i);
  return ScoreSegmentation(cloud.labels, finite, segment, primitive);
}

const char* MosdCategory(const std::string& stem) {
  auto num = [&](const char* prefix, int* out) {
    const std::size_t n = std::char_traits<char>::length(prefix);
    if (stem.size() <= n || stem.compare(0, n, prefix) != 0) return false;
    for (std::size_t i = n; i < stem.size(); ++i)
      if (stem[i] < '0' || stem[i] > '9') return false;
    *out = std::atoi(stem.c_str() + n);
    return true;
  };
  int k = 0;
  if (num("learn", &k)) {
    if (k <= 16) return "boxes";
    if (k <= 24) return "stacked_boxes";
    if (k <= 32) return "occluded";
    if (k <= 44) return "cylindric";
    return "";
  }
  if (num("test", &k)) {
    if (k <= 15) return "boxes";
    if (k <= 23) return "stacked_boxes";
    if (k <= 30) return "occluded";
    if (k <= 42) return "cylindric";
    if (k <= 54) return "mixed";
    if (k <= 65) return "complex";
  }
  return "";
}

}  // namespace afford::perception
