// afford/core/pose.h — the pose of stored evidence: an end-effector pose X_WE
// as position t (metres, world frame) and unit quaternion q = (w, x, y, z), in
// single precision, as observations store it and the belief kernel spreads it
// (fusion::Pose, hierarchy::PairObservation, the memory). Rigid transforms of
// geometry and simulation stay Eigen types in double precision
// (perception::RigidPose, Eigen::Isometry3d); sim::ObservationPose converts.
#pragma once

#include <array>

namespace afford {

struct Pose {
  std::array<float, 3> t{0, 0, 0};
  std::array<float, 4> q{1, 0, 0, 0};
};

}  // namespace afford
