// fuzz_preset.cc — the perception preset reader (ParsePreset): an error of
// one line, or options that pass their own validation.
#include "afford/perception/preset.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto preset = afford::perception::ParsePreset(afford::fuzz::Text(data, size), "fuzz.json");
  afford::fuzz::CheckResult(preset);
  return 0;
}
