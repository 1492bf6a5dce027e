// The simulated depth camera on the bundled kitchen (data/worlds/kitchen.xml,
// view head_center, 640×480, noise on, one thread unless said):
//   BM_CaptureMujocoRay   every pixel through MuJoCo's mj_ray (the baseline:
//                         it tests every geom of the world per ray)
//   BM_CaptureBvh         afford's BVH ray caster (the default)
//   BM_CaptureBvhThreads  the same over rows with 2 threads
//   BM_CastBvh            ray casting alone (all 640×480 rays, no sensor
//                         model, no cloud): what the sensor model costs is
//                         BM_CaptureBvh − BM_CastBvh
//   BM_BuildScene         building the BVH for the current state
// Run: build/bench/sim_camera_benchmark --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true   (docs/RESULTS.md)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "afford/sim/camera.h"

namespace afford::sim {
namespace {

const World& Kitchen() {
  static const World w = [] {
    auto r = World::Load(std::string(AFFORD_DATA_DIR) + "/worlds/kitchen.xml");
    if (!r.ok()) {
      std::fprintf(stderr, "%s\n", r.message().c_str());
      std::exit(1);
    }
    return std::move(*r);
  }();
  return w;
}

void Run(benchmark::State& state, RayCaster caster, int threads) {
  const World& w = Kitchen();
  RigidPose X = *w.CameraPose("head_center");
  CameraOptions o;
  o.caster = caster;
  o.threads = threads;
  std::size_t points = 0;
  for (auto _ : state) {
    auto c = Capture(w, X, o);
    points = c->finite();
    benchmark::DoNotOptimize(c);
  }
  state.counters["points"] = double(points);
  state.counters["geoms"] = Scene(w).size();
}

void BM_CaptureMujocoRay(benchmark::State& s) { Run(s, RayCaster::kMujoco, 1); }
void BM_CaptureBvh(benchmark::State& s) { Run(s, RayCaster::kBvh, 1); }
void BM_CaptureBvhThreads(benchmark::State& s) { Run(s, RayCaster::kBvh, 2); }
void BM_CastBvh(benchmark::State& state) {
  const World& w = Kitchen();
  RigidPose X = *w.CameraPose("head_center");
  Scene scene(w);
  scene.SetEye(X.t);
  std::vector<Eigen::Vector3d> rays;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) rays.push_back(X.R * Eigen::Vector3d((u - 319.5) / 525, (v - 239.5) / 525, 1).normalized());
  for (auto _ : state) {
    double sum = 0;
    for (const auto& d : rays) sum += scene.Cast(X.t, d).t;
    benchmark::DoNotOptimize(sum);
  }
}
void BM_BuildScene(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(Scene(Kitchen()));
}

BENCHMARK(BM_CaptureMujocoRay)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CaptureBvh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CaptureBvhThreads)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CastBvh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildScene)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace afford::sim

BENCHMARK_MAIN();
