// Wall time of one validation action (issue: ≤ 100 ms, simulation ≥ 10×
// real time). Each benchmark runs one action on a small inline world, the
// world restored after each; counters: simulated seconds per action and the
// real-time factor (simulated / wall seconds).
#include <benchmark/benchmark.h>

#include "afford/sim/actions.h"
#include "test_worlds.h"

namespace afford::sim {
namespace {

using namespace test_worlds;  // NOLINT

void RunAction(benchmark::State& state, const std::string& bodies, ActionType type, const RigidPose& X,
               const RigidPose& X2 = {}, Eigen::Vector3d axis = Eigen::Vector3d::UnitX(),
               Eigen::Vector3d center = Eigen::Vector3d::Zero()) {
  auto robot = hierarchy::LoadEmbodiment("armar3");
  auto world = World::FromXml(Wrap(bodies), "bench.xml", HandsMjcf(*robot));
  if (!world.ok()) return state.SkipWithError(world.message().c_str());
  auto runner = ActionRunner::Create(&*world, *robot);
  ActionRequest q;
  q.type = type;
  q.X_WE = X;
  q.X_WE2 = X2;
  q.axis = axis;
  q.center = center;
  double sim = 0, wall = 0;
  std::string outcome;
  for (auto _ : state) {
    auto r = runner->Run(q);
    sim += r->sim_time;
    wall += r->wall_ms / 1000;
    outcome = std::string(ToString(r->outcome));
  }
  state.counters["sim_s"] = sim / static_cast<double>(state.iterations());
  state.counters["realtime_x"] = sim / wall;
  state.SetLabel(outcome);
}

void BM_PushFreeBox(benchmark::State& s) { RunAction(s, kBoxes, ActionType::kPush, PoseAt({0.5, 0, 0.1}, X_, Z_)); }
void BM_PushFixedBox(benchmark::State& s) { RunAction(s, kBoxes, ActionType::kPush, PoseAt({0.5, 1, 0.1}, X_, Z_)); }
void BM_SupportFloor(benchmark::State& s) { RunAction(s, kBoxes, ActionType::kSupport, PoseAt({0.6, -0.6, 0}, -Z_, X_)); }
void BM_GraspHandle(benchmark::State& s) { RunAction(s, kCupboard, ActionType::kGrasp, PoseAt({0.73, 0.2, 1.0}, X_, Y_)); }
void BM_GraspCorner(benchmark::State& s) { RunAction(s, kCupboard, ActionType::kGrasp, PoseAt({0.9, 1, 0.5}, -X_, Z_)); }
void BM_LiftPipe(benchmark::State& s) { RunAction(s, kPipeAndBlock, ActionType::kLift, PoseAt({0.6, 0, 0.06}, -Z_, X_)); }
void BM_LeanLockedLeaf(benchmark::State& s) { RunAction(s, kDoor, ActionType::kLean, PoseAt({0.8, 0.5, 1.2}, X_, Z_)); }
void BM_TurnValve(benchmark::State& s) {
  RunAction(s, Valves(), ActionType::kTurn, PoseAt({0.6, 0, 1.18}, -Z_, X_), {}, -X_, {0.6, 0, 1});
}
void BM_BiTurnValve(benchmark::State& s) {
  RunAction(s, Valves(), ActionType::kBiTurn, PoseAt({0.6, 0.18, 1}, -Y_, X_), PoseAt({0.6, -0.18, 1}, Y_, X_), -X_,
            {0.6, 0, 1});
}

BENCHMARK(BM_PushFreeBox)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PushFixedBox)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SupportFloor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GraspHandle)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GraspCorner)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LiftPipe)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LeanLockedLeaf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TurnValve)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BiTurnValve)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace afford::sim

BENCHMARK_MAIN();
