#pragma once
// The continuous closed loop (sim/closed_loop.h) integrated together with its forward
// sensitivities to a set of controller gains.
//
// With x the nine loop states and p the gains, the state sensitivities S = dx/dp obey
//   S' = (df/dx) S + df/dp,   S(0) = 0   (the initial state does not depend on the gains),
// and an output y = h(t, x, p) (errors, v_r, w_r, torques) has dy/dp = (dh/dx) S + dh/dp.
// Both products come from one forward-mode pass of the templated ContinuousLoopRhs on
// dual numbers (tuning/internal/dual.h) whose state parts are seeded with the rows of S and whose
// gain parts with the unit vectors: no Jacobian is ever formed. With Adams (the default) x and S
// are one ODE of 9 (1 + n) components for plain CVODE, whose error test and corrector see the
// states alone (the plain simulator's steps); the sensitivities are not in the error test. With
// BDF, CVODES's staggered forward sensitivities (also without sensitivity error control).
//
// The run follows Simulator::RunContinuous step for step in its structure (breakpoint restarts,
// output grid, divergence rules), so its metrics are the same numbers summary.json reports up to
// the integrator tolerance, and their gradients are exact for those trapezoid sums. The
// sensitivities stay continuous across a restart: breakpoints are fixed times that do not depend
// on the gains. Kinks (max() in the neuron, torque saturation, |e| in the IAE) give one-sided
// derivatives where the trajectory sits exactly on them, which happens on a set of measure zero.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "biotrack/config/config.h"
#include "biotrack/sim/output.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/internal/smooth_max.h"

namespace biotrack::tuning {

/// Largest number of parameters a sensitivity run takes (every gain slot).
inline constexpr int kMaxSensitivityParameters = 21;

struct SensitivityOptions {
  /// Sharpness rho of the smooth maxima [1/unit]; <= 0 skips that aggregate.
  double linear_rho = 0, angular_rho = 0, torque_rho = 0;
};

struct SensitivityResult {
  RunStatus status = RunStatus::kOk;
  std::string message;
  double end_time = 0;
  Metrics metrics;  ///< as summary.json's
  int num_parameters = 0;
  /// d(metric)/d(parameter j), for the trapezoid metrics.
  std::array<std::vector<double>, 3> d_ise, d_iae;
  std::vector<double> d_control_energy, d_torque_total_variation;
  /// Smooth maxima of |v_r| and |v|; |w_r| and |w|; |tau_l| and |tau_r|, with gradients.
  SmoothMax linear, angular, torque;
  SolverStats solver;
  bool ok() const { return status == RunStatus::kOk; }
};

/// Reusable: keeps the CVODES memory between runs with the same size and tolerances. One per
/// thread.
class SensitivitySimulator {
 public:
  SensitivitySimulator();
  ~SensitivitySimulator();
  SensitivitySimulator(const SensitivitySimulator&) = delete;
  SensitivitySimulator& operator=(const SensitivitySimulator&) = delete;

  /// `config` must be validated and continuous. parameter_slots[j] lists the gain slots
  /// (tuning/internal/gains.h) that parameter j sets (itself and the gains tied to it).
  SensitivityResult Run(const SimConfig& config,
                        const std::vector<std::vector<int>>& parameter_slots,
                        const SensitivityOptions& options);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace biotrack::tuning
