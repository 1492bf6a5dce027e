// afford/perception/labelled.h — S2 from given labels: segments are the
// cloud's own point labels (Cloud::labels, e.g. the SPEC §11 labels of a
// simulated frame, or a manual segmentation such as mOSD's), then S3 fits
// primitives per segment as Perceive does. This is how the thesis perceived
// the kitchen (§7.2.1, Fig. 7.9: "manually created segmentation").
//
// Each processed point takes the label of the first input point that maps to
// it (Frame::of_input); label 0 (no return, background) is no segment. The
// segment ids are the distinct labels in increasing order.
#pragma once

#include <cstdint>
#include <span>

#include "afford/core/result.h"
#include "afford/perception/pipeline.h"

namespace afford::perception {

// Segments of a frame from input-point labels (N = frame.of_input.size()).
// Errors: labels of the wrong size.
Result<Segmentation> SegmentFromLabels(const Frame& frame, std::span<const std::int32_t> labels);

// Pre-processing, SegmentFromLabels(cloud.labels) and primitive extraction
// with `options` (its segmentation method is ignored). `up`: options.up, or
// world z when unset (labelled clouds come from simulation or registered
// scenes in a z-up world). Errors: a cloud without labels, and Perceive's.
Result<Perception> PerceiveFromLabels(const Cloud& cloud, const PipelineOptions& options);

}  // namespace afford::perception
