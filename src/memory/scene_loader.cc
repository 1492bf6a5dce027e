// Scenes <-> fused belief: building scene records from primitives JSON and
// rebuilding a scene's fused belief from its observation log.
#include <chrono>

#include "afford/hierarchy/embodiment.h"
#include "afford/hierarchy/hierarchy.h"
#include "afford/memory/memory.h"

namespace afford::memory {

namespace {
double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Result<hierarchy::Hierarchy> LoadHierarchy(const std::string& path) {
  return path.empty() ? hierarchy::Hierarchy::LoadDefault() : hierarchy::Hierarchy::Load(path);
}
}  // namespace

Result<SceneRecord> MakeSceneRecord(std::string_view primitives_json, std::string_view source_name,
                                    const std::string& robot, const std::string& hierarchy_path,
                                    const sampling::Options& sampling, std::string name) {
  auto scene = io::ParsePrimitives(primitives_json, source_name);
  if (!scene) return scene.error();
  if (scene->primitives.empty()) return Fail(source_name, ": primitives: the scene has no primitives");
  auto h = LoadHierarchy(hierarchy_path);
  if (!h) return h.error();
  auto r = hierarchy::LoadEmbodiment(robot);
  if (!r) return r.error();
  auto cat = fusion::DescribeScene(*h, scene->primitives, sampling);
  if (!cat) return Fail(source_name, ": ", cat.message());
  SceneRecord rec;
  rec.name = std::move(name);
  rec.robot = robot;
  rec.hierarchy = hierarchy_path;
  rec.primitives_json = std::string(primitives_json);
  rec.sampling = sampling;
  rec.catalog = std::move(*cat);
  return rec;
}

Result<LoadedScene> LoadScene(const Memory& memory, std::int64_t scene_id,
                              const fusion::FusedScene::Options& options) {
  const auto t0 = std::chrono::steady_clock::now();
  auto rec = memory.Scene(scene_id);
  if (!rec) return rec.error();
  auto log = memory.Observations(scene_id);
  if (!log) return log.error();
  const double read_ms = MsSince(t0);
  const std::string where = "scene " + std::to_string(scene_id);
  auto prims = io::ParsePrimitives(rec->primitives_json, where + " primitives");
  if (!prims) return prims.error();
  auto h = LoadHierarchy(rec->hierarchy);
  if (!h) return Fail(where, ": ", h.message());
  auto robot = hierarchy::LoadEmbodiment(rec->robot);
  if (!robot) return Fail(where, ": ", robot.message());
  fusion::FusedScene::Options opt = options;
  opt.evaluation.sampling = rec->sampling;
  opt.evaluation.up[0] = prims->up.x();
  opt.evaluation.up[1] = prims->up.y();
  opt.evaluation.up[2] = prims->up.z();
  // The log holds world-frame poses and regions, not sample indices, so a
  // changed sampling (or hierarchy) still fuses; differences are reported as
  // warnings, and what no longer fits (an extensive field of the old size, a
  // node that disappeared) fails the rebuild's validation below, naming it.
  std::vector<std::string> warnings;
  auto now_r = fusion::DescribeScene(*h, prims->primitives, rec->sampling);
  if (!now_r) return Fail(where, ": ", now_r.message());
  const fusion::SceneCatalog& now = *now_r;
  for (const auto& p : rec->catalog.primitives) {
    const auto* q = now.FindPrimitive(p.id);
    if (!q) warnings.push_back(Fail(where, ": primitive ", p.id, " of the catalog is missing from its primitives").message);
    else if (q->samples != p.samples)
      warnings.push_back(Fail(where, ": primitive ", p.id, " has ", q->samples, " samples now, ", p.samples,
                              " when stored (the sampling code changed; observations are re-spread)").message);
  }
  for (const auto& n : rec->catalog.nodes) {
    const auto* m = now.FindNode(n.name);
    if (!m || m->level != n.level)
      warnings.push_back(Fail(where, ": hierarchy node '", n.name, "' is missing or changed level since the scene was stored").message);
  }
  // Sampling, evidence from the log and one evaluation per primitive.
  const auto t1 = std::chrono::steady_clock::now();
  auto fused = fusion::FusedScene::Create(std::move(*h), *robot, prims->primitives, opt, *log);
  if (!fused) return Fail(where, ": ", fused.message());
  LoadedScene out{std::move(*rec), std::move(*prims), std::move(*fused), std::move(*log), read_ms, MsSince(t1),
                  std::move(warnings)};
  return out;
}

}  // namespace afford::memory
