// fuzz_primitives.cc — the primitives JSON reader (io::ParsePrimitives,
// afford.primitives/1): an error of one line, or one name per primitive.
#include "afford/io/primitives_json.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto scene = afford::io::ParsePrimitives(afford::fuzz::Text(data, size), "fuzz.json");
  afford::fuzz::CheckResult(scene);
  if (scene.ok()) AFFORD_FUZZ_CHECK(scene->names.size() == scene->primitives.size());
  return 0;
}
