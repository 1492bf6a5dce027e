// options.h — command-line options shared by the commands that evaluate the
// hierarchy (evaluate, detect, bench): robot, hierarchy file, sampling and
// pair settings, threads.
#pragma once

#include <sstream>
#include <string>

#include "afford/hierarchy/engine.h"
#include "cli.h"

namespace afford::cmd {

struct EvaluationSetup {
  hierarchy::Hierarchy hierarchy;
  hierarchy::Embodiment robot;
  hierarchy::EvaluationOptions options;
};

struct CommonEvaluationArgs {
  std::string robot = "armar3";
  std::string hierarchy_path;
  std::string only;
  double step = 0.025;
  long rotations = 16;
  double pair_step = 0;
  long pair_stride = 2;
  long threads = 0;
  long best = 5;
  long max_pairs = 1000000;
  bool no_bimanual = false;
  std::string composition = "distinct";
  bool two_sided = false;

  void Register(cli::Parser& p) {
    p.Option("--robot", "NAME|FILE", "human, armar3 (default), armar4, walkman, or a robot file", &robot);
    p.Option("--hierarchy", "FILE", "affordance hierarchy (default: data/hierarchy/whole_body.json)", &hierarchy_path);
    p.Option("--only", "A,B,...", "evaluate only these affordances (and what they need)", &only);
    p.Number("--step", "M", "sampling step between contacts in metres (default 0.025)", &step);
    p.Integer("--rotations", "N", "poses per contact, rotated about the grasp axis (default 16)", &rotations);
    p.Number("--pair-step", "M", "minimum contact spacing for bimanual pairs, 0 = every contact (default 0)", &pair_step);
    p.Integer("--pair-stride", "K", "use every K-th rotation for bimanual pairs (default 2)", &pair_stride);
    p.Integer("--best", "K", "best poses / pairs reported per affordance (default 5)", &best);
    p.Integer("--max-pairs", "N", "pair budget per primitive; contacts are thinned to fit (default 1e6)", &max_pairs);
    p.Integer("--threads", "N", "worker threads, 0 = all cores (default 0)", &threads);
    p.Flag("--no-bimanual", "skip the bimanual layers P1, A3-A6", &no_bimanual);
    p.Option("--composition", "distinct|literal",
             "repeated operands of a rule: once (distinct, default) or as Table A.2 writes them (literal)",
             &composition);
    p.Flag("--two-sided", "sample the face poses of every plane from both sides", &two_sided);
  }

  Result<EvaluationSetup> Resolve() const {
    EvaluationSetup s;
    auto h = hierarchy_path.empty() ? hierarchy::Hierarchy::LoadDefault()
                                    : hierarchy::Hierarchy::Load(hierarchy_path);
    if (!h) return h.error();
    s.hierarchy = std::move(*h);
    auto r = hierarchy::LoadEmbodiment(robot);
    if (!r) return r.error();
    s.robot = std::move(*r);
    s.options.sampling.step = step;
    s.options.sampling.rotations = int(rotations);
    s.options.pair_step = pair_step;
    s.options.pair_rotation_stride = int(pair_stride);
    s.options.threads = int(threads);
    s.options.best = int(best);
    s.options.bimanual = !no_bimanual;
    s.options.sampling.two_sided = two_sided;
    auto c = hierarchy::CompositionFromString(composition);
    if (!c) return Fail("--composition: ", c.message());
    s.options.composition = *c;
    if (max_pairs < 1) return Fail("--max-pairs: expected a positive count");
    s.options.max_pairs = std::size_t(max_pairs);
    if (!only.empty()) {
      std::stringstream ss(only);
      for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) s.options.only.push_back(item);
    }
    if (auto st = s.options.Validate(); !st) return st.error();
    for (const auto& name : s.options.only)
      if (s.hierarchy.Find(name) < 0)
        return Fail("--only: unknown affordance '", name, "' (not in ", s.hierarchy.source(), ")");
    return s;
  }
};

}  // namespace afford::cmd
