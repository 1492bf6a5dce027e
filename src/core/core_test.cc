// Tests for the core layer: the data directory, the version, and the dataset
// skip used by the integration tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "afford/core/data_dir.h"
#include "afford/core/version.h"
#include "core/test_datasets.h"

namespace afford {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("afford_core_test_" + std::to_string(::getpid()) + "_" + name)).string();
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
