// test_datasets.h (tests only) — the real-sensor datasets that integration
// tests read, and the skip when one is missing.
//
// The datasets (mOSD, PCL's scans, ...) are not part of the repository: they
// live in $AFFORD_DATASETS, by default ../shared/data beside the checkout
// (scripts/get-data fetches mOSD and the PCL scans). A test that needs one
// starts with AFFORD_REQUIRE_DATASET("mosd"); without it the test is skipped
// with one line naming what is missing, and ctest reports it as skipped.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace afford::datasets {

// $AFFORD_DATASETS when set and not empty, else the compiled default.
inline std::string DatasetsDir() {
  if (const char* env = std::getenv("AFFORD_DATASETS"); env && *env) return env;
  return AFFORD_DATASETS_DEFAULT;
}

// DatasetsDir()/<name>.
inline std::string Dataset(const std::string& name) { return DatasetsDir() + "/" + name; }

// "" when DatasetsDir()/<name> is a folder with something in it, else the
// one-line reason.
inline std::string MissingDataset(const std::string& name) {
  std::error_code ec;
  if (std::filesystem::is_directory(Dataset(name), ec) && !std::filesystem::is_empty(Dataset(name), ec))
    return "";
  return "needs dataset '" + name + "': " + Dataset(name) +
         " is missing (set AFFORD_DATASETS, or run scripts/get-data)";
}

}  // namespace afford::datasets

// Skips the current test (GTEST_SKIP) when the dataset folder is missing.
#define AFFORD_REQUIRE_DATASET(name)                                             \
  if (const std::string afford_missing_ = ::afford::datasets::MissingDataset(name); \
      !afford_missing_.empty())                                                  \
  GTEST_SKIP() << afford_missing_
