// afford/io/affordances_json.h — the affordance summary (SPEC §9, contract),
// written as OUT/affordances.json by `afford evaluate` and `afford detect`,
// and the readable primitive × affordance table printed by both.
#pragma once

#include <string>

#include "afford/hierarchy/engine.h"
#include "afford/io/primitives_json.h"

namespace afford::io {

// {"schema": "afford.affordances/1", "robot": .., "primitives": [{"id", "type",
//  "samples", "affordances": {NAME: {"samples"|"pairs", "max_e", "mean_e",
//  "above_half", "best": [...]}}}]}. Every affordance node of the hierarchy is
// listed for every primitive (also when nothing is above ½).
std::string AffordanceSummaryJson(const hierarchy::Hierarchy& h, const PrimitiveScene& scene,
                                  const hierarchy::SceneEvaluation& eval);

// One row per primitive: id, type, name, samples, then per affordance
// "max_e/count(E>0.5)". `columns` selects affordances (empty: all).
std::string FormatAffordanceTable(const hierarchy::Hierarchy& h, const PrimitiveScene& scene,
                                  const hierarchy::SceneEvaluation& eval,
                                  const std::vector<std::string>& columns = {});

}  // namespace afford::io
