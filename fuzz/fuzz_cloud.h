// fuzz_cloud.h — the PCD and PLY targets: bytes -> file -> LoadCloud, then the
// Cloud contract (cloud.h): N = width·height points, every point NaN or finite
// with |coordinate| <= kMaxCoordinate, `dropped` counts the NaN ones, colour
// and label arrays empty or of size N.
#pragma once

#include <cmath>
#include <cstdio>

#include "afford/perception/cloud.h"
#include "fuzz_target.h"

namespace afford::fuzz {

inline void FuzzCloud(const std::uint8_t* data, std::size_t size, const char* extension) {
  const std::string path = WriteTemp(data, size, extension);
  if (path.empty()) return;
  auto cloud = perception::LoadCloud(path);
  std::remove(path.c_str());
  CheckResult(cloud);
  if (!cloud.ok()) return;
  const auto& c = *cloud;
  AFFORD_FUZZ_CHECK(c.width > 0 && c.height > 0);
  AFFORD_FUZZ_CHECK(c.points.size() == static_cast<std::size_t>(c.width) * c.height);
  AFFORD_FUZZ_CHECK(c.rgb.empty() || c.rgb.size() == c.points.size());
  AFFORD_FUZZ_CHECK(c.labels.empty() || c.labels.size() == c.points.size());
  std::size_t nan = 0;
  for (const auto& p : c.points) {
    if (std::isnan(p.x()) || std::isnan(p.y()) || std::isnan(p.z())) {
      AFFORD_FUZZ_CHECK(std::isnan(p.x()) && std::isnan(p.y()) && std::isnan(p.z()));
      ++nan;
      continue;
    }
    AFFORD_FUZZ_CHECK(p.allFinite() && p.cwiseAbs().maxCoeff() <= perception::kMaxCoordinate);
  }
  AFFORD_FUZZ_CHECK(nan == c.dropped && c.dropped < c.points.size());
}

}  // namespace afford::fuzz
