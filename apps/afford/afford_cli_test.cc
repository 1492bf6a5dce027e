// End-to-end tests of the affordance layer: the golden assertions on the
// bundled demo scene (issue: foundation, item 7) and the command line's
// behaviour on good and bad input.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "afford/geometry/properties.h"
#include "cli_test_util.h"
#include "core/test_datasets.h"
#include "afford/hierarchy/engine.h"
#include "afford/io/primitives_json.h"

namespace afford {
namespace {

const std::string kDemo = std::string(AFFORD_DATA_DIR) + "/scenes/demo_scene.json";

using testing_cli::Afford;
using testing_cli::CmdResult;
using testing_cli::Tmp;

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = Tmp(name);
  std::ofstream(path) << text;
  return path;
}

// ----------------------------------------------------------- golden demo
class Demo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new io::PrimitiveScene(*io::ReadPrimitivesFile(kDemo));
    h_ = new hierarchy::Hierarchy(*hierarchy::Hierarchy::LoadDefault());
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete h_;
  }
  hierarchy::SceneEvaluation Evaluate(const std::string& robot) {
    hierarchy::EvaluationOptions o;
    return *hierarchy::EvaluateScene(*h_, *hierarchy::LoadEmbodiment(robot), scene_->primitives, o);
  }
  std::size_t Index(const std::string& name) const {
    for (std::size_t i = 0; i < scene_->names.size(); ++i)
      if (scene_->names[i] == name) return i;
    ADD_FAILURE() << "no primitive " << name;
    return 0;
  }
  const hierarchy::NodeStats& Stat(const hierarchy::SceneEvaluation& e, const std::string& prim,
                                   const std::string& aff) const {
    return e.results[Index(prim)].stats[h_->Find(aff)];
  }
  static io::PrimitiveScene* scene_;
  static hierarchy::Hierarchy* h_;
};
io::PrimitiveScene* Demo::scene_ = nullptr;
hierarchy::Hierarchy* Demo::h_ = nullptr;

// "Present" = a clear majority belief somewhere (max E > 0.7 with poses above ½);
// "absent" = nowhere above ½ and max E < 0.2.
#define EXPECT_PRESENT(e, prim, aff)                                   \
  do {                                                                  \
    const auto& st = Stat(e, prim, aff);                                \
    EXPECT_GT(st.max_e, 0.7f) << prim << " / " << aff;                  \
    EXPECT_GT(st.above_half, 0u) << prim << " / " << aff;               \
  } while (0)
#define EXPECT_ABSENT(e, prim, aff)                                    \
  do {                                                                  \
    const auto& st = Stat(e, prim, aff);                                \
    EXPECT_LT(st.max_e, 0.2f) << prim << " / " << aff;                  \
    EXPECT_EQ(st.above_half, 0u) << prim << " / " << aff;               \
  } while (0)

TEST_F(Demo, SupportOnFloorStepsAndTableButNotOnTheWall) {
  const auto e = Evaluate("armar3");
  for (const char* p : {"floor", "step1 tread", "step2 tread", "step3 tread", "table top"})
    EXPECT_PRESENT(e, p, "Support");
  EXPECT_ABSENT(e, "wall", "Support");
}

TEST_F(Demo, LeanOnTheWallButNotOnTheFloorOrMovableObjects) {
  const auto e = Evaluate("armar3");
  EXPECT_PRESENT(e, "wall", "Lean");
  for (const char* p : {"floor", "chair back", "box front", "box left", "valve wheel"})
    EXPECT_ABSENT(e, p, "Lean");
}

TEST_F(Demo, HoldAndPrismaticGraspOnTheHandrail) {
  const auto e = Evaluate("armar3");
  EXPECT_PRESENT(e, "handrail", "Hold");
  EXPECT_PRESENT(e, "handrail", "G-Prismatic");
  // Bi-Hold (distinct composition, the default) ANDs each of G-Prismatic(x1),
  // G-Prismatic(x2), Feasible's two leaves and Fixed once: b ≤ 0.9⁷ ≈ 0.48
  // for a rail, E(a+) ≤ 0.74 (`afford eval ceilings`).
  EXPECT_PRESENT(e, "handrail", "Bi-Hold");
  EXPECT_LE(Stat(e, "handrail", "Bi-Hold").max_e, 0.5f * (1 + std::pow(0.9f, 7)) + 1e-5f);
  EXPECT_LT(Stat(e, "pipe", "Bi-Hold").max_e, 0.2f);
  // Table A.2 as written (--composition literal) counts G-Prismatic and Fixed
  // twice: b ≤ 0.53·0.73·0.73 ≈ 0.28, E(a+) ≤ 0.64 even where everything fits.
  hierarchy::EvaluationOptions o;
  o.composition = hierarchy::Composition::kLiteral;
  const auto lit = *hierarchy::EvaluateScene(*h_, *hierarchy::LoadEmbodiment("armar3"), scene_->primitives, o);
  const auto& bh = Stat(lit, "handrail", "Bi-Hold");
  EXPECT_GT(bh.max_e, 0.6f);
  EXPECT_LE(bh.max_e, 0.5f * (1 + std::pow(0.9f, 12)) + 1e-5f);
  EXPECT_GT(bh.above_half, 0u);
  // Distinct: Bi-Hold = Bi-G-Prismatic ∧ Fixed, never above Bi-G-Prismatic.
  EXPECT_LE(Stat(e, "handrail", "Bi-Hold").above_half, Stat(e, "handrail", "Bi-G-Prismatic").above_half);
  EXPECT_GT(Stat(e, "handrail", "Bi-Hold").mean_e(), bh.mean_e() + 0.05);
}

TEST_F(Demo, LiftAndPullOnThePipeButNoHold) {
  const auto e = Evaluate("armar3");
  EXPECT_PRESENT(e, "pipe", "Lift");
  EXPECT_PRESENT(e, "pipe", "Pull");
  EXPECT_ABSENT(e, "pipe", "Hold");
}

TEST_F(Demo, PushOnTheBoxAndTheChair) {
  const auto e = Evaluate("armar3");
  for (const char* p : {"box top", "box front", "box left", "chair seat", "chair back"})
    EXPECT_PRESENT(e, p, "Push");
  EXPECT_ABSENT(e, "wall", "Push");
  EXPECT_ABSENT(e, "floor", "Push");
}

TEST_F(Demo, TurnAndBiTurnOnTheValveWithAnOpposedFeasiblePair) {
  const auto robot = *hierarchy::LoadEmbodiment("armar3");
  const auto e = Evaluate("armar3");
  EXPECT_PRESENT(e, "valve wheel", "Turn");
  const auto& bt = Stat(e, "valve wheel", "Bi-Turn");
  EXPECT_GT(bt.max_e, 0.6f);
  EXPECT_GT(bt.above_half, 0u);
  EXPECT_ABSENT(e, "table top", "Turn");
  EXPECT_LT(Stat(e, "table top", "Bi-Turn").max_e, 0.2f);
  // The best hand pair: opposed (α ≈ π within 20°), at a feasible distance,
  // both hands on the rim of the 26 cm wheel.
  const std::size_t v = Index("valve wheel");
  const auto& best = e.results[v].best_pairs[h_->Find("Bi-Turn")];
  ASSERT_FALSE(best.empty());
  const auto x1 = e.samplings[v].Pose(best[0].i), x2 = e.samplings[v].Pose(best[0].j);
  EXPECT_GT(geometry::PairAngle(x1, x2), std::numbers::pi - 0.35);
  const double d = geometry::PairDistance(x1, x2);
  EXPECT_GT(d, robot.beta_L);
  EXPECT_LT(d, robot.beta_sh);
  const Eigen::Vector3d centre(2.9, 1.0, 1.2);
  EXPECT_NEAR((x1.translation() - centre).norm(), 0.13, 0.01);
  EXPECT_NEAR((x2.translation() - centre).norm(), 0.13, 0.01);
}

TEST_F(Demo, BodyScalingOfTheThickBar) {
  // 11 cm across: fits a human hand (aperture 12.4 cm), not WALK-MAN's (10 cm).
  const auto human = Evaluate("human");
  const auto walkman = Evaluate("walkman");
  EXPECT_PRESENT(human, "thick bar", "Hold");
  EXPECT_ABSENT(walkman, "thick bar", "Hold");
  // The thin handrail fits both.
  EXPECT_PRESENT(walkman, "handrail", "Hold");
}

// --------------------------------------------------------- command line
TEST(Cli, EvaluateWritesTheSummaryContract) {
  const std::string out = Tmp("afford_eval_out");
  std::filesystem::remove_all(out);
  const CmdResult r = Afford("evaluate --primitives " + kDemo + " --robot human --out " + out + " --fields");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("Support"), std::string::npos);
  EXPECT_NE(r.out.find("Bi-Turn"), std::string::npos);
  std::ifstream in(out + "/affordances.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["schema"], "afford.affordances/1");
  EXPECT_EQ(j["robot"], "human");
  ASSERT_EQ(j["primitives"].size(), 20u);
  const char* names[] = {"G-Platform", "G-Prismatic", "Grasp", "Support", "Lean", "Hold", "Lift", "Push", "Pull",
                         "Turn", "Bi-G-Platform", "Bi-G-Prismatic", "Bi-Grasp", "Bi-G-Aligned", "Bi-G-Opposed",
                         "Bi-G-Aligned-Platform", "Bi-G-Aligned-Prismatic", "Bi-G-Opposed-Platform",
                         "Bi-G-Opposed-Prismatic", "Bi-Support", "Bi-Lean", "Bi-Hold", "Bi-Lift", "Bi-Push",
                         "Bi-Pull", "Bi-Turn"};
  for (const auto& p : j["primitives"]) {
    EXPECT_GT(p["samples"].get<int>(), 0);
    for (const char* n : names) {
      ASSERT_TRUE(p["affordances"].contains(n)) << n;
      const auto& a = p["affordances"][n];
      const bool pair = std::string(n).rfind("Bi-", 0) == 0;
      EXPECT_TRUE(a.contains(pair ? "pairs" : "samples")) << n;
      for (const char* f : {"max_e", "mean_e", "above_half", "best"}) EXPECT_TRUE(a.contains(f)) << n << " " << f;
      const auto& best = a["best"];
      for (std::size_t q = 1; q < best.size(); ++q) {  // sorted by E(a+), best first
        auto E = [](const nlohmann::json& x) { return x["b"].get<double>() + 0.5 * (1 - x["b"].get<double>() - x["d"].get<double>()); };
        EXPECT_GE(E(best[q - 1]) + 1e-4, E(best[q]));
      }
      if (!pair && !best.empty()) {
        EXPECT_EQ(best[0]["position"].size(), 3u);
        EXPECT_EQ(best[0]["rotation"].size(), 4u);
      }
      if (pair && !best.empty()) {
        EXPECT_EQ(best[0]["poses"].size(), 2u);
      }
    }
  }
  EXPECT_TRUE(std::filesystem::exists(out + "/fields/Support.ply"));
  // The written primitives round-trip through the reader.
  auto scene = io::ReadPrimitivesFile(kDemo);
  ASSERT_TRUE(scene.ok());
  auto again = io::ParsePrimitives(io::WritePrimitives(*scene), "rt.json");
  ASSERT_TRUE(again.ok()) << again.message();
  EXPECT_EQ(again->primitives.size(), scene->primitives.size());
}

void ExpectOneLineError(const CmdResult& r, const std::string& needle) {
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
}

TEST(Cli, BadInputGivesOneLineErrors) {
  const std::string prefix = R"({"schema": "afford.primitives/1", "primitives": [)";
  ExpectOneLineError(Afford("evaluate --primitives " + WriteTemp("bad1.json", "{\"schema\": \"afford.primitives/1\",\n \"primitives\": [}")), "bad1.json:2");
  ExpectOneLineError(Afford("evaluate --primitives " + WriteTemp("empty.json", "")), "empty file");
  ExpectOneLineError(Afford("evaluate --primitives /nonexistent/x.json"), "cannot open");
  ExpectOneLineError(Afford("evaluate --primitives " + kDemo + " --robot r2d2"), "unknown robot 'r2d2'");
  ExpectOneLineError(Afford("evaluate --primitives " + WriteTemp("zero_area.json", prefix +
      R"({"id": 1, "type": "plane", "normal": [0,0,1], "polygon": [[0,0,0],[1,0,0],[2,0,0]]}]})")),
      "primitives[0].polygon: zero area");
  ExpectOneLineError(Afford("evaluate --primitives " + WriteTemp("zero_radius.json", prefix +
      R"({"id": 1, "type": "cylinder", "point": [0,0,0], "axis": [0,0,1], "radius": 0, "length": 1}]})")),
      "primitives[0].radius: expected a positive finite number, got 0");
  ExpectOneLineError(Afford("evaluate --primitives " + WriteTemp("nan.json", prefix +
      R"({"id": 1, "type": "sphere", "center": [0, NaN, 0], "radius": 0.1}]})")), "invalid JSON");
  ExpectOneLineError(Afford("evaluate --primitives " + WriteTemp("type.json", prefix +
      R"({"id": 1, "type": "cone", "center": [0, 0, 0], "radius": 0.1}]})")), "unknown primitive type 'cone'");
  ExpectOneLineError(Afford("evaluate --primitives " + WriteTemp("schema.json",
      R"({"schema": "afford.primitives/9", "primitives": []})")), "unsupported schema version");
  ExpectOneLineError(Afford("evaluate --primitives " + WriteTemp("noid.json", prefix +
      R"({"type": "sphere", "center": [0, 0, 0], "radius": 0.1}]})")), "primitives[0].id");
  ExpectOneLineError(Afford("evaluate --primitives " + kDemo + " --step -1"), "sampling step");
  ExpectOneLineError(Afford("evaluate --primitives " + kDemo + " --only Fly"), "unknown affordance 'Fly'");
  ExpectOneLineError(Afford("evaluate --primitives " + kDemo + " --composition both"),
                     "--composition: unknown composition 'both'");
  ExpectOneLineError(Afford("eval table42 --rotations 0"), "rotations");
  ExpectOneLineError(Afford("evaluate"), "missing --primitives");
  ExpectOneLineError(Afford("frobnicate"), "unknown command");
}

// The observation memory through the command line: store a scene, add a
// validation, reject bad input without changing the database, export/import,
// rebuild, and choose the next pose to validate.
TEST(Cli, MemoryAndValidateNextFlow) {
  const std::string dir = Tmp("afford_memory_cli/");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = dir + "m.db", db2 = dir + "m2.db";
  const std::string prims = WriteTemp("afford_rail.json",
      R"({"schema": "afford.primitives/1", "primitives": [{"id": 1, "type": "cylinder", "point": [0,0,1], "axis": [1,0,0], "radius": 0.02, "length": 2.0}]})");
  CmdResult r = Afford("memory add-scene --db " + db + " --primitives " + prims + " --name rail");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("scene 1"), std::string::npos) << r.out;
  const std::string at = " --db " + db + " --scene 1 --affordance G-Prismatic --primitive 1 --position 0.3,0,1.02 --rotation 0,1,0,0";
  r = Afford("memory observe" + at + " --outcome success --eta 0.7");
  ASSERT_EQ(r.code, 0) << r.err;
  r = Afford("memory export --db " + db + " --out " + dir + "before.json");
  ASSERT_EQ(r.code, 0) << r.err;
  // Bad input: one-line errors, and the database is left unchanged.
  ExpectOneLineError(Afford("memory observe" + at + " --eta 1.5"), "eta");
  ExpectOneLineError(Afford("memory observe --db " + db + " --scene 1 --affordance Fly --primitive 1 --position 0.3,0,1.02"), "Fly");
  ExpectOneLineError(Afford("memory observe --db " + db + " --scene 1 --affordance Hold --primitive 7 --position 0.3,0,1.02"), "7");
  ExpectOneLineError(Afford("memory observe" + at + " --rotation 0,1,0,0.5"), "quaternion");
  ExpectOneLineError(Afford("memory list --db " + prims), prims);
  r = Afford("memory export --db " + db + " --out " + dir + "after.json");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream b(dir + "before.json"), a(dir + "after.json");
  const std::string before((std::istreambuf_iterator<char>(b)), {}), after((std::istreambuf_iterator<char>(a)), {});
  EXPECT_EQ(before, after);
  EXPECT_NE(before.find("afford.memory/1"), std::string::npos);
  // Import into a fresh database and rebuild from its log.
  r = Afford("memory import " + dir + "before.json --db " + db2);
  ASSERT_EQ(r.code, 0) << r.err;
  r = Afford("memory list --db " + db2);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("rail"), std::string::npos) << r.out;
  r = Afford("memory rebuild --db " + db2 + " --scene 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("Hold"), std::string::npos) << r.out;
  for (const char* strategy : {"paper", "boundary"}) {
    r = Afford(std::string("validate-next --db ") + db + " --scene 1 --affordance Hold --seed 3 --strategy " + strategy);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("chosen: primitive 1"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("why"), std::string::npos) << r.out;
  }
  ExpectOneLineError(Afford("validate-next --db " + db + " --scene 1 --affordance Hold --strategy best"), "unknown strategy");
}

TEST(Cli, SimValidateRecordsOutcomesAndRejectsBadInput) {
  const std::string dir = ::testing::TempDir() + "afford_cli_sim/";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = dir + "m.db", world = "apps/afford/testdata/sim_table.xml";
  CmdResult r = Afford("memory add-scene --db " + db + " --primitives apps/afford/testdata/sim_table.json --name table");
  ASSERT_EQ(r.code, 0) << r.err;
  // validate-next chooses with boundary unless told otherwise.
  r = Afford("validate-next --db " + db + " --scene 1 --affordance Push --primitive 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("strategy boundary"), std::string::npos) << r.out;
  const auto at = r.out.find("pose ", r.out.find("chosen: primitive 1"));
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string pose = std::to_string(std::stol(r.out.substr(at + 5)));
  const std::string base = "sim validate --world " + world + " --db " + db + " --scene 1";
  r = Afford(base + " --affordance Push --primitive 1 --pose " + pose);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("push at primitive 1 pose " + pose), std::string::npos) << r.out;
  EXPECT_TRUE(r.out.find("confirmed") != std::string::npos || r.out.find("refuted") != std::string::npos ||
              r.out.find("inconclusive") != std::string::npos) << r.out;
  r = Afford(base + " --affordance Push --rounds 2 --strategy paper");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 validations (paper)"), std::string::npos) << r.out;
  // Bad input: one line, non-zero, and nothing written.
  r = Afford("memory export --db " + db + " --out " + dir + "before.json");
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectOneLineError(Afford(base + " --affordance Push --primitive 3 --pose 0"), "unreachable");
  ExpectOneLineError(Afford(base + " --affordance Turn --primitive 2 --pose 0"), "sphere");
  ExpectOneLineError(Afford(base + " --affordance Push --primitive 1 --pose 99999999"), "is not a pose");
  ExpectOneLineError(Afford(base + " --affordance Push --primitive 9 --pose 0"), "primitive 9");
  ExpectOneLineError(Afford(base + " --affordance Fly --primitive 1 --pose 0"), "Fly");
  ExpectOneLineError(Afford("sim validate --world nowhere --db " + db + " --scene 1 --affordance Push --primitive 1 --pose 0"),
                     "unknown world 'nowhere'");
  r = Afford("memory export --db " + db + " --out " + dir + "after.json");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream b(dir + "before.json"), a(dir + "after.json");
  const std::string before((std::istreambuf_iterator<char>(b)), {}), after((std::istreambuf_iterator<char>(a)), {});
  EXPECT_EQ(before, after);
  EXPECT_NE(before.find("validate-push"), std::string::npos);
  r = Afford("memory rebuild --db " + db + " --scene 1 --columns Push");
  ASSERT_EQ(r.code, 0) << r.err;
}

TEST(Cli, HelpOnEveryCommand) {
  for (const char* c : {"evaluate", "detect", "eval segmentation", "eval synthetic", "memory", "validate-next",
                         "bench perception", "bench hierarchy", "eval table42", "eval ceilings",
                         "sim validate", "sim capture"}) {
    const CmdResult r = Afford(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c << ": " << r.err;
    EXPECT_NE(r.out.find("usage"), std::string::npos) << c;
  }
  EXPECT_EQ(Afford("--help").code, 0);
}

// A normal run prints nothing on stderr but afford's own lines: PCL's console
// and qhull stay silent (the PCL mug scan once gave qhull "QH6214" blocks,
// the noise-free simulated frame "initial hull is narrow" warnings).
TEST(Cli, DetectPrintsNothingFromPclOrQhull) {
  std::vector<std::string> clouds = {std::string(AFFORD_DATA_DIR) + "/clouds/table_scene_mug_stereo_textured.pcd",
                                     std::string(AFFORD_DATA_DIR) + "/clouds/mosd_learn33.pcd"};
  const std::string sim = datasets::Dataset("sim") + "/floor-objects.pcd";
  if (std::filesystem::exists(sim)) clouds.push_back(sim);
  for (const auto& c : clouds) {
    const CmdResult r = Afford("detect " + c + " --robot armar3");
    EXPECT_EQ(r.code, 0) << c << ": " << r.err;
    EXPECT_EQ(r.err, "") << c;
    EXPECT_NE(r.out.find("primitives"), std::string::npos) << c;
  }
  EXPECT_EQ(Afford("detect " + clouds[0] + " --robot armar3 --verbose").code, 0);
}

}  // namespace
}  // namespace afford
