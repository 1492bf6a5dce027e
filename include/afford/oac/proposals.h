// afford/oac/proposals.h — OAC proposals from the fused belief (SPEC §12;
// docs/OAC.md "Proposals").
//
// For each OAC of a library and each primitive of a scene: the candidate
// poses are the samples of the OAC's affordance node (pair nodes: the
// hierarchy's best pairs, EvaluationOptions::best of them), ranked by fused
// E(a+). A candidate is removed, with the reason counted, by the filters in
// this order:
//   type          the primitive cannot take the OAC (e.g. turn on a sphere)
//   precondition  a Condition fails at the pose (the first failing one named)
//   free-space    a free-space observation in the log refutes the pose
//   reach         unreachable from the robot base (sim::Reach), when given
//   approach      with observed points (ProposalOptions::points): the
//                 palm's straight approach — the box β_B × β_L swept from
//                 approach_distance + palm depth before the pose to 1 cm
//                 before it — holds min_points points that are not the
//                 target (the hand would collide on the way in). Checked
//                 last and only until top_k proposals are found (a point
//                 query per candidate), so its count covers the candidates
//                 examined, not all.
// The top_k survivors are the proposals, each with b, d, u = 1 − b − d and
// E = b + u/2 of the affordance at its pose (pair).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/fusion/free_space.h"
#include "afford/fusion/fusion.h"
#include "afford/oac/oac.h"
#include "afford/sim/reach.h"

namespace afford::oac {

struct ProposalOptions {
  int top_k = 5;                     // proposals kept per (OAC, primitive)
  int primitive_id = 0;              // 0 = every primitive
  std::vector<std::string> oacs;     // empty = every OAC of the library
  const fusion::PointSet* points = nullptr;  // observed points (W) for the approach filter; not owned
  int min_points = 5;                // approach: points that block (robust to stray points)
  float margin = 0.01f;              // approach: points this close to the target are the target
  float palm_depth = 0.05f;          // approach: palm and wrist behind the contact face (m)
  Status Validate() const;           // top_k ≥ 1, min_points ≥ 1, margin > 0, palm_depth ≥ 0
};

struct Proposal {
  std::size_t rank = 0;              // 0 = best
  std::vector<std::size_t> poses;    // pose indices in the primitive's sampling (1 or 2)
  std::vector<sim::RigidPose> X;     // the end-effector poses (W)
  float b = 0, d = 0, u = 0, e = 0;  // of the OAC's affordance there
  sim::Reachability reach;           // how it is reachable (unset without a Reach)
};

struct FilterCount {
  std::string filter;                // "type", "precondition", "free-space", "reach", "approach"
  std::size_t removed = 0;
  std::string example;               // the reason of the first removed candidate
};

struct ProposalGroup {
  std::string oac;
  int primitive_id = 0;
  std::string affordance;
  std::size_t candidates = 0;        // before filtering
  std::vector<Proposal> proposals;   // best first; empty when every candidate was filtered
  std::vector<FilterCount> filtered; // in filter order, only filters that removed something
};

// Errors: invalid options, an unknown primitive id or OAC name.
Result<std::vector<ProposalGroup>> Propose(const fusion::FusedScene& f, std::span<const fusion::Observation> log,
                                           const Library& library, const sim::Reach* reach,
                                           const ProposalOptions& options = {});

// Whether the palm's approach to proposal p on primitive index pi passes
// through observed points (the approach filter above, for one proposal;
// false without ProposalOptions::points).
bool ApproachBlocked(const fusion::FusedScene& f, std::size_t pi, const Proposal& p, const ProposalOptions& options);

// "afford.proposals/1" (docs/FORMATS.md).
std::string ProposalsJson(std::int64_t scene_id, const std::vector<ProposalGroup>& groups);
// A table for the terminal, one line per proposal and one per filter.
std::string ProposalsTable(const std::vector<ProposalGroup>& groups);

}  // namespace afford::oac
