#include "afford/sim/world.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

namespace afford::sim {
namespace {

constexpr const char* kTwoBoxes = R"(
<mujoco model="two boxes">
  <compiler autolimits="true"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <site name="robot_base" pos="0 0 0"/>
    <camera name="head_front" pos="0 0 1.6" xyaxes="0 -1 0 0.5 0 1"/>
    <body name="box" pos="1 0 0.1">
      <freejoint/>
      <geom type="box" size="0.1 0.1 0.1" mass="2"/>
    </body>
    <body name="cabinet" pos="2 0 0.5">
      <geom type="box" size="0.2 0.2 0.5"/>
      <body name="drawer" pos="-0.2 0 0">
        <joint type="slide" axis="1 0 0" range="-0.3 0"/>
        <geom type="box" size="0.02 0.15 0.1"/>
      </body>
    </body>
  </worldbody>
</mujoco>)";

TEST(WorldTest, ReadsConventionsAndLabels) {
  auto w = World::FromXml(kTwoBoxes, "two_boxes.xml");
  ASSERT_TRUE(w.ok()) << w.message();
  EXPECT_EQ(w->HeadViews(), std::vector<std::string>{"head_front"});
  int box = w->BodyId("box"), drawer = w->BodyId("drawer");
  ASSERT_GT(box, 0);
  EXPECT_TRUE(w->bodies()[box].free);
  EXPECT_TRUE(w->bodies()[drawer].jointed);
  EXPECT_NEAR(w->bodies()[box].mass, 2.0, 1e-9);
  EXPECT_EQ(w->bodies()[box].label, 20);
  EXPECT_EQ(w->bodies()[w->BodyId("cabinet")].label, 30);
  EXPECT_EQ(w->bodies()[drawer].label, 40);
  EXPECT_EQ(w->GeomLabel(0), 1);  // the floor, the world body's first geom
}

TEST(WorldTest, CameraPoseIsAnOpticalFrame) {
  auto w = World::FromXml(kTwoBoxes, "two_boxes.xml");
  ASSERT_TRUE(w.ok()) << w.message();
  auto X = w->CameraPose("head_front");
  ASSERT_TRUE(X.ok()) << X.message();
  // Optical z (forward) looks along +x and down; optical y points down.
  Eigen::Vector3d z = X->R.col(2), y = X->R.col(1);
  EXPECT_GT(z.x(), 0.8);
  EXPECT_LT(z.z(), 0);
  EXPECT_LT(y.z(), 0);
  EXPECT_FALSE(w->CameraPose("nope").ok());
}

TEST(WorldTest, RestoreUndoesMotion) {
  auto w = World::FromXml(kTwoBoxes, "two_boxes.xml");
  ASSERT_TRUE(w.ok()) << w.message();
  int box = w->BodyId("box");
  w->data()->qvel[0] = 1.0;  // slide the free box along x
  w->Step(200);
  EXPECT_GT(w->Moved(box), 0.01);
  w->Restore(w->Initial());
  EXPECT_NEAR(w->Moved(box), 0.0, 1e-12);
}

TEST(WorldTest, BadInputIsOneLine) {
  auto missing = World::Load("/nonexistent/world.xml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("cannot open"), std::string::npos);
  auto bad = World::FromXml("<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>", "bad.xml");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message().find("bad.xml: MuJoCo: "), 0u) << bad.message();
  EXPECT_EQ(bad.message().find('\n'), std::string::npos);
  auto no_base = World::FromXml("<mujoco><worldbody><geom type='plane' size='1 1 1'/></worldbody></mujoco>", "nb.xml");
  ASSERT_FALSE(no_base.ok());
  EXPECT_NE(no_base.message().find("robot_base"), std::string::npos);
}

}  // namespace
}  // namespace afford::sim
