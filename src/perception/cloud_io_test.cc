// Tests for cloud loading: every shared scan, every PCD encoding, PLY, poses,
// non-finite points and every kind of bad file.
#include "afford/perception/cloud.h"

#include <gtest/gtest.h>

#include "core/test_datasets.h"

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <unistd.h>

namespace afford::perception {
namespace {

namespace fs = std::filesystem;
const std::string kShared = datasets::DatasetsDir();

std::string TempDir() {
  const fs::path d = fs::temp_directory_path() / ("afford_cloud_io_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d.string();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A small organized cloud with colour, labels, one NaN and one Inf point.
Cloud SmallCloud() {
  Cloud c;
  c.width = 4;
  c.height = 3;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int i = 0; i < 12; ++i) {
    c.points.emplace_back(u(rng), u(rng), 1.0f + u(rng) * 0.5f);
    c.rgb.push_back(0x102030u + static_cast<std::uint32_t>(i));
    c.labels.push_back(i % 3 == 0 ? 0 : 20 + i);
  }
  c.points[5].setConstant(std::numeric_limits<float>::quiet_NaN());
  c.dropped = 1;
  return c;
}

TEST(CloudIoTest, LoadsEverySharedScan) {
  AFFORD_REQUIRE_DATASET("mosd");
  AFFORD_REQUIRE_DATASET("pcl");
  int n = 0;
  for (const char* sub : {"mosd", "pcl"}) {
    for (const auto& e : fs::directory_iterator(kShared + "/" + sub)) {
      if (e.path().extension() != ".pcd") continue;
      auto c = LoadCloud(e.path().string());
      ASSERT_TRUE(c.ok()) << c.message();
      ++n;
      if (e.path().filename() == "room_scan2.pcd") {  // a laser scan: one row, no holes
        EXPECT_FALSE(c->organized());
        EXPECT_EQ(c->size(), 112624u);
        EXPECT_EQ(c->finite(), c->size());
        continue;
      }
      EXPECT_EQ(c->width, 640);
      EXPECT_EQ(c->height, 480);
      EXPECT_TRUE(c->organized());
      EXPECT_TRUE(c->has_rgb());
      EXPECT_EQ(c->has_labels(), std::string(sub) == "mosd");
      EXPECT_GT(c->finite(), 100000u);
      EXPECT_GT(c->dropped, 0u);  // Kinect clouds have holes
      std::size_t nan = 0;
      for (std::size_t i = 0; i < c->size(); ++i) nan += !c->valid(i);
      EXPECT_EQ(nan, c->dropped);
    }
  }
  EXPECT_EQ(n, 20);
}

TEST(CloudIoTest, ViewpointIsAppliedAsSensorToWorld) {
  AFFORD_REQUIRE_DATASET("pcl");
  // office1 has VIEWPOINT 0 0 0 0 1 0 0: 180° about x, so y and z flip sign.
  auto c = LoadCloud(kShared + "/pcl/office1.pcd");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_NEAR(c->X_WS.R(1, 1), -1.0, 1e-9);
  EXPECT_NEAR(c->X_WS.R(2, 2), -1.0, 1e-9);
  // An explicit pose replaces the file's viewpoint.
  LoadOptions o;
  o.pose = RigidPose{};
  auto raw = LoadCloud(kShared + "/pcl/office1.pcd", o);
  ASSERT_TRUE(raw.ok());
  for (std::size_t i = 0; i < c->size(); i += 997) {
    if (!c->valid(i)) continue;
    EXPECT_FLOAT_EQ(c->points[i].y(), -raw->points[i].y());
    EXPECT_FLOAT_EQ(c->points[i].z(), -raw->points[i].z());
  }
}

TEST(CloudIoTest, RoundTripsEveryPcdEncoding) {
  const std::string dir = TempDir();
  Cloud c = SmallCloud();
  c.X_WS.t = Eigen::Vector3d(0.5, -0.25, 1.0);
  c.X_WS.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const char* enc : {"ascii", "binary", "binary_compressed"}) {
    const std::string path = dir + "/small_" + enc + ".pcd";
    ASSERT_TRUE(SavePcd(c, path, enc).ok());
    auto r = LoadCloud(path);
    ASSERT_TRUE(r.ok()) << enc << ": " << r.message();
    EXPECT_EQ(r->width, 4);
    EXPECT_EQ(r->height, 3);
    EXPECT_EQ(r->dropped, 1u);
    ASSERT_EQ(r->labels.size(), 12u);
    ASSERT_EQ(r->rgb.size(), 12u);
    EXPECT_TRUE(r->X_WS.t.isApprox(c.X_WS.t, 1e-5));
    for (int i = 0; i < 12; ++i) {
      EXPECT_EQ(r->labels[i], c.labels[i]);
      EXPECT_EQ(r->rgb[i], c.rgb[i]);
      if (i == 5) {
        EXPECT_FALSE(r->valid(i));
      } else {
        EXPECT_TRUE(r->points[i].isApprox(c.points[i], 1e-4f)) << enc << " point " << i;
      }
    }
  }
}

TEST(CloudIoTest, InfinitePointsAreDroppedAndCounted) {
  const std::string dir = TempDir();
  Cloud c = SmallCloud();
  c.points[2].x() = std::numeric_limits<float>::infinity();
  ASSERT_TRUE(SavePcd(c, dir + "/inf.pcd", "binary").ok());
  auto r = LoadCloud(dir + "/inf.pcd");
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->dropped, 2u);
  EXPECT_FALSE(r->valid(2));
  EXPECT_TRUE(std::isnan(r->points[2].y()));
}

TEST(CloudIoTest, LoadsAsciiAndBinaryPly) {
  const std::string dir = TempDir();
  WriteFile(dir + "/a.ply",
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
            "end_header\n0 0 1 255 0 0\n1 0 1 0 255 0\n0 1 1 0 0 255\nnan 0 1 1 2 3\n");
  auto a = LoadCloud(dir + "/a.ply");
  ASSERT_TRUE(a.ok()) << a.message();
  EXPECT_EQ(a->size(), 4u);
  EXPECT_FALSE(a->organized());
  EXPECT_EQ(a->dropped, 1u);
  EXPECT_FLOAT_EQ(a->points[1].x(), 1.0f);
  // Binary little-endian, xyz only.
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n";
  const float v[9] = {0, 0, 2, 1, 0, 2, 0, 1, 2};
  bin.append(reinterpret_cast<const char*>(v), sizeof v);
  WriteFile(dir + "/b.ply", bin);
  auto b = LoadCloud(dir + "/b.ply");
  ASSERT_TRUE(b.ok()) << b.message();
  EXPECT_EQ(b->size(), 3u);
  EXPECT_FLOAT_EQ(b->points[2].z(), 2.0f);
  EXPECT_FALSE(b->has_rgb());
}

// Every bad file: not ok, one line, names the file.
void ExpectError(const std::string& path, const std::string& fragment) {
  auto r = LoadCloud(path);
  ASSERT_FALSE(r.ok()) << path;
  EXPECT_NE(r.message().find(path), std::string::npos) << r.message();
  EXPECT_NE(r.message().find(fragment), std::string::npos) << r.message();
  EXPECT_EQ(r.message().find('\n'), std::string::npos) << r.message();
}

TEST(CloudIoTest, ReportsBadFiles) {
  const std::string dir = TempDir();
  ExpectError(dir + "/missing.pcd", "cannot open");
  WriteFile(dir + "/empty.pcd", "");
  ExpectError(dir + "/empty.pcd", "empty file");
  WriteFile(dir + "/garbage.pcd", "this is not a point cloud\n\x01\x02\x03");
  ExpectError(dir + "/garbage.pcd", "PCD");
  WriteFile(dir + "/zero.pcd",
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
  ExpectError(dir + "/zero.pcd", "");
  WriteFile(dir + "/noxyz.pcd",
            "VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 2\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2\n3 4\n");
  ExpectError(dir + "/noxyz.pcd", "x/y/z");
  WriteFile(dir + "/allnan.pcd",
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\nnan nan nan\nnan nan nan\n");
  ExpectError(dir + "/allnan.pcd", "no finite points");
  WriteFile(dir + "/cloud.xyz", "0 0 0\n");
  ExpectError(dir + "/cloud.xyz", "unknown extension");
  ExpectError(dir, "cannot open");
  // Truncated binary and binary_compressed: cut a valid file in half.
  Cloud c = SmallCloud();
  for (const char* enc : {"binary", "binary_compressed"}) {
    const std::string full = dir + "/full_" + enc + ".pcd";
    ASSERT_TRUE(SavePcd(c, full, enc).ok());
    std::ifstream in(full, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string cut = dir + "/cut_" + enc + ".pcd";
    WriteFile(cut, bytes.substr(0, bytes.size() - 60));
    ExpectError(cut, "");
  }
  // Truncated header.
  WriteFile(dir + "/header.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4");
  ExpectError(dir + "/header.pcd", "");
  // Malformed PLY.
  WriteFile(dir + "/bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n");
  ExpectError(dir + "/bad.ply", "");
}

TEST(CloudIoTest, ParsesPoses) {
  auto p = ParsePose("1 2 3 1 0 0 0");
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(p->R.isIdentity());
  EXPECT_EQ(p->t, Eigen::Vector3d(1, 2, 3));
  auto q = ParsePose("0,0,0, 0,1,0,0");
  ASSERT_TRUE(q.ok());
  EXPECT_NEAR(q->R(1, 1), -1, 1e-12);
  auto m = ParsePose("1 0 0 5  0 1 0 6  0 0 1 7  0 0 0 1");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->t, Eigen::Vector3d(5, 6, 7));
  EXPECT_FALSE(ParsePose("1 2 3").ok());
  EXPECT_FALSE(ParsePose("0 0 0 0 0 0 0").ok());
  EXPECT_FALSE(ParsePose("1 2 x 1 0 0 0").ok());
  EXPECT_FALSE(ParsePose("2 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1").ok());
}

}  // namespace
}  // namespace afford::perception
