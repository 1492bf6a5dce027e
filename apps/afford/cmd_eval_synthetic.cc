// afford eval synthetic — the synthetic evidence-fusion experiments of thesis
// §7.1 (SPEC §8): writes OUT/<exp>.csv and OUT/<exp>.svg and prints a table.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "afford/evaluation/synthetic.h"
#include "afford/selection/next_observation.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

namespace {

namespace syn = evaluation::synthetic;

// Splits "0.1,0.2" and repeated options into numbers; false on a bad token.
bool ParseNumbers(const std::vector<std::string>& in, std::vector<double>* out, std::string* bad) {
  for (const std::string& item : in) {
    std::stringstream ss(item);
    std::string tok;
    while (std::getline(ss, tok, ',')) {
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (tok.empty() || *end != '\0') {
        *bad = tok;
        return false;
      }
      out->push_back(v);
    }
  }
  return true;
}

Status WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return Fail("cannot write ", path.string());
  f << text;
  f.close();
  if (!f) return Fail("cannot write ", path.string());
  return Status::Ok();
}

void PrintTable(const syn::Report& rep) {
  // One line per (strategy, σ); columns = K.
  std::vector<int> ks;
  for (const auto& r : rep.rows)
    if (std::find(ks.begin(), ks.end(), r.k) == ks.end()) ks.push_back(r.k);
  std::printf("mean F1 (%d runs, seed %llu, eta %g)\n", rep.rows.empty() ? 0 : rep.rows[0].runs,
              static_cast<unsigned long long>(rep.seed), rep.eta);
  std::printf("%-9s %5s |", "strategy", "sigma");
  for (int k : ks) std::printf(" %5d", k);
  std::printf("\n");
  std::string last;
  for (std::size_t i = 0; i < rep.rows.size();) {
    const auto& r0 = rep.rows[i];
    std::printf("%-9s %5g |", r0.strategy.c_str(), r0.sigma);
    std::size_t j = i;
    for (; j < rep.rows.size() && rep.rows[j].strategy == r0.strategy && rep.rows[j].sigma == r0.sigma; ++j)
      std::printf(" %5.3f", rep.rows[j].f1_mean);
    std::printf("   (u %.3f, b*d %.4f at K=%d)\n", rep.rows[j - 1].uncertainty_mean,
                rep.rows[j - 1].conflict_mean, rep.rows[j - 1].k);
    i = j;
  }
  if (rep.experiment == syn::Experiment::kGrid) return;
  // Paired differences of every other strategy against the thesis's rule.
  std::vector<std::string> names;
  std::vector<double> sigmas;
  for (const auto& r : rep.rows) {
    if (std::find(names.begin(), names.end(), r.strategy) == names.end()) names.push_back(r.strategy);
    if (std::find(sigmas.begin(), sigmas.end(), r.sigma) == sigmas.end()) sigmas.push_back(r.sigma);
  }
  bool header = false;
  for (const auto& name : names) {
    if (name == "paper") continue;
    for (double s : sigmas)
      for (int k : {8, 15}) {
        const syn::Row* a = syn::FindRow(rep, name, s, k);
        const syn::Row* b = syn::FindRow(rep, "paper", s, k);
        if (!a || !b) continue;
        auto p = syn::PairedDifference(*a, *b);
        if (!p) continue;
        if (!header) {
          std::printf("paired F1 difference against paper (mean +- standard error, same ground truths)\n");
          header = true;
        }
        std::printf("  %-9s sigma %-4g K %2d: %+.4f +- %.4f  (%.1f SE)\n", name.c_str(), s, k, p->mean,
                    p->se, p->se > 0 ? p->mean / p->se : 0.0);
      }
    // Pooled over σ: per run, the mean over σ of the paired differences.
    for (int k : {8, 15}) {
      syn::Row pa, pb;
      bool complete = true;
      for (double s : sigmas) {
        const syn::Row* a = syn::FindRow(rep, name, s, k);
        const syn::Row* b = syn::FindRow(rep, "paper", s, k);
        if (!a || !b) { complete = false; break; }
        if (pa.f1.empty()) { pa.f1.assign(a->f1.size(), 0.0); pb.f1.assign(b->f1.size(), 0.0); }
        for (std::size_t r = 0; r < a->f1.size(); ++r) {
          pa.f1[r] += a->f1[r] / static_cast<double>(sigmas.size());
          pb.f1[r] += b->f1[r] / static_cast<double>(sigmas.size());
        }
      }
      if (!complete || pa.f1.empty()) continue;
      auto p = syn::PairedDifference(pa, pb);
      if (!p) continue;
      std::printf("  %-9s all sigma K %2d: %+.4f +- %.4f  (%.1f SE)\n", name.c_str(), k, p->mean, p->se,
                  p->se > 0 ? p->mean / p->se : 0.0);
    }
  }
}

}  // namespace

int EvalSynthetic(int argc, char** argv) {
  std::string exp_name, out_dir;
  std::vector<std::string> sigma_args, strategy_args, k_args;
  long runs = 400, seed = 1, threads = 0;
  double eta = 1.0, alpha = -1, power = -1, gamma = -1, btop = -1;
  double fmix = -1, fcov = -1;
  long fcand = -1, fsamples = -1;
  bool quiet = false, pointwise = false;
  cli::Parser p("afford eval synthetic",
                "The synthetic evidence-fusion experiments of thesis 7.1 (SPEC 8): random convex\n"
                "ground truths (Algorithm 2), observations spread by a kernel and fused with\n"
                "Dempster's rule, scored by macro F1 of b >= d. Writes OUT/<exp>.csv and OUT/<exp>.svg.");
  p.Option("--exp", "grid|active|orientation",
           "grid: equidistant observations on positions; active: selected observations on "
           "positions; orientation: selected observations on orientations",
           &exp_name, true)
      .Repeated("--sigma", "S", "kernel width(s), repeatable or comma list (default grid: "
                "0.05,0.1,0.2,0.3,0.4,0.6,0.8; active/orientation: 0.1,0.2,0.3,0.5)", &sigma_args)
      .Repeated("--k", "K", "numbers of observations to report, repeatable or comma list "
                "(default grid: 1,4,16,...,100; active/orientation: 1..15)", &k_args)
      .Integer("--runs", "N", "random ground truths per configuration (default 400)", &runs)
      .Integer("--seed", "S", "seed; each run is seeded from (seed, run) (default 1)", &seed)
      .Repeated("--strategy", "NAME", "paper|boundary|spread, repeatable or comma list (default all; "
                "active/orientation only)", &strategy_args)
      .Number("--eta", "E", "observation certainty in [0, 1] (default 1)", &eta)
      .Number("--boundary-alpha", "A", "boundary strategy: exploration weight (default 0.1)", &alpha)
      .Number("--boundary-power", "P", "boundary strategy: uncertainty exponent (default 1)", &power)
      .Number("--boundary-gamma", "G", "boundary strategy: ambiguity exponent (default 2)", &gamma)
      .Number("--boundary-top", "F", "boundary strategy: draw among this top fraction (default 0: argmax)", &btop)
      .Flag("--boundary-pointwise", "boundary strategy: do not pass the kernel width sigma to the "
            "selection (plain pointwise S, the strategy before the kernel footprint)", &pointwise)
      .Number("--footprint-mix", "L", "boundary strategy: weight of the kernel footprint G in "
              "S^(1-L)*G^L (default 1)", &fmix)
      .Integer("--footprint-candidates", "C", "boundary strategy: candidates (best by S) "
               "scored by the footprint (default 64)", &fcand)
      .Integer("--footprint-samples", "M", "boundary strategy: subsample size for the "
               "footprint sums (default 2048)", &fsamples)
      .Number("--footprint-min-coverage", "F", "boundary strategy: use the footprint only when "
              "one kernel covers at least this fraction of the candidates (default 0.05)", &fcov)
      .Integer("--threads", "T", "worker threads (default: OpenMP's)", &threads)
      .Flag("--quiet", "no progress on stderr", &quiet)
      .Option("--out", "DIR", "output directory (created if missing)", &out_dir, true);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);

  syn::Options o;
  auto e = syn::ExperimentFromString(exp_name);
  if (!e) return cli::Fail("eval synthetic: unknown experiment '" + exp_name +
                           "' (expected grid, active or orientation)");
  o.experiment = *e;
  std::string bad;
  if (!ParseNumbers(sigma_args, &o.sigmas, &bad))
    return cli::Fail("eval synthetic: --sigma expects numbers, got '" + bad + "'");
  std::vector<double> kd;
  if (!ParseNumbers(k_args, &kd, &bad))
    return cli::Fail("eval synthetic: --k expects integers, got '" + bad + "'");
  for (double k : kd) {
    if (k != std::floor(k) || k < 1 || k > 10000)
      return cli::Fail("eval synthetic: --k expects integers in [1, 10000], got " + std::to_string(k));
    o.ks.push_back(static_cast<int>(k));
  }
  for (const std::string& s : strategy_args) {
    std::stringstream ss(s);
    std::string tok;
    while (std::getline(ss, tok, ',')) {
      auto st = selection::StrategyFromString(tok);
      if (!st) return cli::Fail("eval synthetic: unknown strategy '" + tok +
                                "' (expected paper, boundary or spread)");
      o.strategies.push_back(*st);
    }
  }
  if (runs < 1 || runs > 1000000) return cli::Fail("eval synthetic: --runs must be in [1, 1000000], got " + std::to_string(runs));
  if (threads < 0 || threads > 1024) return cli::Fail("eval synthetic: --threads must be in [0, 1024]");
  o.runs = static_cast<int>(runs);
  o.seed = static_cast<std::uint64_t>(seed);
  o.eta = eta;
  o.threads = static_cast<int>(threads);
  if (alpha >= -0.5) o.selection.boundary_alpha = alpha;
  if (power >= -0.5) o.selection.boundary_power = power;
  if (gamma >= -0.5) o.selection.boundary_gamma = gamma;
  if (btop >= -0.5) o.selection.boundary_top_fraction = btop;
  o.kernel_aware_selection = !pointwise;
  if (fmix >= -0.5) o.selection.footprint_mix = fmix;
  if (fcov >= -0.5) o.selection.footprint_min_coverage = fcov;
  if (fcand >= 0) {
    if (fcand < 1 || fcand > 100000000)
      return cli::Fail("eval synthetic: --footprint-candidates must be in [1, 1e8]");
    o.selection.footprint_candidates = static_cast<int>(fcand);
  }
  if (fsamples >= 0) {
    if (fsamples < 1 || fsamples > 100000000)
      return cli::Fail("eval synthetic: --footprint-samples must be in [1, 1e8]");
    o.selection.footprint_samples = static_cast<int>(fsamples);
  }
  if (Status s = o.Validate(); !s) return cli::Fail("eval synthetic: " + s.message());

  // The output directory must exist (or be creatable) and be writable before
  // minutes of computation start.
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir))
    return cli::Fail("eval synthetic: cannot create output directory " + out_dir);
  const std::string base = std::string(syn::ToString(o.experiment));
  const fs::path csv = fs::path(out_dir) / (base + ".csv");
  const fs::path svg = fs::path(out_dir) / (base + ".svg");
  {
    std::ofstream probe(csv, std::ios::app);
    if (!probe) return cli::Fail("eval synthetic: cannot write " + csv.string());
  }

  const bool tty = isatty(2);
  int last_reported = -1;
  if (!quiet)
    o.progress = [&](int done, int total) {
      const int pct = done * 100 / total;
      if (tty) {
        std::fprintf(stderr, "\r[%s] %d/%d runs", base.c_str(), done, total);
        if (done == total) std::fprintf(stderr, "\n");
      } else if (pct / 10 != last_reported / 10 || done == total) {
        std::fprintf(stderr, "[%s] %d/%d runs\n", base.c_str(), done, total);
      }
      last_reported = pct;
    };
  auto rep = syn::RunExperiment(o);
  if (!rep) return cli::Fail("eval synthetic: " + rep.message());
  if (Status s = WriteFile(csv, syn::ToCsv(*rep)); !s) return cli::Fail("eval synthetic: " + s.message());
  if (Status s = WriteFile(svg, syn::ToSvg(*rep)); !s) return cli::Fail("eval synthetic: " + s.message());
  PrintTable(*rep);
  std::printf("wrote %s and %s (%.1f s", csv.c_str(), svg.c_str(), rep->seconds);
  if (rep->total_conflicts) std::printf(", %zu total-conflict samples kept", rep->total_conflicts);
  std::printf(")\n");
  return 0;
}

}  // namespace afford::cmd
