#pragma once
// The continuous closed loop of spec "two ways to run", as one ODE in nine states
//   (x, y, theta, v, omega, s1, s2, s4, s5)
// plant (model/robot.h) + kinematic law + dynamic law (control/laws.h) + neurons, with v_r' and
// omega_r' analytic (docs/theory.md 3.7 b). Written once, templated on the scalar type; every
// signal the outputs need is computed by the same function the right-hand side calls.

#include <array>
#include <cmath>

#include "biotrack/control/laws.h"
#include "biotrack/model/robot.h"
#include "biotrack/reference/reference.h"
#include "biotrack/sim/disturbance.h"

namespace biotrack {

inline constexpr int kLoopStates = 9;
enum LoopState : int { kStX, kStY, kStTheta, kStV, kStOmega, kStS1, kStS2, kStS4, kStS5 };

/// Everything the loop needs besides the gains; immutable during a run.
struct LoopModel {
  RobotParams robot;
  ControllerStructure structure;
  const Reference* reference = nullptr;
  const Disturbance* disturbance = nullptr;
};

/// Every intermediate signal at one time.
template <typename T>
struct LoopSignals {
  DesiredMotion desired;
  ControllerSpeed speed;
  TrackingErrors<T> e, e_dot;
  KinematicOutput<T> kin;
  T e4{}, e5{};
  DynamicOutput<T> dyn;
  WheelTorques<T> tau;
  std::array<double, 2> disturbance{0.0, 0.0};
};

/// The kinematic half of the controller: reference, errors, v_r, omega_r and their analytic
/// rates, from what the controller sees (pose and velocities; the velocities enter e-dot).
template <typename T>
void EvaluateKinematicStage(const LoopModel& m, const ControllerGains<T>& g, double t, const T& x,
                            const T& y, const T& theta, const T& v_seen, const T& omega_seen,
                            const T& s1, const T& s2, LoopSignals<T>* s) {
  s->desired = ComputeDesiredMotion(m.reference->Evaluate(t));
  s->speed = RampedSpeed(s->desired, t, m.structure.ramp_time_constant);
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
  s->kin = EvaluateKinematicLaw(m.structure, g.kinematic, ki);
}

/// The dynamic half: e4, e5, the torque law and the saturated wheel torques. Uses
/// s->kin.v_r_dot / omega_r_dot, which the sampled loop may replace by backward differences.
template <typename T>
void EvaluateDynamicStage(const LoopModel& m, const ControllerGains<T>& g, const T& v_seen,
                          const T& omega_seen, const T& s4, const T& s5, LoopSignals<T>* s) {
  s->e4 = s->kin.v_r - v_seen;
  s->e5 = s->kin.omega_r - omega_seen;
  DynamicInput<T> di{s->e4, s->e5, s->kin.v_r_dot, s->kin.omega_r_dot, s4, s5};
  s->dyn = EvaluateDynamicLaw(m.structure, g.dynamic, di);
  s->tau = SaturateTorques(m.robot, AllocateTorques(m.robot, s->dyn.a_v, s->dyn.a_omega));
}

/// Right-hand side of the continuous loop; fills `s` with every signal at (t, state).
template <typename T>
void ContinuousLoopRhs(const LoopModel& m, const ControllerGains<T>& g, double t, const T* x,
                       T* xdot, LoopSignals<T>* s) {
  using std::cos;
  using std::sin;
  EvaluateKinematicStage(m, g, t, x[kStX], x[kStY], x[kStTheta], x[kStV], x[kStOmega], x[kStS1],
                         x[kStS2], s);
  EvaluateDynamicStage(m, g, x[kStV], x[kStOmega], x[kStS4], x[kStS5], s);
  s->disturbance = m.disturbance->Evaluate(t);
  const BodyAccel<T> a = TorqueToAccel(m.robot, s->tau);
  xdot[kStX] = x[kStV] * cos(x[kStTheta]);
  xdot[kStY] = x[kStV] * sin(x[kStTheta]);
  xdot[kStTheta] = x[kStOmega];
  xdot[kStV] = a.v + s->disturbance[0];
  xdot[kStOmega] = a.omega + s->disturbance[1];
  xdot[kStS1] = s->kin.s1_dot;
  xdot[kStS2] = s->kin.s2_dot;
  xdot[kStS4] = s->dyn.s4_dot;
  xdot[kStS5] = s->dyn.s5_dot;
}

}  // namespace biotrack
