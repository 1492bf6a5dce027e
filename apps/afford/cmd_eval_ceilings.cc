// afford eval ceilings — the highest E(a+) each affordance of the hierarchy
// can reach (every threshold decided true with certainty η), under the
// distinct and the literal composition (engine.h "Composition").
#include <cstdio>
#include <string>

#include "afford/hierarchy/engine.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

int EvalCeilings(int argc, char** argv) {
  std::string hierarchy_path;
  cli::Parser p("afford eval ceilings",
                "Prints, per affordance, the ceiling of E(a+): every pose and pair threshold decided\n"
                "true with certainty eta (Gamma = 1), size thresholds as for a fixed object (one extent\n"
                "above movable_max_extent) or a movable one, for both compositions.");
  p.Option("--hierarchy", "FILE", "affordance hierarchy (default: data/hierarchy/whole_body.json)", &hierarchy_path);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  auto h = hierarchy_path.empty() ? hierarchy::Hierarchy::LoadDefault() : hierarchy::Hierarchy::Load(hierarchy_path);
  if (!h) return cli::Fail(h.message());
  using hierarchy::Composition;
  const auto df = hierarchy::Ceilings(*h, Composition::kDistinct, true);
  const auto lf = hierarchy::Ceilings(*h, Composition::kLiteral, true);
  const auto dm = hierarchy::Ceilings(*h, Composition::kDistinct, false);
  const auto lm = hierarchy::Ceilings(*h, Composition::kLiteral, false);
  std::printf("ceiling of E(a+) per affordance (%s)\n\n", h->source().c_str());
  std::printf("%-26s %-6s %17s %17s\n", "", "", "fixed object", "movable object");
  std::printf("%-26s %-6s %8s %8s %8s %8s\n", "affordance", "layer", "distinct", "literal", "distinct", "literal");
  for (std::size_t k = 0; k < h->nodes().size(); ++k) {
    const auto& n = h->nodes()[k];
    if (!n.affordance) continue;
    std::printf("%-26s %-6s %8.3f %8.3f %8.3f %8.3f\n", n.name.c_str(), n.layer.c_str(), belief::Expected(df[k]),
                belief::Expected(lf[k]), belief::Expected(dm[k]), belief::Expected(lm[k]));
  }
  return 0;
}

}  // namespace afford::cmd
