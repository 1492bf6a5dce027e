// Observations: names, validation, spreading over a sampling (no hierarchy
// evaluation here; see fused_scene.cc).
#include <algorithm>
#include <cmath>
#include <string>

#include "afford/fusion/fusion.h"

namespace afford::fusion {

namespace {

bool Finite3(const std::array<float, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

Status CheckPose(const Pose& p, const char* field) {
  if (!Finite3(p.t)) return Fail("observation: ", field, ".position: expected finite numbers");
  for (float c : p.q)
    if (!std::isfinite(c)) return Fail("observation: ", field, ".rotation: expected finite numbers");
  const double n = std::sqrt(double(p.q[0]) * p.q[0] + double(p.q[1]) * p.q[1] +
                             double(p.q[2]) * p.q[2] + double(p.q[3]) * p.q[3]);
  if (std::fabs(n - 1.0) > kQuaternionTolerance)
    return Fail("observation: ", field, ".rotation: expected a unit quaternion (w,x,y,z) with |q| = 1 +- 1e-3, got |q| = ", n);
  return {};
}

Status CheckMass(belief::Mass m, const std::string& field) {
  if (!std::isfinite(m.b) || !std::isfinite(m.d) || m.b < 0 || m.d < 0 || m.b + m.d > 1.0f + 1e-6f)
    return Fail("observation: ", field, ": expected b0, d0 >= 0 with b0 + d0 <= 1, got (", m.b, ", ",
                m.d, ")");
  return {};
}

std::uint64_t CellKey(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  // 21 bits per axis, offset so that negative cells map into range.
  const std::uint64_t off = 1u << 20, mask = (1u << 21) - 1;
  return ((std::uint64_t(ix + off) & mask) << 42) | ((std::uint64_t(iy + off) & mask) << 21) |
         (std::uint64_t(iz + off) & mask);
}

inline std::int64_t CellOf(float v, float cell) {
  return static_cast<std::int64_t>(std::floor(v / cell));
}

}  // namespace

std::string_view ToString(ObservationKind k) {
  switch (k) {
    case ObservationKind::kSelective: return "selective";
    case ObservationKind::kSelectivePair: return "pair";
    case ObservationKind::kRegion: return "region";
    case ObservationKind::kExtensive: return "extensive";
  }
  return "selective";
}

Result<ObservationKind> ObservationKindFromString(std::string_view s) {
  if (s == "selective") return ObservationKind::kSelective;
  if (s == "pair") return ObservationKind::kSelectivePair;
  if (s == "region") return ObservationKind::kRegion;
  if (s == "extensive") return ObservationKind::kExtensive;
  return Fail("unknown observation kind '", s, "' (expected selective, pair, region or extensive)");
}

std::string_view ToString(Source s) {
  switch (s) {
    case Source::kVisual: return "visual";
    case Source::kValidation: return "validation";
    case Source::kExpert: return "expert";
    case Source::kSimulation: return "simulation";
    case Source::kFreeSpace: return "free-space";
  }
  return "validation";
}

Result<Source> SourceFromString(std::string_view s) {
  if (s == "visual") return Source::kVisual;
  if (s == "validation") return Source::kValidation;
  if (s == "expert") return Source::kExpert;
  if (s == "simulation") return Source::kSimulation;
  if (s == "free-space") return Source::kFreeSpace;
  return Fail("unknown observation source '", s,
              "' (expected visual, validation, expert, simulation or free-space)");
}

std::string_view ToString(RegionShape s) {
  switch (s) {
    case RegionShape::kPrimitive: return "primitive";
    case RegionShape::kSphere: return "sphere";
    case RegionShape::kBox: return "box";
  }
  return "primitive";
}

Result<RegionShape> RegionShapeFromString(std::string_view s) {
  if (s == "primitive") return RegionShape::kPrimitive;
  if (s == "sphere") return RegionShape::kSphere;
  if (s == "box") return RegionShape::kBox;
  return Fail("unknown region shape '", s, "' (expected primitive, sphere or box)");
}

Observation Selective(std::string affordance, int primitive_id, const Pose& x_ref, bool success,
                      float eta) {
  Observation o;
  o.affordance = std::move(affordance);
  o.primitive_id = primitive_id;
  o.kind = ObservationKind::kSelective;
  o.pose = x_ref;
  o.outcome = success ? kSuccess : kFailure;
  o.eta = eta;
  o.source = Source::kValidation;
  return o;
}

Observation ExpertOnPrimitive(std::string affordance, int primitive_id, bool present, float eta) {
  Observation o;
  o.affordance = std::move(affordance);
  o.primitive_id = primitive_id;
  o.kind = ObservationKind::kRegion;
  o.region.shape = RegionShape::kPrimitive;
  o.outcome = present ? kSuccess : kFailure;
  o.eta = eta;
  o.source = Source::kExpert;
  return o;
}

Status ValidateObservation(const Observation& o) {
  if (o.affordance.empty()) return Fail("observation: affordance: expected a node name, got none");
  if (!std::isfinite(o.eta) || o.eta < 0.0f || o.eta > 1.0f)
    return Fail("observation: eta: expected a number in [0, 1], got ", o.eta);
  if (Status s = CheckMass(o.outcome, "outcome"); !s) return s;
  if (!std::isfinite(o.time)) return Fail("observation: time: expected a finite number");
  if (o.action_id < 0) return Fail("observation: action_id: expected >= 0, got ", o.action_id);
  switch (o.kind) {
    case ObservationKind::kSelectivePair:
      if (Status s = CheckPose(o.pose2, "pose2"); !s) return s;
      [[fallthrough]];
    case ObservationKind::kSelective:
      if (Status s = CheckPose(o.pose, "pose"); !s) return s;
      if (!(o.kernel.sigma_pos > 0) || !std::isfinite(o.kernel.sigma_pos))
        return Fail("observation: sigma_pos: expected a positive number, got ", o.kernel.sigma_pos);
      if (!(o.kernel.sigma_rot > 0) || !std::isfinite(o.kernel.sigma_rot))
        return Fail("observation: sigma_rot: expected a positive number, got ", o.kernel.sigma_rot);
      break;
    case ObservationKind::kRegion:
      if (o.region.shape != RegionShape::kPrimitive && !Finite3(o.region.center))
        return Fail("observation: region.center: expected finite numbers");
      if (o.region.shape == RegionShape::kSphere &&
          (!(o.region.radius > 0) || !std::isfinite(o.region.radius)))
        return Fail("observation: region.radius: expected a positive number, got ", o.region.radius);
      if (o.region.shape == RegionShape::kBox)
        for (float h : o.region.half_extents)
          if (!(h > 0) || !std::isfinite(h))
            return Fail("observation: region.half_extents: expected positive numbers, got ", h);
      break;
    case ObservationKind::kExtensive:
      if (o.field_b.size() != o.field_d.size())
        return Fail("observation: field: b has ", o.field_b.size(), " values but d has ",
                    o.field_d.size());
      for (std::size_t i = 0; i < o.field_b.size(); ++i)
        if (Status s = CheckMass({o.field_b[i], o.field_d[i]}, "field[" + std::to_string(i) + "]"); !s)
          return s;
      break;
  }
  return {};
}

const SceneCatalog::NodeInfo* SceneCatalog::FindNode(std::string_view name) const {
  for (const auto& n : nodes)
    if (n.name == name) return &n;
  return nullptr;
}

const SceneCatalog::PrimitiveInfo* SceneCatalog::FindPrimitive(int id) const {
  for (const auto& p : primitives)
    if (p.id == id) return &p;
  return nullptr;
}

Status CheckObservation(const SceneCatalog& catalog, const Observation& o) {
  if (Status s = ValidateObservation(o); !s) return s;
  const auto* node = catalog.FindNode(o.affordance);
  if (!node) return Fail("observation: affordance '", o.affordance, "' is not a node of the hierarchy");
  const auto* prim = catalog.FindPrimitive(o.primitive_id);
  if (!prim) {
    std::string ids;
    for (std::size_t i = 0; i < catalog.primitives.size() && i < 20; ++i)
      ids += (i ? ", " : "") + std::to_string(catalog.primitives[i].id);
    if (catalog.primitives.size() > 20) ids += ", ...";
    return Fail("observation: primitive ", o.primitive_id, " is not in the scene (ids: ", ids, ")");
  }
  const bool pair_node = node->level == hierarchy::Level::kPair;
  const bool pair_obs = o.kind == ObservationKind::kSelectivePair;
  if (pair_node && !pair_obs)
    return Fail("observation: affordance '", o.affordance,
                "' is pair-level: only pair observations (two poses) apply, got ", ToString(o.kind));
  if (!pair_node && pair_obs)
    return Fail("observation: affordance '", o.affordance,
                "' is not pair-level: a pair observation does not apply");
  if (o.kind == ObservationKind::kExtensive && !o.field_b.empty() && node->level == hierarchy::Level::kPose &&
      o.field_b.size() != prim->samples)
    return Fail("observation: field: primitive ", o.primitive_id, " has ", prim->samples,
                " samples, the field has ", o.field_b.size());
  if (o.kind == ObservationKind::kExtensive && !o.field_b.empty() &&
      node->level == hierarchy::Level::kPrimitive)
    return Fail("observation: field: affordance '", o.affordance,
                "' is primitive-level: an extensive field does not apply (give a constant outcome)");
  return {};
}

// ---------------------------------------------------------------------------

ContactIndex::ContactIndex(const sampling::Sampling& s, float cell)
    : ContactIndex(s.cx, s.cy, s.cz, cell) {}

ContactIndex::ContactIndex(std::span<const float> x, std::span<const float> y,
                           std::span<const float> z, float cell)
    : cell_(cell), built_(true) {
  const std::size_t c = x.size();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> kc(c);
  for (std::size_t i = 0; i < c; ++i)
    kc[i] = {CellKey(CellOf(x[i], cell), CellOf(y[i], cell), CellOf(z[i], cell)),
             static_cast<std::uint32_t>(i)};
  std::sort(kc.begin(), kc.end());
  order_.resize(c);
  for (std::size_t i = 0; i < c; ++i) {
    order_[i] = kc[i].second;
    if (i == 0 || kc[i].first != kc[i - 1].first) {
      keys_.push_back(kc[i].first);
      begin_.push_back(static_cast<std::uint32_t>(i));
    }
  }
  begin_.push_back(static_cast<std::uint32_t>(c));
}

void ContactIndex::Query(const sampling::Sampling& s, const std::array<float, 3>& p, float radius,
                         std::vector<std::uint32_t>* out) const {
  Query(s.cx, s.cy, s.cz, p, radius, out);
}

void ContactIndex::Query(std::span<const float> x, std::span<const float> y,
                         std::span<const float> z, const std::array<float, 3>& p, float radius,
                         std::vector<std::uint32_t>* out) const {
  const std::size_t first = out->size();
  const float r2 = radius * radius;
  auto near = [&](std::uint32_t c) {
    const float dx = x[c] - p[0], dy = y[c] - p[1], dz = z[c] - p[2];
    return dx * dx + dy * dy + dz * dz <= r2;
  };
  const std::int64_t x0 = CellOf(p[0] - radius, cell_), x1 = CellOf(p[0] + radius, cell_);
  const std::int64_t y0 = CellOf(p[1] - radius, cell_), y1 = CellOf(p[1] + radius, cell_);
  const std::int64_t z0 = CellOf(p[2] - radius, cell_), z1 = CellOf(p[2] + radius, cell_);
  // A huge radius relative to the cell: scan linearly instead.
  if ((x1 - x0 + 1) * (y1 - y0 + 1) * (z1 - z0 + 1) > static_cast<std::int64_t>(keys_.size())) {
    for (std::uint32_t c = 0; c < x.size(); ++c)
      if (near(c)) out->push_back(c);
    return;
  }
  for (std::int64_t ix = x0; ix <= x1; ++ix)
    for (std::int64_t iy = y0; iy <= y1; ++iy)
      for (std::int64_t iz = z0; iz <= z1; ++iz) {
        const std::uint64_t key = CellKey(ix, iy, iz);
        auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
        if (it == keys_.end() || *it != key) continue;
        const std::size_t k = static_cast<std::size_t>(it - keys_.begin());
        for (std::uint32_t j = begin_[k]; j < begin_[k + 1]; ++j)
          if (near(order_[j])) out->push_back(order_[j]);
      }
  std::sort(out->begin() + static_cast<std::ptrdiff_t>(first), out->end());
}

float ReachRadius(const belief::KernelOptions& k, double cutoff) {
  return static_cast<float>(k.sigma_pos * std::sqrt(2.0 * std::log(1.0 / cutoff)));
}

void Spread(const Observation& o, const sampling::Sampling& s, const ContactIndex* index,
            double cutoff, std::vector<std::uint32_t>* poses, std::vector<belief::Mass>* masses) {
  poses->clear();
  masses->clear();
  const std::size_t R = static_cast<std::size_t>(s.rotations);
  const std::size_t n = s.size();
  const float eta = o.eta;
  auto push = [&](std::size_t i, belief::Mass m) {
    if (m.b == 0.0f && m.d == 0.0f) return;  // vacuous: changes nothing, not reached
    poses->push_back(static_cast<std::uint32_t>(i));
    masses->push_back(m);
  };
  switch (o.kind) {
    case ObservationKind::kSelective: {
      // Contacts within the reach radius (+ a little for float rounding), then δ per pose.
      const float radius = ReachRadius(o.kernel, cutoff) * 1.001f + 1e-6f;
      std::vector<std::uint32_t> contacts;
      if (index && index->built()) {
        index->Query(s, o.pose.t, radius, &contacts);
      } else {
        const float r2 = radius * radius;
        for (std::uint32_t c = 0; c < s.contacts(); ++c) {
          const float dx = s.cx[c] - o.pose.t[0], dy = s.cy[c] - o.pose.t[1], dz = s.cz[c] - o.pose.t[2];
          if (dx * dx + dy * dy + dz * dz <= r2) contacts.push_back(c);
        }
      }
      // δ = exp(P_c + κ(|⟨q, q_ref⟩| − 1)) with the position term P_c once per
      // contact (contacts whose P_c is already below log(cutoff) are skipped);
      // log δ is compared with log(cutoff) first so exp runs only where it can pass.
      const float cut = static_cast<float>(cutoff);
      const float log_cut = std::log(cut) - 1e-3f;  // margin: the exact test is δ > cut below
      const float inv2s2 = static_cast<float>(0.5 / (o.kernel.sigma_pos * o.kernel.sigma_pos));
      const float kappa = belief::KernelKappa(o.kernel);
      const float* qr = o.pose.q.data();
      for (std::uint32_t c : contacts) {
        const float dx = s.cx[c] - o.pose.t[0], dy = s.cy[c] - o.pose.t[1], dz = s.cz[c] - o.pose.t[2];
        const float pos = -(dx * dx + dy * dy + dz * dz) * inv2s2;
        if (pos <= log_cut) continue;  // no rotation can bring δ above the cutoff
        for (std::size_t r = 0; r < R; ++r) {
          const std::size_t i = c * R + r;
          const auto q = s.Quaternion(i);
          const float dot = std::fabs(q[0] * qr[0] + q[1] * qr[1] + q[2] * qr[2] + q[3] * qr[3]);
          const float ex = pos + kappa * (std::fmin(dot, 1.0f) - 1.0f);
          if (ex <= log_cut) continue;  // exp only where δ can pass
          const float delta = std::exp(ex);
          if (delta > cut) push(i, belief::SpreadObservation(delta, o.outcome, eta));
        }
      }
      break;
    }
    case ObservationKind::kRegion: {
      const belief::Mass m = belief::SpreadObservation(1.0f, o.outcome, eta);
      const auto& g = o.region;
      for (std::size_t c = 0; c < s.contacts(); ++c) {
        bool inside = true;
        const float dx = s.cx[c] - g.center[0], dy = s.cy[c] - g.center[1], dz = s.cz[c] - g.center[2];
        if (g.shape == RegionShape::kSphere)
          inside = dx * dx + dy * dy + dz * dz <= g.radius * g.radius;
        else if (g.shape == RegionShape::kBox)
          inside = std::fabs(dx) <= g.half_extents[0] && std::fabs(dy) <= g.half_extents[1] &&
                   std::fabs(dz) <= g.half_extents[2];
        if (!inside) continue;
        for (std::size_t r = 0; r < R; ++r) push(c * R + r, m);
      }
      break;
    }
    case ObservationKind::kExtensive: {
      if (o.field_b.empty()) {
        const belief::Mass m = belief::SpreadObservation(1.0f, o.outcome, eta);
        for (std::size_t i = 0; i < n; ++i) push(i, m);
      } else {
        for (std::size_t i = 0; i < n && i < o.field_b.size(); ++i)
          push(i, {eta * o.field_b[i], eta * o.field_d[i]});
      }
      break;
    }
    case ObservationKind::kSelectivePair:
      break;  // pair observations are spread by the engine's pair stage
  }
}

std::size_t CombineAt(belief::Field* acc, std::span<const std::uint32_t> poses,
                      std::span<const belief::Mass> masses, double* conflict_sum) {
  std::size_t events = 0;
  double ksum = 0;
  float* b = acc->b.data();
  float* d = acc->d.data();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const std::uint32_t i = poses[k];
    const auto c = belief::Dempster(belief::Mass{b[i], d[i]}, masses[k]);
    b[i] = c.m.b;
    d[i] = c.m.d;
    ksum += c.conflict;
    events += c.total_conflict ? 1 : 0;
  }
  if (conflict_sum) *conflict_sum += ksum;
  return events;
}

}  // namespace afford::fusion
