#include "afford/hierarchy/hierarchy.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "afford/core/file.h"
#include "afford/hierarchy/embodiment.h"
#include "hierarchy/value.h"

namespace afford::hierarchy {

std::string_view ToString(Level l) {
  switch (l) {
    case Level::kPrimitive: return "primitive";
    case Level::kPose: return "pose";
    case Level::kPair: return "pair";
  }
  return "?";
}

namespace {

struct PropInfo {
  const char* name;
  Property p;
  Level level;
  Unit unit;
};
constexpr PropInfo kProps[] = {
    {"width", Property::kWidth, Level::kPrimitive, Unit::kLength},
    {"height", Property::kHeight, Level::kPrimitive, Unit::kLength},
    {"depth", Property::kDepth, Level::kPrimitive, Unit::kLength},
    {"up", Property::kUp, Level::kPrimitive, Unit::kAngle},
    {"circular", Property::kCircular, Level::kPrimitive, Unit::kScalar},
    {"area", Property::kArea, Level::kPrimitive, Unit::kScalar},
    {"thickness", Property::kThickness, Level::kPrimitive, Unit::kLength},
    {"radius", Property::kRadius, Level::kPrimitive, Unit::kLength},
    {"v_x^s", Property::kVxs, Level::kPose, Unit::kLength},
    {"v_x^a", Property::kVxa, Level::kPose, Unit::kLength},
    {"v_y^s", Property::kVys, Level::kPose, Unit::kLength},
    {"v_y^a", Property::kVya, Level::kPose, Unit::kLength},
    {"pose_z", Property::kPoseZ, Level::kPose, Unit::kLength},
    {"d", Property::kPairDistance, Level::kPair, Unit::kLength},
    {"alpha", Property::kPairAngle, Level::kPair, Unit::kAngle},
    {"pair_up", Property::kPairUp, Level::kPair, Unit::kAngle},
};

const PropInfo* FindProp(std::string_view n) {
  for (const auto& p : kProps)
    if (n == p.name) return &p;
  return nullptr;
}

const char* kRobotParams[] = {"beta_L", "beta_B", "beta_A", "beta_F", "beta_sh"};
bool IsRobotParam(std::string_view n) {
  for (const char* r : kRobotParams)
    if (n == r) return true;
  return false;
}

// ---------------------------------------------------------------- tokenizer
struct Token {
  enum Kind { kIdent, kNumber, kOp, kEnd } kind;
  std::string text;
  double number = 0;
  std::size_t pos = 0;
};

bool IdentStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IdentChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '^' || c == '-';
}

Result<std::vector<Token>> Tokenize(std::string_view s) {
  std::vector<Token> t;
  std::size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
    if (IdentStart(c)) {
      std::size_t j = i + 1;
      while (j < s.size() && IdentChar(s[j])) ++j;
      // A trailing '-' belongs to an operator, not the name.
      while (j > i + 1 && s[j - 1] == '-') --j;
      t.push_back({Token::kIdent, std::string(s.substr(i, j - i)), 0, i});
      i = j;
      continue;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || (c == '.' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      std::size_t j = i;
      while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.' || s[j] == 'e' || s[j] == 'E' ||
                              ((s[j] == '-' || s[j] == '+') && j > i && (s[j - 1] == 'e' || s[j - 1] == 'E'))))
        ++j;
      const std::string num(s.substr(i, j - i));
      char* end = nullptr;
      const double v = std::strtod(num.c_str(), &end);
      if (*end) return Fail("bad number '", num, "' at column ", i + 1);
      t.push_back({Token::kNumber, num, v, i});
      i = j;
      continue;
    }
    if (s.substr(i, 2) == "+-" || s.substr(i, 2) == "&&" || s.substr(i, 2) == "||") {
      std::string op(s.substr(i, 2));
      if (op == "&&") op = "&";
      if (op == "||") op = "|";
      t.push_back({Token::kOp, op, 0, i});
      i += 2;
      continue;
    }
    if (s.substr(i, 2) == "\xc2\xb1") {  // ±
      t.push_back({Token::kOp, "+-", 0, i});
      i += 2;
      continue;
    }
    if (std::string_view("&|!()<>~[],*/+-").find(c) != std::string_view::npos) {
      t.push_back({Token::kOp, std::string(1, c), 0, i});
      ++i;
      continue;
    }
    return Fail("unexpected character '", std::string(1, c), "' at column ", i + 1);
  }
  t.push_back({Token::kEnd, "", 0, s.size()});
  return t;
}

// ------------------------------------------------------------------- parser
class RuleParser {
 public:
  RuleParser(std::vector<Token> toks, const std::map<std::string, int, std::less<>>& names,
             const std::map<std::string, double, std::less<>>& params, float eta)
      : t_(std::move(toks)), names_(names), params_(params), eta_(eta) {}

  Result<Expr> Parse() {
    auto e = ParseOr();
    if (!e) return e;
    if (Peek().kind != Token::kEnd) return Err("unexpected '" + Peek().text + "'");
    return e;
  }

 private:
  const Token& Peek(int k = 0) const { return t_[std::min(pos_ + k, t_.size() - 1)]; }
  const Token& Next() { return t_[std::min(pos_++, t_.size() - 1)]; }
  bool IsOp(const char* op, int k = 0) const { return Peek(k).kind == Token::kOp && Peek(k).text == op; }
  bool IsWord(const char* w, int k = 0) const { return Peek(k).kind == Token::kIdent && Peek(k).text == w; }
  Error Err(const std::string& what) const {
    return Fail(what, " at column ", Peek().pos + 1);
  }

  Result<Expr> ParseOr() {
    auto first = ParseAnd();
    if (!first) return first;
    Expr e = std::move(*first);
    while (IsOp("|") || IsWord("or")) {
      Next();
      auto rhs = ParseAnd();
      if (!rhs) return rhs;
      e = Combine(Expr::Kind::kOr, std::move(e), std::move(*rhs));
    }
    return e;
  }
  Result<Expr> ParseAnd() {
    auto first = ParseFactor();
    if (!first) return first;
    Expr e = std::move(*first);
    while (IsOp("&") || IsWord("and")) {
      Next();
      auto rhs = ParseFactor();
      if (!rhs) return rhs;
      e = Combine(Expr::Kind::kAnd, std::move(e), std::move(*rhs));
    }
    return e;
  }
  static Expr Combine(Expr::Kind k, Expr a, Expr b) {
    if (a.kind == k) {
      a.children.push_back(std::move(b));
      return a;
    }
    Expr e;
    e.kind = k;
    e.children.push_back(std::move(a));
    e.children.push_back(std::move(b));
    return e;
  }
  Result<Expr> ParseFactor() {
    if (IsOp("!") || IsWord("not")) {
      Next();
      auto c = ParseFactor();
      if (!c) return c;
      Expr e;
      e.kind = Expr::Kind::kNot;
      e.children.push_back(std::move(*c));
      return e;
    }
    if (IsOp("(")) {
      Next();
      auto e = ParseOr();
      if (!e) return e;
      if (!IsOp(")")) return Err("expected ')'");
      Next();
      return e;
    }
    if (Peek().kind != Token::kIdent) return Err("expected a node, a property comparison or '('");
    const Token name = Next();
    // Leaf: PROPERTY op value
    if (IsOp(">") || IsOp("<") || IsOp("~") || IsWord("in")) {
      const PropInfo* p = FindProp(name.text);
      if (!p) return Fail("unknown property '", name.text, "' at column ", name.pos + 1);
      Expr e;
      e.kind = Expr::Kind::kLeaf;
      e.property = p->p;
      e.level = p->level;
      e.eta = eta_;
      if (IsOp(">") || IsOp("<")) {
        e.comparison = IsOp(">") ? 0 : 1;
        Next();
        auto v = ParseValue();
        if (!v) return v.error();
        e.v1 = *v;
      } else if (IsOp("~")) {
        Next();
        e.comparison = 2;
        e.approx = true;
        auto c = ParseValue();
        if (!c) return c.error();
        if (!IsOp("+-")) return Err("expected '+-' (tolerance) after the value of '~'");
        Next();
        auto eps = ParseValue();
        if (!eps) return eps.error();
        e.v1 = *c;
        e.v2 = *eps;
      } else {
        Next();  // in
        if (!IsOp("[")) return Err("expected '[' after 'in'");
        Next();
        auto lo = ParseValue();
        if (!lo) return lo.error();
        if (!IsOp(",")) return Err("expected ','");
        Next();
        auto hi = ParseValue();
        if (!hi) return hi.error();
        if (!IsOp("]")) return Err("expected ']'");
        Next();
        e.comparison = 2;
        e.v1 = *lo;
        e.v2 = *hi;
      }
      return e;
    }
    auto it = names_.find(name.text);
    if (it == names_.end()) {
      if (FindProp(name.text))
        return Fail("property '", name.text, "' needs a comparison (>, <, ~, in) at column ", name.pos + 1);
      return Fail("unknown node or property '", name.text, "' at column ", name.pos + 1);
    }
    Expr e;
    e.kind = Expr::Kind::kNodeRef;
    e.node = it->second;
    if (IsOp("(")) {
      Next();
      if (!(IsWord("x1") || IsWord("x2"))) return Err("expected x1 or x2");
      e.pose_slot = Peek().text == "x1" ? 1 : 2;
      Next();
      if (!IsOp(")")) return Err("expected ')'");
      Next();
    }
    return e;
  }

  // value := sum; sum := prod (('+'|'-') prod)*; prod := atom (('*'|'/') atom)*
  Result<std::shared_ptr<const Value>> ParseValue() { return ParseSum(); }
  Result<std::shared_ptr<const Value>> ParseSum() {
    auto a = ParseProd();
    if (!a) return a;
    auto v = *a;
    while (IsOp("+") || IsOp("-")) {
      const char op = Next().text[0];
      auto b = ParseProd();
      if (!b) return b;
      v = Value::Binary(op, v, *b);
    }
    return v;
  }
  Result<std::shared_ptr<const Value>> ParseProd() {
    auto a = ParseAtom();
    if (!a) return a;
    auto v = *a;
    while (IsOp("*") || IsOp("/")) {
      const char op = Next().text[0];
      auto b = ParseAtom();
      if (!b) return b;
      v = Value::Binary(op, v, *b);
    }
    return v;
  }
  Result<std::shared_ptr<const Value>> ParseAtom() {
    if (IsOp("(")) {
      Next();
      auto v = ParseSum();
      if (!v) return v;
      if (!IsOp(")")) return Err("expected ')'");
      Next();
      return v;
    }
    if (IsOp("-")) {
      Next();
      auto v = ParseAtom();
      if (!v) return v;
      return Value::Binary('-', Value::Number(0), *v);
    }
    if (Peek().kind == Token::kNumber) return Value::Number(Next().number);
    if (Peek().kind == Token::kIdent) {
      const Token n = Next();
      if (n.text == "pi") return Value::Number(std::numbers::pi);
      if (IsRobotParam(n.text)) return Value::Param(n.text);
      auto it = params_.find(n.text);
      if (it == params_.end())
        return Fail("unknown parameter '", n.text, "' at column ", n.pos + 1,
                    " (define it in \"parameters\" or use beta_L, beta_B, beta_A, beta_F, beta_sh)");
      return Value::Number(it->second);
    }
    return Err("expected a number, a parameter or '('");
  }

  std::vector<Token> t_;
  std::size_t pos_ = 0;
  const std::map<std::string, int, std::less<>>& names_;
  const std::map<std::string, double, std::less<>>& params_;
  float eta_;
};

Level ExpectedLevel(std::string_view layer, bool* ok) {
  *ok = true;
  if (layer == "P0") return Level::kPrimitive;
  if (layer == "A0" || layer == "A1" || layer == "A2") return Level::kPose;
  if (layer == "P1" || layer == "A3" || layer == "A4" || layer == "A5" || layer == "A6")
    return Level::kPair;
  *ok = false;
  return Level::kPrimitive;
}

}  // namespace

// ------------------------------------------------------------------ loading
Result<Hierarchy> Hierarchy::Load(const std::string& path) {
  auto text = ReadFile(path, "hierarchy file");
  if (!text) return text.error();
  return Parse(*text, path);
}

Result<Hierarchy> Hierarchy::LoadDefault() { return Load(DataDir() + "/hierarchy/whole_body.json"); }

Result<Hierarchy> Hierarchy::Parse(std::string_view text, std::string_view source_name) {
  // Field accessors can still throw on unexpected JSON types: one line, never a crash.
  try {
    return ParseChecked(text, source_name);
  } catch (const nlohmann::json::exception& e) {
    return Fail(std::string(source_name), ": unexpected JSON value (", e.what(), ")");
  }
}

Result<Hierarchy> Hierarchy::ParseChecked(std::string_view text, std::string_view source_name) {
  const std::string src(source_name);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return Fail(src, ": invalid JSON (", e.what(), ")");
  }
  if (!j.is_object()) return Fail(src, ": expected a JSON object");
  if (!j.contains("schema") || !j["schema"].is_string())
    return Fail(src, ": missing \"schema\" (expected \"afford.hierarchy/1\")");
  const std::string schema = j["schema"];
  if (schema.rfind("afford.hierarchy/", 0) != 0)
    return Fail(src, ": schema '", schema, "' is not a hierarchy file (expected afford.hierarchy/1)");
  if (schema != "afford.hierarchy/1")
    return Fail(src, ": unsupported schema version '", schema, "' (this build reads afford.hierarchy/1)");

  Hierarchy h;
  h.source_ = src;
  if (j.contains("parameters")) {
    if (!j["parameters"].is_object()) return Fail(src, ": parameters: expected an object");
    for (auto& [k, v] : j["parameters"].items()) {
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        return Fail(src, ": parameters.", k, ": expected a finite number");
      if (IsRobotParam(k) || k == "pi")
        return Fail(src, ": parameters.", k, ": reserved name (robot parameter or constant)");
      h.parameters_[k] = v.get<double>();
    }
  }
  auto param = [&](const char* k, double def) { return h.parameter(k, def); };
  for (const char* lam : {"lambda_t", "lambda_r", "lambda_c"})
    if (!(param(lam, 1) > 0)) return Fail(src, ": parameters.", lam, ": expected a positive number");
  const double eta_default = param("eta_property", 0.9);
  if (!(eta_default >= 0 && eta_default <= 1))
    return Fail(src, ": parameters.eta_property: expected a certainty in [0, 1], got ", eta_default);

  if (!j.contains("nodes") || !j["nodes"].is_array())
    return Fail(src, ": missing \"nodes\" (expected an array of nodes)");
  const auto& jn = j["nodes"];
  std::vector<Node> file_nodes;
  std::map<std::string, int, std::less<>> names;
  for (std::size_t i = 0; i < jn.size(); ++i) {
    const auto& n = jn[i];
    const std::string where = src + ": nodes[" + std::to_string(i) + "]";
    if (!n.is_object()) return Fail(where, ": expected an object");
    if (!n.contains("name") || !n["name"].is_string() || n["name"].get<std::string>().empty())
      return Fail(where, ": missing \"name\"");
    Node node;
    node.name = n["name"];
    if (FindProp(node.name) || IsRobotParam(node.name) || node.name == "x1" || node.name == "x2" ||
        node.name == "and" || node.name == "or" || node.name == "not" || node.name == "in")
      return Fail(where, ": node name '", node.name, "' is reserved");
    for (char c : node.name)
      if (!IdentChar(c)) return Fail(where, ": node name '", node.name, "' may only use letters, digits, _ ^ -");
    if (!IdentStart(node.name[0]) || node.name.back() == '-')
      return Fail(where, ": node name '", node.name, "' must start with a letter and not end with '-'");
    if (names.count(node.name)) return Fail(src, ": node '", node.name, "' is defined twice");
    if (!n.contains("rule") || !n["rule"].is_string())
      return Fail(src, ": node '", node.name, "': missing \"rule\"");
    if (!n.contains("layer") || !n["layer"].is_string())
      return Fail(src, ": node '", node.name, "': missing \"layer\" (P0, A0, A1, A2, P1, A3, A4, A5, A6)");
    node.rule = n["rule"];
    node.layer = n["layer"];
    node.description = n.value("description", "");
    bool ok;
    ExpectedLevel(node.layer, &ok);
    if (!ok)
      return Fail(src, ": node '", node.name, "': unknown layer '", node.layer,
                  "' (expected P0, A0, A1, A2, P1, A3, A4, A5 or A6)");
    node.affordance = node.layer[0] == 'A';
    names[node.name] = int(i);
    file_nodes.push_back(std::move(node));
  }
  // Parse rules (references by file index for now).
  for (std::size_t i = 0; i < file_nodes.size(); ++i) {
    Node& node = file_nodes[i];
    double eta = eta_default;
    if (jn[i].contains("eta")) {
      if (!jn[i]["eta"].is_number()) return Fail(src, ": node '", node.name, "': eta: expected a number");
      eta = jn[i]["eta"].get<double>();
      if (!(eta >= 0 && eta <= 1))
        return Fail(src, ": node '", node.name, "': eta: expected a certainty in [0, 1], got ", eta);
    }
    auto toks = Tokenize(node.rule);
    if (!toks) return Fail(src, ": node '", node.name, "': ", toks.message());
    RuleParser parser(std::move(*toks), names, h.parameters_, float(eta));
    auto e = parser.Parse();
    if (!e) return Fail(src, ": node '", node.name, "': ", e.message());
    node.expr = std::move(*e);
  }
  // Cycle check and topological order (stable in file order).
  const std::size_t N = file_nodes.size();
  std::vector<std::vector<int>> deps(N);
  std::function<void(const Expr&, std::vector<int>&)> collect = [&](const Expr& e, std::vector<int>& out) {
    if (e.kind == Expr::Kind::kNodeRef) out.push_back(e.node);
    for (const auto& c : e.children) collect(c, out);
  };
  for (std::size_t i = 0; i < N; ++i) collect(file_nodes[i].expr, deps[i]);
  std::vector<int> state(N, 0), order;
  std::vector<int> stack;
  std::string cycle;
  std::function<bool(int)> visit = [&](int v) -> bool {
    if (state[v] == 2) return true;
    if (state[v] == 1) {
      auto it = std::find(stack.begin(), stack.end(), v);
      for (; it != stack.end(); ++it) cycle += file_nodes[*it].name + " -> ";
      cycle += file_nodes[v].name;
      return false;
    }
    state[v] = 1;
    stack.push_back(v);
    for (int d : deps[v])
      if (!visit(d)) return false;
    stack.pop_back();
    state[v] = 2;
    order.push_back(v);
    return true;
  };
  for (std::size_t i = 0; i < N; ++i)
    if (!visit(int(i))) return Fail(src, ": cycle in the hierarchy: ", cycle);
  std::vector<int> new_index(N);
  for (std::size_t k = 0; k < N; ++k) new_index[order[k]] = int(k);
  std::function<void(Expr&)> renumber = [&](Expr& e) {
    if (e.kind == Expr::Kind::kNodeRef) e.node = new_index[e.node];
    for (auto& c : e.children) renumber(c);
  };
  for (int v : order) {
    h.nodes_.push_back(std::move(file_nodes[v]));
    renumber(h.nodes_.back().expr);
  }
  // Levels, in evaluation order.
  for (auto& node : h.nodes_) {
    std::string err;
    std::function<Level(Expr&, bool)> level = [&](Expr& e, bool in_pair) -> Level {
      Level l = Level::kPrimitive;
      switch (e.kind) {
        case Expr::Kind::kLeaf: l = e.level; break;
        case Expr::Kind::kNodeRef: {
          const Node& ref = h.nodes_[e.node];
          if (e.pose_slot) {
            if (ref.level != Level::kPose && err.empty())
              err = "'" + ref.name + "(x" + std::to_string(e.pose_slot) + ")' needs a pose-level node, but '" +
                    ref.name + "' is " + std::string(ToString(ref.level)) + "-level";
            l = Level::kPair;
          } else {
            l = ref.level;
          }
          break;
        }
        default:
          for (auto& c : e.children) l = std::max(l, level(c, in_pair));
      }
      e.level = l;
      return l;
    };
    node.level = level(node.expr, false);
    if (!err.empty()) return Fail(src, ": node '", node.name, "': ", err);
    // Pose-level references inside pair rules must say which pose.
    std::function<void(const Expr&)> check = [&](const Expr& e) {
      if (e.kind == Expr::Kind::kNodeRef && !e.pose_slot && h.nodes_[e.node].level == Level::kPose &&
          node.level == Level::kPair && err.empty())
        err = "pose-level node '" + h.nodes_[e.node].name + "' in a pair rule: write '" +
              h.nodes_[e.node].name + "(x1)' or '" + h.nodes_[e.node].name + "(x2)'";
      for (const auto& c : e.children) check(c);
    };
    check(node.expr);
    if (!err.empty()) return Fail(src, ": node '", node.name, "': ", err);
    bool ok;
    const Level want = ExpectedLevel(node.layer, &ok);
    if (node.level != want)
      return Fail(src, ": node '", node.name, "': layer ", node.layer, " holds ",
                  std::string(ToString(want)), "-level nodes, but the rule is ",
                  std::string(ToString(node.level)), "-level");
  }
  // Pair anchor.
  const std::string anchor = j.value("pair_anchor", std::string("Grasp"));
  h.pair_anchor_ = h.Find(anchor);
  if (h.pair_anchor_ >= 0 && h.nodes_[h.pair_anchor_].level != Level::kPose)
    return Fail(src, ": pair_anchor '", anchor, "' must be a pose-level node");
  if (h.pair_anchor_ < 0 && j.contains("pair_anchor"))
    return Fail(src, ": pair_anchor '", anchor, "' is not a node of this hierarchy");
  return h;
}

int Hierarchy::Find(std::string_view name) const {
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (nodes_[i].name == name) return int(i);
  return -1;
}

double Hierarchy::parameter(std::string_view name, double fallback) const {
  auto it = parameters_.find(name);
  return it == parameters_.end() ? fallback : it->second;
}

std::vector<int> Hierarchy::Affordances(Level level) const {
  // File order is not kept separately; evaluation order is stable in file order
  // for independent nodes, which is what tables should show.
  std::vector<int> out;
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (nodes_[i].affordance && nodes_[i].level == level) out.push_back(int(i));
  return out;
}

double Hierarchy::Resolve(const Value& v, const Embodiment& r) const {
  switch (v.kind) {
    case Value::kNumber: return v.number;
    case Value::kParam:
      if (v.param == "beta_L") return r.beta_L;
      if (v.param == "beta_B") return r.beta_B;
      if (v.param == "beta_A") return r.beta_A;
      if (v.param == "beta_F") return r.beta_F;
      if (v.param == "beta_sh") return r.beta_sh;
      return parameter(v.param, std::nan(""));
    case Value::kBinary: {
      const double a = Resolve(*v.a, r), b = Resolve(*v.b, r);
      switch (v.op) {
        case '+': return a + b;
        case '-': return a - b;
        case '*': return a * b;
        case '/': return a / b;
      }
    }
  }
  return std::nan("");
}

std::string_view ToString(Property p) {
  for (const auto& q : kProps)
    if (q.p == p) return q.name;
  return "?";
}
Level LevelOf(Property p) {
  for (const auto& q : kProps)
    if (q.p == p) return q.level;
  return Level::kPrimitive;
}
Unit UnitOf(Property p) {
  for (const auto& q : kProps)
    if (q.p == p) return q.unit;
  return Unit::kScalar;
}

}  // namespace afford::hierarchy
