// Executing OACs in a world: outcomes, evidence, statistics, refusals, and an
// OAC added by a file alone.
#include "afford/oac/execute.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "afford/core/data_dir.h"
#include "afford/core/file.h"

namespace afford::oac {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A free box on a fixed table in front of the robot, a ball beside it and a
// fixed cabinet to the right; primitives: the box's front face, the ball,
// the cabinet's front (1.3 m × 1.2 m: fixed).
constexpr const char* kWorld = R"(<mujoco model="table"><compiler autolimits="true"/><worldbody>
  <geom name="floor" type="plane" size="5 5 0.1"/><site name="robot_base" pos="0 0 0"/>
  <body name="table" pos="0.8 0 0.4"><geom type="box" size="0.3 0.6 0.4"/></body>
  <body name="box" pos="0.6 0 0.9"><freejoint/><geom type="box" size="0.1 0.1 0.1" mass="2"/></body>
  <body name="ball" pos="0.7 0.35 0.9"><freejoint/><geom type="sphere" size="0.1" mass="1"/></body>
  <body name="cabinet" pos="0.9 -1.35 0.6"><geom type="box" size="0.3 0.65 0.6"/></body>
</worldbody></mujoco>)";

constexpr const char* kPrimitives = R"({"schema": "afford.primitives/1", "up": [0, 0, 1], "primitives": [
  {"id": 1, "type": "plane", "normal": [-1, 0, 0], "thickness": 0.01,
   "polygon": [[0.5, -0.1, 0.8], [0.5, 0.1, 0.8], [0.5, 0.1, 1.0], [0.5, -0.1, 1.0]]},
  {"id": 2, "type": "sphere", "center": [0.7, 0.35, 0.9], "radius": 0.1},
  {"id": 4, "type": "plane", "normal": [-1, 0, 0], "thickness": 0.01,
   "polygon": [[0.6, -2.0, 0.0], [0.6, -0.7, 0.0], [0.6, -0.7, 1.2], [0.6, -2.0, 1.2]]}]})";

// The face pose of a sampling nearest p whose grasp direction is +x (into the cabinet).
std::size_t NearestFacePose(const sampling::Sampling& s, const Eigen::Vector3d& p) {
  std::size_t best = 0;
  double bd = 1e9;
  for (std::size_t j = 0; j < s.size(); ++j) {
    if (s.kind[s.contact_of(j)] != sampling::ContactKind::kFace) continue;
    const Eigen::Isometry3d X = s.Pose(j);
    const double d = (X.translation() - p).norm() + (X.rotation().col(2) - Eigen::Vector3d::UnitX()).norm();
    if (d < bd) bd = d, best = j;
  }
  return best;
}

class ExecuteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afford_oac_execute_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    world_ = (dir_ / "table.xml").string();
    std::ofstream(world_) << kWorld;
    db_ = (dir_ / "m.db").string();
    auto mem = memory::Memory::Open(db_);
    ASSERT_TRUE(mem.ok()) << mem.message();
    auto rec = memory::MakeSceneRecord(kPrimitives, "table.json", "armar3", "", sampling::Options{}, "table");
    ASSERT_TRUE(rec.ok()) << rec.message();
    scene_ = *mem->AddScene(*rec);
    auto h = hierarchy::Hierarchy::LoadDefault();
    ASSERT_TRUE(h.ok());
    hierarchy_ = std::make_unique<hierarchy::Hierarchy>(std::move(*h));
  }
  void TearDown() override { fs::remove_all(dir_); }
  Library Lib(const std::vector<std::string>& extra = {}) {
    auto l = Library::Load(*hierarchy_, extra);
    EXPECT_TRUE(l.ok()) << l.message();
    return std::move(*l);
  }
  std::pair<std::size_t, std::size_t> Counts(const memory::Memory& m) const {
    return {m.Actions(scene_)->size(), *m.ObservationCount(scene_)};
  }
  fs::path dir_;
  std::string world_, db_;
  std::int64_t scene_ = 0;
  std::unique_ptr<hierarchy::Hierarchy> hierarchy_;
};

TEST_F(ExecuteTest, PushAwayMovesTheBoxAndIsEvidenceForPush) {
  auto mem = memory::Memory::Open(db_);
  const Library lib = Lib();
  auto s = Session::Open(&*mem, scene_, world_, &lib);
  ASSERT_TRUE(s.ok()) << s.message();
  auto groups = s->Propose();
  ASSERT_TRUE(groups.ok()) << groups.message();
  RunRequest q;
  q.oac = "push-away";
  q.primitive_id = 1;
  auto r = s->Run(q);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->outcome, "success") << r->reason;
  EXPECT_GE(r->measured, 0.15);
  EXPECT_EQ(r->touched, std::vector<std::string>{"box"});
  // The world keeps the effect.
  const int box = s->world().BodyId("box");
  EXPECT_GT(s->world().Moved(box), 0.15);
  // Evidence: a Push success at the pose, linked to the action row.
  ASSERT_GT(r->observation_id, 0);
  auto o = mem->GetObservation(r->observation_id);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->affordance, "Push");
  EXPECT_EQ(o->action, "push-away");
  EXPECT_EQ(o->outcome.b, 1.0f);
  EXPECT_GT(r->e_after, r->e_before);
  auto actions = mem->Actions(scene_);
  ASSERT_EQ(actions->size(), 1u);
  EXPECT_EQ(actions->front().name, "push-away");
  const json d = json::parse(actions->front().details);
  EXPECT_EQ(d["measure"], "displacement >= 0.5 * push_distance");
  EXPECT_DOUBLE_EQ(d["parameters"]["push_distance"].get<double>(), 0.3);
  auto stats = Statistics(*mem, scene_);
  ASSERT_TRUE(stats.ok());
  ASSERT_EQ(stats->size(), 2u);  // all primitives, primitive 1
  EXPECT_EQ((*stats)[0].attempts, 1u);
  EXPECT_EQ((*stats)[0].successes, 1u);
  EXPECT_EQ((*stats)[1].primitive_id, 1);
}

TEST_F(ExecuteTest, ValidationOacsRunTheValidationActionAndRestoreTheWorld) {
  auto mem = memory::Memory::Open(db_);
  const Library lib = Lib();
  auto s = Session::Open(&*mem, scene_, world_, &lib);
  ASSERT_TRUE(s.ok()) << s.message();
  RunRequest q;
  q.oac = "validate-push";
  q.primitive_id = 1;
  auto r = s->Run(q);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->outcome, "confirmed") << r->reason;
  EXPECT_LT(s->world().Moved(s->world().BodyId("box")), 1e-6);
  EXPECT_EQ(mem->Actions(scene_)->front().name, "validate-push");
  // A larger push distance than the table leaves is still an action limit override.
  q.parameters = {{"push_force", 400}};
  EXPECT_NE(s->Run(q).message().find("outside [5, 300]"), std::string::npos);
}

TEST_F(ExecuteTest, RefusalsWriteNothingAndForceRunsAnyway) {
  auto mem = memory::Memory::Open(db_);
  const Library lib = Lib();
  auto s = Session::Open(&*mem, scene_, world_, &lib);
  ASSERT_TRUE(s.ok()) << s.message();
  const auto before = Counts(*mem);
  struct Case {
    const char* oac;
    int primitive;
    long proposal;
    const char* says;
  } cases[] = {
      {"push-away", 4, 0, "does not exist (none)"},  // the cabinet is fixed: no Push proposal
      {"push-away", 1, 99, "proposal 99 of push-away on primitive 1 does not exist (0..4)"},
      {"shove", 1, 0, "unknown OAC 'shove'"},
      {"push-away", 7, 0, "primitive 7 is not in scene"},
      {"turn", 2, 0, "is a sphere"},
  };
  for (const auto& c : cases) {
    RunRequest q;
    q.oac = c.oac;
    q.primitive_id = c.primitive;
    q.proposal = c.proposal;
    auto r = s->Run(q);
    ASSERT_FALSE(r.ok()) << c.oac << " on " << c.primitive << " ran: " << r->outcome << ", " << r->reason;
    EXPECT_NE(r.message().find(c.says), std::string::npos) << r.message();
  }
  // A pose given explicitly where the precondition fails: refused with the belief.
  const auto& f = s->fused();
  const std::size_t cab = static_cast<std::size_t>(f.PrimitiveIndex(4));
  RunRequest q;
  q.oac = "push-away";
  q.primitive_id = 4;
  q.poses = {sim::RigidPose::FromIsometry(f.sampling(cab).Pose(NearestFacePose(f.sampling(cab), {0.6, -0.8, 1.0})))};
  auto refused = s->Run(q);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("precondition E(Push) >= 0.5 fails: E = "), std::string::npos) << refused.message();
  EXPECT_EQ(Counts(*mem), before);
  // --force: the push meets a fixed cabinet and fails; evidence against Push.
  q.force = true;
  auto forced = s->Run(q);
  ASSERT_TRUE(forced.ok()) << forced.message();
  EXPECT_EQ(forced->outcome, "failed") << forced->reason;
  EXPECT_LT(forced->e_after, forced->e_before);
  EXPECT_EQ(Counts(*mem), std::make_pair(before.first + 1, before.second + 1));
}

// A run given poses and their samples is judged at those samples, not at the
// samples nearest the poses (a proposal's pose on a bar is turned square to
// its mount, so its nearest sample can be another one).
TEST_F(ExecuteTest, PosesWithTheirSamplesAreJudgedAtThoseSamples) {
  auto mem = memory::Memory::Open(db_);
  const Library lib = Lib();
  auto s = Session::Open(&*mem, scene_, world_, &lib);
  ASSERT_TRUE(s.ok()) << s.message();
  ProposalOptions po;
  po.primitive_id = 1;
  po.oacs = {"push-away"};
  auto groups = s->Propose(po);
  ASSERT_TRUE(groups.ok()) << groups.message();
  ASSERT_FALSE(groups->empty());
  ASSERT_FALSE(groups->front().proposals.empty());
  const Proposal& best = groups->front().proposals.front();
  const auto& f = s->fused();
  const std::size_t pi = static_cast<std::size_t>(f.PrimitiveIndex(1));
  const belief::Field* e = f.Field(f.hierarchy().Find("Push"), pi);
  std::size_t low = 0;  // a sample of the same face where Push's precondition fails
  while (low < f.sampling(pi).size() && e->b[low] + 0.5f * (1 - e->b[low] - e->d[low]) >= 0.5f) ++low;
  ASSERT_LT(low, f.sampling(pi).size());
  const auto before = Counts(*mem);
  RunRequest q;
  q.oac = "push-away";
  q.primitive_id = 1;
  q.poses = best.X;
  q.pose_indices = {low};
  auto refused = s->Run(q);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("at pose " + std::to_string(low) + " "), std::string::npos) << refused.message();
  q.pose_indices = {999999};
  auto bad = s->Run(q);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("pose_indices: sample 999999 is not in primitive 1"), std::string::npos)
      << bad.message();
  EXPECT_EQ(Counts(*mem), before);
  q.pose_indices = best.poses;
  auto ran = s->Run(q);
  ASSERT_TRUE(ran.ok()) << ran.message();
  EXPECT_EQ(ran->pose_indices, best.poses);
}

TEST_F(ExecuteTest, AnOacAddedByAFileAloneIsProposedAndExecuted) {
  json j = json::parse(*ReadFile(DataDir() + "/oacs/push-away.json"));
  j["name"] = "nudge";
  j["parameters"][1]["value"] = 0.1;
  j["effects"] = {"nudged(p)"};
  std::ofstream(dir_ / "nudge.json") << j.dump();
  const Library lib = Lib({(dir_ / "nudge.json").string()});
  auto mem = memory::Memory::Open(db_);
  auto s = Session::Open(&*mem, scene_, world_, &lib);
  ASSERT_TRUE(s.ok()) << s.message();
  ProposalOptions po;
  po.oacs = {"nudge"};
  po.primitive_id = 1;
  auto groups = s->Propose(po);
  ASSERT_TRUE(groups.ok()) << groups.message();
  ASSERT_FALSE(groups->front().proposals.empty());
  RunRequest q;
  q.oac = "nudge";
  q.primitive_id = 1;
  auto r = s->Run(q);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->outcome, "success") << r->reason;
  EXPECT_GE(r->measured, 0.05);
  EXPECT_LT(r->measured, 0.2);  // pushed 10 cm, not push-away's 30 cm
  EXPECT_EQ(mem->Actions(scene_)->front().name, "nudge");
}

}  // namespace
}  // namespace afford::oac
