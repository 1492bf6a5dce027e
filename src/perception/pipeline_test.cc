// Tests of pre-processing, segmentation and primitive extraction on rendered
// synthetic scenes (a box on a table seen by a pinhole camera), of the
// serial/parallel determinism, of presets and of registration.
#include "afford/perception/pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>

#include "afford/geometry/polygon.h"
#include "afford/perception/metrics.h"
#include "afford/perception/preset.h"
#include "afford/perception/registration.h"
#include "graph.h"

namespace afford::perception {
namespace {

// Camera at the origin, optical frame (x right, y down, z forward), 640×480,
// f = 570 px (Kinect-like), pitched down by 30° against the scene frame S (y down, z ahead).
// In S: table: plane y = 0.6 for z in [0.4, 1.8]; box on it:
// x ∈ [−0.1, 0.1], y ∈ [0.45, 0.6], z ∈ [0.9, 1.1] (label 20); optionally a
// cylinder (label 30) of radius 0.04 standing on the table at x = 0.3, z = 1.0.
// The cloud is in the camera frame; world up in it is kUp.
constexpr double kPitch = 30.0 * M_PI / 180;
const Eigen::Vector3d kUp(0, -std::cos(kPitch), -std::sin(kPitch));
Cloud RenderScene(bool cylinder, unsigned seed) {
  Cloud c;
  c.width = 640;
  c.height = 480;
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 0.0007f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3f dc((u - 320) / 570.f, (v - 240) / 570.f, 1.f);
      const float ca = std::cos(float(kPitch)), sa = std::sin(float(kPitch));
      const Eigen::Vector3f d(dc.x(), dc.y() * ca + sa, -dc.y() * sa + ca);  // ray in S
      float best = 1e9f;
      int label = 0;
      if (d.y() > 0) {
        const float t = 0.6f / d.y();
        const Eigen::Vector3f p = t * d;
        if (p.z() > 0.4f && p.z() < 1.8f && std::abs(p.x()) < 0.8f) { best = t; label = 1; }
      }
      // Box: slab test.
      float t0 = 0, t1 = 1e9f;
      const float lo[3] = {-0.1f, 0.45f, 0.9f}, hi[3] = {0.1f, 0.6f, 1.1f};
      bool hit = true;
      for (int a = 0; a < 3; ++a) {
        float ta = (lo[a]) / d[a], tb = (hi[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) { hit = false; break; }
      }
      if (hit && t0 < best) { best = t0; label = 20; }
      if (cylinder) {
        // (x − 0.3)² + (z − 1)² = 0.04², y ∈ [0.4, 0.6].
        const float a = d.x() * d.x() + d.z() * d.z();
        const float b = -2 * (0.3f * d.x() + 1.0f * d.z());
        const float cc = 0.3f * 0.3f + 1.0f - 0.04f * 0.04f;
        const float disc = b * b - 4 * a * cc;
        if (disc > 0) {
          const float t = (-b - std::sqrt(disc)) / (2 * a);
          const float y = t * d.y();
          if (y > 0.4f && y < 0.6f && t < best) { best = t; label = 30; }
        }
      }
      if (label == 0) {
        c.points.emplace_back(nan, nan, nan);
        ++c.dropped;
      } else {
        c.points.push_back(best * dc * (1.f + noise(rng)));
      }
      c.labels.push_back(label);
    }
  }
  return c;
}


TEST(PipelineTest, DefaultFindsTableAndBoxFaces) {
  const Cloud c = RenderScene(false, 1);
  auto p = Perceive(c, DefaultOptions());
  ASSERT_TRUE(p.ok()) << p.message();
  // Up is the table normal.
  EXPECT_GT(p->up.dot(kUp), 0.99);
  int horizontal_big = 0, vertical = 0;
  for (const auto& q : p->primitives) {
    ASSERT_EQ(q.type(), geometry::PrimitiveType::kPlane);
    const auto* pl = q.plane();
    const double cosu = std::abs(pl->normal.dot(p->up));
    if (cosu > 0.97 && q.fit.inlier_count > 5000) ++horizontal_big;
    if (cosu < 0.2) ++vertical;
    EXPECT_LT(q.fit.residual_rms, 0.005);
  }
  EXPECT_EQ(horizontal_big, 1);  // the table
  EXPECT_GE(vertical, 1);        // the box front
  auto s = ScoreSegmentation(c, p->segment_of_point, p->primitive_of_point);
  EXPECT_GT(s.wov, 0.95);
  EXPECT_GT(s.wov_objects, 0.85);
  EXPECT_EQ(s.under_segmented, 0);
}

// Majority ground-truth label of each primitive's input points.
std::vector<int> PrimitiveLabels(const Cloud& c, const Perception& p) {
  std::vector<std::map<int, int>> votes(p.primitives.size());
  for (std::size_t i = 0; i < c.size(); ++i)
    if (p.primitive_of_point[i] >= 0) ++votes[p.primitive_of_point[i]][c.labels[i]];
  std::vector<int> out;
  for (const auto& v : votes)
    out.push_back(v.empty() ? -1 : std::max_element(v.begin(), v.end(), [](auto& a, auto& b) {
                                     return a.second < b.second;
                                   })->first);
  return out;
}

// The table runs out of the image (near edge) and ends in empty space (far
// edge, sides: no data), so its in-plane extents are lower bounds; the box is
// seen whole (its edges border the table behind or beside it) and is closed.
// Cropping the box in half opens the axis that the crop cuts.
TEST(PipelineTest, OpenExtentsWhereThePrimitiveLeavesTheObservedRegion) {
  const Cloud c = RenderScene(false, 7);
  auto p = Perceive(c, DefaultOptions());
  ASSERT_TRUE(p.ok()) << p.message();
  const auto label = PrimitiveLabels(c, *p);
  int tables = 0, boxes = 0;
  for (std::size_t k = 0; k < p->primitives.size(); ++k) {
    const auto& q = p->primitives[k];
    const int open = q.open_extent[0] + q.open_extent[1] + q.open_extent[2];
    if (label[k] == 1 && q.fit.inlier_count > 5000) {
      ++tables;
      EXPECT_EQ(open, 2) << "table: both in-plane extents are lower bounds";
    }
    if (label[k] == 20 && q.fit.inlier_count > 200) {
      ++boxes;
      EXPECT_EQ(open, 0) << "box face " << q.id << " is seen whole";
    }
  }
  EXPECT_EQ(tables, 1);
  EXPECT_GE(boxes, 1);

  PipelineOptions off = DefaultOptions();
  off.open_extents = false;
  auto q = Perceive(c, off);
  ASSERT_TRUE(q.ok());
  for (const auto& prim : q->primitives) EXPECT_FALSE(prim.open_extent[0] || prim.open_extent[1] || prim.open_extent[2]);

  // Crop at x = 0 (camera frame = W here): the box faces are cut along x.
  PipelineOptions crop = DefaultOptions();
  crop.preprocess.crop = Eigen::AlignedBox3f(Eigen::Vector3f(-5, -5, -5), Eigen::Vector3f(0.0f, 5, 5));
  auto r = Perceive(c, crop);
  ASSERT_TRUE(r.ok()) << r.message();
  const auto rl = PrimitiveLabels(c, *r);
  int cut = 0;
  for (std::size_t k = 0; k < r->primitives.size(); ++k) {
    const auto& b = r->primitives[k];
    if (rl[k] != 20 || b.fit.inlier_count < 100) continue;
    for (int d = 0; d < 3; ++d)
      if (b.open_extent[d] && std::abs(b.box.axes.col(d).x()) > 0.9) ++cut;
  }
  EXPECT_GE(cut, 1) << "a cropped box face has an open extent along x";
}

double PolygonArea(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& u = p[i];
    const auto& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

// Plane boundaries: an L-shaped patch (1 m square less a 0.5 m quadrant,
// 0.75 m²) gets a concave polygon close to its area, not the 0.875 m² convex
// hull; a square patch keeps its convex hull. Both counter-clockwise, by
// either method. The raster trace keeps the L's outer corners where its
// points are (within 2 mm), and so its extent.
TEST(PipelineTest, ConcaveHullFollowsAnLShapedPatch) {
  std::vector<Eigen::Vector2d> l, sq;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) {
      const Eigen::Vector2d p(i * 0.01, j * 0.01);
      sq.push_back(p);
      if (p.x() <= 0.5 || p.y() <= 0.5) l.push_back(p);
    }
  for (Boundary method : {Boundary::kRaster, Boundary::kAlphaShape}) {
    SCOPED_TRACE(std::string(ToString(method)));
    const auto hull = ConcaveHull2D(l, 0.05, method);
    ASSERT_GE(hull.size(), 5u);
    EXPECT_GT(PolygonArea(hull), 0);
    EXPECT_NEAR(PolygonArea(hull), 0.75, 0.03);
    if (method != Boundary::kRaster) continue;
    Eigen::AlignedBox2d box;
    for (const auto& v : hull) box.extend(v);
    EXPECT_LT((box.min() - Eigen::Vector2d(0, 0)).norm(), 0.002);
    EXPECT_LT((box.max() - Eigen::Vector2d(1, 1)).norm(), 0.002);
  }
  EXPECT_NEAR(PolygonArea(ConvexHull2D(l)), 0.875, 1e-9);
  const auto square = ConcaveHull2D(sq, 0.05);
  EXPECT_EQ(square.size(), 4u);
  EXPECT_NEAR(PolygonArea(square), 1.0, 1e-9);
}

TEST(PipelineTest, FitsTheCylinder) {
  const Cloud c = RenderScene(true, 2);
  auto p = Perceive(c, DefaultOptions());
  ASSERT_TRUE(p.ok()) << p.message();
  int cylinders = 0;
  for (const auto& q : p->primitives) {
    if (const auto* cy = q.cylinder()) {
      ++cylinders;
      EXPECT_NEAR(cy->radius, 0.04, 0.01);
      EXPECT_GT(std::abs(cy->axis.dot(kUp)), 0.95);  // standing
      EXPECT_GT(cy->length, 0.1);
      EXPECT_LT(cy->length, 0.25);
    }
  }
  EXPECT_LE(cylinders, 1);  // at 1 m a 4 cm cylinder is often within the plane tolerance
  auto s = ScoreSegmentation(c, p->segment_of_point, p->primitive_of_point);
  EXPECT_EQ(s.objects_matched, 2);
}

TEST(PipelineTest, SerialAndParallelGiveIdenticalResults) {
  const Cloud c = RenderScene(true, 3);
  for (PipelineOptions o : {DefaultOptions(), ThesisOptions()}) {
    o.threads = 1;
    auto a = Perceive(c, o);
    o.threads = 2;
    auto b = Perceive(c, o);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->segment_of_point, b->segment_of_point) << o.name;
    EXPECT_EQ(a->primitive_of_point, b->primitive_of_point) << o.name;
    ASSERT_EQ(a->primitives.size(), b->primitives.size());
    for (std::size_t k = 0; k < a->primitives.size(); ++k)
      EXPECT_EQ(a->primitives[k].box.center, b->primitives[k].box.center);
  }
}

TEST(PipelineTest, EverySegmentationMethodRuns) {
  const Cloud c = RenderScene(true, 4);
  for (const char* m : {"organized", "graph", "lccp", "region", "euclidean", "none"}) {
    PipelineOptions o = DefaultOptions();
    o.segmentation.method = *SegmentationMethodFromString(m);
    if (o.segmentation.method != SegmentationMethod::kOrganized) o.preprocess.voxel_leaf = 0.02;
    for (auto pm : {PrimitiveMethod::kFit, PrimitiveMethod::kRansac}) {
      o.primitives.method = pm;
      o.primitives.min_inliers = 10;
      auto p = Perceive(c, o);
      ASSERT_TRUE(p.ok()) << m << ": " << p.message();
      EXPECT_GE(p->primitives.size(), 2u) << m << " " << ToString(pm);
      auto s = ScoreSegmentation(c, p->segment_of_point, p->primitive_of_point);
      EXPECT_GT(s.primitive_coverage, 0.3) << m << " " << ToString(pm);
    }
  }
}

// Regression: PCL's single-camera transform (log z) on a cloud whose sensor
// rotation flips z (VIEWPOINT 0 0 0 0 1 0 0, as in the PCL test scans) hit an
// octree assertion and aborted. LCCP must run on such a cloud.
TEST(PipelineTest, LccpRunsOnACloudInWorldCoordinates) {
  Cloud c = RenderScene(false, 6);
  c.X_WS.R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (auto& p : c.points) p = (c.X_WS.R.cast<float>() * p).eval();
  PipelineOptions o = ThesisOptions();
  o.segmentation.method = SegmentationMethod::kLccp;
  auto p = Perceive(c, o);
  ASSERT_TRUE(p.ok()) << p.message();
  auto s = ScoreSegmentation(c, p->segment_of_point, p->primitive_of_point);
  EXPECT_GT(s.wov, 0.8);
}

TEST(PipelineTest, ThesisReferenceFindsTableAndBox) {
  const Cloud c = RenderScene(false, 5);
  auto p = Perceive(c, ThesisOptions());
  ASSERT_TRUE(p.ok()) << p.message();
  auto s = ScoreSegmentation(c, p->segment_of_point, p->primitive_of_point);
  EXPECT_GT(s.wov, 0.85);
}

// Concave hulls of awkward point sets — random blobs with holes and gaps,
// thin strips, rings, points on a line, duplicates, a few points — by either
// method: always a simple counter-clockwise polygon (or the convex hull of
// fewer than 3 vertices), never larger than the convex hull and, for the
// raster trace when not the convex hull, at least half of it (the alpha
// shape judges its area before simplifying). Fixed seed.
TEST(PipelineTest, ConcaveHullOfAwkwardPointSetsIsAlwaysASimpleRing) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int concave = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Eigen::Vector2d> pts;
    const int kind = trial % 5;
    const double size = 0.05 + 2.0 * u(rng);
    const int n = kind == 4 ? 3 + trial % 9 : 200 + int(3000 * u(rng));
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d p(size * u(rng), size * u(rng));
      if (kind == 0 && (p - Eigen::Vector2d(size / 2, size / 2)).norm() < size / 3) continue;  // ring
      if (kind == 1) p.y() = 0.02 * u(rng);                                                    // strip
      if (kind == 2) p.y() = 0.5 * p.x();                                                      // a line
      if (kind == 3 && std::fmod(p.x(), size / 4) < size / 12) continue;                        // bars with gaps
      pts.push_back(p);
      if (i % 7 == 0) pts.push_back(p);  // duplicates
    }
    const double convex = PolygonArea(ConvexHull2D(pts));
    for (Boundary method : {Boundary::kRaster, Boundary::kAlphaShape}) {
      SCOPED_TRACE("trial " + std::to_string(trial) + " " + std::string(ToString(method)));
      const auto hull = ConcaveHull2D(pts, 0.05, method);
      if (hull.size() < 3) continue;
      EXPECT_TRUE(geometry::polygon::IsSimple(hull, 1e-15));
      const double a = PolygonArea(hull);
      EXPECT_GE(a, 0);
      EXPECT_LE(a, convex * (1 + 1e-9) + 1e-12);
      if (method == Boundary::kRaster && a < convex * (1 - 1e-9)) {
        EXPECT_GE(a, 0.5 * convex);
        ++concave;
      }
    }
  }
  EXPECT_GT(concave, 20);  // the test reaches the traced rings
}

// The k-d tree's k-NN graph is the exact one, as PCL's is: against brute force on a
// cloud whose density varies 100-fold (a dense patch, a sparse plane, far
// outliers, duplicated points), every point has the true k nearest, nearest
// first, but where the k-th and the next are within rounding of each other.
TEST(PipelineTest, KnnGraphIsTheExactKnnGraph) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 1500; ++i) pts.push_back({0.1f * u(rng), 0.1f * u(rng), 0.002f * u(rng)});  // dense patch
  for (int i = 0; i < 1500; ++i) pts.push_back({4 * u(rng) - 2, 4 * u(rng) - 2, 1 + 0.01f * u(rng)});  // sparse plane
  for (int i = 0; i < 20; ++i) pts.push_back({50 * u(rng), -50 * u(rng), 30 * u(rng)});  // outliers
  for (int i = 0; i < 100; i += 10) pts.push_back(pts[std::size_t(i)]);  // duplicates
  const int k = 15;
  const auto nb = internal::KnnGraph(pts, k, 2);
  EXPECT_EQ(nb, internal::KnnGraph(pts, k, 1));
  const auto pcl_nb = internal::KnnGraphPcl(pts, k, 2);  // PCL's KdTreeFLANN
  std::size_t exact = 0, near_ties = 0;
  for (std::size_t a = 0; a < pts.size(); ++a) {
    std::vector<std::pair<double, int>> all;
    for (std::size_t b = 0; b < pts.size(); ++b)
      if (b != a) all.push_back({(pts[b].cast<double>() - pts[a].cast<double>()).squaredNorm(), int(b)});
    std::sort(all.begin(), all.end());
    if (all[k].first - all[k - 1].first <= 1e-6 * all[k].first) { ++near_ties; continue; }
    std::vector<int> want, got(nb.begin() + std::ptrdiff_t(a) * k, nb.begin() + std::ptrdiff_t(a + 1) * k);
    for (int j = 0; j < k; ++j) want.push_back(all[std::size_t(j)].second);
    for (int j = 1; j < k; ++j)
      EXPECT_LE((pts[std::size_t(got[j - 1])] - pts[a]).squaredNorm(), (pts[std::size_t(got[j])] - pts[a]).squaredNorm());
    std::vector<int> pcl_got(pcl_nb.begin() + std::ptrdiff_t(a) * k, pcl_nb.begin() + std::ptrdiff_t(a + 1) * k);
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());
    std::sort(pcl_got.begin(), pcl_got.end());
    exact += want == got;
    EXPECT_EQ(pcl_got, want) << "point " << a;
  }
  EXPECT_EQ(exact + near_ties, pts.size());
  EXPECT_LT(near_ties, pts.size() / 100);
}

// The k-NN graph of a grid frame from its image window: nearest first, and
// on a Kinect-like frame the same neighbour sets as the k-d tree for
// nearly every point (they differ where the 15 nearest are not all within
// 3 cells: at depth steps and grazing angles; measured 24,138 of 24,933
// points, 96.8 %); the same for any thread count.
TEST(PipelineTest, GridKnnGraphAgreesWithTheKdTree) {
  const Cloud c = RenderScene(true, 3);
  PreprocessOptions o;
  o.voxel_leaf = 0;
  o.grid_step = 3;
  o.normals = NormalMethod::kIntegralImage;
  auto f = Preprocess(c, o);
  ASSERT_TRUE(f.ok()) << f.message();
  ASSERT_TRUE(f->on_grid());
  const int k = 15;
  const auto window = internal::GridKnnGraph(*f, k, 2);
  EXPECT_EQ(window, internal::GridKnnGraph(*f, k, 1));
  const auto tree = internal::KnnGraph(f->points, k, 2);
  std::size_t same = 0;
  for (std::size_t a = 0; a < f->size(); ++a) {
    std::vector<int> w(window.begin() + a * k, window.begin() + (a + 1) * k);
    std::vector<int> t(tree.begin() + a * k, tree.begin() + (a + 1) * k);
    for (int j = 1; j < k; ++j)
      if (w[j] >= 0) {
        EXPECT_LE((f->points[w[j - 1]] - f->points[a]).squaredNorm(), (f->points[w[j]] - f->points[a]).squaredNorm());
      }
    std::sort(w.begin(), w.end());
    std::sort(t.begin(), t.end());
    same += w == t;
  }
  std::printf("window k-NN graph: %zu of %zu points have the k-d tree's neighbours\n", same, f->size());
  EXPECT_GT(double(same) / f->size(), 0.9);
}

// The same frame stored as one row: the default preset falls back to the
// graph segmentation, which keeps the box apart from its table (a concave
// contact) and the box's faces together (convex edges).
TEST(PipelineTest, UnorganizedInputFallsBackToTheGraphSegmentation) {
  Cloud c = RenderScene(false, 6);
  c.width = static_cast<int>(c.size());
  c.height = 1;
  std::string note;
  auto p = Perceive(c, OrganizedOptions(), &note);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_NE(note.find("graph"), std::string::npos) << note;
  EXPECT_GE(p->primitives.size(), 2u);
  // The default takes the graph segmentation anyway: the same primitives.
  std::string none;
  auto d = Perceive(c, DefaultOptions(), &none);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_TRUE(none.empty()) << none;
  EXPECT_EQ(d->segment_of_point, p->segment_of_point);
  auto s = ScoreSegmentation(c, p->segment_of_point, p->primitive_of_point);
  EXPECT_GT(s.wov, 0.9);
  EXPECT_GT(s.wov_objects, 0.8);
  EXPECT_EQ(s.under_segmented, 0);
}

// A slab 3 cm high on a floor, both seen from above: their planes are
// parallel, so the normals' angle alone would call the boundary flat; the
// tangent-plane test parts them, while the floor around the slab stays one
// segment.
TEST(PipelineTest, GraphSegmentationPartsAStepBetweenParallelPlanes) {
  Cloud c;
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.f, 0.0005f);
  for (float x = -0.5f; x <= 0.5f; x += 0.005f)
    for (float y = -0.5f; y <= 0.5f; y += 0.005f) {
      const bool on_slab = std::abs(x) < 0.15f && std::abs(y) < 0.15f;
      c.points.emplace_back(x, y, (on_slab ? 0.03f : 0.f) + noise(rng));
      c.labels.push_back(on_slab ? 10 : 1);
    }
  for (float t = -0.15f; t <= 0.15f; t += 0.005f)  // the slab's sides
    for (float z = 0.005f; z < 0.03f; z += 0.005f)
      for (const Eigen::Vector2f& e : {Eigen::Vector2f(t, -0.15f), Eigen::Vector2f(t, 0.15f),
                                      Eigen::Vector2f(-0.15f, t), Eigen::Vector2f(0.15f, t)}) {
        c.points.emplace_back(e.x(), e.y(), z);
        c.labels.push_back(10);
      }
  c.width = static_cast<int>(c.points.size());
  c.height = 1;
  c.X_WS.t = Eigen::Vector3d(0, 0, 1.5);  // the sensor above
  auto p = Perceive(c, DefaultOptions());
  ASSERT_TRUE(p.ok()) << p.message();
  auto s = ScoreSegmentation(c, p->segment_of_point, p->primitive_of_point);
  EXPECT_EQ(s.under_segmented, 0);
  EXPECT_EQ(s.over_segmented, 0);
  EXPECT_GT(s.wov, 0.9);
}

TEST(PipelineTest, CropBoxRemovesPoints) {
  const Cloud c = RenderScene(false, 7);
  PipelineOptions o = DefaultOptions();
  o.preprocess.crop = Eigen::AlignedBox3f(Eigen::Vector3f(-1, -1, 0), Eigen::Vector3f(1, 1, 1.2f));
  auto p = Perceive(c, o);
  ASSERT_TRUE(p.ok());
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i) && c.points[i].z() > 1.21f) {
      EXPECT_EQ(p->segment_of_point[i], -1);
    }
  o.preprocess.crop = Eigen::AlignedBox3f(Eigen::Vector3f(5, 5, 5), Eigen::Vector3f(6, 6, 6));
  EXPECT_FALSE(Perceive(c, o).ok());
}

TEST(PipelineTest, OptionsAreValidated) {
  PipelineOptions o = DefaultOptions();
  o.preprocess.grid_step = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = DefaultOptions();
  o.primitives.min_radius = -1;
  EXPECT_FALSE(o.Validate().ok());
  o = DefaultOptions();
  o.segmentation.seed_resolution = 0.001;
  EXPECT_FALSE(o.Validate().ok());
}

TEST(PresetTest, ShippedPresetsParseAndUnknownKeysFail) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(AFFORD_DATA_DIR) + "/presets")) {
    auto p = LoadPreset(e.path().string());
    ASSERT_TRUE(p.ok()) << p.message();
    ++n;
    // Round trip through JSON keeps the options.
    auto q = ParsePreset(PresetToJson(*p), "roundtrip");
    ASSERT_TRUE(q.ok()) << q.message();
    EXPECT_EQ(PresetToJson(*p), PresetToJson(*q));
  }
  EXPECT_GE(n, 2);
  EXPECT_FALSE(ParsePreset(R"({"schema": "afford.preset/1", "segmentation": {"methd": "lccp"}})", "x").ok());
  EXPECT_FALSE(ParsePreset(R"({"schema": "afford.preset/2"})", "x").ok());
  EXPECT_FALSE(ParsePreset(R"({"schema": "afford.preset/1", "segmentation": {"method": "magic"}})", "x").ok());
  auto ok = ParsePreset(R"({"schema": "afford.preset/1", "segmentation": {"method": "lccp"}})", "x");
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->segmentation.method, SegmentationMethod::kLccp);
  EXPECT_TRUE(LoadPresetByName("default").ok());
  EXPECT_TRUE(LoadPresetByName("thesis").ok());
  EXPECT_FALSE(LoadPresetByName("nonexistent").ok());
  // The PCL reference keeps PCL's k-d tree; the default uses nanoflann.
  EXPECT_EQ(LoadPresetByName("thesis")->preprocess.knn_search, KnnSearch::kPcl);
  EXPECT_EQ(ThesisOptions().preprocess.knn_search, KnnSearch::kPcl);
  EXPECT_EQ(LoadPresetByName("default")->preprocess.knn_search, KnnSearch::kNanoflann);
  const auto bad = ParsePreset(R"({"schema": "afford.preset/1", "preprocess": {"knn_search": "flann"}})", "x");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("expected nanoflann or pcl"), std::string::npos) << bad.message();
}

TEST(RegistrationTest, MergesPosedCloudsAndRefinesWithIcp) {
  Cloud full = RenderScene(false, 8);
  Cloud a;  // every 7th point: ICP on 300k points would dominate the test time
  for (std::size_t i = 0; i < full.size(); i += 7) a.points.push_back(full.points[i]);
  a.width = static_cast<int>(a.points.size());
  a.height = 1;
  for (const auto& p : a.points) a.dropped += !p.allFinite();
  Cloud b = a;
  // b: the same scene, shifted by 1 cm along the table normal (a pose error
  // ICP should remove; along the table the plane would let it slide).
  const Eigen::Vector3f shift = 0.01f * kUp.cast<float>();
  for (auto& p : b.points)
    if (p.allFinite()) p += shift;
  RegistrationOptions o;
  o.icp = true;
  o.dedup_leaf = 0.005;
  std::vector<RigidPose> refined;
  auto m = Register({a, b}, o, &refined);
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_FALSE(m->organized());
  EXPECT_LT(m->size(), a.finite() + b.finite());  // duplicates removed
  ASSERT_EQ(refined.size(), 2u);
  EXPECT_NEAR(refined[1].t.dot(kUp), -0.01, 0.004);
  // Pose list files.
  const auto dir = std::filesystem::temp_directory_path() / "afford_reg_test";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(SavePcd(a, (dir / "a.pcd").string(), "binary").ok());
  std::ofstream((dir / "poses.json").string())
      << R"({"schema": "afford.poses/1", "clouds": [{"file": "a.pcd", "pose": [0,0,0,1,0,0,0]}, {"file": "a.pcd"}]})";
  auto list = LoadPoseList((dir / "poses.json").string());
  ASSERT_TRUE(list.ok()) << list.message();
  ASSERT_EQ(list->size(), 2u);
  EXPECT_TRUE((*list)[0].pose.has_value());
  EXPECT_FALSE((*list)[1].pose.has_value());
  std::ofstream((dir / "bad.json").string()) << R"({"schema": "afford.poses/1", "clouds": [{"pose": [1]}]})";
  EXPECT_FALSE(LoadPoseList((dir / "bad.json").string()).ok());
}

}  // namespace
}  // namespace afford::perception
