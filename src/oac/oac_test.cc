// OAC files, the bundled library, proposals and PDDL export (no physics).
#include "afford/oac/oac.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "afford/core/data_dir.h"
#include "afford/core/file.h"
#include "afford/oac/pddl.h"
#include "afford/io/primitives_json.h"
#include "afford/oac/proposals.h"

namespace afford::oac {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const hierarchy::Hierarchy& H() {
  static const hierarchy::Hierarchy h = *hierarchy::Hierarchy::LoadDefault();
  return h;
}

json PushAway() { return json::parse(*ReadFile(DataDir() + "/oacs/push-away.json")); }

std::string Parse(const json& j) {
  auto o = ParseOac(j.dump(), "x.json", H());
  return o ? "" : o.message();
}

TEST(OacLibrary, BundledLibraryHasEveryOacOfTheIssue) {
  auto lib = Library::Load(H());
  ASSERT_TRUE(lib.ok()) << lib.message();
  for (const char* n : {"validate-push", "validate-lift", "validate-pull", "validate-turn", "validate-grasp",
                        "validate-support", "validate-lean", "prismatic-grasp", "platform-grasp", "push-away",
                        "remove", "pull-open", "turn", "bi-turn", "bi-lift"})
    EXPECT_NE(lib->Find(n), nullptr) << n;
  const Oac* bt = lib->Find("bi-turn");
  ASSERT_NE(bt, nullptr);
  EXPECT_TRUE(bt->bimanual);
  EXPECT_EQ(bt->kind, Kind::kExecution);
  EXPECT_EQ(lib->Find("validate-lean")->kind, Kind::kValidation);
  EXPECT_FALSE(lib->Find("remove")->bimanual);
  EXPECT_EQ(lib->Find("remove")->effects, (std::vector<std::string>{"lifted(p)", "moved(p)", "removed(p)"}));
}

TEST(OacLibrary, ParametersBindIntoThePhasesAndOverridesAreRangeChecked) {
  auto o = ParseOac(PushAway().dump(), "push-away.json", H());
  ASSERT_TRUE(o.ok()) << o.message();
  auto phases = o->Bind({});
  ASSERT_TRUE(phases.ok());
  ASSERT_EQ(phases->size(), 3u);
  EXPECT_EQ((*phases)[1].type, sim::PhaseType::kMove);
  EXPECT_DOUBLE_EQ((*phases)[1].distance, o->FindParameter("push_distance")->value);
  EXPECT_DOUBLE_EQ((*phases)[1].force, o->FindParameter("push_force")->value);
  EXPECT_FALSE((*phases)[0].fingers);
  auto longer = o->Bind({{"push_distance", 0.5}});
  ASSERT_TRUE(longer.ok());
  EXPECT_DOUBLE_EQ((*longer)[1].distance, 0.5);
  auto out = o->Bind({{"push_distance", 2.0}});
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.message().find("outside [0.05, 0.8] m"), std::string::npos) << out.message();
  EXPECT_FALSE(o->Bind({{"speed", 1.0}}).ok());
  EXPECT_EQ(o->success.ToString(), "displacement >= 0.5 * push_distance");
}

TEST(OacLibrary, BadFilesAreOneLineErrorsNamingTheField) {
  json j = PushAway();
  j["preconditions"][0]["affordance"] = "Psuh";
  EXPECT_EQ(Parse(j), "x.json: preconditions[0].affordance: 'Psuh' is not a node of the hierarchy");
  j = PushAway();
  j["program"][1]["phase"] = "grab";
  EXPECT_NE(Parse(j).find("x.json: program[1].phase: phase 'grab' is not in the vocabulary"), std::string::npos)
      << Parse(j);
  j = PushAway();
  j["parameters"][1]["value"] = 900;
  EXPECT_EQ(Parse(j), "x.json: parameters[1].value: the default lies outside [min, max]");
  j = PushAway();
  j["program"][1]["distance"] = "reach";
  EXPECT_EQ(Parse(j), "x.json: program[1].distance: 'reach' is not a declared parameter");
  j = PushAway();
  j["schema"] = "afford.oac/2";
  EXPECT_NE(Parse(j).find("schema"), std::string::npos);
  j = PushAway();
  j["effects"] = {"Moved"};
  EXPECT_NE(Parse(j).find("effects[0]"), std::string::npos);
  j = PushAway();
  j["success"]["quantity"] = "confirmed";
  EXPECT_NE(Parse(j).find("validation OACs only"), std::string::npos);
  j = PushAway();
  j["affordance"] = "Movable";
  EXPECT_NE(Parse(j).find("primitive-level"), std::string::npos);
  j = PushAway();
  j["program"][0]["hands"] = {1};
  EXPECT_NE(Parse(j).find("hand 1 in a unimanual OAC"), std::string::npos);
  j = PushAway();
  j["program"][0]["comply"] = true;  // the approach
  EXPECT_EQ(Parse(j), "x.json: program[0].comply: expected true or false, in a move phase");
  j = PushAway();
  j["program"][1]["comply"] = "yes";
  EXPECT_EQ(Parse(j), "x.json: program[1].comply: expected true or false, in a move phase");
  j["program"][1]["comply"] = true;
  EXPECT_EQ(Parse(j), "");
  EXPECT_EQ(ParseOac("{", "x.json", H()).message(), "x.json: not valid JSON");
  j = PushAway();
  j["colour"] = "red";
  EXPECT_EQ(Parse(j), "x.json: colour: unknown field");
}

TEST(OacLibrary, AUserAddsAnOacWithAFileAloneAndNamesMustBeUnique) {
  const fs::path dir = fs::temp_directory_path() / ("afford_oac_lib_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  json j = PushAway();
  j["name"] = "shove";
  std::ofstream(dir / "shove.json") << j.dump();
  auto lib = Library::Load(H(), {dir.string()});
  ASSERT_TRUE(lib.ok()) << lib.message();
  ASSERT_NE(lib->Find("shove"), nullptr);
  EXPECT_EQ(lib->Find("shove")->source, (dir / "shove.json").string());
  j["name"] = "push-away";
  std::ofstream(dir / "shove.json") << j.dump();
  auto dup = Library::Load(H(), {dir.string()});
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.message().find("'push-away' is already defined"), std::string::npos);
  EXPECT_FALSE(Library::Load(H(), {(dir / "missing").string()}).ok());
  EXPECT_NE(lib->Get("nope").message().find("unknown OAC 'nope' (have: bi-lift"), std::string::npos);
  fs::remove_all(dir);
}

// A scene: a small free plate (movable: Push, Lift), a large wall (fixed:
// Lean) and a ball.
constexpr const char* kScene = R"({"schema": "afford.primitives/1", "up": [0, 0, 1], "primitives": [
  {"id": 1, "type": "plane", "normal": [-1, 0, 0], "thickness": 0.01,
   "polygon": [[0.5, -0.1, 0.8], [0.5, 0.1, 0.8], [0.5, 0.1, 1.0], [0.5, -0.1, 1.0]]},
  {"id": 2, "type": "sphere", "center": [0.7, 0.35, 0.9], "radius": 0.1},
  {"id": 3, "type": "plane", "normal": [-1, 0, 0], "thickness": 0.05,
   "polygon": [[1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 2.0], [1.0, -1.0, 2.0]]}]})";

fusion::FusedScene Fused() {
  auto scene = io::ParsePrimitives(kScene, "scene.json");
  EXPECT_TRUE(scene.ok()) << scene.message();
  fusion::FusedScene::Options fo;
  fo.evaluation.best = 20;
  auto f = fusion::FusedScene::Create(*hierarchy::Hierarchy::LoadDefault(), *hierarchy::LoadEmbodiment("armar3"),
                                      scene->primitives, fo);
  EXPECT_TRUE(f.ok()) << f.message();
  f->Refresh();
  return std::move(*f);
}

TEST(OacProposals, RankedByFusedEWithEveryFilterCounted) {
  const fusion::FusedScene f = Fused();
  auto lib = Library::Load(H());
  ASSERT_TRUE(lib.ok());
  ProposalOptions po;
  po.oacs = {"push-away", "validate-lean", "turn"};
  auto groups = Propose(f, {}, *lib, nullptr, po);
  ASSERT_TRUE(groups.ok()) << groups.message();
  ASSERT_EQ(groups->size(), 9u);  // 3 OACs × 3 primitives
  auto find = [&](const std::string& oac, int prim) -> const ProposalGroup& {
    for (const auto& g : *groups)
      if (g.oac == oac && g.primitive_id == prim) return g;
    throw std::runtime_error("no group");
  };
  const ProposalGroup& push_plate = find("push-away", 1);
  ASSERT_EQ(push_plate.proposals.size(), 5u);
  for (std::size_t k = 0; k + 1 < push_plate.proposals.size(); ++k)
    EXPECT_GE(push_plate.proposals[k].e, push_plate.proposals[k + 1].e);
  const Proposal& best = push_plate.proposals[0];
  EXPECT_GT(best.e, 0.5f);
  EXPECT_NEAR(best.e, best.b + 0.5f * best.u, 1e-6);
  const belief::Field* push = f.Field(f.hierarchy().Find("Push"), 0);
  EXPECT_FLOAT_EQ(push->b[best.poses[0]], best.b);
  // The wall is fixed: no Push anywhere; every candidate fails the precondition.
  const ProposalGroup& push_wall = find("push-away", 3);
  EXPECT_TRUE(push_wall.proposals.empty());
  ASSERT_EQ(push_wall.filtered.size(), 1u);
  EXPECT_EQ(push_wall.filtered[0].filter, "precondition");
  EXPECT_EQ(push_wall.filtered[0].removed, push_wall.candidates);
  EXPECT_NE(push_wall.filtered[0].example.find("E(Push) >= 0.5 fails"), std::string::npos);
  EXPECT_FALSE(find("validate-lean", 3).proposals.empty());
  // A sphere has no axis to turn about.
  const ProposalGroup& turn_ball = find("turn", 2);
  ASSERT_EQ(turn_ball.filtered.size(), 1u);
  EXPECT_EQ(turn_ball.filtered[0].filter, "type");
  // Reach: from a base 5 m away nothing is reachable.
  auto robot = *hierarchy::LoadEmbodiment("armar3");
  sim::RigidPose far;
  far.t = {-5, 0, 0};
  sim::Reach reach(robot.reach, far);
  auto unreachable = Propose(f, {}, *lib, &reach, po);
  ASSERT_TRUE(unreachable.ok());
  for (const auto& g : *unreachable) EXPECT_TRUE(g.proposals.empty()) << g.oac;
  const auto j = json::parse(ProposalsJson(7, *groups));
  EXPECT_EQ(j["schema"], "afford.proposals/1");
  EXPECT_EQ(j["groups"].size(), 9u);
}

TEST(OacProposals, FreeSpaceRefutationsRemoveGraspPoses) {
  const fusion::FusedScene f = Fused();
  auto lib = Library::Load(H());
  ProposalOptions po;
  po.oacs = {"remove"};
  po.primitive_id = 1;
  auto before = Propose(f, {}, *lib, nullptr, po);
  ASSERT_TRUE(before.ok());
  ASSERT_FALSE(before->front().proposals.empty());
  // A free-space observation blocking every pose of the plate.
  fusion::Observation o;
  o.affordance = "G-Prismatic";
  o.primitive_id = 1;
  o.kind = fusion::ObservationKind::kExtensive;
  o.source = fusion::Source::kFreeSpace;
  o.field_b.assign(f.sampling(0).size(), 0);
  o.field_d.assign(f.sampling(0).size(), 1);
  const std::vector<fusion::Observation> log{o};
  auto after = Propose(f, log, *lib, nullptr, po);
  ASSERT_TRUE(after.ok());
  EXPECT_TRUE(after->front().proposals.empty());
  ASSERT_FALSE(after->front().filtered.empty());
  EXPECT_EQ(after->front().filtered.back().filter, "free-space");
}

TEST(OacProposals, ObservedPointsInTheApproachPathRemovePoses) {
  const fusion::FusedScene f = Fused();
  auto lib = Library::Load(H());
  ProposalOptions po;
  po.oacs = {"push-away"};
  po.primitive_id = 1;
  po.top_k = 1000;
  auto front = [](const ProposalGroup& g) {
    std::size_t n = 0;
    for (const auto& p : g.proposals) n += p.X[0].R.col(2).x() > 0.9;  // pushing along +x, from the robot's side
    return n;
  };
  auto before = Propose(f, {}, *lib, nullptr, po);
  ASSERT_TRUE(before.ok());
  ASSERT_GT(front(before->front()), 0u);
  // A screen of points 5 cm in front of the plate: every frontal approach passes through it.
  std::vector<Eigen::Vector3f> pts;
  for (float y = -0.3f; y <= 0.3f; y += 0.01f)
    for (float z = 0.6f; z <= 1.2f; z += 0.01f) pts.emplace_back(0.45f, y, z);
  const fusion::PointSet screen(pts);
  po.points = &screen;
  auto after = Propose(f, {}, *lib, nullptr, po);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(front(after->front()), 0u);
  bool counted = false;
  for (const auto& fc : after->front().filtered) counted = counted || (fc.filter == "approach" && fc.removed > 0);
  EXPECT_TRUE(counted);
  // Points on the plate itself are the target, not obstacles.
  std::vector<Eigen::Vector3f> own;
  for (float y = -0.1f; y <= 0.1f; y += 0.01f)
    for (float z = 0.8f; z <= 1.0f; z += 0.01f) own.emplace_back(0.5f, y, z);
  const fusion::PointSet plate(own);
  po.points = &plate;
  auto self = Propose(f, {}, *lib, nullptr, po);
  ASSERT_TRUE(self.ok());
  EXPECT_EQ(front(self->front()), front(before->front()));
}

// A vertical bar 4.5 cm before a door panel (a handle) and the same bar free
// standing: the handle's grasp poses that face the panel within 45° come
// square to it (z into the panel, on the bar's surface), the others and the
// free bar's stay as sampled.
TEST(OacProposals, GraspsOfABarOnASurfaceComeSquareToIt) {
  // The panel faces n = (−cos 20°, −sin 20°, 0), off the world axes (so that
  // no sampled approach direction is square to it by chance).
  constexpr const char* kHandle = R"({"schema": "afford.primitives/1", "up": [0, 0, 1], "primitives": [
    {"id": 1, "type": "plane", "normal": [-0.9397, -0.3420, 0], "thickness": 0.018,
     "polygon": [[1.1026, -0.2819, 0.6], [0.8974, 0.2819, 0.6], [0.8974, 0.2819, 1.4], [1.1026, -0.2819, 1.4]]},
    {"id": 2, "type": "cylinder", "point": [0.92351, 0.07858, 1.0], "axis": [0, 0, 1], "radius": 0.012, "length": 0.3},
    {"id": 3, "type": "cylinder", "point": [0.27371, 1.86401, 1.0], "axis": [0, 0, 1], "radius": 0.012,
     "length": 0.3}]})";
  const Eigen::Vector3d into(0.9397, 0.3420, 0);  // −n
  auto scene = io::ParsePrimitives(kHandle, "handle.json");
  ASSERT_TRUE(scene.ok()) << scene.message();
  auto f = fusion::FusedScene::Create(H(), *hierarchy::LoadEmbodiment("armar3"), scene->primitives, {});
  ASSERT_TRUE(f.ok()) << f.message();
  f->Refresh();
  auto lib = Library::Load(H());
  ProposalOptions po;
  po.oacs = {"prismatic-grasp"};
  po.top_k = 1 << 20;
  auto groups = Propose(*f, {}, *lib, nullptr, po);
  ASSERT_TRUE(groups.ok()) << groups.message();
  std::size_t square = 0, other = 0;
  for (const auto& g : *groups) {
    if (g.primitive_id == 1) continue;
    const std::size_t pi = static_cast<std::size_t>(f->PrimitiveIndex(g.primitive_id));
    const geometry::Cylinder& c = *f->primitive(pi).cylinder();
    ASSERT_FALSE(g.proposals.empty()) << g.primitive_id;
    for (const auto& p : g.proposals) {
      const sim::RigidPose& X = p.X[0];
      const Eigen::Isometry3d S = f->sampling(pi).Pose(p.poses[0]);
      const Eigen::Vector3d r = X.t - c.point;  // the pose stays on the bar's surface
      EXPECT_NEAR((r - r.dot(c.axis) * c.axis).norm(), c.radius, 1e-4);
      const double facing = X.R.col(2).dot(into.normalized());
      if (g.primitive_id == 3 || facing < std::cos(M_PI / 4)) {  // as sampled
        EXPECT_LT((X.t - S.translation()).norm(), 1e-5);
        EXPECT_LT((X.R - S.linear()).norm(), 1e-4);
        ++other;
      } else {  // square to the panel, the roll about z kept: x still along the bar
        EXPECT_GT(facing, std::cos(M_PI / 180)) << "pose " << p.poses[0];
        EXPECT_NEAR(std::fabs(X.R.col(0).dot(c.axis)), std::fabs(S.linear().col(0).dot(c.axis)), 1e-4);
        ++square;
      }
    }
  }
  EXPECT_GT(square, 0u);
  EXPECT_GT(other, 0u);
}

TEST(OacPddl, DomainAndProblemFollowTheLibraryAndTheBelief) {
  const fusion::FusedScene f = Fused();
  auto lib = Library::Load(H());
  auto p = ExportPddl(f, *lib, 4, "removed(p1) and not moved(p3)");
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_NE(p->domain.find("(:action push-away\n    :parameters (?p - primitive)\n    :precondition (and (affords-push ?p))\n"
                           "    :effect (and (moved ?p) (removed ?p)))"),
            std::string::npos)
      << p->domain;
  EXPECT_NE(p->problem.find("(:objects p1 p2 p3 - primitive)"), std::string::npos) << p->problem;
  EXPECT_NE(p->problem.find("(affords-push p1)"), std::string::npos);
  EXPECT_EQ(p->problem.find("(affords-push p3)"), std::string::npos);  // the wall is fixed
  EXPECT_NE(p->problem.find("(affords-lean p3)"), std::string::npos);
  EXPECT_NE(p->problem.find("(:goal (and (removed p1) (not (moved p3))))"), std::string::npos);
  // Balanced parentheses in both files.
  for (const std::string* s : {&p->domain, &p->problem}) {
    int depth = 0;
    for (char c : *s) {
      depth += c == '(' ? 1 : c == ')' ? -1 : 0;
      ASSERT_GE(depth, 0);
    }
    EXPECT_EQ(depth, 0);
  }
  EXPECT_NE(ExportPddl(f, *lib, 4, "removed(p9)").message().find("primitive 9 is not in the scene"), std::string::npos);
  EXPECT_NE(ExportPddl(f, *lib, 4, "flying(p1)").message().find("no OAC has the effect 'flying'"), std::string::npos);
  EXPECT_NE(ExportPddl(f, *lib, 4, "removed p1").message().find("expected NAME(pID)"), std::string::npos);
  EXPECT_EQ(PredicateName("Bi-G-Prismatic"), "bi-g-prismatic");
}

}  // namespace
}  // namespace afford::oac
