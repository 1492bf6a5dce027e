#include "hierarchy/composition.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "afford/hierarchy/engine.h"
#include "hierarchy/value.h"

namespace afford::hierarchy {

std::string_view ToString(Composition c) { return c == Composition::kLiteral ? "literal" : "distinct"; }

Result<Composition> CompositionFromString(std::string_view s) {
  if (s == "distinct") return Composition::kDistinct;
  if (s == "literal") return Composition::kLiteral;
  return Fail("unknown composition '", std::string(s), "' (expected distinct or literal)");
}

namespace internal {
namespace {

// Concatenation by appending (GCC 12 warns falsely on "literal" + std::string).
template <class... A>
std::string Cat(const A&... parts) {
  std::string s;
  (s.append(parts), ...);
  return s;
}

std::string ValueKey(const Value* v) {
  if (!v) return "-";
  switch (v->kind) {
    case Value::kNumber: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", v->number);
      return buf;
    }
    case Value::kParam: return v->param;
    case Value::kBinary: return Cat("(", ValueKey(v->a.get()), std::string(1, v->op), ValueKey(v->b.get()), ")");
  }
  return "?";
}

// The slot a pose-level node reference is evaluated at.
int RefSlot(const Hierarchy& h, const Expr& e, int slot) {
  if (h.nodes()[e.node].level != Level::kPose) return 0;
  return e.pose_slot ? e.pose_slot : slot;
}

struct Flattener {
  const Hierarchy& h;
  Level stage;
  Expr::Kind op;
  Flat* out;
  std::map<std::string, int> seen_terms, seen_nodes;

  void AddTerm(const Expr& e, int slot) {
    ++out->occurrences;
    std::string key = TermKey(h, e, slot);
    if (seen_terms.emplace(key, 1).second) out->terms.push_back({&e, slot, std::move(key)});
  }
  // Whether pose-level node k can be expanded at `slot` in the pair stage.
  bool Readable(int k, int slot) const {
    Flat trial;
    Flattener f{h, stage, op, &trial, {}, {}};
    f.Walk(h.nodes()[k].expr, slot);
    for (const Term& t : trial.terms)
      if (t.expr->level == Level::kPose && t.expr->kind != Expr::Kind::kNodeRef) return false;
    return true;
  }
  void Walk(const Expr& e, int slot) {
    if (e.kind == op) {
      for (const auto& c : e.children) Walk(c, slot);
      return;
    }
    if (e.kind == Expr::Kind::kNodeRef) {
      const Node& m = h.nodes()[e.node];
      const int s = RefSlot(h, e, slot);
      const bool expand = m.level != Level::kPrimitive && m.expr.kind == op &&
                          !(stage == Level::kPair && m.level == Level::kPose && !Readable(e.node, s));
      if (expand) {
        if (seen_nodes.emplace(Cat("N", std::to_string(e.node), "@", std::to_string(s)), 1).second)
          out->absorbed.push_back({e.node, s});
        Walk(m.expr, s);
        return;
      }
    }
    AddTerm(e, slot);
  }
};

}  // namespace

std::string TermKey(const Hierarchy& h, const Expr& e, int slot) {
  switch (e.kind) {
    case Expr::Kind::kLeaf: {
      char buf[64];
      std::snprintf(buf, sizeof buf, "L%d:%d:%d:%.9g:", int(e.property), e.comparison, int(e.approx), e.eta);
      return Cat(buf, ValueKey(e.v1.get()), ":", ValueKey(e.v2.get()),
                 e.level == Level::kPose ? Cat("@", std::to_string(slot)) : std::string());
    }
    case Expr::Kind::kNodeRef: return Cat("N", std::to_string(e.node), "@", std::to_string(RefSlot(h, e, slot)));
    case Expr::Kind::kNot: return Cat("!(", TermKey(h, e.children[0], slot), ")");
    case Expr::Kind::kAnd:
    case Expr::Kind::kOr: {
      std::vector<std::string> keys;
      for (const auto& c : e.children) keys.push_back(TermKey(h, c, slot));
      std::sort(keys.begin(), keys.end());
      std::string k = e.kind == Expr::Kind::kAnd ? "&(" : "|(";
      for (const auto& s : keys) k.append(s).append(",");
      return k.append(")");
    }
  }
  return "?";
}

Flat Flatten(const Hierarchy& h, const Expr& e, int slot, Level stage) {
  Flat out;
  Flattener f{h, stage, e.kind, &out, {}, {}};
  f.Walk(e, slot);
  return out;
}

}  // namespace internal

// ------------------------------------------------------ symbolic evaluation
namespace {

struct Symbolic {
  const Hierarchy& h;
  Composition comp;
  const std::function<belief::Mass(const Expr&)>& leaf;
  std::vector<belief::Mass> node_values;

  belief::Mass Eval(const Expr& e, int slot, Level stage) const {
    switch (e.kind) {
      case Expr::Kind::kLeaf: return leaf(e);
      case Expr::Kind::kNodeRef: return node_values[e.node];
      case Expr::Kind::kNot: return belief::Not(Eval(e.children[0], slot, stage));
      case Expr::Kind::kAnd:
      case Expr::Kind::kOr: {
        std::vector<const Expr*> ops;
        std::vector<int> slots;
        const internal::Flat f = internal::Flatten(h, e, slot, stage);
        if (comp == Composition::kDistinct && f.repeats()) {
          for (const auto& t : f.terms) { ops.push_back(t.expr); slots.push_back(t.slot); }
        } else {
          for (const auto& c : e.children) { ops.push_back(&c); slots.push_back(slot); }
        }
        belief::Mass m = Eval(*ops[0], slots[0], stage);
        for (std::size_t k = 1; k < ops.size(); ++k) {
          const belief::Mass c = Eval(*ops[k], slots[k], stage);
          m = e.kind == Expr::Kind::kAnd ? belief::And(m, c) : belief::Or(m, c);
        }
        return m;
      }
    }
    return {};
  }
};

}  // namespace

std::vector<belief::Mass> EvaluateSymbolic(const Hierarchy& h, Composition composition,
                                           const std::function<belief::Mass(const Expr& leaf)>& leaf) {
  Symbolic s{h, composition, leaf, std::vector<belief::Mass>(h.nodes().size())};
  for (std::size_t k = 0; k < h.nodes().size(); ++k) {
    const Node& n = h.nodes()[k];
    s.node_values[k] = s.Eval(n.expr, 0, n.level == Level::kPrimitive ? Level::kPose : n.level);
  }
  return s.node_values;
}

std::vector<belief::Mass> Ceilings(const Hierarchy& h, Composition composition, bool fixed_object) {
  return EvaluateSymbolic(h, composition, [&](const Expr& e) {
    const bool size = e.property == Property::kWidth || e.property == Property::kHeight ||
                      e.property == Property::kDepth;
    bool holds = true;
    if (size) {
      const bool large = fixed_object && e.property == Property::kWidth;
      holds = e.comparison == 0 ? large : e.comparison == 1 ? !large : true;
    }
    return holds ? belief::Mass{e.eta, 0.f} : belief::Mass{0.f, e.eta};
  });
}

}  // namespace afford::hierarchy
