#include "afford/sim/camera.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

namespace afford::sim {
namespace {

using Eigen::Vector3d;

std::string WorldPath(const char* name) { return std::string(AFFORD_DATA_DIR) + "/worlds/" + name + ".xml"; }

// A camera at the origin looking along +x (optical z = world x, optical y =
// world −z), and a wall facing it at distance `d`.
RigidPose LookAlongX(const Vector3d& at = Vector3d::Zero()) {
  RigidPose X;
  X.R.col(0) = Vector3d(0, -1, 0);
  X.R.col(1) = Vector3d(0, 0, -1);
  X.R.col(2) = Vector3d(1, 0, 0);
  X.t = at;
  return X;
}

World WallAt(double d, const std::string& extra = "") {
  std::string xml = "<mujoco><compiler autolimits='true'/><worldbody><site name='robot_base'/>"
                    "<geom name='wall' type='plane' size='0 0 0.1' pos='" + std::to_string(d) +
                    " 0 0' zaxis='-1 0 0'/>" + extra + "</worldbody></mujoco>";
  auto w = World::FromXml(xml, "wall.xml");
  EXPECT_TRUE(w.ok()) << w.message();
  return std::move(*w);
}

double DepthOf(const perception::Cloud& c, std::size_t i) {
  return (c.X_WS.inverse() * c.points[i].cast<double>()).z();
}

TEST(CameraTest, BvhAgreesWithMujocoRayInEveryBundledWorld) {
  for (const char* name : {"kitchen", "valve", "clear-path", "walkman", "door"}) {
    auto w = World::Load(WorldPath(name));
    ASSERT_TRUE(w.ok()) << w.message();
    Scene scene(*w);
    for (const std::string& view : w->HeadViews()) {
      RigidPose X = *w->CameraPose(view);
      // The camera's own scene casts from its eye; the shared one from any point.
      Scene eyed(*w);
      eyed.SetEye(X.t);
      int differ = 0, rays = 0;
      for (int v = 0; v < 480; v += 6)
        for (int u = 0; u < 640; u += 6, ++rays) {
          Vector3d d = X.R * Vector3d((u - 319.5) / 525, (v - 239.5) / 525, 1).normalized();
          RayHit b = scene.CastMujoco(X.t, d);
          for (const RayHit& a : {scene.Cast(X.t, d), eyed.Cast(X.t, d)}) {
            bool same = a.geom == b.geom || (a.geom >= 0 && b.geom >= 0 && std::abs(a.t - b.t) < 1e-9);
            if (!same || (a.geom >= 0 && std::abs(a.t - b.t) > 1e-7)) ++differ;
          }
        }
      EXPECT_EQ(differ, 0) << name << "/" << view << ": " << differ << " of " << 2 * rays << " casts differ";
    }
  }
}

TEST(CameraTest, NoiseOffGivesExactDepth) {
  World w = WallAt(2.0);
  CameraOptions o;
  o.noise = false;
  auto c = Capture(w, LookAlongX(), o);
  ASSERT_TRUE(c.ok()) << c.message();
  ASSERT_EQ(c->width, 640);
  ASSERT_EQ(c->height, 480);
  EXPECT_EQ(c->dropped, 0u);
  double worst = 0;
  for (std::size_t i = 0; i < c->size(); ++i) worst = std::max(worst, std::abs(DepthOf(*c, i) - 2.0));
  EXPECT_LT(worst, 1e-6);
  // Pixel (u, v) sees the wall point ((u − cx)/fx·z, (v − cy)/fy·z) in the optical frame.
  Vector3d p = c->X_WS.inverse() * c->points[100 * 640 + 600].cast<double>();
  EXPECT_NEAR(p.x(), (600 - 319.5) / 525 * 2, 1e-6);
  EXPECT_NEAR(p.y(), (100 - 239.5) / 525 * 2, 1e-6);
}

// σ of depth on a flat wall, Gaussian part only (quantisation off), against
// σ_z = 1.425e-3·z². The sample standard deviation of n normals has relative
// standard error 1/√(2(n−1)); the tolerance is 4 of them.
TEST(CameraTest, DepthNoiseGrowsWithTheSquareOfDepth) {
  for (double z : {1.0, 2.0, 3.0, 3.8}) {
    World w = WallAt(z);
    CameraOptions o;
    o.disparity_step = 0;
    o.seed = 7;
    auto c = Capture(w, LookAlongX(), o);
    ASSERT_TRUE(c.ok()) << c.message();
    double sum = 0, sum2 = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < c->size(); ++i) {
      if (!c->valid(i)) continue;
      double e = DepthOf(*c, i) - z;
      sum += e, sum2 += e * e, ++n;
    }
    ASSERT_GT(n, 300000u);
    double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    double expect = 1.425e-3 * z * z, tol = 4 * expect / std::sqrt(2.0 * (n - 1));
    EXPECT_NEAR(sd, expect, tol) << "z = " << z;
    EXPECT_NEAR(mean, 0, 4 * expect / std::sqrt(double(n))) << "z = " << z;
  }
}

TEST(CameraTest, DepthIsQuantisedToTheDisparityStep) {
  // A tilted wall spans many depths; without Gaussian noise every depth is
  // fx·b / (k · 1/8 px) for an integer k and within half a step of the truth.
  World w = WallAt(6, "<geom type='box' size='0.01 3 3' pos='2.5 0 0' euler='0 0 30'/>");
  CameraOptions o;
  o.sigma_coeff = 0;
  auto exact_o = o;
  exact_o.noise = false;
  auto c = Capture(w, LookAlongX(), o), exact = Capture(w, LookAlongX(), exact_o);
  ASSERT_TRUE(c.ok() && exact.ok());
  const double k = 525 * 0.075;
  std::set<long> steps;
  int checked = 0;
  for (std::size_t i = 0; i < c->size(); ++i) {
    if (!c->valid(i)) continue;
    double z = DepthOf(*c, i), zt = DepthOf(*exact, i);
    double units = k / z / 0.125;
    EXPECT_NEAR(units, std::round(units), 1e-3);
    double step = zt * zt * 0.125 / k;  // depth step at zt
    EXPECT_LE(std::abs(z - zt), 0.5 * step * 1.01 + 1e-6);
    steps.insert(std::lround(units));
    ++checked;
  }
  EXPECT_GT(checked, 100000);
  EXPECT_GT(steps.size(), 20u);
}

TEST(CameraTest, NoReturnAtGrazingIncidenceOrBeyondRange) {
  // Floor seen from 0.9 m height by a level camera: the ray below the horizon
  // by e meets the floor at 90° − e from its normal.
  auto w = World::FromXml("<mujoco><worldbody><site name='robot_base'/><geom type='plane' size='0 0 1'/>"
                          "</worldbody></mujoco>", "floor.xml");
  ASSERT_TRUE(w.ok()) << w.message();
  RigidPose X = LookAlongX({0, 0, 0.9});
  CameraOptions o;
  o.noise = false;
  o.max_range = 100;
  auto c = Capture(*w, X, o);
  ASSERT_TRUE(c.ok());
  int tested = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      Vector3d d = X.R * Vector3d((u - 319.5) / 525, (v - 239.5) / 525, 1).normalized();
      double incidence = std::acos(std::min(1.0, -d.z())) * 180 / std::numbers::pi;
      if (d.z() >= 0 || std::abs(incidence - 80) < 0.05) continue;
      ++tested;
      EXPECT_EQ(c->valid(std::size_t(v) * 640 + u), incidence < 80) << u << "," << v;
    }
  EXPECT_GT(tested, 100000);
  o.max_range = 4;  // default: depth beyond 4 m gives no return
  auto near = Capture(*w, X, o);
  for (std::size_t i = 0; i < near->size(); ++i)
    if (near->valid(i)) {
      EXPECT_LE(DepthOf(*near, i), 4.0 + 1e-9);
    }
  EXPECT_LT(near->finite(), c->finite());
}

TEST(CameraTest, FramesAreReproduciblePerSeedAndThreadCount) {
  auto w = World::Load(WorldPath("kitchen"));
  ASSERT_TRUE(w.ok()) << w.message();
  RigidPose X = *w->CameraPose("head_center");
  CameraOptions o;
  o.seed = 3;
  auto a = Capture(*w, X, o);
  o.threads = 2;
  auto b = Capture(*w, X, o);
  o.seed = 4;
  auto c = Capture(*w, X, o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_GT(a->finite(), 100000u);
  std::size_t same_ab = 0, differ_ac = 0;
  for (std::size_t i = 0; i < a->size(); ++i) {
    if (!a->valid(i)) continue;
    same_ab += a->points[i] == b->points[i];
    differ_ac += a->points[i] != c->points[i];
  }
  EXPECT_EQ(same_ab, a->finite());
  EXPECT_EQ(a->labels, b->labels);
  // Another seed, other noise (where σ is below the quantisation step, many
  // points still round to the same disparity).
  EXPECT_GT(differ_ac, a->finite() / 4);
}

TEST(CameraTest, LabelsFollowSpec11AndHandsAreInvisible) {
  const std::string box = "<body name='crate' pos='3 0 0'><geom type='box' size='0.2 0.2 0.2'/></body>";
  const std::string hand = "<body name='afford_hand' pos='1.5 0 0'><geom type='box' size='0.2 0.2 0.2'/></body>";
  World w = WallAt(3.5, box);
  WorldOptions with_hand;
  with_hand.worldbody_extra = hand;
  std::string xml = "<mujoco><worldbody><site name='robot_base'/><geom name='wall' type='plane' size='0 0 0.1' "
                    "pos='3.5 0 0' zaxis='-1 0 0'/>" + box + "</worldbody></mujoco>";
  auto wh = World::FromXml(xml, "hand.xml", with_hand);
  ASSERT_TRUE(wh.ok()) << wh.message();
  CameraOptions o;
  o.noise = false;
  auto a = Capture(w, LookAlongX(), o), b = Capture(*wh, LookAlongX(), o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->labels, b->labels);
  std::set<int> seen(a->labels.begin(), a->labels.end());
  EXPECT_EQ(seen, (std::set<int>{1, 20}));  // the wall (world geom 1) and the first body
  EXPECT_EQ(a->labels[240 * 640 + 320], 20);
  EXPECT_EQ(a->labels[10 * 640 + 10], 1);
}

TEST(CameraTest, ACameraInsideAGeomIsAnError) {
  World w = WallAt(4, "<body name='crate' pos='1 0 0'><geom name='shell' type='box' size='0.2 0.2 0.2'/></body>");
  auto c = Capture(w, LookAlongX({1, 0.1, 0}));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.message().find("inside geom 'shell' of body 'crate'"), std::string::npos) << c.message();
  EXPECT_EQ(c.message().find('\n'), std::string::npos);
}

TEST(CameraTest, ViewsAndFiles) {
  auto w = World::Load(WorldPath("clear-path"));
  ASSERT_TRUE(w.ok()) << w.message();
  CaptureRequest r;
  r.view = "head_nope";
  auto bad = CaptureViews(*w, r);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("no camera 'head_nope' (head views: head_center"), std::string::npos) << bad.message();
  r.view = "";
  r.camera_options.width = 64, r.camera_options.height = 48;
  r.camera_options.fx = r.camera_options.fy = 52.5, r.camera_options.cx = 31.5, r.camera_options.cy = 23.5;
  auto views = CaptureViews(*w, r);
  ASSERT_TRUE(views.ok()) << views.message();
  EXPECT_EQ(views->size(), w->HeadViews().size());
  auto dir = (std::filesystem::temp_directory_path() / "afford_sim_capture_test").string();
  ASSERT_TRUE(WriteCapture(*w, *views, dir, true, r.camera_options).ok());
  auto back = perception::LoadCloud(dir + "/head_center.pcd");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->labels, (*views)[0].cloud.labels);
  EXPECT_TRUE(back->X_WS.R.isApprox((*views)[0].cloud.X_WS.R, 1e-6));
  EXPECT_EQ(std::filesystem::file_size(dir + "/head_center.png"),
            8u + 25 + 12 + (2 + 5 + 48 * (1 + 3 * 64) + 4) + 12);  // one stored block
  std::ifstream labels(dir + "/labels.json");
  std::string text((std::istreambuf_iterator<char>(labels)), {});
  EXPECT_NE(text.find("fixed_box/fixed_box_shell"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(CameraTest, BundledWorldNamesResolve) {
  auto p = ResolveWorldPath("kitchen", AFFORD_DATA_DIR);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_TRUE(World::Load(*p).ok());
  auto bad = ResolveWorldPath("nowhere", AFFORD_DATA_DIR);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("bundled: clear-path, door, kitchen, valve, walkman"), std::string::npos)
      << bad.message();
}

}  // namespace
}  // namespace afford::sim
