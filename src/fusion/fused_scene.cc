// The fused belief of a scene: evidence fields per node, kept up to date
// incrementally with the hierarchy engine (SPEC §7 evidence semantics).
#include <algorithm>
#include <set>

#include "afford/fusion/fusion.h"

namespace afford::fusion {

namespace {

using hierarchy::Level;

Status CheckIds(std::span<const geometry::Primitive> primitives) {
  std::set<int> ids;
  for (const auto& p : primitives)
    if (!ids.insert(p.id).second) return Fail("scene: primitive id ", p.id, " appears twice");
  return {};
}

std::vector<SceneCatalog::NodeInfo> NodeInfos(const hierarchy::Hierarchy& h) {
  std::vector<SceneCatalog::NodeInfo> out;
  for (const auto& n : h.nodes()) out.push_back({n.name, n.level});
  return out;
}

hierarchy::PairObservation ToPair(const Observation& o) {
  hierarchy::PairObservation p{};
  p.x1 = o.pose;
  p.x2 = o.pose2;
  p.outcome = o.outcome;
  p.eta = o.eta;
  p.kernel = o.kernel;
  return p;
}

}  // namespace

Result<SceneCatalog> DescribeScene(const hierarchy::Hierarchy& h,
                                   std::span<const geometry::Primitive> primitives,
                                   const sampling::Options& sampling) {
  if (Status s = sampling.Validate(); !s) return s.error();
  if (Status s = CheckIds(primitives); !s) return s.error();
  SceneCatalog c;
  c.nodes = NodeInfos(h);
  for (const auto& p : primitives) {
    auto s = sampling::Sample(p, sampling);
    if (!s) return s.error();
    c.primitives.push_back({p.id, s->size()});
  }
  return c;
}

Status FusedScene::Options::Validate() const {
  if (!(cutoff > 0 && cutoff < 1)) return Fail("fusion options: cutoff: expected a number in (0, 1), got ", cutoff);
  if (!(index_cell > 0)) return Fail("fusion options: index_cell: expected a positive number, got ", index_cell);
  if (Status s = evaluation.Validate(); !s) return Fail("fusion options: evaluation: ", s.message());
  return {};
}

FusedScene::FusedScene(FusedScene&&) noexcept = default;
FusedScene& FusedScene::operator=(FusedScene&&) noexcept = default;
FusedScene::~FusedScene() = default;

Result<FusedScene> FusedScene::Create(hierarchy::Hierarchy h, hierarchy::Embodiment robot,
                                      std::vector<geometry::Primitive> primitives) {
  return Create(std::move(h), std::move(robot), std::move(primitives), Options{});
}

Result<FusedScene> FusedScene::Create(hierarchy::Hierarchy h, hierarchy::Embodiment robot,
                                      std::vector<geometry::Primitive> primitives,
                                      const Options& options) {
  return Create(std::move(h), std::move(robot), std::move(primitives), options, {});
}

Result<FusedScene> FusedScene::Create(hierarchy::Hierarchy h, hierarchy::Embodiment robot,
                                      std::vector<geometry::Primitive> primitives,
                                      const Options& options, std::span<const Observation> log) {
  if (Status s = options.Validate(); !s) return s.error();
  if (Status s = CheckIds(primitives); !s) return s.error();
  FusedScene f;
  f.options_ = options;
  f.options_.evaluation.keep_fields = true;
  f.h_ = std::make_unique<hierarchy::Hierarchy>(std::move(h));
  auto ev = hierarchy::Evaluator::Create(*f.h_, robot, f.options_.evaluation);
  if (!ev) return ev.error();
  f.evaluator_ = std::make_unique<hierarchy::Evaluator>(std::move(*ev));
  f.primitives_ = std::move(primitives);
  const std::size_t P = f.primitives_.size();
  f.samplings_.reserve(P);
  for (const auto& p : f.primitives_) {
    auto s = sampling::Sample(p, f.options_.evaluation.sampling);
    if (!s) return s.error();
    f.samplings_.push_back(std::move(*s));
  }
  f.indices_.resize(P);
  for (std::size_t i = 0; i < P; ++i) f.indices_[i] = ContactIndex(f.samplings_[i], f.options_.index_cell);
  f.evidence_.assign(P, {});
  f.results_.resize(P);
  f.dirty_.assign(P, false);
  f.catalog_ = f.Catalog();
  if (Status st = f.ApplyLog(log); !st) return st.error();
  for (std::size_t i = 0; i < P; ++i)
    f.results_[i] = f.evaluator_->Evaluate(f.primitives_[i], f.samplings_[i], &f.evidence_[i]);
  return f;
}

SceneCatalog FusedScene::Catalog() const {
  SceneCatalog c;
  c.nodes = NodeInfos(*h_);
  for (std::size_t i = 0; i < primitives_.size(); ++i)
    c.primitives.push_back({primitives_[i].id, samplings_[i].size()});
  return c;
}

Status FusedScene::Check(const Observation& o) const { return CheckWith(catalog_, o); }

Status FusedScene::CheckWith(const SceneCatalog& catalog, const Observation& o) const {
  Status s = CheckObservation(catalog, o);
  if (!s) return s;
  const int node = h_->Find(o.affordance);
  if (!evaluator_->active()[static_cast<std::size_t>(node)])
    return Fail("observation: affordance '", o.affordance, "' is not evaluated (EvaluationOptions::only)");
  if (h_->nodes()[static_cast<std::size_t>(node)].level == Level::kPair && !options_.evaluation.bimanual)
    return Fail("observation: affordance '", o.affordance, "' is pair-level but bimanual evaluation is off");
  return {};
}

int FusedScene::PrimitiveIndex(int primitive_id) const {
  for (std::size_t i = 0; i < primitives_.size(); ++i)
    if (primitives_[i].id == primitive_id) return static_cast<int>(i);
  return -1;
}

const belief::Field* FusedScene::Field(int node, std::size_t i) const {
  if (node < 0 || static_cast<std::size_t>(node) >= h_->nodes().size() || i >= results_.size()) return nullptr;
  const auto& f = results_[i].fields[static_cast<std::size_t>(node)];
  return f.size() == samplings_[i].size() && f.size() > 0 ? &f : nullptr;
}

FuseReport FusedScene::ApplyEvidence(const Observation& o, std::size_t prim, int node,
                                     std::vector<std::uint32_t>* touched, bool* full) {
  FuseReport rep;
  touched->clear();
  *full = false;
  const std::size_t K = h_->nodes().size();
  const Level level = h_->nodes()[static_cast<std::size_t>(node)].level;
  hierarchy::NodeEvidence& ev = evidence_[prim];
  switch (level) {
    case Level::kPrimitive: {
      const belief::Mass m = belief::SpreadObservation(1.0f, o.outcome, o.eta);
      if (m.b == 0.0f && m.d == 0.0f) break;  // vacuous: changes nothing
      if (ev.primitive.empty()) ev.primitive.assign(K, belief::Vacuous<float>());
      const auto c = belief::Dempster(ev.primitive[static_cast<std::size_t>(node)], m);
      ev.primitive[static_cast<std::size_t>(node)] = c.m;
      rep.reached = 1;
      rep.conflict_sum = c.conflict;
      rep.total_conflicts = c.total_conflict ? 1 : 0;
      *full = true;
      break;
    }
    case Level::kPose: {
      const sampling::Sampling& s = samplings_[prim];
      Spread(o, s, &indices_[prim], options_.cutoff, &poses_scratch_, &mass_scratch_);
      if (poses_scratch_.empty()) break;
      if (ev.pose.empty()) ev.pose.resize(K);
      belief::Field& f = ev.pose[static_cast<std::size_t>(node)];
      if (f.size() != s.size()) f.assign(s.size(), belief::Vacuous<float>());
      rep.total_conflicts = CombineAt(&f, poses_scratch_, mass_scratch_, &rep.conflict_sum);
      rep.reached = poses_scratch_.size();
      touched->assign(poses_scratch_.begin(), poses_scratch_.end());
      break;
    }
    case Level::kPair: {
      if (o.eta == 0.0f || (o.outcome.b == 0.0f && o.outcome.d == 0.0f)) break;
      if (ev.pair.empty()) ev.pair.resize(K);
      ev.pair[static_cast<std::size_t>(node)].push_back(ToPair(o));
      rep.reached = 1;
      break;
    }
  }
  return rep;
}

Result<FuseReport> FusedScene::Add(const Observation& o) {
  if (Status s = Check(o); !s) return s.error();
  const std::size_t prim = static_cast<std::size_t>(PrimitiveIndex(o.primitive_id));
  const int node = h_->Find(o.affordance);
  std::vector<std::uint32_t> touched;
  bool full = false;
  FuseReport rep = ApplyEvidence(o, prim, node, &touched, &full);
  ++observations_;
  total_conflicts_ += rep.total_conflicts;
  if (rep.reached == 0) return rep;  // nothing changed
  dirty_[prim] = true;
  const std::size_t N = samplings_[prim].size();
  // Re-evaluate: the reached poses only, unless most of the primitive changed.
  if (full || touched.size() * 2 > N) {
    results_[prim] = evaluator_->Evaluate(primitives_[prim], samplings_[prim], &evidence_[prim]);
    rep.full_reevaluation = true;
    dirty_[prim] = false;
  } else if (!touched.empty()) {
    evaluator_->UpdatePoses(primitives_[prim], samplings_[prim], touched, &evidence_[prim], &results_[prim]);
  }
  return rep;
}

Status FusedScene::Rebuild(std::span<const Observation> log) {
  if (Status s = ApplyLog(log); !s) return s;
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    results_[i] = evaluator_->Evaluate(primitives_[i], samplings_[i], &evidence_[i]);
    dirty_[i] = false;
  }
  return {};
}

Status FusedScene::ApplyLog(std::span<const Observation> log) {
  for (std::size_t k = 0; k < log.size(); ++k) {
    Status s = Check(log[k]);
    if (!s) return Fail("log[", k, "] (id ", log[k].id, "): ", s.message());
  }
  for (auto& e : evidence_) e = {};
  observations_ = 0;
  total_conflicts_ = 0;
  std::vector<std::uint32_t> touched;
  bool full = false;
  for (const auto& o : log) {
    const std::size_t prim = static_cast<std::size_t>(PrimitiveIndex(o.primitive_id));
    const FuseReport rep = ApplyEvidence(o, prim, h_->Find(o.affordance), &touched, &full);
    ++observations_;
    total_conflicts_ += rep.total_conflicts;
  }
  return {};
}

void FusedScene::Refresh() {
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    if (!dirty_[i]) continue;
    evaluator_->RefreshStats(primitives_[i], samplings_[i], &evidence_[i], &results_[i]);
    dirty_[i] = false;
  }
}

}  // namespace afford::fusion
