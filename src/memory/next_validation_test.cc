// The next validation pose of a fused scene (memory/next_validation.h): the
// choice is a sampled pose carrying its fused belief, validated poses are
// never chosen again, and bad requests are one-line errors.
#include "afford/memory/next_validation.h"

#include <gtest/gtest.h>

#include "afford/hierarchy/embodiment.h"
#include "afford/io/primitives_json.h"

namespace afford::memory {
namespace {

constexpr const char* kScene = R"({"schema": "afford.primitives/1", "up": [0, 0, 1], "primitives": [
  {"id": 1, "type": "cylinder", "point": [0, 0, 1], "axis": [1, 0, 0], "radius": 0.02, "length": 1.0},
  {"id": 2, "type": "plane", "normal": [0, 0, 1],
   "polygon": [[-0.3, 1.0, 0.7], [0.3, 1.0, 0.7], [0.3, 1.4, 0.7], [-0.3, 1.4, 0.7]], "thickness": 0.03}]})";

fusion::FusedScene MakeScene() {
  auto prims = io::ParsePrimitives(kScene, "scene");
  auto h = hierarchy::Hierarchy::LoadDefault();
  auto r = hierarchy::LoadEmbodiment("armar3");
  EXPECT_TRUE(prims.ok() && h.ok() && r.ok());
  fusion::FusedScene::Options o;
  o.evaluation.bimanual = false;
  o.evaluation.threads = 1;
  auto f = fusion::FusedScene::Create(std::move(*h), std::move(*r), prims->primitives, o);
  EXPECT_TRUE(f.ok()) << f.message();
  return std::move(*f);
}

TEST(NextValidation, ChoosesASampledPoseWithItsBelief) {
  const auto f = MakeScene();
  NextValidationOptions o;
  o.affordance = "G-Prismatic";
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    o.seed = seed;
    auto r = ChooseNextValidation(f, {}, o);
    ASSERT_TRUE(r.ok()) << r.message();
    const auto& s = f.sampling(r->primitive_index);
    ASSERT_LT(r->pose, s.size());
    EXPECT_EQ(r->primitive_id, f.primitive(r->primitive_index).id);
    EXPECT_EQ(r->contact, s.contact_of(r->pose));
    EXPECT_EQ(r->X_WE.q[0], s.Quaternion(r->pose)[0]);
    EXPECT_EQ(r->X_WE.t[2], s.cz[r->contact]);
    const auto* fld = f.Field(f.hierarchy().Find("G-Prismatic"), r->primitive_index);
    EXPECT_FLOAT_EQ(static_cast<float>(r->choice.b), fld->b[r->pose]);
    EXPECT_EQ(r->candidates, f.sampling(0).size() + f.sampling(1).size());
    EXPECT_EQ(r->validated, 0u);
    EXPECT_FALSE(r->choice.reason.empty());
  }
}

TEST(NextValidation, ValidatedPoseIsExcluded) {
  const auto f = MakeScene();
  NextValidationOptions o;
  o.affordance = "Hold";
  o.primitive_id = 1;
  o.selection.strategy = selection::Strategy::kBoundary;
  auto first = ChooseNextValidation(f, {}, o);
  ASSERT_TRUE(first.ok()) << first.message();
  EXPECT_EQ(first->primitive_id, 1);
  const std::vector<fusion::Observation> log = {fusion::Selective("Hold", 1, first->X_WE, true)};
  auto second = ChooseNextValidation(f, log, o);
  ASSERT_TRUE(second.ok()) << second.message();
  EXPECT_EQ(second->validated, 1u);
  EXPECT_NE(second->pose, first->pose);
  // The same observation on another affordance excludes nothing.
  o.affordance = "Grasp";
  auto other = ChooseNextValidation(f, log, o);
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(other->validated, 0u);
}

TEST(NextValidation, BadRequestsAreOneLineErrors) {
  const auto f = MakeScene();
  NextValidationOptions o;
  o.affordance = "Hodl";
  EXPECT_EQ(ChooseNextValidation(f, {}, o).message(), "affordance: 'Hodl' is not a node of the hierarchy");
  o.affordance = "Bi-Hold";
  EXPECT_NE(ChooseNextValidation(f, {}, o).message().find("'Bi-Hold' is pair-level"), std::string::npos);
  o.affordance = "Fixed";
  EXPECT_NE(ChooseNextValidation(f, {}, o).message().find("is primitive-level"), std::string::npos);
  o.affordance = "Hold";
  o.primitive_id = 9;
  EXPECT_EQ(ChooseNextValidation(f, {}, o).message(), "primitive: primitive 9 is not in the scene");
  o.primitive_id = 0;
  o.selection.top_fraction = 0;
  EXPECT_FALSE(ChooseNextValidation(f, {}, o).ok());
}

}  // namespace
}  // namespace afford::memory
