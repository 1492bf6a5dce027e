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

// Horizontal distance from the base's origin.
double Distance(const sim::RigidPose& base, const Eigen::Vector3d& p) {
  return Eigen::Vector2d(p.x() - base.t.x(), p.y() - base.t.y()).norm();
}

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

// WALK-MAN (thesis §7.3.3): remove what blocks the valve — the closest
// primitive with a reachable remove proposal (one that fails is not tried
// again), perceiving again after each removal — until Bi-Turn has a
// reachable pose pair; then bi-turn to 90° (BiTurn). Perception is the front
// head view as one organized frame: on the registered 2 cm grid the wall
// breaks into small patches behind the obstacles' shadows, each under
// movable_max_extent, so each would be a removal candidate.
Status Walkman(Context& c) {
  std::vector<Eigen::Vector3d> given_up;
  std::string notes;
  bool perceive = true;
  while (c.attempts() < c.options().max_attempts) {
    if (perceive) {  // again only after a removal changed the world
      c.SetBase(c.start());
      if (auto s = c.Perceive({}, "head_front"); !s) return s;
      perceive = false;
    }
    auto valve = Candidates(c, "bi-turn");
    if (!valve) return valve.error();
    // A reachable pair on any candidate: turn (BiTurn acts only then).
    std::string last;
    const int before = c.attempts();
    auto turned = BiTurn(c, *valve, M_PI / 2, &last);
    if (!turned) return turned.error();
    if (c.attempts() > before) {
      const bool ok = *turned >= M_PI / 2;
      return c.Finish(ok, Fmt("valve turned %.0f°", *turned * 180 / M_PI) + notes + (ok ? "" : "; last: " + last));
    }
    auto rm = Candidates(c, "remove");
    if (!rm) return rm.error();
    std::stable_sort(rm->begin(), rm->end(), [&](const Candidate& a, const Candidate& b) {
      return Distance(c.start(), a.centre) < Distance(c.start(), b.centre);
    });
    bool acted = false;
    for (const auto& k : *rm) {
      if (std::any_of(given_up.begin(), given_up.end(), [&](const Eigen::Vector3d& g) { return (g - k.centre).norm() < kMatch; }))
        continue;
      // A load hangs below the hand: of the tied grasps, the one nearest a point
      // above the centre (a board by its top edge, not by a side where it tilts out).
      std::string why;
      auto ch = c.Choose("remove", k.primitive, &why, nullptr, Eigen::Vector3d(k.centre + Eigen::Vector3d::UnitZ()));
      if (!ch) return ch.error();
      if (!*ch) {
        given_up.push_back(k.centre);
        continue;
      }
      (*ch)->why = "closest removable primitive while the valve is out of reach; " + (*ch)->why;
      // The wrist's limit while carrying: the robot's payload (WALK-MAN: 10 kg),
      // not the OAC's default, which suits a smaller robot.
      const double carry_limit = c.robot().actions.payload * sim::kGravity;
      auto st = c.Execute(**ch, {{"payload_force", carry_limit}});
      if (!st) return st.error();
      if (st->outcome != "success") given_up.push_back(k.centre);
      perceive = st->outcome == "success";
      acted = true;
      break;
    }
    if (!acted) return c.Finish(false, "no reachable Bi-Turn pair and nothing left to remove" + notes);
  }
  return c.Finish(false, "attempt limit reached before the valve was turned" + notes);
}

}  // namespace afford::strategy::internal
