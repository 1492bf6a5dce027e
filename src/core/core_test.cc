// Tests for the core layer: file reading, the data directory, thread counts,
// the always-on check, and the dataset skip used by the integration tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "afford/core/check.h"
#include "afford/core/data_dir.h"
#include "afford/core/file.h"
#include "afford/core/result.h"
#include "afford/core/threads.h"
#include "afford/core/version.h"
#include "core/test_datasets.h"

namespace afford {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("afford_core_test_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(ReadFileTest, ReadsEveryByteIncludingNul) {
  const std::string path = TempPath("bytes");
  const std::string bytes("a\0b\r\nc", 6);
  std::ofstream(path, std::ios::binary) << bytes;
  auto r = ReadFile(path);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(*r, bytes);
  fs::remove(path);
}

TEST(ReadFileTest, MissingFileGivesOneLineNamingIt) {
  const std::string path = TempPath("missing");
  auto r = ReadFile(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), path + ": cannot open (No such file or directory)");
  auto w = ReadFile(path, "robot file");
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.message(), path + ": cannot open robot file");
}

TEST(DataDirTest, EnvironmentOverridesAndBuildTreeUsesSourceData) {
  ::unsetenv("AFFORD_DATA_DIR");
  EXPECT_EQ(fs::canonical(DataDir()), fs::canonical(AFFORD_DATA_DIR));  // the test binary is in the build tree
  EXPECT_TRUE(fs::exists(DataDir() + "/hierarchy/whole_body.json"));
  ::setenv("AFFORD_DATA_DIR", "/nonexistent/afford-data", 1);
  EXPECT_EQ(DataDir(), "/nonexistent/afford-data");
  ::setenv("AFFORD_DATA_DIR", "", 1);  // empty counts as unset
  EXPECT_EQ(fs::canonical(DataDir()), fs::canonical(AFFORD_DATA_DIR));
  ::unsetenv("AFFORD_DATA_DIR");
}

TEST(VersionTest, IsMajorMinorPatch) {
  const std::string v = Version();
  EXPECT_EQ(std::count(v.begin(), v.end(), '.'), 2) << v;
}

TEST(ResolveThreadsTest, PositiveIsKeptZeroMeansAllCores) {
  EXPECT_EQ(ResolveThreads(3), 3);
  EXPECT_EQ(ResolveThreads(1), 1);
  EXPECT_GE(ResolveThreads(0), 1);
  EXPECT_EQ(ResolveThreads(-2), ResolveThreads(0));
}

TEST(CheckTest, PassingCheckDoesNothing) {
  int evaluated = 0;
  AFFORD_CHECK(++evaluated == 1);
  AFFORD_CHECK_MSG(evaluated == 1, "evaluated once");
  EXPECT_EQ(evaluated, 1);
}

TEST(CheckDeathTest, FailingCheckAbortsWithOneLine) {
  const int k = 5, n = 3;
  EXPECT_DEATH(AFFORD_CHECK(k < n), "afford: internal check failed: k < n \\(.*core_test.cc:[0-9]+\\)");
  EXPECT_DEATH(AFFORD_CHECK_MSG(k < n, "index out of range"), "k < n .*: index out of range");
}

TEST(DatasetsTest, MissingDatasetNamesTheFolderAndTheFix) {
  const std::string why = datasets::MissingDataset("no-such-dataset");
  EXPECT_NE(why.find("needs dataset 'no-such-dataset'"), std::string::npos) << why;
  EXPECT_NE(why.find("AFFORD_DATASETS"), std::string::npos) << why;
  const std::string dir = TempPath("datasets");
  fs::create_directories(dir + "/empty");
  fs::create_directories(dir + "/full");
  std::ofstream(dir + "/full/a.pcd") << "x";
  ::setenv("AFFORD_DATASETS", dir.c_str(), 1);
  EXPECT_FALSE(datasets::MissingDataset("empty").empty());  // an empty folder is missing
  EXPECT_EQ(datasets::MissingDataset("full"), "");
  ::unsetenv("AFFORD_DATASETS");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace afford

// A newline inside a piece (a JSON key with "\n" in a preset, found by
// fuzz_preset) must not break the one-line message contract.
TEST(FailTest, ControlCharactersInPiecesAreEscaped) {
  const std::string key = std::string("mi\n_segment\tsize") + '\0' + "x";
  const afford::Error e = afford::Fail("p.json: segmentation: unknown key '", key, "'");
  EXPECT_EQ(e.message, "p.json: segmentation: unknown key 'mi\\n_segment\\tsize\\x00x'");
  EXPECT_EQ(afford::Fail("caf\xc3\xa9 ", 3).message, "caf\xc3\xa9 3");  // UTF-8 is kept
}
