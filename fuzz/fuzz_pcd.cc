// fuzz_pcd.cc — the PCD reader (perception::LoadCloud on a .pcd file).
#include "fuzz_cloud.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  afford::fuzz::FuzzCloud(data, size, ".pcd");
  return 0;
}
