// visibility.h — internal: which extents of a primitive are only lower bounds
// because the primitive runs out of what the sensor saw. Source-only header.
#pragma once

#include <vector>

#include "afford/geometry/primitive.h"
#include "afford/perception/cloud.h"
#include "afford/perception/preprocess.h"

namespace afford::perception::internal {

struct VisibilityOptions {
  double end_band = 0.03;         // m: boundary pixels this close to an end of a box axis
  double occluder_margin = 0.03;  // m at 1 m range (× range²): a neighbour this much closer occludes
  double open_fraction = 0.5;     // an end is open when this share of its boundary pixels is open
};

// Sets Primitive::open_extent on an organized input cloud (no-op otherwise).
// A boundary pixel of a primitive (a 4-neighbour belongs to something else) is
// open when that neighbour is outside the image, was not observed (NaN, or
// dropped by the crop box), or lies in front of it (an occluder: range smaller
// by more than occluder_margin·max(1, r²)); a neighbour behind or beside it
// is a seen edge. Box axis k is open when either of its ends (boundary pixels
// within end_band of the end) is mostly open. Axes thinner than 2·end_band
// (a plane's thickness) are never open.
void MarkOpenExtents(const Cloud& cloud, const Frame& frame, const std::vector<int>& primitive_of_point,
                     std::vector<geometry::Primitive>* primitives, const VisibilityOptions& o = {});

}  // namespace afford::perception::internal
