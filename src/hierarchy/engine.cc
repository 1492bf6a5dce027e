#include "afford/hierarchy/engine.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <map>
#include <numbers>
#include <unordered_map>

#include "afford/core/threads.h"
#include "afford/geometry/properties.h"
#include "hierarchy/composition.h"
#include "hierarchy/value.h"

namespace afford::hierarchy {

using belief::Mass;

Status EvaluationOptions::Validate() const {
  if (auto st = sampling.Validate(); !st) return st;
  if (!(pair_step >= 0) || pair_step > 10) return Fail("pair_step: expected a length in [0, 10] m, got ", pair_step);
  if (pair_rotation_stride < 1) return Fail("pair_rotation_stride: expected ≥ 1, got ", pair_rotation_stride);
  if (best < 0 || best > 64) return Fail("best: expected 0..64, got ", best);
  if (threads < 0) return Fail("threads: expected ≥ 0, got ", threads);
  if (pair_anchor_min_e > 1) return Fail("pair_anchor_min_e: expected ≤ 1, got ", pair_anchor_min_e);
  const double n = std::sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
  if (!(n > 1e-9) || !std::isfinite(n)) return Fail("up: expected a non-zero direction");
  return {};
}

// ============================================================== the program
namespace {

enum PoseInput { kInVxs = 0, kInVxa, kInVys, kInVya, kInPoseZ, kNumPoseInputs };
enum PairInput { kInD = 0, kInAlpha, kInPairUp, kNumPairInputs };

struct Operand {
  bool is_const = false;
  int index = -1;  // slot, or index into Program::consts
};

struct Op {
  // kSkip: skip the next `input` ops unless `node` (of level `pose_slot`,
  // as an int Level) carries evidence; kResidualAnd/Or: out ∧= a ⊘ b (the
  // evidence factor of an expanded node: a = its fused belief, b = its rule).
  enum Kind { kLeaf, kAnd, kOr, kNot, kCopy, kGather, kEvidence, kSkip, kResidualAnd, kResidualOr } kind = kLeaf;
  int out = -1;
  Operand a, b;
  int input = 0;          // kLeaf: input array; kSkip: ops to skip
  belief::Decision dec;   // kLeaf
  int node = -1;          // kGather: source pose node; kEvidence, kSkip: node
  int pose_slot = 0;      // kGather: 1 = x1, 2 = x2; kSkip: Level of node
};

struct StageProgram {
  std::vector<Op> ops;
  int num_slots = 0;
  std::vector<int> node_slot;  // (nodes): slot holding the node's result, −1 if none
  std::vector<int> nodes;      // nodes of this stage in evaluation order
  bool uses_pose_z = false;
};

// A primitive-level expression evaluated per primitive (a constant operand).
struct ConstExpr {
  const Expr* expr;
};

}  // namespace

struct Evaluator::Program {
  StageProgram pose, pair;
  std::vector<ConstExpr> consts;  // primitive-level sub-expressions used by pose/pair stages
  std::vector<int> prim_nodes;    // active primitive-level nodes in order
  // Resolved leaf decisions for primitive-level leaves, keyed by Expr address.
  std::unordered_map<const Expr*, belief::Decision> prim_leaf;
  float lambda[3] = {1000, 20, 50};
  double r_min = 0, r_max = 0;  // pair distance window
  double anchor_min_e = 0.5;
  int anchor = -1;
};

namespace {

struct Compiler {
  const Hierarchy& h;
  const Embodiment& robot;
  Evaluator::Program& prog;
  StageProgram& stage;
  std::map<std::string, int> memo;  // leaf / gather key → slot
  Composition composition = Composition::kDistinct;
  Level level = Level::kPose;       // the stage's level

  belief::Decision MakeDecision(const Expr& e) const {
    belief::Decision d;
    d.eta = e.eta;
    d.lambda = prog.lambda[int(UnitOf(e.property))];
    const double v1 = h.Resolve(*e.v1, robot);
    if (e.comparison == 0) {
      d.op = belief::Comparison::kGreater;
      d.beta1 = float(v1);
    } else if (e.comparison == 1) {
      d.op = belief::Comparison::kLess;
      d.beta1 = float(v1);
    } else {
      d.op = belief::Comparison::kInterval;
      const double v2 = h.Resolve(*e.v2, robot);
      if (e.approx) {
        d.beta1 = float(v1 - v2);
        d.beta2 = float(v1 + v2);
      } else {
        d.beta1 = float(v1);
        d.beta2 = float(v2);
      }
    }
    return d;
  }

  int InputOf(Property p) {
    switch (p) {
      case Property::kVxs: return kInVxs;
      case Property::kVxa: return kInVxa;
      case Property::kVys: return kInVys;
      case Property::kVya: return kInVya;
      case Property::kPoseZ: stage.uses_pose_z = true; return kInPoseZ;
      case Property::kPairDistance: return kInD;
      case Property::kPairAngle: return kInAlpha;
      case Property::kPairUp: return kInPairUp;
      default: return -1;
    }
  }

  int NewSlot() { return stage.num_slots++; }

  Operand Const(const Expr& e) {
    prog.consts.push_back({&e});
    return {true, int(prog.consts.size()) - 1};
  }

  // Gathers pose-level node `node` at pose slot 1 or 2 (memoised).
  Operand Gather(int node, int pose_slot) {
    std::string key = "G";
    key.append(std::to_string(node)).append(":").append(std::to_string(pose_slot));
    auto it = memo.find(key);
    if (it != memo.end()) return {false, it->second};
    Op op;
    op.kind = Op::kGather;
    op.out = NewSlot();
    op.node = node;
    op.pose_slot = pose_slot;
    stage.ops.push_back(op);
    memo[key] = op.out;
    return {false, op.out};
  }

  // out = op over `ops` (fields first, constants after: AND/OR commute).
  int Chain(Op::Kind kind, std::vector<Operand> ops, int out) {
    std::stable_partition(ops.begin(), ops.end(), [](const Operand& o) { return !o.is_const; });
    if (out < 0) out = NewSlot();
    Op op;
    if (ops.size() == 1) {
      op.kind = Op::kCopy;
      op.out = out;
      op.a = ops[0];
      stage.ops.push_back(op);
      return out;
    }
    op.kind = kind;
    op.out = out;
    op.a = ops[0];
    op.b = ops[1];
    stage.ops.push_back(op);
    for (std::size_t k = 2; k < ops.size(); ++k) {
      op.a = {false, out};
      op.b = ops[k];
      stage.ops.push_back(op);
    }
    return out;
  }

  // Distinct composition of a conjunction/disjunction whose expanded operands
  // repeat (engine.h "Composition"): each term once, then the evidence factor
  // of every expanded node that carries evidence (skipped where none does).
  int CompileDistinct(const Expr& e, const internal::Flat& f, int out) {
    std::vector<Operand> ops;
    for (const auto& t : f.terms) ops.push_back(Compile(*t.expr, -1, t.slot));
    const bool is_and = e.kind == Expr::Kind::kAnd;
    out = Chain(is_and ? Op::kAnd : Op::kOr, std::move(ops), out);
    for (const auto& a : f.absorbed) {
      const Node& m = h.nodes()[a.node];
      const std::size_t skip_at = stage.ops.size();
      Op skip;
      skip.kind = Op::kSkip;
      skip.node = a.node;
      skip.pose_slot = int(m.level);
      stage.ops.push_back(skip);
      const auto saved = memo;  // nothing inside a skippable block may be reused outside it
      const Operand fused = m.level == Level::kPose && level == Level::kPair ? Gather(a.node, a.slot)
                                                                              : Operand{false, stage.node_slot[a.node]};
      const Operand rule = Compile(m.expr, -1, a.slot);
      memo = saved;
      Op r;
      r.kind = is_and ? Op::kResidualAnd : Op::kResidualOr;
      r.out = out;
      r.a = fused;
      r.b = rule;
      stage.ops.push_back(r);
      stage.ops[skip_at].input = int(stage.ops.size() - skip_at - 1);
    }
    return out;
  }

  // Compiles e; if `out` ≥ 0 the result must land in slot `out`. `slot` is the
  // pose (1 = x1, 2 = x2) that pose-level references without one refer to.
  Operand Compile(const Expr& e, int out, int slot = 0) {
    if (e.level == Level::kPrimitive) {
      Operand c = Const(e);
      if (out < 0) return c;
      Op op;  // materialise a constant into a slot: vacuous ∧ ... is wrong; use copy of const
      op.kind = Op::kCopy;
      op.out = out;
      op.a = c;
      stage.ops.push_back(op);
      return {false, out};
    }
    switch (e.kind) {
      case Expr::Kind::kLeaf: {
        const belief::Decision d = MakeDecision(e);
        const int in = InputOf(e.property);
        if (out < 0) {
          char key[160];
          std::snprintf(key, sizeof key, "L%d:%d:%.9g:%.9g:%.9g:%.9g", in, int(d.op), d.beta1, d.beta2,
                        d.lambda, d.eta);
          auto it = memo.find(key);
          if (it != memo.end()) return {false, it->second};
          out = NewSlot();
          memo[key] = out;
        }
        Op op;
        op.kind = Op::kLeaf;
        op.out = out;
        op.input = in;
        op.dec = d;
        stage.ops.push_back(op);
        return {false, out};
      }
      case Expr::Kind::kNodeRef: {
        Operand src;
        const int ps = e.pose_slot ? e.pose_slot
                       : (level == Level::kPair && h.nodes()[e.node].level == Level::kPose ? slot : 0);
        if (ps) {
          src = Gather(e.node, ps);  // pair stage: a pose-level node's field at x1 or x2
        } else {
          src = {false, stage.node_slot[e.node]};
        }
        if (out < 0) return src;
        Op op;
        op.kind = Op::kCopy;
        op.out = out;
        op.a = src;
        stage.ops.push_back(op);
        return {false, out};
      }
      case Expr::Kind::kNot: {
        Operand a = Compile(e.children[0], -1, slot);
        if (out < 0) out = NewSlot();
        Op op;
        op.kind = Op::kNot;
        op.out = out;
        op.a = a;
        stage.ops.push_back(op);
        return {false, out};
      }
      case Expr::Kind::kAnd:
      case Expr::Kind::kOr: {
        if (composition == Composition::kDistinct) {
          const internal::Flat f = internal::Flatten(h, e, slot, level);
          if (f.repeats()) return {false, CompileDistinct(e, f, out)};
        }
        std::vector<Operand> ops;
        for (const auto& c : e.children) ops.push_back(Compile(c, -1, slot));
        return {false, Chain(e.kind == Expr::Kind::kAnd ? Op::kAnd : Op::kOr, std::move(ops), out)};
      }
    }
    return {};
  }

  void CompileNode(int n) {
    const Node& node = h.nodes()[n];
    const int slot = NewSlot();
    stage.node_slot[n] = slot;
    Compile(node.expr, slot);
    Op ev;
    ev.kind = Op::kEvidence;
    ev.out = slot;
    ev.node = n;
    stage.ops.push_back(ev);
    stage.nodes.push_back(n);
  }
};

}  // namespace

// ------------------------------------------------------------ scalar values
double PrimitiveProperty(const geometry::Primitive& p, Property prop) {
  switch (prop) {
    case Property::kWidth: return p.box.extents[0];
    case Property::kHeight: return p.box.extents[1];
    case Property::kDepth: return p.box.extents[2];
    case Property::kUp: return p.up_angle;
    case Property::kCircular: return p.circularity;
    case Property::kArea: return geometry::Area(p);
    case Property::kThickness:
      if (const auto* pl = p.plane()) return pl->thickness;
      if (const auto* c = p.cylinder()) return 2 * c->radius;
      return 2 * p.sphere()->radius;
    case Property::kRadius:
      if (const auto* c = p.cylinder()) return c->radius;
      if (const auto* s = p.sphere()) return s->radius;
      return 0;
    default: return 0;
  }
}

namespace {

Mass EvalScalar(const Expr& e, const geometry::Primitive& p, const std::vector<Mass>& node_values,
                const Evaluator::Program& prog) {
  switch (e.kind) {
    case Expr::Kind::kLeaf: {
      const belief::Decision& dec = prog.prim_leaf.at(&e);
      const float x = float(PrimitiveProperty(p, e.property));
      if (std::isnan(x)) return belief::Vacuous<float>();  // property undefined (a sphere's up)
      const int axis = e.property == Property::kWidth ? 0 : e.property == Property::kHeight ? 1
                       : e.property == Property::kDepth ? 2 : -1;
      if (axis >= 0 && p.open_extent[axis]) return belief::DecideLowerBound(dec, x);
      return belief::Decide(dec, x);
    }
    case Expr::Kind::kNodeRef: return node_values[e.node];
    case Expr::Kind::kNot: return belief::Not(EvalScalar(e.children[0], p, node_values, prog));
    case Expr::Kind::kAnd:
    case Expr::Kind::kOr: {
      Mass m = EvalScalar(e.children[0], p, node_values, prog);
      for (std::size_t k = 1; k < e.children.size(); ++k) {
        const Mass c = EvalScalar(e.children[k], p, node_values, prog);
        m = e.kind == Expr::Kind::kAnd ? belief::And(m, c) : belief::Or(m, c);
      }
      return m;
    }
  }
  return {};
}

// ---------------------------------------------------------------- top-k
struct TopEntry {
  float e;
  std::uint32_t i, j;
  float b, d;
};
inline bool Better(const TopEntry& x, const TopEntry& y) {
  if (x.e != y.e) return x.e > y.e;
  if (x.i != y.i) return x.i < y.i;
  return x.j < y.j;
}
struct TopK {
  int k = 0, n = 0;
  TopEntry* v = nullptr;  // capacity k
  void Offer(const TopEntry& t) {
    if (k == 0) return;
    if (n == k && !Better(t, v[n - 1])) return;
    int pos = n < k ? n++ : k - 1;
    while (pos > 0 && Better(t, v[pos - 1])) {
      v[pos] = v[pos - 1];
      --pos;
    }
    v[pos] = t;
  }
};

struct Accum {
  std::size_t count = 0;
  double sum = 0;
  float max = 0;
  std::size_t above = 0;
};

inline void MergeStats(NodeStats* s, const Accum& a) {
  if (a.count == 0) return;
  s->max_e = s->count ? std::max(s->max_e, a.max) : a.max;
  s->count += a.count;
  s->sum_e += a.sum;
  s->above_half += a.above;
}

// ---------------------------------------------------------------- workspace
struct Workspace {
  std::vector<float> b, d;  // (slots × kBlock) scratch
  std::vector<float> in;    // (inputs × kBlock)
  std::vector<float> e;     // (kBlock) E(a+) scratch for statistics
  std::vector<float> ext;   // extents of a block's whole contacts (grown on demand)
  std::vector<std::uint32_t> i, j;  // pair indices (kBlock)
  std::vector<float*> pb, pd;       // (slots): where each slot lives for this block
  // Grows the buffers (never shrinks, never clears: every slot is written
  // before it is read), so a thread's workspace allocates once.
  void Reserve(int slots, int inputs) {
    const std::size_t ns = std::size_t(std::max(slots, 1)) * kBlock;
    if (b.size() < ns) { b.resize(ns); d.resize(ns); }
    if (in.size() < std::size_t(inputs) * kBlock) in.resize(std::size_t(inputs) * kBlock);
    if (e.size() < kBlock) { e.resize(kBlock); i.resize(kBlock); j.resize(kBlock); }
    pb.resize(std::size_t(std::max(slots, 1)));
    pd.resize(std::size_t(std::max(slots, 1)));
    ResetSlots();
  }
  // All slots back to scratch memory.
  void ResetSlots() {
    for (std::size_t s = 0; s < pb.size(); ++s) {
      pb[s] = b.data() + s * kBlock;
      pd[s] = d.data() + s * kBlock;
    }
  }
  float* B(int slot) { return pb[std::size_t(slot)]; }
  float* D(int slot) { return pd[std::size_t(slot)]; }
  float* In(int k) { return in.data() + std::size_t(k) * kBlock; }
};

// Applies the evidence of a pose-level node to a block: gathered or offset.
using EvidenceFn = std::function<void(int node, float* b, float* d, std::size_t n)>;

// Runs a stage program over n samples whose inputs are in ws.In(); constants
// from `consts`; gathers from `fields` at ws.i / ws.j (pair stage).
// Whether `node` (of level `level`) carries evidence for this primitive.
bool HasEvidence(const NodeEvidence* ev, int node, Level level) {
  if (!ev) return false;
  const std::size_t k = std::size_t(node);
  if (level == Level::kPose) return k < ev->pose.size() && ev->pose[k].size() > 0;
  if (level == Level::kPair) return k < ev->pair.size() && !ev->pair[k].empty();
  return k < ev->primitive.size();
}

// out ∧= fused ⊘ rule (AND: the product form is (b, 1 − d); OR: (1 − b, d),
// handled by the caller through Not): where the node's fused belief equals its
// rule (no evidence there) nothing changes; a zero denominator leaves that
// component alone.
void ResidualAnd(const float* fb, const float* fd, const float* rb, const float* rd, float* ob, float* od,
                 std::size_t n) {
  // In double: a rule's b can be a float denormal, whose quotient overflows float.
  for (std::size_t k = 0; k < n; ++k) {
    if (fb[k] == rb[k] && fd[k] == rd[k]) continue;
    double b = ob[k], p = 1.0 - double(od[k]);
    if (rb[k] > 0.0f) b = b * double(fb[k]) / double(rb[k]);
    if (rd[k] < 1.0f) p = p * (1.0 - double(fd[k])) / (1.0 - double(rd[k]));
    p = std::clamp(p, 0.0, 1.0);
    ob[k] = float(std::clamp(b, 0.0, p));
    od[k] = float(1.0 - p);
  }
}

void RunOps(const StageProgram& sp, std::size_t n, Workspace& ws, const std::vector<Mass>& consts,
            const std::vector<belief::Field>* fields, const EvidenceFn& evidence,
            const NodeEvidence* node_evidence) {
  for (std::size_t at = 0; at < sp.ops.size(); ++at) {
    const Op& op = sp.ops[at];
    if (op.kind == Op::kSkip) {
      if (!HasEvidence(node_evidence, op.node, Level(op.pose_slot))) at += std::size_t(op.input);
      continue;
    }
    float* ob = ws.B(op.out);
    float* od = ws.D(op.out);
    switch (op.kind) {
      case Op::kLeaf:
        belief::DecideField(op.dec, ws.In(op.input), {ob, od, n});
        break;
      case Op::kAnd:
      case Op::kOr: {
        const belief::ConstFieldRef x(ws.B(op.a.index), ws.D(op.a.index), n);
        if (op.b.is_const) {
          const Mass m = consts[op.b.index];
          op.kind == Op::kAnd ? belief::AndConstant(x, m, {ob, od, n}) : belief::OrConstant(x, m, {ob, od, n});
        } else {
          const belief::ConstFieldRef y(ws.B(op.b.index), ws.D(op.b.index), n);
          op.kind == Op::kAnd ? belief::AndFields(x, y, {ob, od, n}) : belief::OrFields(x, y, {ob, od, n});
        }
        break;
      }
      case Op::kNot:
        belief::NotField({ws.B(op.a.index), ws.D(op.a.index), n}, {ob, od, n});
        break;
      case Op::kCopy:
        if (op.a.is_const) {
          const Mass m = consts[op.a.index];
          std::fill(ob, ob + n, m.b);
          std::fill(od, od + n, m.d);
        } else if (op.a.index != op.out) {
          std::copy(ws.B(op.a.index), ws.B(op.a.index) + n, ob);
          std::copy(ws.D(op.a.index), ws.D(op.a.index) + n, od);
        }
        break;
      case Op::kGather: {
        const belief::Field& f = (*fields)[op.node];
        const std::uint32_t* idx = op.pose_slot == 1 ? ws.i.data() : ws.j.data();
        for (std::size_t k = 0; k < n; ++k) {
          ob[k] = f.b[idx[k]];
          od[k] = f.d[idx[k]];
        }
        break;
      }
      case Op::kEvidence:
        if (evidence) evidence(op.node, ob, od, n);
        break;
      case Op::kResidualAnd:
        ResidualAnd(ws.B(op.a.index), ws.D(op.a.index), ws.B(op.b.index), ws.D(op.b.index), ob, od, n);
        break;
      case Op::kResidualOr:  // OR is AND under NOT (De Morgan): swap b and d throughout
        ResidualAnd(ws.D(op.a.index), ws.B(op.a.index), ws.D(op.b.index), ws.B(op.b.index), od, ob, n);
        break;
      case Op::kSkip: break;
    }
  }
}

void BlockStats(const float* b, const float* d, std::size_t n, std::uint32_t first_index,
                const std::uint32_t* index_i, const std::uint32_t* index_j, float* e, Accum* acc,
                TopK* top) {
  // Vectorisable passes: E, then sum / max / count, then the rare top-k offers.
  float sum = 0, mx = -1.f;
  std::size_t above = 0;
#pragma omp simd reduction(+ : sum, above) reduction(max : mx)
  for (std::size_t k = 0; k < n; ++k) {
    const float ek = 0.5f * (1.0f + b[k] - d[k]);
    e[k] = ek;
    sum += ek;
    mx = std::max(mx, ek);
    above += ek > 0.5f ? 1 : 0;
  }
  if (top->k) {
    // Poses come in increasing index (no index_i), so a pose tying with the
    // k-th best loses the tie-break (lower index first) and is skipped too.
    // Runs of 64 whose maximum cannot enter a full list are skipped whole.
    const bool increasing = index_i == nullptr;
    auto out = [&](float v) {
      return top->n == top->k && (v < top->v[top->n - 1].e || (increasing && v == top->v[top->n - 1].e));
    };
    for (std::size_t k0 = 0; k0 < n; k0 += 64) {
      const std::size_t k1 = std::min(n, k0 + 64);
      float run = -1.f;
#pragma omp simd reduction(max : run)
      for (std::size_t k = k0; k < k1; ++k) run = std::max(run, e[k]);
      if (out(run)) continue;
      for (std::size_t k = k0; k < k1; ++k) {
        if (out(e[k])) continue;
        const std::uint32_t i = index_i ? index_i[k] : first_index + std::uint32_t(k);
        const std::uint32_t j = index_j ? index_j[k] : 0;
        top->Offer({e[k], i, j, b[k], d[k]});
      }
    }
  }
  acc->max = acc->count ? std::max(acc->max, mx) : mx;
  acc->count += n;
  acc->sum += double(sum);
  acc->above += above;
}

// Below these sizes a parallel region costs more than it saves (and on a
// loaded machine a descheduled worker can stall the barrier for a whole
// scheduler tick), so small primitives run serially.
constexpr std::ptrdiff_t kMinParallelChunks = 16;   // extents: 16 × 256 contacts
constexpr std::size_t kMinParallelBlocks = 16;      // pose stage: 16 × 2048 poses
constexpr std::size_t kMinParallelPairs = 200000;   // pair stage

int ThreadCount(int requested) {
  if (omp_in_parallel()) return 1;
  return ResolveThreads(requested);
}

}  // namespace

// ============================================================== Evaluator
Evaluator::~Evaluator() = default;
Evaluator::Evaluator(Evaluator&&) noexcept = default;
Evaluator& Evaluator::operator=(Evaluator&&) noexcept = default;

Result<Evaluator> Evaluator::Create(const Hierarchy& h, const Embodiment& robot,
                                    const EvaluationOptions& options) {
  if (auto st = options.Validate(); !st) return st.error();
  if (auto st = robot.Validate(); !st) return st.error();
  Evaluator ev;
  ev.h_ = &h;
  ev.robot_ = robot;
  ev.options_ = options;
  const auto& nodes = h.nodes();
  const std::size_t N = nodes.size();
  // Active set: everything, or the closure of `only`.
  ev.active_.assign(N, options.only.empty());
  if (!options.only.empty()) {
    std::function<void(const Expr&)> mark = [&](const Expr& e) {
      if (e.kind == Expr::Kind::kNodeRef && !ev.active_[e.node]) {
        ev.active_[e.node] = true;
        mark(nodes[e.node].expr);
      }
      for (const auto& c : e.children) mark(c);
    };
    for (const auto& name : options.only) {
      const int k = h.Find(name);
      if (k < 0) return Fail("unknown affordance '", name, "' (not a node of ", h.source(), ")");
      ev.active_[k] = true;
      mark(nodes[k].expr);
    }
  }
  if (!options.bimanual)
    for (std::size_t k = 0; k < N; ++k)
      if (nodes[k].level == Level::kPair) ev.active_[k] = false;

  ev.program_ = std::make_unique<Program>();
  Program& prog = *ev.program_;
  prog.lambda[int(Unit::kLength)] = float(h.parameter("lambda_t", 1000));
  prog.lambda[int(Unit::kAngle)] = float(h.parameter("lambda_r", 20));
  prog.lambda[int(Unit::kScalar)] = float(h.parameter("lambda_c", 50));
  prog.anchor = h.pair_anchor();
  prog.anchor_min_e = options.pair_anchor_min_e >= 0 ? options.pair_anchor_min_e
                                                     : h.parameter("pair_anchor_min_e", 0.5);
  const double margin = 6.0 / prog.lambda[int(Unit::kLength)];
  prog.r_min = std::max(0.0, robot.beta_L - margin);
  prog.r_max = robot.beta_sh + margin;
  prog.pose.node_slot.assign(N, -1);
  prog.pair.node_slot.assign(N, -1);

  // Resolve primitive-level leaves of every expression once.
  std::function<void(const Expr&)> leaves = [&](const Expr& e) {
    if (e.kind == Expr::Kind::kLeaf && e.level == Level::kPrimitive) {
      Compiler tmp{h, robot, prog, prog.pose, {}};
      prog.prim_leaf[&e] = tmp.MakeDecision(e);
    }
    for (const auto& c : e.children) leaves(c);
  };
  for (std::size_t k = 0; k < N; ++k) leaves(nodes[k].expr);

  Compiler pose{h, robot, prog, prog.pose, {}, options.composition, Level::kPose};
  Compiler pair{h, robot, prog, prog.pair, {}, options.composition, Level::kPair};
  for (std::size_t k = 0; k < N; ++k) {
    if (!ev.active_[k]) continue;
    switch (nodes[k].level) {
      case Level::kPrimitive: prog.prim_nodes.push_back(int(k)); break;
      case Level::kPose: pose.CompileNode(int(k)); break;
      case Level::kPair: pair.CompileNode(int(k)); break;
    }
  }
  // Check resolved thresholds are finite.
  for (const StageProgram* sp : {&prog.pose, &prog.pair})
    for (const Op& op : sp->ops)
      if (op.kind == Op::kLeaf && !(std::isfinite(op.dec.beta1) && std::isfinite(op.dec.beta2)))
        return Fail(h.source(), ": a threshold resolves to a non-finite number for robot '", robot.name, "'");
  return ev;
}

namespace {

struct EvalContext {
  const Evaluator::Program& prog;
  const geometry::Primitive& p;
  const sampling::Sampling& s;
  const NodeEvidence* evidence;
  const EvaluationOptions& opt;
};

std::vector<Mass> PrimitiveValues(const Hierarchy& h, const EvalContext& c, std::vector<Mass>* consts) {
  std::vector<Mass> values(h.nodes().size());
  for (int k : c.prog.prim_nodes) {
    Mass m = EvalScalar(h.nodes()[k].expr, c.p, values, c.prog);
    if (c.evidence && std::size_t(k) < c.evidence->primitive.size())
      m = belief::Dempster(m, c.evidence->primitive[k]).m;
    values[k] = m;
  }
  consts->resize(c.prog.consts.size());
  for (std::size_t i = 0; i < c.prog.consts.size(); ++i)
    (*consts)[i] = EvalScalar(*c.prog.consts[i].expr, c.p, values, c.prog);
  return values;
}

// Computes the grasp-volume extents of poses [first, first + n) into the
// workspace's inputs: straight into them when the block holds whole
// contacts, else through the extents scratch (contacts cut by the block).
void BlockExtents(const sampling::ExtentsKernel& kernel, std::size_t R, std::size_t first, std::size_t n,
                  Workspace& ws) {
  const std::size_t c0 = first / R, c1 = (first + n + R - 1) / R;
  if (first % R == 0 && n % R == 0) {
    kernel.Compute(c0, c1, {ws.In(0), ws.In(1), ws.In(2), ws.In(3), first});
    return;
  }
  const std::size_t m = (c1 - c0) * R;
  if (ws.ext.size() < 4 * m) ws.ext.resize(4 * m);
  float* e = ws.ext.data();
  kernel.Compute(c0, c1, {e, e + m, e + 2 * m, e + 3 * m, c0 * R});
  for (int k = 0; k < 4; ++k) {
    const float* src = e + std::size_t(k) * m + (first - c0 * R);
    std::copy(src, src + n, ws.In(k));
  }
}

// Loads the pose-level inputs of poses [first, first + n) (or of idx[0..n))
// into the workspace. Extents come from `ex` when it holds all N poses, else
// `kernel` computes them for the block (poses [first, first + n) only).
void LoadPoseInputs(const StageProgram& sp, const sampling::Sampling& s, const sampling::ExtentFields& ex,
                    const sampling::ExtentsKernel* kernel, const float up[3], const std::uint32_t* idx,
                    std::size_t first, std::size_t n, Workspace& ws) {
  if (ex.vxs.size() != s.size()) {
    BlockExtents(*kernel, std::size_t(s.rotations), first, n, ws);
  } else {
    const float* src[4] = {ex.vxs.data(), ex.vxa.data(), ex.vys.data(), ex.vya.data()};
    for (int k = 0; k < 4; ++k) {
      float* dst = ws.In(k);
      if (idx) {
        for (std::size_t q = 0; q < n; ++q) dst[q] = src[k][idx[q]];
      } else {
        std::copy(src[k] + first, src[k] + first + n, dst);
      }
    }
  }
  if (sp.uses_pose_z) {
    float* dst = ws.In(kInPoseZ);
    for (std::size_t q = 0; q < n; ++q) {
      const std::size_t i = idx ? idx[q] : first + q;
      const std::size_t c = s.contact_of(i);
      dst[q] = up[0] * s.cx[c] + up[1] * s.cy[c] + up[2] * s.cz[c];
    }
  }
}

}  // namespace

PrimitiveEvaluation Evaluator::Evaluate(const geometry::Primitive& p, const sampling::Sampling& s,
                                        const NodeEvidence* evidence) const {
  PrimitiveEvaluation out;
  EvaluateInto(p, s, evidence, &out);
  return out;
}

void Evaluator::EvaluateInto(const geometry::Primitive& p, const sampling::Sampling& s,
                             const NodeEvidence* evidence, PrimitiveEvaluation* outp) const {
  const Program& prog = *program_;
  const auto& nodes = h_->nodes();
  const std::size_t K = nodes.size();
  PrimitiveEvaluation& out = *outp;
  out.primitive_id = p.id;
  out.poses = s.size();
  out.evaluated = active_;
  out.fields.resize(K);
  out.stats.assign(K, NodeStats{});
  out.best_poses.resize(K);
  out.best_pairs.resize(K);
  out.pair_candidate_poses = out.pairs_evaluated = 0;
  const int threads = ThreadCount(options_.threads);
  const auto t0 = std::chrono::steady_clock::now();
  // Grasp-volume extents: (N) arrays when fields are kept (buffers reused
  // when the size matches); else each block computes its own (RunStages).
  const std::size_t N = s.size(), C = s.contacts();
  if (!options_.keep_fields) {
    out.extents = sampling::ExtentFields();
  } else {
    out.extents.vxs.resize(N); out.extents.vxa.resize(N);
    out.extents.vys.resize(N); out.extents.vya.resize(N);
    const sampling::ExtentsKernel kernel(p, s, robot_.beta_F);
    const sampling::ExtentRefs refs{out.extents.vxs.data(), out.extents.vxa.data(), out.extents.vys.data(),
                                    out.extents.vya.data(), 0};
    const std::size_t chunk = 256;
    const std::ptrdiff_t nchunks = std::ptrdiff_t((C + chunk - 1) / chunk);
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads) if (threads > 1 && nchunks >= kMinParallelChunks)
    for (std::ptrdiff_t q = 0; q < nchunks; ++q) {
      const std::size_t c0 = std::size_t(q) * chunk, c1 = std::min(C, c0 + chunk);
      kernel.Compute(c0, c1, refs);
    }
  }
  out.extents_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // Fields that are neither kept nor read by the pair stage stay in the
  // blocks' scratch memory: no (N) arrays to allocate and fill.
  const bool materialise = options_.keep_fields || options_.bimanual;
  for (int k : prog.pose.nodes) {
    out.fields[k].b.resize(materialise ? N : 0);
    out.fields[k].d.resize(materialise ? N : 0);
  }
  RunStages(p, s, evidence, &out, /*compute=*/true);
}

void Evaluator::UpdatePoses(const geometry::Primitive& p, const sampling::Sampling& s,
                            std::span<const std::uint32_t> poses, const NodeEvidence* evidence,
                            PrimitiveEvaluation* out) const {
  const Program& prog = *program_;
  EvalContext ctx{prog, p, s, evidence, options_};
  std::vector<Mass> consts;
  PrimitiveValues(*h_, ctx, &consts);
  const float up[3] = {float(options_.up[0]), float(options_.up[1]), float(options_.up[2])};
  Workspace ws;
  ws.Reserve(prog.pose.num_slots, kNumPoseInputs);
  std::vector<std::uint32_t> idx(kBlock);
  std::vector<float> eb(kBlock), ed(kBlock);
  for (std::size_t first = 0; first < poses.size(); first += kBlock) {
    const std::size_t n = std::min(kBlock, poses.size() - first);
    std::copy(poses.begin() + first, poses.begin() + first + n, idx.begin());
    LoadPoseInputs(prog.pose, s, out->extents, nullptr, up, idx.data(), 0, n, ws);
    EvidenceFn ev;
    if (evidence) {
      ev = [&](int node, float* b, float* d, std::size_t m) {
        if (std::size_t(node) >= evidence->pose.size() || evidence->pose[node].size() == 0) return;
        const belief::Field& f = evidence->pose[node];
        for (std::size_t q = 0; q < m; ++q) {
          eb[q] = f.b[idx[q]];
          ed[q] = f.d[idx[q]];
        }
        belief::DempsterInPlace({b, d, m}, {eb.data(), ed.data(), m});
      };
    }
    RunOps(prog.pose, n, ws, consts, nullptr, ev, evidence);
    for (int k : prog.pose.nodes) {
      const int slot = prog.pose.node_slot[k];
      belief::Field& f = out->fields[k];
      for (std::size_t q = 0; q < n; ++q) {
        f.b[idx[q]] = ws.B(slot)[q];
        f.d[idx[q]] = ws.D(slot)[q];
      }
    }
  }
}

namespace {

// Pair stage over candidate pairs of one primitive.
struct PairStage {
  const Evaluator::Program& prog;
  const Hierarchy& h;
  const EvaluationOptions& opt;
  const geometry::Primitive& p;
  const sampling::Sampling& s;
  const NodeEvidence* evidence;
  const std::vector<Mass>& consts;
  PrimitiveEvaluation* out;
  int threads;

  static std::int64_t Key3(std::int64_t a, std::int64_t b, std::int64_t c) {
    return (a & 0x1FFFFF) | ((b & 0x1FFFFF) << 21) | ((c & 0x1FFFFF) << 42);
  }

  // Candidate contacts (thinned to `step`) and their candidate poses.
  struct Candidates {
    std::vector<std::uint32_t> contacts;  // contact index per candidate contact
    std::vector<std::uint32_t> offset{0}; // candidate poses of contact a: [offset[a], offset[a+1])
    std::vector<std::uint32_t> poses;     // pose index per candidate pose
  };

  Candidates Thin(double step) const {
    Candidates c;
    const std::size_t R = std::size_t(s.rotations), C = s.contacts();
    const belief::Field& af = out->fields[prog.anchor];
    std::unordered_map<std::int64_t, char> seen;
    for (std::size_t k = 0; k < C; ++k) {
      if (step > 0) {
        const std::int64_t key = Key3(std::int64_t(std::floor(s.cx[k] / step)), std::int64_t(std::floor(s.cy[k] / step)),
                                      std::int64_t(std::floor(s.cz[k] / step)));
        // One contact per grid cell and contact kind (face, back face, edge, surface).
        if (!seen.emplace(key * 4 + std::int64_t(s.kind[k]), 1).second) continue;
      }
      const std::size_t before = c.poses.size();
      for (std::size_t r = 0; r < R; r += std::size_t(opt.pair_rotation_stride)) {
        const std::size_t i = k * R + r;
        if (0.5f * (1.0f + af.b[i] - af.d[i]) > prog.anchor_min_e) c.poses.push_back(std::uint32_t(i));
      }
      if (c.poses.size() > before) {
        c.contacts.push_back(std::uint32_t(k));
        c.offset.push_back(std::uint32_t(c.poses.size()));
      }
    }
    return c;
  }

  // Uniform hash grid over candidate contacts with cell size r_max.
  struct Grid {
    std::vector<std::array<std::int64_t, 3>> cell_of;
    std::vector<std::pair<std::int64_t, std::uint32_t>> keyed;
    std::unordered_map<std::int64_t, std::pair<std::uint32_t, std::uint32_t>> range;
  };
  Grid MakeGrid(const Candidates& c) const {
    Grid g;
    const double cell = std::max(prog.r_max, 1e-3);
    g.cell_of.resize(c.contacts.size());
    g.keyed.resize(c.contacts.size());
    for (std::size_t a = 0; a < c.contacts.size(); ++a) {
      const std::uint32_t k = c.contacts[a];
      g.cell_of[a] = {std::int64_t(std::floor(s.cx[k] / cell)), std::int64_t(std::floor(s.cy[k] / cell)),
                      std::int64_t(std::floor(s.cz[k] / cell))};
      g.keyed[a] = {Key3(g.cell_of[a][0], g.cell_of[a][1], g.cell_of[a][2]), std::uint32_t(a)};
    }
    std::sort(g.keyed.begin(), g.keyed.end());
    for (std::size_t a = 0; a < g.keyed.size();) {
      std::size_t b = a;
      while (b < g.keyed.size() && g.keyed[b].first == g.keyed[a].first) ++b;
      g.range[g.keyed[a].first] = {std::uint32_t(a), std::uint32_t(b)};
      a = b;
    }
    return g;
  }

  // Calls f(a, b, dist) for candidate contacts a < b within [r_min, r_max].
  template <class F>
  void ForNeighbours(const Candidates& c, const Grid& g, std::size_t a, F&& f) const {
    const double rmin2 = prog.r_min * prog.r_min, rmax2 = prog.r_max * prog.r_max;
    const std::uint32_t ca = c.contacts[a];
    const float ax = s.cx[ca], ay = s.cy[ca], az = s.cz[ca];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = g.range.find(Key3(g.cell_of[a][0] + dx, g.cell_of[a][1] + dy, g.cell_of[a][2] + dz));
          if (it == g.range.end()) continue;
          for (std::uint32_t kb = it->second.first; kb < it->second.second; ++kb) {
            const std::uint32_t b = g.keyed[kb].second;
            if (b <= a) continue;
            const std::uint32_t cb = c.contacts[b];
            const float vx = ax - s.cx[cb], vy = ay - s.cy[cb], vz = az - s.cz[cb];
            const double d2 = double(vx) * vx + double(vy) * vy + double(vz) * vz;
            if (d2 < rmin2 || d2 > rmax2) continue;
            f(b, vx, vy, vz, float(std::sqrt(d2)));
          }
        }
  }

  std::size_t CountPairs(const Candidates& c, const Grid& g) const {
    std::size_t n = 0;
    for (std::size_t a = 0; a < c.contacts.size(); ++a) {
      const std::size_t na = c.offset[a + 1] - c.offset[a];
      ForNeighbours(c, g, a, [&](std::uint32_t b, float, float, float, float) {
        n += na * (c.offset[b + 1] - c.offset[b]);
      });
      if (n > 4 * opt.max_pairs) break;  // clearly too many: coarsen
    }
    return n;
  }

  void Run() {
    const auto& pair_nodes = prog.pair.nodes;
    if (pair_nodes.empty()) return;
    for (int k : pair_nodes) {
      out->stats[k] = {};
      out->best_pairs[k].clear();
    }
    if (prog.anchor < 0 || out->fields[prog.anchor].size() != s.size()) return;
    // 1. Thin contacts until the candidate pairs fit the budget.
    double step = opt.pair_step;
    Candidates c = Thin(step);
    Grid g = MakeGrid(c);
    std::size_t count = CountPairs(c, g);
    const double base = std::max(opt.pair_step, opt.sampling.step);
    for (int iter = 0; count > opt.max_pairs && iter < 40; ++iter) {
      step = step <= 0 ? base * 1.25 : step * 1.25;
      c = Thin(step);
      g = MakeGrid(c);
      count = CountPairs(c, g);
    }
    out->pair_step_used = step;
    out->pair_candidate_poses = c.poses.size();
    if (c.contacts.size() < 2) return;
    const std::size_t NC = c.poses.size();
    // 2. Compact copies of what pair rules read, indexed by candidate pose:
    //    y axes and the pose-level fields (cache-friendly gathers).
    std::vector<float> yx(NC), yy(NC), yz(NC);
    for (std::size_t q = 0; q < NC; ++q) {
      const std::uint32_t i = c.poses[q];
      const auto [w, x, y, z] = s.Quaternion(i);
      yx[q] = 2 * (x * y - w * z);
      yy[q] = 1 - 2 * (x * x + z * z);
      yz[q] = 2 * (y * z + w * x);
    }
    std::vector<belief::Field> compact(out->fields.size());
    for (const Op& op : prog.pair.ops) {
      if (op.kind != Op::kGather || compact[op.node].size()) continue;
      const belief::Field& f = out->fields[op.node];
      compact[op.node] = belief::Field(NC);
      for (std::size_t q = 0; q < NC; ++q) {
        compact[op.node].b[q] = f.b[c.poses[q]];
        compact[op.node].d[q] = f.d[c.poses[q]];
      }
    }
    // 3. Stream pairs in chunks of candidate contacts; per-chunk statistics.
    const std::size_t chunk = 8;
    const std::size_t nchunks = (c.contacts.size() + chunk - 1) / chunk;
    const std::size_t PN = pair_nodes.size();
    const int best = opt.best;
    const std::size_t cap = std::size_t(std::max(best, 1));
    std::vector<Accum> acc(nchunks * PN);
    std::vector<TopEntry> topbuf(nchunks * PN * cap);
    std::vector<int> topn(nchunks * PN, 0);
    std::vector<std::size_t> chunk_pairs(nchunks, 0);
    const float up[3] = {float(opt.up[0]), float(opt.up[1]), float(opt.up[2])};

#pragma omp parallel num_threads(threads) if (threads > 1 && count >= kMinParallelPairs)
    {
      static thread_local Workspace ws;
      ws.Reserve(prog.pair.num_slots, kNumPairInputs);
      std::vector<TopK> tops(PN);
#pragma omp for schedule(dynamic, 1)
      for (std::ptrdiff_t ch = 0; ch < std::ptrdiff_t(nchunks); ++ch) {
        for (std::size_t q = 0; q < PN; ++q)
          tops[q] = TopK{best, 0, topbuf.data() + (std::size_t(ch) * PN + q) * cap};
        Accum* cacc = acc.data() + std::size_t(ch) * PN;
        std::size_t n = 0, npairs = 0;
        auto flush = [&]() {
          if (n == 0) return;
          EvidenceFn ev;
          if (evidence) {
            ev = [&](int node, float* b, float* d, std::size_t m) {
              if (std::size_t(node) >= evidence->pair.size() || evidence->pair[node].empty()) return;
              for (const PairObservation& o : evidence->pair[node]) {
                for (std::size_t q = 0; q < m; ++q) {
                  const std::uint32_t i = c.poses[ws.i[q]], j = c.poses[ws.j[q]];
                  const std::size_t ci = s.contact_of(i), cj = s.contact_of(j);
                  const float ti[3] = {s.cx[ci], s.cy[ci], s.cz[ci]}, tj[3] = {s.cx[cj], s.cy[cj], s.cz[cj]};
                  const std::array<float, 4> qi = s.Quaternion(i), qj = s.Quaternion(j);
                  const float *t1 = o.x1.t.data(), *q1 = o.x1.q.data(), *t2 = o.x2.t.data(), *q2 = o.x2.q.data();
                  const float k1 = belief::Kernel(o.kernel, ti, qi.data(), t1, q1) * belief::Kernel(o.kernel, tj, qj.data(), t2, q2);
                  const float k2 = belief::Kernel(o.kernel, ti, qi.data(), t2, q2) * belief::Kernel(o.kernel, tj, qj.data(), t1, q1);
                  const auto r = belief::Dempster(Mass{b[q], d[q]}, belief::SpreadObservation(std::max(k1, k2), o.outcome, o.eta));
                  b[q] = r.m.b;
                  d[q] = r.m.d;
                }
              }
            };
          }
          RunOps(prog.pair, n, ws, consts, &compact, ev, evidence);
          for (std::size_t q = 0; q < PN; ++q) {
            const int slot = prog.pair.node_slot[pair_nodes[q]];
            BlockStats(ws.B(slot), ws.D(slot), n, 0, ws.i.data(), ws.j.data(), ws.e.data(), &cacc[q], &tops[q]);
          }
          npairs += n;
          n = 0;
        };
        const std::size_t a0 = std::size_t(ch) * chunk, a1 = std::min(c.contacts.size(), a0 + chunk);
        for (std::size_t a = a0; a < a1; ++a) {
          ForNeighbours(c, g, a, [&](std::uint32_t b, float vx, float vy, float vz, float dist) {
            const float vu = std::fabs(vx * up[0] + vy * up[1] + vz * up[2]) / std::max(dist, 1e-9f);
            const float pup = std::acos(std::min(1.0f, vu));  // 0: one hand above the other
            for (std::uint32_t qa = c.offset[a]; qa < c.offset[a + 1]; ++qa) {
              for (std::uint32_t qb = c.offset[b]; qb < c.offset[b + 1]; ++qb) {
                const float dot = yx[qa] * yx[qb] + yy[qa] * yy[qb] + yz[qa] * yz[qb];
                ws.i[n] = qa;
                ws.j[n] = qb;
                ws.In(kInD)[n] = dist;
                ws.In(kInAlpha)[n] = std::acos(std::clamp(dot, -1.0f, 1.0f));
                ws.In(kInPairUp)[n] = pup;
                if (++n == kBlock) flush();
              }
            }
          });
        }
        flush();
        for (std::size_t q = 0; q < PN; ++q) topn[std::size_t(ch) * PN + q] = tops[q].n;
        chunk_pairs[ch] = npairs;
      }
    }
    // 4. Deterministic merge in chunk order; candidate indices back to poses.
    out->pairs_evaluated = 0;
    for (std::size_t ch = 0; ch < nchunks; ++ch) out->pairs_evaluated += chunk_pairs[ch];
    for (std::size_t q = 0; q < PN; ++q) {
      const int k = pair_nodes[q];
      NodeStats st;
      std::vector<TopEntry> all;
      for (std::size_t ch = 0; ch < nchunks; ++ch) {
        MergeStats(&st, acc[ch * PN + q]);
        const TopEntry* v = topbuf.data() + (ch * PN + q) * cap;
        for (int t = 0; t < topn[ch * PN + q]; ++t) {
          TopEntry e = v[t];
          e.i = c.poses[e.i];
          e.j = c.poses[e.j];
          if (e.i > e.j) std::swap(e.i, e.j);
          all.push_back(e);
        }
      }
      std::sort(all.begin(), all.end(), Better);
      if (all.size() > std::size_t(best)) all.resize(std::size_t(best));
      out->stats[k] = st;
      for (const auto& t : all) out->best_pairs[k].push_back({t.i, t.j, t.b, t.d});
    }
  }
};

}  // namespace

void Evaluator::RefreshStats(const geometry::Primitive& p, const sampling::Sampling& s,
                             const NodeEvidence* evidence, PrimitiveEvaluation* out) const {
  RunStages(p, s, evidence, out, /*compute=*/false);
}

void Evaluator::RunStages(const geometry::Primitive& p, const sampling::Sampling& s,
                          const NodeEvidence* evidence, PrimitiveEvaluation* out, bool compute) const {
  const Program& prog = *program_;
  EvalContext ctx{prog, p, s, evidence, options_};
  std::vector<Mass> consts;
  out->primitive_values = PrimitiveValues(*h_, ctx, &consts);
  const std::size_t N = s.size();
  const int threads = ThreadCount(options_.threads);
  const auto t_start = std::chrono::steady_clock::now();
  const auto& pose_nodes = prog.pose.nodes;
  const std::size_t nb = (N + kBlock - 1) / kBlock;
  const int best = options_.best;
  const std::size_t P = pose_nodes.size();
  std::vector<Accum> acc(nb * P);
  std::vector<TopEntry> topbuf(nb * P * std::size_t(std::max(best, 1)));
  std::vector<int> topn(nb * P, 0);
  const float up[3] = {float(options_.up[0]), float(options_.up[1]), float(options_.up[2])};
  const bool in_fields = !compute || P == 0 || out->fields[pose_nodes[0]].size() == N;
  std::unique_ptr<sampling::ExtentsKernel> kernel;  // extents per block, when not kept
  if (compute && out->extents.vxs.size() != N) kernel = std::make_unique<sampling::ExtentsKernel>(p, s, robot_.beta_F);
  // Evaluate every block (composition + evidence) and collect statistics.
#pragma omp parallel num_threads(threads) if (threads > 1 && nb >= kMinParallelBlocks)
  {
    static thread_local Workspace ws;
    ws.Reserve(compute ? prog.pose.num_slots : 1, kNumPoseInputs);
#pragma omp for schedule(dynamic, 4)
    for (std::ptrdiff_t bi = 0; bi < std::ptrdiff_t(nb); ++bi) {
      const std::size_t first = std::size_t(bi) * kBlock, n = std::min(kBlock, N - first);
      if (compute) {
        // Node results are written straight into the output fields (if any).
        for (std::size_t q = 0; in_fields && q < P; ++q) {
          const int k = pose_nodes[q];
          ws.pb[std::size_t(prog.pose.node_slot[k])] = out->fields[k].b.data() + first;
          ws.pd[std::size_t(prog.pose.node_slot[k])] = out->fields[k].d.data() + first;
        }
        LoadPoseInputs(prog.pose, s, out->extents, kernel.get(), up, nullptr, first, n, ws);
        EvidenceFn ev;
        if (evidence) {
          ev = [&](int node, float* b, float* d, std::size_t m) {
            if (std::size_t(node) >= evidence->pose.size() || evidence->pose[node].size() != N) return;
            belief::DempsterInPlace({b, d, m}, {evidence->pose[node].b.data() + first,
                                                evidence->pose[node].d.data() + first, m});
          };
        }
        RunOps(prog.pose, n, ws, consts, nullptr, ev, evidence);
      }
      for (std::size_t q = 0; q < P; ++q) {
        const int k = pose_nodes[q];
        const int slot = prog.pose.node_slot[k];
        const float* fb = in_fields ? out->fields[k].b.data() + first : ws.B(slot);
        const float* fd = in_fields ? out->fields[k].d.data() + first : ws.D(slot);
        TopK top{best, 0, topbuf.data() + (std::size_t(bi) * P + q) * std::size_t(std::max(best, 1))};
        BlockStats(fb, fd, n, std::uint32_t(first), nullptr, nullptr, ws.e.data(), &acc[std::size_t(bi) * P + q], &top);
        topn[std::size_t(bi) * P + q] = top.n;
      }
    }
  }
  for (std::size_t q = 0; q < P; ++q) {
    const int k = pose_nodes[q];
    NodeStats st;
    std::vector<TopEntry> all;
    for (std::size_t bi = 0; bi < nb; ++bi) {
      MergeStats(&st, acc[bi * P + q]);
      const TopEntry* v = topbuf.data() + (bi * P + q) * std::size_t(std::max(best, 1));
      all.insert(all.end(), v, v + topn[bi * P + q]);
    }
    std::sort(all.begin(), all.end(), Better);
    if (all.size() > std::size_t(best)) all.resize(std::size_t(best));
    out->stats[k] = st;
    out->best_poses[k].clear();
    for (const auto& t : all) out->best_poses[k].push_back({t.i, t.b, t.d});
  }
  for (int k : prog.prim_nodes) {
    const Mass m = out->primitive_values[k];
    const float e = belief::Expected(m);
    out->stats[k] = {1, e, e, e > 0.5f ? 1u : 0u};
  }
  const auto t_mid = std::chrono::steady_clock::now();
  out->unimanual_ms = std::chrono::duration<double, std::milli>(t_mid - t_start).count();
  if (options_.bimanual) {
    PairStage ps{prog, *h_, options_, p, s, evidence, consts, out, threads};
    ps.Run();
  }
  out->bimanual_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_mid).count();
  if (!options_.keep_fields)
    for (int k : pose_nodes) out->fields[k] = belief::Field();
}

}  // namespace afford::hierarchy
