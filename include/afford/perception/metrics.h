// afford/perception/metrics.h — segmentation quality on labelled clouds,
// exactly as /shared/EVALUATION.md defines it (mOSD label scheme: 0 invalid,
// 1–9 table parts, ≥ 10 object parts).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "afford/perception/cloud.h"

namespace afford::perception {

struct SegmentationScores {
  std::size_t eval_points = 0;         // finite points with label ≠ 0
  int gt_segments = 0, gt_objects = 0; // ground-truth segments (objects: label ≥ 10)
  double wov = 0;                      // Σ|g|·max_s IoU(g,s) / Σ|g|, all segments
  double wov_objects = 0;              // same over object segments
  int over_segmented = 0;              // gt segments with max_s |g∩s|/|g| < 0.5
  int under_segmented = 0;             // predicted segments with ≥ 20% of ≥ 2 gt segments
  int objects_matched = 0;             // object segments whose best primitive has IoU ≥ 0.5
  double primitive_match_rate = 0;     // objects_matched / gt_objects
  std::size_t object_points = 0;
  std::size_t object_points_covered = 0;  // in a primitive that is ≥ 80% pure
  double primitive_coverage = 0;
};

// `gt`: ground-truth label per point; `finite`: whether the point is finite;
// `segment`, `primitive`: predictions per point (−1: none / dropped). All (N).
SegmentationScores ScoreSegmentation(std::span<const std::int32_t> gt,
                                     std::span<const std::uint8_t> finite,
                                     std::span<const int> segment, std::span<const int> primitive);
// The same on a labelled cloud: its labels, its valid points as `finite`.
SegmentationScores ScoreSegmentation(const Cloud& cloud, std::span<const int> segment,
                                     std::span<const int> primitive);

// mOSD category of a file stem such as "learn12" or "test33" (README table),
// or "" when the name does not tell.
const char* MosdCategory(const std::string& stem);

}  // namespace afford::perception
