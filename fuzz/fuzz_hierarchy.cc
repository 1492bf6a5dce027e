// fuzz_hierarchy.cc — the hierarchy JSON reader (Hierarchy::Parse,
// afford.hierarchy/1): an error of one line, or a hierarchy.
#include "afford/hierarchy/hierarchy.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto h = afford::hierarchy::Hierarchy::Parse(afford::fuzz::Text(data, size), "fuzz.json");
  afford::fuzz::CheckResult(h);
  return 0;
}
