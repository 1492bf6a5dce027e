// The perception pipeline on simulated frames (issue 8, "done when"; issue 10,
// thin cylinders): on the clear-path world it finds the floor with Support,
// the pipe as a cylinder of its true radius, and the fixed box's faces as
// planes; on the walkman world the horizontal pipe T1, in one head view and
// in all head views registered; on the valve world the spoked wheel as one
// round plane (issue 9, thin planar assemblies). Primitives are matched to
// world bodies through the frame's labels (majority of the input points each
// primitive covers); expected radii and axes come from the world file's geoms.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "afford/hierarchy/engine.h"
#include "afford/perception/metrics.h"
#include "afford/perception/pipeline.h"
#include "afford/perception/registration.h"
#include "afford/sim/camera.h"

namespace afford::sim {
namespace {

struct Simulated {
  World world;
  perception::Cloud cloud;
  perception::Perception per;
  std::vector<int> label_of_primitive;  // majority label of its points
};

// One head view ("" = every head view, registered as src/evaluation/kitchen.cc
// does: perception::Register, 2 cm voxel grid, region segmentation, up = z).
Simulated Perceive(const char* world_name, const char* view,
                   perception::SegmentationMethod registered = perception::SegmentationMethod::kRegion) {
  auto w = World::Load(std::string(AFFORD_DATA_DIR) + "/worlds/" + world_name + ".xml");
  EXPECT_TRUE(w.ok()) << w.message();
  CaptureRequest q;
  q.view = view;
  q.camera_options.seed = 1;
  q.camera_options.threads = 1;
  auto views = CaptureViews(*w, q);
  EXPECT_TRUE(views.ok()) << views.message();
  std::vector<perception::Cloud> clouds;
  for (auto& v : *views) clouds.push_back(std::move(v.cloud));
  auto cloud = perception::Register(std::move(clouds), {});
  EXPECT_TRUE(cloud.ok()) << cloud.message();
  auto opts = perception::DefaultOptions();
  if (!cloud->organized()) {
    opts.preprocess.voxel_leaf = 0.02;
    opts.segmentation.method = registered;
    opts.up = Eigen::Vector3d::UnitZ();
  }
  opts.threads = 1;
  auto per = perception::Perceive(*cloud, opts);
  EXPECT_TRUE(per.ok()) << per.message();
  Simulated s{std::move(*w), std::move(*cloud), std::move(*per), {}};
  std::vector<std::map<int, int>> votes(s.per.primitives.size());
  for (std::size_t i = 0; i < s.cloud.size(); ++i)
    if (int p = s.per.primitive_of_point[i]; p >= 0) ++votes[p][s.cloud.labels[i]];
  for (const auto& v : votes) {
    int best = 0, n = 0;
    for (auto [label, count] : v)
      if (count > n) best = label, n = count;
    s.label_of_primitive.push_back(best);
  }
  return s;
}

// A cylinder (or capsule: a pipe the hands can hold) geom of the world: its
// label, radius and world axis.
struct TrueCylinder {
  int label = 0;
  double radius = 0;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
};

TrueCylinder FindCylinder(const World& w, const char* geom) {
  const mjModel* m = w.model();
  const int g = mj_name2id(m, mjOBJ_GEOM, geom);
  EXPECT_GE(g, 0) << "no geom " << geom;
  if (g < 0) return {};
  EXPECT_TRUE(m->geom_type[g] == mjGEOM_CYLINDER || m->geom_type[g] == mjGEOM_CAPSULE) << geom;
  const mjtNum* R = w.data()->geom_xmat + 9 * g;  // row-major; z axis = third column
  return {w.GeomLabel(g), m->geom_size[3 * g], Eigen::Vector3d(R[2], R[5], R[8]).normalized()};
}

// The pipe's cylinders: the one closest in radius must be within 20 % of the
// true radius and within 10° of its axis. Prints what covers the pipe when none is.
void ExpectPipeCylinder(const Simulated& s, const TrueCylinder& t) {
  const geometry::Cylinder* best = nullptr;
  std::string seen;
  for (std::size_t k = 0; k < s.per.primitives.size(); ++k) {
    if (s.label_of_primitive[k] != t.label) continue;
    const auto& p = s.per.primitives[k];
    seen += " " + std::string(p.plane() ? "plane" : p.cylinder() ? "cylinder" : "sphere") + "(" +
            std::to_string(p.inliers.size()) + ")";
    if (const auto* c = p.cylinder(); c && (!best || std::abs(c->radius - t.radius) < std::abs(best->radius - t.radius)))
      best = c;
  }
  ASSERT_NE(best, nullptr) << "no cylinder on the pipe's points; there:" << seen;
  EXPECT_LT(std::abs(best->radius - t.radius), 0.2 * t.radius)
      << "radius " << best->radius << " (true " << t.radius << "); there:" << seen;
  const double angle = std::acos(std::min(1.0, std::abs(best->axis.dot(t.axis)))) * 180 / M_PI;
  EXPECT_LT(angle, 10.0) << "axis off by " << angle << " deg; there:" << seen;
}

TEST(SimPerceptionTest, ClearPathFloorPipeAndBox) {
  Simulated s = Perceive("clear-path", "head_center");
  const int floor = 1, box = s.world.bodies()[s.world.BodyId("fixed_box")].label;
  int floor_primitive = -1;
  bool box_top = false, box_side = false;
  for (std::size_t k = 0; k < s.per.primitives.size(); ++k) {
    const auto& p = s.per.primitives[k];
    if (const auto* plane = p.plane()) {
      double up = plane->normal.dot(Eigen::Vector3d::UnitZ());
      if (s.label_of_primitive[k] == floor && up > 0.98) floor_primitive = int(k);
      if (s.label_of_primitive[k] == box && up > 0.98) box_top = true;
      if (s.label_of_primitive[k] == box && std::abs(up) < 0.2) box_side = true;
    }
  }
  ASSERT_GE(floor_primitive, 0) << "no floor plane among " << s.per.primitives.size() << " primitives";
  EXPECT_TRUE(box_top) << "the fixed box's top is not a plane";
  EXPECT_TRUE(box_side) << "no side face of the fixed box is a plane";

  // Support on the floor (ARMAR-III).
  auto h = hierarchy::Hierarchy::LoadDefault();
  auto robot = hierarchy::LoadEmbodiment("armar3");
  ASSERT_TRUE(h.ok() && robot.ok());
  hierarchy::EvaluationOptions eo;
  eo.only = {"Support"};
  eo.bimanual = false;
  eo.threads = 1;
  std::vector<geometry::Primitive> floor_only = {s.per.primitives[floor_primitive]};
  auto eval = hierarchy::EvaluateScene(*h, *robot, floor_only, eo);
  ASSERT_TRUE(eval.ok()) << eval.message();
  EXPECT_GT(eval->results[0].stats[h->Find("Support")].above_half, 0u);

  ExpectPipeCylinder(s, FindCylinder(s.world, "pipe_tube"));
}

// Registered multi-view scenes (every head view, known poses): the graph
// segmentation and region growing, scored against the world's body labels
// (WOv over every labelled point, floor and walls included). Floors: the
// graph's WOv measured on 2026-12-18 less 0.03 (walkman: on 2026-12-22, after
// its bench and blocks; RESULTS §10); region's is
// printed beside it. Region is better only on the kitchen, where convexity
// joins the worktop to the fronts below it (one carcass, several bodies).
TEST(SimPerceptionTest, GraphSegmentationOfRegisteredScenesHoldsItsFloors) {
  const std::map<std::string, double> floor = {
      {"clear-path", 0.932}, {"walkman", 0.531}, {"kitchen", 0.578}, {"door", 0.504}, {"valve", 0.952}};
  double sum[2] = {0, 0};
  for (const auto& [world, least] : floor) {
    SCOPED_TRACE(world);
    double wov[2];
    int under[2], segments[2];
    for (int m = 0; m < 2; ++m) {
      Simulated s = Perceive(world.c_str(), "", m ? perception::SegmentationMethod::kGraph
                                          : perception::SegmentationMethod::kRegion);
      auto sc = perception::ScoreSegmentation(s.cloud, s.per.segment_of_point, s.per.primitive_of_point);
      wov[m] = sc.wov, under[m] = sc.under_segmented, segments[m] = s.per.segments;
    }
    std::printf("%s: region WOv %.3f (%d segments, %d under), graph WOv %.3f (%d segments, %d under)\n",
                world.c_str(), wov[0], segments[0], under[0], wov[1], segments[1], under[1]);
    EXPECT_GE(wov[1], least);
    EXPECT_LT(segments[1], segments[0]);
    sum[0] += wov[0], sum[1] += wov[1];
  }
  EXPECT_GT(sum[1], sum[0]);
}

TEST(SimPerceptionTest, WalkmanPipeOneView) {
  Simulated s = Perceive("walkman", "head_front");
  ExpectPipeCylinder(s, FindCylinder(s.world, "T1_tube"));
}

TEST(SimPerceptionTest, WalkmanPipeRegisteredViews) {
  Simulated s = Perceive("walkman", "");
  ASSERT_FALSE(s.cloud.organized());
  ExpectPipeCylinder(s, FindCylinder(s.world, "T1_tube"));
}

// The pipe rests on two stands (DECISIONS 29). In the registered cloud of the
// four views region growing cuts it into some thirty small segments and joins
// part of it to a stand; the thin-cylinder pass finds it, accepted because its
// inliers wrap 136° around the axis (a plane fits its 2 cm voxel centroids
// only 1.37× worse than the cylinder, under thin_plane_ratio).
TEST(SimPerceptionTest, ClearPathPipeRegisteredViews) {
  Simulated s = Perceive("clear-path", "");
  ExpectPipeCylinder(s, FindCylinder(s.world, "pipe_tube"));
}

// The bundled valve's spoked wheel (issue 9, thesis §7.3.1): rim capsules,
// spokes and hub break into segments too small for a primitive in the
// registered cloud; the thin-planes pass makes them one plane whose hull is
// the wheel's disc: round (circularity), centred on the wheel's axis, of its
// outer radius, standing off the wall.
TEST(SimPerceptionTest, ValveSpokedWheelIsOneRoundPlane) {
  Simulated s = Perceive("valve", "");
  const mjModel* m = s.world.model();
  const int body = mj_name2id(m, mjOBJ_BODY, "valve_wheel");
  ASSERT_GE(body, 0);
  const Eigen::Vector3d centre(s.world.data()->xpos[3 * body], s.world.data()->xpos[3 * body + 1],
                               s.world.data()->xpos[3 * body + 2]);
  // Outer radius: the farthest capsule end from the wheel's centre, plus its radius.
  double radius = 0;
  int label = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || m->geom_type[g] != mjGEOM_CAPSULE) continue;
    label = s.world.GeomLabel(g);
    const mjtNum* R = s.world.data()->geom_xmat + 9 * g;
    const Eigen::Vector3d c(s.world.data()->geom_xpos[3 * g], s.world.data()->geom_xpos[3 * g + 1],
                            s.world.data()->geom_xpos[3 * g + 2]);
    const Eigen::Vector3d z(R[2], R[5], R[8]);
    for (double sign : {-1.0, 1.0})
      radius = std::max(radius, (c + sign * m->geom_size[3 * g + 1] * z - centre).norm() + m->geom_size[3 * g]);
  }
  std::vector<std::size_t> wheel;
  for (std::size_t k = 0; k < s.per.primitives.size(); ++k)
    if (s.label_of_primitive[k] == label) wheel.push_back(k);
  ASSERT_EQ(wheel.size(), 1u) << "primitives on the wheel's points";
  const geometry::Primitive& p = s.per.primitives[wheel[0]];
  const geometry::Plane* plane = p.plane();
  ASSERT_NE(plane, nullptr);
  EXPECT_GT(std::abs(plane->normal.x()), std::cos(10 * M_PI / 180)) << "normal along the wheel's axis (x)";
  EXPECT_GT(p.circularity, 0.9);
  EXPECT_LT((p.box.center - centre).norm(), 0.03) << p.box.center.transpose();
  EXPECT_NEAR(std::sqrt(p.frame.area / M_PI), radius, 0.03) << "circle of the hull's area";
  // Off the wall's face by more than 10 cm, on the wheel's front.
  const int wall = mj_name2id(m, mjOBJ_GEOM, "wall_slab");
  ASSERT_GE(wall, 0);
  const double x = plane->offset / plane->normal.x();
  EXPECT_LT(x, s.world.data()->geom_xpos[3 * wall] - m->geom_size[3 * wall] - 0.1);
  EXPECT_NEAR(x, centre.x(), 0.03);
  std::printf("wheel plane: x %.3f, centre (%.3f %.3f %.3f), radius %.3f (true %.3f), circularity %.2f\n", x,
              p.box.center.x(), p.box.center.y(), p.box.center.z(), std::sqrt(p.frame.area / M_PI), radius,
              p.circularity);
}

}  // namespace
}  // namespace afford::sim
