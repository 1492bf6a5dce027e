// Malformed clouds (fuzz/regressions/pcd, fuzz/regressions/ply — copies of
// ../shared/data/robustness plus what the fuzzers found): each one loads to a
// correct cloud or fails with one line naming the file, within a bounded
// address space (RLIMIT_AS, except under sanitizers) and a hang guard
// (alarm). docs/ROBUSTNESS.md.
#include "afford/perception/cloud.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "core/test_datasets.h"

namespace afford::perception {
namespace {

namespace fs = std::filesystem;
const fs::path kCorpus = fs::path(AFFORD_DATA_DIR).parent_path() / "fuzz" / "regressions";
const fs::path kShared = fs::path(datasets::Dataset("robustness"));

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// 2 GiB of address space and 60 s: the files are at most 70 kB, so a reader
// that trusts a header claiming gigabytes fails loudly here.
void Bound() {
  if (!kSanitized) {
    rlimit r{};
    r.rlim_cur = r.rlim_max = rlim_t{2} << 30;
    ASSERT_EQ(::setrlimit(RLIMIT_AS, &r), 0);
  }
  ::alarm(60);
}

std::vector<fs::path> Files(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const auto ext = e.path().extension();
    if (ext == ".pcd" || ext == ".ply") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The contract of LoadCloud on any input.
void ExpectContract(const fs::path& f, const Result<Cloud>& c) {
  if (!c.ok()) {
    EXPECT_EQ(c.message().find('\n'), std::string::npos) << c.message();
    EXPECT_EQ(c.message().rfind(f.string(), 0), 0u) << c.message();
    EXPECT_EQ(c.message().find("bad_alloc"), std::string::npos) << c.message();
    return;
  }
  std::size_t nan = 0;
  for (const auto& p : c->points) {
    if (!c->valid(static_cast<std::size_t>(&p - c->points.data()))) {
      ++nan;
      continue;
    }
    EXPECT_LE(p.cwiseAbs().maxCoeff(), kMaxCoordinate) << f;
  }
  EXPECT_EQ(nan, c->dropped) << f;
}

TEST(CloudRobustnessTest, EveryRegressionFileLoadsOrFailsInOneLine) {
  Bound();
  std::size_t n = 0;
  for (const char* sub : {"pcd", "ply"})
    for (const auto& f : Files(kCorpus / sub)) {
      SCOPED_TRACE(f.string());
      ExpectContract(f, LoadCloud(f.string()));
      ++n;
    }
  EXPECT_GE(n, 16u);  // the 16 clouds of ../shared/data/robustness at least
}

// What each file of ../shared/data/robustness must give (README there).
TEST(CloudRobustnessTest, KnownFilesGiveTheRightAnswer) {
  Bound();
  const std::map<std::string, std::string> errors = {
      {"pcd/neg_size_ascii.pcd", "SIZE"},
      {"pcd/comp_usize0.pcd", "uncompressed size 0"},
      {"pcd/comp_1e7.pcd", "POINTS 10000000"},
      {"pcd/comp_usize_huge.pcd", "uncompressed size 3160260608"},
      {"pcd/count_huge_binary.pcd", "COUNT"},
      {"pcd/count_huge_ascii.pcd", "COUNT"},
      {"pcd/neg_points.pcd", "POINTS"},
      {"pcd/identical_3e38.pcd", "no finite points"},
      {"ply/ply_count_2e32.ply", "element"},
      {"ply/ply_count_neg.ply", "element"},
      {"ply/ply_vertex_list.ply", "list properties are not supported"},
      {"ply/ply_vertex_list_ascii.ply", "list properties are not supported"}};
  for (const auto& [name, text] : errors) {
    auto c = LoadCloud((kCorpus / name).string());
    ASSERT_FALSE(c.ok()) << name;
    EXPECT_NE(c.message().find(text), std::string::npos) << name << ": " << c.message();
  }
  auto one = LoadCloud((kCorpus / "pcd/single.pcd").string());
  ASSERT_TRUE(one.ok()) << one.message();
  EXPECT_EQ(one->size(), 1u);
  auto same = LoadCloud((kCorpus / "pcd/identical_1.pcd").string());
  ASSERT_TRUE(same.ok()) << same.message();
  EXPECT_EQ(same->size(), 50u);
  EXPECT_EQ(same->dropped, 0u);
  // The far point is invalid, not a stretch of some primitive.
  auto far = LoadCloud((kCorpus / "pcd/huge_one_point.pcd").string());
  ASSERT_TRUE(far.ok()) << far.message();
  EXPECT_EQ(far->size(), 101u);
  EXPECT_EQ(far->dropped, 1u);
  // 1000 points within ±3e38: those beyond 1e6 m are dropped, none kept far.
  auto huge = LoadCloud((kCorpus / "pcd/huge_coords.pcd").string());
  ExpectContract(kCorpus / "pcd/huge_coords.pcd", huge);
}

// The shared folder is the origin of the corpus: every file there must have
// its byte-identical copy in the repository and behave the same.
TEST(CloudRobustnessTest, SharedRobustnessFilesAreInTheCorpus) {
  AFFORD_REQUIRE_DATASET("robustness");
  Bound();
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  for (const auto& f : Files(kShared)) {
    SCOPED_TRACE(f.string());
    const fs::path copy = kCorpus / f.extension().string().substr(1) / f.filename();
    EXPECT_EQ(bytes(f), bytes(copy)) << "no identical copy at " << copy;
    ExpectContract(f, LoadCloud(f.string()));
  }
}

}  // namespace
}  // namespace afford::perception
