#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <fstream>
#include <nlohmann/json.hpp>

#include "afford/io/affordances_json.h"
#include "afford/io/ply.h"
#include "afford/io/primitives_json.h"

namespace afford::io {
namespace {

constexpr const char* kScene = R"j({"schema": "afford.primitives/1", "up": [0, 0, 1], "primitives": [
  {"id": 4, "type": "plane", "name": "top", "normal": [0, 0, 2], "polygon": [[0,0,1],[1,0,1],[1,0.5,1],[0,0.5,1]], "thickness": 0.02, "two_sided": true},
  {"id": 7, "type": "cylinder", "point": [0, 0, 1], "axis": [0, 0, 3], "radius": 0.02, "length": 1.5},
  {"id": 9, "type": "sphere", "center": [1, 1, 1], "radius": 0.1}]})j";

TEST(PrimitivesJson, ParsesNormalisesAndRoundTrips) {
  auto s = ParsePrimitives(kScene, "s.json");
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(s->primitives.size(), 3u);
  EXPECT_EQ(s->primitives[0].id, 4);
  EXPECT_EQ(s->names[0], "top");
  EXPECT_NEAR(s->primitives[0].plane()->normal.norm(), 1.0, 1e-12);
  EXPECT_TRUE(s->primitives[0].plane()->two_sided);
  EXPECT_NEAR(s->primitives[1].cylinder()->axis.z(), 1.0, 1e-12);
  auto again = ParsePrimitives(WritePrimitives(*s), "rt.json");
  ASSERT_TRUE(again.ok()) << again.message();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(again->primitives[i].id, s->primitives[i].id);
    EXPECT_NEAR((again->primitives[i].box.extents - s->primitives[i].box.extents).norm(), 0, 1e-9);
  }
}

TEST(PrimitivesJson, OpenAxesRoundTripAndAreChecked) {
  const std::string scene = R"j({"schema": "afford.primitives/1", "up": [0, 0, 1], "primitives": [
    {"id": 1, "type": "plane", "normal": [0, 0, 1], "polygon": [[0,0,1],[0.8,0,1],[0.8,0.5,1],[0,0.5,1]],
     "thickness": 0.02, "open_axes": [[-1, 0.05, 0]]}]})j";
  auto s = ParsePrimitives(scene, "o.json");
  ASSERT_TRUE(s.ok()) << s.message();
  const auto& p = s->primitives[0];
  int open = 0;
  for (int k = 0; k < 3; ++k)
    if (p.open_extent[k]) {
      ++open;
      EXPECT_NEAR(p.box.extents[k], 0.8, 1e-6);  // the x axis: 0.8 m long
    }
  EXPECT_EQ(open, 1);
  auto again = ParsePrimitives(WritePrimitives(*s), "rt.json");
  ASSERT_TRUE(again.ok()) << again.message();
  EXPECT_EQ(again->primitives[0].open_extent, p.open_extent);
  std::string bad = scene;
  bad.replace(bad.find("[[-1, 0.05, 0]]"), 15, "[[1, 1, 0]]");
  auto r = ParsePrimitives(bad, "o.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("o.json: primitives[0].open_axes[0]: expected a direction"), std::string::npos)
      << r.message();
}

TEST(PrimitivesJson, ErrorsNameTheField) {
  auto err = [](const std::string& body) {
    auto r = ParsePrimitives(R"({"schema": "afford.primitives/1", "primitives": [)" + body + "]}", "f.json");
    EXPECT_FALSE(r.ok());
    return r.ok() ? std::string() : r.message();
  };
  EXPECT_EQ(err(R"({"id": 1, "type": "sphere", "center": [0, 0], "radius": 1})"),
            "f.json: primitives[0].center: expected [x, y, z]");
  EXPECT_EQ(err(R"({"id": 1, "type": "sphere", "center": [0, 0, 0], "radius": "big"})"),
            "f.json: primitives[0].radius: expected a number, got string");
  EXPECT_EQ(err(R"({"id": 1, "type": "sphere", "center": [0, 0, 0]})"),
            "f.json: primitives[0].radius: missing (expected a number)");
  EXPECT_EQ(err(R"({"id": 1, "type": "sphere", "center": [0, 0, 0], "radius": 1}, {"id": 1, "type": "sphere", "center": [0, 0, 0], "radius": 1})"),
            "f.json: primitives[1].id: duplicate id 1");
  EXPECT_NE(err(R"({"id": 1, "type": "plane", "normal": [0, 0, 0], "polygon": [[0,0,0],[1,0,0],[1,1,0]]})").find("primitives[0].normal"),
            std::string::npos);
  EXPECT_NE(err(R"({"id": -3, "type": "sphere", "center": [0, 0, 0], "radius": 1})").find("primitives[0].id"),
            std::string::npos);
  auto r = ParsePrimitives("[1, 2]", "f.json");
  ASSERT_FALSE(r.ok());
  r = ParsePrimitives(R"({"schema": "afford.robot/1"})", "f.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("not a primitives file"), std::string::npos);
  r = ReadPrimitivesFile("/nonexistent/p.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("/nonexistent/p.json: cannot open"), std::string::npos);
}

// Mutated files never crash the readers: each gives a value or a one-line error.
TEST(PrimitivesJson, RandomMutationsNeverCrash) {
  auto text = ReadTextFile(std::string(AFFORD_DATA_DIR) + "/scenes/demo_scene.json");
  ASSERT_TRUE(text.ok());
  auto htext = ReadTextFile(std::string(AFFORD_DATA_DIR) + "/hierarchy/whole_body.json");
  ASSERT_TRUE(htext.ok());
  std::mt19937_64 rng(2026);
  const std::string alphabet = "{}[]:,\"-.0123456789eE +nulltruefalseNaN\n\\";
  int ok = 0, failed = 0;
  for (int t = 0; t < 300; ++t) {
    for (std::string* src : {&*text, &*htext}) {
      std::string m = *src;
      const int edits = 1 + int(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        const std::size_t at = rng() % m.size();
        switch (rng() % 3) {
          case 0: m[at] = alphabet[rng() % alphabet.size()]; break;
          case 1: m.erase(at, 1 + rng() % 8); break;
          default: m.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
        }
      }
      if (src == &*text) {
        auto r = ParsePrimitives(m, "mutated.json");
        if (r.ok()) ++ok;
        else {
          ++failed;
          EXPECT_EQ(r.message().find('\n'), std::string::npos) << r.message();
          EXPECT_EQ(r.message().rfind("mutated.json", 0), 0u) << r.message();
        }
      } else {
        auto r = hierarchy::Hierarchy::Parse(m, "mutated_h.json");
        if (!r.ok()) {
          EXPECT_EQ(r.message().find('\n'), std::string::npos) << r.message();
        }
      }
    }
  }
  EXPECT_GT(failed, 0);
  EXPECT_GT(ok + failed, 0);
}

TEST(AffordanceSummary, ListsEveryAffordanceForEveryPrimitive) {
  auto s = *ParsePrimitives(kScene, "s.json");
  auto h = *hierarchy::Hierarchy::LoadDefault();
  auto robot = *hierarchy::LoadEmbodiment("human");
  auto e = hierarchy::EvaluateScene(h, robot, s.primitives, {});
  ASSERT_TRUE(e.ok()) << e.message();
  const auto j = nlohmann::json::parse(AffordanceSummaryJson(h, s, *e));
  EXPECT_EQ(j["schema"], "afford.affordances/1");
  for (const auto& p : j["primitives"]) {
    EXPECT_EQ(p["affordances"].size(), 26u);
    EXPECT_TRUE(p["properties"].contains("Fixed"));
  }
  const std::string table = FormatAffordanceTable(h, s, *e);
  EXPECT_NE(table.find("top"), std::string::npos);
  EXPECT_NE(table.find("Bi-Turn"), std::string::npos);
}

TEST(Ply, ColoursFollowThesisFigure44) {
  std::uint8_t r, g, b;
  BeliefColour({0.9f, 0.f}, &r, &g, &b);  // afforded: green
  EXPECT_GT(g, r);
  BeliefColour({0.f, 0.9f}, &r, &g, &b);  // not afforded: red
  EXPECT_GT(r, g);
  std::uint8_t r2, g2, b2;
  BeliefColour({0.f, 0.2f}, &r2, &g2, &b2);  // more uncertain: lighter
  EXPECT_GT(int(r2) + g2 + b2, int(r) + g + b);
  const std::string path = ::testing::TempDir() + "afford_io_test.ply";
  std::vector<ColouredPoint> pts = {{0, 0, 0, 1, 2, 3}, {1, 2, 3, 4, 5, 6}};
  ASSERT_TRUE(WritePly(path, pts).ok());
  EXPECT_EQ(std::filesystem::file_size(path), std::string("ply\nformat binary_little_endian 1.0\ncomment written by afford\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n").size() + 30);
  EXPECT_FALSE(WritePly("/nonexistent/dir/x.ply", pts).ok());
}

}  // namespace
}  // namespace afford::io
