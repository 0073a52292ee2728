#pragma once
// The search of docs/config.md on NLopt (kept out of this header): gains and filter parameters,
// in a unit box (log x for a log-scale parameter); after it the result is verified and, on a
// noisy problem, re-scored on fresh seeds.
//
// `algorithm: auto`: a global phase, GN_ISRES (stochastic ranking evolution, which handles the
// inequality constraints itself) on global_fraction of the evaluations, seeded by
// optimizer.seed; then gradient-based local phases, LD_SLSQP on the CVODES sensitivities, from
// the global phase's best point and from the base gains (an equal share of the remaining
// evaluations each), and a final polish of the best point. Any NLopt
// algorithm may be named instead; one without constraint support is wrapped in AUGLAG.
// The search runs in the unit box (each gain scaled by its bounds).
//
// The result must pass the final phase, `biotrack verify`'s checks at the problem's bound
// (tuning/result_check.h): the cheapest feasible evaluations are verified in order of cost and
// the first that passes is the result; when none does, the best one is returned, unverified
// (TuneResult::verification says why), and the command exits 2.
//
// Deterministic for a seed: the same problem and seed give the same sequence of evaluations.
// Every evaluation is kept (parameters -> results) in the checkpoint; `resume` reruns the search
// from the start answering from that record until it runs out, so a resumed run ends exactly
// where an uninterrupted one would (when the budget is the evaluation count; a max_time cut
// depends on the machine's speed and is not reproducible). A search an exception stops (one of
// on_progress, of the runs' dispatcher, a run's user error) writes its checkpoint first.

#include <functional>
#include <string>
#include <vector>

#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/result_check.h"

namespace biotrack::tuning {

struct TuneProgress {
  long evaluations = 0;
  long max_evaluations = 0;
  double best_cost = 0;
  double violation = 0;  ///< the best point's largest scaled constraint violation
  bool feasible = false;
  double elapsed = 0, remaining = 0;  ///< [s]
  std::string phase;
};

struct TuneOptions {
  std::string checkpoint_path;  ///< empty: no checkpoint
  bool resume = false;          ///< answer from checkpoint_path's record first
  /// Testing aid: stop (as if killed) after this many evaluations not answered from the record.
  long stop_after = -1;
  std::function<void(const TuneProgress&)> on_progress;
  double progress_interval = 0.5;    ///< [s]
  double checkpoint_interval = 2.0;  ///< [s]
};

struct HistoryEntry {
  std::string phase;
  bool cached = false;  ///< answered from the checkpoint
  Evaluation evaluation;
};

/// How the search ended (tuning.json's stop_reason, the command's "stop:"). Each phase's own
/// ending (NLopt's maxeval, ftol, ...) is in TuneResult::phases.
enum class TuningStop {
  kConverged,       ///< every phase ended on its own tolerance or budget
  kMaxEvaluations,  ///< optimizer.max_evaluations reached
  kMaxTime,         ///< optimizer.max_time reached
  kInterrupted,     ///< stopped on request (stop_after): the checkpoint continues it
};
/// "converged", "max_evaluations", "max_time" or "interrupted".
const char* TuningStopName(TuningStop s);

struct TuneResult {
  std::vector<double> x_initial, x_best;
  Evaluation initial;  ///< at the base gains
  Evaluation final;    ///< the result, re-simulated by the plain simulator
  /// The final phase (tuning/result_check.h): the result is the cheapest feasible evaluation
  /// that passes it (up to kMaxVerifiedCandidates distinct ones are tried, in order of cost).
  ResultVerification verification;
  /// The result re-scored on problem.rescore_seeds fresh seeds (WithFreshSeeds), when a
  /// scenario is noisy: its cost there against `final`'s on the tuning seeds (SeedSpread).
  bool rescored = false;
  Evaluation rescore;
  std::vector<HistoryEntry> history;
  long evaluations = 0, gradient_evaluations = 0, cached_evaluations = 0;
  double seconds = 0;
  std::vector<std::string> phases;  ///< e.g. "global GN_ISRES: 480 evaluations, stop: maxeval"
  TuningStop stop = TuningStop::kConverged;
  bool interrupted = false;  ///< stopped by stop_after (stop is kInterrupted)
  /// The result holds every constraint, ran every scenario and passed the final phase.
  bool Feasible() const { return final.feasible && verification.pass; }
};

/// The spread over noise seeds of an evaluation's cost: per scenario its per-seed costs
/// (ScenarioOutcome::seed_costs; its one cost with a single seed), their mean, sample standard
/// deviation and standard error sd / sqrt(K). The total's: when every scenario has the same
/// K > 1, the standard deviation of the per-seed totals (scenarios share their seeds' streams,
/// so their noise is correlated) and sd / sqrt(K); otherwise sqrt(sum sd^2) and sqrt(sum se^2).
struct SeedSpread {
  struct Scenario {
    std::vector<double> costs;
    double mean = 0, sd = 0, standard_error = 0;
  };
  std::vector<Scenario> scenarios;
  double cost = 0, sd = 0, standard_error = 0;
};
SeedSpread SpreadOf(const Evaluation& e);
/// Whether the result's cost on fresh seeds agrees with its tuning seeds': within
/// kSeedAgreement combined standard errors, sqrt(se_tuning^2 + se_fresh^2). A scenario tuned on
/// one seed has no spread of its own: the fresh seeds' standard deviation stands in for it (so
/// with one tuning seed everywhere, se_tuning = the fresh per-seed total's sd).
inline constexpr double kSeedAgreement = 2.0;
double TuningStandardError(const SeedSpread& tuning, const SeedSpread& fresh);
bool SeedsAgree(const SeedSpread& tuning, const SeedSpread& fresh);

/// Candidates the final phase verifies at most, cheapest first, each at least
/// kCandidateSpacing apart in the unit box (a local search leaves many near-copies of a point).
inline constexpr int kMaxVerifiedCandidates = 8;
inline constexpr double kCandidateSpacing = 0.02;

/// Throws InputError (before any evaluation) when no gains can pass the final phase
/// (CheckBoundWithinAuthority).
TuneResult Tune(Evaluator& evaluator, const TuneOptions& options);

/// The checkpoint's record of evaluations, as JSON text (for tests and tools).
std::string CheckpointJson(const TuningProblem& p, const std::vector<HistoryEntry>& history);

}  // namespace biotrack::tuning
