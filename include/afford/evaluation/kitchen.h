// afford/evaluation/kitchen.h — the thesis's kitchen experiment (§7.2.1,
// Fig. 7.9–7.12; docs/KITCHEN.md): perceive a simulated kitchen, detect
// G-Prismatic, and validate it by grasping in the simulated world, round by
// round, with the poses chosen by next-observation strategies.
//
// Steps (Run):
//  1. Capture every head view of the world (sim::CaptureViews, noise on,
//     seeded), register the views from their poses (perception::Register, no
//     ICP) and perceive the merged cloud twice: "world" — segments are the
//     SPEC §11 point labels (perception::PerceiveFromLabels, the thesis's
//     manual segmentation), "afford" — afford's own segmentation. Both use the
//     default preset on the 2 cm voxel grid (a registered cloud is
//     unorganized: the organized method falls back to "region", as in
//     perception::Perceive), up = world z.
//  2. Visual detection: fusion::FusedScene over the primitives, only the
//     G-Prismatic node and what it uses.
//  3. Candidate poses: reachable (sim::Reach) from robot_base moved `stand`
//     forward on
//     primitives that can take a grasp. Physical ground truth: the grasp
//     action (sim::ActionType::kGrasp, noise-free, world restored) on a
//     stratified sample of `samples` candidates — strata = (primitive, visual
//     E bin of e_bins equal bins on [0, 1]), filled round-robin, uniformly
//     within a stratum (seeded). Confirmed = positive, refuted = negative,
//     inconclusive samples are left out of every score. Agreement with the
//     world's annotation: the body met at the pose is a handle (name ends in
//     "_handle", docs/SIM.md), a loose object (free joint), or other.
//  4. Validation rounds per strategy and run: the strategy chooses among the
//     reachable, not yet validated candidates (selection::BuildPoseCandidates,
//     as sim::ValidationSession::Loop), the grasp action's outcome is fused as
//     a selective observation (source validation, η = eta). Every executed
//     action counts as one validation (an inconclusive one adds no evidence).
//     After each checkpoint count, the fused G-Prismatic is scored on the
//     ground-truth sample: prediction a+ where b ≥ d (SPEC §8), macro-averaged
//     precision, recall and F1 = 2PR/(P+R) over both classes (as
//     synthetic::MacroF1), and the mean uncertainty u = 1 − b − d.
//  5. Free space: the same scores before any validation with and without the
//     free-space evidence (fusion::CheckFreeSpace on the merged cloud, one
//     extensive observation per primitive), plus the positive-class precision
//     and recall of G-Prismatic.
//
// Determinism: action outcomes do not depend on the thread (one World per
// thread, restored after each action), strategy randomness is seeded by
// (seed, run), and results are stored per job; so the report is the same for
// any thread count. Outcomes are cached per (segmentation, pose): the
// world is restored after every action, so an action at the same pose gives
// the same outcome, and the cache only saves time.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/fusion/free_space.h"
#include "afford/selection/next_observation.h"

namespace afford::evaluation::kitchen {

struct Options {
  std::string world = "kitchen";  // bundled world name or MJCF path
  std::string robot = "armar3";   // robot name or file
  // How far (m) the robot steps forward along its x from the world's
  // robot_base before validating: the head views see the whole kitchen from
  // robot_base (1 m before the fronts), but ARMAR-III's arm reaches 0.9 m
  // from the shoulder (robot file "reach"), so it validates from closer.
  double stand = 0.5;
  int rounds = 100;               // validations per strategy and run
  std::vector<int> checkpoints = {0, 5, 10, 20, 50, 100};  // ≤ rounds are reported
  int runs = 3;                   // seeds per strategy (seed + run)
  std::uint64_t seed = 1;         // camera noise, ground-truth sample, strategies
  int samples = 2000;             // ground-truth poses per segmentation
  int e_bins = 4;                 // visual-E strata
  float eta = 0.7f;               // certainty of a validation (fusion::kEtaValidation)
  std::vector<selection::Strategy> strategies = {selection::Strategy::kPaper, selection::Strategy::kBoundary};
  std::vector<std::string> segmentations = {"world", "afford"};
  fusion::FreeSpaceOptions free_space;
  int threads = 0;                // 0: all hardware threads
  // Progress lines (from worker threads, never concurrently); may be empty.
  std::function<void(const std::string&)> progress;
  Status Validate() const;  // e.g. "rounds: expected >= 0, got -1"
};

// One line of OUT/kitchen.csv.
struct Row {
  std::string strategy, segmentation;
  int validations = 0;
  double precision = 0, recall = 0, f1 = 0, uncertainty_mean = 0;
  int runs = 0;
};

// Before any validation, with or without free-space evidence.
struct FreeSpaceRow {
  std::string segmentation;
  bool free_space = false;
  double precision = 0, recall = 0, f1 = 0;  // macro, as Row
  double precision_positive = 0, recall_positive = 0;  // of G-Prismatic (a+) alone
  std::size_t predicted_positive = 0;  // sample poses with b ≥ d
  std::size_t blocked = 0;             // poses the free space refuted (reachable primitives)
};

// Ground truth versus the world's annotation, per segmentation.
struct Agreement {
  std::size_t handle_confirmed = 0, handle_refuted = 0;
  std::size_t object_confirmed = 0, object_refuted = 0;  // loose objects (free joint)
  std::size_t other_confirmed = 0, other_refuted = 0;
  std::size_t inconclusive = 0;
  double HandleRecall() const;     // handle_confirmed / handle poses
  double HandlePrecision() const;  // handle_confirmed / confirmed poses
};

struct SegmentationSummary {
  std::string name;
  std::size_t primitives = 0, poses = 0, candidates = 0, samples = 0, positives = 0;
  std::size_t reachable_primitives = 0;  // with at least one candidate (the rounds use only these)
  Agreement agreement;
  double perceive_ms = 0, ground_truth_ms = 0;
};

// One validation a strategy chose: where, with what belief, and what the
// grasp touched (OUT/kitchen_picks.csv).
struct Pick {
  std::string strategy, segmentation;
  int run = 0, round = 0;          // round 1 is the first validation
  std::uint32_t primitive = 0;     // primitive id in the segmentation's scene
  std::uint32_t pose = 0;          // index in its pose sampling
  double position[3] = {0, 0, 0};  // of the pose (m, world)
  double b = 0, d = 0, u = 0;      // fused G-Prismatic at the pose when it was chosen
  std::string outcome;             // confirmed, refuted or inconclusive
  std::string body;                // the body the grasp acted on ("" if none)
  std::string kind;                // handle, object (loose) or other (as Agreement)
};

// The picks of one strategy on one segmentation, over its runs.
struct PickSummary {
  std::string strategy, segmentation;
  std::size_t picks = 0, handle = 0, object = 0, other = 0, confirmed = 0, inconclusive = 0;
  std::size_t primitives = 0;      // distinct primitives validated
  double e_mean = 0, u_mean = 0;   // at the picks, when chosen
};

struct Report {
  std::vector<Row> rows;  // segmentation, strategy, validations
  std::vector<Pick> picks;  // segmentation, strategy, run, round
  std::vector<FreeSpaceRow> free_space;
  std::vector<SegmentationSummary> segmentations;
  std::size_t points = 0, views = 0;  // registered cloud
  std::size_t actions = 0;            // grasp actions simulated (after the cache)
  double stand[3] = {0, 0, 0};        // base position the robot validates from (m, world)
  int threads = 1;
  std::uint64_t seed = 0;
  double capture_ms = 0, rounds_ms = 0, seconds = 0;  // capture + registration, validation rounds, all
};

Result<Report> Run(const Options& options);

// Header "strategy,segmentation,validations,precision,recall,f1,uncertainty_mean,runs".
std::string ToCsv(const Report& report);
// Header "segmentation,free_space,precision,recall,f1,precision_positive,recall_positive,predicted_positive,blocked".
std::string FreeSpaceCsv(const Report& report);
// Header "strategy,segmentation,run,round,primitive,pose,x,y,z,b,d,u,outcome,body,kind".
std::string PicksCsv(const Report& report);
// One row per strategy × segmentation, in the order of report.rows.
std::vector<PickSummary> SummarizePicks(const Report& report);
// Panels F1 and mean uncertainty over validations, one curve per strategy ×
// segmentation (evaluation/plot.h).
std::string ToSvg(const Report& report);

}  // namespace afford::evaluation::kitchen
