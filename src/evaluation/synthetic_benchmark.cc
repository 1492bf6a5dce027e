// One fusion step of the synthetic evaluation on the 200 x 200 position grid
// and on the 100 x 200 orientation grid, and one scoring pass.
#include <benchmark/benchmark.h>

#include <vector>

#include "afford/evaluation/synthetic.h"

namespace syn = afford::evaluation::synthetic;

namespace {

void BM_FusePosition(benchmark::State& state) {
  const syn::Grid grid = syn::MakePositionGrid();
  const double sigma = static_cast<double>(state.range(0)) / 100.0;
  std::vector<double> b(grid.size(), 0.1), d(grid.size(), 0.2), scratch(grid.size() + 400);
  std::size_t ref = 0;
  for (auto _ : state) {
    ref = (ref + 7919) % grid.size();
    syn::FuseObservation(grid, ref, sigma, 0.9, ref % 2 == 0, b.data(), d.data(), scratch.data());
    benchmark::DoNotOptimize(b.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(grid.size()));
}
BENCHMARK(BM_FusePosition)->Arg(5)->Arg(20)->Arg(80);

void BM_FuseOrientation(benchmark::State& state) {
  const syn::Grid grid = syn::MakeOrientationGrid();
  std::vector<double> b(grid.size(), 0.1), d(grid.size(), 0.2), scratch(grid.size() + 400);
  std::size_t ref = 0;
  for (auto _ : state) {
    ref = (ref + 7919) % grid.size();
    syn::FuseObservation(grid, ref, 0.3, 0.9, ref % 2 == 0, b.data(), d.data(), scratch.data());
    benchmark::DoNotOptimize(b.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(grid.size()));
}
BENCHMARK(BM_FuseOrientation);

void BM_ScoreField(benchmark::State& state) {
  const syn::Grid grid = syn::MakePositionGrid();
  std::mt19937_64 rng(3);
  const syn::GroundTruth gt = syn::GenerateGroundTruth(grid, {}, rng);
  std::vector<double> b(grid.size(), 0.3), d(grid.size(), 0.2);
  for (auto _ : state) {
    auto s = syn::ScoreField(b.data(), d.data(), gt.label.data(), grid.size());
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(grid.size()));
}
BENCHMARK(BM_ScoreField);

}  // namespace

BENCHMARK_MAIN();
