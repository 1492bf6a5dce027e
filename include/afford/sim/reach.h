// afford/sim/reach.h — can the robot put a hand at a pose from where it
// stands? (SPEC §11: reachability filters which poses are tried and
// proposed; it never changes belief.)
//
// Model (hierarchy::ReachModel, robot file "reach", docs/FORMATS.md): the
// base pose X_WB (World::RobotBase(): x forward, z up), shoulders at p_B, and
// for a pose X_WE with contact point t and grasp direction z (SPEC §3):
//   reachable by shoulder s  ⇔  min_reach ≤ |t − X_WB·s| ≤ max_reach,
//                               min_height ≤ (X_WB⁻¹·t)_z ≤ max_height,
//                               angle(R_WBᵀ·z, a) ≤ approach_cone for some
//                               allowed approach direction a.
// A pose pair is reachable when the two poses can be assigned to two
// different shoulders (either way round), each reachable by its own.
#pragma once

#include <string>

#include "afford/hierarchy/embodiment.h"
#include "afford/perception/cloud.h"

namespace afford::sim {

using perception::RigidPose;

struct Reachability {
  bool reachable = false;
  int shoulder = -1;      // the shoulder (pair: of the first pose), −1 none
  int shoulder2 = -1;     // pair: shoulder of the second pose
  double distance = 0;    // |t − shoulder| of the closest shoulder (m)
  std::string reason;     // why not, one line ("" when reachable), e.g.
                          // "contact 0.28 m above the base, below min_height 0.40 m"
};

class Reach {
 public:
  Reach(hierarchy::ReachModel model, const RigidPose& X_WB) : model_(std::move(model)), X_WB_(X_WB) {}
  const RigidPose& base() const { return X_WB_; }
  void SetBase(const RigidPose& X_WB) { X_WB_ = X_WB; }
  const hierarchy::ReachModel& model() const { return model_; }

  // One hand at X_WE (any shoulder).
  Reachability Check(const RigidPose& X_WE) const;
  // Hand at X_WE by shoulder s only.
  Reachability CheckBy(int s, const RigidPose& X_WE) const;
  // Two hands at X_WE1, X_WE2 by different shoulders.
  Reachability Check(const RigidPose& X_WE1, const RigidPose& X_WE2) const;

 private:
  hierarchy::ReachModel model_;
  RigidPose X_WB_;
};

}  // namespace afford::sim
