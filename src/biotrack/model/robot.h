#pragma once
// Differential-drive robot with d = 0 (docs/theory.md 1.1-1.3; paper eqs. 1-7).
//
// Kinematics:  x' = v cos(theta),  y' = v sin(theta),  theta' = omega
// Dynamics:    Mbar q' + taubar_d = Bbar tau,  q = (v, omega),  tau = (tau_l, tau_r)
//              Mbar = diag(m, I),  Bbar = (1/r) [[1, 1], [-l, l]],  Cbar = 0 for d = 0
//   hence      v'     = (tau_l + tau_r) / (m r) + delta_v
//              omega' = l (tau_r - tau_l) / (I r) + delta_omega
// with l half the wheel track and (delta_v, delta_omega) = -Mbar^-1 taubar_d the
// acceleration-level disturbance.
//
// Torque allocation (docs/theory.md 1.3): the laws ask for accelerations (a_v, a_omega); the
// torques
//   tau_l = (m r / 2) a_v - (I r / (2 l)) a_omega,   tau_r = (m r / 2) a_v + (I r / (2 l)) a_omega
// make v' = a_v + delta_v and omega' = a_omega + delta_omega exactly (claim C1), unless a torque
// saturates.
//
// A robot may also have viscous friction (b_v, b_w) [1/s] and a known constant acceleration bias
// (d_v, d_w) [m/s^2, rad/s^2] (a slope, a pulling cable): v' = (tau_l + tau_r) / (m r) - b_v v +
// d_v + delta_v, and the same for omega. The controller compensates the ones its model holds: it
// allocates a_v + b_v v - d_v (ModelCompensated), so C1 holds as above when the plant has them.

#include <array>

#include "biotrack/core/math.h"

namespace biotrack {

/// Physical parameters of the robot [SI]. torque_limit is per wheel, +inf for none.
struct RobotParams {
  double mass = 5.0;                                 ///< m [kg]
  double inertia = 0.1;                              ///< I [kg m^2] about the vertical axis
  double half_track = 1.0;                           ///< l [m]; the wheels are 2 l apart
  double wheel_radius = 0.5;                         ///< r [m]
  double torque_limit = kInf;                        ///< per-wheel saturation [N m]
  std::array<double, 2> viscous_friction{0.0, 0.0};  ///< (b_v, b_w) [1/s], each >= 0
  std::array<double, 2> accel_bias{0.0, 0.0};        ///< (d_v, d_w) [m/s^2, rad/s^2]
  /// True when the model has friction or a bias to compensate.
  bool HasDrift() const {
    return viscous_friction[0] != 0.0 || viscous_friction[1] != 0.0 || accel_bias[0] != 0.0 ||
           accel_bias[1] != 0.0;
  }
};

/// The robot as it really is (the plant), which the controller's RobotParams only model:
///   v'     = (tau_l + tau_r) / (m r) - b_v v     + d_v + delta_v
///   omega' = l (tau_r - tau_l) / (I r) - b_w omega + d_w + delta_omega
/// with each wheel torque clipped at body.torque_limit, viscous friction (b_v, b_w) [1/s] and the
/// constant bias (d_v, d_w) of body.
struct PlantParams {
  RobotParams body;
};

/// Wheel torques (left, right) [N m].
template <typename T>
struct WheelTorques {
  T left{};
  T right{};
};

/// Body accelerations (v', omega') [m/s^2, rad/s^2].
template <typename T>
struct BodyAccel {
  T v{};
  T omega{};
};

/// The torques that produce accelerations (a_v, a_omega), before saturation (docs/theory.md 1.3).
template <typename T>
WheelTorques<T> AllocateTorques(const RobotParams& p, const T& a_v, const T& a_omega) {
  const double cv = 0.5 * p.mass * p.wheel_radius;
  const double cw = 0.5 * p.inertia * p.wheel_radius / p.half_track;
  return {cv * a_v - cw * a_omega, cv * a_v + cw * a_omega};
}

/// Per-wheel saturation at p.torque_limit.
template <typename T>
WheelTorques<T> SaturateTorques(const RobotParams& p, const WheelTorques<T>& tau) {
  return {ClampSymmetric(tau.left, p.torque_limit), ClampSymmetric(tau.right, p.torque_limit)};
}

/// Mbar^-1 Bbar tau: the accelerations a torque pair produces, without disturbance.
template <typename T>
BodyAccel<T> TorqueToAccel(const RobotParams& p, const WheelTorques<T>& tau) {
  const double mr = p.mass * p.wheel_radius;
  const double ir = p.inertia * p.wheel_radius;
  return {(tau.left + tau.right) / mr, p.half_track * (tau.right - tau.left) / ir};
}

/// The accelerations the torques must produce so that a robot with p's friction and bias
/// accelerates at (a_v, a_omega) at velocities (v, omega): a + b q - d (the controller's
/// feedforward of its model; (a_v, a_omega) itself when the model has neither).
template <typename T>
BodyAccel<T> ModelCompensated(const RobotParams& p, const T& a_v, const T& a_omega, const T& v,
                              const T& omega) {
  if (!p.HasDrift()) return {a_v, a_omega};
  return {a_v + p.viscous_friction[0] * v - p.accel_bias[0],
          a_omega + p.viscous_friction[1] * omega - p.accel_bias[1]};
}

/// The plant's accelerations for commanded torques `tau` at velocities (v, omega): the torques
/// clipped at the plant's limit, Mbar^-1 Bbar tau of the plant, minus viscous friction, plus the
/// bias.
template <typename T>
BodyAccel<T> PlantAccel(const PlantParams& p, const WheelTorques<T>& tau, const T& v,
                        const T& omega) {
  const BodyAccel<T> a = TorqueToAccel(p.body, SaturateTorques(p.body, tau));
  if (!p.body.HasDrift()) return a;
  const RobotParams& b = p.body;
  return {a.v - b.viscous_friction[0] * v + b.accel_bias[0],
          a.omega - b.viscous_friction[1] * omega + b.accel_bias[1]};
}

}  // namespace biotrack
