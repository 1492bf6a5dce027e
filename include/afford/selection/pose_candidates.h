// afford/selection/pose_candidates.h — the candidates of next-observation
// selection (next_observation.h) over a fused scene: the poses of one
// affordance on some primitives, concatenated, with the 7-D points that make
// the SPEC §4 kernel exp(−|Δ|²/2) (position / σ_pos, sign-fixed quaternion ·
// 2/σ_rot; so Options::kernel_sigma = 1), and the poses already validated
// for the affordance (a selective observation whose kernel at the pose is
// > 0.999) marked observed. Used by `afford validate-next` and the
// simulated validation loop (sim/validate.h).
#pragma once

#include <cstddef>
#include <functional>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "afford/core/result.h"
#include "afford/fusion/fusion.h"
#include "afford/selection/next_observation.h"

namespace afford::selection {

struct PoseCandidates {
  std::vector<float> b, d, points;      // (N), (N), (N × 7)
  std::vector<std::size_t> observed;    // candidate indices not to choose
  std::vector<std::size_t> prims;       // scene primitive indices, in order
  std::vector<std::size_t> offset;      // first candidate of each primitive
  std::size_t validated = 0;            // of `observed`, those validated before
  Candidates View() const;              // for SelectNext (dim 7)
  // Candidate k → (scene primitive index, pose index in its sampling).
  std::pair<std::size_t, std::size_t> Locate(std::size_t k) const;
};

// `node`: a pose-level node of f's hierarchy; primitive_id 0 = every
// primitive. exclude(prim index, pose) marks more poses observed (e.g.
// unreachable ones); may be empty. Errors: unknown primitive, node not
// evaluated, no candidates.
Result<PoseCandidates> BuildPoseCandidates(const fusion::FusedScene& f, std::span<const fusion::Observation> log,
                                           int node, int primitive_id,
                                           const std::function<bool(std::size_t, std::size_t)>& exclude = {});

// One step of a validation loop: the candidates as above, then the
// strategy's choice among those not excluded. found = false (no error) when
// every candidate is excluded or already validated.
struct PoseChoice {
  bool found = false;
  std::size_t primitive_index = 0;  // scene primitive index
  std::size_t pose = 0;             // pose index in its sampling
  Choice choice;
};
Result<PoseChoice> ChoosePose(const fusion::FusedScene& f, std::span<const fusion::Observation> log, int node,
                              int primitive_id, const std::function<bool(std::size_t, std::size_t)>& exclude,
                              const Options& options, std::mt19937_64& rng);

}  // namespace afford::selection
