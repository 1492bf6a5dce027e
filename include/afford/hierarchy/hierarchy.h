// afford/hierarchy/hierarchy.h — the declarative whole-body affordance
// hierarchy (thesis chapter 5, Table A.2; SPEC §7).
//
// The hierarchy is data: data/hierarchy/whole_body.json holds every row of
// Table A.2 as a rule such as
//   {"name": "Support", "layer": "A2", "rule": "G-Platform & Fixed & Horizontal"}
//   {"name": "G-Prismatic", "layer": "A0", "rule": "v_x^s > beta_B & v_y^a < beta_A"}
// The rule language (docs/HIERARCHY.md):
//   expr    := term ('|' term)*            subjective-logic OR   ('or' also accepted)
//   term    := factor ('&' factor)*        subjective-logic AND  ('and')
//   factor  := '!' factor | '(' expr ')' | NODE | NODE '(' 'x1'|'x2' ')' | leaf
//   leaf    := PROP '>' value | PROP '<' value
//            | PROP '~' value '+-' value            (≈: Γ∈[c−ε, c+ε])
//            | PROP 'in' '[' value ',' value ']'
//   value   := number | PARAM | 'pi' | value ('*'|'/'|'+'|'-') value | '(' value ')'
// Properties (levels): primitive: width height depth up circular area
// thickness radius; pose: v_x^s v_x^a v_y^s v_y^a pose_z; pair: d alpha pair_up.
// Parameters: the file's "parameters" plus the robot's beta_L beta_B beta_A
// beta_F beta_sh. A threshold leaf becomes b = η·Γ, d = η·(1 − Γ) with the
// node's "eta" (default parameters.eta_property) and λ by unit (lambda_t per
// metre, lambda_r per radian, lambda_c for unitless properties).
//
// Levels are inferred: a node is primitive-level (P0), pose-level (A0–A2) or
// pair-level (P1, A3–A6) from what its rule uses; the declared layer must
// agree. Pose-level nodes are used inside pair rules as NODE(x1) / NODE(x2).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"

namespace afford::hierarchy {

enum class Level { kPrimitive = 0, kPose = 1, kPair = 2 };
std::string_view ToString(Level l);

enum class Unit { kLength, kAngle, kScalar };

// Properties the rules can threshold.
enum class Property {
  // primitive level
  kWidth, kHeight, kDepth, kUp, kCircular, kArea, kThickness, kRadius,
  // pose level
  kVxs, kVxa, kVys, kVya, kPoseZ,
  // pair level
  kPairDistance, kPairAngle, kPairUp,
};
inline constexpr int kNumProperties = 16;
std::string_view ToString(Property p);
Level LevelOf(Property p);
Unit UnitOf(Property p);

// Parsed rule expression (a tree). Values are already resolved to numbers
// except robot parameters, which are kept symbolic so one hierarchy serves
// every embodiment.
struct Value;  // defined in the implementation
struct Expr {
  enum class Kind { kAnd, kOr, kNot, kNodeRef, kLeaf };
  Kind kind = Kind::kLeaf;
  std::vector<Expr> children;          // kAnd/kOr (≥ 2), kNot (1)
  int node = -1;                       // kNodeRef: index into Hierarchy::nodes()
  int pose_slot = 0;                   // kNodeRef inside pair rules: 0 none, 1 = x1, 2 = x2
  Property property = Property::kWidth;  // kLeaf
  int comparison = 0;                  // kLeaf: 0 '>', 1 '<', 2 interval
  std::shared_ptr<const Value> v1, v2; // kLeaf thresholds (interval: v1 = lo/centre, v2 = hi/eps)
  bool approx = false;                 // kLeaf '~': v1 ± v2
  float eta = 0.9f;                    // certainty of the leaf
  Level level = Level::kPrimitive;     // inferred
};

struct Node {
  std::string name;
  std::string layer;   // P0, A0, A1, A2, P1, A3, A4, A5, A6
  std::string rule;    // source text
  std::string description;
  Level level = Level::kPrimitive;
  bool affordance = false;  // layers A*: reported in summaries
  Expr expr;
};

class Hierarchy {
 public:
  // Loads a definition file; errors name the file and node, e.g.
  // "h.json: node 'Support': unknown node or property 'G-Plaform'".
  static Result<Hierarchy> Load(const std::string& path);
  static Result<Hierarchy> Parse(std::string_view json_text, std::string_view source_name);
  // data/hierarchy/whole_body.json
  static Result<Hierarchy> LoadDefault();

  // Nodes in evaluation order (every node after the nodes it uses).
  const std::vector<Node>& nodes() const { return nodes_; }
  int Find(std::string_view name) const;  // −1 if absent
  const std::map<std::string, double, std::less<>>& parameters() const { return parameters_; }
  double parameter(std::string_view name, double fallback) const;
  const std::string& source() const { return source_; }

  // Affordance nodes in file order, by level.
  std::vector<int> Affordances(Level level) const;

  // Evaluates a threshold value for a robot (parameters and beta_*).
  double Resolve(const Value& v, const struct Embodiment& robot) const;

  // Name of the pose-level node whose E > pair_anchor_min_e makes a pose a
  // candidate for bimanual pairs (parameter "pair_anchor", default Grasp).
  int pair_anchor() const { return pair_anchor_; }

 private:
  // Parse() without its guard against unexpected JSON value types.
  static Result<Hierarchy> ParseChecked(std::string_view json_text, std::string_view source_name);
  std::vector<Node> nodes_;
  std::map<std::string, double, std::less<>> parameters_;
  std::string source_;
  int pair_anchor_ = -1;
};

}  // namespace afford::hierarchy
