// The autonomous strategies, run as `afford run` runs them (strategy::Run,
// fixed seeds): each scenario's expected outcome, the report's contract,
// base placement, pilot scripts and bad input. The assertions read the
// world's outcome (which bodies moved, which joints turned) from the report;
// the strategy itself only ever saw the belief.
#include "afford/strategy/strategy.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>
#include <nlohmann/json.hpp>

#include "afford/memory/memory.h"
#include "afford/oac/execute.h"
#include "afford/sim/reach.h"
#include "afford/strategy/pilot.h"

namespace afford::strategy {
namespace {

namespace fs = std::filesystem;

std::string OutDir(const std::string& name) {
  return (fs::temp_directory_path() / ("afford_strategy_test_" + std::to_string(::getpid())) / name).string();
}

std::string TempDir(const std::string& name) {
  const std::string d = OutDir(name);
  fs::remove_all(d);
  return d;
}

Report RunScenario(const std::string& scenario, std::uint64_t seed = 1, const std::string& pilot = "") {
  RunOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.pilot = pilot;
  o.out = TempDir(scenario + (pilot.empty() ? "" : "_pilot"));
  o.threads = 2;
  o.print = [](const std::string& l) { std::printf("  | %s\n", l.c_str()); };
  auto r = strategy::Run(o);
  EXPECT_TRUE(r.ok()) << r.message();
  if (!r.ok()) return {};
  for (const char* f : {"report.json", "memory.db", "topview.svg"}) EXPECT_TRUE(fs::exists(o.out + "/" + f)) << f;
  return *r;
}

bool Touches(const Step& s, const std::string& body) {
  return std::find(s.bodies.begin(), s.bodies.end(), body) != s.bodies.end();
}

// The first step of `oac` whose hands touched `body`, or nullptr.
const Step* Find(const Report& r, const std::string& oac, const std::string& body) {
  for (const auto& s : r.steps)
    if (s.oac == oac && Touches(s, body)) return &s;
  return nullptr;
}

TEST(StrategyTest, DoorLockedLeafHoldsFreeLeafGivesWay) {
  const Report r = RunScenario("door");
  const Step* locked = Find(r, "validate-lean", "door_left");
  const Step* free = Find(r, "validate-lean", "door_right");
  ASSERT_NE(locked, nullptr) << r.summary;
  ASSERT_NE(free, nullptr) << r.summary;
  EXPECT_EQ(locked->outcome, "confirmed");
  EXPECT_EQ(free->outcome, "refuted");
  EXPECT_GT(locked->e_after, locked->e_before);
  EXPECT_LT(free->e_after, free->e_before);
  EXPECT_TRUE(r.success) << r.summary;
}

// Success is claimed only when the world agrees: the valve joint turned at
// least the 90° the strategy counted from successful bi-turns.
void ExpectValveConsistent(const Report& r, const std::string& joint) {
  for (const auto& s : r.steps) EXPECT_EQ(s.oac, "bi-turn");
  ASSERT_TRUE(r.joints.count(joint)) << joint;
  if (r.success) {
    EXPECT_GE(std::fabs(r.joints.at(joint)), M_PI / 2 - 0.1) << r.summary;
  }
}

// The bundled valve: the spoked wheel is perceived as one round plane (the
// thin-planes pass, docs/PERCEPTION.md), Bi-Turn is detected on it and the
// strategy turns the wheel by bi-turn alone, from poses of the belief.
TEST(StrategyTest, ValveOnlyActsOnBiTurnFromTheBelief) {
  const Report r = RunScenario("valve");
  ExpectValveConsistent(r, "valve_turn");
  EXPECT_TRUE(r.success) << r.summary;
  ASSERT_FALSE(r.steps.empty()) << r.summary;
  EXPECT_GE(std::fabs(r.joints.at("valve_turn")), M_PI / 2 - 0.1) << r.summary;
  for (std::size_t i = 0; i < r.steps.size(); ++i) EXPECT_TRUE(Touches(r.steps[i], "valve_wheel")) << i;
}

// A solid hand wheel (a disc) is perceived as a round plane: Bi-Turn is
// detected and the strategy runs bi-turn on its best reachable pairs, never
// a failed pair twice.
TEST(StrategyTest, ValveSolidWheelIsTurnedByProposedPairs) {
  const std::string dir = TempDir("wheel_world");
  fs::create_directories(dir);
  std::ofstream(dir + "/wheel.xml") << R"(<mujoco model="wheel"><compiler angle="degree" autolimits="true"/>
  <option timestep="0.002"/><default><geom friction="0.6 0.005 0.0001"/></default><worldbody>
  <geom name="floor" type="plane" size="0 0 0.1"/><site name="robot_base" pos="0 0 0"/>
  <camera name="head_front" pos="0.05 0 1.55" xyaxes="0 -1 0 0.2588 0 0.9659"/>
  <camera name="head_down" pos="0.05 0 1.55" xyaxes="0 -1 0 0.5 0 0.866"/>
  <body name="wall" pos="1.1 0 1.25"><geom type="box" size="0.1 2 1.25"/></body>
  <body name="valve_wheel" pos="0.9 0 1.1">
    <joint name="valve_turn" type="hinge" axis="1 0 0" damping="0.5" frictionloss="2" armature="0.02"/>
    <geom name="disc" type="cylinder" size="0.18 0.02" zaxis="1 0 0" density="2700"/></body>
  </worldbody></mujoco>)";
  RunOptions o;
  o.scenario = "valve";
  o.world = dir + "/wheel.xml";
  o.out = TempDir("wheel");
  o.threads = 2;
  o.max_attempts = 12;
  auto r = strategy::Run(o);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_FALSE(r->steps.empty()) << r->summary;
  ExpectValveConsistent(*r, "valve_turn");
  for (std::size_t i = 0; i < r->steps.size(); ++i) {
    EXPECT_TRUE(Touches(r->steps[i], "valve_wheel")) << i;
    ASSERT_EQ(r->steps[i].poses.size(), 2u);
    for (std::size_t j = 0; j < i; ++j) {
      if (r->steps[j].outcome == "success") continue;
      const bool same = (r->steps[j].poses[0].t - r->steps[i].poses[0].t).norm() < 1e-9 &&
                        (r->steps[j].poses[1].t - r->steps[i].poses[1].t).norm() < 1e-9 &&
                        r->steps[j].poses[0].R.isApprox(r->steps[i].poses[0].R, 1e-9) &&
                        r->steps[j].poses[1].R.isApprox(r->steps[i].poses[1].R, 1e-9);
      EXPECT_FALSE(same) << "step " << i << " repeats failed step " << j;
    }
  }
}

// What clear-path achieves on the bundled world (docs/STRATEGIES.md): the
// fixed box's Push is refuted and the box stays; the chair's Push is
// confirmed and the chair is pushed; the pipe is lifted away (a Lift up to
// 5 cm farther goes before a Push); the memory rebuilds to the belief the
// run reported.
TEST(StrategyTest, ClearPathLiftsThePipeRefutesTheFixedBoxAndPushesTheChair) {
  const Report r = RunScenario("clear-path");
  const Step* box = Find(r, "validate-push", "fixed_box");
  ASSERT_NE(box, nullptr) << r.summary;
  EXPECT_EQ(box->outcome, "refuted");
  EXPECT_LT(box->e_after, 0.5);
  EXPECT_EQ(r.bodies.count("fixed_box"), 0u);  // part of the static world: nothing to move
  const Step* chair = nullptr;
  for (const auto& s : r.steps)
    if (!chair && s.oac == "validate-push" && Touches(s, "chair") && s.outcome == "confirmed") chair = &s;
  ASSERT_NE(chair, nullptr) << r.summary;
  EXPECT_GT(chair->e_after, chair->e_before);
  ASSERT_NE(Find(r, "push-away", "chair"), nullptr) << r.summary;
  EXPECT_GT(r.bodies.at("chair").moved, 0.05);
  // The pipe is lifted away (thesis §7.3.2): validate-lift confirmed on the
  // pipe's cylinder, then remove carries it out of the corridor.
  const Step* lifted = nullptr;
  for (const auto& s : r.steps)
    if (!lifted && s.oac == "remove" && s.outcome == "success" && Touches(s, "pipe")) lifted = &s;
  ASSERT_NE(lifted, nullptr) << r.summary;
  EXPECT_GT(r.bodies.at("pipe").moved, 0.3);
  // An execution follows a confirmed validation of the same primitive; every
  // step says why it was chosen; each perception is taken from the start base.
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    EXPECT_FALSE(r.steps[i].reason.empty());
    if (r.steps[i].oac == "remove" || r.steps[i].oac == "push-away") {
      ASSERT_GT(i, 0u);
      EXPECT_EQ(r.steps[i - 1].outcome, "confirmed");
      EXPECT_EQ(r.steps[i - 1].primitive, r.steps[i].primitive);
    }
  }
  ASSERT_GE(r.perceptions.size(), 2u);
  for (const auto& p : r.perceptions) EXPECT_TRUE(p.base.t.isZero(1e-12));
  // The memory holds one action per step, and an observation per conclusive one.
  auto mem = memory::Memory::Open(OutDir("clear-path") + "/memory.db");
  ASSERT_TRUE(mem.ok()) << mem.message();
  std::size_t actions = 0, conclusive = 0;
  for (const auto& p : r.perceptions) actions += mem->Actions(p.scene)->size();
  for (const auto& s : r.steps) conclusive += s.observation > 0;
  EXPECT_EQ(actions, r.steps.size());
  EXPECT_GT(conclusive, 0u);
  // `afford memory rebuild` reproduces the belief the run acted on: each
  // scene's log rebuilt from the database alone gives, at the pose of the
  // last step on each (affordance, primitive) of the scene, exactly the E the
  // run reported after that step.
  std::map<std::tuple<std::int64_t, std::string, int>, const Step*> last;
  for (const auto& s : r.steps)
    if (s.observation > 0) last[{s.scene, s.affordance, s.primitive}] = &s;
  ASSERT_FALSE(last.empty());
  for (const auto& [key, s] : last) {
    fusion::FusedScene::Options fo;
    fo.evaluation.best = sim::ValidationOptions{}.best;
    auto loaded = memory::LoadScene(*mem, s->scene, fo);
    ASSERT_TRUE(loaded.ok()) << loaded.message();
    const fusion::FusedScene& f = loaded->fused;
    const int i = f.PrimitiveIndex(s->primitive);
    ASSERT_GE(i, 0);
    const belief::Field* fld = f.Field(f.hierarchy().Find(s->affordance), static_cast<std::size_t>(i));
    ASSERT_NE(fld, nullptr);
    const std::size_t j = oac::NearestSample(f.sampling(static_cast<std::size_t>(i)), s->poses[0]);
    EXPECT_EQ(static_cast<float>(s->e_after), fld->b[j] + 0.5f * (1.0f - fld->b[j] - fld->d[j]))
        << s->oac << " on primitive " << s->primitive << " of scene " << s->scene;
  }
}

// The kitchen: pull-open only on what the belief offers; a drawer is pulled
// open on a handle perceived in the organized centre view, and a cupboard
// door on one perceived in the upper view (the compliant pull follows the
// door's arc, docs/ACTIONS.md; docs/STRATEGIES.md).
TEST(StrategyTest, KitchenPullsOpenADrawerAndACupboardDoorFromTheBelief) {
  const Report r = RunScenario("kitchen");
  EXPECT_TRUE(r.success) << r.summary;
  double drawer = 0, door = 0;  // m, rad
  for (const auto& [name, v] : r.joints) {
    if (name.rfind("drawer_", 0) == 0) drawer = std::max(drawer, std::fabs(v));
    if (name.find("door_") != std::string::npos) door = std::max(door, std::fabs(v));
  }
  for (const auto& s : r.steps) EXPECT_EQ(s.oac, "pull-open");
  EXPECT_GE(drawer, 0.1) << r.summary;  // open by at least 10 cm
  EXPECT_GE(door, 0.4) << r.summary;    // swung by at least 23°
  bool drawer_ok = false, door_ok = false;  // a successful pull-open on each kind of handle
  for (const auto& s : r.steps)
    for (const auto& b : s.bodies) {
      drawer_ok |= s.outcome == "success" && b.rfind("drawer_", 0) == 0;
      door_ok |= s.outcome == "success" && b.find("door_") != std::string::npos;
    }
  EXPECT_TRUE(drawer_ok) << r.summary;
  EXPECT_TRUE(door_ok) << r.summary;
}

// WALK-MAN (thesis §7.3.3): the pipe T1, the blocks T2 and T3 and the board
// T4 are removed — each lifted, carried aside and put down (remove's M) —
// before the valve T5 is turned 90° by bi-turn; every pose from the belief.
// The blocks are grasped across their 6 cm slim side: the hand comes down on
// the top face and closes along the world's y, across the block.
TEST(StrategyTest, WalkmanRemovesThePipeTheBlocksAndTheBoardThenTurnsTheValve) {
  const Report r = RunScenario("walkman");
  ASSERT_TRUE(r.success) << r.summary;
  EXPECT_GE(std::fabs(r.joints.at("T5_turn")), M_PI / 2 - 0.1);
  std::size_t last_remove = 0, first_turn = r.steps.size();
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const Step& s = r.steps[i];
    ASSERT_TRUE(s.oac == "remove" || s.oac == "bi-turn") << s.oac;
    if (s.oac == "remove") last_remove = i;
    if (s.oac == "bi-turn") first_turn = std::min(first_turn, i);
  }
  EXPECT_LT(last_remove, first_turn);  // the work area cleared first, then the valve
  for (const char* body : {"T1_pipe", "T2_wood_block", "T3_metal_block", "T4_board"}) {
    const Step* removed = nullptr;
    for (const auto& s : r.steps)
      if (!removed && s.oac == "remove" && s.outcome == "success" && Touches(s, body)) removed = &s;
    ASSERT_NE(removed, nullptr) << body;
    EXPECT_GE(r.bodies.at(body).moved, 0.5) << body;
    if (std::string(body) == "T2_wood_block" || std::string(body) == "T3_metal_block") {
      const sim::RigidPose& X = removed->poses.front();
      EXPECT_LT(X.R.col(2).z(), -0.9) << body;                // from above, onto the top face
      EXPECT_GT(std::fabs(X.R.col(1).y()), 0.9) << body;      // closing across the slim side
    }
  }
  ASSERT_LT(first_turn, r.steps.size());
  EXPECT_TRUE(Touches(r.steps[first_turn], "T5_valve_wheel"));
  EXPECT_GE(r.perceptions.size(), 5u);  // again after each removal, then the valve with every head view
  EXPECT_GT(r.perceptions.back().views, 1u);
}

// A pilot script: click the board, validate Lean at the best proposal, then
// at proposal 1 shifted 2 cm down. The commands run in order; a command that
// cannot be carried out ends the run with its reason.
TEST(StrategyTest, PilotScriptDrivesTheRobot) {
  const std::string dir = TempDir("pilot_script");
  fs::create_directories(dir);
  std::ofstream(dir + "/p.json") << R"({"schema": "afford.pilot-script/1", "commands": [
      {"command": "select", "point": [1.2, 0.7, 0.93]}, {"command": "oac", "name": "validate-lift"},
      {"command": "execute"},
      {"command": "proposal", "index": 1}, {"command": "shift", "delta": [0, 0.02, 0]},
      {"command": "execute"}]})";
  const Report r = RunScenario("walkman", 1, dir + "/p.json");
  ASSERT_FALSE(r.perceptions.empty());
  ASSERT_FALSE(r.steps.empty()) << r.summary;
  EXPECT_EQ(r.steps[0].oac, "validate-lift");
  EXPECT_NE(r.steps[0].reason.find("pilot"), std::string::npos);
  if (r.steps.size() == 2) {
    EXPECT_NE(r.steps[1].reason.find("shifted"), std::string::npos);
    EXPECT_EQ(r.steps[1].primitive, r.steps[0].primitive);
  } else {
    EXPECT_FALSE(r.success);
    EXPECT_NE(r.summary.find("pilot command 5"), std::string::npos) << r.summary;
  }
}

TEST(StrategyTest, ReportFollowsTheRunSchema) {
  const std::string dir = TempDir("schema");
  Report r;
  r.scenario = "door";
  r.robot = "armar3";
  Step s;
  s.oac = "validate-lean";
  s.primitive = 3;
  s.outcome = "refuted";
  s.bodies = {"door_right"};
  r.steps.push_back(s);
  r.bodies["door_right"] = {0.0, 0.3};
  r.joints["door_right_hinge"] = -0.3;
  const auto j = nlohmann::json::parse(ReportJson(r));
  EXPECT_EQ(j["schema"], "afford.run/1");
  for (const char* k : {"scenario", "world", "robot", "seed", "success", "steps", "bodies", "joints"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"oac", "primitive", "affordance", "e_before", "e_after", "outcome", "bodies", "ms", "base",
                        "reason"})
    EXPECT_TRUE(j["steps"][0].contains(k)) << k;
  EXPECT_DOUBLE_EQ(j["bodies"]["door_right"]["rotated"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(j["joints"]["door_right_hinge"].get<double>(), -0.3);
}

TEST(StrategyTest, PlacedBaseReachesTheTarget) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  ASSERT_TRUE(robot.ok());
  const sim::RigidPose start;
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(2.0, 1.0, 1.0), Eigen::Vector3d(-1.5, 0.2, 0.9),
                                  Eigen::Vector3d(1.1, 0.0, 0.5)}) {
    const sim::RigidPose b = PlaceBase(c, robot->reach, start);
    EXPECT_NEAR(b.t.z(), start.t.z(), 1e-12);
    const Eigen::Vector3d local = b.inverse() * c;
    EXPECT_GT(local.x(), 0) << "faces the target";
    EXPECT_NEAR(local.y(), 0, 1e-9);
    // A hand approaching the target along the base's x is reachable from there.
    sim::RigidPose X;
    X.t = c;
    X.R << 0, 0, 1, 0, 1, 0, -1, 0, 0;  // z = base x
    X.R = b.R * X.R;
    sim::Reach reach(robot->reach, b);
    EXPECT_TRUE(reach.Check(X).reachable) << reach.Check(X).reason;
    EXPECT_FALSE(sim::Reach(robot->reach, start).Check(X).reachable);
  }
}

TEST(StrategyTest, PilotScriptsParseAndRejectBadCommands) {
  auto ok = ParsePilotScript(R"({"schema": "afford.pilot-script/1", "commands": [
      {"command": "select", "point": [1.2, 0.7, 0.9]}, {"command": "oac", "name": "remove"},
      {"command": "shift", "delta": [0, 0.05, 0]}, {"command": "execute", "parameters": {"lift_height": 0.2}}]})",
                             "p.json");
  ASSERT_TRUE(ok.ok()) << ok.message();
  ASSERT_EQ(ok->size(), 4u);
  EXPECT_EQ((*ok)[2].type, PilotCommand::Type::kShift);
  EXPECT_DOUBLE_EQ((*ok)[3].parameters.at("lift_height"), 0.2);
  for (const auto& [text, expect] : std::vector<std::pair<std::string, std::string>>{
           {R"([{"command": "grab"}])", "commands[0].command: 'grab' is not a pilot command"},
           {R"([{"command": "select"}])", "select needs \"primitive\" or \"point\""},
           {R"([{"command": "shift", "delta": [0, 2, 0]}])", "at most 0.5 m"},
           {R"({"schema": "x", "commands": []})", "schema"},
           {"nope", "not valid JSON"}}) {
    auto bad = ParsePilotScript(text, "p.json");
    ASSERT_FALSE(bad.ok()) << text;
    EXPECT_NE(bad.message().find(expect), std::string::npos) << bad.message();
    EXPECT_EQ(bad.message().find('\n'), std::string::npos);
  }
}

// A pilot session applies one command at a time: a set pose replaces the
// proposal's, shifts and poses are undone in reverse order, and commands
// that do not apply now are refused without changing anything.
TEST(StrategyTest, PilotSessionAdjustsAndUndoes) {
  PilotOptions o;
  o.out = TempDir("pilot_session");
  auto s = PilotSession::Open(o);
  ASSERT_TRUE(s.ok()) << s.message();
  PilotSession& p = **s;
  ASSERT_GT(p.scene().scene_id, 0);
  auto cmd = [&](const std::string& text) {
    auto c = ParsePilotCommand(nlohmann::json::parse(text), "c");
    EXPECT_TRUE(c.ok()) << c.message();
    auto r = p.Apply(*c);
    EXPECT_TRUE(r.ok()) << r.message();
    return r.ok() ? *r : PilotResult{};
  };
  EXPECT_NE(cmd(R"({"command": "execute"})").refused.find("choose an OAC first"), std::string::npos);
  EXPECT_TRUE(cmd(R"({"command": "select", "point": [1.2, 0.7, 0.93]})").selection);
  ASSERT_TRUE(cmd(R"({"command": "oac", "name": "validate-lift"})").refused.empty());
  ASSERT_NE(p.proposal(), nullptr);
  const auto proposed = p.poses();
  ASSERT_EQ(proposed.size(), 1u);
  EXPECT_TRUE(cmd(R"({"command": "pose", "hand": 0, "position": [1.7, -0.1, 0.6], "rotation": [0, 0, 1, 0]})")
                  .refused.empty());
  EXPECT_NEAR((p.poses()[0].t - Eigen::Vector3d(1.7, -0.1, 0.6)).norm(), 0, 1e-12);
  EXPECT_NEAR(p.poses()[0].R(0, 0), -1, 1e-12);  // 180° about y
  const auto set = p.poses();
  EXPECT_TRUE(cmd(R"({"command": "shift", "delta": [0, 0, 0.05], "hand": 0})").refused.empty());
  EXPECT_NEAR(p.poses()[0].t.z(), 0.65, 1e-12);
  EXPECT_EQ(p.undo_depth(), 2u);
  EXPECT_TRUE(p.Undo().refused.empty());
  EXPECT_NEAR((p.poses()[0].t - set[0].t).norm(), 0, 1e-12);
  EXPECT_TRUE(p.Undo().refused.empty());
  EXPECT_NEAR((p.poses()[0].t - proposed[0].t).norm(), 0, 1e-12);
  EXPECT_NEAR((p.poses()[0].R - proposed[0].R).norm(), 0, 1e-12);
  EXPECT_EQ(p.Undo().refused, "nothing to undo");
  EXPECT_NE(cmd(R"({"command": "shift", "delta": [0, 0, 0.05], "hand": 1})").refused.find("no hand 1"),
            std::string::npos);
  EXPECT_TRUE(cmd(R"({"command": "perceive"})").perceived);
  EXPECT_EQ(p.selected(), 0);
  EXPECT_EQ(p.proposal(), nullptr);
  EXPECT_TRUE(p.report().steps.empty());
}

TEST(StrategyTest, PilotPoseCommandsParse) {
  auto ok = ParsePilotScript(
      R"([{"command": "pose", "hand": 1, "position": [1, 2, 3], "rotation": [0.7071068, 0, 0, 0.7071068]}])", "p.json");
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_EQ((*ok)[0].type, PilotCommand::Type::kPose);
  EXPECT_EQ((*ok)[0].hand, 1);
  EXPECT_DOUBLE_EQ((*ok)[0].point->z(), 3);
  EXPECT_NEAR((*ok)[0].rotation[3], 0.7071068, 1e-6);
  for (const auto& [text, expect] : std::vector<std::pair<std::string, std::string>>{
           {R"([{"command": "pose", "position": [1, 2], "rotation": [1, 0, 0, 0]}])", "commands[0].position"},
           {R"([{"command": "pose", "position": [1, 2, 3], "rotation": [2, 0, 0, 0]}])", "unit quaternion"},
           {R"([{"command": "pose", "position": [1, 2, 3]}])", "commands[0].rotation"},
           {R"([{"command": "pose", "hand": 2, "position": [1, 2, 3], "rotation": [1, 0, 0, 0]}])", "hand"}}) {
    auto bad = ParsePilotScript(text, "p.json");
    ASSERT_FALSE(bad.ok()) << text;
    EXPECT_NE(bad.message().find(expect), std::string::npos) << bad.message();
  }
}

TEST(StrategyTest, BadInputWritesNothing) {
  for (const auto& [scenario, world, robot, pilot, expect] :
       std::vector<std::tuple<std::string, std::string, std::string, std::string, std::string>>{
           {"fly", "", "", "", "unknown scenario 'fly'"},
           {"door", "nowhere", "", "", "nowhere"},
           {"door", "", "robbie", "", "robbie"},
           {"door", "", "", "pilot.json", "--pilot"},
           {"walkman", "", "", "/nonexistent/pilot.json", "pilot.json"}}) {
    RunOptions o;
    o.scenario = scenario;
    o.world = world;
    o.robot = robot;
    o.pilot = pilot;
    o.out = TempDir("bad");
    auto r = strategy::Run(o);
    ASSERT_FALSE(r.ok()) << scenario;
    EXPECT_NE(r.message().find(expect), std::string::npos) << r.message();
    EXPECT_FALSE(fs::exists(o.out)) << "wrote " << o.out;
  }
}

}  // namespace
}  // namespace afford::strategy
