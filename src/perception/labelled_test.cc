// Segments from given labels: each label is one segment, label 0 none,
// primitives are fitted per label, registration keeps the labels.
#include "afford/perception/labelled.h"

#include <gtest/gtest.h>

#include "afford/perception/registration.h"

namespace afford::perception {
namespace {

// An unorganized cloud of two perpendicular 0.6 m squares meeting at an edge
// (a floor, label 3, and a wall, label 7) plus stray points with label 0.
Cloud Corner() {
  Cloud c;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {
      const float u = 0.01f * i, v = 0.01f * j;
      c.points.emplace_back(u, v, 0.f);
      c.labels.push_back(3);
      c.points.emplace_back(0.f, v, 0.01f + u);
      c.labels.push_back(7);
    }
  for (int k = 0; k < 20; ++k) {
    c.points.emplace_back(1.5f + 0.01f * k, 1.5f, 1.5f);
    c.labels.push_back(0);
  }
  c.width = static_cast<int>(c.points.size());
  c.X_WS.t = Eigen::Vector3d(1.0, 1.0, 1.0);
  return c;
}

PipelineOptions Options() {
  PipelineOptions o = DefaultOptions();
  o.preprocess.voxel_leaf = 0.02;
  o.threads = 1;
  return o;
}

TEST(Labelled, OneSegmentPerLabel) {
  const Cloud c = Corner();
  auto frame = Preprocess(c, Options().preprocess);
  ASSERT_TRUE(frame.ok()) << frame.message();
  auto seg = SegmentFromLabels(*frame, c.labels);
  ASSERT_TRUE(seg.ok()) << seg.message();
  EXPECT_EQ(seg->segments, 2);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int k = frame->of_input[i];
    if (k < 0) continue;
    if (c.labels[i] == 0) {
      EXPECT_EQ(seg->segment[k], -1);
    }
  }
  const std::vector<std::int32_t> wrong(3, 1);
  EXPECT_FALSE(SegmentFromLabels(*frame, wrong).ok());
}

TEST(Labelled, PrimitivesPerLabel) {
  auto p = PerceiveFromLabels(Corner(), Options());
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_EQ(p->segments, 2);
  int planes = 0;
  for (const auto& q : p->primitives) planes += q.plane() != nullptr;
  EXPECT_GE(planes, 2);
  EXPECT_TRUE(p->up.isApprox(Eigen::Vector3d::UnitZ()));
  Cloud bare = Corner();
  bare.labels.clear();
  EXPECT_FALSE(PerceiveFromLabels(bare, Options()).ok());
}

TEST(Labelled, RegistrationKeepsLabels) {
  std::vector<Cloud> two = {Corner(), Corner()};
  for (auto& p : two[1].points) p.x() += 2.f;
  auto merged = Register(std::move(two), {});
  ASSERT_TRUE(merged.ok()) << merged.message();
  ASSERT_EQ(merged->labels.size(), merged->points.size());
  EXPECT_EQ(merged->labels.back(), 0);
}

}  // namespace
}  // namespace afford::perception
