// The next validation pose of a fused scene: candidates from its samplings,
// choice by afford::selection; candidates from selection/pose_candidates.h
// (include/afford/memory/next_validation.h).
#include "afford/memory/next_validation.h"

#include <random>
#include <tuple>
#include <vector>

#include "afford/selection/pose_candidates.h"

namespace afford::memory {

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
  if (options.primitive_id != 0 && f.PrimitiveIndex(options.primitive_id) < 0)
    return Fail("primitive: primitive ", options.primitive_id, " is not in the scene");
  auto c = selection::BuildPoseCandidates(f, log, node, options.primitive_id);
  if (!c) return c.error();
  std::mt19937_64 rng(options.seed);
  auto choice = selection::SelectNext(options.selection, c->View(), rng);
  if (!choice) return choice.error();

  NextValidation r;
  std::tie(r.primitive_index, r.pose) = c->Locate(choice->index);
  r.primitive_id = f.primitive(r.primitive_index).id;
  const auto& s = f.sampling(r.primitive_index);
  r.contact = s.contact_of(r.pose);
  r.rotation = s.rotation_of(r.pose);
  r.kind = s.kind[r.contact];
  r.X_WE.t = {s.cx[r.contact], s.cy[r.contact], s.cz[r.contact]};
  const auto q = s.Quaternion(r.pose);
  r.X_WE.q = {q[0], q[1], q[2], q[3]};
  r.choice = std::move(*choice);
  r.candidates = c->b.size();
  r.primitives = c->prims.size();
  r.validated = c->validated;
  return r;
}

}  // namespace afford::memory
