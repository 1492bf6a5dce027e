#include "afford/hierarchy/hierarchy.h"

#include <gtest/gtest.h>

#include "afford/hierarchy/embodiment.h"
#include "afford/hierarchy/engine.h"

namespace afford::hierarchy {
namespace {

// Every row of thesis Table A.2 (P1 Vertical/Horizontal as Pair-Vertical/-Horizontal).
const char* kTableA2[] = {
    "Vertical", "Horizontal", "Round", "Movable", "Fixed",
    "G-Platform", "G-Prismatic", "Grasp",
    "Support", "Lean", "Hold", "Lift", "Push", "Pull", "Turn",
    "Pair-Vertical", "Pair-Horizontal", "Feasible", "Aligned", "Opposed",
    "Bi-G-Platform", "Bi-G-Prismatic", "Bi-Grasp",
    "Bi-G-Aligned", "Bi-G-Opposed", "Bi-G-Aligned-Platform", "Bi-G-Aligned-Prismatic",
    "Bi-G-Opposed-Platform", "Bi-G-Opposed-Prismatic",
    "Bi-Support", "Bi-Lean", "Bi-Hold", "Bi-Lift", "Bi-Push", "Bi-Pull", "Bi-Turn"};

TEST(Hierarchy, DefaultFileHoldsEveryRowOfTableA2) {
  auto h = Hierarchy::LoadDefault();
  ASSERT_TRUE(h.ok()) << h.message();
  EXPECT_EQ(h->nodes().size(), std::size(kTableA2));
  for (const char* n : kTableA2) EXPECT_GE(h->Find(n), 0) << n;
  auto lvl = [&](const char* n) { return h->nodes()[h->Find(n)].level; };
  EXPECT_EQ(lvl("Fixed"), Level::kPrimitive);
  EXPECT_EQ(lvl("G-Platform"), Level::kPose);
  EXPECT_EQ(lvl("Turn"), Level::kPose);
  EXPECT_EQ(lvl("Feasible"), Level::kPair);
  EXPECT_EQ(lvl("Bi-Turn"), Level::kPair);
  EXPECT_EQ(h->Affordances(Level::kPose).size(), 10u);
  EXPECT_EQ(h->Affordances(Level::kPair).size(), 16u);
  // Evaluation order: every node after the nodes it uses.
  EXPECT_LT(h->Find("G-Platform"), h->Find("Grasp"));
  EXPECT_LT(h->Find("Bi-G-Aligned"), h->Find("Bi-Push"));
  EXPECT_LT(h->Find("Hold"), h->Find("Bi-Hold"));
  EXPECT_EQ(h->nodes()[h->pair_anchor()].name, "Grasp");
}

std::string File(const std::string& nodes, const std::string& params = "\"movable_max_extent\": 1.0") {
  return "{\"schema\": \"afford.hierarchy/1\", \"parameters\": {" + params + "}, \"nodes\": [" + nodes + "]}";
}

TEST(Hierarchy, LoaderErrorsNameFileAndNode) {
  auto r = Hierarchy::Parse(File(R"j({"name": "A", "layer": "A0", "rule": "v_x^s > beta_B & Nope"})j"), "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "h.json: node 'A': unknown node or property 'Nope' at column 18");

  r = Hierarchy::Parse(File(R"j({"name": "A", "layer": "A1", "rule": "B | v_x^s > 0.1"},
                              {"name": "B", "layer": "A1", "rule": "A & v_y^s > 0.1"})j"), "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("cycle in the hierarchy: A -> B -> A"), std::string::npos) << r.message();

  r = Hierarchy::Parse(File(R"j({"name": "A", "layer": "A0", "rule": "v_x^s > hand_size"})j"), "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("unknown parameter 'hand_size'"), std::string::npos) << r.message();

  r = Hierarchy::Parse(File(R"j({"name": "A", "layer": "P0", "rule": "v_x^s > 0.1"})j"), "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("layer P0 holds primitive-level nodes, but the rule is pose-level"), std::string::npos)
      << r.message();

  r = Hierarchy::Parse(File(R"j({"name": "G", "layer": "A0", "rule": "v_x^s > 0.1"},
                              {"name": "Bi", "layer": "A3", "rule": "G & d > 0.2"})j"), "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("write 'G(x1)' or 'G(x2)'"), std::string::npos) << r.message();

  r = Hierarchy::Parse(File(R"j({"name": "A", "layer": "A0", "rule": "v_x^s > 0.1", "eta": 1.5})j"), "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("eta"), std::string::npos);

  r = Hierarchy::Parse(File(R"j({"name": "A", "layer": "Q9", "rule": "v_x^s > 0.1"})j"), "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("unknown layer 'Q9'"), std::string::npos);

  r = Hierarchy::Parse(File(R"j({"name": "A", "layer": "A0", "rule": "v_x^s > 0.1"},
                              {"name": "A", "layer": "A0", "rule": "v_x^s > 0.2"})j"), "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("defined twice"), std::string::npos);

  r = Hierarchy::Parse(File(R"j({"name": "A", "layer": "A0", "rule": "v_x^s > (0.1"})j"), "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("expected ')'"), std::string::npos) << r.message();

  r = Hierarchy::Parse("{\"schema\": \"afford.hierarchy/2\", \"nodes\": []}", "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("unsupported schema version"), std::string::npos);
  r = Hierarchy::Parse("{not json", "h.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("h.json: invalid JSON"), std::string::npos);
  r = Hierarchy::Parse(File("", "\"lambda_t\": -1"), "h.json");
  ASSERT_FALSE(r.ok());
}

TEST(Hierarchy, RuleSyntaxVariants) {
  auto r = Hierarchy::Parse(File(R"j({"name": "P", "layer": "P0", "rule": "width in [0.1, 2*movable_max_extent] and not (up ~ pi/2 +- 0.2)"},
                                   {"name": "Q", "layer": "P0", "rule": "!P || (height < 0.5 && depth > 0.01)"})j"), "h.json");
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->nodes().size(), 2u);
}

TEST(Embodiment, ShippedRobotsAndErrors) {
  for (const auto& name : BuiltinRobots()) {
    auto e = LoadEmbodiment(name);
    ASSERT_TRUE(e.ok()) << e.message();
  }
  auto w = LoadEmbodiment("walkman");
  EXPECT_DOUBLE_EQ(w->beta_L, 0.230);
  EXPECT_DOUBLE_EQ(w->beta_sh, 0.815);
  auto h = LoadEmbodiment("human");
  EXPECT_DOUBLE_EQ(h->beta_A, 0.1242);
  auto bad = LoadEmbodiment("r2d2");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), "unknown robot 'r2d2' (expected human, armar3, armar4, walkman or a path to a robot file)");
  auto parsed = ParseEmbodiment(R"j({"schema": "afford.robot/1", "name": "x", "hand_length": 0.2,
     "hand_breadth": 0.1, "hand_aperture": 0.1, "forehand_length": 0.1})j", "x.json");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.message(), "x.json: missing field 'shoulder_length' (a length in metres)");
  parsed = ParseEmbodiment(R"j({"name": "x", "hand_length": -0.2, "hand_breadth": 0.1, "hand_aperture": 0.1,
     "forehand_length": 0.1, "shoulder_length": 0.4})j", "x.json");
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(parsed.message().find("hand_length"), std::string::npos);
  // A field of the wrong JSON type is an error, not an exception.
  parsed = ParseEmbodiment(R"j({"name": 5, "hand_length": 0.2, "hand_breadth": 0.1, "hand_aperture": 0.1,
     "forehand_length": 0.1, "shoulder_length": 0.4})j", "x.json");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.message().rfind("x.json: ", 0), 0u) << parsed.message();
  auto hf = Hierarchy::Parse(R"j({"schema": "afford.hierarchy/1", "nodes": [{"name": "A", "layer": "A0",
     "rule": "v_x^s > 0.1", "description": 3}]})j", "h.json");
  ASSERT_FALSE(hf.ok());
  EXPECT_EQ(hf.message().rfind("h.json: ", 0), 0u) << hf.message();
  hf = Hierarchy::Parse(R"j({"schema": "afford.hierarchy/1", "parameters": {"x": 1e999}, "nodes": []})j", "h.json");
  ASSERT_FALSE(hf.ok());
}

// A user adds an affordance through the definition file alone and evaluates it.
TEST(Hierarchy, NewAffordanceFromFileAlone) {
  const std::string file = File(R"j(
    {"name": "Fixed", "layer": "P0", "rule": "width > movable_max_extent | height > movable_max_extent"},
    {"name": "G-Platform", "layer": "A0", "rule": "v_x^s > beta_B & v_y^s > beta_L"},
    {"name": "Step-On", "layer": "A2", "rule": "G-Platform & Fixed & pose_z < 0.5",
     "description": "a foothold: a platform low enough to step on"})j");
  auto h = Hierarchy::Parse(file, "user.json");
  ASSERT_TRUE(h.ok()) << h.message();
  auto robot = LoadEmbodiment("human");
  geometry::Plane low, high;
  low.normal = high.normal = geometry::Vec3::UnitZ();
  low.polygon = {{0, 0, 0.2}, {1.5, 0, 0.2}, {1.5, 0.4, 0.2}, {0, 0.4, 0.2}};
  high.polygon = {{0, 0, 1.2}, {1.5, 0, 1.2}, {1.5, 0.4, 1.2}, {0, 0.4, 1.2}};
  std::vector<geometry::Primitive> prims = {*geometry::MakePrimitive(1, low), *geometry::MakePrimitive(2, high)};
  auto scene = EvaluateScene(*h, *robot, prims, {});
  ASSERT_TRUE(scene.ok()) << scene.message();
  const int k = h->Find("Step-On");
  EXPECT_GT(scene->results[0].stats[k].max_e, 0.7f);
  EXPECT_GT(scene->results[0].stats[k].above_half, 0u);
  EXPECT_LT(scene->results[1].stats[k].max_e, 0.2f);
}

}  // namespace
}  // namespace afford::hierarchy
