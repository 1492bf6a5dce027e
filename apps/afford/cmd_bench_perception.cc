// afford bench perception — per-stage medians of the perception pipeline (S1–S4)
// over a folder of clouds, timed in-process per frame, side by side with a
// straightforward baseline of the same stages: PCL used as in the thesis
// (2 cm voxel grid, k-NN normals, supervoxels + LCCP, Algorithm 1 with PCL's
// SACSegmentation on every segment), single-threaded.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "afford/hierarchy/engine.h"
#include "cli.h"
#include "commands.h"
#include "options.h"
#include "perception_common.h"

namespace afford::cmd {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

struct Series {
  std::vector<double> load, preprocess, segment, primitives, affordances, total, in_memory;
  nlohmann::json Json() const {
    return {{"load", Median(load)},         {"preprocess", Median(preprocess)},
            {"segment", Median(segment)},   {"primitives", Median(primitives)},
            {"affordances", Median(affordances)}, {"total", Median(total)},
            {"in_memory", Median(in_memory)}};
  }
};

std::string CpuName() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

double LoadAverage() {
  std::ifstream f("/proc/loadavg");
  double l = 0;
  f >> l;
  return l;
}

}  // namespace

int BenchPerception(int argc, char** argv) {
  std::string dataset, out_dir, baseline_preset = "thesis";
  long repeat = 1, max_frames = 0;
  bool no_baseline = false;
  PerceptionArgs pa;
  CommonEvaluationArgs common;
  cli::Parser p("afford bench perception",
                "Times the perception pipeline per frame over a folder of clouds: load (file\n"
                "decoding), preprocess, segment, primitives, affordances (the eight affordances\n"
                "of thesis 7.4, unimanual) and total; prints per-stage medians for afford's\n"
                "preset and, in the same run, for the thesis baseline (single-threaded PCL),\n"
                "and the speed-up. --out DIR writes DIR/bench.json.");
  p.Option("--dataset", "DIR", "folder of .pcd/.ply clouds", &dataset, true);
  pa.Register(p, false);
  common.Register(p);
  p.Option("--baseline", "NAME|FILE", "baseline preset (default thesis)", &baseline_preset);
  p.Flag("--no-baseline", "skip the baseline", &no_baseline);
  p.Integer("--repeat", "N", "runs per frame (default 1)", &repeat);
  p.Integer("--frames", "N", "use only the first N files (default all)", &max_frames);
  p.Option("--out", "DIR", "write bench.json here", &out_dir);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (repeat < 1) return cli::Fail("--repeat: expected >= 1");
  auto opts = pa.Resolve();
  if (!opts) return cli::Fail(opts.message());
  if (common.threads > 0) opts->threads = static_cast<int>(common.threads);
  auto base = perception::LoadPresetByName(baseline_preset);
  if (!base) return cli::Fail(base.message());
  base->threads = 1;
  auto setup = common.Resolve();
  if (!setup) return cli::Fail(setup.message());
  if (setup->options.only.empty()) setup->options.only = ThesisAffordances();
  setup->options.bimanual = false;
  setup->options.keep_fields = false;  // statistics only, as detect
  auto base_setup = common.Resolve();
  base_setup->options.only = setup->options.only;
  base_setup->options.bimanual = false;
  base_setup->options.keep_fields = false;
  base_setup->options.threads = 1;

  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dataset, ec)) return cli::Fail(dataset + ": not a folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dataset)) {
    const auto ext = e.path().extension().string();
    if (ext == ".pcd" || ext == ".ply") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (max_frames > 0 && files.size() > std::size_t(max_frames)) files.resize(max_frames);
  if (files.empty()) return cli::Fail(dataset + ": no .pcd or .ply files");

  const double load_before = LoadAverage();
  Series ours, theirs;
  auto run = [&](const std::string& file, const perception::PipelineOptions& o, EvaluationSetup& s,
                 Series* out) -> Status {
    const auto t0 = Clock::now();
    auto cloud = perception::LoadCloud(file);
    if (!cloud) return cloud.error();
    const auto t1 = Clock::now();
    auto per = perception::Perceive(*cloud, o);
    if (!per) return Fail(file, ": ", per.message());
    s.options.up[0] = per->up.x();
    s.options.up[1] = per->up.y();
    s.options.up[2] = per->up.z();
    const auto t2 = Clock::now();
    auto eval = hierarchy::EvaluateScene(s.hierarchy, s.robot, per->primitives, s.options);
    if (!eval) return Fail(file, ": ", eval.message());
    const auto t3 = Clock::now();
    // Stage times: the pipeline's own split of t1..t2, affordances t2..t3.
    const double in_mem = Ms(t1, t2) + Ms(t2, t3);
    out->load.push_back(Ms(t0, t1));
    out->preprocess.push_back(per->times.preprocess_ms);
    out->segment.push_back(per->times.segment_ms);
    out->primitives.push_back(per->times.primitives_ms);
    out->affordances.push_back(Ms(t2, t3));
    out->in_memory.push_back(in_mem);
    out->total.push_back(Ms(t0, t3));
    return {};
  };
  for (std::size_t k = 0; k < files.size(); ++k) {
    for (long r = 0; r < repeat; ++r) {
      if (auto st = run(files[k], *opts, *setup, &ours); !st) return cli::Fail(st.message());
      if (!no_baseline)
        if (auto st = run(files[k], *base, *base_setup, &theirs); !st) return cli::Fail(st.message());
    }
    std::fprintf(stderr, "[%zu/%zu] %s: %.1f ms%s\n", k + 1, files.size(), fs::path(files[k]).filename().c_str(),
                 ours.total.back(),
                 no_baseline ? "" : (", baseline " + std::to_string(int(theirs.total.back())) + " ms").c_str());
  }
  const double load_after = LoadAverage();
  const unsigned hw = std::thread::hardware_concurrency();
  std::printf("afford bench perception: %s, %zu frames x %ld, %s (%u hardware threads), load average %.2f -> %.2f\n",
              dataset.c_str(), files.size(), repeat, CpuName().c_str(), hw, load_before, load_after);
  std::printf("medians in ms per frame (load = file decoding; in-memory = cloud in memory -> primitives + affordances)\n\n");
  std::printf("%-26s %8s %10s %8s %10s %11s %10s %8s\n", "pipeline", "load", "preprocess", "segment", "primitives",
              "affordances", "in-memory", "total");
  auto row = [](const std::string& name, const Series& s) {
    std::printf("%-26s %8.1f %10.1f %8.1f %10.1f %11.1f %10.1f %8.1f\n", name.c_str(), Median(s.load),
                Median(s.preprocess), Median(s.segment), Median(s.primitives), Median(s.affordances),
                Median(s.in_memory), Median(s.total));
  };
  row("afford (" + opts->name + ")", ours);
  if (!no_baseline) {
    row("baseline (" + base->name + ", 1 thread)", theirs);
    std::printf("\nspeed-up: total %.2fx, in-memory %.2fx\n", Median(theirs.total) / Median(ours.total),
                Median(theirs.in_memory) / Median(ours.in_memory));
  }
  if (!out_dir.empty()) {
    fs::create_directories(out_dir, ec);
    if (ec) return cli::Fail(out_dir + ": cannot create output folder (" + ec.message() + ")");
    nlohmann::json j;
    j["schema"] = "afford.bench_perception/1";
    j["frames"] = files.size();
    j["repeat"] = repeat;
    j["preset"] = opts->name;
    j["stages_median_ms"] = ours.Json();
    if (!no_baseline) {
      j["baseline"] = base->name;
      j["baseline_median_ms"] = theirs.Json();
      j["speedup_total"] = Median(theirs.total) / Median(ours.total);
      j["speedup_in_memory"] = Median(theirs.in_memory) / Median(ours.in_memory);
    }
    j["machine"] = {{"cpu", CpuName()}, {"hardware_threads", hw}, {"load_average_before", load_before},
                    {"load_average_after", load_after}};
    std::ofstream f(out_dir + "/bench.json");
    f << j.dump(2) << "\n";
    if (!f) return cli::Fail(out_dir + "/bench.json: cannot write");
    std::printf("wrote %s/bench.json\n", out_dir.c_str());
  }
  return 0;
}

}  // namespace afford::cmd
