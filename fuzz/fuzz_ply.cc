// fuzz_ply.cc — the PLY reader (perception::LoadCloud on a .ply file).
#include "fuzz_cloud.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  afford::fuzz::FuzzCloud(data, size, ".ply");
  return 0;
}
