// afford run SCENARIO — the autonomous strategies of thesis §7.3 in a
// simulated world (afford::strategy::Run; docs/STRATEGIES.md): perceive,
// detect, choose from the belief, validate, act, perceive again. Prints one
// line per decision; writes OUT/report.json, OUT/memory.db, OUT/topview.svg.
#include <cstdio>
#include <string>

#include "afford/strategy/strategy.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

int Run(int argc, char** argv) {
  std::vector<std::string> scenario;
  strategy::RunOptions o;
  long seed = 1, attempts = o.max_attempts, threads = 0;
  cli::Parser p("afford run",
                "Runs an autonomous strategy in a simulated world: valve (bi-turn the valve 90 degrees),\n"
                "clear-path (validate and remove the movable obstacles in front of the robot), door\n"
                "(validate Lean on both leaves), kitchen (pull open a drawer and a cupboard door),\n"
                "walkman (remove what blocks the valve, then bi-turn it; or --pilot FILE). Every pose\n"
                "comes from the fused belief. Prints one line per decision and writes OUT/report.json\n"
                "(afford.run/1), OUT/memory.db (the memory; replaced) and OUT/topview.svg.");
  p.Positional("SCENARIO", "valve, clear-path, door, kitchen or walkman", &scenario, 1);
  p.Option("--world", "W", "MJCF file or bundled world (default: the scenario's own)", &o.world);
  p.Option("--robot", "R", "robot name or file (default: armar3; walkman for walkman)", &o.robot);
  p.Integer("--seed", "N", "camera noise seed (default 1)", &seed);
  p.Option("--pilot", "FILE", "walkman: run this pilot script (afford.pilot-script/1) instead", &o.pilot);
  p.Repeated("--oacs", "PATH", "extra OAC files or folders (afford.oac/1)", &o.oacs);
  p.Integer("--max-attempts", "N", "executed OACs at most (default 25)", &attempts);
  p.Integer("--threads", "N", "capture and perception threads, 0 = all cores (default 0)", &threads);
  p.Option("--out", "DIR", "output folder (created)", &o.out, true);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (scenario.size() != 1) return cli::Fail("run: expected one SCENARIO (see afford run --help)");
  if (seed < 0) return cli::Fail("run: --seed: expected >= 0");
  o.scenario = scenario.front();
  o.seed = static_cast<std::uint64_t>(seed);
  o.max_attempts = static_cast<int>(attempts);
  o.threads = static_cast<int>(threads);
  o.print = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  auto r = strategy::Run(o);
  if (!r) return cli::Fail("run: " + r.message());
  const auto& t = r->time;
  std::printf("time (ms): perception %.0f | detection %.0f | proposal %.0f | physics %.0f | total %.0f\n",
              t.perception_ms, t.detection_ms, t.proposal_ms, t.physics_ms, t.total_ms);
  std::printf("wrote %s/report.json, %s/memory.db, %s/topview.svg\n", o.out.c_str(), o.out.c_str(), o.out.c_str());
  return 0;  // the run completed; whether it reached its goal is in the report (and the last line)
}

}  // namespace afford::cmd
