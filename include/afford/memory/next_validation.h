// afford/memory/next_validation.h — where to validate an affordance next on a
// scene whose fused belief was rebuilt from the memory (LoadScene): the
// scene's sampled poses become the candidates of selection::SelectNext
// (thesis eq. 7.7 / Algorithm 3 and our strategies, selection/
// next_observation.h). `afford validate-next` and the Python module call it.
//
// Candidates: the poses of every primitive (or of one), concatenated in
// primitive order, with the fused field (b, d) of the affordance. Points are
// 7-D, scaled so that exp(−|Δ|²/2) is the kernel δ of SPEC §4: position / σ_pos
// and the quaternion (sign fixed to w ≥ 0) · 2/σ_rot, with the default kernel
// (σ_pos 0.05 m, σ_rot π/8); kernel_sigma = 1 in those units turns on the
// boundary strategy's kernel-aware step. A pose at which a selective
// observation of this affordance was made (δ > 0.999 to its pose) is
// "already validated" and never chosen again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "afford/core/result.h"
#include "afford/fusion/fusion.h"
#include "afford/sampling/sampling.h"
#include "afford/selection/next_observation.h"

namespace afford::memory {

// Selection options for validation poses: the defaults of selection::Options
// with kernel_sigma = 1 (the candidate points' units, see above).
selection::Options ValidationSelectionDefaults();

struct NextValidationOptions {
  std::string affordance;      // pose-level node (A0–A2), e.g. "G-Prismatic"
  int primitive_id = 0;        // only poses on this primitive; 0: every primitive
  selection::Options selection = ValidationSelectionDefaults();
  std::uint64_t seed = 1;      // seed of the strategy's random choice
};

struct NextValidation {
  int primitive_id = 0;
  std::size_t primitive_index = 0;  // index in the FusedScene
  std::size_t pose = 0;             // pose index in that primitive's sampling
  std::size_t contact = 0;          // pose / rotations
  int rotation = 0;                 // pose % rotations
  sampling::ContactKind kind = sampling::ContactKind::kFace;
  fusion::Pose X_WE;                // position (m, world) and rotation (w, x, y, z)
  selection::Choice choice;         // belief, score, pool and reason at the pose
  std::size_t candidates = 0;       // candidate poses
  std::size_t primitives = 0;       // primitives they came from
  std::size_t validated = 0;        // candidates excluded as already validated
};

// Errors (one line, naming the field): "affordance: 'Hodl' is not a node of
// the hierarchy", "affordance: 'Bi-Hold' is pair-level; ...", "primitive:
// primitive 9 is not in the scene", invalid selection options, and the
// errors of selection::SelectNext (e.g. every candidate already validated).
// `log` is the scene's observation log (LoadedScene::log).
Result<NextValidation> ChooseNextValidation(const fusion::FusedScene& scene,
                                            std::span<const fusion::Observation> log,
                                            const NextValidationOptions& options);

}  // namespace afford::memory
