// PDDL export of the OAC library and a scene (pddl.h).
#include "afford/oac/pddl.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>

namespace afford::oac {
namespace {

std::string Predicate(const Condition& k) {
  return (k.on == Condition::On::kE ? "affords-" : "validated-") + PredicateName(k.affordance);
}

// "moved(p)" → ("moved", false); "not moved(p)" → ("moved", true).
std::pair<std::string, bool> Effect(const std::string& e) {
  const bool neg = e.rfind("not ", 0) == 0;
  const std::string atom = neg ? e.substr(4) : e;
  return {atom.substr(0, atom.find('(')), neg};
}

std::string Domain(const Library& lib) {
  std::set<std::string> preds;
  for (const auto& o : lib.oacs()) {
    for (const auto& k : o.preconditions) preds.insert(Predicate(k));
    for (const auto& e : o.effects) preds.insert(Effect(e).first);
  }
  std::ostringstream s;
  s << "; afford OAC library as a PDDL domain (afford oac pddl; docs/OAC.md)\n"
    << "(define (domain afford)\n  (:requirements :strips :typing :negative-preconditions)\n"
    << "  (:types primitive)\n  (:predicates";
  for (const auto& p : preds) s << "\n    (" << p << " ?p - primitive)";
  s << ")\n";
  for (const auto& o : lib.oacs()) {
    s << "  (:action " << o.name << "\n    :parameters (?p - primitive)\n    :precondition (and";
    for (const auto& k : o.preconditions) s << " (" << Predicate(k) << " ?p)";
    s << ")\n    :effect (and";
    for (const auto& e : o.effects) {
      const auto [name, neg] = Effect(e);
      s << (neg ? " (not (" : " (") << name << " ?p)" << (neg ? ")" : "");
    }
    s << "))\n";
  }
  s << ")\n";
  return s.str();
}

// The facts that hold initially on primitive i.
std::set<std::string> InitialFacts(const fusion::FusedScene& f, std::size_t i, const Library& lib) {
  std::set<std::string> facts;
  const auto& ev = f.evaluation(i);
  for (const auto& o : lib.oacs())
    for (const auto& k : o.preconditions) {
      const int node = f.hierarchy().Find(k.affordance);
      if (node < 0) continue;
      const auto n = static_cast<std::size_t>(node);
      const auto level = f.hierarchy().nodes()[n].level;
      float best_e = 0, best_b = 0;
      if (level == hierarchy::Level::kPrimitive) {
        best_b = ev.primitive_values[n].b;
        best_e = belief::Expected(ev.primitive_values[n]);
      } else if (level == hierarchy::Level::kPair) {
        for (const auto& bp : ev.best_pairs[n]) {
          best_e = std::max(best_e, belief::Expected(belief::Mass{bp.b, bp.d}));
          best_b = std::max(best_b, bp.b);
        }
      } else if (const belief::Field* fld = f.Field(node, i)) {
        for (std::size_t j = 0; j < fld->size(); ++j) {
          best_e = std::max(best_e, belief::Expected(belief::Mass{fld->b[j], fld->d[j]}));
          best_b = std::max(best_b, fld->b[j]);
        }
      }
      const bool holds = k.on == Condition::On::kE ? best_e > 0.5f : best_b >= 0.5f;
      if (holds) facts.insert(Predicate(k));
    }
  return facts;
}

std::string Trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(s.begin());
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// "removed(p3) and not moved(p5)" → "(removed p3) (not (moved p5))".
Result<std::string> Goal(const std::string& goal, const fusion::FusedScene& f, const Library& lib) {
  std::set<std::string> known;
  for (const auto& o : lib.oacs())
    for (const auto& e : o.effects) known.insert(Effect(e).first);
  std::string out, rest = goal;
  if (Trim(rest).empty()) return Fail("goal: expected NAME(pID) [and NAME(pID) ...], got nothing");
  while (!rest.empty()) {
    const auto cut = rest.find(" and ");
    std::string atom = Trim(rest.substr(0, cut));
    rest = cut == std::string::npos ? "" : rest.substr(cut + 5);
    const bool neg = atom.rfind("not ", 0) == 0;
    if (neg) atom = Trim(atom.substr(4));
    const auto open = atom.find("(p");
    if (open == 0 || open == std::string::npos || atom.back() != ')')
      return Fail("goal: expected NAME(pID) [and ...], got '", atom, "'");
    const std::string name = atom.substr(0, open), id = atom.substr(open + 2, atom.size() - open - 3);
    if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
      return Fail("goal: '", atom, "': expected a primitive as p<id>, e.g. p3");
    if (id.size() > 9 || f.PrimitiveIndex(std::stoi(id)) < 0) return Fail("goal: primitive ", id, " is not in the scene");
    if (!known.count(name)) {
      std::string have;
      for (const auto& k : known) have += (have.empty() ? "" : ", ") + k;
      return Fail("goal: no OAC has the effect '", name, "' (effects: ", have, ")");
    }
    out += neg ? " (not (" + name + " p" + id + "))" : " (" + name + " p" + id + ")";
  }
  return out;
}

}  // namespace

std::string PredicateName(std::string_view node) {
  std::string s;
  for (char c : node) s += std::isalnum(static_cast<unsigned char>(c)) ? char(std::tolower(static_cast<unsigned char>(c))) : '-';
  return s;
}

Result<Pddl> ExportPddl(const fusion::FusedScene& f, const Library& library, std::int64_t scene_id,
                        const std::string& goal) {
  auto g = Goal(goal, f, library);
  if (!g) return g.error();
  Pddl out;
  out.domain = Domain(library);
  std::ostringstream s;
  s << "; afford scene " << scene_id << " as a PDDL problem (afford oac pddl)\n"
    << "(define (problem scene-" << scene_id << ")\n  (:domain afford)\n  (:objects";
  for (std::size_t i = 0; i < f.primitive_count(); ++i) s << " p" << f.primitive(i).id;
  s << (f.primitive_count() ? " - primitive)" : ")") << "\n  (:init";
  for (std::size_t i = 0; i < f.primitive_count(); ++i)
    for (const auto& fact : InitialFacts(f, i, library)) s << "\n    (" << fact << " p" << f.primitive(i).id << ")";
  s << ")\n  (:goal (and" << *g << "))\n)\n";
  out.problem = s.str();
  return out;
}

}  // namespace afford::oac
