// World tests of the phase interpreter (program.h): pick-and-place of a free
// box, a kitchen drawer pulled open by its handle, the valve turned with two
// hands, pushes with a flat palm, bad requests, and the exact restore. Poses
// come from the worlds' geometry (SPEC §3: z into the primitive, y along the
// palm, the fingers close along y).
#include "afford/sim/program.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cmath>

#include "test_worlds.h"

namespace afford::sim {
namespace {

using namespace test_worlds;  // NOLINT: the shared test worlds

// A 0.5 kg box (6 × 10 × 8 cm) standing on a fixed table whose top is at 0.5 m.
constexpr const char* kTable = R"(
  <body name="table" pos="0.6 0 0.25"><geom type="box" size="0.3 0.4 0.25"/></body>
  <body name="box" pos="0.6 0 0.54"><freejoint/><geom type="box" size="0.03 0.05 0.04" mass="0.5"/></body>)";
constexpr double kTableTop = 0.5, kBoxHalfHeight = 0.04;

Phase Make(PhaseType type, double distance = 0) {
  Phase p;
  p.type = type;
  p.distance = distance;
  return p;
}
Phase Approach(bool fingers) {
  Phase p = Make(PhaseType::kApproach);
  p.fingers = fingers;
  return p;
}
Phase Move(Direction d, double distance, double force = 0) {
  Phase p = Make(PhaseType::kMove, distance);
  p.direction = d;
  p.force = force;
  return p;
}
Phase Rotate(double angle, double force) {
  Phase p = Make(PhaseType::kRotate);
  p.angle = angle;
  p.force = force;
  return p;
}

// Grasp the box from above, lift 10 cm, 15 cm aside, put it down, let go.
ProgramRequest PickAndPlace() {
  ProgramRequest q;
  q.poses = {PoseAt({0.6, 0, kTableTop + 2 * kBoxHalfHeight}, -Z_, X_)};
  q.phases = {Approach(true),           Make(PhaseType::kClose),      Move(Direction::kUp, 0.1),
              Move(Direction::kAside, 0.15), Move(Direction::kDown, 0.1), Make(PhaseType::kRelease),
              Make(PhaseType::kRetreat, 0.1)};
  q.center = {0.6, 0, kTableTop + kBoxHalfHeight};
  return q;
}

class ProgramTest : public ::testing::Test {
 protected:
  void Load(Result<World> w) {
    auto robot = hierarchy::LoadEmbodiment("armar3");
    ASSERT_TRUE(robot.ok()) << robot.message();
    ASSERT_TRUE(w.ok()) << w.message();
    world_ = std::make_unique<World>(std::move(*w));
    auto r = ProgramRunner::Create(world_.get(), *robot);
    ASSERT_TRUE(r.ok()) << r.message();
    runner_ = std::make_unique<ProgramRunner>(std::move(*r));
  }
  // option: replaces the test world's <option> element when not empty.
  void LoadInline(const std::string& bodies, const std::string& option = "") {
    auto robot = hierarchy::LoadEmbodiment("armar3");
    ASSERT_TRUE(robot.ok());
    std::string xml = Wrap(bodies);
    const std::string plain = "<option timestep=\"0.002\"/>";
    if (!option.empty()) xml.replace(xml.find(plain), plain.size(), option);
    Load(World::FromXml(xml, "test.xml", HandsMjcf(*robot)));
  }
  void LoadBundled(const std::string& name) {
    auto robot = hierarchy::LoadEmbodiment("armar3");
    ASSERT_TRUE(robot.ok());
    Load(World::Load(std::string(AFFORD_DATA_DIR) + "/worlds/" + name + ".xml", HandsMjcf(*robot)));
  }
  ProgramResult Run(const ProgramRequest& q) {
    auto r = runner_->Run(q);
    EXPECT_TRUE(r.ok()) << r.message();
    if (!r.ok()) return {};
    for (std::size_t k = 0; k < r->phases.size(); ++k)
      std::printf("  %zu %-8s %s %s\n", k, std::string(ToString(r->phases[k].type)).c_str(),
                  r->phases[k].ok ? "ok  " : "FAIL", r->phases[k].note.c_str());
    std::printf("  %s (%d steps, %.1f ms)\n", r->completed ? "completed" : r->reason.c_str(), r->steps, r->wall_ms);
    return *r;
  }
  // The capsule (bar) geom of a kitchen handle body, −1 none.
  int Bar(const std::string& handle) const {
    const mjModel* m = world_->model();
    const int body = world_->BodyId(handle);
    for (int g = 0; g < m->ngeom; ++g)
      if (body >= 0 && m->geom_bodyid[g] == body && m->geom_type[g] == mjGEOM_CAPSULE) return g;
    return -1;
  }
  std::unique_ptr<World> world_;
  std::unique_ptr<ProgramRunner> runner_;
};

TEST_F(ProgramTest, PickAndPlaceBoxOnTable) {
  LoadInline(kTable);
  const int box = world_->BodyId("box");
  const RigidPose X0 = world_->BodyPose(box);
  const auto r = Run(PickAndPlace());
  EXPECT_TRUE(r.completed) << r.reason;
  EXPECT_EQ(r.target, "box");
  EXPECT_TRUE(r.grasped);
  EXPECT_NEAR(r.max_rise, 0.1, 0.02);
  EXPECT_GT(r.displacement, 0.1);
  EXPECT_EQ(r.moved, std::vector<std::string>{"box"});
  ASSERT_EQ(r.phases.size(), 7u);
  const std::string json = r.ToJson();
  EXPECT_NE(json.find("\"max_rise\""), std::string::npos);
  EXPECT_NE(json.find("\"phase\":\"release\""), std::string::npos) << json;
  // The box ends at rest on the table, upright, 15 cm aside (+y: the centre
  // is on the base's x axis).
  const RigidPose X = world_->BodyPose(box);
  EXPECT_NEAR(X.t.z(), X0.t.z(), 0.005);
  EXPECT_GT(X.t.y() - X0.t.y(), 0.1);
  EXPECT_LT(r.rotation, 0.1);
  const mjModel* m = world_->model();
  const double* v = world_->data()->qvel + m->body_dofadr[box];
  EXPECT_LT(Eigen::Map<const Eigen::Vector3d>(v).norm(), 0.01);
  world_->Step(250);
  EXPECT_LT((world_->BodyPose(box).t - X.t).norm(), 0.002);
}

// The emergency stop (ActionOptions::stop), raised as phase 2 begins (the
// lift): that phase ends after one physics step, nothing concluded; every
// phase was announced to on_phase before it ran.
TEST_F(ProgramTest, StopEndsTheProgramWithinOneStep) {
  LoadInline(kTable);
  auto robot = hierarchy::LoadEmbodiment("armar3");
  ASSERT_TRUE(robot.ok());
  std::atomic<bool> stop{false};
  ActionOptions o;
  o.stop = &stop;
  auto runner = ProgramRunner::Create(world_.get(), *robot, o);
  ASSERT_TRUE(runner.ok()) << runner.message();
  ProgramRequest q = PickAndPlace();
  std::vector<int> begun;
  q.on_phase = [&](int k, double) {
    begun.push_back(k);
    if (k == 2) stop = true;
  };
  auto r = runner->Run(q);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_TRUE(r->stopped);
  EXPECT_TRUE(r->unstable);
  EXPECT_EQ(r->failed_phase, 2);
  EXPECT_EQ(begun, (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(r->phases.size(), 3u);
  EXPECT_NEAR(r->phases[2].sim_time, world_->model()->opt.timestep, 1e-9);
  EXPECT_NE(r->ToJson().find("\"stopped\":true"), std::string::npos);
}

TEST_F(ProgramTest, KitchenDrawerPulledOpenByItsHandle) {
  LoadBundled("kitchen");
  // drawer_03: its handle bar (capsule r 1.2 cm along y) sits 5.4 cm before
  // the drawer front; the palm comes from the robot (+x), the fingers close
  // along world z across the bar.
  const mjModel* m = world_->model();
  const int bar = Bar("drawer_03_handle");
  ASSERT_GE(bar, 0);
  const Eigen::Vector3d c(world_->data()->geom_xpos + 3 * bar);
  const double radius = m->geom_size[3 * bar];
  ProgramRequest q;
  q.poses = {PoseAt(c - radius * X_, X_, Z_)};
  q.phases = {Approach(true), Make(PhaseType::kClose), Move(Direction::kBack, 0.2, 60), Make(PhaseType::kRelease),
              Make(PhaseType::kRetreat)};
  const auto r = Run(q);
  EXPECT_TRUE(r.completed) << r.reason;
  EXPECT_EQ(r.target, "drawer_03_handle");
  EXPECT_GE(r.joint, 0.1);
  EXPECT_LE(r.joint, 0.21);
  EXPECT_NEAR(world_->data()->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "drawer_03_slide")]], r.joint, 1e-9);
  const std::vector<std::string>& moved = r.moved;
  EXPECT_NE(std::find(moved.begin(), moved.end(), "drawer_03"), moved.end());
  EXPECT_EQ(std::find(moved.begin(), moved.end(), "drawer_02"), moved.end());
}

// A cupboard door's handle swings on the door's arc: a straight pull drags
// the bar across the fingers until it slips out; a compliant move
// (Phase::comply) yields across its direction and re-aims along the hand's
// own motion, and the door opens. Both hinge sides (upper_door_10 opens
// anticlockwise, upper_door_11 clockwise), and the drawer's straight run.
TEST_F(ProgramTest, CompliantPullFollowsTheDoorsArc) {
  LoadBundled("kitchen");
  const mjModel* m = world_->model();
  // Palm square to the door front (+x) on the bar's front, fingers closing
  // along y across the vertical bar (or along z across a drawer's).
  auto pull = [&](const std::string& part, bool comply) {
    const int bar = Bar(part + "_handle");
    EXPECT_GE(bar, 0);
    if (bar < 0) return ProgramResult{};
    const Eigen::Vector3d c(world_->data()->geom_xpos + 3 * bar);
    const bool vertical = std::fabs(world_->data()->geom_xmat[9 * bar + 8]) > 0.9;  // capsule axis = its z
    ProgramRequest q;
    q.poses = {PoseAt(c - m->geom_size[3 * bar] * X_, X_, vertical ? Y_ : Z_)};
    Phase move = Move(Direction::kBack, 0.25, 80);
    move.comply = comply;
    q.phases = {Approach(true), Make(PhaseType::kClose), move, Make(PhaseType::kRelease), Make(PhaseType::kRetreat)};
    q.keep_effect = false;
    std::printf("%s, %s:\n", part.c_str(), comply ? "compliant" : "straight");
    return Run(q);
  };
  const ProgramResult straight = pull("upper_door_10", false);
  EXPECT_FALSE(straight.completed);
  EXPECT_LT(straight.displacement, 0.125) << "half the pull";
  for (const char* door : {"upper_door_10", "upper_door_11"}) {
    const ProgramResult r = pull(door, true);
    EXPECT_TRUE(r.completed) << door << ": " << r.reason;
    EXPECT_EQ(r.target, std::string(door) + "_handle");
    EXPECT_GE(r.displacement, 0.125) << door;  // pull-open's M: half the 25 cm pull
    EXPECT_GE(r.joint, 0.5) << door << ": the door turned (rad)";
  }
  const ProgramResult drawer = pull("drawer_03", true);
  EXPECT_TRUE(drawer.completed) << drawer.reason;
  EXPECT_GE(drawer.joint, 0.2);  // m: it runs straight, the compliant pull with it
}

TEST_F(ProgramTest, ValveTurnedWithTwoHandsOnTheRim) {
  LoadBundled("valve");
  const int wheel = world_->BodyId("valve_wheel");
  ASSERT_GE(wheel, 0);
  const Eigen::Vector3d c = world_->BodyPose(wheel).t;
  const double R = 0.18, tube = 0.014;  // rim radius and tube radius (valve.xml)
  ProgramRequest q;
  // The rim's outer surface left and right of the hub, z towards the axis,
  // the fingers closing along the wheel's axis (x) across the tube.
  q.poses = {PoseAt(c + (R + tube) * Y_, -Y_, X_), PoseAt(c - (R + tube) * Y_, Y_, X_)};
  q.axis = -X_;
  q.center = c;
  q.phases = {Approach(true), Make(PhaseType::kClose), Rotate(M_PI / 2, 60), Make(PhaseType::kRelease),
              Make(PhaseType::kRetreat)};
  const auto r = Run(q);
  EXPECT_TRUE(r.completed) << r.reason;
  EXPECT_EQ(r.target, "valve_wheel");
  EXPECT_TRUE(r.grasped);
  EXPECT_GE(r.joint, 1.2);
  EXPECT_GE(r.rotation, 1.2);
  EXPECT_LT(r.max_rise, 0.01);  // it turns in place
}

TEST_F(ProgramTest, FlatPalmPushMovesAFreeBox) {
  LoadInline(kBoxes);
  ProgramRequest q;
  q.poses = {PoseAt({0.5, 0, 0.1}, X_, Z_)};  // the free box's face towards the robot
  // Forward of a base turned 90° to the left is world +y: the palm slides
  // along the face and the box barely moves; a vector along +x pushes it.
  q.base.R = Eigen::AngleAxisd(M_PI / 2, Z_).toRotationMatrix();
  q.keep_effect = false;
  q.phases = {Approach(false), Move(Direction::kForward, 0.2, 100), Make(PhaseType::kRetreat)};
  EXPECT_LT(Run(q).displacement, 0.05);
  Phase along = Move(Direction::kVector, 0.2, 100);
  along.vector = X_;
  q.phases = {Approach(false), along, Make(PhaseType::kRetreat)};
  EXPECT_GT(Run(q).displacement, 0.1);
  q.keep_effect = true;
  q.phases = {Approach(false), Move(Direction::kGrasp, 0.2, 100), Make(PhaseType::kRetreat)};
  const auto r = Run(q);
  EXPECT_TRUE(r.completed) << r.reason;
  EXPECT_EQ(r.target, "free_box");
  EXPECT_FALSE(r.grasped);
  EXPECT_GT(r.displacement, 0.1);
  EXPECT_EQ(r.moved, std::vector<std::string>{"free_box"});
  EXPECT_EQ(r.joint, 0.0);  // a free joint is not a hinge or slide
  EXPECT_GT(world_->Moved(world_->BodyId("free_box")), 0.1);
}

TEST_F(ProgramTest, PushingAFixedBoxReachesTheForceLimit) {
  LoadInline(kBoxes);
  ProgramRequest q;
  q.poses = {PoseAt({0.5, 1, 0.1}, X_, Z_)};
  q.phases = {Approach(false), Move(Direction::kGrasp, 0.2, 60), Make(PhaseType::kRetreat)};
  const auto r = Run(q);
  EXPECT_FALSE(r.completed);
  EXPECT_FALSE(r.unstable);
  EXPECT_EQ(r.failed_phase, 1);
  EXPECT_EQ(r.reason.rfind("phase 1 move: force limit 60 N reached", 0), 0u) << r.reason;
  ASSERT_EQ(r.phases.size(), 2u);
  EXPECT_TRUE(r.phases[0].ok);
  EXPECT_FALSE(r.phases[1].ok);
  EXPECT_GE(r.max_force, 60);
  EXPECT_TRUE(r.moved.empty());
  EXPECT_LT(r.displacement, 1e-6);
  // The contact holds at the failure; the hands are parked afterwards.
  EXPECT_TRUE(r.contact);
  EXPECT_TRUE(runner_->hands().Parked(0));
}

TEST_F(ProgramTest, ApproachIntoNothingAndBlockedApproachFail) {
  LoadInline(kBoxes);
  ProgramRequest q;
  q.poses = {PoseAt({0.5, 3, 0.1}, X_, Z_)};  // in the air
  q.phases = {Approach(false), Make(PhaseType::kRetreat)};
  auto r = Run(q);
  EXPECT_EQ(r.failed_phase, 0);
  EXPECT_NE(r.reason.find("finds nothing"), std::string::npos) << r.reason;
  EXPECT_FALSE(r.blocked);
  // A pose 10 cm inside the free box: the palm meets its face before it.
  q.poses = {PoseAt({0.6, 0, 0.1}, X_, Z_)};
  r = Run(q);
  EXPECT_TRUE(r.blocked);
  EXPECT_NE(r.reason.find("phase 0 approach: hand 0 is blocked: it meets free_box"), std::string::npos) << r.reason;
}

TEST_F(ProgramTest, BadRequestsAreErrors) {
  LoadInline(kBoxes);
  const RigidPose X = PoseAt({0.5, 0, 0.1}, X_, Z_);
  auto error = [&](ProgramRequest q, const std::string& what) {
    auto r = runner_->Run(q);
    ASSERT_FALSE(r.ok()) << what;
    EXPECT_NE(r.message().find(what), std::string::npos) << r.message();
  };
  ProgramRequest q;
  q.poses = {X};
  error(q, "no phases");
  q.phases = {Approach(false)};
  q.poses = {X, X, X};
  error(q, "expected 1 or 2 poses");
  q.poses = {};
  error(q, "expected 1 or 2 poses");
  q.poses = {X};
  Phase p = Move(Direction::kUp, 0.1);
  p.hands = {1};
  q.phases = {Approach(false), p};
  error(q, "phase 1 move: hand 1, but the request has 1 pose");
  q.phases = {Approach(false), Move(Direction::kUp, -0.1)};
  error(q, "phase 1 move: distance: expected a number >= 0, got -0.1");
  q.phases = {Move(Direction::kUp, 0.1)};
  error(q, "phase 0 move: hand 0 has not approached");
  q.phases = {Approach(false), Make(PhaseType::kRetreat), Move(Direction::kUp, 0.1)};
  error(q, "phase 2 move: acts on no hand");
  p = Move(Direction::kVector, 0.1);
  p.vector = {1, 1, 0};
  q.phases = {Approach(false), p};
  error(q, "vector: expected a unit vector");
  q.phases = {Approach(false), Make(PhaseType::kContact)};
  error(q, "force: expected the press force > 0");
  // Nothing was simulated.
  EXPECT_EQ(world_->data()->time, 0.0);
  EXPECT_EQ(std::string(ToString(*PhaseTypeFromString("rotate"))), "rotate");
  EXPECT_EQ(*DirectionFromString("aside"), Direction::kAside);
  auto bad = PhaseTypeFromString("grab");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(),
            "phase 'grab' is not in the vocabulary (approach, contact, close, open, move, rotate, hold, release, "
            "retreat)");
}

TEST_F(ProgramTest, WithoutKeepEffectTheWorldIsRestoredExactly) {
  LoadInline(kTable);
  world_->Step(10);  // not the initial state
  const Snapshot before = world_->Save();
  ProgramRequest q = PickAndPlace();
  q.keep_effect = false;
  const auto r = Run(q);
  EXPECT_TRUE(r.completed) << r.reason;
  EXPECT_GT(r.displacement, 0.1);
  const Snapshot after = world_->Save();
  EXPECT_EQ(after.time, before.time);
  EXPECT_EQ(after.qpos, before.qpos);
  EXPECT_EQ(after.qvel, before.qvel);
  EXPECT_EQ(after.mocap_pos, before.mocap_pos);
  // And the same program runs the same way again.
  const auto again = Run(q);
  // (Not bit for bit: World::Save keeps no solver warm start.)
  EXPECT_EQ(again.steps, r.steps);
  EXPECT_NEAR(again.displacement, r.displacement, 1e-6);
}

TEST_F(ProgramTest, ContactPressesUpToItsForce) {
  LoadInline(kBoxes);
  ProgramRequest q;
  q.poses = {PoseAt({0.6, -0.6, 0}, -Z_, X_)};  // the floor
  Phase press = Make(PhaseType::kContact, 0.05);
  press.force = 40;
  Phase hold = Make(PhaseType::kHold);
  hold.duration = 0.2;
  q.phases = {Approach(false), press, hold, Make(PhaseType::kRetreat)};
  const auto r = Run(q);
  EXPECT_TRUE(r.completed) << r.reason;
  EXPECT_EQ(r.target, "world");
  EXPECT_GE(r.max_force, 40);
  EXPECT_TRUE(r.contact);
  EXPECT_NEAR(r.phases[2].sim_time, 0.2 + 0.05, 0.01);  // hold + settle
  // 40 N cannot be reached pressing on a free box sliding away 1 cm.
  q.poses = {PoseAt({0.5, 0, 0.1}, X_, Z_)};
  press.distance = 0.01;
  press.force = 500;
  q.phases = {Approach(false), press};
  const auto soft = Run(q);
  EXPECT_EQ(soft.failed_phase, 1);
  EXPECT_NE(soft.reason.find("the force was not reached"), std::string::npos) << soft.reason;
}

TEST_F(ProgramTest, HeavyBlockSlipsOutOfTheHand) {
  LoadInline(kPipeAndBlock);
  // The 200 kg block (8 cm thick along x) grasped from above: 80 N of grip
  // friction cannot lift it, the fingers slide up its faces and off.
  ProgramRequest q;
  q.poses = {PoseAt({0.6, 1, 0.30}, -Z_, X_)};
  q.phases = {Approach(true), Make(PhaseType::kClose), Move(Direction::kUp, 0.1), Make(PhaseType::kRelease)};
  const auto r = Run(q);
  EXPECT_EQ(r.failed_phase, 2);
  EXPECT_EQ(r.reason.rfind("phase 2 move: block slipped out of the hand after", 0), 0u) << r.reason;
  EXPECT_TRUE(r.grasped);  // the close itself held
  EXPECT_LT(r.max_rise, 0.005);
}

TEST_F(ProgramTest, FixedWheelStopsTheRotationAtTheForceLimit) {
  LoadInline(Valves());
  ProgramRequest q;
  q.poses = {PoseAt({0.6, 1, 1.18}, -Z_, X_)};  // the top of the fixed disc's rim
  q.axis = -X_;
  q.center = {0.6, 1, 1};
  q.phases = {Approach(true), Make(PhaseType::kClose), Rotate(M_PI / 2, 60), Make(PhaseType::kRelease)};
  const auto r = Run(q);
  EXPECT_EQ(r.failed_phase, 2);
  EXPECT_EQ(r.reason.rfind("phase 2 rotate: force limit 60 N reached", 0), 0u) << r.reason;
  EXPECT_EQ(r.joint, 0.0);
  EXPECT_LT(r.rotation, 1e-6);
  EXPECT_TRUE(r.moved.empty());
  // The same on the valve beside it turns it.
  q.poses = {PoseAt({0.6, 0, 1.18}, -Z_, X_)};
  q.center = {0.6, 0, 1};
  const auto valve = Run(q);
  EXPECT_TRUE(valve.completed) << valve.reason;
  EXPECT_GE(valve.joint, 1.2);
}

TEST_F(ProgramTest, TwoHandsLiftABoxTogether) {
  // A 4 kg box (8 × 40 × 30 cm), grasped from above at both ends. Carrying
  // it takes elliptic friction cones: under MuJoCo's default pyramidal cone
  // (impratio 1) it creeps down through the fingers (2.8 cm during the
  // lift) and slips out on the way down (docs/ACTIONS.md, "Programs").
  LoadInline(R"(
  <body name="box" pos="0.6 0 0.15"><freejoint/><geom type="box" size="0.04 0.2 0.15" mass="4"/></body>)",
             R"(<option timestep="0.002" cone="elliptic" impratio="10"/>)");
  ProgramRequest q;
  q.poses = {PoseAt({0.6, 0.1, 0.30}, -Z_, X_), PoseAt({0.6, -0.1, 0.30}, -Z_, X_)};
  Phase hold = Make(PhaseType::kHold);
  hold.duration = 0.3;
  q.phases = {Approach(true),  Make(PhaseType::kClose), Move(Direction::kUp, 0.1), hold, Move(Direction::kDown, 0.1),
              Make(PhaseType::kRelease), Make(PhaseType::kRetreat)};
  const auto r = Run(q);
  EXPECT_TRUE(r.completed) << r.reason;
  EXPECT_TRUE(r.grasped);
  EXPECT_NEAR(r.max_rise, 0.1, 0.02);
  EXPECT_LT(r.displacement, 0.01);  // put back where it stood
}

// Aside is the path's y, to the side of the target away from the path's x
// axis: a base turned to face a target on its right still carries it right,
// away from the way in, when the path is the start base.
TEST(AsideDirectionTest, AwayFromThePathsAxis) {
  RigidPose start;  // at the origin, facing +x
  const Eigen::Vector3d right(1.0, -0.35, 0.8), left(1.0, 0.35, 0.8), ahead(1.0, 0.0, 0.8);
  EXPECT_TRUE(AsideDirection(start, right).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(AsideDirection(start, left).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(AsideDirection(start, ahead).isApprox(Eigen::Vector3d::UnitY()));  // on the axis: +y
  RigidPose facing;  // 0.1 m before the right target, turned to face it
  const double yaw = std::atan2(right.y(), right.x());
  facing.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  facing.t = Eigen::Vector3d(right.x(), right.y(), 0) - 0.1 * facing.R.col(0);
  // From the facing base, aside is square to the way it faces, the side
  // left to rounding: the target lies on its axis.
  const Eigen::Vector3d a = AsideDirection(facing, right);
  EXPECT_NEAR(a.z(), 0.0, 1e-12);
  EXPECT_NEAR(a.dot(facing.R.col(0)), 0.0, 1e-12);
}

}  // namespace
}  // namespace afford::sim
