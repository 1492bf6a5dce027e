// afford validate-next — rebuilds the fused belief of a scene from the
// memory, asks the next-observation strategy (afford::selection) where to
// validate an affordance next, and prints the pose and why.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "afford/fusion/fusion.h"
#include "afford/memory/memory.h"
#include "afford/selection/next_observation.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

namespace {

const char* KindName(sampling::ContactKind k) {
  switch (k) {
    case sampling::ContactKind::kFace: return "face";
    case sampling::ContactKind::kBackFace: return "back face";
    case sampling::ContactKind::kEdge: return "edge";
    case sampling::ContactKind::kSurface: return "surface";
  }
  return "?";
}

}  // namespace

int ValidateNext(int argc, char** argv) {
  std::string db, affordance, strategy = "paper";
  long scene = 0, primitive = 0, seed = 1, threads = 0;
  double top_fraction = 0.25;
  cli::Parser p("afford validate-next",
                "Rebuilds the fused belief of a scene from the memory and chooses the next pose at\n"
                "which to validate an affordance (thesis eq. 7.7 / Algorithm 3 with --strategy paper:\n"
                "C = u + b*d, uniform among the top 25%). Prints the chosen pose (primitive, position,\n"
                "rotation), its belief (b, d, u) and the strategy's score and reason, and the command\n"
                "that records the outcome. Poses already validated for this affordance are skipped.");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "scene id (see afford memory list)", &scene);
  p.Option("--affordance", "NAME", "pose-level affordance, e.g. G-Prismatic, Hold, Push", &affordance, true);
  p.Integer("--primitive", "ID", "only poses on this primitive (default: every primitive)", &primitive);
  p.Option("--strategy", "NAME", "paper (default), boundary or spread", &strategy);
  p.Integer("--seed", "S", "seed of the strategy's random choice (default 1)", &seed);
  p.Number("--top-fraction", "F", "paper: fraction of the ranking drawn from (default 0.25)", &top_fraction);
  p.Integer("--threads", "N", "worker threads for the rebuild, 0 = all cores (default 0)", &threads);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (scene <= 0) return cli::Fail("validate-next: --scene: expected a scene id (see afford memory list)");
  auto strat = selection::StrategyFromString(strategy);
  if (!strat) return cli::Fail("validate-next: --strategy: unknown strategy '" + strategy + "' (expected paper, boundary or spread)");
  selection::Options so;
  so.strategy = *strat;
  so.top_fraction = top_fraction;
  // Candidate points are scaled so that the kernel δ is exp(−|Δ|²/2): σ = 1
  // in those units, which turns on boundary's kernel-aware step.
  so.kernel_sigma = 1.0;
  if (Status st = so.Validate(); !st) return cli::Fail("validate-next: " + st.message());

  memory::Memory::Options mo;
  mo.create = false;
  mo.read_only = true;  // reads the log only: the file stays byte-identical
  auto mem = memory::Memory::Open(db, mo);
  if (!mem) return cli::Fail(mem.message());
  fusion::FusedScene::Options fo;
  fo.evaluation.threads = static_cast<int>(threads);
  fo.evaluation.bimanual = false;  // pose-level choice: the pair stage is not needed
  const auto t0 = std::chrono::steady_clock::now();
  auto loaded = memory::LoadScene(*mem, scene, fo);
  if (!loaded) return cli::Fail(loaded.message());
  for (const auto& w : loaded->warnings) std::fprintf(stderr, "afford: warning: %s\n", w.c_str());
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const fusion::FusedScene& f = loaded->fused;
  const auto& h = f.hierarchy();
  const int node = h.Find(affordance);
  if (node < 0) return cli::Fail("validate-next: --affordance: '" + affordance + "' is not a node of the hierarchy");
  if (h.nodes()[static_cast<std::size_t>(node)].level != hierarchy::Level::kPose)
    return cli::Fail("validate-next: --affordance: '" + affordance + "' is " +
                     std::string(hierarchy::ToString(h.nodes()[static_cast<std::size_t>(node)].level)) +
                     "-level; validate-next chooses single poses (pose-level affordances: A0-A2)");

  // Candidates: the poses of the chosen primitives, concatenated.
  std::vector<std::size_t> prims;
  if (primitive != 0) {
    const int i = f.PrimitiveIndex(static_cast<int>(primitive));
    if (i < 0) return cli::Fail("validate-next: --primitive: primitive " + std::to_string(primitive) + " is not in scene " + std::to_string(scene));
    prims.push_back(static_cast<std::size_t>(i));
  } else {
    for (std::size_t i = 0; i < f.primitive_count(); ++i) prims.push_back(i);
  }
  std::vector<float> b, d, points;
  std::vector<std::size_t> offset, observed;
  const belief::KernelOptions kernel;
  // 7-D points scaled so that exp(−|Δ|²/2) is the kernel δ of SPEC §4:
  // position / σ_pos and quaternion (sign-fixed) · 2/σ_rot.
  const float ps = static_cast<float>(1.0 / kernel.sigma_pos), qs = static_cast<float>(2.0 / kernel.sigma_rot);
  for (std::size_t i : prims) {
    const belief::Field* fld = f.Field(node, i);
    if (!fld) return cli::Fail("validate-next: '" + affordance + "' was not evaluated");
    offset.push_back(b.size());
    const auto& s = f.sampling(i);
    b.insert(b.end(), fld->b.begin(), fld->b.end());
    d.insert(d.end(), fld->d.begin(), fld->d.end());
    for (std::size_t j = 0; j < s.size(); ++j) {
      const std::size_t c = s.contact_of(j);
      const float sg = s.qw[j] < 0 ? -1.f : 1.f;
      points.insert(points.end(), {s.cx[c] * ps, s.cy[c] * ps, s.cz[c] * ps, sg * s.qw[j] * qs, sg * s.qx[j] * qs,
                                   sg * s.qy[j] * qs, sg * s.qz[j] * qs});
    }
    // Poses already validated for this affordance (a selective observation at the pose itself).
    for (const auto& o : loaded->log) {
      if (o.kind != fusion::ObservationKind::kSelective || o.affordance != affordance ||
          o.primitive_id != f.primitive(i).id)
        continue;
      for (std::size_t j = 0; j < s.size(); ++j) {
        const std::size_t c = s.contact_of(j);
        const float t[3] = {s.cx[c], s.cy[c], s.cz[c]}, q[4] = {s.qw[j], s.qx[j], s.qy[j], s.qz[j]};
        if (belief::Kernel(kernel, t, q, o.pose.t.data(), o.pose.q.data()) > 0.999f) observed.push_back(offset.back() + j);
      }
    }
  }
  if (b.empty()) return cli::Fail("validate-next: no candidate poses");
  selection::Candidates cand;
  cand.b = b;
  cand.d = d;
  cand.points = points;
  cand.dim = 7;
  cand.observed = observed;
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
  auto choice = selection::SelectNext(so, cand, rng);
  if (!choice) return cli::Fail("validate-next: " + choice.message());

  std::size_t k = 0;
  while (k + 1 < prims.size() && offset[k + 1] <= choice->index) ++k;
  const std::size_t pi = prims[k], j = choice->index - offset[k];
  const auto& s = f.sampling(pi);
  const std::size_t c = s.contact_of(j);
  const int pid = f.primitive(pi).id;
  std::printf("validate-next: scene %ld, affordance %s, strategy %s, seed %ld\n", scene, affordance.c_str(),
              std::string(selection::ToString(*strat)).c_str(), seed);
  std::printf("fused belief rebuilt from %zu observations in %.1f ms; %zu candidate poses on %zu primitive(s), %zu already validated\n",
              loaded->log.size(), load_ms, b.size(), prims.size(), observed.size());
  std::printf("chosen: primitive %d, pose %zu (contact %zu, rotation %d, %s)\n", pid, j, c, s.rotation_of(j),
              KindName(s.kind[c]));
  std::printf("  position  %.4f, %.4f, %.4f  (m, world)\n", s.cx[c], s.cy[c], s.cz[c]);
  std::printf("  rotation  %.6f, %.6f, %.6f, %.6f  (w, x, y, z)\n", s.qw[j], s.qx[j], s.qy[j], s.qz[j]);
  std::printf("  belief    b %.4f  d %.4f  u %.4f  E(a+) %.4f\n", choice->b, choice->d, choice->u,
              choice->b + 0.5 * choice->u);
  std::printf("  score     %.4f (paper C = u + b*d = %.4f)  drawn from %zu candidates\n", choice->score,
              selection::PaperScore(static_cast<float>(choice->b), static_cast<float>(choice->d)), choice->pool);
  std::printf("  why       %s\n", choice->reason.c_str());
  std::printf("record the outcome with:\n  afford memory observe --db %s --scene %ld --affordance %s --primitive %d "
              "--position %.6f,%.6f,%.6f --rotation %.7f,%.7f,%.7f,%.7f --outcome success|failure --eta 0.7\n",
              db.c_str(), scene, affordance.c_str(), pid, s.cx[c], s.cy[c], s.cz[c], s.qw[j], s.qx[j], s.qy[j],
              s.qz[j]);
  return 0;
}

}  // namespace afford::cmd
