// The next validation pose of a fused scene: candidates from its samplings,
// choice by afford::selection (include/afford/memory/next_validation.h).
#include "afford/memory/next_validation.h"

#include <random>
#include <vector>

#include "afford/belief/belief.h"

namespace afford::memory {

namespace {

struct CandidateSet {
  std::vector<float> b, d, points;        // (N), (N), (N × 7)
  std::vector<std::size_t> offset;        // (primitives): first candidate of each
  std::vector<std::size_t> observed;      // candidates already validated
};

// Appends primitive i's poses: field, scaled 7-D points, validated poses.
void AppendPrimitive(const fusion::FusedScene& f, std::size_t i, const belief::Field& fld,
                     std::span<const fusion::Observation> log, const std::string& affordance,
                     CandidateSet* c) {
  const belief::KernelOptions kernel;
  const float ps = static_cast<float>(1.0 / kernel.sigma_pos), qs = static_cast<float>(2.0 / kernel.sigma_rot);
  const auto& s = f.sampling(i);
  c->offset.push_back(c->b.size());
  c->b.insert(c->b.end(), fld.b.begin(), fld.b.end());
  c->d.insert(c->d.end(), fld.d.begin(), fld.d.end());
  for (std::size_t j = 0; j < s.size(); ++j) {
    const std::size_t k = s.contact_of(j);
    const float sg = s.qw[j] < 0 ? -1.f : 1.f;
    c->points.insert(c->points.end(), {s.cx[k] * ps, s.cy[k] * ps, s.cz[k] * ps, sg * s.qw[j] * qs,
                                       sg * s.qx[j] * qs, sg * s.qy[j] * qs, sg * s.qz[j] * qs});
  }
  // Poses already validated for this affordance (a selective observation at the pose itself).
  for (const auto& o : log) {
    if (o.kind != fusion::ObservationKind::kSelective || o.affordance != affordance ||
        o.primitive_id != f.primitive(i).id)
      continue;
    for (std::size_t j = 0; j < s.size(); ++j) {
      const std::size_t k = s.contact_of(j);
      const float t[3] = {s.cx[k], s.cy[k], s.cz[k]}, q[4] = {s.qw[j], s.qx[j], s.qy[j], s.qz[j]};
      if (belief::Kernel(kernel, t, q, o.pose.t.data(), o.pose.q.data()) > 0.999f)
        c->observed.push_back(c->offset.back() + j);
    }
  }
}

// The primitives to draw from, or an error naming the field.
Result<std::vector<std::size_t>> ChosenPrimitives(const fusion::FusedScene& f, int primitive_id) {
  std::vector<std::size_t> prims;
  if (primitive_id != 0) {
    const int i = f.PrimitiveIndex(primitive_id);
    if (i < 0) return Fail("primitive: primitive ", primitive_id, " is not in the scene");
    prims.push_back(static_cast<std::size_t>(i));
  } else {
    for (std::size_t i = 0; i < f.primitive_count(); ++i) prims.push_back(i);
  }
  return prims;
}

}  // namespace

selection::Options ValidationSelectionDefaults() {
  selection::Options o;
  o.kernel_sigma = 1.0;
  return o;
}

Result<NextValidation> ChooseNextValidation(const fusion::FusedScene& f,
                                            std::span<const fusion::Observation> log,
                                            const NextValidationOptions& options) {
  if (Status st = options.selection.Validate(); !st) return st.error();
  const auto& h = f.hierarchy();
  const int node = h.Find(options.affordance);
  if (node < 0) return Fail("affordance: '", options.affordance, "' is not a node of the hierarchy");
  const auto level = h.nodes()[static_cast<std::size_t>(node)].level;
  if (level != hierarchy::Level::kPose)
    return Fail("affordance: '", options.affordance, "' is ", hierarchy::ToString(level),
                "-level; only pose-level affordances (A0-A2) have single poses to validate");
  auto prims = ChosenPrimitives(f, options.primitive_id);
  if (!prims) return prims.error();
  CandidateSet c;
  for (std::size_t i : *prims) {
    const belief::Field* fld = f.Field(node, i);
    if (!fld) return Fail("affordance: '", options.affordance, "' was not evaluated");
    AppendPrimitive(f, i, *fld, log, options.affordance, &c);
  }
  if (c.b.empty()) return Fail("no candidate poses");
  selection::Candidates cand{c.b, c.d, c.points, 7, c.observed};
  std::mt19937_64 rng(options.seed);
  auto choice = selection::SelectNext(options.selection, cand, rng);
  if (!choice) return choice.error();

  std::size_t k = 0;
  while (k + 1 < prims->size() && c.offset[k + 1] <= choice->index) ++k;
  NextValidation r;
  r.primitive_index = (*prims)[k];
  r.primitive_id = f.primitive(r.primitive_index).id;
  r.pose = choice->index - c.offset[k];
  const auto& s = f.sampling(r.primitive_index);
  r.contact = s.contact_of(r.pose);
  r.rotation = s.rotation_of(r.pose);
  r.kind = s.kind[r.contact];
  r.X_WE.t = {s.cx[r.contact], s.cy[r.contact], s.cz[r.contact]};
  r.X_WE.q = {s.qw[r.pose], s.qx[r.pose], s.qy[r.pose], s.qz[r.pose]};
  r.choice = std::move(*choice);
  r.candidates = c.b.size();
  r.primitives = prims->size();
  r.validated = c.observed.size();
  return r;
}

}  // namespace afford::memory
