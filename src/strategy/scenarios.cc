// The autonomous scenarios of `afford run` (strategy.h; docs/STRATEGIES.md).
// Each decides from the fused belief only: proposals of the OAC session,
// primitives' centres as perceived. The world is what the robot acts in.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "context.h"

namespace afford::strategy::internal {
namespace {

constexpr double kHalf = 0.5;

// The best proposal of each primitive for one OAC, as the belief has it
// (no reach filter), best E first; only proposals with E above ½.
struct Candidate {
  int primitive = 0;
  double e = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
};

Result<std::vector<Candidate>> Candidates(Context& c, const std::string& oac) {
  auto groups = c.Propose({oac}, 0, /*reach=*/false, 1);
  if (!groups) return groups.error();
  std::vector<Candidate> out;
  for (const auto& g : *groups) {
    const geometry::Primitive* p = c.Primitive(g.primitive_id);
    if (!p || g.proposals.empty() || g.proposals.front().e <= kHalf) continue;
    out.push_back({g.primitive_id, g.proposals.front().e, p->box.center});
  }
  std::stable_sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.e > b.e; });
  return out;
}

// Horizontal distance between two points, and from the base's origin.
double Horizontal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Vector2d(a.x() - b.x(), a.y() - b.y()).norm();
}
double Distance(const sim::RigidPose& base, const Eigen::Vector3d& p) { return Horizontal(base.t, p); }

std::string Fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

// Turns by bi-turn on the best candidate with a reachable pose pair until
// the successful turns add up to `goal` (rad): a pair whose grasp failed is
// not tried again, nor one whose hands are both within kNear of it (the
// tied neighbours meet the same spoke); one that turned the valve is. Only a successful turn
// counts (M: the wheel followed the hands); a failed grasp may rock the wheel
// back and forth, which is no progress. Returns the angle turned; *last says
// how the last attempt ended.
Result<double> BiTurn(Context& c, const std::vector<Candidate>& cand, double goal, std::string* last) {
  double turned = 0;
  *last = "no reachable Bi-Turn pose pair";
  constexpr double kNear = 0.03;  // m
  std::vector<std::pair<int, std::vector<sim::RigidPose>>> failed;
  const auto near = [](const std::vector<sim::RigidPose>& a, const std::vector<sim::RigidPose>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t h = 0; h < a.size(); ++h)
      if ((a[h].t - b[h].t).norm() > kNear) return false;
    return true;
  };
  const auto untried = [&](int primitive) {
    return [&failed, &near, primitive](const oac::Proposal& p) {
      return std::none_of(failed.begin(), failed.end(),
                          [&](const auto& f) { return f.first == primitive && near(f.second, p.X); });
    };
  };
  while (turned < goal && c.attempts() < c.options().max_attempts) {
    std::optional<Choice> choice;
    for (const auto& k : cand) {  // the best primitive with a reachable pair
      std::string why;
      auto ch = c.Choose("bi-turn", k.primitive, &why, untried(k.primitive));
      if (!ch) return ch.error();
      if (*ch) {
        choice = *ch;
        break;
      }
      *last = "primitive " + std::to_string(k.primitive) + ": " + why;
    }
    if (!choice) break;
    auto st = c.Execute(*choice);
    if (!st) return st.error();
    if (st->outcome == "success") turned += std::fabs(st->measured);
    if (st->outcome != "success") failed.emplace_back(choice->primitive, choice->proposal.X);
    *last = st->outcome + " (" + Fmt("%.0f°", st->measured * 180 / M_PI) + ")";
  }
  return turned;
}

}  // namespace

// Valve (thesis §7.3.1): the best reachable Bi-Turn pose pair, turned until
// the measured turn adds up to 90°.
Status Valve(Context& c) {
  if (auto s = c.Perceive(); !s) return s;
  auto cand = Candidates(c, "bi-turn");
  if (!cand) return cand.error();
  if (cand->empty()) return c.Finish(false, "no primitive affords Bi-Turn (E > ½) in the belief");
  c.Say("Bi-Turn detected on " + std::to_string(cand->size()) + " primitive(s); best: primitive " +
        std::to_string(cand->front().primitive) + Fmt(" (E %.2f)", cand->front().e));
  const double goal = M_PI / 2;
  std::string last;
  auto turned = BiTurn(c, *cand, goal, &last);
  if (!turned) return turned.error();
  const bool ok = *turned >= goal;
  return c.Finish(ok, Fmt("valve turned %.0f° in total", *turned * 180 / M_PI) + " over " +
                          std::to_string(c.attempts()) + " bi-turn(s)" + (ok ? "" : "; last: " + last));
}

// Door (thesis Fig. 7.24): validate Lean on both leaves; a locked leaf
// holds, a free one gives way. The leaves are the two nearest surfaces that
// afford Lean; when perception found one (coplanar leaves meet with a gap
// far below the 2 cm voxel, so they merge into one plane), its two halves
// along the robot's y axis — a leaf each — are validated, each at its best
// proposal at least a quarter of the surface's width from the middle.
Status Door(Context& c) {
  if (auto s = c.Perceive(); !s) return s;
  auto cand = Candidates(c, "validate-lean");
  if (!cand) return cand.error();
  const sim::RigidPose start = c.start();
  std::stable_sort(cand->begin(), cand->end(), [&](const Candidate& a, const Candidate& b) {
    return Distance(start, a.centre) < Distance(start, b.centre);
  });
  if (cand->empty()) return c.Finish(false, "no surface affords Lean (E > ½) in the belief");
  struct Leaf {
    int primitive;
    Context::Keep keep;
    std::string what;
    std::optional<Eigen::Vector3d> towards;
  };
  std::vector<Leaf> leaves;
  if (cand->size() >= 2) {
    for (int k = 0; k < 2; ++k)
      leaves.push_back({(*cand)[k].primitive, nullptr, Describe(*c.Primitive((*cand)[k].primitive)), std::nullopt});
    c.Say("Lean detected on " + std::to_string(cand->size()) + " surfaces; validating the two nearest (the leaves)");
  } else {
    const geometry::Primitive& p = *c.Primitive(cand->front().primitive);
    double lo = 1e9, hi = -1e9;  // the surface's extent along the start base's y
    for (const auto& v : p.plane() ? p.plane()->polygon : std::vector<Eigen::Vector3d>{p.box.center}) {
      lo = std::min(lo, (start.inverse() * v).y()), hi = std::max(hi, (start.inverse() * v).y());
    }
    const double mid = 0.5 * (lo + hi), quarter = 0.25 * (hi - lo);
    auto side = [start, mid, quarter](double sign) {
      return [=](const oac::Proposal& q) { return sign * ((start.inverse() * q.X.front().t).y() - mid) >= quarter; };
    };
    auto middle = [&](double y) {  // the middle of a half, at the surface centre's height
      Eigen::Vector3d q = start.inverse() * p.box.center;
      q.y() = y;
      return std::optional<Eigen::Vector3d>(start * q);
    };
    leaves.push_back({p.id, side(+1), "left half of " + Describe(p), middle(mid + 0.5 * (hi - mid))});
    leaves.push_back({p.id, side(-1), "right half of " + Describe(p), middle(mid - 0.5 * (mid - lo))});
    c.Say("Lean detected on one surface, " + Describe(p) + Fmt(", %.2f m wide", hi - lo) +
          ": validating its left and right halves (the leaves)");
  }
  int conclusive = 0, confirmed = 0;
  std::string notes;
  for (const Leaf& l : leaves) {
    std::string why;
    auto ch = c.Choose("validate-lean", l.primitive, &why, l.keep, l.towards);
    if (!ch) return ch.error();
    if (!*ch) {
      notes += "; " + l.what + ": no reachable proposal (" + why + ")";
      continue;
    }
    (*ch)->why = l.what + "; " + (*ch)->why;
    auto st = c.Execute(**ch);
    if (!st) return st.error();
    conclusive += st->outcome != "inconclusive";
    confirmed += st->outcome == "confirmed";
  }
  const bool ok = conclusive == 2;
  return c.Finish(ok, std::to_string(conclusive) + " of 2 leaves validated: " + std::to_string(confirmed) +
                          " holds (Lean confirmed), " + std::to_string(conclusive - confirmed) +
                          " gives way (refuted)" + notes);
}

}  // namespace afford::strategy::internal

namespace afford::strategy::internal {
namespace {

// A handle as the belief sees it: a cylinder whose axis is horizontal
// (a drawer's bar) or vertical (a door's bar).
enum class Bar { kHorizontal, kVertical, kOther };
Bar BarOf(const geometry::Primitive& p) {
  const geometry::Cylinder* cy = p.cylinder();
  if (!cy) return Bar::kOther;
  const double z = std::fabs(cy->axis.z());
  return z < 0.34 ? Bar::kHorizontal : z > 0.94 ? Bar::kVertical : Bar::kOther;
}

}  // namespace

// Kitchen: pull-open one drawer (horizontal handle bar) and one cupboard
// door (vertical bar), each the best pull-open candidate of its kind.
Status Kitchen(Context& c) {
  struct Goal {
    Bar bar;
    const char* what;
    bool done = false;
    int tried = 0;
  };
  Goal goals[] = {{Bar::kHorizontal, "drawer (horizontal handle)"}, {Bar::kVertical, "door (vertical handle)"}};
  // Each head view as an organized frame (on the registered 2 cm grid the
  // 2.4 cm bar handles vanish): the centre view, then the upper cupboards.
  for (const char* view : {"head_center", "head_up"}) {
    if (goals[0].done && goals[1].done) break;
    c.SetBase(c.start());  // look from where the robot started
    if (auto s = c.Perceive({}, view); !s) return s;
    auto cand = Candidates(c, "pull-open");
    if (!cand) return cand.error();
    for (Goal& g : goals) {
      for (const auto& k : *cand) {
        const geometry::Primitive& p = *c.Primitive(k.primitive);
        if (BarOf(p) != g.bar || g.done || c.attempts() >= c.options().max_attempts) continue;
        std::string why;
        auto ch = c.Choose("pull-open", k.primitive, &why);
        if (!ch) return ch.error();
        if (!*ch) continue;
        (*ch)->why = std::string("best pull-open candidate for a ") + g.what + "; " + (*ch)->why;
        auto st = c.Execute(**ch);
        if (!st) return st.error();
        ++g.tried;
        g.done = st->outcome == "success";
      }
    }
  }
  std::string notes;
  for (const Goal& g : goals)
    if (!g.done) notes += std::string("; no ") + g.what + " opened (" + std::to_string(g.tried) + " tried)";
  const bool ok = goals[0].done && goals[1].done;
  return c.Finish(ok, std::string(ok ? "opened a drawer and a cupboard door" : "not both opened") + notes);
}

namespace {

constexpr int kLooks = 3;
constexpr double kCarry = 1.0;  // m: out of the work area

// A place, and how far (horizontally) from it a primitive is the same thing.
struct Place {
  Eigen::Vector3d at;
  double radius;
};
bool Near(const std::vector<Place>& places, const Eigen::Vector3d& p) {
  return std::any_of(places.begin(), places.end(), [&](const Place& q) { return Horizontal(q.at, p) < q.radius; });
}

// A surface given up on, remembered across perceptions: the same type, its
// centre within kMatch and its axis (a plane's normal, a cylinder's axis)
// within 30° — a block's top is not its side.
struct Surface {
  geometry::PrimitiveType type;
  Eigen::Vector3d centre, axis;
};
Eigen::Vector3d AxisOf(const geometry::Primitive& p) {
  if (const auto* pl = p.plane()) return pl->normal;
  if (const auto* cy = p.cylinder()) return cy->axis;
  return Eigen::Vector3d::Zero();
}
Surface SurfaceOf(const geometry::Primitive& p) { return {p.type(), p.box.center, AxisOf(p)}; }
bool Seen(const std::vector<Surface>& surfaces, const geometry::Primitive& p) {
  const Eigen::Vector3d a = AxisOf(p);
  return std::any_of(surfaces.begin(), surfaces.end(), [&](const Surface& s) {
    return s.type == p.type() && (s.centre - p.box.center).norm() < kMatch &&
           (a.isZero() || std::fabs(a.dot(s.axis)) > std::cos(M_PI / 6));
  });
}

// Where a successful remove of choice ch put its object down: the grasp
// point, carried aside (sim::AsideDirection, from the choice's path) by
// kCarry; what is seen within the carried primitive's half size (and 5 cm)
// of it is that object.
Place PutDown(const Choice& ch, const geometry::Primitive& p) {
  return {ch.proposal.X.front().t + kCarry * sim::AsideDirection(*ch.path, p.box.center),
          0.5 * p.box.extents.maxCoeff() + 0.05};
}

// What clearing the work area has done so far.
struct Clearing {
  std::vector<Surface> given_up, failed;  // failed: held, then let go (tried once more)
  std::vector<Place> placed;              // where removed objects were put down
  int removed = 0;
};

// The closest primitive of the work area with a remove proposal (E > ½),
// not given up on and not an object the robot put down; nullopt when none.
Result<std::optional<Candidate>> NextObstacle(Context& c, const Corridor& area, const Clearing& done) {
  auto rm = Candidates(c, "remove");
  if (!rm) return rm.error();
  std::optional<Candidate> best;
  for (const Candidate& k : *rm) {
    if (!area.Contains(c.start(), k.centre) || Seen(done.given_up, *c.Primitive(k.primitive)) ||
        Near(done.placed, k.centre))
      continue;
    if (!best || Distance(c.start(), k.centre) < Distance(c.start(), best->centre)) best = k;
  }
  return best;
}

// Removes k's primitive: the reachable remove proposal chosen as a load
// hangs below the hand (of the tied grasps, the one nearest a point above
// the centre: a block from above, a board by its top edge, not by a side
// where it tilts out), carried kCarry aside away from the start base's path
// with the wrist limit at the robot's payload (WALK-MAN: 10 kg, not the
// OAC's default, which suits a smaller robot). Returns whether the world may
// have changed (perceive again).
Result<bool> RemoveOne(Context& c, const Candidate& k, Clearing* done) {
  const geometry::Primitive& p = *c.Primitive(k.primitive);
  std::string why;
  auto ch = c.Choose("remove", k.primitive, &why, nullptr, Eigen::Vector3d(k.centre + Eigen::Vector3d::UnitZ()));
  if (!ch) return ch.error();
  if (!*ch) {
    done->given_up.push_back(SurfaceOf(p));
    return false;
  }
  (*ch)->why = "closest removable primitive in the work area; " + (*ch)->why;
  (*ch)->path = c.start();
  auto st = c.Execute(**ch, {{"payload_force", c.robot().actions.payload * sim::kGravity}, {"carry", kCarry}});
  if (!st) return st.error();
  if (st->outcome == "success") {
    ++done->removed;
    done->placed.push_back(PutDown(**ch, p));
    return true;
  }
  if (st->outcome == "failed" && !Seen(done->failed, p)) {
    done->failed.push_back(SurfaceOf(p));
    return true;
  }
  done->given_up.push_back(SurfaceOf(p));
  return false;
}

}  // namespace

// WALK-MAN (thesis §7.3.3): clear the work area in front of the valve, then
// turn it. While clearing, each perception is the front head view as one
// organized frame (on the registered 2 cm grid the wall breaks into small
// patches, each under movable_max_extent) and the closest obstacle is
// removed (RemoveOne), perceiving again after each change. Then the valve is
// looked for with every head view, registered (in one organized frame the
// spoked wheel is rarely one round plane), up to kLooks times, and turned
// to 90° by bi-turn (BiTurn).
Status Walkman(Context& c) {
  const Corridor area{2.0, 0.9};  // short of the wall, and WALK-MAN's reach to each side of its path
  const int max = c.options().max_attempts;
  Clearing done;
  bool perceive = true;
  while (c.attempts() < max) {
    if (perceive) {
      c.SetBase(c.start());
      if (auto s = c.Perceive({}, "head_front"); !s) return s;
    }
    auto next = NextObstacle(c, area, done);
    if (!next) return next.error();
    if (!*next) break;
    auto changed = RemoveOne(c, **next, &done);
    if (!changed) return changed.error();
    perceive = *changed;
  }
  if (c.attempts() >= max) return c.Finish(false, "attempt limit reached before the valve was turned");
  c.Say(Fmt("work area clear (%.0f object(s) removed): looking for the valve", done.removed));
  std::vector<Candidate> valve;
  for (int look = 0; look < kLooks && valve.empty(); ++look) {
    c.SetBase(c.start());
    if (auto s = c.Perceive(); !s) return s;
    auto v = Candidates(c, "bi-turn");
    if (!v) return v.error();
    valve = std::move(*v);
  }
  std::string last;
  auto turned = BiTurn(c, valve, M_PI / 2, &last);
  if (!turned) return turned.error();
  const bool ok = *turned >= M_PI / 2;
  return c.Finish(ok, Fmt("%.0f object(s) removed, ", done.removed) + Fmt("valve turned %.0f°", *turned * 180 / M_PI) +
                          (ok ? "" : "; last: " + last));
}

}  // namespace afford::strategy::internal
