// Tests of evidence fusion: hierarchy semantics (validation propagates
// upward), incremental updates, and the fusion properties (order, η = 0,
// vacuous evidence, total conflict).
#include "afford/fusion/fusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace afford::fusion {
namespace {

using geometry::Vec3;

#define EXPECT_BELIEF_VALID(b, d)                                  \
  do {                                                             \
    EXPECT_TRUE(std::isfinite(b) && std::isfinite(d)) << b << d;   \
    EXPECT_GE(b, -1e-6f);                                          \
    EXPECT_GE(d, -1e-6f);                                          \
    EXPECT_LE((b) + (d), 1.0f + 1e-5f);                            \
  } while (0)

const hierarchy::Hierarchy& DefaultHierarchy() {
  static const hierarchy::Hierarchy h = [] {
    auto r = hierarchy::Hierarchy::LoadDefault();
    EXPECT_TRUE(r.ok()) << r.message();
    return std::move(*r);
  }();
  return h;
}

hierarchy::Embodiment Robot() {
  auto r = hierarchy::LoadEmbodiment("armar3");
  EXPECT_TRUE(r.ok()) << r.message();
  return *r;
}

// A horizontal handrail: cylinder r = 2 cm, 2 m long (Fixed), 1 m high.
geometry::Primitive Handrail(int id = 1) {
  geometry::Cylinder c;
  c.point = Vec3(0, 0, 1.0);
  c.axis = Vec3::UnitX();
  c.radius = 0.02;
  c.length = 2.0;
  auto p = geometry::MakePrimitive(id, c);
  EXPECT_TRUE(p.ok()) << p.message();
  return *p;
}

// The front face of a 0.5 m box (all extents < 1 m: Movable), vertical,
// facing +x.
geometry::Primitive BoxFace(int id = 2) {
  geometry::Plane pl;
  pl.normal = Vec3::UnitX();
  pl.offset = 1.0;
  pl.polygon = {Vec3(1.0, -0.25, 0.3), Vec3(1.0, 0.25, 0.3), Vec3(1.0, 0.25, 0.8), Vec3(1.0, -0.25, 0.8)};
  pl.thickness = 0.01;
  auto p = geometry::MakePrimitive(id, pl);
  EXPECT_TRUE(p.ok()) << p.message();
  return *p;
}

// A small table top (0.6 × 0.4 m).
geometry::Primitive TableTop(int id = 3) {
  geometry::Plane pl;
  pl.normal = Vec3::UnitZ();
  pl.offset = 0.7;
  pl.polygon = {Vec3(-0.3, 1.0, 0.7), Vec3(0.3, 1.0, 0.7), Vec3(0.3, 1.4, 0.7), Vec3(-0.3, 1.4, 0.7)};
  pl.thickness = 0.03;
  auto p = geometry::MakePrimitive(id, pl);
  EXPECT_TRUE(p.ok()) << p.message();
  return *p;
}

FusedScene::Options Opts(bool bimanual) {
  FusedScene::Options o;
  o.evaluation.bimanual = bimanual;
  o.evaluation.threads = 1;
  return o;
}

FusedScene MakeScene(std::vector<geometry::Primitive> prims, bool bimanual = false) {
  auto f = FusedScene::Create(DefaultHierarchy(), Robot(), std::move(prims), Opts(bimanual));
  EXPECT_TRUE(f.ok()) << f.message();
  return std::move(*f);
}

Pose PoseOf(const sampling::Sampling& s, std::size_t i) {
  Pose p;
  const std::size_t c = s.contact_of(i);
  p.t = {s.cx[c], s.cy[c], s.cz[c]};
  p.q = s.Quaternion(i);
  return p;
}

float E(const belief::Field& f, std::size_t i) { return belief::Expected(f.at(i)); }

// Index of the pose with the largest E for a node.
std::size_t ArgMaxE(const belief::Field& f) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < f.size(); ++i)
    if (E(f, i) > E(f, best)) best = i;
  return best;
}

void ExpectFieldsNear(const FusedScene& a, const FusedScene& b, float tol) {
  ASSERT_EQ(a.primitive_count(), b.primitive_count());
  const auto& nodes = a.hierarchy().nodes();
  for (std::size_t i = 0; i < a.primitive_count(); ++i) {
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const belief::Field* fa = a.Field(static_cast<int>(k), i);
      const belief::Field* fb = b.Field(static_cast<int>(k), i);
      ASSERT_EQ(fa == nullptr, fb == nullptr);
      if (!fa) continue;
      float worst = 0;
      for (std::size_t j = 0; j < fa->size(); ++j)
        worst = std::max({worst, std::fabs(fa->b[j] - fb->b[j]), std::fabs(fa->d[j] - fb->d[j])});
      EXPECT_LE(worst, tol) << nodes[k].name << " on primitive " << i;
    }
    for (std::size_t k = 0; k < a.evaluation(i).primitive_values.size(); ++k) {
      EXPECT_NEAR(a.evaluation(i).primitive_values[k].b, b.evaluation(i).primitive_values[k].b, tol);
      EXPECT_NEAR(a.evaluation(i).primitive_values[k].d, b.evaluation(i).primitive_values[k].d, tol);
    }
  }
}

bool FieldsIdentical(const FusedScene& a, const FusedScene& b) {
  for (std::size_t i = 0; i < a.primitive_count(); ++i)
    for (std::size_t k = 0; k < a.hierarchy().nodes().size(); ++k) {
      const belief::Field* fa = a.Field(static_cast<int>(k), i);
      const belief::Field* fb = b.Field(static_cast<int>(k), i);
      if ((fa == nullptr) != (fb == nullptr)) return false;
      if (fa && (fa->b != fb->b || fa->d != fb->d)) return false;
    }
  return true;
}

TEST(Observation, ValidationNamesTheField) {
  Observation o = Selective("G-Prismatic", 1, Pose{}, true);
  EXPECT_TRUE(ValidateObservation(o).ok());
  o.eta = 1.2f;
  EXPECT_EQ(ValidateObservation(o).message(), "observation: eta: expected a number in [0, 1], got 1.2");
  o.eta = 0.7f;
  o.pose.q = {1.002f, 0, 0, 0};
  EXPECT_NE(ValidateObservation(o).message().find("pose.rotation: expected a unit quaternion"), std::string::npos);
  o.pose.q = {1.0009f, 0, 0, 0};  // within 1e-3
  EXPECT_TRUE(ValidateObservation(o).ok());
  o.kernel.sigma_pos = 0;
  EXPECT_NE(ValidateObservation(o).message().find("sigma_pos"), std::string::npos);
}

TEST(Spread, KernelReachMatchesLinearScanAndCutoff) {
  const auto prim = TableTop();
  auto s = sampling::Sample(prim);
  ASSERT_TRUE(s.ok());
  ContactIndex index(*s, 0.1f);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const std::size_t i = rng() % s->size();
    Observation o = Selective("G-Platform", 3, PoseOf(*s, i), trial % 2 == 0, 0.8f);
    std::vector<std::uint32_t> p1, p2;
    std::vector<belief::Mass> m1, m2;
    Spread(o, *s, &index, kKernelCutoff, &p1, &m1);
    Spread(o, *s, nullptr, kKernelCutoff, &p2, &m2);
    ASSERT_EQ(p1, p2);
    ASSERT_FALSE(p1.empty());
    EXPECT_TRUE(std::binary_search(p1.begin(), p1.end(), static_cast<std::uint32_t>(i)));
    // Every pose outside the reached set has δ ≤ cutoff.
    for (std::size_t j = 0; j < s->size(); ++j) {
      if (std::binary_search(p1.begin(), p1.end(), static_cast<std::uint32_t>(j))) continue;
      const Pose x = PoseOf(*s, j);
      const float delta = belief::Kernel(o.kernel, x.t.data(), x.q.data(), o.pose.t.data(), o.pose.q.data());
      ASSERT_LE(delta, 1e-4f * (1.0f + 1e-5f)) << j;  // FastExp vs std::exp at the cut
    }
  }
}

// SPEC §7: a confirmed prismatic grasp (evidence on G-Prismatic) raises Hold
// on a handrail through the hierarchy; the evidence is on G-Prismatic only.
TEST(FusedScene, ConfirmedPrismaticGraspRaisesHoldOnHandrail) {
  FusedScene f = MakeScene({Handrail()});
  const auto& h = f.hierarchy();
  const int gp = h.Find("G-Prismatic"), hold = h.Find("Hold"), lift = h.Find("Lift");
  ASSERT_GE(gp, 0);
  const belief::Field before_hold = *f.Field(hold, 0);
  const belief::Field before_gp = *f.Field(gp, 0);
  const belief::Field before_lift = *f.Field(lift, 0);
  const double mean_before = f.evaluation(0).stats[hold].mean_e();
  const std::size_t i = ArgMaxE(before_hold);
  const auto& s = f.sampling(0);

  auto rep = f.Add(Selective("G-Prismatic", 1, PoseOf(s, i), /*success=*/true, kEtaValidation));
  ASSERT_TRUE(rep.ok()) << rep.message();
  EXPECT_GT(rep->reached, 0u);
  EXPECT_LT(rep->reached, s.size());
  EXPECT_FALSE(rep->full_reevaluation);
  f.Refresh();
  const belief::Field& hold_f = *f.Field(hold, 0);
  EXPECT_GT(E(*f.Field(gp, 0), i), E(before_gp, i) + 0.05f);
  EXPECT_GT(E(hold_f, i), E(before_hold, i) + 0.05f);
  EXPECT_GT(f.evaluation(0).stats[hold].mean_e(), mean_before);
  // Lift = G-Prismatic ∧ Movable also rises in b, but the handrail is Fixed.
  EXPECT_GE(f.Field(lift, 0)->b[i], before_lift.b[i]);
  // Poses out of reach are untouched, bit for bit.
  const float r = ReachRadius(belief::KernelOptions{}, kKernelCutoff);
  std::size_t far = 0;
  for (std::size_t j = 0; j < s.size(); ++j) {
    const Pose x = PoseOf(s, j);
    const Pose c = PoseOf(s, i);
    const float dx = x.t[0] - c.t[0], dy = x.t[1] - c.t[1], dz = x.t[2] - c.t[2];
    if (std::sqrt(dx * dx + dy * dy + dz * dz) > r + 1e-3f) {
      ++far;
      ASSERT_EQ(hold_f.b[j], before_hold.b[j]);
      ASSERT_EQ(hold_f.d[j], before_hold.d[j]);
    }
  }
  EXPECT_GT(far, s.size() / 2);
  // The evidence lives on G-Prismatic only (never counted twice).
  const auto& ev = f.evidence(0);
  for (std::size_t k = 0; k < ev.pose.size(); ++k)
    EXPECT_EQ(ev.pose[k].size() > 0, static_cast<int>(k) == gp) << h.nodes()[k].name;
}

// A refuted push on a box that turns out to be immovable lowers Push and,
// through Push(x1) ∧ Push(x2), Bi-Push.
TEST(FusedScene, RefutedPushLowersPushAndBiPush) {
  FusedScene f = MakeScene({BoxFace()}, /*bimanual=*/true);
  const auto& h = f.hierarchy();
  const int push = h.Find("Push"), bipush = h.Find("Bi-Push");
  const belief::Field before = *f.Field(push, 0);
  const auto stats_before = f.evaluation(0).stats[bipush];
  ASSERT_GT(stats_before.count, 0u) << "no Bi-Push candidate pairs on the box face";
  const std::size_t i = ArgMaxE(before);
  ASSERT_GT(E(before, i), 0.6f) << "a 0.5 m box face should be pushable before the test";
  const auto& s = f.sampling(0);
  Observation o = Selective("Push", 2, PoseOf(s, i), /*success=*/false, kEtaValidation);
  o.action = "push";
  ASSERT_TRUE(f.Add(o).ok());
  f.Refresh();
  EXPECT_LT(E(*f.Field(push, 0), i), E(before, i) - 0.1f);
  const auto stats_after = f.evaluation(0).stats[bipush];
  EXPECT_EQ(stats_after.count, stats_before.count);  // same candidate pairs (Grasp unchanged)
  EXPECT_LT(stats_after.mean_e(), stats_before.mean_e());
  EXPECT_LE(stats_after.max_e, stats_before.max_e);

  // The expert then says the box is immovable: Movable false on the primitive
  // lowers Push everywhere, and Lift.
  const belief::Field push_mid = *f.Field(push, 0);
  const double bi_mid = stats_after.mean_e();
  auto rep = f.Add(ExpertOnPrimitive("Movable", 2, /*present=*/false, 0.9f));
  ASSERT_TRUE(rep.ok());
  EXPECT_TRUE(rep->full_reevaluation);
  f.Refresh();
  std::size_t lower = 0;
  for (std::size_t j = 0; j < s.size(); ++j) lower += E(*f.Field(push, 0), j) < E(push_mid, j) ? 1 : 0;
  EXPECT_EQ(lower, s.size());
  EXPECT_LT(f.evaluation(0).stats[bipush].mean_e(), bi_mid);
}

TEST(FusedScene, RegionAndExtensiveObservations) {
  FusedScene f = MakeScene({TableTop()});
  const int sup = f.hierarchy().Find("Support"), gpl = f.hierarchy().Find("G-Platform");
  const belief::Field before = *f.Field(sup, 0);
  Observation o = ExpertOnPrimitive("Support", 3, false, 0.9f);
  o.region.shape = RegionShape::kSphere;
  o.region.center = {0.0f, 1.2f, 0.7f};
  o.region.radius = 0.1f;
  auto rep = f.Add(o);
  ASSERT_TRUE(rep.ok()) << rep.message();
  EXPECT_GT(rep->reached, 0u);
  const auto& s = f.sampling(0);
  for (std::size_t j = 0; j < s.size(); ++j) {
    const Pose x = PoseOf(s, j);
    const float dx = x.t[0], dy = x.t[1] - 1.2f, dz = x.t[2] - 0.7f;
    const bool inside = dx * dx + dy * dy + dz * dz <= 0.01f;
    if (inside) ASSERT_LT(E(*f.Field(sup, 0), j), E(before, j));
    else ASSERT_EQ(f.Field(sup, 0)->b[j], before.b[j]);
  }
  Observation ext;
  ext.affordance = "G-Platform";
  ext.primitive_id = 3;
  ext.kind = ObservationKind::kExtensive;
  ext.source = Source::kVisual;
  ext.eta = 0.5f;
  ext.field_b.assign(s.size(), 0.0f);
  ext.field_d.assign(s.size(), 1.0f);
  const float g0 = E(*f.Field(gpl, 0), 0);
  rep = f.Add(ext);
  ASSERT_TRUE(rep.ok()) << rep.message();
  EXPECT_TRUE(rep->full_reevaluation);
  EXPECT_LT(E(*f.Field(gpl, 0), 0), g0);
  ext.field_b.pop_back();
  ext.field_d.pop_back();
  rep = f.Add(ext);
  ASSERT_FALSE(rep.ok());
  EXPECT_NE(rep.message().find("samples, the field has"), std::string::npos);
}

TEST(FusedScene, BadObservationsChangeNothing) {
  FusedScene f = MakeScene({Handrail(), TableTop()});
  FusedScene ref = MakeScene({Handrail(), TableTop()});
  const Pose x = PoseOf(f.sampling(0), 100);
  std::vector<std::pair<Observation, std::string>> bad;
  bad.push_back({Selective("Hodl", 1, x, true), "affordance 'Hodl' is not a node"});
  bad.push_back({Selective("Hold", 7, x, true), "primitive 7 is not in the scene (ids: 1, 3)"});
  bad.push_back({Selective("Hold", 1, x, true, 1.5f), "eta: expected a number in [0, 1]"});
  bad.push_back({Selective("Hold", 1, x, true, -0.5f), "eta: expected a number in [0, 1]"});
  Pose q = x;
  q.q = {0.9f, 0.1f, 0.0f, 0.0f};
  bad.push_back({Selective("Hold", 1, q, true), "expected a unit quaternion"});
  bad.push_back({Selective("Bi-Hold", 1, x, true), "pair-level"});
  for (const auto& [o, msg] : bad) {
    auto r = f.Add(o);
    ASSERT_FALSE(r.ok()) << msg;
    EXPECT_NE(r.message().find(msg), std::string::npos) << r.message();
    EXPECT_EQ(r.message().find('\n'), std::string::npos);
  }
  EXPECT_TRUE(FieldsIdentical(f, ref));
  EXPECT_EQ(f.observations(), 0u);
  // Rebuild validates the whole log first.
  std::vector<Observation> log = {Selective("Hold", 1, x, true), bad[0].first};
  Status s = f.Rebuild(log);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().rfind("log[1]", 0), 0u) << s.message();
  EXPECT_TRUE(FieldsIdentical(f, ref));
}

// Random selective observations near each other on one primitive.
std::vector<Observation> RandomObservations(const FusedScene& f, std::size_t prim, int count,
                                            std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0.f, 1.f);
  const auto& s = f.sampling(prim);
  const int id = f.primitive(prim).id;
  const char* nodes[] = {"G-Platform", "G-Prismatic", "Grasp", "Support", "Push"};
  std::vector<Observation> out;
  const std::size_t centre = rng() % s.size();
  for (int k = 0; k < count; ++k) {
    // Near the centre so that the kernels overlap.
    const std::size_t c = std::min(s.size() - 1, centre + (rng() % 64) * static_cast<std::size_t>(s.rotations) + rng() % 3);
    Observation o = Selective(nodes[rng() % 5], id, PoseOf(s, c), u01(rng) < 0.5f, 0.2f + 0.6f * u01(rng));
    if (k % 4 == 3) o.outcome = {0.3f * u01(rng), 0.5f * u01(rng)};
    o.kernel.sigma_pos = 0.03 + 0.05 * u01(rng);
    out.push_back(o);
  }
  return out;
}

TEST(FusionProperties, AnyOrderGivesTheSameField) {
  for (std::uint32_t seed : {11u, 12u, 13u}) {
    FusedScene a = MakeScene({TableTop()});
    FusedScene b = MakeScene({TableTop()});
    auto obs = RandomObservations(a, 0, 12, seed);
    auto shuffled = obs;
    std::mt19937 rng(seed + 100);
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    for (const auto& o : obs) ASSERT_TRUE(a.Add(o).ok());
    for (const auto& o : shuffled) ASSERT_TRUE(b.Add(o).ok());
    ExpectFieldsNear(a, b, 1e-5f);
    // Reverse order through Rebuild.
    std::reverse(shuffled.begin(), shuffled.end());
    ASSERT_TRUE(b.Rebuild(shuffled).ok());
    ExpectFieldsNear(a, b, 1e-5f);
  }
}

TEST(FusionProperties, ZeroCertaintyAndVacuousObservationsChangeNothing) {
  FusedScene f = MakeScene({TableTop(), Handrail()}, /*bimanual=*/true);
  FusedScene ref = MakeScene({TableTop(), Handrail()}, /*bimanual=*/true);
  // Some real evidence first, in both.
  for (const auto& o : RandomObservations(f, 0, 5, 21)) {
    ASSERT_TRUE(f.Add(o).ok());
    ASSERT_TRUE(ref.Add(o).ok());
  }
  const auto& s = f.sampling(0);
  for (int k = 0; k < 10; ++k) {
    Observation zero = Selective("G-Platform", 3, PoseOf(s, static_cast<std::size_t>(k) * 37 % s.size()), true, 0.0f);
    auto r = f.Add(zero);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->reached, 0u);
    Observation vac = Selective("Support", 3, PoseOf(s, static_cast<std::size_t>(k) * 53 % s.size()), true, 0.9f);
    vac.outcome = {0, 0};
    ASSERT_TRUE(f.Add(vac).ok());
    ASSERT_TRUE(f.Add(ExpertOnPrimitive("Movable", 1, true, 0.0f)).ok());
    Observation pair;
    pair.affordance = "Bi-Hold";
    pair.primitive_id = 1;
    pair.kind = ObservationKind::kSelectivePair;
    pair.eta = 0.0f;
    ASSERT_TRUE(f.Add(pair).ok());
  }
  EXPECT_TRUE(FieldsIdentical(f, ref));
  f.Refresh();
  ref.Refresh();
  for (std::size_t i = 0; i < f.primitive_count(); ++i)
    for (std::size_t k = 0; k < f.hierarchy().nodes().size(); ++k) {
      EXPECT_EQ(f.evaluation(i).stats[k].sum_e, ref.evaluation(i).stats[k].sum_e);
      EXPECT_EQ(f.evaluation(i).primitive_values[k].b, ref.evaluation(i).primitive_values[k].b);
    }
}

TEST(FusionProperties, TotalConflictNeverYieldsNaN) {
  FusedScene f = MakeScene({TableTop()}, /*bimanual=*/true);
  const auto& s = f.sampling(0);
  const Pose x = PoseOf(s, s.size() / 2);
  ASSERT_TRUE(f.Add(Selective("G-Platform", 3, x, true, 1.0f)).ok());
  auto r = f.Add(Selective("G-Platform", 3, x, false, 1.0f));
  ASSERT_TRUE(r.ok());
  EXPECT_GE(r->total_conflicts, 1u);  // at x itself: b = 1 meets d = 1
  ASSERT_TRUE(f.Add(ExpertOnPrimitive("Horizontal", 3, true, 1.0f)).ok());
  r = f.Add(ExpertOnPrimitive("Horizontal", 3, false, 1.0f));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->total_conflicts, 1u);
  EXPECT_GE(f.total_conflicts(), 2u);
  f.Refresh();
  for (std::size_t k = 0; k < f.hierarchy().nodes().size(); ++k) {
    const belief::Field* fk = f.Field(static_cast<int>(k), 0);
    if (fk)
      for (std::size_t j = 0; j < fk->size(); ++j) EXPECT_BELIEF_VALID(fk->b[j], fk->d[j]);
    EXPECT_BELIEF_VALID(f.evaluation(0).primitive_values[k].b, f.evaluation(0).primitive_values[k].d);
    EXPECT_FALSE(std::isnan(f.evaluation(0).stats[k].sum_e));
  }
  // The evidence at x kept the first (prior) value: b = 1.
  const int gpl = f.hierarchy().Find("G-Platform");
  EXPECT_EQ(f.evidence(0).pose[gpl].b[s.size() / 2], 1.0f);
}

TEST(FusionProperties, IncrementalEqualsRebuild) {
  FusedScene live = MakeScene({TableTop(), Handrail(), BoxFace()}, /*bimanual=*/true);
  std::vector<Observation> log;
  for (std::size_t p = 0; p < 3; ++p)
    for (const auto& o : RandomObservations(live, p, 15, 40 + static_cast<std::uint32_t>(p))) log.push_back(o);
  log.push_back(ExpertOnPrimitive("Movable", 2, false, 0.6f));
  Observation pair;
  pair.affordance = "Bi-Push";
  pair.primitive_id = 2;
  pair.kind = ObservationKind::kSelectivePair;
  pair.pose = PoseOf(live.sampling(2), 10);
  pair.pose2 = PoseOf(live.sampling(2), 400);
  pair.outcome = kFailure;
  log.push_back(pair);
  for (const auto& o : log) ASSERT_TRUE(live.Add(o).ok());
  live.Refresh();
  FusedScene rebuilt = MakeScene({TableTop(), Handrail(), BoxFace()}, /*bimanual=*/true);
  ASSERT_TRUE(rebuilt.Rebuild(log).ok());
  ExpectFieldsNear(live, rebuilt, 1e-6f);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t k = 0; k < live.hierarchy().nodes().size(); ++k) {
      EXPECT_EQ(live.evaluation(i).stats[k].count, rebuilt.evaluation(i).stats[k].count);
      EXPECT_NEAR(live.evaluation(i).stats[k].mean_e(), rebuilt.evaluation(i).stats[k].mean_e(), 1e-6);
    }
}

}  // namespace
}  // namespace afford::fusion
