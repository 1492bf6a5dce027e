// EvaluateScene: sampling and evaluation of every primitive of a scene.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <numeric>

#include "afford/core/threads.h"
#include "afford/hierarchy/engine.h"

namespace afford::hierarchy {

std::size_t SceneEvaluation::total_poses() const {
  std::size_t n = 0;
  for (const auto& s : samplings) n += s.size();
  return n;
}

Result<SceneEvaluation> EvaluateScene(const Hierarchy& h, const Embodiment& robot,
                                      std::span<const geometry::Primitive> primitives,
                                      const EvaluationOptions& options) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const std::size_t P = primitives.size();
  SceneEvaluation out;
  out.robot = robot.name;
  out.samplings.resize(P);
  out.results.resize(P);
  const int threads = ResolveThreads(options.threads);

  // Sampling, in parallel over primitives (largest first for balance).
  auto t0 = Clock::now();
  std::vector<std::string> errors(P);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1 && P > 1)
  for (std::ptrdiff_t i = 0; i < std::ptrdiff_t(P); ++i) {
    auto s = sampling::Sample(primitives[i], options.sampling);
    if (s) out.samplings[i] = std::move(*s);
    else errors[i] = s.message();
  }
  for (const auto& e : errors)
    if (!e.empty()) return Error{e};
  auto t1 = Clock::now();
  out.sampling_ms = ms(t0, t1);

  // Unimanual and bimanual stages. Big primitives use all threads inside;
  // small ones run side by side.
  EvaluationOptions uni = options;
  auto ev = Evaluator::Create(h, robot, uni);
  if (!ev) return ev.error();
  std::vector<std::size_t> order(P);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return out.samplings[a].size() > out.samplings[b].size();
  });
  const std::size_t big = 64 * kBlock;
  std::vector<std::size_t> small;
  for (std::size_t i : order) {
    if (out.samplings[i].size() >= big || threads == 1) {
      out.results[i] = ev->Evaluate(primitives[i], out.samplings[i]);
    } else {
      small.push_back(i);
    }
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1 && small.size() > 1)
  for (std::ptrdiff_t q = 0; q < std::ptrdiff_t(small.size()); ++q) {
    const std::size_t i = small[q];
    out.results[i] = ev->Evaluate(primitives[i], out.samplings[i]);
  }
  auto t2 = Clock::now();
  out.evaluation_ms = ms(t1, t2);
  for (const auto& r : out.results) {
    out.extents_ms += r.extents_ms;
    out.unimanual_ms += r.unimanual_ms;
    out.bimanual_ms += r.bimanual_ms;
  }
  return out;
}

}  // namespace afford::hierarchy
