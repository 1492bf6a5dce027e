// organized.h — internal: image-grid algorithms of the fast path (integral-image
// normals, patch growing, convex merging). Source-only header.
#pragma once

#include "afford/perception/preprocess.h"
#include "afford/perception/segmentation.h"

namespace afford::perception::internal {

// Integral-image normals (average 3-D gradient, window shrunk at depth jumps)
// for every processed point of a grid frame. Fills frame->normals.
void GridNormals(const PreprocessOptions& o, Frame* frame);

// Depth noise at 1 m (Frame::noise): median over windows of 5×5 cells (every
// 4th cell) of the plane-fit RMS / max(1, range²); windows with fewer than 12
// points within 5 % of the centre's range are skipped. −1 if no window counts.
float GridNoise(const Frame& frame);

// The "organized" segmentation (see segmentation.h).
Segmentation OrganizedSegment(const Frame& frame, const SegmentationOptions& o);

// Re-derives segments on the grid from per-point labels (e.g. primitives):
// unlabelled cells are filled from their neighbours, then labels are merged
// across convex boundaries. Returns (M) segment ids; *segments = their count.
// `label_normal` (optional, (labels), NaN: none) gives a model normal per
// label for the convexity test. Labels of the same `group` (e.g. primitives split from one smooth patch)
// merge unless their boundary is clearly concave.
std::vector<int> RefineSegments(const Frame& f, const std::vector<int>& label, int labels,
                                const std::vector<int>& group,
                                const std::vector<Eigen::Vector3f>* label_normal,
                                const SegmentationOptions& o, int* segments);

// Resolves the thread count option (0: all hardware threads).
int Threads(int requested);

}  // namespace afford::perception::internal
