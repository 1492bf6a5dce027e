// composition.h (internal) — which operands a conjunction (disjunction)
// composes in the distinct composition (docs/HIERARCHY.md "Composition",
// DECISIONS 16).
//
// Flatten() expands an AND (OR) expression through the nodes it uses whose
// rule is itself an AND (OR), carrying the pose slot (x1, x2) into pose-level
// nodes, and lists each distinct operand ("term") once. Two occurrences are the
// same term when they are the same node at the same pose (primitive-level and
// pair-level nodes have one value per primitive / pair, so their slot does not
// matter), or the same threshold leaf at the same pose. Primitive-level nodes
// are never expanded (each is one constant term). In the pair stage a
// pose-level node is expanded only if every term of its expansion can be read
// there (pose-level node fields and primitive-level constants), since pair
// rules cannot evaluate pose-level thresholds.
//
// The expanded nodes are listed in `absorbed`: where such a node carries its
// own evidence, the engine multiplies its evidence factor into the result
// (engine.cc, Op::kResidual).
#pragma once

#include <string>
#include <vector>

#include "afford/hierarchy/hierarchy.h"

namespace afford::hierarchy::internal {

struct Term {
  const Expr* expr = nullptr;
  int slot = 0;  // pose slot the term is evaluated at (pair stage: 1 = x1, 2 = x2)
  std::string key;
};
struct Absorbed {
  int node = -1;
  int slot = 0;
};
struct Flat {
  std::vector<Term> terms;          // distinct terms, first occurrence order
  std::vector<Absorbed> absorbed;   // distinct expanded nodes, in expansion order
  std::size_t occurrences = 0;      // terms counted with multiplicity
  bool repeats() const { return occurrences > terms.size(); }
};

// e.kind must be Expr::Kind::kAnd or kOr; `stage` is the level of the stage
// compiling it (kPose or kPair).
Flat Flatten(const Hierarchy& h, const Expr& e, int slot, Level stage);

// Canonical identity of an operand (see above).
std::string TermKey(const Hierarchy& h, const Expr& e, int slot);

}  // namespace afford::hierarchy::internal
