#pragma once
// The two stages of the controller at one time, written once for the continuous loop
// (sim/closed_loop.h) and the per-sample runtime (runtime/controller.h):
//
//   kinematic stage: desired motion + what the controller sees (pose, velocities; the
//     velocities enter the error rates e') -> ramped desired speed v_c (control/laws.h), tracking
//     errors e (paper eq. 8), their rates (eq. 9), the kinematic law (CB / BB, control/laws.h)
//     -> v_r, omega_r and their analytic rates;
//   dynamic stage: e4 = v_r - v, e5 = omega_r - omega, the dynamic law (SMC / BSMC) -> body
//     accelerations; plus the model's friction, minus its bias (model/robot.h ModelCompensated),
//     allocated to wheel torques and saturated per wheel (model/robot.h).
//
// t is the controller's time (it drives only the speed ramp); the neuron states s1, s2, s4, s5
// are inputs: the caller integrates them (the continuous ODE, or the exact hold per sample).

#include "biotrack/control/laws.h"
#include "biotrack/model/robot.h"
#include "biotrack/reference/reference.h"

namespace biotrack {

/// Every intermediate signal of the controller at one time.
template <typename T>
struct ControlSignals {
  DesiredMotion desired;
  ControllerSpeed speed;
  TrackingErrors<T> e, e_dot;
  KinematicOutput<T> kin;
  T e4{}, e5{};
  DynamicOutput<T> dyn;
  WheelTorques<T> tau_cmd;  ///< the torque law's demand before any saturation
  WheelTorques<T> tau;      ///< the controller's output (clipped at robot.torque_limit)
};

/// The kinematic stage for the desired motion s->desired (set by the caller).
template <typename T>
void ComputeKinematicStage(const ControllerStructure& law, const KinematicGains<T>& g, double t,
                           const T& x, const T& y, const T& theta, const T& v_seen,
                           const T& omega_seen, const T& s1, const T& s2, ControlSignals<T>* s) {
  s->speed = RampedSpeed(s->desired, t, law.ramp_time_constant);
  s->e = ComputeTrackingErrors(s->desired, x, y, theta);
  s->e_dot = TrackingErrorRates(s->desired, s->e, v_seen, omega_seen);
  KinematicInput<T> ki;
  ki.e = s->e;
  ki.e_dot = s->e_dot;
  ki.speed = s->speed;
  ki.omega_d = s->desired.omega;
  ki.omega_d_dot = s->desired.omega_dot;
  ki.s1 = s1;
  ki.s2 = s2;
  s->kin = EvaluateKinematicLaw(law, g, ki);
}

/// The dynamic stage on s->kin (v_r, omega_r and the rates, which a sampled controller may
/// have replaced by backward differences).
template <typename T>
void ComputeDynamicStage(const RobotParams& robot, const ControllerStructure& law,
                         const DynamicGains<T>& g, const T& v_seen, const T& omega_seen,
                         const T& s4, const T& s5, ControlSignals<T>* s) {
  s->e4 = s->kin.v_r - v_seen;
  s->e5 = s->kin.omega_r - omega_seen;
  DynamicInput<T> di{s->e4, s->e5, s->kin.v_r_dot, s->kin.omega_r_dot, s4, s5};
  s->dyn = EvaluateDynamicLaw(law, g, di);
  const BodyAccel<T> a = ModelCompensated(robot, s->dyn.a_v, s->dyn.a_omega, v_seen, omega_seen);
  s->tau_cmd = AllocateTorques(robot, a.v, a.omega);
  s->tau = SaturateTorques(robot, s->tau_cmd);
}

}  // namespace biotrack
