// Benchmarks of evidence fusion (docs/RESULTS.md (section 3)):
//   BM_SelectiveFusion1M   one selective observation fused into a ~1 M-sample
//                          field: kernel over the reached samples + Dempster
//                          + re-evaluation of the hierarchy for those samples
//   BM_SpreadCombine1M     the same without the hierarchy (kernel + Dempster)
//   BM_Refresh1M           statistics / best poses over all 1 M samples
//   BM_Rebuild10k          FusedScene::Rebuild from a log of 10,000 observations
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "afford/fusion/fusion.h"

namespace afford::fusion {
namespace {

using geometry::Vec3;

geometry::Primitive Plane(int id, Vec3 n, std::vector<Vec3> poly, double thickness) {
  geometry::Plane pl;
  pl.normal = n;
  pl.offset = n.dot(poly[0]);
  pl.polygon = std::move(poly);
  pl.thickness = thickness;
  return geometry::MakePrimitive(id, pl).value();
}

// A 2.5 m × 2.5 m floor patch sampled every 1 cm: 64,001 contacts × 16 = 1,024,016 poses.
std::vector<geometry::Primitive> BigScene() {
  return {Plane(1, Vec3::UnitZ(), {Vec3(0, 0, 0), Vec3(2.5, 0, 0), Vec3(2.5, 2.5, 0), Vec3(0, 2.5, 0)}, 0.05)};
}

// A small room: table top, handrail, box face, wall (default 2.5 cm sampling).
std::vector<geometry::Primitive> RoomScene() {
  geometry::Cylinder rail;
  rail.point = Vec3(0, -0.5, 1.0);
  rail.axis = Vec3::UnitX();
  rail.radius = 0.02;
  rail.length = 2.0;
  return {Plane(1, Vec3::UnitZ(), {Vec3(-0.6, 1.0, 0.7), Vec3(0.6, 1.0, 0.7), Vec3(0.6, 1.8, 0.7), Vec3(-0.6, 1.8, 0.7)}, 0.03),
          geometry::MakePrimitive(2, rail).value(),
          Plane(3, Vec3::UnitX(), {Vec3(1, -0.25, 0.3), Vec3(1, 0.25, 0.3), Vec3(1, 0.25, 0.8), Vec3(1, -0.25, 0.8)}, 0.01),
          Plane(4, -Vec3::UnitY(), {Vec3(-1, 2, 0), Vec3(1, 2, 0), Vec3(1, 2, 2), Vec3(-1, 2, 2)}, 0.1)};
}

std::unique_ptr<FusedScene> Make(std::vector<geometry::Primitive> prims, double step, bool bimanual) {
  FusedScene::Options o;
  o.evaluation.sampling.step = step;
  o.evaluation.bimanual = bimanual;
  o.evaluation.threads = 1;
  auto h = hierarchy::Hierarchy::LoadDefault().value();
  auto r = hierarchy::LoadEmbodiment("armar3").value();
  return std::make_unique<FusedScene>(FusedScene::Create(std::move(h), r, std::move(prims), o).value());
}

FusedScene& Big() {
  static std::unique_ptr<FusedScene> f = Make(BigScene(), 0.01, false);
  return *f;
}

Observation RandomSelective(const FusedScene& f, std::mt19937& rng, const char* node) {
  const std::size_t p = rng() % f.primitive_count();
  const auto& s = f.sampling(p);
  const std::size_t i = rng() % s.size(), c = s.contact_of(i);
  Pose x;
  x.t = {s.cx[c], s.cy[c], s.cz[c]};
  x.q = s.Quaternion(i);
  return Selective(node, f.primitive(p).id, x, rng() % 2 == 0, kEtaValidation);
}

void BM_SelectiveFusion1M(benchmark::State& state) {
  FusedScene& f = Big();
  std::mt19937 rng(1);
  std::size_t reached = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const Observation o = RandomSelective(f, rng, "G-Platform");
    state.ResumeTiming();
    auto r = f.Add(o);
    benchmark::DoNotOptimize(r);
    reached += r->reached;
  }
  state.counters["samples"] = static_cast<double>(f.sampling(0).size());
  state.counters["reached"] = benchmark::Counter(static_cast<double>(reached), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_SelectiveFusion1M)->Unit(benchmark::kMillisecond)->Iterations(200);

void BM_SpreadCombine1M(benchmark::State& state) {
  FusedScene& f = Big();
  const auto& s = f.sampling(0);
  ContactIndex index(s, 0.1f);
  belief::Field acc(s.size());
  std::vector<std::uint32_t> poses;
  std::vector<belief::Mass> masses;
  std::mt19937 rng(2);
  for (auto _ : state) {
    state.PauseTiming();
    const Observation o = RandomSelective(f, rng, "G-Platform");
    state.ResumeTiming();
    Spread(o, s, &index, kKernelCutoff, &poses, &masses);
    benchmark::DoNotOptimize(CombineAt(&acc, poses, masses));
  }
}
BENCHMARK(BM_SpreadCombine1M)->Unit(benchmark::kMillisecond)->Iterations(200);

void BM_Refresh1M(benchmark::State& state) {
  FusedScene& f = Big();
  std::mt19937 rng(3);
  for (auto _ : state) {
    state.PauseTiming();
    (void)f.Add(RandomSelective(f, rng, "G-Platform"));
    state.ResumeTiming();
    f.Refresh();
  }
}
BENCHMARK(BM_Refresh1M)->Unit(benchmark::kMillisecond)->Iterations(10);

// arg 0: room scene (bimanual on), 1: the 1 M-sample floor (unimanual);
// arg 1: log length (10,000; 0 = the evaluation alone, for the breakdown).
void BM_Rebuild10k(benchmark::State& state) {
  static std::unique_ptr<FusedScene> room = Make(RoomScene(), 0.025, true);
  FusedScene& f = state.range(0) == 0 ? *room : Big();
  std::mt19937 rng(4);
  const char* nodes[] = {"G-Platform", "G-Prismatic", "Grasp", "Support", "Push", "Hold", "Lean"};
  std::vector<Observation> log;
  for (int k = 0; k < state.range(1); ++k) log.push_back(RandomSelective(f, rng, nodes[k % 7]));
  std::size_t poses = 0;
  for (std::size_t i = 0; i < f.primitive_count(); ++i) poses += f.sampling(i).size();
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.Rebuild(log));
    f.Refresh();
  }
  state.counters["samples"] = static_cast<double>(poses);
  state.counters["observations"] = static_cast<double>(log.size());
}
BENCHMARK(BM_Rebuild10k)
    ->Args({0, 10000})->Args({0, 0})->Args({1, 10000})->Args({1, 0})
    ->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace afford::fusion

BENCHMARK_MAIN();
