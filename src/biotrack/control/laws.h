#pragma once
// The paper's four control laws and the tracking errors they act on, written once as templates
// on the scalar type (double in the simulator, dual numbers where the tuner differentiates).
//
// Tracking errors in the body frame (docs/theory.md 2.2, paper eq. 8), with e_x = x_d - x, e_y =
// y_d - y:
//   e1 = cos(theta) e_x + sin(theta) e_y,  e2 = -sin(theta) e_x + cos(theta) e_y,
//   e3 = wrap(theta_d - theta)
// and their rates for body velocities (v, omega) (docs/theory.md 2.3, paper eq. 9):
//   e1' = omega e2 - v + v_d cos e3,  e2' = -omega e1 + v_d sin e3,  e3' = omega_d - omega
//
// Kinematic laws, with v_c the controller's desired speed (v_d, or the ramped
// v_d (1 - exp(-t/tau)) of docs/theory.md 2.4):
//   CB (docs/theory.md 3.2, eqs. 43-44):  v_r = k1 e1 + v_c cos e3
//                               omega_r = omega_d + k2 e3 + k3 v_c e2 sinc(e3)
//   BB (docs/theory.md 3.3, eqs. 45-47):  v_r = k1 s1 + v_c cos e3
//                               omega_r = omega_d + k2 s2 + k3 v_c e2 sinc(e3)
//     s1 = shunting(e1; neuron1),  s2 = shunting(e3; neuron2)  (e2 by switch: the literal (47))
// and their analytic time derivatives (docs/theory.md 3.7 b), which need no numerical
// differentiation.
//
// Dynamic laws on e4 = v_r - v, e5 = omega_r - omega (docs/theory.md 3.4-3.6), as accelerations:
//   SMC  (eqs. 55-56):  a_v = v_r' + C4 sat(e4 / phi4),  a_omega = omega_r' + C5 sat(e5 / phi5)
//   BSMC (eqs. 57-60):  a_v = v_r' + k4 s4,  a_omega = omega_r' + k5 s5,
//     s4 = shunting(e4; neuron4), s5 = shunting(e5; neuron5)
// mapped to wheel torques by AllocateTorques (model/robot.h).

#include <cmath>

#include "biotrack/control/shunting.h"
#include "biotrack/core/math.h"
#include "biotrack/reference/reference.h"

namespace biotrack {

enum class KinematicLawType { kBackstepping, kBioinspired };
enum class Neuron2Input { kE3, kE2 };
enum class DynamicLawType { kSmc, kBioinspiredSmc };

/// Gains of the kinematic law (k1..k3; the neurons are used by BB only).
template <typename T>
struct KinematicGains {
  T k1{}, k2{}, k3{};
  NeuronGains<T> neuron1, neuron2;
};

/// Gains of the dynamic law (k4, k5 and neurons for BSMC; C, phi for SMC).
template <typename T>
struct DynamicGains {
  T k4{}, k5{};
  NeuronGains<T> neuron4, neuron5;
  T C4{}, C5{}, phi4{}, phi5{};
};

template <typename T>
struct ControllerGains {
  KinematicGains<T> kinematic;
  DynamicGains<T> dynamic;
};

/// The structural choices of a controller: which laws, neuron 2's input, the ramp.
struct ControllerStructure {
  KinematicLawType kinematic = KinematicLawType::kBioinspired;
  Neuron2Input neuron2_input = Neuron2Input::kE3;
  DynamicLawType dynamic = DynamicLawType::kBioinspiredSmc;
  double ramp_time_constant = 0.5;  ///< [s]; 0 = no ramp
};

/// What the deployed controller takes for a reading (runtime/controller.h): a measurement or a
/// planner's desired motion beyond these magnitudes is a broken sensor or driver (1e20, or
/// DBL_MAX as "no reading"), not a robot, and is refused. The defaults are far beyond any
/// ground robot; set them to the robot's own limits with a margin.
struct MeasurementRange {
  double position = 1e6;      ///< |x|, |y| [m]
  double heading = 1e6;       ///< |theta| [rad] as measured (a simulation measures it unwrapped)
  double speed = 1e3;         ///< |v| [m/s]
  double turn_rate = 1e3;     ///< |omega| [rad/s]
  double acceleration = 1e4;  ///< |v'| of a given desired motion [m/s^2]
  double angular_acceleration = 1e4;  ///< |omega'| of the same [rad/s^2]
};

template <typename T>
struct TrackingErrors {
  T e1{}, e2{}, e3{};
};

template <typename T>
TrackingErrors<T> ComputeTrackingErrors(const DesiredMotion& d, const T& x, const T& y,
                                        const T& theta) {
  using std::cos;
  using std::sin;
  const T ex = d.x - x, ey = d.y - y;
  const T c = cos(theta), s = sin(theta);
  return {c * ex + s * ey, -s * ex + c * ey, WrapAngle(d.theta - theta)};
}

template <typename T>
TrackingErrors<T> TrackingErrorRates(const DesiredMotion& d, const TrackingErrors<T>& e, const T& v,
                                     const T& omega) {
  using std::cos;
  using std::sin;
  return {omega * e.e2 - v + d.v * cos(e.e3), -omega * e.e1 + d.v * sin(e.e3), d.omega - omega};
}

/// The controller's desired speed v_c and its rate (docs/theory.md 2.4); tau = 0 gives v_d itself.
struct ControllerSpeed {
  double v = 0, v_dot = 0;
};
inline ControllerSpeed RampedSpeed(const DesiredMotion& d, double t, double tau) {
  if (!(tau > 0.0)) return {d.v, d.v_dot};
  const double decay = std::exp(-t / tau);
  return {d.v * (1.0 - decay), d.v_dot * (1.0 - decay) + d.v * decay / tau};
}

template <typename T>
struct KinematicInput {
  TrackingErrors<T> e, e_dot;
  ControllerSpeed speed;
  double omega_d = 0, omega_d_dot = 0;
  T s1{}, s2{};
};

template <typename T>
struct KinematicOutput {
  T v_r{}, omega_r{}, v_r_dot{}, omega_r_dot{}, s1_dot{}, s2_dot{};
};

template <typename T>
KinematicOutput<T> EvaluateKinematicLaw(const ControllerStructure& law, const KinematicGains<T>& g,
                                        const KinematicInput<T>& in) {
  using std::cos;
  using std::sin;
  const T& e1 = in.e.e1;
  const T& e2 = in.e.e2;
  const T& e3 = in.e.e3;
  const double vc = in.speed.v, vc_dot = in.speed.v_dot;
  const T c3 = cos(e3), s3 = sin(e3);
  const T sinc3 = Sinc(e3), dsinc3 = SincPrime(e3);
  KinematicOutput<T> out;
  T along, along_dot, heading, heading_dot;  // the terms k1 and k2 multiply, and their rates
  if (law.kinematic == KinematicLawType::kBioinspired) {
    out.s1_dot = ShuntingRate(g.neuron1, in.s1, e1);
    const T& u2 = law.neuron2_input == Neuron2Input::kE3 ? e3 : e2;
    out.s2_dot = ShuntingRate(g.neuron2, in.s2, u2);
    along = in.s1;
    along_dot = out.s1_dot;
    heading = in.s2;
    heading_dot = out.s2_dot;
  } else {
    along = e1;
    along_dot = in.e_dot.e1;
    heading = e3;
    heading_dot = in.e_dot.e3;
  }
  out.v_r = g.k1 * along + vc * c3;
  out.omega_r = in.omega_d + g.k2 * heading + g.k3 * vc * e2 * sinc3;
  out.v_r_dot = g.k1 * along_dot + vc_dot * c3 - vc * s3 * in.e_dot.e3;
  out.omega_r_dot =
      in.omega_d_dot + g.k2 * heading_dot +
      g.k3 * (in.e_dot.e2 * vc * sinc3 + e2 * vc_dot * sinc3 + e2 * vc * dsinc3 * in.e_dot.e3);
  return out;
}

template <typename T>
struct DynamicInput {
  T e4{}, e5{}, v_r_dot{}, omega_r_dot{}, s4{}, s5{};
};

template <typename T>
struct DynamicOutput {
  T a_v{}, a_omega{}, s4_dot{}, s5_dot{};
};

template <typename T>
DynamicOutput<T> EvaluateDynamicLaw(const ControllerStructure& law, const DynamicGains<T>& g,
                                    const DynamicInput<T>& in) {
  DynamicOutput<T> out;
  if (law.dynamic == DynamicLawType::kBioinspiredSmc) {
    out.s4_dot = ShuntingRate(g.neuron4, in.s4, in.e4);
    out.s5_dot = ShuntingRate(g.neuron5, in.s5, in.e5);
    out.a_v = in.v_r_dot + g.k4 * in.s4;
    out.a_omega = in.omega_r_dot + g.k5 * in.s5;
  } else {
    out.a_v = in.v_r_dot + g.C4 * Sat(in.e4 / g.phi4);
    out.a_omega = in.omega_r_dot + g.C5 * Sat(in.e5 / g.phi5);
  }
  return out;
}

}  // namespace biotrack
