#include "afford/sim/reach.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "afford/hierarchy/embodiment.h"
#include "test_worlds.h"

namespace afford::sim {
namespace {

// A pose at t approaching along z, palm axis as vertical as z allows.
RigidPose Facing(const Eigen::Vector3d& t, const Eigen::Vector3d& z) {
  return test_worlds::PoseAt(t, z, std::fabs(z.normalized().z()) < 0.9 ? Eigen::Vector3d::UnitZ()
                                                                        : Eigen::Vector3d::UnitX());
}

TEST(Reach, Armar3DrawerHandles) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  ASSERT_TRUE(robot.ok()) << robot.message();
  Reach reach(robot->reach, RigidPose{});
  const Eigen::Vector3d fwd = Eigen::Vector3d::UnitX();
  // Drawer handles 0.5 m in front of the base at several heights.
  EXPECT_FALSE(reach.Check(Facing({0.5, 0, 0.15}, fwd)).reachable);
  const auto low = reach.Check(Facing({0.5, 0, 0.30}, fwd));
  EXPECT_FALSE(low.reachable);
  EXPECT_NE(low.reason.find("min_height"), std::string::npos) << low.reason;
  EXPECT_TRUE(reach.Check(Facing({0.5, 0, 0.75}, fwd)).reachable);
  EXPECT_TRUE(reach.Check(Facing({0.5, 0.2, 1.0}, fwd)).reachable);
  // Too far, and from behind.
  EXPECT_FALSE(reach.Check(Facing({1.6, 0, 1.0}, fwd)).reachable);
  const auto behind = reach.Check(Facing({0.5, 0, 1.0}, -fwd));
  EXPECT_FALSE(behind.reachable);
  EXPECT_NE(behind.reason.find("approach"), std::string::npos) << behind.reason;
}

TEST(Reach, FollowsTheBase) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  ASSERT_TRUE(robot.ok());
  RigidPose base;
  base.t = {2, 0, 0};
  base.R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // facing −x
  Reach reach(robot->reach, base);
  EXPECT_TRUE(reach.Check(Facing({1.5, 0, 1.0}, -Eigen::Vector3d::UnitX())).reachable);
  EXPECT_FALSE(reach.Check(Facing({1.5, 0, 1.0}, Eigen::Vector3d::UnitX())).reachable);
}

TEST(Reach, PairsUseBothShoulders) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  ASSERT_TRUE(robot.ok());
  Reach reach(robot->reach, RigidPose{});
  const Eigen::Vector3d fwd = Eigen::Vector3d::UnitX();
  const auto pair = reach.Check(Facing({0.5, 0.2, 1.0}, fwd), Facing({0.5, -0.2, 1.0}, fwd));
  EXPECT_TRUE(pair.reachable) << pair.reason;
  EXPECT_NE(pair.shoulder, pair.shoulder2);
  // Either pose unreachable makes the pair unreachable.
  EXPECT_FALSE(reach.Check(Facing({0.5, 0.2, 1.0}, fwd), Facing({0.5, -0.2, 0.2}, fwd)).reachable);
  // Far to the left: only the left shoulder reaches both, one hand each is impossible.
  EXPECT_FALSE(reach.Check(Facing({0.3, 1.0, 1.0}, fwd), Facing({0.3, 1.05, 1.0}, fwd)).reachable);
}

TEST(Reach, OldRobotFilesGetScaledDefaults) {
  auto e = hierarchy::ParseEmbodiment(
      R"({"schema": "afford.robot/1", "name": "old", "hand_length": 0.1971, "hand_breadth": 0.09,
          "hand_aperture": 0.12, "forehand_length": 0.085, "shoulder_length": 0.46})",
      "old.json");
  ASSERT_TRUE(e.ok()) << e.message();
  ASSERT_EQ(e->reach.shoulders.size(), 2u);
  EXPECT_NEAR(e->reach.shoulders[0][2], 1.45, 1e-9);
  EXPECT_NEAR(e->reach.shoulders[0][1], 0.23, 1e-9);
  EXPECT_DOUBLE_EQ(e->actions.push_force, hierarchy::ActionLimits{}.push_force);
  auto bad = hierarchy::ParseEmbodiment(
      R"({"name": "bad", "hand_length": 0.2, "hand_breadth": 0.09, "hand_aperture": 0.12,
          "forehand_length": 0.085, "shoulder_length": 0.46, "actions": {"payload": -1}})",
      "bad.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("bad.json: actions.payload"), std::string::npos) << bad.message();
  auto bad2 = hierarchy::ParseEmbodiment(
      R"({"name": "bad", "hand_length": 0.2, "hand_breadth": 0.09, "hand_aperture": 0.12,
          "forehand_length": 0.085, "shoulder_length": 0.46, "reach": {"shoulders": [[0, 1]]}})",
      "bad2.json");
  ASSERT_FALSE(bad2.ok());
  EXPECT_NE(bad2.message().find("reach.shoulders[0]"), std::string::npos) << bad2.message();
}

}  // namespace
}  // namespace afford::sim
