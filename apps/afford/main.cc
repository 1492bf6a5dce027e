// afford — whole-body affordances from depth data. One binary, subcommands.
#include <cstdio>
#include <cstring>
#include <string>

#include "afford/core/data_dir.h"
#include "afford/core/version.h"
#include "commands.h"

namespace {

struct Command {
  const char* name;
  const char* sub;  // second word (eval, bench, memory families) or nullptr
  int (*run)(int, char**);
  const char* summary;
};

constexpr Command kCommands[] = {
    {"detect", nullptr, afford::cmd::Detect,
     "point clouds -> primitives -> affordances, end to end"},
    {"evaluate", nullptr, afford::cmd::Evaluate,
     "evaluate the affordance hierarchy on primitives given as JSON"},
    {"eval", "segmentation", afford::cmd::EvalSegmentation,
     "score segmentation and primitives on labelled clouds"},
    {"eval", "synthetic", afford::cmd::EvalSynthetic,
     "the synthetic evidence-fusion experiments of thesis 7.1"},
    {"eval", "kitchen", afford::cmd::EvalKitchen,
     "the kitchen experiment of thesis 7.2.1: G-Prismatic validated by grasping in simulation"},
    {"memory", nullptr, afford::cmd::Memory,
     "inspect the observation memory (list, show, export, import, rebuild)"},
    {"validate-next", nullptr, afford::cmd::ValidateNext,
     "choose the next pose to validate, and say why"},
    {"bench", "perception", afford::cmd::BenchPerception,
     "per-stage perception timings against a PCL baseline"},
    {"bench", "hierarchy", afford::cmd::BenchHierarchy,
     "throughput of the affordance hierarchy evaluation"},
    {"eval", "table42", afford::cmd::EvalTable42,
     "thesis Table 4.2's sampling sizes on scenes of the same areas"},
    {"eval", "ceilings", afford::cmd::EvalCeilings,
     "the highest belief each affordance can reach, per composition"},
    {"sim", "capture", afford::cmd::SimCapture,
     "simulated depth frames of an MJCF world, labelled"},
    {"sim", "validate", afford::cmd::SimValidate,
     "run validation actions in a simulated world into the memory"},
    {"oac", "list", afford::cmd::OacList, "the OAC library (data/oacs and --oacs files)"},
    {"oac", "propose", afford::cmd::OacPropose,
     "applicable OACs per primitive with their best poses from the fused belief, and why"},
    {"oac", "run", afford::cmd::OacRun, "execute an OAC in a simulated world; the outcome becomes evidence"},
    {"oac", "pddl", afford::cmd::OacPddl, "the OAC library and a scene as a PDDL domain and problem"},
    {"oac", "stats", afford::cmd::OacStats, "attempts and successes of each OAC, from the memory"},
    {"run", nullptr, afford::cmd::Run,
     "autonomous strategies in a simulated world: perceive, validate, act (valve, clear-path, ...)"},
    {"pilot", nullptr, afford::cmd::Pilot, "serve the browser pilot interface over a simulated world"},
    {"bench", "pilot", afford::cmd::BenchPilot, "load test of the pilot server: 20 viewers and a pilot on loopback"},
};

void PrintHelp() {
  std::puts("usage: afford COMMAND [ARGS...]   (afford COMMAND --help for details)");
  std::puts("       afford --version          (version and the data directory in use)\n");
  std::puts("afford computes, for every surface and object in a scene, where a humanoid's");
  std::puts("hands or feet can support, lean, hold, lift, push, pull or turn.\n");
  std::puts("commands:");
  for (const auto& c : kCommands) {
    std::string n = c.name;
    if (c.sub) n += std::string(" ") + c.sub;
    std::printf("  %-22s %s\n", n.c_str(), c.summary);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    PrintHelp();
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("afford %s\ndata: %s\n", afford::Version(), afford::DataDir().c_str());
    return 0;
  }
  const std::string name = argv[1];
  bool family = false;
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    if (!c.sub) return c.run(argc - 1, argv + 1);
    family = true;
    if (argc >= 3 && std::strcmp(argv[2], c.sub) == 0) {
      // argv[0] for the subcommand becomes "eval synthetic" etc.
      return c.run(argc - 2, argv + 2);
    }
  }
  if (family) {
    std::fprintf(stderr, "afford: '%s' needs a subcommand:", name.c_str());
    for (const auto& c : kCommands)
      if (name == c.name && c.sub) std::fprintf(stderr, " %s", c.sub);
    std::fprintf(stderr, "\n");
    return 2;
  }
  std::fprintf(stderr, "afford: unknown command '%s' (see afford --help)\n", name.c_str());
  return 2;
}
