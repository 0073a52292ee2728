#pragma once
// One evaluation of a tuning problem (docs/config.md): the parameters are written into
// every scenario, the scenarios run in parallel (one simulator per thread), and the cost and
// the constraints come back, with their gradients when asked.
//
// Cost: the plain sum over scenarios and terms of weight x metric, the metrics being those of
// summary.json (trapezoid on the output grid). With gradients the scenarios run with CVODES
// forward sensitivities (tuning/internal/sensitivity.h); otherwise the plain Simulator.
// With a `campaign:` block (RobustSettings) each scenario runs on its K sample configs (scenarios
// x samples run in parallel): the scenario's cost is the mean, or the q-quantile (type 7, linear
// between order statistics, as campaign Quantile), over the samples of the cost above, each
// sample with `normalize` dividing by its own terms at the base gains (with noise seeds, their
// mean over its seeds). The gradient of the mean
// is the mean of the per-sample gradients; that of the quantile is the gradient of the sample(s)
// at the quantile: (1 - f) g_(i) + f g_(i+1) for the order statistics i, i + 1 it interpolates
// with weight f (exact wherever the samples' order does not change; f = 0 when q (K - 1) is
// whole, so the gradient of the one sample at the quantile). The maxima below are taken over
// every sample, so a hard constraint holds on every sample. A failed sample is a failed run.
// A scenario (or a sample) that fails or diverges costs kFailurePenalty x (2 - reached/duration) in
// place of its terms: large, finite, and smaller the longer the run survived.
// With noise_seeds K (problem.h) every sample runs on the scenario's K seeds, the same for every
// candidate (common random numbers, so the cost is a deterministic function of the parameters
// whatever the order or thread count): a sample's cost is the mean over its seeds (its gradient
// the mean of theirs), and every maximum below is over every seed too. Scenarios x samples x
// seeds run in parallel.
//
// Constraints, each as an exact value (checked after the solve) and a smooth value the
// optimizer holds (smooth maxima bound the exact ones from above, tuning/internal/smooth_max.h):
//   max_linear_velocity   max over scenarios and samples of |v_r|, |v|    <= limit
//   max_angular_velocity  ... |w_r|, |w|                                  <= limit
//   max_torque            ... |tau_l|, |tau_r|                            <= limit
//   disturbance_margin4/5 as deployed, min over the runs of min(rho4 k4 min(B4, D4), the
//                         wheels' authority) (SMC: rho4 C4) (analysis/deployed.h)
//                         > (1 + r) delta4, r verify's bisection resolution (MarginSearch, 1 %)
//   control_period4/5     every run at its control period h (sample_time; a continuous run
//                         deploys sampled at it): min of max_dynamic / h, max_dynamic = A4 / (rho4
//                         k4 max(B4, D4)) (SMC: 2 phi4 / (rho4 C4))       >  period_safety_factor
//   steady_tracking       with a disturbance bound (tracking not skipped): max over the runs,
//                         the bound's corners and the last quarter of the closed-form steady
//                         position error / the run's tracking_tolerance
//                         (analysis/steady_tracking.h)                  <= 1
//                         (the optimizer holds it <= verification.steady_tracking_share)
//   (docs/theory.md 4.3) each condition        its slack (tuning/conditions.h)                 >  0

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "biotrack/sim/output.h"
#include "biotrack/tuning/problem.h"

namespace biotrack::tuning {

inline constexpr double kFailurePenalty = 1e6;
/// The optimizer's tolerance on the scaled smooth constraints (NLopt's constraint tolerance): a
/// point with every Scaled() <= this is smooth-feasible. Exact feasibility is unaffected (the
/// smooth maxima exceed the exact ones by far more, and margins keep their 1e-6 slack).
inline constexpr double kConstraintTolerance = 1e-8;

struct ConstraintValue {
  std::string name;
  double value = 0;  ///< exact
  double limit = 0;
  bool upper = true;  ///< value <= limit; else value > limit
  double smooth = 0;  ///< what the optimizer constrains (>= value for maxima)
  std::vector<double> smooth_gradient;
  bool satisfied() const { return upper ? value <= limit : value > limit; }
  /// In the value's units; 0 when satisfied.
  double violation() const;
  /// The optimizer's form g <= 0, scaled by the limit: (smooth - limit)/limit for maxima.
  double Scaled() const;
  double ScaleFactor() const;
};

struct ScenarioOutcome {
  RunStatus status = RunStatus::kOk;
  std::string message;
  /// Seed 0's (the config as `simulate` runs it); with a campaign, of the sample of largest cost
  Metrics metrics;
  double cost = 0;
  std::vector<double> sample_costs;  ///< with a campaign: each sample's cost, by sample
  /// With noise_seeds K > 1: the scenario's cost on each seed alone (the statistic over the
  /// samples on that seed), by seed; their mean is `cost` (with statistic: mean).
  std::vector<double> seed_costs;
};

struct Evaluation {
  std::vector<double> x;
  bool has_gradient = false;
  double cost = 0;
  std::vector<double> gradient;  ///< dJ/dx_j when has_gradient
  std::vector<ConstraintValue> constraints;
  std::vector<ScenarioOutcome> scenarios;
  bool all_ok = true;
  /// Every exact constraint holds and every scenario ran to the end.
  bool feasible = false;
  /// Every smooth constraint holds (with the optimizer's margin, to kConstraintTolerance) and
  /// every scenario ran.
  bool smooth_feasible = false;
  double max_violation = 0;  ///< largest scaled violation of the smooth constraints
  double seconds = 0;
};

/// Whether `p` carries control_period4/5 (the check not skipped: every run, continuous ones at
/// the period they deploy at).
bool HasPeriodConstraints(const TuningProblem& p);
/// Whether `p` carries steady_tracking (a disturbance bound, neither tracking nor
/// steady_tracking skipped).
bool HasSteadyTracking(const TuningProblem& p);
/// The names of the constraints an evaluation of `p` carries, in their order.
std::vector<std::string> ConstraintNames(const TuningProblem& p);

/// What an evaluation asks of a RunDispatcher: every run (scenario x sample x seed, in that
/// order) of the problem at x, plain or with sensitivities.
struct RunBatch {
  std::vector<double> x;
  bool gradient = false;
  size_t num_runs = 0;
  /// 0: the problem's own runs; n > 0: those of WithFreshSeeds(problem, n) (the re-score).
  int fresh_seeds = 0;
  std::string problem_hash;  ///< TuningProblem::hash, for the other side to check
};
/// Makes an evaluation's runs somewhere else (Python's `tune(client=)`: tasks on a dask
/// cluster). It returns records of Evaluator::Runs, each made by an Evaluator of the same problem
/// (and fresh_seeds) over a range of runs, the ranges covering every run once, in any order and
/// any split: the evaluation is then bit for bit the one made here. A record of another problem,
/// build, point or run count, or a run missing or given twice, is an InputError. An exception it
/// throws propagates out of Evaluate.
using RunDispatcher = std::function<std::vector<std::string>(const RunBatch&)>;

class Evaluator {
 public:
  /// threads <= 0: min(scenarios, hardware threads).
  /// Keeps its own copy of `problem` (a temporary may be passed). With `dispatch`, every run is
  /// made through it (and Runs here uses one thread).
  explicit Evaluator(const TuningProblem& problem, int threads = 0, RunDispatcher dispatch = {});
  ~Evaluator();
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  /// InputError when a gradient is asked of a sampled-mode problem. With objective.normalize
  /// the first call also scores the base gains (ScoreBaseGains), unless that was done.
  Evaluation Evaluate(const std::vector<double>& x, bool gradient);
  const TuningProblem& problem() const { return problem_; }
  int threads() const;
  /// objective.normalize's runs at the base gains, now (once; nothing without normalize): what
  /// would stop every evaluation is then found before the first. An exception leaves them to do.
  void ScoreBaseGains();
  /// Runs in one evaluation: scenarios x samples x seeds.
  size_t num_runs() const;
  /// Runs [first, last) of the evaluation at x, made here (on threads()), as a record for
  /// another Evaluator's RunDispatcher: exact (binary), for the same build on the same kind of
  /// machine. InputError for a range outside [0, num_runs()] or a user error in a run (an
  /// unreadable CSV).
  std::string Runs(const std::vector<double>& x, bool gradient, size_t first, size_t last);
  /// An evaluator of WithFreshSeeds(problem(), seeds) (the re-score), with this one's threads
  /// and dispatcher (its batches say fresh_seeds = seeds).
  std::unique_ptr<Evaluator> FreshSeeds(int seeds) const;

 private:
  struct Impl;
  const TuningProblem problem_;  // a copy: the scenarios' configs the runs point into
  std::unique_ptr<Impl> impl_;
};

}  // namespace biotrack::tuning
