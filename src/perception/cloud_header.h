// cloud_header.h — internal: PCD and PLY headers checked against the file
// size before PCL's readers see the file (docs/ROBUSTNESS.md).
//
// PCL trusts its headers: a negative SIZE, a COUNT of 10^8, a compressed size
// beyond the end of the file or a PLY vertex count of 2^32 make it allocate
// gigabytes, read past a mapping or abort. These checks parse the header the
// way PCL does (keyword lines split at spaces, tabs and CRs) but strictly: each
// keyword once, in PCL's order, every number a whole token in range, and the
// bytes the header promises present in the file. A file that passes is one PCL
// reads within the file's own size. Errors are one line naming path and field:
//   "scan.pcd: PCD header: SIZE: expected 1, 2, 4 or 8 per field, got '-4'"
//   "scan.pcd: PCD header: POINTS 10000000 need 160000000 bytes, the file has 1300"
#pragma once

#include <cstdint>
#include <string>

#include "afford/core/result.h"

namespace afford::perception::internal {

// What a checked PCD header promises (PCL's readHeader would agree).
struct PcdHeader {
  std::uint64_t points = 0;      // WIDTH × HEIGHT = POINTS
  std::uint64_t point_step = 0;  // bytes per point: Σ SIZE × COUNT
  std::uint64_t width = 0, height = 1;
  enum class Data { kAscii, kBinary, kCompressed } data = Data::kAscii;
};
Result<PcdHeader> CheckPcdHeader(const std::string& path, std::uint64_t file_size);

// What a checked PLY header promises.
struct PlyHeader {
  std::uint64_t vertices = 0;  // element vertex COUNT, > 0
  bool binary = false;
};
Result<PlyHeader> CheckPlyHeader(const std::string& path, std::uint64_t file_size);

}  // namespace afford::perception::internal
