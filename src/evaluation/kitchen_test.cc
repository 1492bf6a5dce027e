// The kitchen experiment, small: the CSV contract, validation counts, the
// physical ground truth against the world's handle annotation, free space
// never lowering G-Prismatic's precision, and determinism per seed for any
// thread count.
#include "afford/evaluation/kitchen.h"

#include <gtest/gtest.h>

#include <map>
#include <sstream>

namespace afford::evaluation::kitchen {
namespace {

Options Small(int threads) {
  Options o;
  o.world = std::string(AFFORD_DATA_DIR) + "/worlds/kitchen.xml";
  o.rounds = 6;
  o.checkpoints = {0, 2, 6};
  o.runs = 1;
  o.samples = 120;
  o.threads = threads;
  return o;
}

const Report& Shared() {
  static const Report r = [] {
    auto rep = kitchen::Run(Small(2));
    EXPECT_TRUE(rep.ok()) << rep.message();
    return rep.ok() ? *rep : Report{};
  }();
  return r;
}

TEST(Kitchen, CsvSchemaAndValidationCounts) {
  const Report& r = Shared();
  const std::string csv = ToCsv(r);
  EXPECT_EQ(csv.rfind("strategy,segmentation,validations,precision,recall,f1,uncertainty_mean,runs\n", 0), 0u);
  ASSERT_EQ(r.rows.size(), 2u * 2u * 3u);  // segmentations × strategies × checkpoints
  std::map<std::string, int> last;
  for (const Row& w : r.rows) {
    EXPECT_TRUE(w.segmentation == "world" || w.segmentation == "afford");
    EXPECT_TRUE(w.strategy == "paper" || w.strategy == "boundary");
    const std::string key = w.strategy + "/" + w.segmentation;
    if (last.count(key)) {
      EXPECT_GT(w.validations, last[key]);
    }
    last[key] = w.validations;
    EXPECT_GE(w.f1, 0.0);
    EXPECT_LE(w.f1, 1.0);
    EXPECT_GE(w.uncertainty_mean, 0.0);
    EXPECT_LE(w.uncertainty_mean, 1.0);
    EXPECT_EQ(w.runs, 1);
  }
  std::istringstream in(csv);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 7) << line;
  }
  EXPECT_EQ(lines, 1 + static_cast<int>(r.rows.size()));
  EXPECT_NE(ToSvg(r).find("</svg>"), std::string::npos);
}

// Every validation a strategy chose is listed, in order, with a belief and a
// kind, and the summary counts the same picks.
TEST(Kitchen, PicksListEveryValidation) {
  const Report& r = Shared();
  const std::string csv = PicksCsv(r);
  EXPECT_EQ(csv.rfind("strategy,segmentation,run,round,primitive,pose,x,y,z,b,d,u,outcome,body,kind\n", 0), 0u);
  std::map<std::string, int> last;
  for (const Pick& p : r.picks) {
    const std::string key = p.strategy + "/" + p.segmentation;
    EXPECT_EQ(p.round, last[key] + 1) << key;  // one run each: rounds 1, 2, ...
    last[key] = p.round;
    EXPECT_GE(p.b, 0.0);
    EXPECT_GE(p.d, 0.0);
    EXPECT_NEAR(p.b + p.d + p.u, 1.0, 1e-6);
    EXPECT_TRUE(p.outcome == "confirmed" || p.outcome == "refuted" || p.outcome == "inconclusive") << p.outcome;
    EXPECT_TRUE(p.kind == "handle" || p.kind == "object" || p.kind == "other") << p.kind;
    if (p.kind == "handle") EXPECT_NE(p.body.find("_handle"), std::string::npos);
  }
  const auto sum = SummarizePicks(r);
  ASSERT_EQ(sum.size(), 4u);  // strategies × segmentations
  std::size_t picks = 0;
  for (const PickSummary& m : sum) {
    EXPECT_EQ(m.picks, static_cast<std::size_t>(last[m.strategy + "/" + m.segmentation]));
    EXPECT_LE(m.picks, 6u);  // rounds
    EXPECT_EQ(m.handle + m.object + m.other, m.picks);
    EXPECT_LE(m.confirmed + m.inconclusive, m.picks);
    EXPECT_LE(m.primitives, m.picks);
    picks += m.picks;
  }
  EXPECT_EQ(picks, r.picks.size());
  EXPECT_GT(picks, 0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), 1 + r.picks.size());
}

// Validations only add evidence, so the mean uncertainty on the sample never
// rises from 0 to the last checkpoint.
TEST(Kitchen, ValidationLowersUncertainty) {
  const Report& r = Shared();
  for (std::size_t k = 0; k + 2 < r.rows.size(); k += 3) EXPECT_LE(r.rows[k + 2].uncertainty_mean, r.rows[k].uncertainty_mean);
}

// The physical ground truth against the world's annotation. Fixed panels,
// the worktop and walls meet other boards at their edges, so a prismatic
// grasp there collides or finds no opposed surfaces: the action must refute
// nearly all of them (measured: 0 of 154 and 0 of 183 with 200 samples,
// docs/RESULTS.md). What it confirms are handles and loose objects — at least
// half of the confirmed poses. Handle poses are in the sample (the strata
// cover every primitive), but most of them are refuted (the fingers close
// along the bar, or the hand meets the door), so no floor on their rate.
TEST(Kitchen, GroundTruthAgreesWithHandles) {
  const Report& r = Shared();
  ASSERT_EQ(r.segmentations.size(), 2u);
  for (const auto& s : r.segmentations) {
    const Agreement& a = s.agreement;
    EXPECT_GT(s.samples, 100u) << s.name;
    const std::size_t other = a.other_confirmed + a.other_refuted;
    ASSERT_GT(other, 0u) << s.name;
    EXPECT_LE(static_cast<double>(a.other_confirmed), 0.05 * static_cast<double>(other)) << s.name;
    const std::size_t confirmed = a.handle_confirmed + a.object_confirmed + a.other_confirmed;
    if (confirmed > 0) {
      EXPECT_GE(2 * (a.handle_confirmed + a.object_confirmed), confirmed) << s.name;
    }
  }
  EXPECT_GT(r.segmentations[0].agreement.handle_confirmed + r.segmentations[0].agreement.handle_refuted, 0u);
}

// Free space only refutes hypothesised grasps that cannot close; it must not
// make G-Prismatic's precision worse.
TEST(Kitchen, FreeSpaceDoesNotLowerPrecision) {
  const Report& r = Shared();
  ASSERT_EQ(r.free_space.size(), 4u);
  for (std::size_t k = 0; k < r.free_space.size(); k += 2) {
    const FreeSpaceRow& off = r.free_space[k];
    const FreeSpaceRow& on = r.free_space[k + 1];
    ASSERT_FALSE(off.free_space);
    ASSERT_TRUE(on.free_space);
    EXPECT_GE(on.precision_positive, off.precision_positive) << off.segmentation;
    EXPECT_LE(on.predicted_positive, off.predicted_positive) << off.segmentation;
  }
}

TEST(Kitchen, DeterministicForAnyThreadCount) {
  auto one = kitchen::Run(Small(1));
  ASSERT_TRUE(one.ok()) << one.message();
  EXPECT_EQ(ToCsv(*one), ToCsv(Shared()));
  EXPECT_EQ(FreeSpaceCsv(*one), FreeSpaceCsv(Shared()));
  EXPECT_EQ(PicksCsv(*one), PicksCsv(Shared()));
}

TEST(Kitchen, BadOptions) {
  Options o = Small(1);
  o.rounds = -1;
  EXPECT_FALSE(kitchen::Run(o).ok());
  o = Small(1);
  o.segmentations = {"manual"};
  auto r = kitchen::Run(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("manual"), std::string::npos);
  o = Small(1);
  o.world = "/nonexistent/kitchen.xml";
  EXPECT_FALSE(kitchen::Run(o).ok());
}

}  // namespace
}  // namespace afford::evaluation::kitchen
