// afford evaluate — the affordance layer alone, on primitives given as JSON.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "afford/hierarchy/engine.h"
#include "afford/io/affordances_json.h"
#include "afford/io/ply.h"
#include "afford/io/primitives_json.h"
#include "cli.h"
#include "commands.h"
#include "options.h"

namespace afford::cmd {

int Evaluate(int argc, char** argv) {
  std::string primitives_path, out_dir;
  bool fields = false;
  CommonEvaluationArgs common;
  cli::Parser p("afford evaluate",
                "Evaluates the whole-body affordance hierarchy on geometric primitives given as a\n"
                "primitives JSON file (schema afford.primitives/1), prints a primitive x affordance\n"
                "table and writes OUT/affordances.json (schema afford.affordances/1).");
  p.Option("--primitives", "FILE", "primitives JSON (afford.primitives/1)", &primitives_path, true);
  common.Register(p);
  p.Option("--out", "DIR", "write affordances.json (and fields/ with --fields) here", &out_dir);
  p.Flag("--fields", "also write one PLY per affordance with the belief field coloured as thesis Fig. 4.4", &fields);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);

  auto setup = common.Resolve();
  if (!setup) return cli::Fail(setup.message());
  auto scene = io::ReadPrimitivesFile(primitives_path);
  if (!scene) return cli::Fail(scene.message());
  if (scene->primitives.empty()) return cli::Fail(primitives_path + ": no primitives to evaluate");
  setup->options.up[0] = scene->up.x();
  setup->options.up[1] = scene->up.y();
  setup->options.up[2] = scene->up.z();

  std::fprintf(stderr, "evaluating %zu primitives for robot %s ...\n", scene->primitives.size(),
               setup->robot.name.c_str());
  auto eval = hierarchy::EvaluateScene(setup->hierarchy, setup->robot, scene->primitives, setup->options);
  if (!eval) return cli::Fail(eval.message());

  std::printf("afford evaluate: %s, robot %s (beta_L %.3f, beta_B %.3f, beta_A %.3f, beta_F %.3f, beta_sh %.3f m)\n",
              primitives_path.c_str(), setup->robot.name.c_str(), setup->robot.beta_L, setup->robot.beta_B,
              setup->robot.beta_A, setup->robot.beta_F, setup->robot.beta_sh);
  std::printf("sampling: step %.3f m, %d rotations; %zu primitives, %zu poses\n",
              setup->options.sampling.step, setup->options.sampling.rotations, scene->primitives.size(),
              eval->total_poses());
  std::printf("composition: %s%s\n\n", std::string(hierarchy::ToString(setup->options.composition)).c_str(),
              setup->options.composition == hierarchy::Composition::kDistinct
                  ? " (repeated operands of a rule once; --composition literal: Table A.2 as written)"
                  : " (Table A.2 as written)");
  std::fputs(io::FormatAffordanceTable(setup->hierarchy, *scene, *eval).c_str(), stdout);
  std::printf("time: sampling %.1f ms, evaluation %.1f ms (extents %.1f, unimanual %.1f, bimanual %.1f ms summed over primitives)\n",
              eval->sampling_ms, eval->evaluation_ms, eval->extents_ms, eval->unimanual_ms, eval->bimanual_ms);

  if (!out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) return cli::Fail(out_dir + ": cannot create output folder (" + ec.message() + ")");
    const std::string summary = out_dir + "/affordances.json";
    if (auto st = io::WriteTextFile(summary, io::AffordanceSummaryJson(setup->hierarchy, *scene, *eval)); !st)
      return cli::Fail(st.message());
    std::printf("wrote %s\n", summary.c_str());
    if (fields) {
      const std::string dir = out_dir + "/fields";
      std::filesystem::create_directories(dir, ec);
      if (ec) return cli::Fail(dir + ": cannot create folder (" + ec.message() + ")");
      for (int k : setup->hierarchy.Affordances(hierarchy::Level::kPose)) {
        std::vector<io::ColouredPoint> pts;
        for (std::size_t i = 0; i < eval->results.size(); ++i) {
          const auto& f = eval->results[i].fields[k];
          if (f.size() == eval->samplings[i].size() && f.size() > 0)
            io::AppendFieldPoints(eval->samplings[i], f, &pts);
        }
        if (pts.empty()) continue;
        const std::string path = dir + "/" + setup->hierarchy.nodes()[k].name + ".ply";
        if (auto st = io::WritePly(path, pts); !st) return cli::Fail(st.message());
      }
      std::printf("wrote %s/<affordance>.ply (one point per contact, best rotation)\n", dir.c_str());
    }
  }
  return 0;
}

}  // namespace afford::cmd
