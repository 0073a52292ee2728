#pragma once
// The tests' own generator of the two noise models of tuning/biotrack/tuning/noise_fit.h, written
// from the model equations (not from the fitting code): known W, N, a known input sequence and
// a fixed seed (SplitMix64).

#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "biotrack/config/config_io.h"
#include "biotrack/core/random.h"
#include "biotrack/tuning/noise_fit.h"

namespace biotrack::testing {

inline Eigen::VectorXd Draw(const Eigen::MatrixXd& chol, SplitMix64* rng) {
  Eigen::VectorXd u(chol.rows());
  for (int i = 0; i < u.size(); ++i) u[i] = rng->Normal();
  return chol * u;
}

/// velocity: q_k = q_{k-1} + Gamma tau_k + w, z_k = q_k + n; tau_k a smooth known sequence.
inline NoiseLog GenerateVelocityLog(const RobotParams& robot, const Eigen::MatrixXd& w,
                                    const Eigen::MatrixXd& n, int samples, std::uint64_t seed,
                                    double dt = 0.01) {
  SplitMix64 rng(seed);
  const Eigen::MatrixXd lw = w.llt().matrixL(), ln = n.llt().matrixL();
  NoiseLog log;
  log.model = NoiseModel::kVelocity;
  log.sample_time = dt;
  log.inputs.resize(samples, 2);
  log.measurements.resize(samples, 2);
  Eigen::Vector2d q(0.5, 0.0);
  const double mr = robot.mass * robot.wheel_radius;
  const double ir = robot.inertia * robot.wheel_radius;
  for (int k = 0; k < samples; ++k) {
    const double t = k * dt;
    const double tl = 0.3 * std::sin(0.7 * t) + 0.1 * std::sin(3.1 * t);
    const double tr = 0.3 * std::cos(0.5 * t) - 0.1 * std::sin(2.3 * t);
    if (k > 0) {
      q[0] += dt * (tl + tr) / mr;
      q[1] += dt * robot.half_track * (tr - tl) / ir;
      q += Draw(lw, &rng);
    }
    log.inputs.row(k) << tl, tr;
    log.measurements.row(k) = (q + Draw(ln, &rng)).transpose();
  }
  return log;
}

/// pose: p_k = f(p_{k-1}, u_k) + w (unicycle Euler step), z_k = p_k + n. With `input_cov`
/// (2 x 2) the log's input is the true (v, omega) plus N(0, input_cov) noise, and its
/// input_cov columns say so (a velocity estimate's error, as pose_log.csv records it).
inline NoiseLog GeneratePoseLog(const Eigen::MatrixXd& w, const Eigen::MatrixXd& n, int samples,
                                std::uint64_t seed, double dt = 0.01,
                                const Eigen::MatrixXd* input_cov = nullptr) {
  SplitMix64 rng(seed);
  const Eigen::MatrixXd lw = w.llt().matrixL(), ln = n.llt().matrixL();
  NoiseLog log;
  log.model = NoiseModel::kPose;
  log.sample_time = dt;
  log.inputs.resize(samples, 2);
  log.measurements.resize(samples, 3);
  Eigen::Vector3d p(0.0, 0.0, 0.3);
  for (int k = 0; k < samples; ++k) {
    const double t = k * dt;
    const double v = 1.0 + 0.4 * std::sin(0.4 * t);
    const double om = 0.5 * std::sin(0.23 * t) + 0.2;
    if (k > 0) {
      p += Eigen::Vector3d(v * std::cos(p[2]) * dt, v * std::sin(p[2]) * dt, om * dt);
      p += Draw(lw, &rng);
    }
    log.measurements.row(k) = (p + Draw(ln, &rng)).transpose();
    log.inputs.row(k) << v, om;
    if (input_cov && k > 0) {  // row 0's input is unused
      if (log.input_cov.rows() == 0) log.input_cov = Eigen::MatrixXd::Zero(samples, 3);
      const Eigen::MatrixXd lu = input_cov->llt().matrixL();
      log.inputs.row(k) += Draw(lu, &rng).transpose();
      log.input_cov.row(k) << (*input_cov)(0, 0), (*input_cov)(1, 1), (*input_cov)(0, 1);
    }
  }
  return log;
}

/// The log as the CSV of the README.
inline std::string NoiseLogToCsv(const NoiseLog& log) {
  const bool vel = log.model == NoiseModel::kVelocity;
  std::string s =
      vel ? "t,tau_l,tau_r,v_meas,omega_meas\n" : "t,v,omega,x_meas,y_meas,theta_meas\n";
  for (int k = 0; k < log.samples(); ++k) {
    s += FormatNumber(k * log.sample_time);
    for (int j = 0; j < 2; ++j) s += "," + FormatNumber(log.inputs(k, j));
    for (int j = 0; j < log.dim(); ++j) s += "," + FormatNumber(log.measurements(k, j));
    s += "\n";
  }
  return s;
}

inline Eigen::MatrixXd Diag(std::initializer_list<double> v) {
  Eigen::VectorXd d(v.size());
  int i = 0;
  for (double x : v) d[i++] = x;
  return d.asDiagonal();
}

}  // namespace biotrack::testing
