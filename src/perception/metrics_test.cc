// Tests for the segmentation scores (EVALUATION.md) on hand-made labellings.
#include "afford/perception/metrics.h"

#include <gtest/gtest.h>

namespace afford::perception {
namespace {

struct Case {
  std::vector<std::int32_t> gt;
  std::vector<std::uint8_t> finite;
  std::vector<int> seg, prim;
  SegmentationScores Score() const { return ScoreSegmentation(gt, finite, seg, prim); }
};

// 10 table points (label 1), 6 object points (label 20), 4 object points (30), 2 NaN.
Case Base() {
  Case c;
  for (int i = 0; i < 10; ++i) c.gt.push_back(1);
  for (int i = 0; i < 6; ++i) c.gt.push_back(20);
  for (int i = 0; i < 4; ++i) c.gt.push_back(30);
  c.gt.push_back(0);
  c.gt.push_back(0);
  c.finite.assign(c.gt.size(), 1);
  c.finite[20] = c.finite[21] = 0;
  for (auto g : c.gt) c.seg.push_back(g == 0 ? -1 : g);
  c.prim = c.seg;
  return c;
}

TEST(MetricsTest, PerfectSegmentationScoresOne) {
  auto s = Base().Score();
  EXPECT_EQ(s.eval_points, 20u);
  EXPECT_EQ(s.gt_segments, 3);
  EXPECT_EQ(s.gt_objects, 2);
  EXPECT_DOUBLE_EQ(s.wov, 1.0);
  EXPECT_DOUBLE_EQ(s.wov_objects, 1.0);
  EXPECT_EQ(s.over_segmented, 0);
  EXPECT_EQ(s.under_segmented, 0);
  EXPECT_DOUBLE_EQ(s.primitive_match_rate, 1.0);
  EXPECT_DOUBLE_EQ(s.primitive_coverage, 1.0);
}

TEST(MetricsTest, MergedObjectsAreUnderSegmented) {
  Case c = Base();
  for (int i = 10; i < 20; ++i) c.seg[i] = 99;  // both objects in one segment
  auto s = c.Score();
  EXPECT_EQ(s.under_segmented, 1);
  EXPECT_EQ(s.over_segmented, 0);
  // IoU(20, merged) = 6/10, IoU(30, merged) = 4/10.
  EXPECT_NEAR(s.wov_objects, (6 * 0.6 + 4 * 0.4) / 10.0, 1e-12);
  EXPECT_NEAR(s.wov, (10 * 1.0 + 6 * 0.6 + 4 * 0.4) / 20.0, 1e-12);
}

TEST(MetricsTest, SplitAndDroppedPointsAreOverSegmented) {
  Case c = Base();
  for (int i = 0; i < 10; ++i) c.seg[i] = i < 4 ? 1 : 2;   // table split 4/6: largest 6 >= 5
  for (int i = 10; i < 16; ++i) c.seg[i] = i < 12 ? 20 : -1;  // object keeps only 2 of 6
  auto s = c.Score();
  EXPECT_EQ(s.over_segmented, 1);  // object 20 (2/6 < 0.5); the table's best covers 6/10
  EXPECT_NEAR(s.wov, (10 * 0.6 + 6 * (2.0 / 6.0) + 4 * 1.0) / 20.0, 1e-12);
}

TEST(MetricsTest, PrimitiveMatchNeedsIouHalfAndCoverageNeedsPurity) {
  Case c = Base();
  // Object 20: primitive covers 3 of its 6 points only (IoU 0.5, matched);
  // object 30: primitive also takes 4 table points (IoU 4/8 = 0.5 matched, purity 0.5).
  for (int i = 10; i < 16; ++i) c.prim[i] = i < 13 ? 5 : -1;
  for (int i = 0; i < 4; ++i) c.prim[i] = 7;
  for (int i = 16; i < 20; ++i) c.prim[i] = 7;
  auto s = c.Score();
  EXPECT_EQ(s.objects_matched, 2);
  // Covered: object 20's three points (pure primitive 5); object 30's are in impure 7.
  EXPECT_EQ(s.object_points, 10u);
  EXPECT_EQ(s.object_points_covered, 3u);
  for (int i = 10; i < 16; ++i) c.prim[i] = i < 12 ? 5 : -1;  // 2/6 < 0.5
  EXPECT_EQ(c.Score().objects_matched, 1);
}

TEST(MetricsTest, MosdCategories) {
  EXPECT_STREQ(MosdCategory("learn0"), "boxes");
  EXPECT_STREQ(MosdCategory("learn20"), "stacked_boxes");
  EXPECT_STREQ(MosdCategory("learn28"), "occluded");
  EXPECT_STREQ(MosdCategory("learn44"), "cylindric");
  EXPECT_STREQ(MosdCategory("test50"), "mixed");
  EXPECT_STREQ(MosdCategory("test60"), "complex");
  EXPECT_STREQ(MosdCategory("office1"), "");
  EXPECT_STREQ(MosdCategory("learn"), "");
}

}  // namespace
}  // namespace afford::perception
