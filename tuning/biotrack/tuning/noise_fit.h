#pragma once
// Fitting the process and measurement noise covariances of the two estimation models from a log
// (the README; docs/theory.md 5.1, 5.3-5.6).
//
// velocity model (docs/theory.md 5.5), linear:   q_k = q_{k-1} + Gamma tau_k + w,   z_k = q_k + n
//     q = (v, omega), tau_k = (tau_l, tau_r) of row k (applied over [t_{k-1}, t_k]),
//     Gamma = dt Mbar^-1 Bbar = dt [[1/(m r), 1/(m r)], [-l/(I r), l/(I r)]]
// pose model (docs/theory.md 5.6), nonlinear:    p_k = f(p_{k-1}, u_k) + w,         z_k = p_k + n
//     p = (x, y, theta), u_k = (v, omega) of row k,
//     f(p, u) = (x + v cos(theta) dt, y + v sin(theta) dt, theta + omega dt)
// with w ~ N(0, W) (process_cov) and n ~ N(0, N) (meas_cov).
//
// Methods:
//  - mle: maximum likelihood of the innovations of the KF (velocity) or EKF (pose), started at
//    x_0 = z_0, P_0 = N (the exact posterior after z_0 under a flat prior), so the likelihood is
//    that of z_1..z_{n-1} given z_0:  -log L = 1/2 sum_k (log det S_k + e_k' S_k^-1 e_k + d log
//    2pi). Variances on a log scale (diagonal) or a Cholesky factor with a log diagonal (full);
//    the gradient by forward-mode automatic differentiation (Ceres jets) through the whole
//    recursion, and Newton steps on the observed information (NoiseFitSolver; Ceres' BFGS as the
//    fallback). Standard errors: inverse observed information (the Hessian of -log L at the
//    optimum, by forward differences of the exact gradient), mapped to the covariance scale by
//    the delta method.
//  - als: autocovariance least squares (Odelson, Rajamani, Rawlings, Automatica 42:303-308,
//    2006) on the innovations of a constant-gain suboptimal filter, solved with Ceres with
//    non-negative variances; standard errors by batch means of the per-sample contributions.
//    Exact for the velocity model; for the pose model it takes F = I in the theory (the
//    neglected terms are of relative size v dt N_theta / N_xy).
//
// The ASIF/AESIF switch threshold (docs/theory.md 5.3): with the fitted covariances the filter is
// run over the (fault-free) log; at each sample the statistic
//     s_k = max_i  delta_tv,i K_ss,i / sqrt(N_ii),   delta_tv = S (S - N)^-1 |e|,
// switches exactly when s_k > switch_c (fixed_boundary_i = switch_c sqrt(S_ii) / K_ss,i, S_ii the
// steady innovation variance). The reported switch_c is the smallest order statistic of s that
// keeps the fraction of switched samples at or below the target rate. K_ss,i is the per-channel
// steady-state gain of the random walk, (W + sqrt(W^2 + 4 W N)) / 2 / ((W + sqrt(W^2 + 4 W N)) / 2
// + N) with the diagonal entries.
//
// Ceres stays in the .cc files.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "biotrack/model/robot.h"

namespace biotrack {

struct CsvTable;

enum class NoiseModel { kVelocity, kPose };
enum class NoiseFitMethod { kMle, kAls };

/// "velocity"/"pose", "mle"/"als".
const char* NoiseModelName(NoiseModel m);
const char* NoiseFitMethodName(NoiseFitMethod m);

/// A validated log: rows k = 0..n-1 at a uniform sample time.
struct NoiseLog {
  NoiseModel model = NoiseModel::kVelocity;
  double sample_time = 0.0;
  /// n x 2: velocity (tau_l, tau_r), pose (v, omega); row k acts from t_{k-1} to t_k (row 0
  /// unused).
  Eigen::MatrixXd inputs;
  /// n x d: velocity (v_meas, omega_meas), pose (x_meas, y_meas, theta_meas).
  Eigen::MatrixXd measurements;
  /// Pose log with var_v, var_omega, cov_v_omega (pose_log.csv of `simulate`): n x 3, the
  /// covariance of each row's input (v, omega), which the MLE fit's EKF propagates so that W is
  /// the pose's own process noise (what a pose filter with input_uncertainty velocity_filter
  /// takes); empty otherwise.
  Eigen::MatrixXd input_cov;
  int samples() const { return static_cast<int>(measurements.rows()); }
  int dim() const { return model == NoiseModel::kVelocity ? 2 : 3; }
};

/// The columns a log of `model` must have (the README).
std::vector<std::string> NoiseLogColumns(NoiseModel model);
/// A pose log's optional columns var_v, var_omega, cov_v_omega: the covariance of each row's input
/// (pose_log.csv of `simulate` writes them).
const std::vector<std::string>& PoseInputCovColumns();
/// Those columns of `table` as n x 3 when it has them, else 0 x 3; InputError naming the cell
/// that is not a finite number, or a negative variance.
Eigen::MatrixXd ReadPoseInputCov(const CsvTable& table, const std::string& file);

/// Reads and validates a log: InputError naming the missing column, the line of a non-uniform
/// step or of a non-finite value (and its column), or too few samples for the model.
NoiseLog ReadNoiseLog(const std::string& path, NoiseModel model, bool full = false);
/// The same from CSV text already in memory; `file` names it in messages.
NoiseLog ParseNoiseLog(const std::string& text, const std::string& file, NoiseModel model,
                       bool full = false);

/// Fewest rows a fit of `model` accepts (20 per fitted number, at least 100).
int MinimumNoiseLogSamples(NoiseModel model, bool full);

/// How the MLE is searched. kNewton (the default): Newton steps on the observed information,
/// from the first rows' information to the whole log's at the end (at most
/// min(max_iterations, 100) steps); it falls back to kBfgs, from where its steps stopped, when
/// they fail. kBfgs: Ceres' BFGS line search (each iteration a pass: 32 passes in all against
/// Newton's 14 on an hour's pose log), kept as that fallback and as the reference the tests
/// compare the Newton path with.
enum class NoiseFitSolver { kNewton, kBfgs };

struct NoiseFitOptions {
  NoiseFitMethod method = NoiseFitMethod::kMle;
  NoiseFitSolver solver = NoiseFitSolver::kNewton;
  bool full = false;                ///< full covariances (Cholesky factor) instead of diagonal
  double false_switch_rate = 0.01;  ///< target fraction of falsely switched samples, in (0, 0.5)
  RobotParams robot;  ///< for Gamma, and the friction and bias (velocity model): the robot logged
  int max_iterations = 500;
  /// An empty string when valid, else a message naming the field, its value and the rule.
  std::string Validate() const;
};

struct NoiseFitResult {
  NoiseModel model = NoiseModel::kVelocity;
  NoiseFitMethod method = NoiseFitMethod::kMle;
  bool full = false;
  int samples = 0;
  double sample_time = 0.0;
  Eigen::MatrixXd process_cov, meas_cov;                ///< W, N (d x d)
  Eigen::MatrixXd process_cov_stderr, meas_cov_stderr;  ///< entrywise standard errors
  double log_likelihood = 0.0;  ///< of the KF/EKF innovations at the estimate
  bool converged = false;
  int iterations = 0;   ///< Newton steps, plus BFGS's iterations after a fallback
  std::string message;  ///< the solver's report, or why the standard errors are missing
  // ASIF/AESIF switch threshold for the target false-switch rate.
  double false_switch_rate = 0.0;      ///< the target
  double switch_c = 0.0;               ///< docs/theory.md 5.3's c
  std::vector<double> fixed_boundary;  ///< delta_fix,i = switch_c sqrt(S_ii) / K_ss,i
  double observed_switch_rate = 0.0;   ///< on this log with switch_c
  double seconds = 0.0;                ///< wall time of the fit
  /// Pose: the fit propagated the log's input covariance (MLE on a log with var_v ..): W
  /// excludes the input's error, for a filter with input_uncertainty velocity_filter; false:
  /// W includes it, for input_uncertainty none.
  bool input_cov = false;
};

/// Fits W and N to `log`. Throws InputError for invalid options; a solver that fails returns
/// converged = false with the reason in `message`.
NoiseFitResult FitNoise(const NoiseLog& log, const NoiseFitOptions& options);

/// log L (natural log) of the filter innovations for given covariances (for tests and checks);
/// NaN when a covariance is not positive definite.
double NoiseLogLikelihood(const NoiseLog& log, const RobotParams& robot,
                          const Eigen::MatrixXd& process_cov, const Eigen::MatrixXd& meas_cov);

/// The largest standard error of a fitted variance, relative to the variance, that a fit
/// reports: beyond it (or with no finite standard error) the log does not determine the
/// variance (its likelihood is flat over decades) and the fit is refused.
inline constexpr double kMaxNoiseRelativeStderr = 10.0;

/// Empty when every fitted variance (the diagonals; every entry of a full fit) has a finite
/// standard error at most kMaxNoiseRelativeStderr times itself; otherwise a message naming the
/// first that has not and the likely cause (a velocity model without the log's friction or
/// bias, a log that does not excite the model). A fit it refuses is not written.
std::string NoiseFitUnidentified(const NoiseFitResult& r);

/// noise.yaml (the README), with the `estimation:` block for a simulation config.
std::string NoiseFitToYaml(const NoiseFitResult& r);

/// A readable multi-line summary for stdout.
std::string NoiseFitSummary(const NoiseFitResult& r);

}  // namespace biotrack
