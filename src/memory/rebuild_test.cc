// The observation log is the source of truth: the fused belief rebuilt from
// the database equals the live, incrementally fused one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "afford/memory/memory.h"

namespace afford::memory {
namespace {

namespace fs = std::filesystem;

constexpr const char* kScene = R"({"schema": "afford.primitives/1", "up": [0, 0, 1], "primitives": [
  {"id": 1, "type": "cylinder", "point": [0, 0, 1], "axis": [1, 0, 0], "radius": 0.02, "length": 2.0},
  {"id": 2, "type": "plane", "normal": [1, 0, 0],
   "polygon": [[1, -0.25, 0.3], [1, 0.25, 0.3], [1, 0.25, 0.8], [1, -0.25, 0.8]], "thickness": 0.01},
  {"id": 3, "type": "plane", "normal": [0, 0, 1],
   "polygon": [[-0.3, 1.0, 0.7], [0.3, 1.0, 0.7], [0.3, 1.4, 0.7], [-0.3, 1.4, 0.7]], "thickness": 0.03},
  {"id": 4, "type": "sphere", "center": [0, 2, 1], "radius": 0.1}]})";

fusion::Pose PoseOf(const sampling::Sampling& s, std::size_t i) {
  fusion::Pose p;
  const std::size_t c = s.contact_of(i);
  p.t = {s.cx[c], s.cy[c], s.cz[c]};
  p.q = s.Quaternion(i);
  return p;
}

// A mixed log: selective on pose nodes, pairs, regions, primitive-level.
std::vector<fusion::Observation> MakeLog(const fusion::FusedScene& f, int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0.f, 1.f);
  const char* pose_nodes[] = {"G-Platform", "G-Prismatic", "Grasp", "Hold", "Push", "Support", "Lean"};
  const char* prim_nodes[] = {"Movable", "Fixed", "Vertical", "Horizontal"};
  const char* pair_nodes[] = {"Bi-Push", "Bi-Hold", "Bi-G-Platform"};
  std::vector<fusion::Observation> log;
  for (int k = 0; k < count; ++k) {
    const std::size_t p = rng() % f.primitive_count();
    const auto& s = f.sampling(p);
    const int id = f.primitive(p).id;
    fusion::Observation o;
    const int what = static_cast<int>(rng() % 20);
    if (what < 14) {
      o = fusion::Selective(pose_nodes[rng() % 7], id, PoseOf(s, rng() % s.size()), u01(rng) < 0.5f,
                            0.3f + 0.6f * u01(rng));
      o.kernel.sigma_pos = 0.02 + 0.08 * u01(rng);
    } else if (what < 16) {
      o = fusion::ExpertOnPrimitive(prim_nodes[rng() % 4], id, u01(rng) < 0.5f, 0.5f * u01(rng));
    } else if (what < 18) {
      o = fusion::ExpertOnPrimitive(pose_nodes[rng() % 7], id, u01(rng) < 0.5f, 0.6f);
      o.region.shape = fusion::RegionShape::kSphere;
      o.region.center = PoseOf(s, rng() % s.size()).t;
      o.region.radius = 0.05f + 0.1f * u01(rng);
    } else {
      o.affordance = pair_nodes[rng() % 3];
      o.primitive_id = id;
      o.kind = fusion::ObservationKind::kSelectivePair;
      o.pose = PoseOf(s, rng() % s.size());
      o.pose2 = PoseOf(s, rng() % s.size());
      o.outcome = u01(rng) < 0.5f ? fusion::kSuccess : fusion::kFailure;
    }
    o.time = 1.7e9 + k;
    log.push_back(o);
  }
  return log;
}

TEST(Rebuild, LiveIncrementalFusionEqualsRebuildFromDatabase) {
  const fs::path dir = fs::temp_directory_path() / ("afford_rebuild_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string db = (dir / "memory.db").string();

  fusion::FusedScene::Options opt;
  opt.evaluation.threads = 1;
  std::int64_t sid = 0;
  std::vector<fusion::Observation> log;
  {
    auto mem = Memory::Open(db);
    ASSERT_TRUE(mem.ok()) << mem.message();
    auto rec = MakeSceneRecord(kScene, "scene.json", "armar3", "", sampling::Options{}, "rebuild test");
    ASSERT_TRUE(rec.ok()) << rec.message();
    auto id = mem->AddScene(*rec);
    ASSERT_TRUE(id.ok()) << id.message();
    sid = *id;
    // The live belief: loaded once (empty log), then fed observation by observation.
    auto live = LoadScene(*mem, sid, opt);
    ASSERT_TRUE(live.ok()) << live.message();
    log = MakeLog(live->fused, 300, 2024);
    for (const auto& o : log) {
      ASSERT_TRUE(mem->AddObservation(sid, o).ok());  // acknowledged first ...
      ASSERT_TRUE(live->fused.Add(o).ok());           // ... then fused
    }
    live->fused.Refresh();

    // Restart: a new connection, the belief rebuilt from the log alone.
    mem = Memory::Open(db);
    ASSERT_TRUE(mem.ok());
    auto rebuilt = LoadScene(*mem, sid, opt);
    ASSERT_TRUE(rebuilt.ok()) << rebuilt.message();
    ASSERT_EQ(rebuilt->log.size(), log.size());
    const auto& a = live->fused;
    const auto& b = rebuilt->fused;
    ASSERT_EQ(a.primitive_count(), b.primitive_count());
    float worst = 0;
    std::size_t values = 0, identical = 0;
    for (std::size_t i = 0; i < a.primitive_count(); ++i) {
      for (std::size_t k = 0; k < a.hierarchy().nodes().size(); ++k) {
        const belief::Field* fa = a.Field(static_cast<int>(k), i);
        const belief::Field* fb = b.Field(static_cast<int>(k), i);
        ASSERT_EQ(fa == nullptr, fb == nullptr);
        if (fa) {
          for (std::size_t j = 0; j < fa->size(); ++j) {
            const float e = std::max(std::fabs(fa->b[j] - fb->b[j]), std::fabs(fa->d[j] - fb->d[j]));
            worst = std::max(worst, e);
            identical += e == 0.0f ? 1 : 0;
            ++values;
          }
        }
        const auto& ea = a.evaluation(i), &eb = b.evaluation(i);
        EXPECT_NEAR(ea.primitive_values[k].b, eb.primitive_values[k].b, 1e-6);
        EXPECT_NEAR(ea.primitive_values[k].d, eb.primitive_values[k].d, 1e-6);
        EXPECT_EQ(ea.stats[k].count, eb.stats[k].count) << a.hierarchy().nodes()[k].name;
        EXPECT_NEAR(ea.stats[k].mean_e(), eb.stats[k].mean_e(), 1e-6) << a.hierarchy().nodes()[k].name;
        EXPECT_NEAR(ea.stats[k].max_e, eb.stats[k].max_e, 1e-6) << a.hierarchy().nodes()[k].name;
      }
    }
    EXPECT_LE(worst, 1e-6f);
    std::printf("live vs rebuilt: %zu values, %zu bit-identical, max |diff| = %g\n", values, identical,
                static_cast<double>(worst));
    // Evidence fields (the log's direct product) are bit-identical.
    for (std::size_t i = 0; i < a.primitive_count(); ++i) {
      const auto& ea = a.evidence(i), &eb = b.evidence(i);
      ASSERT_EQ(ea.pose.size(), eb.pose.size());
      for (std::size_t k = 0; k < ea.pose.size(); ++k) {
        EXPECT_EQ(ea.pose[k].b, eb.pose[k].b);
        EXPECT_EQ(ea.pose[k].d, eb.pose[k].d);
      }
    }
  }
  fs::remove_all(dir);
}

TEST(Rebuild, SceneRecordErrors) {
  auto r = MakeSceneRecord("{}", "x.json", "armar3", "", sampling::Options{});
  EXPECT_FALSE(r.ok());
  r = MakeSceneRecord(kScene, "scene.json", "robbie", "", sampling::Options{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("unknown robot 'robbie'"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace afford::memory
