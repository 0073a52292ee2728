#pragma once
// `biotrack filter`, one definition for the command and the Python module: a config's velocity or
// pose filter run over a log with the log's own inputs (a log from any controller), as the
// sampled loop runs it (config/estimation.h):
//
//   row k: predict from row k-1 over one period with the row's input, then update with the
//          row's measurement (a row without one, empty or nan cells: a dropout, predicts only).
//
// Velocity log t,tau_l,tau_r,v_meas,omega_meas: row k's torque is the one held over
// [t_(k-1), t_k] (velocity_log.csv of `simulate` pairs each measurement with the torque applied
// before it; in trajectory.csv that torque is on row k-1). Pose log t,v,omega,x_meas,y_meas,
// theta_meas: row k's (v, omega) are the velocity used to predict into t_k (pose_log.csv: the
// velocity estimate of row k-1), and its optional var_v,var_omega,cov_v_omega their covariance
// (pose_log.csv: the velocity filter's P of row k-1), which a pose filter with
// input_uncertainty velocity_filter needs. Row 0 predicts from the config's initial state with P0 =
// initial_cov_scale W (z_0's prior is P0 + W) and its input is normally zero. The filter's time,
// which a model fault's `at`/`until` read, is t - t_0. On a `simulate` run's own log this
// reproduces the run's estimates (v_hat .. theta_hat of trajectory.csv).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "biotrack/config/config.h"
#include "biotrack/tuning/noise_fit.h"  // NoiseModel, NoiseLogColumns: the logs' two kinds

namespace biotrack::workflows {

struct FilterLog {
  NoiseModel kind = NoiseModel::kVelocity;
  std::string source;            ///< the file, for messages
  std::vector<double> t;         ///< uniform [s]
  Eigen::MatrixXd inputs;        ///< n x 2: (tau_l, tau_r) [N m] or (v, omega) [m/s, rad/s]
  Eigen::MatrixXd measurements;  ///< n x 2 or n x 3; a row of NaN: no reading
  /// Pose log: n x 3 (var_v, var_omega, cov_v_omega), the covariance of each row's input, for a
  /// pose filter whose input_uncertainty is velocity_filter; empty when the log has none.
  Eigen::MatrixXd input_cov;
  std::vector<int> lines;  ///< the file line of each row (0 when not from a file)
  int dim() const { return kind == NoiseModel::kVelocity ? 2 : 3; }
};

struct FilterEstimates {
  NoiseModel kind = NoiseModel::kVelocity;
  std::vector<double> t;
  Eigen::MatrixXd estimates;  ///< n x d, after each row's update
  Eigen::MatrixXd variances;  ///< n x d: the diagonal of P after each row
  std::vector<int> switched;  ///< 1 where the ASIF/AESIF used its switched gain
  long dropouts = 0;          ///< rows without a measurement
  long switches = 0;
  std::string filter;  ///< the filter's type name (kf, asif, ...)
};

/// The config's velocity or pose filter, one row at a time: what RunFilterOnLog runs per row and
/// the Python module's Filter steps.
class LogFilter {
 public:
  /// InputError when the config has no such filter (its type is none).
  LogFilter(const SimConfig& config, NoiseModel kind);
  ~LogFilter();
  LogFilter(LogFilter&&) noexcept;
  LogFilter& operator=(LogFilter&&) noexcept;

  NoiseModel kind() const { return kind_; }
  int dim() const { return kind_ == NoiseModel::kVelocity ? 2 : 3; }
  double period() const { return dt_; }
  const std::string& type() const { return type_; }
  /// One row: predict over one period to filter time t (t - t_0: a model fault's at/until read
  /// it) with the input u held since the last row, then update with z (dim() entries; all NaN:
  /// no reading, predict only). InputError for a non-finite u or t, or z partly NaN or infinite.
  /// `u_cov`: the input's covariance, which a pose filter with input_uncertainty
  /// velocity_filter propagates (null: zero); the others ignore it.
  void Step(double t, const Eigen::Vector2d& u, const Eigen::VectorXd& z,
            const Eigen::Matrix2d* u_cov = nullptr);
  /// Whether Step takes u_cov (a pose filter with input_uncertainty velocity_filter).
  bool takes_input_cov() const { return takes_input_cov_; }
  /// Back to the initial state and P0, as constructed.
  void Reset();
  Eigen::VectorXd state() const;
  Eigen::MatrixXd covariance() const;
  bool switched() const;

 private:
  struct Impl;
  NoiseModel kind_;
  double dt_;
  std::string type_;
  bool takes_input_cov_ = false;
  std::unique_ptr<Impl> impl_;
};

/// Reads a velocity or a pose log; its header decides which (InputError when it is neither).
FilterLog ReadFilterLog(const std::string& path);

/// The config's filter for the log's kind over the log. InputError when the config has no such
/// filter (type none), the log's period is not the config's simulation.sample_time (W and N are
/// per sample of it), or a row has some measurement cells but not all.
FilterEstimates RunFilterOnLog(const SimConfig& config, const FilterLog& log);

/// estimates.csv: t, then v_hat,omega_hat,var_v,var_omega or x_hat,y_hat,theta_hat,var_x,var_y,
/// var_theta, then switched.
std::string EstimatesCsv(const FilterEstimates& e);

/// One line for the console: the filter, the rows, dropouts and switches.
std::string FilterSummaryLine(const FilterEstimates& e);

}  // namespace biotrack::workflows
