// afford eval table42 — thesis Table 4.2's sampling sizes on stand-in scenes
// of the same primitive areas, with one-sided and two-sided plane faces
// (sampling/table42.h).
#include <cstdio>
#include <string>

#include "afford/sampling/table42.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

int EvalTable42(int argc, char** argv) {
  sampling::Options o;
  long rotations = o.rotations;
  cli::Parser p("afford eval table42",
                "Samples stand-ins of the nine scenes of thesis Table 4.2 (same primitive areas) with\n"
                "one-sided and two-sided plane faces and compares the pose counts with the table.");
  p.Number("--step", "M", "sampling step between contacts in metres (default 0.025, the table's)", &o.step);
  p.Integer("--rotations", "N", "poses per contact (default 16, the table's pi/8)", &rotations);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  o.rotations = int(rotations);
  auto rows = sampling::MeasureTable42(o);
  if (!rows) return cli::Fail(rows.message());
  std::printf("thesis Table 4.2 against afford's sampling (step %.3f m, %d rotations)\n\n", o.step, o.rotations);
  std::printf("%-26s %6s %9s %11s %11s %7s %11s %7s\n", "scene", "prims", "area m2", "thesis", "one-sided", "ratio",
              "two-sided", "ratio");
  for (const auto& r : *rows) {
    const double t = double(r.thesis);
    std::printf("%-26s %6zu %9.2f %11zu %11zu %7.2f %11zu %7.2f\n", r.name.c_str(), r.primitives, r.area, r.thesis,
                r.one_sided, double(r.one_sided) / t, r.two_sided, double(r.two_sided) / t);
  }
  std::printf("\nscenes: ");
  for (const auto& s : sampling::Table42Scenes()) std::printf("%s: %s. ", s.name.c_str(), s.description.c_str());
  std::printf("\n");
  return 0;
}

}  // namespace afford::cmd
