// Wall time of one OAC program (program.h): pick-and-place of a box on a
// table (approach, close, lift 10 cm, 15 cm aside, put down, release,
// retreat) and a two-hand valve turn of 90° in the bundled valve world. The
// world is restored after each run (keep_effect = false); counters: simulated
// seconds and steps per program and the real-time factor.
#include <benchmark/benchmark.h>

#include "afford/sim/program.h"
#include "test_worlds.h"

namespace afford::sim {
namespace {

using namespace test_worlds;  // NOLINT

Phase Make(PhaseType type, double distance = 0, Direction d = Direction::kGrasp) {
  Phase p;
  p.type = type;
  p.distance = distance;
  p.direction = d;
  return p;
}

void RunProgram(benchmark::State& state, Result<World> world, const ProgramRequest& q) {
  if (!world.ok()) return state.SkipWithError(world.message().c_str());
  auto robot = hierarchy::LoadEmbodiment("armar3");
  auto runner = ProgramRunner::Create(&*world, *robot);
  if (!runner.ok()) return state.SkipWithError(runner.message().c_str());
  double sim = 0, wall = 0, steps = 0;
  bool completed = true;
  for (auto _ : state) {
    auto r = runner->Run(q);
    if (!r.ok()) return state.SkipWithError(r.message().c_str());
    sim += r->sim_time;
    steps += r->steps;
    wall += r->wall_ms / 1000;
    completed = completed && r->completed;
  }
  state.counters["sim_s"] = sim / static_cast<double>(state.iterations());
  state.counters["steps"] = steps / static_cast<double>(state.iterations());
  state.counters["realtime_x"] = sim / wall;
  state.SetLabel(completed ? "completed" : "failed");
}

void BM_PickAndPlaceBox(benchmark::State& state) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  const std::string table = R"(
  <body name="table" pos="0.6 0 0.25"><geom type="box" size="0.3 0.4 0.25"/></body>
  <body name="box" pos="0.6 0 0.54"><freejoint/><geom type="box" size="0.03 0.05 0.04" mass="0.5"/></body>)";
  ProgramRequest q;
  q.poses = {PoseAt({0.6, 0, 0.58}, -Z_, X_)};
  q.phases = {Make(PhaseType::kApproach),
              Make(PhaseType::kClose),
              Make(PhaseType::kMove, 0.1, Direction::kUp),
              Make(PhaseType::kMove, 0.15, Direction::kAside),
              Make(PhaseType::kMove, 0.1, Direction::kDown),
              Make(PhaseType::kRelease),
              Make(PhaseType::kRetreat, 0.1)};
  q.center = {0.6, 0, 0.54};
  q.keep_effect = false;
  RunProgram(state, World::FromXml(Wrap(table), "bench.xml", HandsMjcf(*robot)), q);
}

void BM_BiTurnValve(benchmark::State& state) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  const Eigen::Vector3d c(0.76, 0, 1.1);  // valve_wheel in valve.xml; rim radius 0.18, tube 0.014
  ProgramRequest q;
  q.poses = {PoseAt(c + 0.194 * Y_, -Y_, X_), PoseAt(c - 0.194 * Y_, Y_, X_)};
  q.axis = -X_;
  q.center = c;
  Phase turn = Make(PhaseType::kRotate);
  turn.angle = M_PI / 2;
  turn.force = 60;
  q.phases = {Make(PhaseType::kApproach), Make(PhaseType::kClose), turn, Make(PhaseType::kRelease),
              Make(PhaseType::kRetreat)};
  q.keep_effect = false;
  RunProgram(state, World::Load(std::string(AFFORD_DATA_DIR) + "/worlds/valve.xml", HandsMjcf(*robot)), q);
}

BENCHMARK(BM_PickAndPlaceBox)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BiTurnValve)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace afford::sim

BENCHMARK_MAIN();
