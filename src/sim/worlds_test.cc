// The bundled worlds (data/worlds/): they load, follow the conventions, have
// the parts the thesis experiments need, and stand still when simulated.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

#include "afford/sim/world.h"

namespace afford::sim {
namespace {

World Load(const char* name) {
  auto w = World::Load(std::string(AFFORD_DATA_DIR) + "/worlds/" + name + ".xml");
  EXPECT_TRUE(w.ok()) << w.message();
  return std::move(*w);
}

int CountJoints(const World& w, int type) {
  int n = 0;
  for (int j = 0; j < w.model()->njnt; ++j) n += w.model()->jnt_type[j] == type;
  return n;
}

const BodyInfo& Body(const World& w, const char* name) {
  int b = w.BodyId(name);
  EXPECT_GE(b, 0) << name;
  return w.bodies()[std::max(b, 0)];
}

TEST(WorldsTest, EveryBundledWorldLoadsAndStandsStill) {
  for (const char* name : {"kitchen", "valve", "clear-path", "walkman", "door"}) {
    World w = Load(name);
    EXPECT_FALSE(w.HeadViews().empty()) << name;
    w.Step(1000);  // 2 s
    for (const BodyInfo& b : w.bodies())
      if (b.free || b.jointed) {
        EXPECT_LT(w.Moved(b.id), 0.01) << name << ": " << b.name;
        EXPECT_LT(w.Rotated(b.id), 0.02) << name << ": " << b.name;
      }
  }
}

TEST(WorldsTest, KitchenHasTheThesisParts) {
  World w = Load("kitchen");
  EXPECT_GE(CountJoints(w, mjJNT_HINGE) + CountJoints(w, mjJNT_SLIDE), 20);
  EXPECT_GE(CountJoints(w, mjJNT_SLIDE), 8);
  EXPECT_GE(w.HeadViews().size(), 3u);
  for (const char* b : {"fridge_door", "sink", "cup", "box", "ball"}) EXPECT_GE(w.BodyId(b), 0) << b;
  EXPECT_TRUE(Body(w, "fridge_door").jointed);
  for (const char* b : {"cup", "box", "ball"}) EXPECT_TRUE(Body(w, b).free) << b;
  // Drawer handles at several heights, the lowest below ARMAR-III's reach (0.35 m).
  double lowest = 1e9, highest = 0;
  for (const BodyInfo& b : w.bodies())
    if (b.name.starts_with("drawer_") && b.name.ends_with("_handle")) {
      lowest = std::min(lowest, w.BodyPose(b.id).t.z());
      highest = std::max(highest, w.BodyPose(b.id).t.z());
    }
  EXPECT_LT(lowest, 0.35);
  EXPECT_GT(highest, 0.7);
}

TEST(WorldsTest, ValveWheelIsAThirtyToFortyCentimetreWheelWithFriction) {
  World w = Load("valve");
  const mjModel* m = w.model();
  int wheel = w.BodyId("valve_wheel");
  ASSERT_GT(wheel, 0);
  ASSERT_EQ(m->body_jntnum[wheel], 1);
  int j = m->body_jntadr[wheel];
  EXPECT_EQ(m->jnt_type[j], mjJNT_HINGE);
  EXPECT_GT(m->dof_frictionloss[m->jnt_dofadr[j]], 0);
  // Outer diameter: farthest rim surface from the axis.
  Eigen::Vector3d axis(m->jnt_axis + 3 * j), c = w.BodyPose(wheel).t;
  double outer = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != wheel || m->geom_type[g] != mjGEOM_CAPSULE) continue;
    Eigen::Vector3d p(w.data()->geom_xpos + 3 * g), z(w.data()->geom_xmat[9 * g + 2],
                                                       w.data()->geom_xmat[9 * g + 5], w.data()->geom_xmat[9 * g + 8]);
    for (double s : {-1.0, 1.0}) {
      Eigen::Vector3d e = p + s * m->geom_size[3 * g + 1] * z - c;
      outer = std::max(outer, (e - e.dot(axis) * axis).norm() + m->geom_size[3 * g]);
    }
  }
  EXPECT_GE(2 * outer, 0.30);
  EXPECT_LE(2 * outer, 0.40);
}

TEST(WorldsTest, ClearPathHasALoosePipeAFreeChairAndAFixedBox) {
  World w = Load("clear-path");
  EXPECT_GE(w.HeadViews().size(), 3u);
  EXPECT_TRUE(Body(w, "pipe").free);
  EXPECT_NEAR(w.model()->geom_size[3 * w.model()->body_geomadr[w.BodyId("pipe")]], 0.025, 1e-9);
  EXPECT_TRUE(Body(w, "chair").free);
  EXPECT_NEAR(Body(w, "chair").mass, 5.0, 0.25);
  EXPECT_FALSE(Body(w, "fixed_box").free);
  EXPECT_FALSE(Body(w, "fixed_box").jointed);
  EXPECT_EQ(w.model()->body_weldid[w.BodyId("fixed_box")], 0);  // welded to the world
}

TEST(WorldsTest, WalkmanHasItsFiveTargets) {
  World w = Load("walkman");
  EXPECT_TRUE(Body(w, "T1_pipe").free);  // the pilot removes it (thesis §7.3.3)
  EXPECT_TRUE(Body(w, "T2_wood_block").free);
  EXPECT_TRUE(Body(w, "T3_metal_block").free);
  // Each obstacle can be carried by WALK-MAN (payload 10 kg) and is Movable
  // (every side under the hierarchy's movable_max_extent, 1 m).
  for (const char* b : {"T1_pipe", "T2_wood_block", "T3_metal_block", "T4_board"}) {
    EXPECT_LT(Body(w, b).mass, 10.0) << b;
    const int g = w.model()->body_geomadr[w.BodyId(b)];
    const mjtNum* s = w.model()->geom_size + 3 * g;
    const double longest = w.model()->geom_type[g] == mjGEOM_CAPSULE ? 2 * (s[0] + s[1]) : 2 * std::max({s[0], s[1], s[2]});
    EXPECT_LT(longest, 1.0) << b;
  }
  // The blocks stand on a fixed bench within WALK-MAN's reach (shoulders at
  // 1.5 m, reach 0.95 m) and are slimmer than its aperture (0.10 m) on one
  // horizontal side: grasped across it (thesis §7.3.3). The bench is longer
  // than movable_max_extent, so never Movable.
  EXPECT_FALSE(Body(w, "bench").free);
  const mjtNum* bench = w.model()->geom_size + 3 * w.model()->body_geomadr[w.BodyId("bench")];
  EXPECT_GT(2 * std::max(bench[0], bench[1]), 1.0);
  for (const char* b : {"T2_wood_block", "T3_metal_block"}) {
    const mjtNum* s = w.model()->geom_size + 3 * w.model()->body_geomadr[w.BodyId(b)];
    EXPECT_LT(2 * std::min(s[0], s[1]), 0.1) << b;
    EXPECT_GT(w.BodyPose(w.BodyId(b)).t.z() + s[2], 1.5 - 0.95 + 0.1) << b;
  }
  EXPECT_TRUE(Body(w, "T4_board").free);
  EXPECT_TRUE(Body(w, "T5_valve_wheel").jointed);
  // The board stands between the robot and the valve.
  double board = w.BodyPose(w.BodyId("T4_board")).t.x(), valve = w.BodyPose(w.BodyId("T5_valve_wheel")).t.x();
  EXPECT_LT(board, valve);
}

TEST(WorldsTest, DoorHasALockedAndAFreeLeaf) {
  World w = Load("door");
  EXPECT_FALSE(Body(w, "door_left").jointed);
  EXPECT_FALSE(Body(w, "door_left").free);
  EXPECT_TRUE(Body(w, "door_right").jointed);
}

}  // namespace
}  // namespace afford::sim
