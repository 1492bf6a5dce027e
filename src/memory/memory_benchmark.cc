// Benchmarks of the observation memory (docs/RESULTS.md (section 3)):
//   BM_AppendObservation  one acknowledged (committed, fsync'ed) observation
//   BM_ReadLog10k         reading a log of 10,000 observations
//   BM_LoadScene10k       LoadScene: read + sample/evaluate + rebuild from 10,000
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "afford/memory/memory.h"

namespace afford::memory {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRoom = R"({"schema": "afford.primitives/1", "up": [0, 0, 1], "primitives": [
  {"id": 1, "type": "plane", "normal": [0, 0, 1],
   "polygon": [[-0.6, 1.0, 0.7], [0.6, 1.0, 0.7], [0.6, 1.8, 0.7], [-0.6, 1.8, 0.7]], "thickness": 0.03},
  {"id": 2, "type": "cylinder", "point": [0, -0.5, 1], "axis": [1, 0, 0], "radius": 0.02, "length": 2.0},
  {"id": 3, "type": "plane", "normal": [1, 0, 0],
   "polygon": [[1, -0.25, 0.3], [1, 0.25, 0.3], [1, 0.25, 0.8], [1, -0.25, 0.8]], "thickness": 0.01},
  {"id": 4, "type": "plane", "normal": [0, -1, 0],
   "polygon": [[-1, 2, 0], [1, 2, 0], [1, 2, 2], [-1, 2, 2]], "thickness": 0.1}]})";

struct Db {
  std::string dir, path;
  std::int64_t scene = 0;
  Db() {
    dir = (fs::temp_directory_path() / ("afford_memory_bench_" + std::to_string(::getpid()))).string();
    fs::remove_all(dir);
    fs::create_directories(dir);
    path = dir + "/memory.db";
    auto m = Memory::Open(path).value();
    auto rec = MakeSceneRecord(kRoom, "room.json", "armar3", "", sampling::Options{}).value();
    scene = m.AddScene(rec).value();
    // 10,000 observations in one transaction (setup only).
    fusion::FusedScene::Options o;
    o.evaluation.threads = 1;
    auto loaded = LoadScene(m, scene, o).value();
    std::mt19937 rng(5);
    const char* nodes[] = {"G-Platform", "G-Prismatic", "Grasp", "Support", "Push", "Hold", "Lean"};
    std::vector<fusion::Observation> log;
    for (int k = 0; k < 10000; ++k) {
      const std::size_t p = rng() % loaded.fused.primitive_count();
      const auto& s = loaded.fused.sampling(p);
      const std::size_t i = rng() % s.size(), c = s.contact_of(i);
      fusion::Pose x;
      x.t = {s.cx[c], s.cy[c], s.cz[c]};
      x.q = s.Quaternion(i);
      log.push_back(fusion::Selective(nodes[k % 7], loaded.fused.primitive(p).id, x, rng() % 2 == 0));
    }
    (void)m.AddObservations(scene, log).value();
  }
  ~Db() { fs::remove_all(dir); }
};

Db& Shared() {
  static Db db;
  return db;
}

void BM_AppendObservation(benchmark::State& state) {
  Db& db = Shared();
  const std::string path = db.dir + "/append.db";
  fs::remove(path);
  auto m = Memory::Open(path).value();
  auto rec = MakeSceneRecord(kRoom, "room.json", "armar3", "", sampling::Options{}).value();
  const auto scene = m.AddScene(rec).value();
  fusion::Pose x;
  x.t = {0.0f, 1.2f, 0.7f};
  x.q = {0.0f, 1.0f, 0.0f, 0.0f};
  const fusion::Observation o = fusion::Selective("G-Platform", 1, x, true);
  for (auto _ : state) benchmark::DoNotOptimize(m.AddObservation(scene, o));
}
BENCHMARK(BM_AppendObservation)->Unit(benchmark::kMillisecond);

void BM_ReadLog10k(benchmark::State& state) {
  Db& db = Shared();
  auto m = Memory::Open(db.path).value();
  for (auto _ : state) {
    auto log = m.Observations(db.scene);
    benchmark::DoNotOptimize(log);
  }
}
BENCHMARK(BM_ReadLog10k)->Unit(benchmark::kMillisecond);

void BM_LoadScene10k(benchmark::State& state) {
  Db& db = Shared();
  auto m = Memory::Open(db.path).value();
  fusion::FusedScene::Options o;
  o.evaluation.threads = 1;
  double read = 0, fuse = 0;
  for (auto _ : state) {
    auto s = LoadScene(m, db.scene, o);
    read += s->read_ms;
    fuse += s->fuse_ms;
    benchmark::DoNotOptimize(s);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["read_ms"] = read / n;
  state.counters["fuse_ms"] = fuse / n;
}
BENCHMARK(BM_LoadScene10k)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace afford::memory

BENCHMARK_MAIN();
