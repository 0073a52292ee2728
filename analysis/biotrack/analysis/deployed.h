#pragma once
// The dynamic loops as deployed: the plant (config `plant:`) apart from the controller's model
// (`robot:`), the wheels' torque limit and, for a sampled config, the control period.
//
// Coupled dynamic loop (both channels; v_r' = omega_r' = 0, i.e. the reference-independent part):
//   a = law(e, s)            BSMC: a_v = k4 s4, a_w = k5 s5;  SMC: C sat(e / phi)
//   tau = clip(alloc_robot(a_v, a_w))            per wheel, at min(robot, plant torque limit)
//   (e4', e5') = -(Mbar^-1 Bbar)_plant tau - (delta_v, delta_w),   s' = shunting(s, e)
// Unsaturated, each channel is the nominal loop with its gain scaled by
//   rho_v = (m^ r^) / (m r),   rho_w = (l I^ r^) / (l^ I r)   (^: the controller's model)
// and the wheels can give at most (the torque authority, the other channel at rest)
//   a_v,max = 2 tau_max / (m r),   a_w,max = 2 l tau_max / (r I).
// Closed forms (the equilibrium rho k s = -delta needs s inside (-D, B) and a torque inside the
// limit): deployed margin = min(rho k D, a_max) for delta > 0 (k B for delta < 0; SMC rho C).
// The two channels share the wheels: both at once, the equilibrium torques are
//   tau_l,r = (m r / 2) delta_v -/+ (I r / (2 l)) delta_w
// so a corner (+-delta_v, +-delta_w) of the bound holds only if
//   delta_v / a_v,max + delta_w / a_w,max < 1      (the worst corner; each channel alone is 1 term)
// Viscous friction is left out of these loops (with v_r = 0 it would be a damping -b e that
// balances any delta at a huge e); along a run it acts as the disturbance b v, reported with the
// mismatch's reference-dependent part (1 - rho) v_r'. The controller compensates the friction
// b^ and bias d^ its model holds (it asks for a + b^ q - d^), so what the plant's (b, d) leave is
//   residual friction b - rho b^,   residual bias d - rho d^
// (ResidualFriction, ResidualBias): a model that over-estimates the friction leaves a negative
// residual, a push rather than a damping, which `verify` names.
//
// Control period (held torque over h, exact neuron hold with its input held, v_r' = 0): near
// e = s = 0 the BSMC loop is the linear map
//   e+ = e - h rho k s,   s+ = alpha s + (c / A)(1 - alpha) e,   alpha = exp(-A h)
// with c = B (e > 0) or D (e < 0). Its determinant alpha + h rho k c (1 - alpha) / A is < 1 iff
//   h < A / (rho k c)  (and then, by Jury's test, the spectral radius is < 1),
// so max_dynamic = A / (rho k max(B, D)); for the SMC e+ = (1 - h rho C / phi) e gives
// 2 phi / (rho C). At the fixed point of a constant delta the slope c/A becomes
// A c / (A + |e*|)^2 < c / A: below max_dynamic every fixed point is stable too, so the sampled
// loop keeps the continuous deployed margin there, and has none above.

#include <array>
#include <string>
#include <vector>

#include "biotrack/analysis/dynamic_loop.h"
#include "biotrack/config/config.h"
#include "biotrack/sim/simulator.h"

namespace biotrack::analysis {

struct DeployedLoop {
  DynamicChannel channel[2];  ///< velocity, angular
  RobotParams controller;     ///< allocation and the controller's own clip
  RobotParams plant;          ///< the plant's Mbar^-1 Bbar and clip
};

DeployedLoop DeployedLoopOf(const SimConfig& config);

/// rho of each channel (unsaturated plant acceleration per acceleration asked for).
std::array<double, 2> GainRatios(const DeployedLoop& d);
/// What the controller's compensation leaves of the plant's friction: b - rho b^ [1/s].
std::array<double, 2> ResidualFriction(const DeployedLoop& d);
/// What it leaves of the plant's bias: d - rho d^ [m/s^2, rad/s^2].
std::array<double, 2> ResidualBias(const DeployedLoop& d);
/// The torque limit the wheels see, min(robot, plant).
double AppliedLimit(const DeployedLoop& d);
/// Analytic acceleration the saturated wheels give, each channel alone (+inf without a limit).
std::array<double, 2> TorqueAuthority(const DeployedLoop& d);
/// Closed-form deployed margin of one channel (sign as in AnalyticMargin; 0 = both).
double DeployedAnalyticMargin(const DeployedLoop& d, int channel, int sign = 0);

/// The coupled loop under constant (delta_v, delta_w) from rest, with the settling criterion of
/// RunDynamicLoop applied to both channels.
DynamicLoopRun RunDeployedLoop(const DeployedLoop& d, const std::array<double, 2>& delta,
                               const DynamicLoopOptions& o = {});

/// Bisection of one channel's deployed margin (the other at rest), like NumericalMargin.
MarginResult DeployedNumericalMargin(const DeployedLoop& d, int channel, int sign,
                                     const MarginSearch& o = {});

struct CornerCheck {
  std::string name;               ///< e.g. "(+delta_v, -delta_omega)"
  std::array<double, 2> delta{};  ///< the corner
  double torque_share = 0;        ///< max |equilibrium wheel torque| / applied limit
  bool predicted = false;         ///< closed form: torque share < 1 and both channels hold
  bool holds = false;             ///< the coupled loop settles
  DynamicLoopRun run;
};

/// The distinct corners (+-dv, +-dw) of a bound, in the order (+, +), (+, -), (-, +), (-, -): a
/// zero channel has one sign, so a zero bound gives the one undisturbed corner (0, 0).
std::vector<std::array<double, 2>> BoundCorners(double dv, double dw);
/// Its name, e.g. "(+delta_v, -delta_omega)" ("0" for a zero channel).
std::string CornerName(const std::array<double, 2>& delta);

/// max |equilibrium wheel torque| / applied limit of the corner `delta` (both channels at once):
/// tau_l,r = -(m r / 2) delta_v +/- (I r / (2 l)) delta_w on the plant; 0 without a limit.
double CornerTorqueShare(const DeployedLoop& d, const std::array<double, 2>& delta);

/// The four corners of the bound (both channels at +-delta at once).
std::vector<CornerCheck> CheckCorners(const DeployedLoop& d, double dv, double dw,
                                      const DynamicLoopOptions& o = {});

struct PeriodLimit {
  double linear = 0;       ///< max period from the linearised map [s]
  double radius_at = 0;    ///< spectral radius of that map at `period`
  double period = 0;       ///< the period the radius is given at (the config's)
  bool confirmed = false;  ///< the nonlinear sampled loop converges at 0.9x, not at 1.1x
  double ratio_below = 0;  ///< |e| at the end / |e0| of the nonlinear loop at 0.9x
  double ratio_above = 0;  ///< the same at 1.1x
};

/// The largest stable control period of one channel's linearised held-torque loop (closed form,
/// above): A / (rho k max(B, D)) for the BSMC, 2 phi / (rho C) for the SMC.
double MaxDynamicPeriodClosedForm(const DeployedLoop& d, int channel);
/// Spectral radius of the linearised held-torque loop of one channel at period h.
double HeldLoopSpectralRadius(const DeployedLoop& d, int channel, double h);
/// The largest stable control period of one dynamic loop, confirmed on the nonlinear map.
PeriodLimit MaxDynamicPeriod(const DeployedLoop& d, int channel, double period);

/// One step of the nonlinear sampled coupled loop (v_r' = 0): torque and neuron input held.
void SampledDeployedStep(const DeployedLoop& d, const std::array<double, 2>& delta, double h,
                         double state[4]);

/// Where the tracking checks read the position error: from this share of the run's duration on.
inline constexpr double kTrackingFrom = 0.75;
/// The largest position error |(x_d - x, y_d - y)| of a run of `config` over t >= kTrackingFrom
/// duration, read from the rows as the run makes them (no table kept); +inf when the run does not
/// end ok. `result`, when given, receives the run's status and metrics. The one definition behind
/// the tracking margin, the tracking period and the tracking at the bound.
double LastQuarterPositionError(Simulator* sim, const SimConfig& config,
                                SimulationResult* result = nullptr);

struct TrackingPeriod {
  double max_period = 0;  ///< largest period found to keep the tolerance (0: none)
  double failed_at = 0;   ///< smallest period found to miss it (+inf: none up to the cap)
  bool bounded = true;    ///< false: no failure found up to the cap
  int runs = 0;
};

/// Bisection (relative `rel`) on the control period of the whole sampled loop without noise,
/// disturbance, filters or faults: the position error over the last quarter of the run must
/// stay within `tolerance`. Each trial runs the nearest whole number of periods not shorter than
/// the config's duration.
TrackingPeriod MaxTrackingPeriod(const SimConfig& config, double tolerance, double rel,
                                 double upper_hint);

/// Largest equivalent disturbance of the mismatch and the friction along the nominal run (no
/// disturbance): (1 - rho_v) v_r' + b_v v and (1 - rho_w) omega_r' + b_w omega.
struct MismatchDisturbance {
  std::array<double, 2> reference{0, 0};  ///< max |(1 - rho) x_r'|
  std::array<double, 2> friction{0, 0};   ///< max |residual friction x - residual bias|
  std::array<double, 2> total{0, 0};      ///< max |sum|
  bool ok = true;                         ///< the nominal run finished
};
MismatchDisturbance EquivalentDisturbance(const SimConfig& config);

}  // namespace biotrack::analysis
