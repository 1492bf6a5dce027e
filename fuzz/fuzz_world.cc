// fuzz_world.cc — the world loader (sim::World::FromXml, MuJoCo MJCF): an
// error of one line, or a compiled world.
#include "afford/sim/world.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto world = afford::sim::World::FromXml(afford::fuzz::Text(data, size), "fuzz.xml");
  afford::fuzz::CheckResult(world);
  return 0;
}
