// afford/sampling/table42.h — the sampling sizes of thesis Table 4.2,
// reproduced on synthetic scenes of the same primitive areas (SPEC §6).
//
// Table 4.2 gives, per scene, the total primitive area and the number of
// sampled poses at 2.5 cm and π/8, but not the scenes' primitives. Each scene
// here is a plausible stand-in built from the thesis's description of it
// (a chair with the floor around it, staircases with a handrail, the WALK-MAN
// task tables, a valve on a wall, a kitchen), scaled uniformly so that its
// primitive area equals the table's. Area counts one side of a plane (its
// polygon's area) and the lateral surface of a cylinder (2πrl): geometry::Area.
//
// The sample count per m² is fixed by the sampling (1,600 contacts × 16
// rotations = 25,600 face poses per m² and side, 640 edge poses per metre of
// boundary); what varies between scenes is the boundary per area. Compare
// one-sided and two-sided face sampling (Options::two_sided) against the
// table: docs/RESULTS.md, `afford eval table42`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/geometry/primitive.h"
#include "afford/sampling/sampling.h"

namespace afford::sampling {

struct Table42Scene {
  std::string name;            // as in the table ("Chair", "Sm. Staircase", ...)
  std::string description;     // what the stand-in is made of
  double thesis_area = 0;      // m², Table 4.2 "Prim. Area"
  std::size_t thesis_samples = 0;  // Table 4.2 "Sampling Sz."
  std::vector<geometry::Primitive> primitives;  // scaled to thesis_area
};

// The nine rows of Table 4.2, in the table's order.
std::vector<Table42Scene> Table42Scenes();

struct Table42Row {
  std::string name;
  double area = 0;            // m², of the stand-in (equals thesis_area)
  std::size_t primitives = 0;
  std::size_t thesis = 0;     // Table 4.2's count
  std::size_t one_sided = 0;  // poses with one-sided plane faces
  std::size_t two_sided = 0;  // poses with two-sided plane faces
};

// Samples every scene with `options` (faces one-sided, then two-sided).
Result<std::vector<Table42Row>> MeasureTable42(const Options& options = {});

}  // namespace afford::sampling
