// Candidates of next-observation selection over a fused scene.
#include "afford/selection/pose_candidates.h"

#include <string>
#include <tuple>

namespace afford::selection {

Candidates PoseCandidates::View() const {
  Candidates c;
  c.b = b;
  c.d = d;
  c.points = points;
  c.dim = 7;
  c.observed = observed;
  return c;
}

std::pair<std::size_t, std::size_t> PoseCandidates::Locate(std::size_t k) const {
  std::size_t i = 0;
  while (i + 1 < prims.size() && offset[i + 1] <= k) ++i;
  return {prims[i], k - offset[i]};
}

Result<PoseCandidates> BuildPoseCandidates(const fusion::FusedScene& f, std::span<const fusion::Observation> log,
                                           int node, int primitive_id,
                                           const std::function<bool(std::size_t, std::size_t)>& exclude) {
  PoseCandidates out;
  if (primitive_id != 0) {
    const int i = f.PrimitiveIndex(primitive_id);
    if (i < 0) return Fail("primitive ", primitive_id, " is not in the scene");
    out.prims.push_back(static_cast<std::size_t>(i));
  } else {
    for (std::size_t i = 0; i < f.primitive_count(); ++i) out.prims.push_back(i);
  }
  const std::string& name = f.hierarchy().nodes()[static_cast<std::size_t>(node)].name;
  const belief::KernelOptions kernel;
  const float ps = static_cast<float>(1.0 / kernel.sigma_pos), qs = static_cast<float>(2.0 / kernel.sigma_rot);
  for (std::size_t i : out.prims) {
    const belief::Field* fld = f.Field(node, i);
    if (!fld) return Fail("'", name, "' was not evaluated");
    const std::size_t base = out.b.size();
    out.offset.push_back(base);
    const auto& s = f.sampling(i);
    out.b.insert(out.b.end(), fld->b.begin(), fld->b.end());
    out.d.insert(out.d.end(), fld->d.begin(), fld->d.end());
    for (std::size_t j = 0; j < s.size(); ++j) {
      const std::size_t c = s.contact_of(j);
      const auto q = s.Quaternion(j);  // w ≥ 0 already
      out.points.insert(out.points.end(), {s.cx[c] * ps, s.cy[c] * ps, s.cz[c] * ps, q[0] * qs, q[1] * qs,
                                           q[2] * qs, q[3] * qs});
    }
    std::vector<char> mark(s.size(), 0);
    for (const auto& o : log) {
      if (o.kind != fusion::ObservationKind::kSelective || o.affordance != name || o.primitive_id != f.primitive(i).id)
        continue;
      for (std::size_t j = 0; j < s.size(); ++j) {
        const std::size_t c = s.contact_of(j);
        const float t[3] = {s.cx[c], s.cy[c], s.cz[c]};
        const auto q = s.Quaternion(j);
        if (!mark[j] && belief::Kernel(kernel, t, q.data(), o.pose.t.data(), o.pose.q.data()) > 0.999f) mark[j] = 1;
      }
    }
    for (std::size_t j = 0; j < s.size(); ++j) out.validated += mark[j] ? 1 : 0;
    if (exclude)
      for (std::size_t j = 0; j < s.size(); ++j)
        if (!mark[j] && exclude(i, j)) mark[j] = 2;
    for (std::size_t j = 0; j < s.size(); ++j)
      if (mark[j]) out.observed.push_back(base + j);
  }
  if (out.b.empty()) return Fail("no candidate poses");
  return out;
}

Result<PoseChoice> ChoosePose(const fusion::FusedScene& f, std::span<const fusion::Observation> log, int node,
                              int primitive_id, const std::function<bool(std::size_t, std::size_t)>& exclude,
                              const Options& options, std::mt19937_64& rng) {
  auto cand = BuildPoseCandidates(f, log, node, primitive_id, exclude);
  if (!cand) return cand.error();
  PoseChoice out;
  if (cand->observed.size() >= cand->b.size()) return out;  // nothing left to try
  auto choice = SelectNext(options, cand->View(), rng);
  if (!choice) return choice.error();
  out.found = true;
  std::tie(out.primitive_index, out.pose) = cand->Locate(choice->index);
  out.choice = std::move(*choice);
  return out;
}

}  // namespace afford::selection
