// afford/oac/oac.h — Object-Action Complexes as data (thesis §3.3, §6.1;
// SPEC §12; docs/OAC.md, docs/FORMATS.md "afford.oac/1").
//
// An OAC is (E, T, M): E the execution program (phases of sim/program.h, or
// for a validation OAC the validation action of sim/actions.h), T the
// prediction (preconditions on affordances of the hierarchy, predicted
// symbolic effects), M the success measure (a check on the world state after
// execution) whose statistics live in the memory (actions table).
//
// Files: one JSON object per file, schema "afford.oac/1"; the bundled library
// is DataDir()/oacs/*.json, and a user adds an OAC with a file alone (a file
// or a folder given with --oacs). Parameters are numbers with defaults and
// ranges; a phase field may name a parameter instead of giving a number
// ("distance": "push_distance"), and parameters may be overridden per run
// (within their range).
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/geometry/primitive.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/hierarchy/hierarchy.h"
#include "afford/sim/program.h"

namespace afford::oac {

enum class Kind { kValidation, kExecution };
std::string_view ToString(Kind k);  // "validation", "execution"

// A precondition on one affordance: E(a+) (on = "E") or b (on = "b",
// "validated") of node `affordance` at the proposed pose (pair: pose pair;
// primitive-level nodes: on the primitive) at least `min`.
struct Condition {
  std::string affordance;
  enum class On { kE, kBelief } on = On::kE;
  double min = 0.5;
  std::string ToString() const;  // "E(Push) >= 0.5", "b(Lift) >= 0.6"
};

struct Parameter {
  std::string name;
  double value = 0, min = 0, max = 0;  // default and inclusive range
  // Validation OACs: "value": "robot" takes the robot file's action limit of
  // this name (hierarchy::ActionLimits); an override replaces it.
  bool from_robot = false;
  std::string unit;                    // "m", "rad", "N", "s", "" ...
  std::string description;
};

// A phase as written in the file: the sim::Phase with the names of the
// parameters its fields were bound to ("" = a literal number).
struct PhaseSpec {
  sim::Phase phase;
  std::map<std::string, std::string> bound;  // field ("distance", "force", "angle", "duration") → parameter
};

// M: success when `quantity` ≥ `min` (a number or a parameter's name times
// `factor`). Quantities: displacement, rotation, max_rise, joint (of the
// target body, sim::ProgramResult), grasped, contact (1 or 0), and for
// validation OACs "confirmed" (the validation action's outcome).
struct Measure {
  std::string quantity = "displacement";
  double min = 0;
  std::string parameter;  // "" = min is literal; else min = factor · parameter
  double factor = 1;
  std::string ToString() const;  // "displacement >= 0.5 * push_distance"
};

struct Oac {
  std::string name;                 // unique in a library, e.g. "push-away"
  Kind kind = Kind::kExecution;
  std::string description;
  std::string affordance;           // node whose poses parameterise it (pose- or pair-level)
  bool bimanual = false;            // true when `affordance` is pair-level (two end effectors)
  std::vector<Condition> preconditions;  // all must hold
  std::vector<Parameter> parameters;
  std::vector<PhaseSpec> program;   // execution: run by sim::ProgramRunner; validation: documents the action
  std::vector<std::string> effects; // predicted facts, e.g. "moved(p)", "removed(p)"
  Measure success;
  std::string evidence;             // node the outcome is evidence for ("" = `affordance`; "none" = no evidence)
  std::string source;               // file it came from
  const Parameter* FindParameter(std::string_view name) const;
  bool Has(sim::PhaseType t) const;  // the program has a phase of this type
  // Parameter values: defaults (not the robot's), then `overrides`.
  // The program with parameters bound: defaults, then `overrides` (each must
  // name a parameter and lie in its range). Error e.g. "push-away:
  // parameter distance = 2 is outside [0.05, 0.6] m".
  Result<std::vector<sim::Phase>> Bind(const std::map<std::string, double>& overrides) const;
  Result<std::map<std::string, double>> Values(const std::map<std::string, double>& overrides) const;
};

// Whether primitive p can take the OAC: a validation OAC's action its type
// (sim::CheckPrimitiveType), an execution OAC with a rotate phase an axis
// (not a sphere). Error: one line why not.
Status CheckPrimitive(const Oac& o, const geometry::Primitive& p);

// The action limit of that name (validation OACs' parameters), or nullptr.
double* ActionLimit(hierarchy::ActionLimits& limits, std::string_view name);
bool IsActionLimit(std::string_view name);

// Parses one afford.oac/1 object. Every affordance must be a node of `h`,
// every phase in the vocabulary, every default inside its range, every
// parameter a phase names declared. Errors are one line naming the file and
// the field: "my.json: preconditions[0].affordance: 'Psuh' is not a node of
// the hierarchy".
Result<Oac> ParseOac(std::string_view json_text, std::string_view source, const hierarchy::Hierarchy& h);

class Library {
 public:
  // The bundled OACs (DataDir()/oacs) and then every *.json of each extra
  // path (a file or a folder). A name defined twice is an error.
  static Result<Library> Load(const hierarchy::Hierarchy& h, const std::vector<std::string>& extra = {});
  static Result<Library> FromOacs(std::vector<Oac> oacs);  // duplicate names: error
  const std::vector<Oac>& oacs() const { return oacs_; }
  const Oac* Find(std::string_view name) const;
  // Error: "unknown OAC 'x' (have: bi-lift, bi-turn, ...)".
  Result<const Oac*> Get(std::string_view name) const;

 private:
  std::vector<Oac> oacs_;
};

}  // namespace afford::oac
