#pragma once
// The one driver of a continuous run over its output grid, for the plain simulator and the
// tuner's sensitivity runs alike (they differ in the stepper, not in the rules): integrate to
// every output time, stopping at each breakpoint of the reference and the disturbance and
// restarting there with fresh history; record at t = 0 and at each output time reached; end on
// an integrator failure or when a state diverges (StateDiverged, the one divergence rule).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "biotrack/config/config.h"
#include "biotrack/sim/closed_loop.h"
#include "biotrack/sim/internal/time_grid.h"
#include "biotrack/sim/run_status.h"

namespace biotrack {

/// What a stepper's Advance reports.
enum class StepOutcome { kOk, kStoppedByRhs, kFailed };

/// Runs `stepper` over the output grid of `sc` with `breaks` (sorted, within the run). The stepper
/// provides
///   StepOutcome Advance(double t_out);  integrate to t_out (or the stop time), updating `y`
///   void Restart(double t0);            fresh history at t0 from the current `y`
///   void SetStopTime(double t);         never step past t
///   double Time() const;                where a failed Advance stopped
///   std::string Error() const;          why it failed
///   long Steps() const;                 integrator steps taken in this run so far
///   std::string LastSteps() const;      what limited the last steps (DescribeLastSteps)
///   void SetStepLimit(long n);          the next Advance takes at most n steps
/// `y` (num_states values) is the loop state the stepper keeps current; `record(t)` is called at
/// t = 0 and at every output time reached. On failure `*status` and `*message` say how it ended.
template <class Stepper, class Record>
void DriveContinuousRun(const SimulationConfig& sc, const std::vector<double>& breaks,
                        const double* y, int num_states, Stepper& stepper, Record&& record,
                        RunStatus* status, std::string* message) {
  const long n = OutputCount(sc);
  size_t next_break = 0;
  double t_now = 0.0;
  stepper.Restart(0.0);
  double seg_end = next_break < breaks.size() ? breaks[next_break] : sc.duration;
  stepper.SetStopTime(seg_end);
  record(0.0);
  const double eps = 1e-9 * sc.sample_time;
  // The step budget: a loop this stiff, or one whose right-hand side switches at every step,
  // would take minutes (a plant mass of 1e-9 kg: 1.2 M steps per simulated second, 13 s for 7 s
  // of the paper circle). It is checked at every output time and also bounds each Advance, so
  // that one output interval cannot run on (and .inf really never stops a run).
  const double rate = MaxStepsPerSecond(sc);
  auto budget = [&](double t, size_t restarts) {
    return rate * std::max(t, 1.0) + kStepsPerRestart * static_cast<double>(restarts);
  };
  double reachable = 0;  // the step count the current Advance may reach
  auto advance = [&](double target, double t_budget, size_t restarts) {
    reachable = budget(t_budget, restarts);
    const double left = reachable - static_cast<double>(stepper.Steps());
    stepper.SetStepLimit(static_cast<long>(std::min(std::max(std::floor(left) + 1.0, 1.0), 1e15)));
    return stepper.Advance(target);
  };
  for (long k = 1; k <= n; ++k) {
    double tk = OutputTime(sc, k, n);
    StepOutcome st = StepOutcome::kOk;
    while (tk > seg_end + eps) {  // cross a breakpoint: stop there, restart with fresh history
      // Bounded as loosely as the check at tk after every crossing of this interval.
      if (seg_end > t_now) st = advance(seg_end, tk, breaks.size());
      if (st != StepOutcome::kOk) break;
      t_now = seg_end;
      stepper.Restart(t_now);
      ++next_break;
      seg_end = next_break < breaks.size() ? breaks[next_break] : sc.duration;
      stepper.SetStopTime(seg_end);
    }
    if (std::abs(tk - seg_end) <= eps) tk = seg_end;
    if (st == StepOutcome::kOk) st = advance(tk, tk, next_break);
    if (st == StepOutcome::kFailed && static_cast<double>(stepper.Steps()) > reachable) {
      *status = RunStatus::kIntegratorFailed;
      *message = StepBudgetMessage(stepper.Time(), stepper.Steps(), rate, stepper.LastSteps());
      return;
    }
    if (st != StepOutcome::kOk) {
      const bool blown = StateDiverged(y, num_states, sc.divergence_threshold);
      *status = blown || st == StepOutcome::kStoppedByRhs ? RunStatus::kDiverged
                                                          : RunStatus::kIntegratorFailed;
      const std::string last = stepper.LastSteps();
      *message = "at t = " + std::to_string(stepper.Time()) + " s: " + stepper.Error() +
                 (last.empty() ? std::string() : "; " + last);
      return;
    }
    t_now = tk;
    record(tk);
    if (StateDiverged(y, num_states, sc.divergence_threshold)) {
      *status = RunStatus::kDiverged;
      *message = DivergenceMessage(tk, sc.divergence_threshold);
      return;
    }
    const long steps = stepper.Steps();
    if (static_cast<double>(steps) > budget(tk, next_break)) {
      *status = RunStatus::kIntegratorFailed;
      *message = StepBudgetMessage(tk, steps, rate, stepper.LastSteps());
      return;
    }
  }
}

}  // namespace biotrack
