// afford sim validate — runs validation actions in a simulated world and
// records their outcomes in the memory (afford::sim::ValidationSession).
#include <cstdio>
#include <string>

#include "afford/sim/validate.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

namespace {

void PrintStep(const sim::ValidationStep& s) {
  const auto& r = s.result;
  std::printf("%s at primitive %d pose %zu%s: %s — %s\n", std::string(sim::ToString(r.type)).c_str(), s.primitive_id,
              s.pose, s.pose2 >= 0 ? (" / " + std::to_string(s.pose2)).c_str() : "",
              std::string(sim::ToString(r.outcome)).c_str(), r.reason.c_str());
  std::printf("  position  %.4f, %.4f, %.4f  (m, world); touched:", s.X_WE.t.x(), s.X_WE.t.y(), s.X_WE.t.z());
  for (const auto& b : r.touched) std::printf(" %s", b.c_str());
  std::printf("; moved:");
  for (const auto& b : r.moved) std::printf(" %s", b.c_str());
  std::printf("\n  %s belief at the pose: b %.4f d %.4f -> b %.4f d %.4f; action %lld, observation %s; %d steps, %.1f ms\n",
              s.affordance.c_str(), s.b_before, s.d_before, s.b_after, s.d_after, static_cast<long long>(s.action_id),
              s.observation_id ? std::to_string(s.observation_id).c_str() : "none (inconclusive)", r.steps, r.wall_ms);
  if (!s.why.empty()) std::printf("  why       %s\n", s.why.c_str());
}

}  // namespace

int SimValidate(int argc, char** argv) {
  std::string world, db, affordance, strategy = "boundary";
  long scene = 0, primitive = 0, pose = -1, pose2 = -1, rounds = 0, seed = 1;
  double eta = fusion::kEtaValidation;
  bool keep = false;
  cli::Parser p("afford sim validate",
                "Runs the validation action of an affordance (Push, G-Prismatic, Hold, Lift, Pull, Turn,\n"
                "Support, Lean, Bi-Lift, Bi-Turn) in a simulated world at a sampled pose of a memory scene,\n"
                "records the action and its outcome as a validation observation, and prints what happened.\n"
                "With --rounds N, a next-observation strategy chooses N reachable poses in turn.");
  p.Option("--world", "W", "MJCF world file, or a bundled world name (DataDir()/worlds/W.xml)", &world, true);
  p.Option("--db", "FILE", "memory database (see afford memory add-scene)", &db, true);
  p.Integer("--scene", "ID", "scene id", &scene);
  p.Option("--affordance", "NAME", "affordance to validate", &affordance, true);
  p.Integer("--primitive", "ID", "primitive id (with --pose; with --rounds: only this primitive)", &primitive);
  p.Integer("--pose", "I", "pose index in the primitive's sampling (see afford validate-next)", &pose);
  p.Integer("--pose2", "J", "second pose of a pair affordance (Bi-Lift, Bi-Turn)", &pose2);
  p.Integer("--rounds", "N", "run the selection loop for N validations instead of one pose", &rounds);
  p.Option("--strategy", "NAME", "selection loop: boundary (default) or paper (thesis eq. 7.7)", &strategy);
  p.Integer("--seed", "S", "seed of the strategy's random choice (default 1)", &seed);
  p.Number("--eta", "E", "certainty of the validation observations (default 0.7)", &eta);
  p.Flag("--keep", "leave the world as each action left it (default: restore after each)", &keep);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (scene <= 0) return cli::Fail("sim validate: --scene: expected a scene id (see afford memory list)");
  if (rounds == 0 && (primitive == 0 || pose < 0))
    return cli::Fail("sim validate: give --primitive and --pose, or --rounds N for the selection loop");
  auto strat = selection::StrategyFromString(strategy);
  if (!strat || *strat == selection::Strategy::kSpread)
    return cli::Fail("sim validate: --strategy: unknown strategy '" + strategy + "' (expected boundary or paper)");

  memory::Memory::Options mo;
  mo.create = false;
  auto mem = memory::Memory::Open(db, mo);
  if (!mem) return cli::Fail(mem.message());
  sim::ValidationOptions vo;
  vo.eta = static_cast<float>(eta);
  vo.keep_effect = keep;
  auto session = sim::ValidationSession::Open(&*mem, scene, world, vo);
  if (!session) return cli::Fail("sim validate: " + session.message());
  for (const auto& w : session->scene().warnings) std::fprintf(stderr, "afford: warning: %s\n", w.c_str());
  const auto& base = session->world().RobotBase();
  std::printf("world %s, scene %ld, robot base at %.3f, %.3f, %.3f\n", session->world().name().c_str(), scene,
              base.t.x(), base.t.y(), base.t.z());
  if (rounds == 0) {
    auto st = session->Validate(affordance, static_cast<int>(primitive), pose, pose2);
    if (!st) return cli::Fail("sim validate: " + st.message());
    PrintStep(*st);
    return 0;
  }
  selection::Options so;
  so.strategy = *strat;
  auto steps = session->Loop(affordance, static_cast<int>(primitive), static_cast<int>(rounds), so,
                             static_cast<std::uint64_t>(seed));
  if (!steps) return cli::Fail("sim validate: " + steps.message());
  int confirmed = 0, refuted = 0;
  for (const auto& s : *steps) {
    PrintStep(s);
    confirmed += s.result.outcome == sim::Outcome::kConfirmed;
    refuted += s.result.outcome == sim::Outcome::kRefuted;
  }
  std::printf("%zu validations (%s): %d confirmed, %d refuted, %zu inconclusive\n", steps->size(), strategy.c_str(),
              confirmed, refuted, steps->size() - confirmed - refuted);
  return 0;
}

}  // namespace afford::cmd
