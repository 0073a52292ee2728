#pragma once
// Closed-loop simulation of a config (spec "two ways to run"; the README).
//
//  - continuous: the nine-state loop of sim/closed_loop.h on CVODES with error control,
//    restarted at every breakpoint of the reference and the disturbance, output on the
//    sample grid;
//  - sampled: the deployed controller (runtime/controller.h, the code libbiotrack_runtime
//    runs on a robot) every sample_time on what it is given (the true state, or with an
//    `estimation` block noisy measurements its filters estimate from), the torque held, the
//    plant integrated between samples. With estimation, e1..e5 and the metrics are the true
//    errors (the plant's state against the reference and the commanded v_r, omega_r) and
//    e1_hat..e5_hat, metrics_perceived the errors the controller acted on (its estimates).
//
// A run that blows up ends with a status (sim/run_status.h), never an exception: ok, diverged (a
// state left simulation.divergence_threshold or became non-finite, or in sampled mode after the
// first sample the controller's measurement range), integrator_failed (CVODES
// gave up) or controller_refused (the sampled controller refused a sample); `message` says why.
// Bad configs are rejected earlier, by the config loader.

#include <functional>
#include <memory>
#include <string>

#include "biotrack/config/config.h"
#include "biotrack/sim/output.h"
#include "biotrack/sim/run_status.h"

namespace biotrack {

struct SolverStats {
  long rhs_evaluations = 0;
  long steps = 0;
  double wall_seconds = 0;  ///< the integration's own time
};

struct SimulationResult {
  RunStatus status = RunStatus::kOk;
  std::string message;
  double end_time = 0;  ///< last output time reached
  Trajectory trajectory;
  Metrics metrics;  ///< of the true errors (e1..e5), with or without estimation
  /// With estimation: ISE, IAE and final value of the errors the controller perceived, from
  /// its filters' estimates (e1_hat..e3_hat); zero without.
  ErrorMetrics metrics_perceived;
  EstimationRmse rmse;         ///< when estimation is on
  long velocity_switches = 0;  ///< samples on which the velocity filter used its fixed boundary
  long pose_switches = 0;
  SolverStats solver;
  bool ok() const { return status == RunStatus::kOk; }
};

struct RunOptions {
  bool record_trajectory = true;  ///< false keeps only the metrics (for searches)
  /// Called with every output row, in time order, whether or not the table is kept: a search
  /// that needs a few columns of every row (the tuner's smooth maxima) reads them here instead
  /// of keeping the table.
  std::function<void(const OutputRow&)> on_row;
};
/// Options that keep only the metrics.
inline RunOptions NoTrajectory() {
  RunOptions o;
  o.record_trajectory = false;
  return o;
}

/// Reusable simulator: holds the integrator memory between runs, so repeated runs (a search, a
/// campaign) allocate nothing per run beyond the output table. Not thread-safe: one per thread.
class Simulator {
 public:
  Simulator();
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;
  /// `config` must have passed ValidateSimConfig. Throws InputError only for inputs the config
  /// names but the loader cannot check (an unreadable reference CSV).
  SimulationResult Run(const SimConfig& config, const RunOptions& options = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One run with a fresh Simulator.
SimulationResult Simulate(const SimConfig& config, const RunOptions& options = {});

}  // namespace biotrack
