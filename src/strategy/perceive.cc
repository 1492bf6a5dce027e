// Perceiving a simulated world into the memory (perceive.h).
#include "afford/strategy/perceive.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "afford/fusion/fusion.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/io/primitives_json.h"
#include "afford/perception/pipeline.h"
#include "afford/sim/camera.h"

namespace afford::strategy {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a) { return std::chrono::duration<double, std::milli>(Clock::now() - a).count(); }

// Free-space observations of every primitive of a stored scene (visual
// G-Prismatic as the hypothesis), added to the memory.
Result<std::size_t> AddFreeSpace(memory::Memory* memory, std::int64_t scene_id, const perception::Cloud& cloud,
                                 const fusion::FreeSpaceOptions& o) {
  fusion::FusedScene::Options fo;
  fo.evaluation.bimanual = false;
  fo.evaluation.only = {o.affordance};
  auto loaded = memory::LoadScene(*memory, scene_id, fo);
  if (!loaded) return loaded.error();
  const fusion::FusedScene& f = loaded->fused;
  const int node = f.hierarchy().Find(o.affordance);
  const fusion::PointSet points(cloud.points);
  std::vector<fusion::Observation> obs;
  std::size_t blocked = 0;
  for (std::size_t i = 0; i < f.primitive_count(); ++i) {
    auto r = fusion::CheckFreeSpace(f.primitive(i), f.sampling(i), loaded->fused.evaluator().robot(), points, o,
                                    f.Field(node, i));
    if (!r) return r.error();
    blocked += r->blocked;
    if (r->blocked) obs.push_back(std::move(r->observation));
  }
  if (!obs.empty())
    if (auto ids = memory->AddObservations(scene_id, obs); !ids) return ids.error();
  return blocked;
}

void Crop(const Eigen::AlignedBox3d& box, perception::Cloud* c) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : c->points)
    if (std::isfinite(p.x()) && !box.contains(p.cast<double>())) p.setConstant(nan), ++c->dropped;
}

}  // namespace

Status PerceiveOptions::Validate() const {
  if (threads < 0) return Fail("threads: expected >= 0, got ", threads);
  return free_space_options.Validate();
}

Result<PerceivedScene> PerceiveIntoMemory(const sim::World& world, const std::string& robot,
                                          memory::Memory* memory, const PerceiveOptions& o) {
  if (auto s = o.Validate(); !s) return s.error();
  auto t0 = Clock::now();
  PerceivedScene ps;
  ps.base = world.RobotBase();
  sim::CaptureRequest q;
  q.camera_options.seed = o.seed;
  q.camera_options.noise = o.noise;
  q.camera_options.threads = o.threads;
  perception::PipelineOptions po = perception::RegisteredSceneOptions(o.threads);
  if (!o.file.empty()) {
    auto cloud = perception::LoadCloud(o.file);
    if (!cloud) return cloud.error();
    ps.cloud = std::move(*cloud);
    ps.views = 1;
  } else if (o.view.empty()) {
    auto cloud = sim::CaptureRegistered(world, q, &ps.views);
    if (!cloud) return cloud.error();
    ps.cloud = std::move(*cloud);
  } else {
    q.view = o.view;
    auto views = sim::CaptureViews(world, q);
    if (!views) return views.error();
    ps.views = views->size();
    ps.cloud = std::move(views->front().cloud);
  }
  if (!o.view.empty() || (!o.file.empty() && ps.cloud.organized())) {  // one frame: finer than the registered grid
    po = perception::OrganizedOptions();
    po.up = Eigen::Vector3d::UnitZ();
    po.threads = o.threads;
  }
  if (!o.crop.isEmpty()) Crop(o.crop, &ps.cloud);
  ps.capture_ms = Ms(t0);
  auto per = perception::Perceive(ps.cloud, po);
  if (!per) return Fail(world.name(), ": perception: ", per.message());
  ps.primitives = std::move(per->primitives);
  ps.stages = per->times;
  ps.segment_of_point = std::move(per->segment_of_point);
  ps.primitive_of_point = std::move(per->primitive_of_point);
  ps.perception_ms = Ms(t0);

  t0 = Clock::now();
  io::PrimitiveScene scene;
  scene.primitives = ps.primitives;
  scene.names.assign(scene.primitives.size(), "");
  auto rec = memory::MakeSceneRecord(io::WritePrimitives(scene), world.name(), robot, "", sampling::Options{},
                                     o.name);
  if (!rec) return rec.error();
  auto id = memory->AddScene(*rec);
  if (!id) return id.error();
  ps.scene_id = *id;
  if (o.free_space && !ps.primitives.empty()) {
    auto blocked = AddFreeSpace(memory, ps.scene_id, ps.cloud, o.free_space_options);
    if (!blocked) return blocked.error();
    ps.free_space_blocked = *blocked;
  }
  ps.detection_ms = Ms(t0);
  return ps;
}

}  // namespace afford::strategy
