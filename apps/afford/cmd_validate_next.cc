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
#include "afford/selection/pose_candidates.h"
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
  std::string db, affordance, strategy = "boundary";
  long scene = 0, primitive = 0, seed = 1, threads = 0;
  double top_fraction = 0.25;
  cli::Parser p("afford validate-next",
                "Rebuilds the fused belief of a scene from the memory and chooses the next pose at\n"
                "which to validate an affordance (default --strategy boundary: the most uncertain pose\n"
                "near the decision boundary, kernel-aware; --strategy paper is thesis eq. 7.7 /\n"
                "Algorithm 3: C = u + b*d, uniform among the top 25%). Prints the chosen pose (primitive, position,\n"
                "rotation), its belief (b, d, u) and the strategy's score and reason, and the command\n"
                "that records the outcome. Poses already validated for this affordance are skipped.");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "scene id (see afford memory list)", &scene);
  p.Option("--affordance", "NAME", "pose-level affordance, e.g. G-Prismatic, Hold, Push", &affordance, true);
  p.Integer("--primitive", "ID", "only poses on this primitive (default: every primitive)", &primitive);
  p.Option("--strategy", "NAME", "boundary (default), paper or spread", &strategy);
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
  if (primitive != 0 && f.PrimitiveIndex(static_cast<int>(primitive)) < 0)
    return cli::Fail("validate-next: --primitive: primitive " + std::to_string(primitive) + " is not in scene " + std::to_string(scene));
  auto cand = selection::BuildPoseCandidates(f, loaded->log, node, static_cast<int>(primitive));
  if (!cand) return cli::Fail("validate-next: " + cand.message());
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
  auto choice = selection::SelectNext(so, cand->View(), rng);
  if (!choice) return cli::Fail("validate-next: " + choice.message());

  const auto [pi, j] = cand->Locate(choice->index);
  const auto& s = f.sampling(pi);
  const std::size_t c = s.contact_of(j);
  const int pid = f.primitive(pi).id;
  std::printf("validate-next: scene %ld, affordance %s, strategy %s, seed %ld\n", scene, affordance.c_str(),
              std::string(selection::ToString(*strat)).c_str(), seed);
  std::printf("fused belief rebuilt from %zu observations in %.1f ms; %zu candidate poses on %zu primitive(s), %zu already validated\n",
              loaded->log.size(), load_ms, cand->b.size(), cand->prims.size(), cand->validated);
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
