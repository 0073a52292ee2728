#pragma once
// Identifying the robot from a velocity log: mass, inertia, viscous friction, a constant
// acceleration bias and the velocity noise covariances, by maximum likelihood through the
// velocity Kalman filter (`biotrack fit-model`).
//
// Plant, per channel c in {v, omega} (u_v = tau_l + tau_r, u_omega = tau_r - tau_l):
//     x' = g u - b x + d,     g_v = 1 / (m r),   g_omega = l / (I r)
// with the torque of log row k held over [t_{k-1}, t_k]. Exact discretisation over dt:
//     x_k = a x_{k-1} + c (g u_k + d) + w_k,   a = exp(-b dt),  c = (1 - a) / b = dt phi(b dt)
//     phi(z) = (1 - exp(-z)) / z = -expm1(-z) / z,  taken from its series near z = 0 (b = 0 is
//     the frictionless plant, c = dt), so a, c and their derivatives are smooth in b;
//     z_k = x_k + n_k,   w ~ N(0, W_c), n ~ N(0, N_c)   (diagonal W, N: the channels separate).
// Each channel is fitted on its own (5 parameters: log g, b, d, log W, log N): the scalar Kalman
// filter started at x_0 = z_0, P_0 = N gives -log L = 1/2 sum_k (log S_k + e_k^2 / S_k + log 2pi)
// over k = 1..n-1, minimised with Ceres (BFGS, automatic derivatives through the recursion) in
// coordinates whitened by the observed information at the starting point.
// Standard errors: the inverse observed information (Hessian of -log L at the optimum, by
// differences of the exact gradient), mapped to mass, inertia, W and N by the delta method.
//
// Identifiability: a channel whose input never changes (u constant) cannot separate g from d,
// and a channel whose information matrix is (nearly) singular or leaves mass or inertia with a
// relative standard error above kMaxRelativeStderr is not identified: it is left out and named
// (a log identifying neither channel is refused). A variance the log shows none of (no process
// noise: W -> 0, where the likelihood is flat) is held at its value at the optimum and named,
// the other parameters' standard errors conditional on it.
//
// Input timing: the torque held over [t_(k-1), t_k] is that of row k - D, D = 0..kMaxInputDelay
// found by likelihood over the same rows (or pinned), see kMaxInputDelay.
//
// Whiteness: Ljung-Box on the standardised innovations e_k / sqrt(S_k) of each channel.
//
// Ceres stays in the .cc file.

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "biotrack/core/math.h"
#include "biotrack/model/robot.h"
#include "biotrack/tuning/noise_fit.h"

namespace biotrack {

/// The largest relative standard error of mass or inertia a fit accepts (beyond it the log
/// does not identify the parameter: a 95 % interval wider than +-50 %).
inline constexpr double kMaxRelativeStderr = 0.25;

/// The input delays fit-model tries, 0..kMaxInputDelay whole samples: with delay D the torque
/// held over [t_(k-1), t_k] is row k - D's. D = 0 is the documented pairing (row k's torques
/// held over [t_(k-1), t_k], as `simulate` writes velocity_log.csv); D = 1 is a log whose rows
/// pair each torque with the measurement read before it was applied ("what I read, what I
/// commanded").
inline constexpr int kMaxInputDelay = 3;
/// Where the first candidates' best is their largest, the search widens (6, 12, 24, 48, over
/// the candidates from that edge on) up to this many samples (0.48 s at 100 Hz; a longer log
/// row count permitting); a pinned delay may be up to this too.
inline constexpr int kLongestInputDelay = 48;
/// Candidate delays within this much log-likelihood of the best (a likelihood ratio below
/// e^2 = 7.4) are not told apart by the log: fit-model says so (smooth torques barely change
/// from one row to the next, so a one-row shift hardly changes the fit).
inline constexpr double kDelayUndecidedLogLikelihood = 2.0;

struct ModelFitOptions {
  /// half_track, wheel_radius: the geometry; mass, inertia, viscous_friction, accel_bias: the
  /// starting point.
  RobotParams robot;
  /// Starting W and N (diagonal); non-positive entries mean "from the log's moments".
  std::array<double, 2> process_cov{0.0, 0.0}, meas_cov{0.0, 0.0};
  int max_iterations = 500;
  /// Whole samples, 0..kLongestInputDelay (see kMaxInputDelay); -1: found from the data, the most
  /// likely of 0..kMaxInputDelay over the rows after the first kMaxInputDelay, the search
  /// widening where its largest candidate wins. A pinned delay D scores the
  /// rows after the first D.
  int input_delay = -1;
  std::string source = "velocity log";  ///< names the log in messages
  /// An empty string when valid, else a message naming the field, its value and the rule.
  std::string Validate() const;
};

/// Ljung-Box portmanteau test on standardised innovations.
struct WhitenessTest {
  int lags = 0;
  double statistic = 0.0;  ///< Q = n (n + 2) sum_j rho_j^2 / (n - j)
  int dof = 0;             ///< chi-square degrees of freedom (= lags)
  double p_value = 0.0;    ///< P(chi2_dof > Q)
  double max_abs_autocorrelation = 0.0;
};

struct ModelFitResult {
  int samples = 0;       ///< rows scored (the log's, less skipped_rows)
  int skipped_rows = 0;  ///< the first rows, which a candidate delay has no torque for
  int input_delay = 0;   ///< the delay fitted
  bool input_delay_pinned = false;
  /// Per candidate delay 0..kMaxInputDelay, the log-likelihood over the same rows and channels
  /// (NaN where the candidate identified other channels, or was not in the search's last
  /// round: those are compared over other rows); empty when pinned.
  std::vector<double> input_delay_log_likelihood;
  /// The candidates other than the best within kDelayUndecidedLogLikelihood of it.
  std::vector<int> input_delay_rivals;
  /// The best is the largest candidate of the widest search, kLongestInputDelay: the delay may
  /// be longer.
  bool input_delay_at_edge = false;
  /// False for a channel the log does not identify (its torque never changes, ...): its
  /// parameters are left out of model.yaml's robot: and noise blocks.
  std::array<bool, 2> channel_identified{true, true};
  std::array<std::string, 2> channel_why;  ///< why a channel is not identified
  /// "NAME: why" for every parameter not identified.
  std::vector<std::string> unidentified;
  double sample_time = 0.0;
  /// Identified mass and inertia with the config's geometry and torque limit (the fitted
  /// friction and bias are `friction` and `bias`; robot's own fields for them are the start).
  RobotParams robot;
  std::array<double, 2> friction{}, bias{}, process_cov{}, meas_cov{};
  double mass_stderr = 0.0, inertia_stderr = 0.0;
  std::array<double, 2> friction_stderr{}, bias_stderr{}, process_cov_stderr{}, meas_cov_stderr{};
  double log_likelihood = 0.0;  ///< both channels
  std::array<double, 2> channel_log_likelihood{};
  std::array<WhitenessTest, 2> whiteness;
  /// Per channel, the smallest share of a parameter's information not explained by the others
  /// (1 / (H_ii (H^-1)_ii), 1 = orthogonal) and that parameter's name.
  std::array<double, 2> worst_conditioning{};
  std::array<std::string, 2> worst_conditioned;
  bool converged = false;
  int iterations = 0;
  std::string message;
  double seconds = 0.0;
  double start_time = 0.0;   ///< t of the log's first row (for model_fit.csv)
  Eigen::MatrixXd measured;  ///< n x 2 (v_meas, omega_meas)
  /// n x 2 one-step predictions x_k^- (row 0: z_0) and their innovation sd sqrt(S_k).
  Eigen::MatrixXd predicted, predicted_sd;
};

/// Fits the model to a velocity log (see the top of this file) at the input delay the data
/// prefer (or options.input_delay). A channel the log does not identify is left out and named
/// in `unidentified`, as is a variance it shows none of. Throws InputError for invalid options
/// or a log that identifies neither channel (the message names why); a solver that fails
/// returns converged = false with the reason in `message`.
ModelFitResult FitModel(const NoiseLog& log, const ModelFitOptions& options);

/// -log L of one channel (0: v, 1: omega) at given parameters (for tests).
double ModelChannelNegLogLikelihood(const NoiseLog& log, const RobotParams& robot, int channel,
                                    double gain, double friction, double bias, double process_var,
                                    double meas_var);

/// Upper regularised incomplete gamma Q(a, x) = Gamma(a, x) / Gamma(a); chi-square survival
/// function at q with k dof is Q(k / 2, q / 2).
double RegularizedGammaQ(double a, double x);

/// Ljung-Box test of a series with `lags` lags.
WhitenessTest LjungBox(const std::vector<double>& x, int lags);

/// DIR/model.yaml.
std::string ModelFitToYaml(const ModelFitResult& r, const std::string& log_path);
/// DIR/model_fit.csv: t, measured and predicted velocities with the prediction sd.
std::string ModelFitCsv(const ModelFitResult& r);
/// A readable multi-line summary for stdout.
std::string ModelFitSummary(const ModelFitResult& r);

}  // namespace biotrack
