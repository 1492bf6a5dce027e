// Validation in simulation into the memory: outcomes become observations,
// bad input writes nothing, the loop chooses reachable poses, and the log
// rebuilds to the same belief.
#include "afford/sim/validate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace afford::sim {
namespace {

namespace fs = std::filesystem;

// A free box on a fixed table in front of the robot, a ball beside it, and a
// far wall; the primitives are the box's front face, the ball and the wall.
constexpr const char* kWorld = R"(<mujoco model="table"><compiler autolimits="true"/><worldbody>
  <geom name="floor" type="plane" size="5 5 0.1"/><site name="robot_base" pos="0 0 0"/>
  <geom name="wall" type="box" pos="3.05 0 1" size="0.05 2 1"/>
  <body name="table" pos="0.8 0 0.4"><geom type="box" size="0.3 0.6 0.4"/></body>
  <body name="box" pos="0.6 0 0.9"><freejoint/><geom type="box" size="0.1 0.1 0.1" mass="2"/></body>
  <body name="ball" pos="0.7 0.35 0.9"><freejoint/><geom type="sphere" size="0.1" mass="1"/></body>
</worldbody></mujoco>)";

constexpr const char* kPrimitives = R"({"schema": "afford.primitives/1", "up": [0, 0, 1], "primitives": [
  {"id": 1, "type": "plane", "normal": [-1, 0, 0], "thickness": 0.01,
   "polygon": [[0.5, -0.1, 0.8], [0.5, 0.1, 0.8], [0.5, 0.1, 1.0], [0.5, -0.1, 1.0]]},
  {"id": 2, "type": "sphere", "center": [0.7, 0.35, 0.9], "radius": 0.1},
  {"id": 3, "type": "plane", "normal": [-1, 0, 0], "thickness": 0.01,
   "polygon": [[3.0, -0.3, 0.7], [3.0, 0.3, 0.7], [3.0, 0.3, 1.3], [3.0, -0.3, 1.3]]}]})";

class ValidateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afford_validate_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    world_ = (dir_ / "table.xml").string();
    std::ofstream(world_) << kWorld;
    db_ = (dir_ / "m.db").string();
    auto mem = memory::Memory::Open(db_);
    ASSERT_TRUE(mem.ok()) << mem.message();
    auto rec = memory::MakeSceneRecord(kPrimitives, "table.json", "armar3", "", sampling::Options{}, "table");
    ASSERT_TRUE(rec.ok()) << rec.message();
    auto id = mem->AddScene(*rec);
    ASSERT_TRUE(id.ok()) << id.message();
    scene_ = *id;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::pair<std::size_t, std::size_t> Counts(const memory::Memory& m) {
    return {m.Actions(scene_)->size(), *m.ObservationCount(scene_)};
  }
  // The face pose of primitive 1 nearest p with its grasp direction z.
  static long FacePose(const ValidationSession& s, const Eigen::Vector3d& p) {
    const auto& smp = s.scene().fused.sampling(0);
    long best = -1;
    double bd = 1e9;
    for (std::size_t j = 0; j < smp.size(); ++j) {
      if (smp.kind[smp.contact_of(j)] != sampling::ContactKind::kFace) continue;
      const double d = (smp.Position(j) - p).norm();
      if (d < bd) bd = d, best = static_cast<long>(j);
    }
    return best;
  }
  fs::path dir_;
  std::string world_, db_;
  std::int64_t scene_ = 0;
};

TEST_F(ValidateTest, PushOutcomeBecomesAnObservation) {
  auto mem = memory::Memory::Open(db_);
  ASSERT_TRUE(mem.ok());
  auto s = ValidationSession::Open(&*mem, scene_, world_);
  ASSERT_TRUE(s.ok()) << s.message();
  const long pose = FacePose(*s, {0.5, 0, 0.9});
  ASSERT_GE(pose, 0);
  auto st = s->Validate("Push", 1, pose);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(st->result.outcome, Outcome::kConfirmed) << st->result.reason;
  ASSERT_GT(st->observation_id, 0);
  auto o = mem->GetObservation(st->observation_id);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->source, fusion::Source::kValidation);
  EXPECT_FLOAT_EQ(o->eta, fusion::kEtaValidation);
  EXPECT_EQ(o->action_id, st->action_id);
  EXPECT_EQ(o->action, "validate-push");
  EXPECT_EQ(o->outcome.b, 1.0f);
  // The fused Push belief at the pose rose.
  EXPECT_GT(st->b_after, st->b_before);
  // Provenance: forces, displacement and bodies with the action.
  auto actions = mem->Actions(scene_);
  ASSERT_TRUE(actions.ok());
  ASSERT_EQ(actions->size(), 1u);
  EXPECT_EQ(actions->front().outcome, "confirmed");
  const auto details = nlohmann::json::parse(actions->front().details);
  EXPECT_GE(details["displacement"].get<double>(), 0.02);
  EXPECT_EQ(details["touched"], nlohmann::json::array({"box"}));
  EXPECT_EQ(details["affordance"], "Push");
  EXPECT_TRUE(details.contains("max_force"));
  EXPECT_TRUE(details.contains("base"));
}

TEST_F(ValidateTest, BadInputWritesNothing) {
  auto mem = memory::Memory::Open(db_);
  ASSERT_TRUE(mem.ok());
  auto s = ValidationSession::Open(&*mem, scene_, world_);
  ASSERT_TRUE(s.ok()) << s.message();
  const auto before = Counts(*mem);
  struct Case {
    const char* affordance;
    int primitive;
    long pose;
    const char* says;
  } cases[] = {
      {"Hodl", 1, 0, "is not a node"},
      {"Grasp", 1, 0, "has no validation action"},
      {"Push", 9, 0, "primitive 9 is not in scene"},
      {"Push", 1, 10000000, "is not a pose of primitive 1"},
      {"Push", 1, -1, "is not a pose"},
      {"Turn", 2, 0, "is a sphere"},
      {"Push", 3, 0, "unreachable"},
      {"Bi-Lift", 1, 0, "second pose"},
  };
  for (const auto& c : cases) {
    auto st = s->Validate(c.affordance, c.primitive, c.pose);
    ASSERT_FALSE(st.ok()) << c.affordance;
    EXPECT_NE(st.message().find(c.says), std::string::npos) << st.message();
    EXPECT_EQ(st.message().find('\n'), std::string::npos);
  }
  EXPECT_EQ(Counts(*mem), before);
  auto bad_world = ValidationSession::Open(&*mem, scene_, "no-such-world");
  ASSERT_FALSE(bad_world.ok());
  EXPECT_NE(bad_world.message().find("unknown world 'no-such-world'"), std::string::npos) << bad_world.message();
}

TEST_F(ValidateTest, LoopValidatesReachablePosesAndRebuildsIdentically) {
  auto mem = memory::Memory::Open(db_);
  ASSERT_TRUE(mem.ok());
  auto s = ValidationSession::Open(&*mem, scene_, world_);
  ASSERT_TRUE(s.ok()) << s.message();
  selection::Options so;  // boundary by default
  auto steps = s->Loop("Push", 0, 4, so, 7);
  ASSERT_TRUE(steps.ok()) << steps.message();
  ASSERT_EQ(steps->size(), 4u);
  std::size_t stored = 0;
  for (const auto& st : *steps) {
    EXPECT_TRUE(st.reach.reachable);
    EXPECT_NE(st.primitive_id, 3);  // the far wall is out of reach
    stored += st.observation_id > 0;
  }
  EXPECT_EQ(*mem->ObservationCount(scene_), stored);
  EXPECT_GT(stored, 0u);
  auto g = s->Validate("G-Prismatic", 1, FacePose(*s, {0.5, 0, 0.9}));
  ASSERT_TRUE(g.ok()) << g.message();

  // A new connection, the belief rebuilt from the log alone.
  auto mem2 = memory::Memory::Open(db_);
  ASSERT_TRUE(mem2.ok());
  fusion::FusedScene::Options fo;
  auto rebuilt = memory::LoadScene(*mem2, scene_, fo);
  ASSERT_TRUE(rebuilt.ok()) << rebuilt.message();
  const auto& a = s->scene().fused;
  const auto& b = rebuilt->fused;
  ASSERT_EQ(s->scene().log.size(), rebuilt->log.size());
  for (std::size_t k = 0; k < rebuilt->log.size(); ++k) {
    const auto &x = s->scene().log[k], &y = rebuilt->log[k];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.pose.t, y.pose.t);
    EXPECT_EQ(x.pose.q, y.pose.q);
    EXPECT_EQ(x.outcome.b, y.outcome.b);
    EXPECT_EQ(x.eta, y.eta);
  }
  std::size_t values = 0;
  for (std::size_t i = 0; i < a.primitive_count(); ++i) {
    for (std::size_t n = 0; n < a.hierarchy().nodes().size(); ++n) {
      const belief::Field* fa = a.Field(static_cast<int>(n), i);
      const belief::Field* fb = b.Field(static_cast<int>(n), i);
      ASSERT_EQ(fa == nullptr, fb == nullptr);
      if (!fa) continue;
      for (std::size_t j = 0; j < fa->size(); ++j, ++values) {
        ASSERT_EQ(fa->b[j], fb->b[j]) << a.hierarchy().nodes()[n].name << " pose " << j;
        ASSERT_EQ(fa->d[j], fb->d[j]) << a.hierarchy().nodes()[n].name << " pose " << j;
      }
    }
  }
  EXPECT_GT(values, 0u);
}

}  // namespace
}  // namespace afford::sim
