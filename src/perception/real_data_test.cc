// Integration tests on the real scans in ../shared/data: every file runs; in
// every mOSD scene the table is a horizontal plane with Support and every
// object has a movable primitive with Push or Lift; quality floors (WOv, WOv
// over objects, primitive match) set from the figures in docs/RESULTS.md; the
// PCL scans give plausible tables (floors / table tops support, walls lean).
#include <gtest/gtest.h>

#include "core/test_datasets.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <map>

#include "afford/hierarchy/embodiment.h"
#include "afford/hierarchy/engine.h"
#include "afford/hierarchy/hierarchy.h"
#include "afford/perception/cloud.h"
#include "afford/perception/metrics.h"
#include "afford/perception/pipeline.h"
#include "afford/perception/preset.h"
#include "afford/perception/registration.h"

namespace afford::perception {
namespace {

namespace fs = std::filesystem;
const std::string kShared = datasets::DatasetsDir();

// Measured with the default preset (docs/RESULTS.md (section 2)): mean WOv
// 0.977, WOv over objects 0.890, primitive match 0.860 (49/57) on the 16 mOSD
// learn clouds. Floors leave a margin (the figures move by ±0.03 with small
// parameter changes).
constexpr double kFloorWov = 0.95;
constexpr double kFloorWovObjects = 0.86;
constexpr double kFloorMatch = 0.82;
constexpr double kFloorPushable = 0.75;    // measured 39/48 = 0.81 (objects with >= 1500 points)

std::vector<std::string> Files(const std::string& sub) {
  std::vector<std::string> f;
  for (const auto& e : fs::directory_iterator(kShared + "/" + sub))
    if (e.path().extension() == ".pcd") f.push_back(e.path().string());
  std::sort(f.begin(), f.end());
  return f;
}

struct Affordances {
  hierarchy::Hierarchy h;
  hierarchy::Embodiment robot;
  hierarchy::EvaluationOptions options;
  static Affordances Make() {
    Affordances a;
    auto h = hierarchy::Hierarchy::LoadDefault();
    EXPECT_TRUE(h.ok()) << h.message();
    a.h = std::move(*h);
    auto r = hierarchy::LoadEmbodiment("armar3");
    EXPECT_TRUE(r.ok()) << r.message();
    a.robot = *r;
    a.options.bimanual = false;
    a.options.only = {"Support", "Lean", "Push", "Lift"};
    a.options.keep_fields = false;
    return a;
  }
  // max E(a+) per primitive for node `name`.
  std::vector<float> MaxE(const hierarchy::SceneEvaluation& e, const char* name) const {
    const int k = h.Find(name);
    std::vector<float> out;
    for (const auto& r : e.results) out.push_back(k >= 0 && r.evaluated[k] ? r.stats[k].max_e : 0.f);
    return out;
  }
};

Result<hierarchy::SceneEvaluation> Evaluate(Affordances& a, const Perception& p) {
  a.options.up[0] = p.up.x();
  a.options.up[1] = p.up.y();
  a.options.up[2] = p.up.z();
  return hierarchy::EvaluateScene(a.h, a.robot, p.primitives, a.options);
}

TEST(RealDataTest, MosdTablesSupportObjectsArePushableAndQualityFloorsHold) {
  AFFORD_REQUIRE_DATASET("mosd");
  Affordances a = Affordances::Make();
  double wov = 0, wov_objects = 0;
  int matched = 0, objects = 0, files = 0;
  int tables = 0, tables_support = 0, objects_checked = 0, objects_pushable = 0;
  for (const auto& file : Files("mosd")) {
    SCOPED_TRACE(file);
    auto cloud = LoadCloud(file);
    ASSERT_TRUE(cloud.ok()) << cloud.message();
    auto p = Perceive(*cloud, DefaultOptions());
    ASSERT_TRUE(p.ok()) << p.message();
    auto e = Evaluate(a, *p);
    ASSERT_TRUE(e.ok()) << e.message();
    const auto support = a.MaxE(*e, "Support");
    const auto push = a.MaxE(*e, "Push");
    const auto lift = a.MaxE(*e, "Lift");
    // Table: the primitive holding most table points (labels 1-9).
    std::map<int, int> table_votes;
    std::map<int, std::map<int, int>> object_votes;  // gt label -> primitive -> points
    std::map<int, int> object_size;
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      const int l = cloud->labels[i], k = p->primitive_of_point[i];
      if (!cloud->valid(i) || l == 0) continue;
      if (l < 10 && k >= 0) ++table_votes[k];
      if (l >= 10) {
        ++object_size[l];
        if (k >= 0) ++object_votes[l][k];
      }
    }
    ASSERT_FALSE(table_votes.empty());
    const int table = std::max_element(table_votes.begin(), table_votes.end(),
                                       [](auto& x, auto& y) { return x.second < y.second; })->first;
    const auto& tp = p->primitives[table];
    EXPECT_EQ(tp.type(), geometry::PrimitiveType::kPlane);
    EXPECT_LT(tp.up_angle, 15.0 * M_PI / 180) << "table is not horizontal";
    // Support needs Fixed (an extent > 1 m). The mOSD tables are cropped to
    // about 1 m; they leave the observed region, so their extents are lower
    // bounds (Primitive::open_extent) and Fixed is believed (FORMULAS.md).
    ++tables;
    if (support[table] > 0.5f) ++tables_support;
    EXPECT_TRUE(tp.open_extent[0] || tp.open_extent[1] || tp.open_extent[2]) << "table not seen as cropped";
    EXPECT_GT(support[table], 0.5f) << "the table has no Support";
    // Objects: some primitive mostly on the object is movable with Push or Lift.
    for (const auto& [label, votes] : object_votes) {
      if (object_size[label] < 1500) continue;  // slivers of occluded objects
      bool ok = false;
      for (const auto& [k, n] : votes) {
        if (n < 0.2 * object_size[label]) continue;
        if (push[k] > 0.5f || lift[k] > 0.5f) ok = true;
      }
      ++objects_checked;
      if (ok) ++objects_pushable;
    }
    auto s = ScoreSegmentation(*cloud, p->segment_of_point, p->primitive_of_point);
    wov += s.wov;
    wov_objects += s.wov_objects;
    matched += s.objects_matched;
    objects += s.gt_objects;
    ++files;
  }
  ASSERT_EQ(files, 16);
  std::printf("tables with Support %d/%d, objects with Push or Lift %d/%d, WOv %.3f, objects %.3f, match %d/%d\n",
              tables_support, tables, objects_pushable, objects_checked, wov / files, wov_objects / files,
              matched, objects);
  EXPECT_EQ(tables_support, tables);
  EXPECT_GE(double(objects_pushable) / objects_checked, kFloorPushable);
  EXPECT_GE(wov / files, kFloorWov);
  EXPECT_GE(wov_objects / files, kFloorWovObjects);
  EXPECT_GE(double(matched) / objects, kFloorMatch);
}

TEST(RealDataTest, PclScansGivePlausibleTables) {
  AFFORD_REQUIRE_DATASET("pcl");
  Affordances a = Affordances::Make();
  for (const auto& file : Files("pcl")) {
    SCOPED_TRACE(file);
    auto cloud = LoadCloud(file);
    ASSERT_TRUE(cloud.ok()) << cloud.message();
    auto p = Perceive(*cloud, DefaultOptions());
    ASSERT_TRUE(p.ok()) << p.message();
    ASSERT_FALSE(p->primitives.empty());
    auto e = Evaluate(a, *p);
    ASSERT_TRUE(e.ok()) << e.message();
    const auto support = a.MaxE(*e, "Support");
    const auto lean = a.MaxE(*e, "Lean");
    // The largest horizontal plane (floor or table top) supports.
    int best = -1;
    std::size_t best_n = 0;
    for (std::size_t k = 0; k < p->primitives.size(); ++k) {
      const auto& q = p->primitives[k];
      if (q.plane() && q.up_angle < 15.0 * M_PI / 180 && q.fit.inlier_count > best_n) {
        best = int(k);
        best_n = q.fit.inlier_count;
      }
    }
    ASSERT_GE(best, 0) << "no horizontal plane";
    std::printf("%s: %zu primitives, largest horizontal plane %d: extents %.2f %.2f %.2f, Support %.2f\n",
                file.c_str(), p->primitives.size(), p->primitives[best].id, p->primitives[best].box.extents[0],
                p->primitives[best].box.extents[1], p->primitives[best].box.extents[2], support[best]);
    // Support needs Fixed (an extent > 1 m, SPEC §7). The mug scan's table is
    // 0.5 m in view but runs out of the image: its extents are lower bounds.
    EXPECT_GT(support[best], 0.5f);
    // No vertical plane supports; large vertical planes (walls) lean.
    for (std::size_t k = 0; k < p->primitives.size(); ++k) {
      const auto& q = p->primitives[k];
      if (!q.plane() || q.up_angle < 75.0 * M_PI / 180) continue;
      EXPECT_LT(support[k], 0.5f);
      Eigen::Vector3d ext = q.box.extents;
      std::sort(ext.data(), ext.data() + 3);
      if (ext[1] > 1.0) {
        EXPECT_GT(lean[k], 0.5f) << "wall " << q.id << " does not lean";
      }
    }
  }
}

// S1 on a real scan: two overlapping views cut from office1 (left and right
// 70 % of the image, every 3rd pixel), the second displaced by a known pose
// error (3 cm, 2° about the vertical); ICP must bring it back.
TEST(RealDataTest, IcpRecoversAKnownPoseErrorOnARealScan) {
  AFFORD_REQUIRE_DATASET("pcl");
  auto full = LoadCloud(kShared + "/pcl/office1.pcd");
  ASSERT_TRUE(full.ok()) << full.message();
  auto view = [&](int u0, int u1) {
    Cloud c;
    for (int v = 0; v < full->height; v += 3)
      for (int u = u0; u < u1; u += 3) {
        const auto& p = full->points[std::size_t(v) * full->width + u];
        if (p.allFinite()) c.points.push_back(p);
      }
    c.width = static_cast<int>(c.points.size());
    return c;
  };
  Cloud a = view(0, full->width * 7 / 10), b = view(full->width * 3 / 10, full->width);
  ASSERT_GT(a.size(), 5000u);
  RigidPose err;
  err.R = Eigen::AngleAxisd(2.0 * M_PI / 180, Eigen::Vector3d(0, 1, 0)).toRotationMatrix();  // office1: y up
  err.t = Eigen::Vector3d(0.03, 0.0, -0.02);
  for (auto& p : b.points) p = (err * p.cast<double>()).cast<float>();
  RegistrationOptions o;
  o.icp = true;
  o.icp_max_distance = 0.1;
  o.icp_iterations = 50;
  std::vector<RigidPose> refined;
  auto m = Register({a, b}, o, &refined);
  ASSERT_TRUE(m.ok()) << m.message();
  ASSERT_EQ(refined.size(), 2u);
  const RigidPose residual = refined[1] * err;  // identity when ICP undid the error
  const double angle = Eigen::AngleAxisd(residual.R).angle() * 180 / M_PI;
  std::printf("ICP on office1: residual %.1f mm (%.3f %.3f %.3f), %.2f deg (error was 36 mm, 2 deg)\n",
              1000 * residual.t.norm(), residual.t.x(), residual.t.y(), residual.t.z(), angle);
  EXPECT_LT(residual.t.norm(), 0.01);
  EXPECT_LT(angle, 0.5);
}

// The noise-free simulated frame (../shared/data/sim, README there): the
// measured noise is ~0, so the fit tolerance drops from Kinect's 1 cm to
// 2 mm (at 1 m) and the 12 cm ball is a sphere of its true size (at 1 cm
// tolerance·range² it was a plane, and the box a 24 cm sphere); the box's
// 30 × 40 cm side face has its true extents; the pipe (radius 5 cm, lying
// along y: floor-objects.xml, euler 90 0 −20) is one cylinder of its true
// radius (the thin-cylinder pass, primitives.h).
TEST(RealDataTest, NoiseFreeSimulatedFrameGivesTrueSizes) {
  const std::string file = kShared + "/sim/floor-objects.pcd";
  if (!fs::exists(file)) GTEST_SKIP() << file << " missing";
  auto cloud = LoadCloud(file);
  ASSERT_TRUE(cloud.ok()) << cloud.message();
  auto p = Perceive(*cloud, DefaultOptions());
  ASSERT_TRUE(p.ok()) << p.message();
  int spheres = 0, pipes = 0;
  bool side_face = false;
  for (const auto& q : p->primitives) {
    if (const auto* c = q.cylinder(); c && std::abs(c->radius - 0.05) < 0.01) {
      ++pipes;
      EXPECT_GT(std::abs(c->axis.y()), std::cos(10.0 * M_PI / 180)) << c->axis.transpose();
    }
    if (const auto* s = q.sphere()) {
      ++spheres;
      EXPECT_NEAR(s->radius, 0.12, 0.01);
      EXPECT_LT((s->center - Eigen::Vector3d(1.9, 0.5, 0.12)).norm(), 0.01);
    }
    const auto* pl = q.plane();
    if (!pl || std::abs(pl->normal.z()) > 0.1 || q.inliers.size() > 5000) continue;
    // A vertical face of the box (not the wall): horizontal and vertical extent of its polygon.
    const Eigen::Vector3d h = Eigen::Vector3d::UnitZ().cross(pl->normal).normalized();
    double lo = 1e9, hi = -1e9, zlo = 1e9, zhi = -1e9;
    for (const auto& v : pl->polygon) {
      lo = std::min(lo, v.dot(h)); hi = std::max(hi, v.dot(h));
      zlo = std::min(zlo, v.z()); zhi = std::max(zhi, v.z());
    }
    if (std::abs(hi - lo - 0.30) < 0.01 && std::abs(zhi - zlo - 0.40) < 0.01) side_face = true;
  }
  EXPECT_EQ(spheres, 1);
  EXPECT_EQ(pipes, 1);
  EXPECT_TRUE(side_face);
}

// mosd-val (41 frames never tuned on): WOv over objects per category and in
// all, with the default preset, the organized preset (the default before)
// and the graph preset (docs/RESULTS.md §10, 2026-12-18). Floors: the
// measured figures less 0.03.
TEST(RealDataTest, MosdValObjectQualityFloorsPerCategory) {
  AFFORD_REQUIRE_DATASET("mosd-val");
  struct Floors {
    const char* preset;
    double all, match;
    std::map<std::string, double> category;
  };
  const Floors presets[] = {
      {"default", 0.912, 0.837,
       {{"boxes", 0.956}, {"complex", 0.869}, {"cylindric", 0.937}, {"mixed", 0.826}, {"occluded", 0.951},
        {"stacked_boxes", 0.937}}},
      {"organized", 0.823, 0.82,
       {{"boxes", 0.903}, {"complex", 0.798}, {"cylindric", 0.687}, {"mixed", 0.754}, {"occluded", 0.899},
        {"stacked_boxes", 0.926}}},
      {"graph", 0.914, 0.849,
       {{"boxes", 0.957}, {"complex", 0.853}, {"cylindric", 0.917}, {"mixed", 0.865}, {"occluded", 0.947},
        {"stacked_boxes", 0.938}}},
  };
  for (const Floors& want : presets) {
    SCOPED_TRACE(want.preset);
    auto opts = LoadPresetByName(want.preset);
    ASSERT_TRUE(opts.ok()) << opts.message();
    std::map<std::string, std::pair<double, int>> by;  // category -> (sum, files)
    double sum = 0;
    int matched = 0, objects = 0, files = 0;
    for (const auto& file : Files("mosd-val")) {
      auto cloud = LoadCloud(file);
      ASSERT_TRUE(cloud.ok()) << cloud.message();
      auto p = Perceive(*cloud, *opts);
      ASSERT_TRUE(p.ok()) << file << ": " << p.message();
      const auto s = ScoreSegmentation(*cloud, p->segment_of_point, p->primitive_of_point);
      auto& c = by[MosdCategory(fs::path(file).stem().string())];
      c.first += s.wov_objects, c.second += 1;
      sum += s.wov_objects, ++files;
      matched += s.objects_matched, objects += s.gt_objects;
    }
    ASSERT_EQ(files, 41);
    EXPECT_GE(sum / files, want.all);
    EXPECT_GE(double(matched) / objects, want.match);
    for (const auto& [category, least] : want.category) {
      ASSERT_GT(by[category].second, 0) << category;
      EXPECT_GE(by[category].first / by[category].second, least) << category;
    }
  }
}

// A laser scan stored in a z-up frame without a camera convention (room_scan2,
// unorganized): --up auto must give +z (it gave the camera's −y before).
TEST(RealDataTest, UnorganizedScanFindsZUp) {
  const std::string file = kShared + "/pcl/room_scan2.pcd";
  if (!fs::exists(file)) GTEST_SKIP() << file << " missing";
  auto cloud = LoadCloud(file);
  ASSERT_TRUE(cloud.ok()) << cloud.message();
  ASSERT_FALSE(cloud->organized());
  std::string note;
  auto p = Perceive(*cloud, DefaultOptions(), &note);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_GT(p->up.z(), std::cos(10.0 * M_PI / 180)) << p->up.transpose();
  // The graph segmentation: about one segment per surface (PCL region
  // growing, which it replaced here, made 2,622 segments of this scan).
  EXPECT_TRUE(note.empty()) << note;
  EXPECT_LT(p->segments, 100);
  // The floor is one surface: every upward-facing plane of a quarter of the
  // largest one's inliers or more that lies within 10 cm of its height is in
  // its segment and has its plane (RANSAC pieces of the one noisy floor:
  // 5.9 cm RMS, pieces split where the k-NN graph parts them).
  auto upward = [&](const geometry::Primitive& q) {
    return q.plane() && q.plane()->normal.dot(p->up) > std::cos(10.0 * M_PI / 180);
  };
  int floor = -1;
  for (std::size_t k = 0; k < p->primitives.size(); ++k)
    if (upward(p->primitives[k]) &&
        (floor < 0 || p->primitives[k].fit.inlier_count > p->primitives[floor].fit.inlier_count))
      floor = static_cast<int>(k);
  ASSERT_GE(floor, 0);
  const auto& F = p->primitives[floor];
  std::size_t floor_inliers = 0;
  for (std::size_t k = 0; k < p->primitives.size(); ++k) {
    const auto& q = p->primitives[k];
    if (!upward(q) || 4 * q.fit.inlier_count < F.fit.inlier_count ||
        std::abs(q.plane()->offset - F.plane()->offset) > 0.1)
      continue;
    EXPECT_EQ(q.fit.segment_id, F.fit.segment_id) << "plane " << q.id << " is floor in another segment";
    EXPECT_LT(std::abs(q.plane()->offset - F.plane()->offset), 1e-6) << "plane " << q.id;
    EXPECT_GT(q.plane()->normal.dot(F.plane()->normal), 1 - 1e-9) << "plane " << q.id;
    floor_inliers += q.fit.inlier_count;
  }
  EXPECT_GT(floor_inliers, 5000u);
}

// The same Kinect frame stored as one row (as mosd-val test43 and test58
// are): still a camera frame, so --up auto finds the table as it does on the
// organized frame (it took the optical axis +z before).
TEST(RealDataTest, UnorganizedCameraFrameFindsTheTableUp) {
  const std::string file = kShared + "/mosd/learn0.pcd";
  if (!fs::exists(file)) GTEST_SKIP() << file << " missing";
  auto cloud = LoadCloud(file);
  ASSERT_TRUE(cloud.ok()) << cloud.message();
  auto organized = Perceive(*cloud, DefaultOptions());
  ASSERT_TRUE(organized.ok()) << organized.message();
  Cloud flat;
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (cloud->valid(i)) flat.points.push_back(cloud->points[i]);
  flat.width = static_cast<int>(flat.points.size());
  flat.height = 1;
  auto p = Perceive(flat, DefaultOptions());
  ASSERT_TRUE(p.ok()) << p.message();
  // 5.6° apart on 2026-12-18: the mean of k-NN normals on the 5 mm grid
  // against that of integral-image normals; +z, taken before, was 127° off.
  EXPECT_GT(p->up.dot(organized->up), std::cos(10.0 * M_PI / 180)) << p->up.transpose();
}

// The same Kinect frame in its camera frame and turned into a z-up world
// frame (points rotated, no sensor pose: x forward, z up): --up auto follows
// the rotation, so the table is up in both.
TEST(RealDataTest, UpFollowsAFrameTurnedIntoAZUpWorld) {
  const std::string file = kShared + "/mosd/learn0.pcd";
  if (!fs::exists(file)) GTEST_SKIP() << file << " missing";
  auto cloud = LoadCloud(file);
  ASSERT_TRUE(cloud.ok()) << cloud.message();
  ASSERT_TRUE(cloud->organized());
  auto camera = Perceive(*cloud, DefaultOptions());
  ASSERT_TRUE(camera.ok()) << camera.message();
  EXPECT_GT(camera->up.dot(Eigen::Vector3d(0, -1, 0)), std::cos(60.0 * M_PI / 180)) << camera->up.transpose();
  Eigen::Matrix3d R;  // optical (x right, y down, z forward) → world (x forward, y left, z up)
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Cloud turned = *cloud;
  for (auto& p : turned.points) p = (R.cast<float>() * p).eval();
  auto world = Perceive(turned, DefaultOptions());
  ASSERT_TRUE(world.ok()) << world.message();
  EXPECT_GT(world->up.dot(R * camera->up), std::cos(3.0 * M_PI / 180)) << world->up.transpose();
  EXPECT_GT(world->up.z(), std::cos(60.0 * M_PI / 180)) << world->up.transpose();
}

}  // namespace
}  // namespace afford::perception
