// afford/hierarchy/engine.h — evaluating the hierarchy over samplings.
//
// An Evaluator is the hierarchy compiled for one embodiment: every threshold
// resolved to numbers, every node in evaluation order, shared leaves
// deduplicated. Evaluate() runs it over one primitive's sampling:
//   1. primitive-level nodes (P0) once, as constant masses;
//   2. grasp-volume extents for all poses (sampling::ComputeExtents), or per
//      block in scratch memory when fields are not kept;
//   3. pose-level nodes (A0–A2) in blocks of kBlock poses: each node once per
//      block (memoised), one loop per node, no allocation inside;
//   4. pair-level nodes (P1, A3–A6) over candidate pose pairs of the same
//      primitive: poses whose anchor node (Grasp) has E > pair_anchor_min_e,
//      at every pair_rotation_stride-th rotation, on contacts thinned to a
//      grid of spacing pair_step (0: every contact) — coarsened in steps of
//      ×1.25 until the candidate pairs fit the per-primitive budget
//      max_pairs. A uniform hash grid over contact positions enumerates only
//      pairs within the distance range that Feasible can pass
//      [β_L − 6/λ_t, β_sh + 6/λ_t]; pairs are streamed in blocks and only the
//      best pairs and running statistics are kept — never N² storage.
//      Statistics of pair nodes are over these candidate pairs.
// Results are identical whatever the thread count (blocks are independent and
// reduced in a fixed order).
//
// Evidence (fusion): a node's result is the composition of its children's
// results, then combined by Dempster's rule with the evidence given for that
// node (SPEC §7 "evidence semantics"). Validation of a lower node therefore
// propagates upward, and no evidence is counted twice.
//
// Composition (DECISIONS 16, docs/HIERARCHY.md "Composition"). Subjective-logic
// AND/OR assume independent operands and are not idempotent (A ∧ A ≠ A), and
// Table A.2's bimanual rules repeat operands once expanded: Bi-Hold =
// Bi-G-Prismatic ∧ Hold(x1) ∧ Hold(x2) holds G-Prismatic(x1), G-Prismatic(x2)
// and Fixed twice each. kDistinct (default) composes a conjunction
// (disjunction) over its distinct operands after expanding the nodes it uses
// whose rule is a conjunction (disjunction): Bi-Hold = G-Prismatic(x1) ∧
// G-Prismatic(x2) ∧ (d > β_L) ∧ (d < β_sh) ∧ Fixed. A node whose operands do not
// repeat is composed exactly as written. Evidence stays SPEC §7's: where an
// expanded node M carries its own evidence, its fused belief Θ_M = rule_M ⊕ E_M
// differs from its composition rule_M, and the parent also multiplies in M's
// evidence factor Θ_M ⊘ rule_M — the quotient in the product form of the
// operator (AND multiplies (b, 1 − d); OR multiplies (1 − b, d)) — so that
// rule_M ∧ (Θ_M ⊘ rule_M) = Θ_M: every operand and every observation enters
// once. Where rule_M's b (AND) is exactly 0 the quotient is undefined and the
// factor leaves b alone (the parent holds that zero operand too).
// kLiteral evaluates Table A.2 as written (each node reference is its fused
// belief).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "afford/belief/belief.h"
#include "afford/core/pose.h"
#include "afford/core/result.h"
#include "afford/geometry/primitive.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/hierarchy/hierarchy.h"
#include "afford/sampling/sampling.h"

namespace afford::hierarchy {

inline constexpr std::size_t kBlock = 2048;  // poses per evaluation block

enum class Composition { kDistinct, kLiteral };
std::string_view ToString(Composition c);                    // "distinct", "literal"
Result<Composition> CompositionFromString(std::string_view s);

struct EvaluationOptions {
  sampling::Options sampling;        // used by EvaluateScene
  bool bimanual = true;              // evaluate pair-level nodes
  double pair_step = 0;              // m; minimum contact spacing for pairs (0: every contact)
  int pair_rotation_stride = 2;      // every k-th rotation for pairs (1: all)
  double pair_anchor_min_e = -1;     // < 0: hierarchy parameter (default 0.5)
  int best = 5;                      // best poses / pairs kept per node
  int threads = 0;                   // 0: all hardware threads; 1: serial
  std::size_t max_pairs = 1000000;   // per-primitive pair budget (contacts thinned to fit)
  std::vector<std::string> only;     // evaluate just these nodes and what they use
  bool keep_fields = true;           // keep (N) fields of pose-level nodes
  double up[3] = {0, 0, 1};          // world up vector for pose_z and pair_up
  Composition composition = Composition::kDistinct;  // repeated operands (see above)
  Status Validate() const;
};

// A selective observation on a pair node, spread by the product of the two
// pose kernels (the better of the two pairings x1↔ref1/x2↔ref2 or swapped).
struct PairObservation {
  Pose x1, x2;  // the pair's two poses (W)
  belief::Mass outcome;  // (b0, d0)
  float eta = 0.7f;
  belief::KernelOptions kernel;
};

// Evidence per node, indexed like Hierarchy::nodes(). Empty vectors mean none.
struct NodeEvidence {
  std::vector<belief::Mass> primitive;                 // primitive-level nodes
  std::vector<belief::Field> pose;                     // pose-level: (N) or empty
  std::vector<std::vector<PairObservation>> pair;      // pair-level
};

struct BestPose {
  std::uint32_t index = 0;  // pose index in the sampling
  float b = 0, d = 0;
};
struct BestPair {
  std::uint32_t i = 0, j = 0;  // pose indices, i < j
  float b = 0, d = 0;
};

// Statistics of E(a+) over a node's samples (or candidate pairs).
struct NodeStats {
  std::size_t count = 0;
  double sum_e = 0;
  float max_e = 0;
  std::size_t above_half = 0;  // E(a+) > 0.5
  double mean_e() const { return count ? sum_e / static_cast<double>(count) : 0.0; }
};

struct PrimitiveEvaluation {
  int primitive_id = 0;
  std::size_t poses = 0;
  std::vector<belief::Mass> primitive_values;   // (nodes): primitive-level results
  std::vector<belief::Field> fields;            // (nodes): pose-level fields, (N) or empty
  std::vector<NodeStats> stats;                 // (nodes)
  std::vector<std::vector<BestPose>> best_poses;  // (nodes): pose-level
  std::vector<std::vector<BestPair>> best_pairs;  // (nodes): pair-level
  std::vector<bool> evaluated;                  // (nodes): false if skipped by `only`
  sampling::ExtentFields extents;               // (N) grasp-volume extents (keep_fields; else empty)
  std::size_t pair_candidate_poses = 0;
  std::size_t pairs_evaluated = 0;
  double pair_step_used = 0;                    // contact spacing the pair stage used (m)
  double extents_ms = 0, unimanual_ms = 0, bimanual_ms = 0;  // wall time of each stage
};

// The value a primitive-level property leaf thresholds (width, height, depth:
// the box extents; up, circular, area, thickness, radius); 0 for pose and
// pair properties.
double PrimitiveProperty(const geometry::Primitive& p, Property prop);

class Evaluator {
 public:
  static Result<Evaluator> Create(const Hierarchy& h, const Embodiment& robot,
                                  const EvaluationOptions& options = {});

  // Full evaluation of one primitive's sampling.
  PrimitiveEvaluation Evaluate(const geometry::Primitive& p, const sampling::Sampling& s,
                               const NodeEvidence* evidence = nullptr) const;

  // Same, reusing the buffers of *out (no allocation when the sampling size
  // is unchanged): the steady-state form for repeated evaluation.
  void EvaluateInto(const geometry::Primitive& p, const sampling::Sampling& s,
                    const NodeEvidence* evidence, PrimitiveEvaluation* out) const;

  // Re-evaluates pose-level nodes for the listed poses only (e.g. the poses an
  // observation reached), updating out->fields in place; statistics and best
  // poses are recomputed with RefreshStats(). `out` must come from Evaluate()
  // on the same primitive and sampling with keep_fields.
  void UpdatePoses(const geometry::Primitive& p, const sampling::Sampling& s,
                   std::span<const std::uint32_t> poses, const NodeEvidence* evidence,
                   PrimitiveEvaluation* out) const;
  // Recomputes stats and best poses of pose-level nodes from out->fields (no
  // re-composition), and re-runs the pair stage (with the given evidence) if
  // bimanual is on.
  void RefreshStats(const geometry::Primitive& p, const sampling::Sampling& s,
                    const NodeEvidence* evidence, PrimitiveEvaluation* out) const;

  const Hierarchy& hierarchy() const { return *h_; }
  const Embodiment& robot() const { return robot_; }
  const EvaluationOptions& options() const { return options_; }
  // Which nodes this evaluator computes (all, or the closure of `only`).
  const std::vector<bool>& active() const { return active_; }

  struct Program;  // compiled form (implementation detail)
  ~Evaluator();
  Evaluator(Evaluator&&) noexcept;
  Evaluator& operator=(Evaluator&&) noexcept;

 private:
  Evaluator() = default;
  const Hierarchy* h_ = nullptr;
  Embodiment robot_;
  EvaluationOptions options_;
  std::vector<bool> active_;
  std::unique_ptr<Program> program_;
  void RunStages(const geometry::Primitive& p, const sampling::Sampling& s,
                 const NodeEvidence* evidence, PrimitiveEvaluation* out, bool compute) const;
};

// Every node of `h` without geometry: each threshold leaf's mass is leaf(expr)
// (the same for x1 and x2), composed with the engine's rules for `composition`.
// E.g. the ceiling of every node: leaf = (η, 0), every decision certain true.
std::vector<belief::Mass> EvaluateSymbolic(const Hierarchy& h, Composition composition,
                                           const std::function<belief::Mass(const Expr& leaf)>& leaf);

// The best belief each node can reach (its ceiling): every threshold leaf
// decided true with certainty, (b, d) = (η, 0), except the size leaves on
// width/height/depth, which are decided for a fixed object (first extent
// above every size threshold, the other two below) or a movable one (all
// three below).
std::vector<belief::Mass> Ceilings(const Hierarchy& h, Composition composition, bool fixed_object);

// A whole scene: sampling and evaluation of every primitive.
struct SceneEvaluation {
  std::string robot;
  std::vector<sampling::Sampling> samplings;     // (primitives)
  std::vector<PrimitiveEvaluation> results;      // (primitives)
  double sampling_ms = 0;     // wall time, all primitives
  double evaluation_ms = 0;   // wall time, all primitives (extents, unimanual, bimanual)
  // Sums over primitives of their stage times (primitives may run in parallel).
  double extents_ms = 0, unimanual_ms = 0, bimanual_ms = 0;
  std::size_t total_poses() const;
};

// The hierarchy `h` must outlive the result's use of node indices.
Result<SceneEvaluation> EvaluateScene(const Hierarchy& h, const Embodiment& robot,
                                      std::span<const geometry::Primitive> primitives,
                                      const EvaluationOptions& options = {});

}  // namespace afford::hierarchy
