// afford/oac/pddl.h — the OAC library and a scene as PDDL (thesis §3.3: the
// symbolic side of an OAC is what a planner needs; docs/OAC.md "PDDL").
//
// Domain (STRIPS with negative preconditions and typing): one action per
// OAC, parameter ?p - primitive (one primitive, one or two hands);
// precondition the conjunction of its conditions, each an affordance
// predicate — E conditions as (affords-<node> ?p), b conditions as
// (validated-<node> ?p), node names lower-cased; effects its predicted facts
// (NAME(p) → (NAME ?p), "not NAME(p)" → (not (NAME ?p))).
// Problem: the scene's primitives as objects p<id>; the initial state holds
// (affords-<node> p<id>) where the node's largest fused E(a+) on the
// primitive is above ½ (SPEC §8: a+ predicted), and (validated-<node> p<id>)
// where its largest fused b is at least ½; the goal is given as text,
// "removed(p3) and not moved(p5)".
#pragma once

#include <cstdint>
#include <string>

#include "afford/core/result.h"
#include "afford/fusion/fusion.h"
#include "afford/oac/oac.h"

namespace afford::oac {

struct Pddl {
  std::string domain, problem;
};

// Errors: a goal that does not parse ("goal: expected NAME(pID) [and ...],
// got 'x'"), names a primitive that is not in the scene or a fact no OAC
// produces.
Result<Pddl> ExportPddl(const fusion::FusedScene& f, const Library& library, std::int64_t scene_id,
                        const std::string& goal);

// The PDDL predicate of a node name: "Bi-Turn" → "bi-turn".
std::string PredicateName(std::string_view node);

}  // namespace afford::oac
