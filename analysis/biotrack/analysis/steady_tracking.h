#pragma once
// Steady tracking under a constant disturbance: the closed-form position error the whole loop
// (kinematic law, dynamic law, plant as deployed) settles to when a corner delta = (delta_v,
// delta_omega) of the disturbance bound acts for good (docs/theory.md 4.7).
//
// Where the reference moves with constant (v_d, omega_d) (a line, a circle) the loop has an
// equilibrium with constant errors. The plant as deployed (gain ratios rho, the friction b and
// bias d the controller's compensation leaves: analysis/deployed.h ResidualFriction, ResidualBias)
// holds e4' = e5' = 0 where the dynamic law gives
//   rho_v k4 s4(e4) = (1 - rho_v) v_d' - delta_v + b_v v_d - d_v  (BSMC: s(e) = c e / (A + |e|),
//   rho_w k5 s5(e5) = (1 - rho_w) w_d' - delta_w + b_w w_d - d_w   c = B or D; SMC: C sat(e/phi))
// and the kinematic errors are constant when omega = omega_d and e1' = e2' = 0:
//   v_d sin e3 = omega_d e1
//   k2 H + k3 v_d e2 sinc e3 = e5       (H = s2 at its steady value of e3, or of e2; CB: e3)
//   k1 P(e1) = omega_d e2 + e4          (P = s1 at its steady value of e1; CB: e1)
// The position error is then hypot(e1, e2). The last equation, with e3 and e2 from the first
// two, is one equation in e1, solved by bracketing from e1 = 0 outwards (the equilibrium nearest
// the reference). No equilibrium exists when a neuron would have to leave (-D, B): the demand
// exceeds k min(B, D), and the robot drifts off the path (+inf).
//
// Along a reference whose motion changes, the same equations at each time are a quasi-static
// prediction: it leaves out the transients (a step in the path, the lag of a curve) and the
// noise, which the simulation of `biotrack verify` sees. The tuner holds it as the constraint
// steady_tracking over the last quarter of each run (where verify reads the position error) and
// leaves the decision to the simulation in its final phase.

#include <array>
#include <vector>

#include "biotrack/analysis/deployed.h"
#include "biotrack/config/config.h"
#include "biotrack/control/laws.h"

namespace biotrack::analysis {

struct SteadyTrackingState {
  bool exists = false;  ///< the loop has an equilibrium near the reference
  double e1 = 0, e2 = 0, e3 = 0, e4 = 0, e5 = 0;
  double position_error = kInf;  ///< hypot(e1, e2); +inf without an equilibrium
  /// Without an equilibrium: by how much the demand on the saturating part exceeds what it can
  /// give, as a share (demand / (k min(B, D)) - 1 of the dynamic or the along-track loop;
  /// >= 0, and 0 where that is not what fails), a measure that grows continuously from where the
  /// equilibrium runs off to infinity.
  double excess = 0;
};

/// What the loop of `config` needs besides its gains, for the motions sampled over the last
/// quarter of its run (t from kTrackingFrom duration to duration, `samples` times).
struct SteadyTrackingSetup {
  ControllerStructure law;
  DeployedLoop loop;
  std::array<double, 2> friction{0, 0};  ///< the residual b_v, b_w [1/s]
  std::array<double, 2> bias{0, 0};      ///< the residual d_v, d_w [m/s^2, rad/s^2]
  std::vector<DesiredMotion> motions;
  std::vector<double> times;
  double tolerance = 0.1;  ///< the config's verification.tracking_tolerance [m]
};
SteadyTrackingSetup SteadyTrackingSetupOf(const SimConfig& config, int samples = 24);

/// The equilibrium at one desired motion (v_d, omega_d and their rates) under delta.
SteadyTrackingState SteadyTrackingAt(const SteadyTrackingSetup& s, const KinematicGains<double>& k,
                                     const DesiredMotion& m, const std::array<double, 2>& delta);

struct SteadyTracking {
  double position_error = 0;  ///< the largest over corners and times (+inf: no equilibrium)
  std::array<double, 2> corner{0, 0};
  double time = 0;
  SteadyTrackingState state;  ///< at that corner and time
  double excess = 0;          ///< without an equilibrium: the largest excess over corners, times
};
/// The worst over the distinct corners of the bound (BoundCorners) and the setup's times, with
/// the kinematic gains k and the setup's dynamic channels.
SteadyTracking WorstSteadyTracking(const SteadyTrackingSetup& s, const KinematicGains<double>& k,
                                   double dv, double dw);
/// The same for a config as it stands (its own gains).
SteadyTracking WorstSteadyTracking(const SimConfig& config, double dv, double dw);

}  // namespace biotrack::analysis
