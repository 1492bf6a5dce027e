// Throughput of the hierarchy evaluation (Google Benchmark).
//
//   build/bench/hierarchy_benchmark
//
// BM_Unimanual/N: the complete unimanual hierarchy (P0 + A0–A2, ten affordance
// nodes) including grasp-volume extents, on a staircase sampled to N poses,
// on one thread. Counters: poses/s and pose-affordance evaluations/s
// (poses × 10 / s), and bytes per sample (sampling + extents + fields).
// BM_Bimanual/{valve,board}: the complete hierarchy with the pair stage at
// full pair resolution (every contact, every rotation), one thread.
#include <benchmark/benchmark.h>

#include "afford/hierarchy/engine.h"
#include "afford/hierarchy/bench_scenes.h"

namespace afford {
namespace {

struct Scene {
  std::vector<geometry::Primitive> prims;
  std::vector<sampling::Sampling> samplings;
  std::size_t poses = 0;
};

Scene MakeStaircase(std::size_t n) {
  Scene s;
  s.prims = bench::Staircase(n);
  for (const auto& p : s.prims) {
    s.samplings.push_back(*sampling::Sample(p, {}));
    s.poses += s.samplings.back().size();
  }
  return s;
}

std::size_t BytesPerSample(const hierarchy::PrimitiveEvaluation& r, const sampling::Sampling& s) {
  std::size_t bytes = s.MemoryBytes() + 4 * r.extents.vxs.size() * sizeof(float);
  for (const auto& f : r.fields) bytes += 2 * f.size() * sizeof(float);
  return s.size() ? bytes / s.size() : 0;
}

void BM_Unimanual(benchmark::State& state) {
  const Scene scene = MakeStaircase(std::size_t(state.range(0)));
  auto h = *hierarchy::Hierarchy::LoadDefault();
  auto robot = *hierarchy::LoadEmbodiment("armar3");
  hierarchy::EvaluationOptions o;
  o.bimanual = false;
  o.threads = 1;
  auto ev = std::move(*hierarchy::Evaluator::Create(h, robot, o));
  std::size_t bytes = 0;
  double extents_ms = 0, uni_ms = 0;
  // Steady state: result buffers are reused between evaluations.
  std::vector<hierarchy::PrimitiveEvaluation> results(scene.prims.size());
  for (std::size_t i = 0; i < scene.prims.size(); ++i)  // warm-up: allocate once
    ev.EvaluateInto(scene.prims[i], scene.samplings[i], nullptr, &results[i]);
  for (auto _ : state) {
    for (std::size_t i = 0; i < scene.prims.size(); ++i) {
      auto& r = results[i];
      ev.EvaluateInto(scene.prims[i], scene.samplings[i], nullptr, &r);
      benchmark::DoNotOptimize(r.stats.data());
      if (i == 0) bytes = BytesPerSample(r, scene.samplings[i]);
      extents_ms += r.extents_ms;
      uni_ms += r.unimanual_ms;
    }
  }
  state.counters["extents_share"] = extents_ms / (extents_ms + uni_ms);
  const double n = double(scene.poses) * double(state.iterations());
  state.counters["poses"] = double(scene.poses);
  state.counters["poses/s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["evals/s"] = benchmark::Counter(10 * n, benchmark::Counter::kIsRate);
  state.counters["bytes/sample"] = double(bytes);
}
BENCHMARK(BM_Unimanual)->Arg(100000)->Arg(1000000)->Arg(3281200)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Bimanual(benchmark::State& state) {
  const geometry::Primitive p = state.range(0) == 0 ? bench::Valve() : bench::Board();
  const auto s = *sampling::Sample(p, {});
  auto h = *hierarchy::Hierarchy::LoadDefault();
  auto robot = *hierarchy::LoadEmbodiment("armar3");
  hierarchy::EvaluationOptions o;
  o.threads = 1;
  o.pair_rotation_stride = 1;
  o.pair_step = 0;
  o.max_pairs = std::size_t(1) << 40;  // full resolution: no thinning
  auto ev = std::move(*hierarchy::Evaluator::Create(h, robot, o));
  std::size_t pairs = 0;
  hierarchy::PrimitiveEvaluation r;
  ev.EvaluateInto(p, s, nullptr, &r);  // warm-up
  for (auto _ : state) {
    ev.EvaluateInto(p, s, nullptr, &r);
    pairs = r.pairs_evaluated;
    benchmark::DoNotOptimize(r.stats.data());
  }
  state.SetLabel(state.range(0) == 0 ? "valve" : "board");
  state.counters["poses"] = double(s.size());
  state.counters["pairs"] = double(pairs);
  state.counters["pairs/s"] = benchmark::Counter(double(pairs) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Bimanual)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace afford

BENCHMARK_MAIN();
