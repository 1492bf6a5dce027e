// afford eval kitchen — the thesis's kitchen experiment (§7.2.1): writes
// OUT/kitchen.csv, OUT/kitchen_free_space.csv, OUT/kitchen_picks.csv and
// OUT/kitchen.svg and prints a summary (afford::evaluation::kitchen,
// docs/KITCHEN.md).
#include <cstdio>
#include <filesystem>
#include <string>

#include "afford/evaluation/kitchen.h"
#include "afford/io/primitives_json.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

namespace {

void PrintSummary(const evaluation::kitchen::Report& r) {
  std::printf("kitchen: %zu views, %zu registered points; validating from (%.2f, %.2f, %.2f); %zu grasp actions "
              "simulated; %d threads; %.1f s (capture %.1f s, validation rounds %.1f s)\n",
              r.views, r.points, r.stand[0], r.stand[1], r.stand[2], r.actions, r.threads, r.seconds,
              r.capture_ms / 1000, r.rounds_ms / 1000);
  for (const auto& s : r.segmentations) {
    const auto& a = s.agreement;
    std::printf("%-6s segmentation: %zu primitives (%zu with reachable poses), %zu poses, %zu reachable; ground truth "
                "%zu/%zu graspable (%.0f ms perception, %.0f ms ground truth)\n",
                s.name.c_str(), s.primitives, s.reachable_primitives, s.poses, s.candidates, s.positives, s.samples,
                s.perceive_ms, s.ground_truth_ms);
    std::printf("  vs annotation: handles %zu confirmed / %zu refuted (recall %.3f), loose objects %zu / %zu, "
                "other %zu / %zu, inconclusive %zu; handles among confirmed %.3f\n",
                a.handle_confirmed, a.handle_refuted, a.HandleRecall(), a.object_confirmed, a.object_refuted,
                a.other_confirmed, a.other_refuted, a.inconclusive, a.HandlePrecision());
  }
  for (const auto& f : r.free_space)
    std::printf("before validation, %-6s free space %-3s: macro P %.3f R %.3f F1 %.3f; G-Prismatic P %.3f R %.3f "
                "(%zu predicted)\n",
                f.segmentation.c_str(), f.free_space ? "on" : "off", f.precision, f.recall, f.f1,
                f.precision_positive, f.recall_positive, f.predicted_positive);
  std::printf("%-9s %-7s %5s %7s %7s %7s %7s\n", "strategy", "segm.", "val.", "P", "R", "F1", "u");
  for (const auto& w : r.rows)
    std::printf("%-9s %-7s %5d %7.3f %7.3f %7.3f %7.3f\n", w.strategy.c_str(), w.segmentation.c_str(), w.validations,
                w.precision, w.recall, w.f1, w.uncertainty_mean);
  std::printf("picks: %-9s %-7s %5s %6s %6s %6s %9s %6s %6s %6s\n", "strategy", "segm.", "picks", "handle", "object",
              "other", "confirmed", "prims", "E", "u");
  for (const auto& m : evaluation::kitchen::SummarizePicks(r))
    std::printf("picks: %-9s %-7s %5zu %6zu %6zu %6zu %9zu %6zu %6.3f %6.3f\n", m.strategy.c_str(),
                m.segmentation.c_str(), m.picks, m.handle, m.object, m.other, m.confirmed, m.primitives, m.e_mean,
                m.u_mean);
}

}  // namespace

int EvalKitchen(int argc, char** argv) {
  std::string out_dir, world = "kitchen", robot = "armar3";
  double stand = 0.5;
  long rounds = 100, runs = 3, seed = 1, samples = 2000, threads = 0;
  bool quiet = false;
  cli::Parser p("afford eval kitchen",
                "The thesis's kitchen experiment (§7.2.1): simulated head views of the kitchen, perceived with the\n"
                "world's labels and with afford's segmentation, G-Prismatic validated by grasping in the simulated\n"
                "world, poses chosen by paper and boundary. Writes OUT/kitchen.csv, OUT/kitchen_free_space.csv,\n"
                "OUT/kitchen_picks.csv (every validation chosen) and OUT/kitchen.svg.");
  p.Option("--world", "W", "MJCF world file or bundled world name (default kitchen)", &world)
      .Option("--robot", "R", "robot name or file (default armar3)", &robot)
      .Number("--stand", "M", "metres the robot steps forward from robot_base to validate (default 0.5)", &stand)
      .Integer("--rounds", "N", "validations per strategy and run (default 100)", &rounds)
      .Integer("--runs", "N", "runs (strategy seeds) per strategy (default 3)", &runs)
      .Integer("--seed", "S", "seed of camera noise, ground-truth sample and strategies (default 1)", &seed)
      .Integer("--samples", "N", "ground-truth grasp poses per segmentation (default 2000)", &samples)
      .Integer("--threads", "T", "worker threads, one world each (default: all cores)", &threads)
      .Flag("--quiet", "no progress on stderr", &quiet)
      .Option("--out", "DIR", "output directory (created if missing)", &out_dir, true);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (rounds < 0 || rounds > 100000) return cli::Fail("eval kitchen: --rounds must be in [0, 100000]");
  if (runs < 1 || runs > 10000) return cli::Fail("eval kitchen: --runs must be in [1, 10000]");
  if (samples < 1 || samples > 10000000) return cli::Fail("eval kitchen: --samples must be in [1, 1e7]");
  if (threads < 0 || threads > 1024) return cli::Fail("eval kitchen: --threads must be in [0, 1024]");
  if (seed < 0) return cli::Fail("eval kitchen: --seed must be >= 0");
  evaluation::kitchen::Options o;
  o.world = world;
  o.robot = robot;
  o.stand = stand;
  o.rounds = static_cast<int>(rounds);
  o.runs = static_cast<int>(runs);
  o.seed = static_cast<std::uint64_t>(seed);
  o.samples = static_cast<int>(samples);
  o.threads = static_cast<int>(threads);
  if (!quiet) o.progress = [](const std::string& line) { std::fprintf(stderr, "afford: %s\n", line.c_str()); };
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return cli::Fail("eval kitchen: cannot create output directory " + out_dir);
  auto rep = evaluation::kitchen::Run(o);
  if (!rep) return cli::Fail("eval kitchen: " + rep.message());
  const std::string base = out_dir + "/kitchen";
  for (const auto& [path, text] : {std::pair{base + ".csv", evaluation::kitchen::ToCsv(*rep)},
                                   {base + "_free_space.csv", evaluation::kitchen::FreeSpaceCsv(*rep)},
                                   {base + "_picks.csv", evaluation::kitchen::PicksCsv(*rep)},
                                   {base + ".svg", evaluation::kitchen::ToSvg(*rep)}})
    if (auto s = io::WriteTextFile(path, text); !s) return cli::Fail("eval kitchen: " + s.message());
  PrintSummary(*rep);
  return 0;
}

}  // namespace afford::cmd
