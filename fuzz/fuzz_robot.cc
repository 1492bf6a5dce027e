// fuzz_robot.cc — the robot JSON reader (ParseEmbodiment, afford.robot/1).
#include "afford/hierarchy/embodiment.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto robot = afford::hierarchy::ParseEmbodiment(afford::fuzz::Text(data, size), "fuzz.json");
  afford::fuzz::CheckResult(robot);
  return 0;
}
