// fuzz_poses.cc — the pose list reader (LoadPoseList, afford.poses/1): an
// error of one line, or files with finite, rotation-valued poses.
#include <cmath>
#include <cstdio>

#include <Eigen/LU>  // determinant

#include "afford/perception/registration.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = afford::fuzz::WriteTemp(data, size, ".json");
  if (path.empty()) return 0;
  auto list = afford::perception::LoadPoseList(path);
  std::remove(path.c_str());
  afford::fuzz::CheckResult(list);
  if (!list.ok()) return 0;
  for (const auto& f : *list) {
    if (!f.pose) continue;
    AFFORD_FUZZ_CHECK(f.pose->R.allFinite() && f.pose->t.allFinite());
    AFFORD_FUZZ_CHECK(std::abs(f.pose->R.determinant() - 1.0) < 1e-2);
  }
  return 0;
}
