// OAC proposals from the fused belief (proposals.h).
#include "afford/oac/proposals.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "afford/geometry/polygon.h"
#include "afford/sim/actions.h"
#include "afford/sim/validate.h"

namespace afford::oac {
namespace {

using sim::RigidPose;

float E(float b, float d) { return belief::Expected(belief::Mass{b, d}); }

// One candidate: pose indices and the OAC affordance's b, d there.
struct Candidate {
  std::uint32_t i = 0, j = 0;
  bool pair = false;
  float b = 0, d = 0;
};

std::vector<Candidate> Candidates(const fusion::FusedScene& f, std::size_t pi, int node, bool pair) {
  std::vector<Candidate> c;
  const auto& ev = f.evaluation(pi);
  if (pair) {
    for (const auto& bp : ev.best_pairs[static_cast<std::size_t>(node)]) c.push_back({bp.i, bp.j, true, bp.b, bp.d});
  } else if (const belief::Field* fld = f.Field(node, pi)) {
    c.resize(fld->size());
    for (std::uint32_t k = 0; k < c.size(); ++k) c[k] = {k, 0, false, fld->b[k], fld->d[k]};
  }
  std::stable_sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) { return E(a.b, a.d) > E(b.b, b.d); });
  return c;
}

// Belief of node k at the candidate's pose(s): for a pose-level node at a
// pair, the weaker of the two poses (by the value tested).
struct Resolved {
  const Condition* k;
  int node;
  hierarchy::Level level;
};

std::vector<Resolved> Resolve(const fusion::FusedScene& f, const Oac& o) {
  std::vector<Resolved> r;
  for (const Condition& k : o.preconditions) {
    const int node = f.hierarchy().Find(k.affordance);
    r.push_back({&k, node, f.hierarchy().nodes()[static_cast<std::size_t>(node)].level});
  }
  return r;
}

bool ConditionHolds(const fusion::FusedScene& f, std::size_t pi, const Resolved& rc, const Candidate& c,
                    int oac_node, std::string* why) {
  const Condition& k = *rc.k;
  const int node = rc.node;
  const auto level = rc.level;
  auto value = [&](float b, float d) { return k.on == Condition::On::kE ? E(b, d) : b; };
  float b = 0, d = 0;
  if (level == hierarchy::Level::kPrimitive) {
    const auto& m = f.evaluation(pi).primitive_values[static_cast<std::size_t>(node)];
    b = m.b;
    d = m.d;
  } else if (level == hierarchy::Level::kPair) {
    if (node != oac_node) {
      if (why) *why = k.ToString() + ": a pair condition on another node than the OAC's is not evaluated at pairs";
      return false;
    }
    b = c.b;
    d = c.d;
  } else {
    const belief::Field* fld = f.Field(node, pi);
    if (!fld) {
      if (why) *why = k.ToString() + ": node not evaluated";
      return false;
    }
    b = fld->b[c.i];
    d = fld->d[c.i];
    if (c.pair && value(fld->b[c.j], fld->d[c.j]) < value(b, d)) {
      b = fld->b[c.j];
      d = fld->d[c.j];
    }
  }
  if (value(b, d) >= k.min) return true;
  if (!why) return false;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s fails: %s = %.2f (b %.2f, d %.2f)", k.ToString().c_str(),
                k.on == Condition::On::kE ? "E" : "b", value(b, d), b, d);
  *why = buf;
  return false;
}

// Free-space refutations of primitive id in the log: pose → blocked.
std::vector<char> FreeSpaceBlocked(std::span<const fusion::Observation> log, int id, std::size_t n) {
  std::vector<char> blocked(n, 0);
  for (const auto& o : log) {
    if (o.source != fusion::Source::kFreeSpace || o.primitive_id != id || o.field_d.size() != n) continue;
    for (std::size_t k = 0; k < n; ++k) blocked[k] = blocked[k] || o.field_d[k] > 0;
  }
  return blocked;
}

struct Filters {
  std::vector<FilterCount> counts{
      {"type", 0, ""}, {"precondition", 0, ""}, {"free-space", 0, ""}, {"reach", 0, ""}, {"approach", 0, ""}};
  void Remove(std::size_t k, const std::string& why) {
    if (counts[k].removed++ == 0) counts[k].example = why;
  }
};

// The surfaces a bar may be mounted on: the plane primitives of the scene
// parallel to cylinder c (within 10°) whose visible side faces the bar's
// axis from at most `standoff` away and whose outline's convex hull holds
// the axis' foot (the bar occludes the surface behind it, so the outline
// may pass in front of the foot; none: a free bar, or not a cylinder).
std::vector<const geometry::Plane*> MountsOf(const fusion::FusedScene& f, const geometry::Cylinder& c,
                                             double standoff) {
  std::vector<const geometry::Plane*> mounts;
  for (std::size_t k = 0; k < f.primitive_count(); ++k) {
    const geometry::Primitive& q = f.primitive(k);
    const geometry::Plane* pl = q.plane();
    if (!pl || std::fabs(pl->normal.dot(c.axis)) > std::sin(10 * M_PI / 180)) continue;
    const double d = pl->normal.dot(c.point) - pl->offset;  // > 0: in front of the visible side
    const Eigen::Vector3d foot = c.point - d * pl->normal - q.frame.origin;
    if (d > 0 && d <= standoff &&
        geometry::polygon::Contains(geometry::polygon::ConvexHull(q.frame.polygon),
                                    {foot.dot(q.frame.e1), foot.dot(q.frame.e2)}))
      mounts.push_back(pl);
  }
  return mounts;
}

// A grasp of a mounted bar comes square to its mount: pose X turned about
// the bar's axis until its grasp direction z points into the mount (its
// roll about z kept), so that the open fingers reach past the bar towards
// the surface, not into it. Of several mounts, the one needing the least
// turn, at most half the 90° between a 1–3 cm bar's 4 sampled approach
// directions (a side panel beside the bar is no mount for a pose that faces
// the front); X unchanged without one.
RigidPose SquareToMount(const RigidPose& X, const geometry::Cylinder& c,
                        const std::vector<const geometry::Plane*>& mounts) {
  const Eigen::Vector3d a = c.axis.normalized();
  const Eigen::Vector3d z = (X.R.col(2) - X.R.col(2).dot(a) * a).normalized();
  double best = M_PI / 4 + 1e-6, turn = 0;
  for (const geometry::Plane* m : mounts) {
    const Eigen::Vector3d want = (-m->normal + m->normal.dot(a) * a).normalized();
    const double angle = std::atan2(a.dot(z.cross(want)), z.dot(want));
    if (std::fabs(angle) < best) best = std::fabs(angle), turn = angle;
  }
  if (turn == 0) return X;
  const Eigen::Matrix3d Ra = Eigen::AngleAxisd(turn, a).toRotationMatrix();
  RigidPose Y;
  Y.R = Ra * X.R;
  Y.t = c.point + Ra * (X.t - c.point);
  return Y;
}

// Observed points in the palm's approach path to pose X (0 without points).
int ApproachObstacles(const fusion::FusedScene& f, std::size_t pi, const Eigen::Isometry3d& X,
                      const ProposalOptions& po) {
  if (!po.points) return 0;
  const hierarchy::Embodiment& robot = f.evaluator().robot();
  const geometry::Primitive& p = f.primitive(pi);
  const float margin = std::max(po.margin, 3.0f * static_cast<float>(p.fit.residual_rms));
  const float back = static_cast<float>(robot.actions.approach_distance) + po.palm_depth;
  return po.points->CountInBox(X, float(robot.beta_B / 2), float(robot.beta_L / 2), -back, -0.01f, p, margin,
                               po.min_points);
}

ProposalGroup ProposeOne(const fusion::FusedScene& f, std::span<const fusion::Observation> log, const Oac& o,
                         std::size_t pi, const sim::Reach* reach, const ProposalOptions& po) {
  const int top_k = po.top_k;
  const geometry::Primitive& p = f.primitive(pi);
  const int node = f.hierarchy().Find(o.affordance);
  ProposalGroup g;
  g.oac = o.name;
  g.primitive_id = p.id;
  g.affordance = o.affordance;
  const std::vector<Candidate> cands = Candidates(f, pi, node, o.bimanual);
  g.candidates = cands.size();
  Filters fl;
  if (auto t = CheckPrimitive(o, p); !t) {
    fl.counts[0].removed = cands.size();
    fl.counts[0].example = t.message();
  } else {
    const auto& s = f.sampling(pi);
    const bool fingers = o.Has(sim::PhaseType::kClose);
    const std::vector<Resolved> conds = Resolve(f, o);
    const std::vector<char> blocked = fingers ? FreeSpaceBlocked(log, p.id, s.size()) : std::vector<char>();
    // A one-hand grasp of a bar on a surface within the forehand's length
    // (β_F) behind it: poses squared to that surface.
    const std::vector<const geometry::Plane*> mounts =
        fingers && !o.bimanual && p.cylinder() ? MountsOf(f, *p.cylinder(), f.evaluator().robot().beta_F)
                                               : std::vector<const geometry::Plane*>();
    for (const Candidate& c : cands) {
      std::string why;
      bool ok = true;
      for (const Resolved& k : conds)
        if (!(ok = ConditionHolds(f, pi, k, c, node, fl.counts[1].removed ? nullptr : &why))) break;
      if (!ok) {
        fl.Remove(1, why);
        continue;
      }
      if (fingers && (blocked[c.i] || (c.pair && blocked[c.j]))) {
        fl.Remove(2, "the hand has no free space there (free-space observation)");
        continue;
      }
      Proposal pr;
      pr.poses.push_back(c.i);
      if (c.pair) pr.poses.push_back(c.j);
      for (auto k : pr.poses)
        pr.X.push_back(mounts.empty() ? RigidPose::FromIsometry(s.Pose(k))
                                      : SquareToMount(RigidPose::FromIsometry(s.Pose(k)), *p.cylinder(), mounts));
      if (reach) {
        pr.reach = c.pair ? reach->Check(pr.X[0], pr.X[1]) : reach->Check(pr.X[0]);
        if (!pr.reach.reachable) {
          fl.Remove(3, pr.reach.reason);
          continue;
        }
      }
      if (static_cast<int>(g.proposals.size()) >= top_k) continue;  // counted, not kept
      // Last and only until top_k are found: a point query per candidate.
      if (ApproachObstacles(f, pi, pr.X[0].ToIsometry(), po) >= po.min_points ||
          (c.pair && ApproachObstacles(f, pi, pr.X[1].ToIsometry(), po) >= po.min_points)) {
        fl.Remove(4, "observed points in the hand's approach path (it would collide on the way in)");
        continue;
      }
      pr.rank = g.proposals.size();
      pr.b = c.b;
      pr.d = c.d;
      pr.u = std::max(0.0f, 1.0f - c.b - c.d);
      pr.e = E(c.b, c.d);
      g.proposals.push_back(std::move(pr));
    }
  }
  for (auto& c : fl.counts)
    if (c.removed) g.filtered.push_back(c);
  return g;
}


}  // namespace

bool ApproachBlocked(const fusion::FusedScene& f, std::size_t pi, const Proposal& p, const ProposalOptions& o) {
  for (const RigidPose& X : p.X)
    if (ApproachObstacles(f, pi, X.ToIsometry(), o) >= o.min_points) return true;
  return false;
}

Status ProposalOptions::Validate() const {
  if (top_k < 1) return Fail("top_k: expected a count >= 1, got ", top_k);
  if (primitive_id < 0) return Fail("primitive: expected an id >= 0, got ", primitive_id);
  if (min_points < 1) return Fail("min_points: expected >= 1, got ", min_points);
  if (!(margin > 0) || !(palm_depth >= 0)) return Fail("margin, palm_depth: expected > 0 and >= 0");
  return {};
}

Result<std::vector<ProposalGroup>> Propose(const fusion::FusedScene& f, std::span<const fusion::Observation> log,
                                           const Library& library, const sim::Reach* reach,
                                           const ProposalOptions& options) {
  if (auto s = options.Validate(); !s) return s.error();
  std::vector<const Oac*> oacs;
  if (options.oacs.empty()) {
    for (const auto& o : library.oacs()) oacs.push_back(&o);
  } else {
    for (const auto& n : options.oacs) {
      auto o = library.Get(n);
      if (!o) return o.error();
      oacs.push_back(*o);
    }
  }
  for (const Oac* o : oacs) {
    if (f.hierarchy().Find(o->affordance) < 0)
      return Fail(o->source, ": affordance '", o->affordance, "' is not a node of the scene's hierarchy");
    for (const Condition& k : o->preconditions)
      if (f.hierarchy().Find(k.affordance) < 0)
        return Fail(o->source, ": affordance '", k.affordance, "' is not a node of the scene's hierarchy");
  }
  std::vector<std::size_t> prims;
  if (options.primitive_id > 0) {
    const int i = f.PrimitiveIndex(options.primitive_id);
    if (i < 0) return Fail("primitive ", options.primitive_id, " is not in the scene");
    prims.push_back(static_cast<std::size_t>(i));
  } else {
    prims.resize(f.primitive_count());
    std::iota(prims.begin(), prims.end(), std::size_t{0});
  }
  std::vector<ProposalGroup> out;
  for (const Oac* o : oacs)
    for (std::size_t pi : prims) out.push_back(ProposeOne(f, log, *o, pi, reach, options));
  return out;
}

std::string ProposalsJson(std::int64_t scene_id, const std::vector<ProposalGroup>& groups) {
  nlohmann::json j;
  j["schema"] = "afford.proposals/1";
  j["scene"] = scene_id;
  j["groups"] = nlohmann::json::array();
  for (const auto& g : groups) {
    nlohmann::json gj = {{"oac", g.oac}, {"primitive", g.primitive_id}, {"affordance", g.affordance},
                         {"candidates", g.candidates}};
    gj["proposals"] = nlohmann::json::array();
    for (const auto& p : g.proposals) {
      nlohmann::json pj = {{"rank", p.rank}, {"poses", p.poses}, {"b", p.b}, {"d", p.d}, {"u", p.u}, {"E", p.e}};
      pj["hands"] = nlohmann::json::array();
      for (const auto& X : p.X) pj["hands"].push_back(sim::PoseToJson(X));
      if (p.reach.shoulder >= 0) pj["shoulders"] = {p.reach.shoulder, p.reach.shoulder2};
      gj["proposals"].push_back(pj);
    }
    gj["filtered"] = nlohmann::json::array();
    for (const auto& fc : g.filtered)
      gj["filtered"].push_back({{"filter", fc.filter}, {"removed", fc.removed}, {"example", fc.example}});
    j["groups"].push_back(gj);
  }
  return j.dump(2) + "\n";
}

std::string ProposalsTable(const std::vector<ProposalGroup>& groups) {
  std::ostringstream s;
  char buf[256];
  for (const auto& g : groups) {
    if (g.proposals.empty() && g.filtered.size() == 1 && g.filtered[0].filter == "type") continue;
    std::snprintf(buf, sizeof buf, "%-16s primitive %-3d %-12s %zu candidates, %zu proposed\n", g.oac.c_str(),
                  g.primitive_id, g.affordance.c_str(), g.candidates, g.proposals.size());
    s << buf;
    for (const auto& p : g.proposals) {
      std::string poses;
      for (auto k : p.poses) {
        if (!poses.empty()) poses += '/';
        poses += std::to_string(k);
      }
      std::snprintf(buf, sizeof buf, "  #%zu pose %-11s E %.3f  b %.3f  d %.3f  u %.3f  at (%.2f, %.2f, %.2f)\n",
                    p.rank, poses.c_str(), p.e, p.b, p.d, p.u, p.X[0].t.x(), p.X[0].t.y(), p.X[0].t.z());
      s << buf;
    }
    for (const auto& fc : g.filtered) {
      std::snprintf(buf, sizeof buf, "  filtered by %-12s %zu (e.g. %s)\n", fc.filter.c_str(), fc.removed,
                    fc.example.c_str());
      s << buf;
    }
  }
  return s.str();
}

}  // namespace afford::oac
