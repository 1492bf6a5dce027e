// afford/fusion/free_space.h — evidence from the hand's free space (SPEC §10).
//
// The H²T pipeline reasons about no relations between primitives, so a
// prismatic grasp is hypothesised at corners and at the inner edges where two
// primitives meet (thesis §7.2.1). A hand cannot close there: its fingers or
// palm would pass through the neighbouring surface. This check looks at the
// observed points: for every pose of a primitive's sampling, the volume the
// hand occupies when it has approached, open, must be empty of points that
// are not the target surface itself.
//
// Hand volume, in the end-effector frame E of the pose (SPEC §3: z is the
// grasp direction into the primitive, y the palm-length axis along which a
// prismatic grasp closes, x = y × z), with the robot's hand breadth β_B and
// aperture β_A, all within |x| ≤ β_B/2:
//   palm     |y| ≤ β_A/2 + finger_width,          −palm_depth ≤ z < 0;
//   fingers  β_A/2 ≤ |y| ≤ β_A/2 + finger_width,  0 ≤ z ≤ finger_depth.
// Between the open fingers (|y| < β_A/2, z ≥ 0) lies what the hand closes on:
// the target, and with it the other faces of an object slimmer than the
// aperture (a block grasped across its top face, thesis §7.3.3) — which are
// not obstacles. A panel meeting the target's edge still is: it crosses the
// palm's box or a finger's.
// A point counts as an obstacle when it lies in that volume and farther than
// `margin` from the primitive taken as a solid (geometry::SolidDistance: the
// plate's slab, the solid cylinder or ball) — points on or inside the target
// (a can's lid seen from above) are the target, not obstacles — except in a
// finger, from `margin` before the contact's level on: an open finger that
// comes down on the target's own surface (a hand turned across a slim
// block) does not straddle it.
// A pose with at least `min_points` obstacles gets the outcome (b0, d0) =
// (0, 1); every other pose gets the vacuous mass (0, 0): free space never
// confirms a grasp, it only refutes impossible ones.
//
// The result is one extensive observation per primitive (source free-space),
// fused like any other: in the hierarchy it enters G-Prismatic and so Hold,
// Lift, Pull, Turn and the bimanual grasps built on it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "afford/core/result.h"
#include "afford/fusion/fusion.h"
#include "afford/geometry/primitive.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/hierarchy/engine.h"
#include "afford/sampling/sampling.h"

namespace afford::fusion {

struct FreeSpaceOptions {
  float margin = 0.01f;        // m: points this close to the target surface are the target
  float finger_width = 0.015f; // m: finger thickness beyond the aperture on each side
  float finger_depth = 0.03f;  // m: how far the closing fingers reach past the contact
                               // (wrapping a bar or a plate edge; not the full β_F)
  float palm_depth = 0.05f;    // m: palm and wrist in front of the contact
  int min_points = 5;          // obstacles needed to refute (robust to stray points)
  float eta = 0.9f;            // certainty of the refutation (η_property: a geometric test)
  std::string affordance = "G-Prismatic";
  Status Validate() const;     // all sizes ≥ 0 (margin > 0), min_points ≥ 1, η ∈ [0, 1]
};

// An index over the observed points (world frame, NaN points ignored), built
// once per cloud and shared by every primitive of the scene.
class PointSet {
 public:
  explicit PointSet(std::span<const Eigen::Vector3f> points, float cell = 0.05f);
  std::size_t size() const { return x_.size(); }
  // Points in the box |x| ≤ hx, |y| ≤ hy, z_lo ≤ z ≤ z_hi of frame X (W),
  // not counting those within `margin` of primitive p taken as a solid (the
  // target itself, geometry::SolidDistance); stops counting at `stop`.
  int CountInBox(const Eigen::Isometry3d& X, float hx, float hy, float z_lo, float z_hi,
                 const geometry::Primitive& p, float margin, int stop) const;

 private:
  friend struct FreeSpaceScan;
  std::vector<float> x_, y_, z_;
  ContactIndex index_;
};

struct FreeSpaceResult {
  Observation observation;     // extensive, source kFreeSpace, N = sampling size
  std::size_t blocked = 0;     // poses refuted
  std::size_t contacts_blocked = 0;  // contacts with at least one refuted rotation
  std::size_t checked = 0;     // poses checked
};

// The free-space observation of primitive p (sampled as s) for robot `robot`.
// With `hypothesis` (an (N) field, e.g. the visual G-Prismatic), only poses
// where it has E > ½ are checked — free space refutes grasps that were
// hypothesised; every other pose keeps the vacuous mass. The margin around
// the target surface is max(margin, 3 · p.fit.residual_rms), so a noisy fit
// does not count its own points as obstacles. Errors: invalid options, a
// hypothesis of the wrong size.
Result<FreeSpaceResult> CheckFreeSpace(const geometry::Primitive& p, const sampling::Sampling& s,
                                       const hierarchy::Embodiment& robot, const PointSet& points,
                                       const FreeSpaceOptions& options = {},
                                       const belief::Field* hypothesis = nullptr);

// What ApplyFreeSpace did to a scene.
struct FreeSpaceSummary {
  std::size_t poses = 0;       // poses of the scene
  std::size_t checked = 0;     // poses checked (hypothesised: visual E > ½)
  std::size_t blocked = 0;     // poses refuted
  std::size_t primitives = 0;  // primitives with at least one refuted pose
  double ms = 0;               // wall time
};

// Visual detection plus free space in one go, for `afford detect --free-space`
// and the experiments: checks the hypothesised poses (visual E > ½ on the
// options' affordance) of every primitive of an evaluated scene against
// the points and re-evaluates the primitives with refuted poses with that
// evidence on the options' affordance node (Dempster after composition, as
// fusion does). `eval` must come from hierarchy::EvaluateScene with the same
// hierarchy, robot, options and primitives. Errors: invalid options, the
// affordance is not a pose-level node the evaluation computed.
Result<FreeSpaceSummary> ApplyFreeSpace(const hierarchy::Hierarchy& h,
                                        const hierarchy::Embodiment& robot,
                                        const hierarchy::EvaluationOptions& evaluation,
                                        std::span<const geometry::Primitive> primitives,
                                        const PointSet& points, const FreeSpaceOptions& options,
                                        hierarchy::SceneEvaluation* eval);

}  // namespace afford::fusion
