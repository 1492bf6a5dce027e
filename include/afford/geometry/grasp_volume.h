// afford/geometry/grasp_volume.h (detail, namespace internal) — the depth slices on which grasp volumes are
// evaluated, shared by the reference ExtentsAt() and the per-sampling fast
// path in sampling/extents.cc so both compute the same numbers.
#pragma once

#include "afford/geometry/primitive.h"

namespace afford::geometry::internal {

inline constexpr int kMaxSlices = 6;

// Depths w ∈ (0, β_F] measured from the contact point along z:
//   a contact slice min(1 mm, β_F) (planes: min(1 mm, thickness/2)),
//   β_F·{¼, ½, ¾, 1},
//   and, for cylinders and spheres with r ≤ β_F, the widest section w = r.
// Returns the number of slices written to w.
int DepthSlices(const Primitive& p, double beta_F, double w[kMaxSlices]);

}  // namespace afford::geometry::internal
