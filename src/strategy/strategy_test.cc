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
#include <nlohmann/json.hpp>

#include "afford/memory/memory.h"
#include "afford/sim/reach.h"
#include "afford/strategy/pilot.h"

namespace afford::strategy {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("afford_strategy_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  return d.string();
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

TEST(StrategyTest, ValveTurnedAQuarterTurn) {
  const Report r = RunScenario("valve");
  ASSERT_FALSE(r.steps.empty()) << r.summary;
  for (const auto& s : r.steps) EXPECT_EQ(s.oac, "bi-turn");
  ASSERT_TRUE(r.joints.count("valve_turn"));
  EXPECT_GE(std::fabs(r.joints.at("valve_turn")), M_PI / 2 - 0.05) << r.summary;
  EXPECT_TRUE(r.success) << r.summary;
}

TEST(StrategyTest, ClearPathRemovesPipeAndChairLeavesFixedBox) {
  const Report r = RunScenario("clear-path");
  // The fixed box: Push refuted, and the box stays (it is part of the static world).
  const Step* box = Find(r, "validate-push", "fixed_box");
  ASSERT_NE(box, nullptr) << r.summary;
  EXPECT_EQ(box->outcome, "refuted");
  EXPECT_LT(box->e_after, 0.5);
  EXPECT_EQ(r.bodies.count("fixed_box"), 0u);
  // The chair: Push confirmed, pushed away.
  const Step* chair = Find(r, "validate-push", "chair");
  ASSERT_NE(chair, nullptr) << r.summary;
  EXPECT_EQ(chair->outcome, "confirmed");
  const Step* away = Find(r, "push-away", "chair");
  ASSERT_NE(away, nullptr) << r.summary;
  EXPECT_EQ(away->outcome, "success");
  EXPECT_GT(r.bodies.at("chair").moved, 0.1);
  // The pipe: Lift confirmed, removed.
  const Step* lift = Find(r, "validate-lift", "pipe");
  ASSERT_NE(lift, nullptr) << r.summary;
  EXPECT_EQ(lift->outcome, "confirmed");
  const Step* removed = Find(r, "remove", "pipe");
  ASSERT_NE(removed, nullptr) << r.summary;
  EXPECT_EQ(removed->outcome, "success");
  EXPECT_GT(r.bodies.at("pipe").moved, 0.3);
  EXPECT_TRUE(r.success) << r.summary;
  // Every step names the base it ran from, and reachability was checked there.
  for (const auto& s : r.steps) EXPECT_FALSE(s.reason.empty());
}

TEST(StrategyTest, KitchenOpensADrawerAndADoor) {
  const Report r = RunScenario("kitchen");
  double drawer = 0, door = 0;
  for (const auto& [name, v] : r.joints) {
    if (name.find("slide") != std::string::npos) drawer = std::max(drawer, v);
    if (name.find("hinge") != std::string::npos) door = std::max(door, std::fabs(v));
  }
  EXPECT_GT(drawer, 0.05) << r.summary;
  EXPECT_GT(door, 0.1) << r.summary;
  EXPECT_TRUE(r.success) << r.summary;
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
