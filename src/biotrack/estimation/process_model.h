#pragma once
// The two process models the robot's filters use (docs/theory.md 5.5, 5.6) and the model faults of
// docs/theory.md 5.9. Both take a 2-vector input u and predict the state at sample t_k from the
// estimate at t_{k-1}:
//
//   velocity (docs/theory.md 5.5, linear), q = (v, omega), u = tau = (tau_l, tau_r):
//     q_k = S q_{k-1} + G (Gamma u),        Gamma = dt Mbar^-1 Bbar
//                                                 = dt [[1/(m r), 1/(m r)], [-l/(I r), l/(I r)]]
//     F = d q_k / d q_{k-1} = S
//   and, when the model has viscous friction b and a bias d (model/robot.h), the exact step of
//   q' = Mbar^-1 Bbar u - b q + d over dt with u held (core/math.h HoldCoefficients), per channel:
//     q_k = S (a q_{k-1}) + G (phi (Gamma u) + c d),   a = exp(-b dt), c = dt phi(b dt)
//     F = S diag(a)                         (b = d = 0: a = phi = 1, c = dt, the form above)
//   pose (docs/theory.md 5.6, unicycle, forward Euler), p = (x, y, theta), u = (v_hat, omega_hat):
//     p_k = S p_{k-1} + G d(p_{k-1}, u),    d = (v cos(theta) dt, v sin(theta) dt, omega dt)
//     F = S + G J_d_p,   J_d_p = [[0, 0, -v sin(theta) dt], [0, 0, v cos(theta) dt], [0, 0, 0]]
//
// S = diag(state-scale factors) and G = diag(increment-scale factors) are the identity for the
// correct model. A fault (docs/theory.md 5.9) active at t_k multiplies its factors into S (kind
// state_scale: the literal reading of paper eq. 79, x_k = 1.5 x_{k-1} + ...) or into G (kind
// increment_scale). A fault with `at` = a and `until` = e is active for every prediction into a
// sample a <= t_k < e, so the first estimate the faulty model produces is the one at t = a and the
// first the correct model produces again the one at t = e. Faults change only these models,
// never the plant.

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "biotrack/model/robot.h"

namespace biotrack {

/// One model fault as the filters see it.
template <int N>
struct ModelFault {
  double at = 0.0;          ///< [s] active for predictions into samples at <= t_k < until
  bool state_scale = true;  ///< true: scales S (eq. 79); false: scales G
  Eigen::Matrix<double, N, 1> factors = Eigen::Matrix<double, N, 1>::Ones();
  double until = std::numeric_limits<double>::infinity();  ///< [s]
};

/// The S and G diagonals of the faults active at t (products over active faults).
template <int N>
void ActiveScales(const std::vector<ModelFault<N>>& faults, double t, double dt,
                  Eigen::Matrix<double, N, 1>* state, Eigen::Matrix<double, N, 1>* increment) {
  state->setOnes();
  increment->setOnes();
  // A sample time computed as k dt may land a rounding error below `at`.
  const double slack = 1e-9 * dt;
  for (const ModelFault<N>& f : faults) {
    if (t + slack < f.at || t + slack >= f.until) continue;
    if (f.state_scale)
      state->array() *= f.factors.array();
    else
      increment->array() *= f.factors.array();
  }
}

/// docs/theory.md 5.5: the linear velocity model q_k = S q_{k-1} + G Gamma tau.
class VelocityModel {
 public:
  static constexpr int kDim = 2;
  using Vector = Eigen::Vector2d;
  using Matrix = Eigen::Matrix2d;

  VelocityModel(const RobotParams& robot, double dt, std::vector<ModelFault<2>> faults = {})
      : dt_(dt), faults_(std::move(faults)), drift_(robot.HasDrift()) {
    const double mr = robot.mass * robot.wheel_radius;
    const double ir = robot.inertia * robot.wheel_radius;
    gamma_ << dt / mr, dt / mr, -dt * robot.half_track / ir, dt * robot.half_track / ir;
    for (int c = 0; c < 2; ++c) {
      double c_step = dt;
      HoldCoefficients(robot.viscous_friction[c], dt, &decay_[c], &c_step);
      phi_[c] = c_step / dt;
      bias_step_[c] = c_step * robot.accel_bias[c];
    }
  }

  /// q_k from q_{k-1} and tau; F_out (may be null) receives d q_k / d q_{k-1}.
  Vector Propagate(const Vector& q, const Eigen::Vector2d& tau, double t, Matrix* F_out) const {
    Vector s, g;
    ActiveScales(faults_, t, dt_, &s, &g);
    if (!drift_) {
      if (F_out) *F_out = s.asDiagonal();
      return s.cwiseProduct(q) + g.cwiseProduct(gamma_ * tau);
    }
    if (F_out) *F_out = s.cwiseProduct(decay_).asDiagonal();
    return s.cwiseProduct(decay_.cwiseProduct(q)) +
           g.cwiseProduct(phi_.cwiseProduct(gamma_ * tau) + bias_step_);
  }
  /// d q_k / d tau = G diag(phi) Gamma (the input's uncertainty reaches q_k through it).
  Eigen::Matrix2d InputJacobian(const Vector&, const Eigen::Vector2d&, double t) const {
    Vector s, g;
    ActiveScales(faults_, t, dt_, &s, &g);
    const Vector scale = drift_ ? Vector(g.cwiseProduct(phi_)) : g;
    return scale.asDiagonal() * gamma_;
  }
  static bool IsAngle(int) { return false; }
  const Eigen::Matrix2d& gamma() const { return gamma_; }
  double dt() const { return dt_; }

 private:
  double dt_;
  Eigen::Matrix2d gamma_;
  std::vector<ModelFault<2>> faults_;
  bool drift_;                               // friction or bias in the model
  Eigen::Vector2d decay_, phi_, bias_step_;  // a, phi and c d per channel
};

/// docs/theory.md 5.6: the unicycle pose model p_k = S p_{k-1} + G d(p_{k-1}, (v_hat, omega_hat)).
class PoseModel {
 public:
  static constexpr int kDim = 3;
  using Vector = Eigen::Vector3d;
  using Matrix = Eigen::Matrix3d;

  explicit PoseModel(double dt, std::vector<ModelFault<3>> faults = {})
      : dt_(dt), faults_(std::move(faults)) {}

  /// p_k from p_{k-1} and u = (v, omega); F_out (may be null) receives d p_k / d p_{k-1}.
  Vector Propagate(const Vector& p, const Eigen::Vector2d& u, double t, Matrix* F_out) const {
    Vector s, g;
    ActiveScales(faults_, t, dt_, &s, &g);
    const double c = std::cos(p[2]), sn = std::sin(p[2]);
    const Vector d(u[0] * c * dt_, u[0] * sn * dt_, u[1] * dt_);
    if (F_out) {
      *F_out = s.asDiagonal();
      (*F_out)(0, 2) += g[0] * (-u[0] * sn * dt_);
      (*F_out)(1, 2) += g[1] * (u[0] * c * dt_);
    }
    return s.cwiseProduct(p) + g.cwiseProduct(d);
  }
  /// d p_k / d u = G [[cos(theta) dt, 0], [sin(theta) dt, 0], [0, dt]] at p = p_{k-1}.
  Eigen::Matrix<double, 3, 2> InputJacobian(const Vector& p, const Eigen::Vector2d&,
                                            double t) const {
    Vector s, g;
    ActiveScales(faults_, t, dt_, &s, &g);
    Eigen::Matrix<double, 3, 2> B;
    B << g[0] * std::cos(p[2]) * dt_, 0.0, g[1] * std::sin(p[2]) * dt_, 0.0, 0.0, g[2] * dt_;
    return B;
  }
  /// theta (index 2) is an angle: its residuals are wrapped into (-pi, pi].
  static bool IsAngle(int i) { return i == 2; }
  double dt() const { return dt_; }

 private:
  double dt_;
  std::vector<ModelFault<3>> faults_;
};

}  // namespace biotrack
