// hello_afford — the smallest complete use of the afford library:
// one handrail, the default hierarchy, ARMAR-III, and where it can be held.
//
//   build/examples/hello_afford (in the build tree), or as its own project
//   against an installed afford: examples/hello_afford/CMakeLists.txt
#include <cstdio>

#include "afford/geometry/primitive.h"
#include "afford/hierarchy/engine.h"

int main() {
  using namespace afford;
  // 1. A primitive: a 2 m handrail of 2 cm radius, 0.9 m above the floor.
  geometry::Cylinder rail;
  rail.point = {0.0, 0.0, 0.9};
  rail.axis = {1.0, 0.0, 0.0};
  rail.radius = 0.02;
  rail.length = 2.0;
  auto prim = geometry::MakePrimitive(/*id=*/1, rail);
  if (!prim) { std::fprintf(stderr, "%s\n", prim.message().c_str()); return 1; }

  // 2. The hierarchy (Table A.2 as data) and a robot's body-scaled parameters.
  auto h = hierarchy::Hierarchy::LoadDefault();
  auto robot = hierarchy::LoadEmbodiment("armar3");
  if (!h || !robot) { std::fprintf(stderr, "cannot load data files\n"); return 1; }

  // 3. Sample end-effector poses on the rail and evaluate every affordance.
  hierarchy::EvaluationOptions opt;
  auto scene = hierarchy::EvaluateScene(*h, *robot, std::span(&*prim, 1), opt);
  if (!scene) { std::fprintf(stderr, "%s\n", scene.message().c_str()); return 1; }

  // 4. Read the results: E(a+) statistics and the best pose for Hold.
  const auto& r = scene->results[0];
  const int hold = h->Find("Hold");
  const auto& st = r.stats[hold];
  std::printf("%zu poses sampled; Hold: max E = %.2f, %zu poses with E > 0.5\n", r.poses, st.max_e,
              st.above_half);
  if (!r.best_poses[hold].empty()) {
    const auto& best = r.best_poses[hold][0];
    const auto x = scene->samplings[0].Pose(best.index);
    std::printf("best Hold pose at (%.3f, %.3f, %.3f), belief b = %.2f, d = %.2f\n", x.translation().x(),
                x.translation().y(), x.translation().z(), best.b, best.d);
  }
  return 0;
}
