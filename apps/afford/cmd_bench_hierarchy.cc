// afford bench hierarchy — throughput of the affordance hierarchy evaluation
// on synthetic scenes (staircases of 100 k, 1 M and 3.3 M poses; the valve
// and the 1 m × 0.5 m board for the bimanual layers). Medians over repeats,
// steady state (result buffers reused), machine named in the output.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "afford/hierarchy/engine.h"
#include "cli.h"
#include "commands.h"
#include "afford/hierarchy/bench_scenes.h"

namespace afford::cmd {

namespace {
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}
std::string CpuName() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}
}  // namespace

int BenchHierarchy(int argc, char** argv) {
  long repeat = 5, threads = 1;
  std::string robot_name = "armar3", out_dir;
  cli::Parser p("afford bench hierarchy",
                "Times the complete unimanual hierarchy (ten affordance nodes A0-A2 with grasp-volume\n"
                "extents) on staircases sampled to 100k, 1M and 3.3M poses, and the bimanual hierarchy\n"
                "at full pair resolution on the valve wheel and a 1 m x 0.5 m board.");
  p.Integer("--repeat", "N", "timed repetitions per case, median reported (default 5)", &repeat);
  p.Integer("--threads", "N", "worker threads (default 1: per-core figures)", &threads);
  p.Option("--robot", "NAME|FILE", "embodiment (default armar3)", &robot_name);
  p.Option("--out", "DIR", "also write DIR/bench_hierarchy.json", &out_dir);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (repeat < 1) return cli::Fail("--repeat: expected at least 1");
  if (threads < 0) return cli::Fail("--threads: expected 0 (all) or more");
  auto h = hierarchy::Hierarchy::LoadDefault();
  if (!h) return cli::Fail(h.message());
  auto robot = hierarchy::LoadEmbodiment(robot_name);
  if (!robot) return cli::Fail(robot.message());
  using Clock = std::chrono::steady_clock;
  nlohmann::json report;
  report["machine"] = CpuName() + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
  report["threads"] = threads;
  std::printf("machine: %s\nthreads: %ld, repeats: %ld (median)\n\n", report["machine"].get<std::string>().c_str(),
              threads, repeat);
  std::printf("%-28s %10s %10s %14s %16s %12s\n", "unimanual case", "poses", "median ms", "poses/s", "evals/s (x10)",
              "bytes/pose");
  hierarchy::EvaluationOptions o;
  o.bimanual = false;
  o.threads = int(threads);
  auto ev = hierarchy::Evaluator::Create(*h, *robot, o);
  if (!ev) return cli::Fail(ev.message());
  for (std::size_t target : {std::size_t(100000), std::size_t(1000000), std::size_t(3281200)}) {
    const auto prims = bench::Staircase(target);
    std::vector<sampling::Sampling> ss;
    std::size_t n = 0;
    for (const auto& pr : prims) {
      ss.push_back(*sampling::Sample(pr, {}));
      n += ss.back().size();
    }
    std::vector<hierarchy::PrimitiveEvaluation> res(prims.size());
    std::vector<double> times;
    std::size_t bytes = 0;
    for (long r = -1; r < repeat; ++r) {  // r = −1: warm-up
      const auto t0 = Clock::now();
      for (std::size_t i = 0; i < prims.size(); ++i) ev->EvaluateInto(prims[i], ss[i], nullptr, &res[i]);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      if (r >= 0) times.push_back(ms);
      std::fprintf(stderr, "\r  staircase %zu poses: run %ld/%ld", n, r + 1, repeat);
    }
    std::fprintf(stderr, "\r%60s\r", "");
    for (std::size_t i = 0; i < prims.size(); ++i) {
      bytes += ss[i].MemoryBytes() + res[i].extents.vxs.size() * 16;
      for (const auto& f : res[i].fields) bytes += f.size() * 8;
    }
    const double med = Median(times);
    const double pps = double(n) / (med / 1000.0);
    std::printf("%-28s %10zu %10.1f %14.3g %16.3g %12.0f\n", ("staircase " + std::to_string(target)).c_str(), n, med,
                pps, 10 * pps, double(bytes) / double(n));
    report["unimanual"].push_back({{"target_poses", target}, {"poses", n}, {"median_ms", med},
                                   {"poses_per_s", pps}, {"evals_per_s", 10 * pps},
                                   {"bytes_per_pose", double(bytes) / double(n)}});
  }
  std::printf("\n%-28s %10s %12s %10s %14s\n", "bimanual case (full res.)", "poses", "pairs", "median ms", "pairs/s");
  hierarchy::EvaluationOptions ob;
  ob.threads = int(threads);
  ob.pair_rotation_stride = 1;
  ob.pair_step = 0;
  ob.max_pairs = std::size_t(1) << 40;
  auto evb = hierarchy::Evaluator::Create(*h, *robot, ob);
  if (!evb) return cli::Fail(evb.message());
  for (int which = 0; which < 2; ++which) {
    const auto prim = which == 0 ? bench::Valve() : bench::Board();
    const auto s = *sampling::Sample(prim, {});
    hierarchy::PrimitiveEvaluation r;
    std::vector<double> times;
    for (long k = -1; k < repeat; ++k) {
      const auto t0 = Clock::now();
      evb->EvaluateInto(prim, s, nullptr, &r);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      if (k >= 0) times.push_back(ms);
    }
    const double med = Median(times);
    const char* name = which == 0 ? "valve wheel (26 cm)" : "board 1 m x 0.5 m";
    std::printf("%-28s %10zu %12zu %10.1f %14.3g\n", name, s.size(), r.pairs_evaluated, med,
                double(r.pairs_evaluated) / (med / 1000.0));
    report["bimanual"].push_back({{"case", name}, {"poses", s.size()}, {"pairs", r.pairs_evaluated},
                                  {"median_ms", med}, {"pairs_per_s", double(r.pairs_evaluated) / (med / 1000.0)}});
  }
  if (!out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    std::ofstream f(out_dir + "/bench_hierarchy.json");
    if (!f) return cli::Fail(out_dir + "/bench_hierarchy.json: cannot write");
    f << report.dump(1) << "\n";
  }
  return 0;
}

}  // namespace afford::cmd
