// afford detect — perception and affordances end to end (S1–S4): clouds ->
// registered scene -> segments -> primitives -> affordance beliefs.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "afford/fusion/free_space.h"
#include "afford/hierarchy/engine.h"
#include "afford/io/affordances_json.h"
#include "afford/io/primitives_json.h"
#include "cli.h"
#include "commands.h"
#include "options.h"
#include "perception_common.h"

namespace afford::cmd {

int Detect(int argc, char** argv) {
  std::vector<std::string> files;
  std::string out_dir;
  bool all = false, free_space = false;
  PerceptionArgs pa;
  CommonEvaluationArgs common;
  cli::Parser p("afford detect",
                "Runs the whole pipeline on point clouds (PCD or PLY): registration of several\n"
                "clouds (S1), segmentation (S2), primitive extraction (S3) and the affordance\n"
                "hierarchy (S4). Prints per-stage timings and a primitive x affordance table;\n"
                "with --out writes primitives.json, affordances.json and cloud.ply (points\n"
                "coloured by primitive). By default S4 evaluates the eight affordances of thesis\n"
                "7.4 (unimanual); --all evaluates the whole hierarchy.");
  p.Positional("CLOUD", "input clouds (.pcd or .ply)", &files);
  pa.Register(p, true);
  common.Register(p);
  p.Flag("--all", "evaluate every affordance, bimanual included", &all);
  p.Flag("--free-space",
         "refute prismatic grasps whose hand volume would pass through observed points\n"
         "(corners, inner edges; docs/FUSION.md \"Free space\")",
         &free_space);
  p.Option("--out", "DIR", "write primitives.json, affordances.json and cloud.ply here", &out_dir);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (files.empty() && pa.poses.empty()) return cli::Fail("detect: no input clouds (see afford detect --help)");

  auto opts = pa.Resolve();
  if (!opts) return cli::Fail(opts.message());
  if (common.threads > 0) opts->threads = static_cast<int>(common.threads);
  auto setup = common.Resolve();
  if (!setup) return cli::Fail(setup.message());
  if (!all) {
    if (setup->options.only.empty()) setup->options.only = ThesisAffordances();
    setup->options.bimanual = false;
  }
  setup->options.keep_fields = free_space;  // the table and JSON need statistics only

  double load_ms = 0;
  auto cloud = pa.Load(files, &load_ms);
  if (!cloud) return cli::Fail(cloud.message());
  std::string note;
  auto per = perception::Perceive(*cloud, *opts, &note);
  if (!per) return cli::Fail(per.message());
  if (!note.empty()) std::fprintf(stderr, "note: %s\n", note.c_str());

  io::PrimitiveScene scene;
  scene.up = per->up;
  scene.primitives = per->primitives;
  scene.names.assign(scene.primitives.size(), "");
  setup->options.up[0] = scene.up.x();
  setup->options.up[1] = scene.up.y();
  setup->options.up[2] = scene.up.z();
  const auto t0 = std::chrono::steady_clock::now();
  auto eval = hierarchy::EvaluateScene(setup->hierarchy, setup->robot, scene.primitives, setup->options);
  if (!eval) return cli::Fail(eval.message());
  fusion::FreeSpaceSummary fs;
  if (free_space) {
    const fusion::PointSet points(cloud->points);
    auto r = fusion::ApplyFreeSpace(setup->hierarchy, setup->robot, setup->options, scene.primitives,
                                    points, {}, &*eval);
    if (!r) return cli::Fail(r.message());
    fs = *r;
  }
  const double aff_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  std::printf("afford detect: %s%s, robot %s, preset %s (segmentation %s, primitives %s)\n",
              cloud->source.c_str(), cloud->organized() ? " (organized)" : "", setup->robot.name.c_str(),
              opts->name.c_str(), std::string(perception::ToString(opts->segmentation.method)).c_str(),
              std::string(perception::ToString(opts->primitives.method)).c_str());
  std::printf("points: %zu (%zu non-finite dropped), processed %zu; %d segments, %zu primitives; up [%.3f %.3f %.3f]\n",
              cloud->size(), cloud->dropped, per->processed_points, per->segments, per->primitives.size(),
              per->up.x(), per->up.y(), per->up.z());
  const auto& t = per->times;
  std::printf("time (ms): load %.1f | preprocess %.1f | segment %.1f | primitives %.1f | affordances %.1f "
              "(sampling %.1f) | total %.1f\n\n",
              load_ms, t.preprocess_ms, t.segment_ms, t.primitives_ms, aff_ms, eval->sampling_ms,
              load_ms + t.total_ms() + aff_ms);
  if (free_space)
    std::printf("free space: %zu of %zu hypothesised prismatic grasps refuted on %zu primitives (%.1f ms)\n\n",
                fs.blocked, fs.checked, fs.primitives, fs.ms);
  const std::vector<std::string> columns = all ? std::vector<std::string>{} : setup->options.only;
  std::fputs(io::FormatAffordanceTable(setup->hierarchy, scene, *eval, columns).c_str(), stdout);

  if (!out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) return cli::Fail(out_dir + ": cannot create output folder (" + ec.message() + ")");
    if (auto st = io::WritePrimitivesFile(scene, out_dir + "/primitives.json"); !st) return cli::Fail(st.message());
    if (auto st = io::WriteTextFile(out_dir + "/affordances.json",
                                    io::AffordanceSummaryJson(setup->hierarchy, scene, *eval));
        !st)
      return cli::Fail(st.message());
    if (auto st = WriteLabelledPly(*cloud, per->primitive_of_point, out_dir + "/cloud.ply"); !st)
      return cli::Fail(st.message());
    std::printf("\nwrote %s/primitives.json, %s/affordances.json, %s/cloud.ply\n", out_dir.c_str(),
                out_dir.c_str(), out_dir.c_str());
  }
  return 0;
}

}  // namespace afford::cmd
