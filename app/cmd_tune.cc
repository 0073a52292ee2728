// biotrack tune PROBLEM --out DIR [--resume]: the gain search of docs/config.md. Writes
// DIR/tuned.yaml, DIR/tuning.json, DIR/history.csv and DIR/checkpoint.json (as it goes), every
// one through WriteFileAtomically; prints progress and a final table.

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "biotrack/core/error.h"
#include "biotrack/tuning/problem.h"
#include "biotrack/tuning/report.h"
#include "biotrack/tuning/tuner.h"
#include "biotrack/workflows/tune.h"
#include "common.h"
#include "count_option.h"

namespace biotrack::app {

namespace {
struct TuneArgs {
  std::string problem;
  bool resume = false;
  long stop_after = -1;
  int threads = 0;
  CommonOptions common;
};

void PrintProgress(const tuning::TuneProgress& pr, bool terminal) {
  if (terminal) {
    std::fprintf(stderr,
                 "\r  %-34.34s eval %5ld/%-5ld  best %-11.5g %s viol %-9.3g  %5.1f s  ~%5.1f s "
                 "left ",
                 pr.phase.c_str(), pr.evaluations, pr.max_evaluations, pr.best_cost,
                 pr.feasible ? "feasible  " : "infeasible", pr.violation, pr.elapsed, pr.remaining);
    std::fflush(stderr);
  } else {
    const nlohmann::json j = {
        {"evaluations", pr.evaluations}, {"max_evaluations", pr.max_evaluations},
        {"best_cost", pr.best_cost},     {"feasible", pr.feasible},
        {"violation", pr.violation},     {"elapsed", pr.elapsed},
        {"remaining", pr.remaining},     {"phase", pr.phase}};
    std::fprintf(stderr, "%s\n", j.dump().c_str());  // stdout keeps only the summary
    std::fflush(stderr);
  }
}
}  // namespace

void RegisterTune(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* sub = root.add_subcommand(
      "tune",
      "Search the controller gains of a tuning problem with NLopt (global phase, then "
      "gradient-based local phases on CVODES sensitivities) under hard constraints, then verify "
      "the result as `biotrack verify` does at the problem's disturbance bound (the cheapest "
      "feasible candidate that passes is the result); writes tuned.yaml, tuning.json, "
      "history.csv, checkpoint.json and verify.json into --out.");
  sub->add_option("problem", args->problem, "Tuning problem (YAML); see configs/tune/")->required();
  sub->add_flag("--resume", args->resume,
                "Continue a killed run from --out's checkpoint.json; ends where an "
                "uninterrupted run with the same seed would");
  AddThreadsOption(sub, &args->threads);
  sub->add_option("--stop-after", args->stop_after,
                  "Testing aid: stop after this many new evaluations as if killed (the "
                  "checkpoint stays; continue with --resume)")
      ->check(CountValidator());
  AddCommonOptions(sub, &args->common);
  sub->footer(
      "Example:\n  biotrack tune configs/tune/paper.yaml --out runs/tune\n"
      "  biotrack simulate runs/tune/tuned.yaml --out runs/tuned\n"
      "Progress goes to stderr: a refreshed line on a terminal, one JSON object per line "
      "otherwise; stdout carries only the final table.\n"
      "Exit codes: 0 ok, 1 bad problem (or a bound no gains can hold), 2 the tuned gains "
      "violate a hard constraint or fail the verification, 3 the search stopped without a "
      "result.");
  commands->push_back(
      {sub, [args]() {
         std::vector<Override> ov;
         for (const auto& s : args->common.sets) ov.push_back(ParseOverride(s));
         tuning::TuningProblem p = tuning::LoadTuningProblem(args->problem, ov);
         if (args->common.seed) p.optimizer.seed = *args->common.seed;
         const std::string dir = args->common.OutDir("tune");
         workflows::TuneFolderOptions o;
         o.out = dir;
         o.threads = ResolveThreads(args->threads);
         o.tune.resume = args->resume;
         o.tune.stop_after = args->stop_after;
         const bool terminal = isatty(STDERR_FILENO);
         if (!args->common.quiet())
           o.tune.on_progress = [terminal](const tuning::TuneProgress& pr) {
             PrintProgress(pr, terminal);
           };
         if (!args->common.quiet() && p.optimizer.algorithm == "auto" && !p.continuous())
           std::fprintf(stderr,
                        "optimizer auto: %sLN_COBYLA (derivative-free): a scenario runs the "
                        "sampled loop, and the gradients (CVODES sensitivities) are of the "
                        "continuous loop only\n",
                        p.optimizer.global_fraction > 0 ? "GN_ISRES, then " : "");
         const tuning::TuneResult r = workflows::TuneToFolder(p, o);
         if (terminal && !args->common.quiet()) std::fprintf(stderr, "\n");
         if (r.interrupted) {
           std::fprintf(
               stderr,
               "stopped after %ld evaluations (--stop-after); %s/checkpoint.json holds them: "
               "continue with --resume\n",
               r.evaluations, dir.c_str());
           return kExitNumericalFailure;
         }
         if (!args->common.quiet()) {
           std::printf("%s", tuning::SummaryTable(p, r).c_str());
           std::printf("%s", tuning::BoundReport(p, r.x_best).c_str());
           std::printf(
               "%ld evaluations (%ld with gradients, %ld from the checkpoint) in %.1f s; "
               "stop: %s\n",
               r.evaluations, r.gradient_evaluations, r.cached_evaluations, r.seconds,
               tuning::TuningStopName(r.stop));
           for (const std::string& ph : r.phases) std::printf("  %s\n", ph.c_str());
           if (r.rescored &&
               !tuning::SeedsAgree(tuning::SpreadOf(r.final), tuning::SpreadOf(r.rescore)))
             std::printf(
                 "note: the result scores differently on fresh seeds than on its tuning seeds "
                 "(tuning.json noise_seeds): the search may have fit their noise; raise "
                 "noise_seeds\n");
           std::printf("wrote %s/{tuned.yaml,tuning.json,history.csv,checkpoint.json%s}\n",
                       dir.c_str(), r.verification.config_verified ? ",verify.json" : "");
         }
         return r.Feasible() ? kExitOk : kExitVerificationFailed;
       }});
}

}  // namespace biotrack::app
