#pragma once
// Closed-loop simulation of a config (spec "two ways to run"; the README).
//
//  - continuous: the nine-state loop of sim/closed_loop.h on CVODES with error control,
//    restarted at every breakpoint of the reference and the disturbance, output on the
//    sample grid;
//  - sampled: the controller every sample_time on what it sees (the true state, or with an
//    `estimation` block the filters' estimates of noisy measurements), the torque held, the
//    plant integrated by CVODES between samples, the neurons advanced by the exact hold update.
//
// A run that blows up ends with a status, never an exception: "ok", "diverged" (a state left
// simulation.divergence_threshold or became non-finite) or "integrator_failed" (CVODES gave up;
// `message` says why). Bad configs are rejected earlier, by the config loader.

#include <memory>
#include <string>

#include "biotrack/config/config.h"
#include "biotrack/sim/output.h"

namespace biotrack {

struct SolverStats {
  long rhs_evaluations = 0;
  long steps = 0;
  double wall_seconds = 0;  ///< the integration's own time
};

struct SimulationResult {
  std::string status = "ok";
  std::string message;
  double end_time = 0;  ///< last output time reached
  Trajectory trajectory;
  Metrics metrics;
  EstimationRmse rmse;         ///< when estimation is on
  long velocity_switches = 0;  ///< samples on which the velocity filter used its fixed boundary
  long pose_switches = 0;
  SolverStats solver;
  bool ok() const { return status == "ok"; }
};

struct RunOptions {
  bool record_trajectory = true;  ///< false keeps only the metrics (for searches)
};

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
