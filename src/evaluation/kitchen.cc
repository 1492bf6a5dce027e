// The thesis's kitchen experiment (kitchen.h, docs/KITCHEN.md).
#include "afford/evaluation/kitchen.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "afford/belief/belief.h"
#include "afford/evaluation/plot.h"
#include "afford/evaluation/synthetic.h"
#include "afford/fusion/fusion.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/hierarchy/hierarchy.h"
#include "afford/perception/labelled.h"
#include "afford/perception/pipeline.h"
#include "afford/perception/registration.h"
#include "afford/selection/pose_candidates.h"
#include "afford/sim/actions.h"
#include "afford/sim/camera.h"
#include "afford/sim/hands.h"
#include "afford/sim/reach.h"
#include "afford/sim/validate.h"
#include "afford/sim/world.h"

namespace afford::evaluation::kitchen {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kNode = "G-Prismatic";

double Ms(Clock::time_point a) { return std::chrono::duration<double, std::milli>(Clock::now() - a).count(); }



// A pose of a scene: primitive index and pose index in its sampling.
struct PoseRef {
  std::uint32_t prim = 0, pose = 0;
  bool operator<(const PoseRef& o) const { return prim != o.prim ? prim < o.prim : pose < o.pose; }
};

// One perceived scene and what the experiment knows about it.
struct Scene {
  std::string name;
  std::vector<geometry::Primitive> primitives;
  std::vector<std::vector<char>> skip;  // (prim)(pose): unreachable or untyped
  std::vector<PoseRef> sample;          // ground-truth sample
  std::vector<std::size_t> original;    // (primitives) index among all perceived ones
  std::vector<sim::Outcome> truth;      // (sample)
  SegmentationSummary summary;
};

Result<fusion::FusedScene> MakeFused(const Scene& s, const hierarchy::Embodiment& robot) {
  auto h = hierarchy::Hierarchy::LoadDefault();
  if (!h) return h.error();
  fusion::FusedScene::Options fo;
  fo.evaluation.bimanual = false;
  fo.evaluation.only = {kNode};
  fo.evaluation.threads = 1;
  return fusion::FusedScene::Create(std::move(*h), robot, s.primitives, fo);
}

// A World with one hand and its action runner, per thread.
struct Actor {
  std::unique_ptr<sim::World> world;
  std::unique_ptr<sim::ActionRunner> runner;
  static Result<Actor> Make(const std::string& path, const hierarchy::Embodiment& robot) {
    sim::ActionOptions ao;
    ao.hands.hands = 1;
    auto w = sim::World::Load(path, sim::HandsMjcf(robot, ao.hands));
    if (!w) return w.error();
    Actor a;
    a.world = std::make_unique<sim::World>(std::move(*w));
    auto r = sim::ActionRunner::Create(a.world.get(), robot, ao);
    if (!r) return r.error();
    a.runner = std::make_unique<sim::ActionRunner>(std::move(*r));
    return a;
  }
  Result<sim::ActionResult> Grasp(const Eigen::Isometry3d& X) {
    sim::ActionRequest q;
    q.type = sim::ActionType::kGrasp;
    q.X_WE = sim::RigidPose::FromIsometry(X);
    return runner->Run(q);
  }
};

// Runs jobs 0..n-1 on `threads` threads, each with its own Actor.
Status ParallelFor(int n, int threads, const std::string& world, const hierarchy::Embodiment& robot,
                   const std::function<Status(int, Actor&)>& job) {
  std::atomic<int> next{0};
  std::mutex m;
  Status first;
  auto worker = [&]() {
    auto actor = Actor::Make(world, robot);
    if (!actor) {
      std::lock_guard<std::mutex> l(m);
      if (first.ok()) first = actor.error();
      return;
    }
    for (int i; (i = next++) < n;) {
      Status s = job(i, *actor);
      if (!s) {
        std::lock_guard<std::mutex> l(m);
        if (first.ok()) first = s;
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return first;
}

// Candidates (reachable, typed) and the stratified ground-truth sample.
void ChooseSample(const fusion::FusedScene& f, int node, const sim::Reach& reach, const Options& o, Scene* s) {
  std::map<std::pair<std::size_t, int>, std::vector<PoseRef>> strata;
  s->skip.assign(f.primitive_count(), {});
  for (std::size_t i = 0; i < f.primitive_count(); ++i) {
    const auto& smp = f.sampling(i);
    const bool typed = sim::CheckPrimitiveType(sim::ActionType::kGrasp, f.primitive(i)).ok();
    const belief::Field* fld = f.Field(node, i);
    s->skip[i].assign(smp.size(), 1);
    s->summary.poses += smp.size();
    for (std::size_t j = 0; typed && fld && j < smp.size(); ++j) {
      if (!reach.Check(sim::RigidPose::FromIsometry(smp.Pose(j))).reachable) continue;
      s->skip[i][j] = 0;
      ++s->summary.candidates;
      const double e = fld->b[j] + 0.5 * (1.0 - fld->b[j] - fld->d[j]);
      const int bin = std::min(o.e_bins - 1, static_cast<int>(e * o.e_bins));
      strata[{i, bin}].push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    }
  }
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ull + 17);
  for (auto& [key, v] : strata) std::shuffle(v.begin(), v.end(), rng);
  // Round-robin over the strata until the sample is full or they run dry.
  for (std::size_t k = 0; s->sample.size() < static_cast<std::size_t>(o.samples); ++k) {
    bool any = false;
    for (auto& [key, v] : strata) {
      if (k >= v.size() || s->sample.size() >= static_cast<std::size_t>(o.samples)) continue;
      s->sample.push_back(v[k]);
      any = true;
    }
    if (!any) break;
  }
  std::sort(s->sample.begin(), s->sample.end());
}

// What a grasp acted on, by the world's annotation: a body named *_handle,
// a loose object (its root has a free joint), or anything else.
const char* KindOf(const sim::World& w, const std::string& body) {
  const int id = w.BodyId(body);
  if (body.size() >= 7 && body.compare(body.size() - 7, 7, "_handle") == 0) return "handle";
  if (id > 0 && w.bodies()[w.bodies()[id].root].free) return "object";
  return "other";
}

void Annotate(const sim::World& w, const sim::ActionResult& r, Agreement* a) {
  if (r.outcome == sim::Outcome::kInconclusive) return void(++a->inconclusive);
  const bool ok = r.outcome == sim::Outcome::kConfirmed;
  const std::string kind = KindOf(w, r.target);
  if (kind == "handle") {
    ++(ok ? a->handle_confirmed : a->handle_refuted);
  } else if (kind == "object") {
    ++(ok ? a->object_confirmed : a->object_refuted);
  } else {
    ++(ok ? a->other_confirmed : a->other_refuted);
  }
}

struct Score {
  synthetic::MacroScores macro;
  double uncertainty = 0, precision_positive = 0, recall_positive = 0;
  std::size_t predicted_positive = 0;
};

// Scores node's fused field on the sample (inconclusive samples left out).
Score ScoreScene(const fusion::FusedScene& f, int node, const Scene& s) {
  synthetic::Confusion c;
  double usum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < s.sample.size(); ++k) {
    if (s.truth[k] == sim::Outcome::kInconclusive) continue;
    const belief::Field* fld = f.Field(node, s.sample[k].prim);
    const float b = fld ? fld->b[s.sample[k].pose] : 0.f, d = fld ? fld->d[s.sample[k].pose] : 0.f;
    ++c.count[b >= d ? 1 : 0][s.truth[k] == sim::Outcome::kConfirmed ? 1 : 0];
    usum += 1.0 - b - d;
    ++n;
  }
  Score r;
  r.macro = synthetic::Macro(c);
  r.uncertainty = n ? usum / static_cast<double>(n) : 0;
  const double tp = static_cast<double>(c.count[1][1]);
  r.predicted_positive = c.count[1][1] + c.count[1][0];
  r.precision_positive = r.predicted_positive ? tp / static_cast<double>(r.predicted_positive) : 0;
  const double pos = static_cast<double>(c.count[1][1] + c.count[0][1]);
  r.recall_positive = pos > 0 ? tp / pos : 0;
  return r;
}

// A grasp's outcome and the body it acted on.
struct Known {
  sim::Outcome outcome = sim::Outcome::kInconclusive;
  std::string body;
};

// Shared outcome cache of one scene: (prim, pose) → what the grasp there gave.
class OutcomeCache {
 public:
  bool Find(PoseRef p, Known* k) {
    std::lock_guard<std::mutex> l(m_);
    auto it = map_.find(p);
    if (it == map_.end()) return false;
    *k = it->second;
    return true;
  }
  void Put(PoseRef p, const sim::ActionResult& r) {
    std::lock_guard<std::mutex> l(m_);
    map_.emplace(p, Known{r.outcome, r.target});
  }

 private:
  std::mutex m_;
  std::map<PoseRef, Known> map_;
};

}  // namespace

double Agreement::HandleRecall() const {
  const std::size_t n = handle_confirmed + handle_refuted;
  return n ? static_cast<double>(handle_confirmed) / static_cast<double>(n) : 0;
}

double Agreement::HandlePrecision() const {
  const std::size_t n = handle_confirmed + object_confirmed + other_confirmed;
  return n ? static_cast<double>(handle_confirmed) / static_cast<double>(n) : 0;
}

Status Options::Validate() const {
  if (rounds < 0) return Fail("rounds: expected >= 0, got ", rounds);
  if (runs < 1) return Fail("runs: expected >= 1, got ", runs);
  if (samples < 1) return Fail("samples: expected >= 1, got ", samples);
  if (e_bins < 1) return Fail("e_bins: expected >= 1, got ", e_bins);
  if (!(eta >= 0 && eta <= 1)) return Fail("eta: expected a number in [0, 1], got ", eta);
  if (threads < 0) return Fail("threads: expected >= 0, got ", threads);
  if (!(std::fabs(stand) <= 10)) return Fail("stand: expected metres in [-10, 10], got ", stand);
  if (strategies.empty()) return Fail("strategies: expected at least one");
  for (int c : checkpoints)
    if (c < 0) return Fail("checkpoints: expected counts >= 0, got ", c);
  for (const auto& s : segmentations)
    if (s != "world" && s != "afford") return Fail("segmentation: expected world or afford, got '", s, "'");
  if (segmentations.empty()) return Fail("segmentations: expected at least one");
  return free_space.Validate();
}

namespace {

struct Setup {
  std::string world_path;
  hierarchy::Embodiment robot;
  perception::Cloud cloud;  // registered
  std::unique_ptr<sim::Reach> reach;
};

Result<Setup> Capture(const Options& o, Report* rep) {
  const auto t0 = Clock::now();
  Setup s;
  auto path = sim::ResolveWorldPath(o.world, hierarchy::DataDir());
  if (!path) return path.error();
  s.world_path = *path;
  auto robot = hierarchy::LoadEmbodiment(o.robot);
  if (!robot) return robot.error();
  s.robot = std::move(*robot);
  auto world = sim::World::Load(s.world_path);
  if (!world) return world.error();
  sim::CaptureRequest q;
  q.camera_options.seed = o.seed;
  q.camera_options.threads = o.threads;
  auto merged = sim::CaptureRegistered(*world, q, &rep->views);
  if (!merged) return merged.error();
  s.cloud = std::move(*merged);
  rep->points = s.cloud.finite();
  sim::RigidPose base = world->RobotBase();
  base.t += base.R * Eigen::Vector3d(o.stand, 0, 0);
  for (int k = 0; k < 3; ++k) rep->stand[k] = base.t[k];
  s.reach = std::make_unique<sim::Reach>(s.robot.reach, base);
  rep->capture_ms = Ms(t0);
  return s;
}

Result<Scene> PerceiveScene(const std::string& name, const Setup& s, const Options& o) {
  const auto t0 = Clock::now();
  const perception::PipelineOptions po = perception::RegisteredSceneOptions(o.threads);
  auto p = name == "world" ? perception::PerceiveFromLabels(s.cloud, po) : perception::Perceive(s.cloud, po);
  if (!p) return Fail(name, " segmentation: ", p.message());
  Scene sc;
  sc.name = name;
  sc.primitives = std::move(p->primitives);
  sc.summary.name = name;
  sc.summary.primitives = sc.primitives.size();
  sc.summary.perceive_ms = Ms(t0);
  return sc;
}

// Drops the primitives without a candidate pose: they are never validated
// nor scored, so the rounds need not evaluate them (no score changes).
void KeepReachable(Scene* sc) {
  std::vector<int> index(sc->primitives.size(), -1);
  std::vector<geometry::Primitive> kept;
  std::vector<std::vector<char>> skip;
  for (std::size_t i = 0; i < sc->primitives.size(); ++i) {
    if (std::find(sc->skip[i].begin(), sc->skip[i].end(), 0) == sc->skip[i].end()) continue;
    index[i] = static_cast<int>(kept.size());
    sc->original.push_back(i);
    kept.push_back(std::move(sc->primitives[i]));
    skip.push_back(std::move(sc->skip[i]));
  }
  sc->primitives = std::move(kept);
  sc->skip = std::move(skip);
  for (PoseRef& p : sc->sample) p.prim = static_cast<std::uint32_t>(index[p.prim]);
  sc->summary.reachable_primitives = sc->primitives.size();
}

// Runs the grasp at every sample pose; fills truth, agreement and the cache.
Status GroundTruth(const Setup& s, const Options& o, Scene* sc, OutcomeCache* cache, std::size_t* actions) {
  const auto t0 = Clock::now();
  auto f = MakeFused(*sc, s.robot);
  if (!f) return f.error();
  const int node = f->hierarchy().Find(kNode);
  ChooseSample(*f, node, *s.reach, o, sc);
  const fusion::FusedScene& full = *f;
  KeepReachable(sc);
  sc->truth.assign(sc->sample.size(), sim::Outcome::kInconclusive);
  std::vector<sim::ActionResult> results(sc->sample.size());
  std::atomic<int> done{0};
  std::mutex pm;
  const int n = static_cast<int>(sc->sample.size());
  Status st = ParallelFor(n, o.threads, s.world_path, s.robot, [&](int k, Actor& a) -> Status {
    auto r = a.Grasp(full.sampling(sc->original[sc->sample[k].prim]).Pose(sc->sample[k].pose));
    if (!r) return r.error();
    results[k] = std::move(*r);
    const int d = ++done;
    if (o.progress && (d % 250 == 0 || d == n)) {
      std::lock_guard<std::mutex> l(pm);
      o.progress(sc->name + " ground truth: " + std::to_string(d) + "/" + std::to_string(n) + " grasps");
    }
    return {};
  });
  if (!st) return st;
  auto world = sim::World::Load(s.world_path);  // for body names in the annotation
  if (!world) return world.error();
  for (std::size_t k = 0; k < results.size(); ++k) {
    sc->truth[k] = results[k].outcome;
    cache->Put(sc->sample[k], results[k]);
    Annotate(*world, results[k], &sc->summary.agreement);
    sc->summary.positives += results[k].outcome == sim::Outcome::kConfirmed;
  }
  sc->summary.samples = sc->sample.size();
  sc->summary.ground_truth_ms = Ms(t0);
  *actions += results.size();
  return {};
}

// Scores before validation without and with the free-space evidence.
Status FreeSpace(const Setup& s, const Options& o, const Scene& sc, Report* rep) {
  auto f = MakeFused(sc, s.robot);
  if (!f) return f.error();
  const int node = f->hierarchy().Find(kNode);
  const fusion::PointSet points(s.cloud.points);
  std::vector<fusion::Observation> obs;
  std::size_t blocked = 0;
  for (std::size_t i = 0; i < f->primitive_count(); ++i) {
    auto r = fusion::CheckFreeSpace(f->primitive(i), f->sampling(i), s.robot, points, o.free_space,
                                    f->Field(node, i));
    if (!r) return r.error();
    blocked += r->blocked;
    if (r->blocked) obs.push_back(std::move(r->observation));
  }
  for (int with = 0; with < 2; ++with) {
    if (with)
      for (const auto& ob : obs)
        if (auto a = f->Add(ob); !a) return a.error();
    const Score sco = ScoreScene(*f, node, sc);
    FreeSpaceRow row;
    row.segmentation = sc.name;
    row.free_space = with;
    row.precision = sco.macro.precision;
    row.recall = sco.macro.recall;
    row.f1 = sco.macro.f1;
    row.precision_positive = sco.precision_positive;
    row.recall_positive = sco.recall_positive;
    row.predicted_positive = sco.predicted_positive;
    row.blocked = with ? blocked : 0;
    rep->free_space.push_back(row);
  }
  return {};
}

}  // namespace

namespace {

struct JobResult {
  std::vector<Score> at;  // per reported checkpoint
  std::vector<Pick> picks;
  std::size_t actions = 0;
};

// The pick of round r (0-based) at pose j of primitive pi, before its outcome.
Pick MakePick(const fusion::FusedScene& f, int node, std::size_t pi, std::size_t j, int round, const Known& k,
              const sim::World& w) {
  Pick p;
  p.round = round + 1;
  p.primitive = f.primitive(pi).id;
  p.pose = static_cast<std::uint32_t>(j);
  const Eigen::Vector3d t = f.sampling(pi).Pose(j).translation();
  for (int a = 0; a < 3; ++a) p.position[a] = t[a];
  const belief::Field* fld = f.Field(node, pi);
  p.b = fld->b[j];
  p.d = fld->d[j];
  p.u = 1.0 - p.b - p.d;
  p.outcome = std::string(sim::ToString(k.outcome));
  p.body = k.body;
  p.kind = KindOf(w, k.body);
  return p;
}

// One validation run of one strategy on one scene.
Result<JobResult> ValidationRun(const Setup& s, const Options& o, const Scene& sc, selection::Strategy strategy,
                                 int run, const std::vector<int>& checkpoints, OutcomeCache* cache, Actor* actor) {
  auto f = MakeFused(sc, s.robot);
  if (!f) return f.error();
  const int node = f->hierarchy().Find(kNode);
  selection::Options so;
  so.strategy = strategy;
  so.kernel_sigma = 1.0;  // the candidates' points are in kernel units (pose_candidates.h)
  std::mt19937_64 rng(o.seed * 1000003ull + static_cast<std::uint64_t>(run));
  std::vector<std::vector<char>> skip = sc.skip;
  std::vector<fusion::Observation> log;
  JobResult out;
  std::size_t next = 0;
  auto record = [&](int done) {
    while (next < checkpoints.size() && checkpoints[next] <= done) out.at.push_back(ScoreScene(*f, node, sc)), ++next;
  };
  record(0);
  for (int r = 0; r < o.rounds && next < checkpoints.size(); ++r) {
    auto next = selection::ChoosePose(*f, log, node, 0,
                                      [&](std::size_t i, std::size_t j) { return skip[i][j] != 0; }, so, rng);
    if (!next) return next.error();
    if (!next->found) break;  // nothing left to try
    const std::size_t pi = next->primitive_index, j = next->pose;
    const PoseRef ref{static_cast<std::uint32_t>(pi), static_cast<std::uint32_t>(j)};
    const Eigen::Isometry3d X = f->sampling(pi).Pose(j);
    Known known;
    if (!cache->Find(ref, &known)) {
      auto res = actor->Grasp(X);
      if (!res) return res.error();
      known = {res->outcome, res->target};
      cache->Put(ref, *res);
      ++out.actions;
    }
    const sim::Outcome outcome = known.outcome;
    out.picks.push_back(MakePick(*f, node, pi, j, r, known, *actor->world));
    if (outcome == sim::Outcome::kInconclusive) {
      skip[pi][j] = 1;
    } else {
      fusion::Observation ob = fusion::Selective(kNode, f->primitive(pi).id, sim::ObservationPose(sim::RigidPose::FromIsometry(X)),
                                                 outcome == sim::Outcome::kConfirmed, o.eta);
      ob.source = fusion::Source::kValidation;
      ob.action = "validate-grasp";
      if (auto a = f->Add(ob); !a) return a.error();
      log.push_back(std::move(ob));
    }
    record(r + 1);
  }
  while (out.at.size() < checkpoints.size()) out.at.push_back(ScoreScene(*f, node, sc));  // ran dry
  return out;
}

Status Rounds(const Setup& s, const Options& o, const std::vector<Scene>& scenes,
              std::vector<std::unique_ptr<OutcomeCache>>& caches, Report* rep) {
  std::vector<int> cps;
  for (int c : o.checkpoints)
    if (c <= o.rounds) cps.push_back(c);
  std::sort(cps.begin(), cps.end());
  cps.erase(std::unique(cps.begin(), cps.end()), cps.end());
  const int ns = static_cast<int>(o.strategies.size());
  const int jobs = static_cast<int>(scenes.size()) * ns * o.runs;
  std::vector<JobResult> results(jobs);
  std::atomic<int> done{0};
  std::mutex pm;
  Status st = ParallelFor(jobs, o.threads, s.world_path, s.robot, [&](int k, Actor& a) -> Status {
    const int si = k / (ns * o.runs), gi = (k / o.runs) % ns, run = k % o.runs;
    auto r = ValidationRun(s, o, scenes[si], o.strategies[gi], run, cps, caches[si].get(), &a);
    if (!r) return r.error();
    results[k] = std::move(*r);
    const int d = ++done;
    if (o.progress) {
      std::lock_guard<std::mutex> l(pm);
      o.progress("validation runs: " + std::to_string(d) + "/" + std::to_string(jobs) + " (" + scenes[si].name +
                 ", " + std::string(selection::ToString(o.strategies[gi])) + ", run " + std::to_string(run) + ")");
    }
    return {};
  });
  if (!st) return st;
  for (int si = 0; si < static_cast<int>(scenes.size()); ++si)
    for (int gi = 0; gi < ns; ++gi)
      for (std::size_t c = 0; c < cps.size(); ++c) {
        Row row;
        row.strategy = std::string(selection::ToString(o.strategies[gi]));
        row.segmentation = scenes[si].name;
        row.validations = cps[c];
        row.runs = o.runs;
        for (int run = 0; run < o.runs; ++run) {
          const Score& sc = results[(si * ns + gi) * o.runs + run].at[c];
          row.precision += sc.macro.precision / o.runs;
          row.recall += sc.macro.recall / o.runs;
          row.f1 += sc.macro.f1 / o.runs;
          row.uncertainty_mean += sc.uncertainty / o.runs;
        }
        rep->rows.push_back(row);
      }
  for (int si = 0; si < static_cast<int>(scenes.size()); ++si)
    for (int gi = 0; gi < ns; ++gi)
      for (int run = 0; run < o.runs; ++run)
        for (Pick p : results[(si * ns + gi) * o.runs + run].picks) {
          p.strategy = std::string(selection::ToString(o.strategies[gi]));
          p.segmentation = scenes[si].name;
          p.run = run;
          rep->picks.push_back(std::move(p));
        }
  for (const auto& r : results) rep->actions += r.actions;
  return {};
}

}  // namespace

Result<Report> Run(const Options& in) {
  if (auto s = in.Validate(); !s) return s.error();
  const auto t0 = Clock::now();
  Options o = in;
  if (o.threads == 0) o.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  Report rep;
  rep.threads = o.threads;
  rep.seed = o.seed;
  auto setup = Capture(o, &rep);
  if (!setup) return setup.error();
  if (o.progress)
    o.progress("captured " + std::to_string(rep.views) + " views, " + std::to_string(rep.points) + " registered points");
  std::vector<Scene> scenes;
  std::vector<std::unique_ptr<OutcomeCache>> caches;
  for (const auto& name : o.segmentations) {
    auto sc = PerceiveScene(name, *setup, o);
    if (!sc) return sc.error();
    caches.push_back(std::make_unique<OutcomeCache>());
    if (auto s = GroundTruth(*setup, o, &*sc, caches.back().get(), &rep.actions); !s) return s.error();
    if (auto s = FreeSpace(*setup, o, *sc, &rep); !s) return s.error();
    if (o.progress)
      o.progress(name + " segmentation: " + std::to_string(sc->summary.primitives) + " primitives, " +
                 std::to_string(sc->summary.candidates) + " reachable poses, " + std::to_string(sc->summary.positives) +
                 "/" + std::to_string(sc->summary.samples) + " sample poses graspable");
    rep.segmentations.push_back(sc->summary);
    scenes.push_back(std::move(*sc));
  }
  const auto t1 = Clock::now();
  if (auto s = Rounds(*setup, o, scenes, caches, &rep); !s) return s.error();
  rep.rounds_ms = Ms(t1);
  rep.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return rep;
}

std::string ToCsv(const Report& r) {
  std::string s = "strategy,segmentation,validations,precision,recall,f1,uncertainty_mean,runs\n";
  char buf[256];
  for (const Row& w : r.rows) {
    std::snprintf(buf, sizeof buf, "%s,%s,%d,%.6f,%.6f,%.6f,%.6f,%d\n", w.strategy.c_str(), w.segmentation.c_str(),
                  w.validations, w.precision, w.recall, w.f1, w.uncertainty_mean, w.runs);
    s += buf;
  }
  return s;
}

namespace {

// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string CsvField(const std::string& v) {
  if (v.find_first_of(",\"\r\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string PicksCsv(const Report& r) {
  std::string s = "strategy,segmentation,run,round,primitive,pose,x,y,z,b,d,u,outcome,body,kind\n";
  char buf[256];
  for (const Pick& p : r.picks) {
    std::snprintf(buf, sizeof buf, "%s,%s,%d,%d,%u,%u,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,", p.strategy.c_str(),
                  p.segmentation.c_str(), p.run, p.round, p.primitive, p.pose, p.position[0], p.position[1],
                  p.position[2], p.b, p.d, p.u, p.outcome.c_str());
    s += buf + CsvField(p.body) + "," + p.kind + "\n";
  }
  return s;
}

std::vector<PickSummary> SummarizePicks(const Report& r) {
  std::vector<PickSummary> out;
  for (const Row& w : r.rows) {
    if (!out.empty() && out.back().strategy == w.strategy && out.back().segmentation == w.segmentation) continue;
    PickSummary m;
    m.strategy = w.strategy;
    m.segmentation = w.segmentation;
    std::vector<std::uint32_t> prims;
    for (const Pick& p : r.picks) {
      if (p.strategy != w.strategy || p.segmentation != w.segmentation) continue;
      ++m.picks;
      m.handle += p.kind == "handle";
      m.object += p.kind == "object";
      m.other += p.kind == "other";
      m.confirmed += p.outcome == "confirmed";
      m.inconclusive += p.outcome == "inconclusive";
      m.e_mean += belief::Expected(belief::MassD{p.b, p.d});
      m.u_mean += p.u;
      prims.push_back(p.primitive);
    }
    std::sort(prims.begin(), prims.end());
    m.primitives = static_cast<std::size_t>(std::unique(prims.begin(), prims.end()) - prims.begin());
    if (m.picks) m.e_mean /= double(m.picks), m.u_mean /= double(m.picks);
    out.push_back(m);
  }
  return out;
}

std::string FreeSpaceCsv(const Report& r) {
  std::string s =
      "segmentation,free_space,precision,recall,f1,precision_positive,recall_positive,predicted_positive,blocked\n";
  char buf[256];
  for (const FreeSpaceRow& w : r.free_space) {
    std::snprintf(buf, sizeof buf, "%s,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%zu,%zu\n", w.segmentation.c_str(),
                  w.free_space ? "on" : "off", w.precision, w.recall, w.f1, w.precision_positive, w.recall_positive,
                  w.predicted_positive, w.blocked);
    s += buf;
  }
  return s;
}

std::string ToSvg(const Report& r) {
  plot::Figure fig;
  char buf[256];
  std::snprintf(buf, sizeof buf, "afford eval kitchen: G-Prismatic validated by grasping (%d runs, seed %llu)",
                r.rows.empty() ? 0 : r.rows[0].runs, static_cast<unsigned long long>(r.seed));
  fig.title = buf;
  fig.x_label = "validations";
  fig.panels = {{"macro F1", 1.0}, {"mean uncertainty u", 1.0}};
  std::vector<std::string> strategies, segmentations;
  for (const Row& w : r.rows) {
    const std::string label = w.strategy + ", " + w.segmentation + " segmentation";
    if (fig.series.empty() || fig.series.back().label != label) {
      for (auto* v : {&strategies, &segmentations}) {
        const std::string& key = v == &strategies ? w.strategy : w.segmentation;
        if (std::find(v->begin(), v->end(), key) == v->end()) v->push_back(key);
      }
      plot::Series se;
      se.label = label;
      se.color = static_cast<int>(std::find(strategies.begin(), strategies.end(), w.strategy) - strategies.begin());
      se.dash = static_cast<int>(std::find(segmentations.begin(), segmentations.end(), w.segmentation) -
                                 segmentations.begin());
      se.y.resize(2);
      fig.series.push_back(std::move(se));
    }
    fig.series.back().x.push_back(w.validations);
    fig.series.back().y[0].push_back(w.f1);
    fig.series.back().y[1].push_back(w.uncertainty_mean);
  }
  return plot::ToSvg(fig);
}

}  // namespace afford::evaluation::kitchen
