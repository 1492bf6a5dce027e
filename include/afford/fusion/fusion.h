// afford/fusion/fusion.h — observations and the fused affordance belief of a
// scene (thesis §4.3, §6.1; SPEC §7 "evidence semantics", §8).
//
// An observation ω is evidence about one affordance node of the hierarchy on
// one primitive. Four spatial forms exist (ObservationKind):
//
//   selective       one end-effector pose x_ref = (t_ref, q_ref), outcome
//                   (b0, d0), certainty η; spread over the primitive's
//                   sampled poses x by the kernel of belief.h (SPEC §4):
//                     ω(x) = (η·δ(x_ref, x)·b0, η·δ(x_ref, x)·d0),
//                     δ = exp(−|t − t_ref|²/(2σ_pos²)) · exp(κ(|⟨q, q_ref⟩| − 1)),
//                     κ = 4/σ_rot²  (defaults σ_pos = 0.05 m, σ_rot = π/8).
//                   Samples with δ ≤ cutoff (default 1e-4) are not reached.
//   selective pair  a pose pair (x1, x2) on a pair-level node (Bi-*), spread
//                   by the product of the two pose kernels (engine.h,
//                   PairObservation).
//   region          expert knowledge: (η·b0, η·d0) on every sampled pose whose
//                   position lies in a world-frame sphere or axis-aligned box,
//                   or on the whole primitive (RegionShape::kPrimitive).
//   extensive       a whole field over the primitive's sampling, e.g. another
//                   visual detector: ω(x_i) = (η·b0[i], η·d0[i]) for i < N.
//                   With an empty payload, the constant (η·b0, η·d0).
//
// Evidence semantics (SPEC §7): a node's fused belief is the composition of
// its children's fused beliefs (hierarchy rule), then Dempster-combined with
// the evidence accumulated for that node itself:
//   Θ_n(x) = rule_n(Θ_children(x)) ⊕ E_n(x),   E_n = ω_1 ⊕ ω_2 ⊕ … (on node n).
// So a validated G-Prismatic raises Hold/Lift/Pull/Turn and the Bi-* nodes
// built on them, and no observation is counted twice. Visual detection is the
// hierarchy evaluation itself (its leaves carry η_property); it is not an
// observation in the log.
//
// Primitive-level nodes (P0: Movable, Fixed, …) hold one mass per primitive:
// any observation on them contributes the constant (η·b0, η·d0) (the pose, if
// any, is ignored). Pair-level nodes accept selective pair observations only.
//
// Total conflict (K = 1, e.g. an η = 1 success at δ = 1 on a sample whose
// evidence already says d = 1) has no Dempster result: the accumulated
// evidence is kept and the event is counted (FuseReport::total_conflicts).
// Nothing ever produces NaN.
//
// Frames and units: positions in the world frame W (metres), rotations R_WE
// as unit quaternions (w, x, y, z); |q| must be 1 within 1e-3. Times are
// seconds since the Unix epoch (UTC).
//
// Thread safety: a FusedScene is a plain value; use one per thread or guard it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "afford/belief/belief.h"
#include "afford/core/pose.h"
#include "afford/core/result.h"
#include "afford/geometry/primitive.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/hierarchy/engine.h"
#include "afford/hierarchy/hierarchy.h"
#include "afford/sampling/sampling.h"

namespace afford::fusion {

// Defaults of SPEC §8.
inline constexpr float kEtaValidation = 0.7f;        // haptic validation certainty
inline constexpr float kEtaExpert = 0.9f;            // default for expert assertions
inline constexpr double kKernelCutoff = 1e-4;        // δ at or below: sample not reached
inline constexpr double kQuaternionTolerance = 1e-3; // allowed | |q| − 1 |

enum class ObservationKind { kSelective, kSelectivePair, kRegion, kExtensive };
std::string_view ToString(ObservationKind k);  // "selective", "pair", "region", "extensive"
Result<ObservationKind> ObservationKindFromString(std::string_view s);

// Who produced the evidence.
enum class Source { kVisual, kValidation, kExpert, kSimulation, kFreeSpace };
// "visual", "validation", "expert", "simulation", "free-space"
std::string_view ToString(Source s);
Result<Source> SourceFromString(std::string_view s);

// An end-effector pose X_WE: position t (m, world) and rotation q = (w, x, y, z).
using Pose = afford::Pose;

enum class RegionShape { kPrimitive, kSphere, kBox };
std::string_view ToString(RegionShape s);  // "primitive", "sphere", "box"
Result<RegionShape> RegionShapeFromString(std::string_view s);

// Where a region observation applies. Sphere: |t − center| ≤ radius.
// Box (axis-aligned in W): |t_k − center_k| ≤ half_extents_k for k = x, y, z.
struct Region {
  RegionShape shape = RegionShape::kPrimitive;
  std::array<float, 3> center{0, 0, 0};        // m, world
  float radius = 0;                            // m, sphere only, > 0
  std::array<float, 3> half_extents{0, 0, 0};  // m, box only, each > 0
};

struct Observation {
  std::int64_t id = 0;        // assigned by the memory (0: not stored yet)
  std::string affordance;     // node name of the hierarchy, e.g. "G-Prismatic"
  int primitive_id = 0;       // Primitive::id in the scene
  ObservationKind kind = ObservationKind::kSelective;
  Pose pose;                  // selective: x_ref; pair: x1
  Pose pose2;                 // pair: x2
  belief::Mass outcome{1, 0}; // (b0, d0): success (1, 0), failure (0, 1); b0 + d0 ≤ 1
  float eta = kEtaValidation; // certainty η ∈ [0, 1]
  belief::KernelOptions kernel;  // σ_pos, σ_rot used to spread (stored with it)
  Region region;              // kRegion only
  std::vector<float> field_b, field_d;  // kExtensive payload (N) or both empty
  Source source = Source::kValidation;
  double time = 0;            // s since the Unix epoch (UTC)
  std::string action;         // name of the action that produced it ("" none)
  std::int64_t action_id = 0; // memory row of that action (0 none)
};

// Builders for the common cases.
Observation Selective(std::string affordance, int primitive_id, const Pose& x_ref, bool success,
                      float eta = kEtaValidation);
Observation ExpertOnPrimitive(std::string affordance, int primitive_id, bool present,
                              float eta = kEtaExpert);

// belief::Mass of a success / failure.
inline constexpr belief::Mass kSuccess{1, 0};
inline constexpr belief::Mass kFailure{0, 1};

// Context-free validation: finite numbers, η ∈ [0, 1], outcome a valid mass,
// unit quaternions (±1e-3), σ > 0, region sizes > 0, payload sizes equal and
// every payload mass valid. Error: one line naming the field, e.g.
// "observation: eta: expected a number in [0, 1], got 1.5".
Status ValidateObservation(const Observation& o);

// What a scene offers to observations: its nodes (name, level) and its
// primitives (id, sample count). Used to validate before anything is written.
struct SceneCatalog {
  struct NodeInfo {
    std::string name;
    hierarchy::Level level = hierarchy::Level::kPose;
  };
  struct PrimitiveInfo {
    int id = 0;
    std::size_t samples = 0;  // N of its sampling
  };
  std::vector<NodeInfo> nodes;
  std::vector<PrimitiveInfo> primitives;
  const NodeInfo* FindNode(std::string_view name) const;
  const PrimitiveInfo* FindPrimitive(int id) const;
};

// The catalog of a scene without evaluating it: the hierarchy's nodes and
// the sample count of every primitive under `sampling`. Errors: invalid
// sampling options, duplicate primitive ids.
Result<SceneCatalog> DescribeScene(const hierarchy::Hierarchy& h,
                                   std::span<const geometry::Primitive> primitives,
                                   const sampling::Options& sampling);

// ValidateObservation plus the scene checks: the node exists, the kind fits
// its level (pair nodes: pair observations only; pose and primitive nodes:
// no pair observations), the primitive exists, an extensive payload has N
// values. Errors e.g. "observation: affordance 'Hodl' is not a node of the
// hierarchy", "observation: primitive 9 is not in the scene (ids: 1, 2)".
Status CheckObservation(const SceneCatalog& catalog, const Observation& o);

// ---------------------------------------------------------------------------
// Spreading over plain arrays (no hierarchy involved)
// ---------------------------------------------------------------------------

// A uniform hash grid over a sampling's contact points, to find the contacts
// within a radius of a point without scanning all of them.
class ContactIndex {
 public:
  ContactIndex() = default;
  // cell: grid cell size (m), > 0.
  ContactIndex(const sampling::Sampling& s, float cell);
  // The same over any point set given as coordinate arrays (N each).
  ContactIndex(std::span<const float> x, std::span<const float> y, std::span<const float> z,
               float cell);
  // Appends to *out the contacts c of `s` (the sampling it was built from)
  // with |p_c − p| ≤ radius, in increasing c.
  void Query(const sampling::Sampling& s, const std::array<float, 3>& p, float radius,
             std::vector<std::uint32_t>* out) const;
  // The same over the point arrays the index was built from.
  void Query(std::span<const float> x, std::span<const float> y, std::span<const float> z,
             const std::array<float, 3>& p, float radius, std::vector<std::uint32_t>* out) const;
  bool built() const { return built_; }

 private:
  float cell_ = 0.1f;
  bool built_ = false;
  std::vector<std::uint64_t> keys_;   // sorted unique cell keys
  std::vector<std::uint32_t> begin_;  // (keys + 1) offsets into order_
  std::vector<std::uint32_t> order_;  // contacts sorted by cell key, then index
};

// Radius (m) beyond which the position factor of δ is ≤ cutoff:
//   r = σ_pos · sqrt(2 · ln(1/cutoff)).
float ReachRadius(const belief::KernelOptions& k, double cutoff);

// Samples of `s` reached by observation `o` (selective: δ > cutoff and a
// non-zero spread mass; region: inside the region; extensive / primitive
// region: all with a non-zero mass) and the observation's mass there. The
// poses are in increasing order. `index` may be null (linear scan).
// Pre-condition: CheckObservation passed; o is not a pair observation.
void Spread(const Observation& o, const sampling::Sampling& s, const ContactIndex* index,
            double cutoff, std::vector<std::uint32_t>* poses, std::vector<belief::Mass>* masses);

// acc[i] ← acc[i] ⊕ m[k] for i = poses[k] (Dempster; total conflicts keep
// acc[i]). Returns the number of total-conflict events.
std::size_t CombineAt(belief::Field* acc, std::span<const std::uint32_t> poses,
                      std::span<const belief::Mass> masses, double* conflict_sum = nullptr);

// ---------------------------------------------------------------------------
// The fused belief of a scene
// ---------------------------------------------------------------------------

// What one Add() did.
struct FuseReport {
  std::size_t reached = 0;          // samples (or primitives, or pair lists) touched
  std::size_t total_conflicts = 0;  // K = 1 events (evidence kept)
  double conflict_sum = 0;          // Σ K over the reached samples
  bool full_reevaluation = false;   // the whole primitive was re-evaluated
};

class FusedScene {
 public:
  struct Options {
    // δ at or below this does not reach a sample (the kernel is cut off).
    double cutoff = kKernelCutoff;
    // Hierarchy evaluation; keep_fields is forced on (fields are the belief).
    hierarchy::EvaluationOptions evaluation;
    // Contact grid cell (m) for finding reached samples.
    float index_cell = 0.1f;
    Status Validate() const;  // cutoff ∈ (0, 1), index_cell > 0, evaluation valid
  };

  // Samples every primitive and evaluates the hierarchy without evidence
  // (visual detection). Errors: invalid options, duplicate primitive ids.
  static Result<FusedScene> Create(hierarchy::Hierarchy h, hierarchy::Embodiment robot,
                                   std::vector<geometry::Primitive> primitives,
                                   const Options& options);
  static Result<FusedScene> Create(hierarchy::Hierarchy h, hierarchy::Embodiment robot,
                                   std::vector<geometry::Primitive> primitives);
  // Create and Rebuild(log) in one go, evaluating every primitive only once
  // (the load path of the memory). Errors: as Create, or as Rebuild.
  static Result<FusedScene> Create(hierarchy::Hierarchy h, hierarchy::Embodiment robot,
                                   std::vector<geometry::Primitive> primitives, const Options& options,
                                   std::span<const Observation> log);

  SceneCatalog Catalog() const;
  Status Check(const Observation& o) const;  // CheckObservation(Catalog(), o)

  // Incremental fusion of one observation: spreads it, Dempster-combines it
  // into the node's evidence for the reached samples only, and re-evaluates
  // the hierarchy for those samples (Evaluator::UpdatePoses). Primitive-level
  // and extensive evidence re-evaluate the whole primitive. Statistics, best
  // poses and pair-level results are brought up to date by Refresh().
  // Errors: Check() failed (nothing changes).
  Result<FuseReport> Add(const Observation& o);

  // Drops all evidence and fuses `log` in order, then evaluates every
  // primitive once (the rebuild from the memory). Validates everything first;
  // on error nothing changes. Gives the same fields as Add() in the same order.
  Status Rebuild(std::span<const Observation> log);

  // Recomputes statistics, best poses and the pair stage of primitives
  // changed since the last Refresh().
  void Refresh();

  std::size_t primitive_count() const { return primitives_.size(); }
  int PrimitiveIndex(int primitive_id) const;  // −1 if absent
  const geometry::Primitive& primitive(std::size_t i) const { return primitives_[i]; }
  const sampling::Sampling& sampling(std::size_t i) const { return samplings_[i]; }
  // Evaluation of primitive i (call Refresh() first for stats and pairs).
  const hierarchy::PrimitiveEvaluation& evaluation(std::size_t i) const { return results_[i]; }
  const hierarchy::NodeEvidence& evidence(std::size_t i) const { return evidence_[i]; }
  const hierarchy::Hierarchy& hierarchy() const { return *h_; }
  const hierarchy::Evaluator& evaluator() const { return *evaluator_; }

  // Fused pose-level field of node `node` on primitive i (nullptr if the
  // node is not pose-level or was not evaluated).
  const belief::Field* Field(int node, std::size_t i) const;
  std::size_t observations() const { return observations_; }
  std::size_t total_conflicts() const { return total_conflicts_; }

  FusedScene(FusedScene&&) noexcept;
  FusedScene& operator=(FusedScene&&) noexcept;
  ~FusedScene();

 private:
  FusedScene() = default;
  // Evidence step only (no re-evaluation); fills touched poses.
  FuseReport ApplyEvidence(const Observation& o, std::size_t prim, int node,
                           std::vector<std::uint32_t>* touched, bool* full);
  Status CheckWith(const SceneCatalog& catalog, const Observation& o) const;
  Status ApplyLog(std::span<const Observation> log);  // validate all, reset, apply (no evaluation)
  Options options_;
  SceneCatalog catalog_;
  std::unique_ptr<hierarchy::Hierarchy> h_;
  std::unique_ptr<hierarchy::Evaluator> evaluator_;
  std::vector<geometry::Primitive> primitives_;
  std::vector<sampling::Sampling> samplings_;
  std::vector<ContactIndex> indices_;
  std::vector<hierarchy::NodeEvidence> evidence_;
  std::vector<hierarchy::PrimitiveEvaluation> results_;
  std::vector<bool> dirty_;
  std::size_t observations_ = 0;
  std::size_t total_conflicts_ = 0;
  // scratch (no allocation in the steady state)
  std::vector<std::uint32_t> poses_scratch_;
  std::vector<belief::Mass> mass_scratch_;
};

}  // namespace afford::fusion
