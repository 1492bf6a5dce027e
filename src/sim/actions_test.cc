// World tests of the validation actions: each action with both outcomes on
// small inline MJCF worlds (SPEC §11; issue "done when" list).
#include "afford/sim/actions.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>

#include "test_worlds.h"

namespace afford::sim {
namespace {

using namespace test_worlds;  // NOLINT: the shared test worlds

class ActionsTest : public ::testing::Test {
 protected:
  void Load(const std::string& bodies) {
    auto robot = hierarchy::LoadEmbodiment("armar3");
    ASSERT_TRUE(robot.ok()) << robot.message();
    robot_ = *robot;
    auto w = World::FromXml(Wrap(bodies), "test.xml", HandsMjcf(robot_));
    ASSERT_TRUE(w.ok()) << w.message();
    world_ = std::make_unique<World>(std::move(*w));
    auto r = ActionRunner::Create(world_.get(), robot_);
    ASSERT_TRUE(r.ok()) << r.message();
    runner_ = std::make_unique<ActionRunner>(std::move(*r));
  }
  ActionResult Run(ActionType type, const RigidPose& X, const RigidPose& X2 = {}) {
    ActionRequest q;
    q.type = type;
    q.X_WE = X;
    q.X_WE2 = X2;
    q.axis = axis_;
    q.center = center_;
    auto r = runner_->Run(q);
    EXPECT_TRUE(r.ok()) << r.message();
    std::printf("%-8s %-12s %s (%d steps, %.1f ms)\n", std::string(ToString(type)).c_str(),
                std::string(ToString(r->outcome)).c_str(), r->reason.c_str(), r->steps, r->wall_ms);
    return *r;
  }
  hierarchy::Embodiment robot_;
  std::unique_ptr<World> world_;
  std::unique_ptr<ActionRunner> runner_;
  Eigen::Vector3d axis_ = X_, center_ = Eigen::Vector3d::Zero();
};



TEST_F(ActionsTest, PushFreeBoxConfirmedFixedBoxRefuted) {
  Load(kBoxes);
  const auto free = Run(ActionType::kPush, PoseAt({0.5, 0, 0.1}, X_, Z_));
  EXPECT_EQ(free.outcome, Outcome::kConfirmed) << free.reason;
  EXPECT_GE(free.displacement, 0.02);
  EXPECT_EQ(free.moved, std::vector<std::string>{"free_box"});
  EXPECT_EQ(free.touched, std::vector<std::string>{"free_box"});
  // The world is restored.
  EXPECT_NEAR(world_->Moved(world_->BodyId("free_box")), 0.0, 1e-9);
  const auto fixed = Run(ActionType::kPush, PoseAt({0.5, 1, 0.1}, X_, Z_));
  EXPECT_EQ(fixed.outcome, Outcome::kRefuted) << fixed.reason;
  EXPECT_GE(fixed.max_force, robot_.actions.push_force);
  EXPECT_LT(fixed.displacement, 0.005);
  // Pushing into the air: nothing to push.
  EXPECT_EQ(Run(ActionType::kPush, PoseAt({0.5, 3, 0.1}, X_, Z_)).outcome, Outcome::kRefuted);
}

TEST_F(ActionsTest, KeepEffectLeavesTheBoxMoved) {
  Load(kBoxes);
  ActionRequest q;
  q.type = ActionType::kPush;
  q.X_WE = PoseAt({0.5, 0, 0.1}, X_, Z_);
  q.keep_effect = true;
  auto r = runner_->Run(q);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, Outcome::kConfirmed);
  EXPECT_GT(world_->Moved(world_->BodyId("free_box")), 0.015);
}

TEST_F(ActionsTest, LiftPipeConfirmedHeavyBlockRefuted) {
  Load(kPipeAndBlock);
  const auto pipe = Run(ActionType::kLift, PoseAt({0.6, 0, 0.06}, -Z_, X_));
  EXPECT_EQ(pipe.outcome, Outcome::kConfirmed) << pipe.reason;
  EXPECT_GE(pipe.displacement, 0.025);
  const auto block = Run(ActionType::kLift, PoseAt({0.6, 1, 0.30}, -Z_, X_));
  EXPECT_EQ(block.outcome, Outcome::kRefuted) << block.reason;
  EXPECT_LT(block.displacement, 0.01);
}

TEST_F(ActionsTest, TurnValveConfirmedFixedDiscRefuted) {
  Load(Valves());
  axis_ = -X_;
  center_ = {0.6, 0, 1};
  const auto valve = Run(ActionType::kTurn, PoseAt({0.6, 0, 1.18}, -Z_, X_));
  EXPECT_EQ(valve.outcome, Outcome::kConfirmed) << valve.reason;
  EXPECT_GE(valve.rotation, robot_.actions.turn_angle / 2);
  center_ = {0.6, 1, 1};
  const auto disc = Run(ActionType::kTurn, PoseAt({0.6, 1, 1.18}, -Z_, X_));
  EXPECT_EQ(disc.outcome, Outcome::kRefuted) << disc.reason;
  EXPECT_LT(disc.rotation, 0.05);
}

TEST_F(ActionsTest, BiTurnValve) {
  Load(R"(
  <body name="valve" pos="0.6 0 1">
    <joint type="hinge" axis="1 0 0" damping="0.5" frictionloss="1"/>)" + Wheel(0.18, 0.015) + "</body>");
  axis_ = -X_;
  center_ = {0.6, 0, 1};
  const auto r = Run(ActionType::kBiTurn, PoseAt({0.6, 0.18, 1}, -Y_, X_), PoseAt({0.6, -0.18, 1}, Y_, X_));
  EXPECT_EQ(r.outcome, Outcome::kConfirmed) << r.reason;
}

TEST_F(ActionsTest, BiLiftBox) {
  Load(R"(
  <body name="box" pos="0.6 0 0.15"><freejoint/><geom type="box" size="0.04 0.2 0.15" mass="4"/></body>)");
  const auto r = Run(ActionType::kBiLift, PoseAt({0.6, 0.1, 0.30}, -Z_, X_), PoseAt({0.6, -0.1, 0.30}, -Z_, X_));
  EXPECT_EQ(r.outcome, Outcome::kConfirmed) << r.reason;
}



TEST_F(ActionsTest, GraspBarHandleConfirmedInnerCornerRefuted) {
  Load(kCupboard);
  const auto handle = Run(ActionType::kGrasp, PoseAt({0.73, 0.2, 1.0}, X_, Y_));
  EXPECT_EQ(handle.outcome, Outcome::kConfirmed) << handle.reason;
  EXPECT_EQ(handle.target, "door");
  // The bottom panel's back edge where it meets the back panel: z in the
  // bottom panel's plane, pointing away from the back panel.
  const auto corner = Run(ActionType::kGrasp, PoseAt({0.9, 1, 0.5}, -X_, Z_));
  EXPECT_EQ(corner.outcome, Outcome::kRefuted) << corner.reason;
  // The bisector into the corner.
  const auto bisector = Run(ActionType::kGrasp, PoseAt({0.9, 1, 0.5}, Eigen::Vector3d(1, 0, -1), Y_));
  EXPECT_EQ(bisector.outcome, Outcome::kRefuted) << bisector.reason;
  // A face of the leaf is not a prismatic grasp either: nothing to close on.
  const auto face = Run(ActionType::kHold, PoseAt({0.8, -0.1, 1.0}, X_, Y_));
  EXPECT_EQ(face.outcome, Outcome::kRefuted) << face.reason;
}

TEST_F(ActionsTest, SupportOnTheFloorConfirmed) {
  Load(kBoxes);
  const auto floor = Run(ActionType::kSupport, PoseAt({0.6, -0.6, 0}, -Z_, X_));
  EXPECT_EQ(floor.outcome, Outcome::kConfirmed) << floor.reason;
  EXPECT_GT(floor.normal.z(), 0.95);
  EXPECT_EQ(floor.target, "world");
  // The side of the fixed box is not horizontal: no support there.
  const auto side = Run(ActionType::kSupport, PoseAt({0.5, 1, 0.1}, X_, Z_));
  EXPECT_EQ(side.outcome, Outcome::kRefuted) << side.reason;
}



TEST_F(ActionsTest, LeanLockedLeafConfirmedFreeLeafRefuted) {
  Load(kDoor);
  const auto locked = Run(ActionType::kLean, PoseAt({0.8, 0.5, 1.2}, X_, Z_));
  EXPECT_EQ(locked.outcome, Outcome::kConfirmed) << locked.reason;
  const auto free = Run(ActionType::kLean, PoseAt({0.8, -0.2, 1.2}, X_, Z_));
  EXPECT_EQ(free.outcome, Outcome::kRefuted) << free.reason;
  EXPECT_GE(free.yield, robot_.actions.support_yield);
}

TEST_F(ActionsTest, PullDrawerConfirmedLockedDrawerRefuted) {
  Load(R"(
  <body name="drawer" pos="0.8 0 0.7">
    <joint name="drawer_slide" type="slide" axis="1 0 0" range="-0.3 0" damping="5"/>
    <geom name="front" type="box" size="0.01 0.2 0.08"/>
    <geom name="bar" type="capsule" fromto="-0.06 -0.08 0 -0.06 0.08 0" size="0.01"/>
    <geom type="box" pos="-0.03 -0.08 0" size="0.03 0.008 0.008"/>
    <geom type="box" pos="-0.03 0.08 0" size="0.03 0.008 0.008"/></body>
  <body name="locked_drawer" pos="0.8 1 0.7">
    <geom type="box" size="0.01 0.2 0.08"/>
    <geom type="capsule" fromto="-0.06 -0.08 0 -0.06 0.08 0" size="0.01"/>
    <geom type="box" pos="-0.03 -0.08 0" size="0.03 0.008 0.008"/>
    <geom type="box" pos="-0.03 0.08 0" size="0.03 0.008 0.008"/></body>)");
  const auto drawer = Run(ActionType::kPull, PoseAt({0.73, 0, 0.7}, X_, Z_));
  EXPECT_EQ(drawer.outcome, Outcome::kConfirmed) << drawer.reason;
  EXPECT_GE(drawer.displacement, 0.025);
  const auto locked = Run(ActionType::kPull, PoseAt({0.73, 1, 0.7}, X_, Z_));
  EXPECT_EQ(locked.outcome, Outcome::kRefuted) << locked.reason;
}

TEST(ActionsApi, NamesAndTypes) {
  EXPECT_EQ(*ActionForAffordance("G-Prismatic"), ActionType::kGrasp);
  EXPECT_EQ(*ActionForAffordance("Bi-Turn"), ActionType::kBiTurn);
  auto none = ActionForAffordance("Grasp");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("has no validation action"), std::string::npos);
  auto sphere = geometry::MakePrimitive(3, geometry::Sphere{{0, 0, 1}, 0.1});
  ASSERT_TRUE(sphere.ok());
  EXPECT_FALSE(CheckPrimitiveType(ActionType::kTurn, *sphere).ok());
  EXPECT_TRUE(CheckPrimitiveType(ActionType::kPush, *sphere).ok());
}

TEST(ActionsApi, HandsNeedTheirMjcf) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  ASSERT_TRUE(robot.ok());
  auto w = World::FromXml(Wrap(""), "bare.xml");
  ASSERT_TRUE(w.ok());
  auto r = ActionRunner::Create(&*w, *robot);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("HandsMjcf"), std::string::npos);
}

}  // namespace
}  // namespace afford::sim
