// Micro-benchmarks of the perception stages on the bundled mOSD scene
// (data/clouds/mosd_learn33.pcd, 640×480, one thread unless said):
//   BM_Load               PCD decoding (binary_compressed)
//   BM_Preprocess         image grid + integral-image normals (default preset)
//   BM_Segment            organized segmentation
//   BM_Primitives         `fit` primitives incl. concave hulls
//   BM_OpenExtents        open-extent marking (visibility.cc)
//   BM_PerceiveDefault    the whole of S1-S3, default preset, all threads
//   BM_PerceiveThesis     the same with the thesis preset (the baseline)
// Per-frame medians over the 16 mOSD files come from `afford bench
// perception` (docs/RESULTS.md, section 2); these isolate one stage each.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "afford/perception/cloud.h"
#include "afford/perception/pipeline.h"
#include "visibility.h"

namespace afford::perception {
namespace {

const std::string kCloud = std::string(AFFORD_DATA_DIR) + "/clouds/mosd_learn33.pcd";

const Cloud& Scene() {
  static const Cloud c = [] {
    auto r = LoadCloud(kCloud);
    if (!r.ok()) {
      std::fprintf(stderr, "%s\n", r.message().c_str());
      std::exit(1);
    }
    return std::move(*r);
  }();
  return c;
}

PipelineOptions Serial() {
  PipelineOptions o = DefaultOptions();
  o.preprocess.threads = o.segmentation.threads = o.primitives.threads = 1;
  return o;
}

void BM_Load(benchmark::State& state) {
  for (auto _ : state) {
    auto c = LoadCloud(kCloud);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_Load)->Unit(benchmark::kMillisecond);

void BM_Preprocess(benchmark::State& state) {
  const auto o = Serial();
  for (auto _ : state) {
    auto f = Preprocess(Scene(), o.preprocess);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_Preprocess)->Unit(benchmark::kMillisecond);

void BM_Segment(benchmark::State& state) {
  const auto o = Serial();
  const Frame f = Preprocess(Scene(), o.preprocess).value();
  for (auto _ : state) {
    auto s = Segment(f, o.segmentation);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_Segment)->Unit(benchmark::kMillisecond);

void BM_Primitives(benchmark::State& state) {
  auto o = Serial();
  o.primitives.concave_boundary = state.range(0) != 0;
  const Frame f = Preprocess(Scene(), o.preprocess).value();
  const Segmentation s = Segment(f, o.segmentation).value();
  for (auto _ : state) {
    auto p = ExtractPrimitives(f, s, o.primitives, Eigen::Vector3d(0, -0.81, -0.59));
    benchmark::DoNotOptimize(p);
  }
  state.SetLabel(state.range(0) ? "concave hulls" : "convex hulls");
}
BENCHMARK(BM_Primitives)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_OpenExtents(benchmark::State& state) {
  auto o = Serial();
  o.open_extents = false;
  const Perception p = Perceive(Scene(), o).value();
  const Frame f = Preprocess(Scene(), o.preprocess).value();
  for (auto _ : state) {
    auto prims = p.primitives;
    internal::MarkOpenExtents(Scene(), f, p.primitive_of_point, &prims);
    benchmark::DoNotOptimize(prims);
  }
}
BENCHMARK(BM_OpenExtents)->Unit(benchmark::kMillisecond);

void BM_PerceiveDefault(benchmark::State& state) {
  const auto o = DefaultOptions();
  for (auto _ : state) {
    auto p = Perceive(Scene(), o);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_PerceiveDefault)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PerceiveThesis(benchmark::State& state) {
  const auto o = ThesisOptions();
  for (auto _ : state) {
    auto p = Perceive(Scene(), o);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_PerceiveThesis)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace afford::perception

BENCHMARK_MAIN();
