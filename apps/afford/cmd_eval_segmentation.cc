// afford eval segmentation — segmentation and primitive quality on labelled
// clouds (mOSD), with the metrics of /shared/EVALUATION.md.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "afford/perception/metrics.h"
#include "cli.h"
#include "commands.h"
#include "perception_common.h"

namespace afford::cmd {
namespace {

struct Row {
  std::string stem, category;
  perception::SegmentationScores s;
  double ms = 0;
};

struct Agg {
  int files = 0;
  double wov = 0, wov_objects = 0;
  int over = 0, under = 0, matched = 0, objects = 0;
  std::size_t obj_points = 0, covered = 0;
  std::vector<double> ms;
  void Add(const Row& r) {
    ++files;
    wov += r.s.wov;
    wov_objects += r.s.wov_objects;
    over += r.s.over_segmented;
    under += r.s.under_segmented;
    matched += r.s.objects_matched;
    objects += r.s.gt_objects;
    obj_points += r.s.object_points;
    covered += r.s.object_points_covered;
    ms.push_back(r.ms);
  }
  double Median() const {
    if (ms.empty()) return 0;
    auto v = ms;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  }
  nlohmann::json Json() const {
    return {{"files", files},
            {"wov", files ? wov / files : 0},
            {"wov_objects", files ? wov_objects / files : 0},
            {"primitive_match_rate", objects ? double(matched) / objects : 0},
            {"objects", objects},
            {"objects_matched", matched},
            {"primitive_coverage", obj_points ? double(covered) / double(obj_points) : 0},
            {"over_segmented", over},
            {"under_segmented", under},
            {"median_ms", Median()}};
  }
};

}  // namespace

int EvalSegmentation(int argc, char** argv) {
  std::string dataset, out_dir;
  long threads = -1;
  PerceptionArgs pa;
  cli::Parser p("afford eval segmentation",
                "Scores segmentation and primitive extraction on labelled clouds (PCD/PLY with a\n"
                "`label` field, mOSD scheme: 0 invalid, 1-9 table, >= 10 object parts) with the\n"
                "metrics of EVALUATION.md: WOv, WOv over objects, over-/under-segmentation,\n"
                "primitive match (IoU >= 0.5) and coverage; per file, averaged, and per mOSD\n"
                "category. median_ms is the per-frame time from cloud in memory to primitives.\n"
                "--out writes segmentation.csv, summary.json and <stem>.labels per file (one line\n"
                "per input point in input order: 'segment_id primitive_id', -1 for none; the\n"
                "primitive id is the id in primitives.json).");
  p.Option("--dataset", "DIR", "folder of labelled clouds", &dataset, true);
  pa.Register(p, false);
  p.Integer("--threads", "N", "worker threads, 0 = all cores (default: the preset's)", &threads);
  p.Option("--out", "DIR", "write segmentation.csv, summary.json and <stem>.labels here", &out_dir);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  pa.threads = threads;
  auto opts = pa.Resolve();
  if (!opts) return cli::Fail(opts.message());

  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dataset, ec)) return cli::Fail(dataset + ": not a folder (expected labelled clouds)");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dataset)) {
    const auto ext = e.path().extension().string();
    if (ext == ".pcd" || ext == ".ply") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return cli::Fail(dataset + ": no .pcd or .ply files");
  if (!out_dir.empty()) {
    fs::create_directories(out_dir, ec);
    if (ec) return cli::Fail(out_dir + ": cannot create output folder (" + ec.message() + ")");
  }

  std::vector<Row> rows;
  for (std::size_t k = 0; k < files.size(); ++k) {
    auto cloud = perception::LoadCloud(files[k]);
    if (!cloud) return cli::Fail(cloud.message());
    if (!cloud->has_labels()) return cli::Fail(files[k] + ": no label field (expected labelled clouds)");
    const auto t0 = std::chrono::steady_clock::now();
    auto per = perception::Perceive(*cloud, *opts);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!per) return cli::Fail(files[k] + ": " + per.message());
    Row r;
    r.stem = fs::path(files[k]).stem().string();
    r.category = perception::MosdCategory(r.stem);
    r.s = perception::ScoreSegmentation(*cloud, per->segment_of_point, per->primitive_of_point);
    r.ms = ms;
    rows.push_back(r);
    std::fprintf(stderr, "[%zu/%zu] %s: WOv %.3f, objects %.3f, matched %d/%d, %.1f ms\n", k + 1, files.size(),
                 r.stem.c_str(), r.s.wov, r.s.wov_objects, r.s.objects_matched, r.s.gt_objects, ms);
    if (!out_dir.empty()) {
      std::string text;
      text.reserve(cloud->size() * 8);
      char buf[32];
      for (std::size_t i = 0; i < cloud->size(); ++i) {
        const int prim = per->primitive_of_point[i];
        std::snprintf(buf, sizeof buf, "%d %d\n", per->segment_of_point[i],
                      prim < 0 ? -1 : per->primitives[prim].id);
        text += buf;
      }
      std::ofstream f(out_dir + "/" + r.stem + ".labels", std::ios::binary);
      f << text;
      if (!f) return cli::Fail(out_dir + "/" + r.stem + ".labels: cannot write");
    }
  }

  Agg all;
  std::map<std::string, Agg> by_cat;
  for (const auto& r : rows) {
    all.Add(r);
    if (!r.category.empty()) by_cat[r.category].Add(r);
  }
  std::printf("afford eval segmentation: %s, preset %s (segmentation %s, primitives %s)\n\n", dataset.c_str(),
              opts->name.c_str(), std::string(perception::ToString(opts->segmentation.method)).c_str(),
              std::string(perception::ToString(opts->primitives.method)).c_str());
  std::printf("%-12s %-14s %6s %7s %5s %6s %8s %6s %8s\n", "file", "category", "WOv", "WOv-obj", "over",
              "under", "matched", "cover", "ms");
  for (const auto& r : rows)
    std::printf("%-12s %-14s %6.3f %7.3f %5d %6d %4d/%-3d %6.3f %8.1f\n", r.stem.c_str(),
                r.category.empty() ? "-" : r.category.c_str(), r.s.wov, r.s.wov_objects, r.s.over_segmented,
                r.s.under_segmented, r.s.objects_matched, r.s.gt_objects, r.s.primitive_coverage, r.ms);
  auto print_agg = [](const std::string& name, const Agg& a) {
    const auto j = a.Json();
    std::printf("%-12s %-14s %6.3f %7.3f %5d %6d %4d/%-3d %6.3f %8.1f  (match rate %.3f)\n", name.c_str(),
                (std::to_string(a.files) + " files").c_str(), j["wov"].get<double>(),
                j["wov_objects"].get<double>(), a.over, a.under, a.matched, a.objects,
                j["primitive_coverage"].get<double>(), a.Median(), j["primitive_match_rate"].get<double>());
  };
  std::printf("\n");
  for (const auto& [cat, a] : by_cat) print_agg(cat, a);
  print_agg("ALL", all);
  std::printf("(WOv, WOv-obj: means over files; matched, cover: pooled; ms: median)\n");

  if (!out_dir.empty()) {
    std::ofstream csv(out_dir + "/segmentation.csv");
    csv << "file,category,eval_points,gt_segments,gt_objects,wov,wov_objects,over_segmented,under_segmented,"
           "objects_matched,primitive_match_rate,primitive_coverage,ms\n";
    for (const auto& r : rows) {
      char buf[512];
      std::snprintf(buf, sizeof buf, "%s,%s,%zu,%d,%d,%.6f,%.6f,%d,%d,%d,%.6f,%.6f,%.3f\n", r.stem.c_str(),
                    r.category.c_str(), r.s.eval_points, r.s.gt_segments, r.s.gt_objects, r.s.wov,
                    r.s.wov_objects, r.s.over_segmented, r.s.under_segmented, r.s.objects_matched,
                    r.s.primitive_match_rate, r.s.primitive_coverage, r.ms);
      csv << buf;
    }
    if (!csv) return cli::Fail(out_dir + "/segmentation.csv: cannot write");
    nlohmann::json j = all.Json();
    j["schema"] = "afford.segmentation_eval/1";
    j["dataset"] = dataset;
    j["preset"] = opts->name;
    j["segmentation"] = std::string(perception::ToString(opts->segmentation.method));
    j["primitives"] = std::string(perception::ToString(opts->primitives.method));
    nlohmann::json cats = nlohmann::json::object();
    for (const auto& [cat, a] : by_cat) cats[cat] = a.Json();
    j["categories"] = cats;
    std::ofstream sj(out_dir + "/summary.json");
    sj << j.dump(2) << "\n";
    if (!sj) return cli::Fail(out_dir + "/summary.json: cannot write");
    std::printf("wrote %s/segmentation.csv, %s/summary.json and %zu .labels files\n", out_dir.c_str(),
                out_dir.c_str(), rows.size());
  }
  return 0;
}

}  // namespace afford::cmd
