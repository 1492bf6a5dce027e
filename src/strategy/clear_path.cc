// clear-path (thesis §7.3.2): "iteratively move to a given initial position
// in front of the obstacles, capture multiple snapshots of the scene with
// different head orientations and detect affordances in the registered point
// clouds. Subsequently, pick the closest movable primitive, i.e. a primitive
// that is pushable or liftable, validate the attributed affordance [...]
// and, in the case of a successful validation, execute a corresponding OAC
// for removing the obstacle. This process is repeated until no further
// obstacles are found." (docs/STRATEGIES.md)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "context.h"

namespace afford::strategy::internal {
namespace {

// What validating and removing an affordance means. Pushing clears the path
// only along the floor: Push poses whose grasp direction (the push) is within
// 30° of horizontal (pressing down into a seat or up under a top moves
// nothing out of the way).
struct Removal {
  const char* affordance;
  const char* validate;
  const char* remove;
  bool horizontal;
};
bool Horizontal(const oac::Proposal& p) {
  for (const auto& X : p.X)
    if (std::fabs(X.R.col(2).z()) > 0.5) return false;
  return true;
}
constexpr Removal kLift{"Lift", "validate-lift", "remove", false};
constexpr Removal kPush{"Push", "validate-push", "push-away", true};

// A primitive given up on (refuted or unreachable), remembered across
// perceptions by its place.
struct Settled {
  geometry::PrimitiveType type;
  Eigen::Vector3d centre;
  std::string affordance;
};

struct Target {
  int primitive = 0;
  const Removal* how = nullptr;
  double e = 0, distance = 0, key = 0;
};
constexpr double kLiftFirst = 0.05;  // m

// Best E per primitive of an OAC's proposals (those `how` accepts), as the
// belief has it.
Result<std::map<int, double>> BestByPrimitive(Context& c, const Removal& how, const char* oac) {
  auto groups = c.Propose({oac}, 0, /*reach=*/false, how.horizontal ? 1 << 20 : 1);
  if (!groups) return groups.error();
  std::map<int, double> e;
  for (const auto& g : *groups)
    for (const auto& p : g.proposals)
      if (!how.horizontal || Horizontal(p)) {
        e[g.primitive_id] = p.e;
        break;
      }
  return e;
}

// The closest movable primitive in the corridor not yet given up on.
Result<std::optional<Target>> Closest(Context& c, const Corridor& corridor, const std::vector<Settled>& settled) {
  auto lift = BestByPrimitive(c, kLift, kLift.validate);
  if (!lift) return lift.error();
  auto push = BestByPrimitive(c, kPush, kPush.validate);
  if (!push) return push.error();
  std::optional<Target> best;
  for (const auto& p : c.scene().primitives) {
    if (!corridor.Contains(c.start(), p.box.center)) continue;
    for (const Removal* how : {&kLift, &kPush}) {
      const auto& m = how == &kLift ? *lift : *push;
      const auto it = m.find(p.id);
      if (it == m.end() || it->second <= 0.5) continue;
      const bool given_up = std::any_of(settled.begin(), settled.end(), [&](const Settled& s) {
        return s.type == p.type() && s.affordance == how->affordance && (s.centre - p.box.center).norm() <= kMatch;
      });
      if (given_up) continue;
      const Eigen::Vector3d d = p.box.center - c.start().t;
      const double dist = Eigen::Vector2d(d.x(), d.y()).norm();
      // Closest first, a Lift up to kLiftFirst farther before a Push (a
      // lifted obstacle leaves the corridor; a pushed one may only slide
      // along it); on one primitive, the affordance with the higher E.
      const double key = dist - (how == &kLift ? kLiftFirst : 0);
      if (!best || key < best->key - 1e-9 || (best->primitive == p.id && it->second > best->e))
        best = Target{p.id, how, it->second, dist, key};
    }
  }
  return best;
}

}  // namespace

Status ClearPath(Context& c) {
  const Corridor corridor{2.0, 0.35};  // the width of ARMAR-III's platform (about 0.7 m)
  std::vector<Settled> settled;
  std::vector<Carried> carry;  // refutations seen again after each perception
  int removed = 0, refuted = 0;
  bool perceive = true;
  while (true) {
    if (perceive) {
      c.SetBase(c.start());  // "move to the given initial position in front of the obstacles"
      if (auto s = c.Perceive(carry); !s) return s;
      perceive = false;
    }
    auto t = Closest(c, corridor, settled);
    if (!t) return t.error();
    if (!*t) break;
    if (c.attempts() >= c.options().max_attempts)
      return c.Finish(false, "attempt limit reached with movable primitives left in the corridor");
    const Target& k = **t;
    const geometry::Primitive& p = *c.Primitive(k.primitive);
    char buf[200];
    std::snprintf(buf, sizeof buf, "closest movable in the corridor: %s at %.2f m, E(%s) %.2f", Describe(p).c_str(),
                  k.distance, k.how->affordance, k.e);
    c.Say(buf);
    auto give_up = [&]() { settled.push_back({p.type(), p.box.center, k.how->affordance}); };
    const Context::Keep keep = k.how->horizontal ? Context::Keep(Horizontal) : nullptr;
    std::string why;
    auto ch = c.Choose(k.how->validate, k.primitive, &why, keep);
    if (!ch) return ch.error();
    if (!*ch) {
      c.Say("  no reachable " + std::string(k.how->validate) + " pose: " + why);
      give_up();
      continue;
    }
    (*ch)->why = "closest movable primitive in the corridor; " + (*ch)->why;
    auto v = c.Execute(**ch);
    if (!v) return v.error();
    if (v->outcome != "confirmed") {
      if (v->outcome == "refuted") {
        ++refuted;
        if (v->observation) carry.push_back({v->observation, p.box.center, p.type()});
      }
      give_up();
      continue;
    }
    auto rm = c.Choose(k.how->remove, k.primitive, &why, keep);
    if (!rm) return rm.error();
    if (!*rm) {
      c.Say("  validated, but no reachable " + std::string(k.how->remove) + " pose: " + why);
      give_up();
      continue;
    }
    (*rm)->why = std::string(k.how->affordance) + " confirmed; " + (*rm)->why;
    auto e = c.Execute(**rm);
    if (!e) return e.error();
    removed += e->outcome == "success";
    if (e->outcome != "success") give_up();
    perceive = true;  // the world changed (or may have): look again
  }
  return c.Finish(removed > 0, std::to_string(removed) + " obstacle(s) removed, " + std::to_string(refuted) +
                                   " affordance(s) refuted and left in place; no movable primitive left in the "
                                   "corridor that was not tried");
}

}  // namespace afford::strategy::internal
