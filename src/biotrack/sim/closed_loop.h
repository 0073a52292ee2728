#pragma once
// The continuous closed loop of spec "two ways to run", as one ODE in nine states
//   (x, y, theta, v, omega, s1, s2, s4, s5)
// plant (model/robot.h PlantAccel: its own mass, inertia, geometry, torque limit, friction) +
// kinematic law + dynamic law (control/laws.h) + neurons, with v_r' and omega_r' analytic
// (docs/theory.md 3.7 b). Written once, templated on the scalar type; every signal the outputs need
// is computed by the same function the right-hand side calls.

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "biotrack/control/laws.h"
#include "biotrack/control/stages.h"
#include "biotrack/model/disturbance.h"
#include "biotrack/model/robot.h"
#include "biotrack/reference/reference.h"

namespace biotrack {

inline constexpr int kLoopStates = 9;
enum LoopState : int { kStX, kStY, kStTheta, kStV, kStOmega, kStS1, kStS2, kStS4, kStS5 };
/// The loop states' names, in LoopState order (the columns of trajectory.csv).
inline constexpr const char* kLoopStateNames[kLoopStates] = {"x",  "y",  "theta", "v", "omega",
                                                             "s1", "s2", "s4",    "s5"};

/// The divergence rule of every driver of the loop (plain and sensitivity runs; the first n
/// states, the plant's five or the loop's nine): a state beyond `threshold` in absolute value, or
/// not finite. The heading theta is unwrapped (it grows without bound on a circle), so it
/// diverges only when it is not finite.
inline bool StateDiverged(const double* x, int n, double threshold) {
  for (int i = 0; i < n; ++i)
    if (i == kStTheta ? !std::isfinite(x[i]) : !(std::abs(x[i]) <= threshold)) return true;
  return false;
}

/// The message of a run that StateDiverged stopped at time t: one text for every driver.
inline std::string DivergenceMessage(double t, double threshold) {
  return "at t = " + std::to_string(t) + " s a state exceeded " + std::to_string(threshold) +
         " (simulation.divergence_threshold)";
}

/// The message of a continuous run that the step budget stopped at time t after `steps` steps.
/// `last_steps` is the stepper's DescribeLastSteps (may be empty).
inline std::string StepBudgetMessage(double t, long steps, double per_second,
                                     const std::string& last_steps) {
  std::ostringstream rate;
  rate << per_second;
  return "at t = " + std::to_string(t) + " s the integrator had taken " + std::to_string(steps) +
         " steps, more than " + rate.str() +
         " per simulated second (simulation.max_steps_per_second)" +
         (last_steps.empty() ? std::string() : "; " + last_steps) +
         ": steps this short come from a loop stiff far beyond a robot's time scales (a plant, "
         "gain or noise far out of range) or from a right-hand side that switches at nearly "
         "every step (a sliding-mode boundary layer phi far below 1); the state named is where "
         "to look; raise the key to run it anyway";
}

/// Everything the loop needs besides the gains; immutable during a run. `robot` is the
/// controller's model (allocation, its own torque limit); `plant` the real robot, which clips
/// the torques at its own limit and has its own friction and bias (model/robot.h PlantParams).
/// Without a plant the robot is its own plant (no mismatch: the friction and bias the model
/// holds, exactly).
struct LoopModel {
  RobotParams robot;
  ControllerStructure structure;
  const Reference* reference = nullptr;
  const Disturbance* disturbance = nullptr;
  std::optional<PlantParams> plant = std::nullopt;
  PlantParams Plant() const { return plant ? *plant : PlantParams{robot}; }
};

/// Every intermediate signal at one time, and the disturbance acting then.
template <typename T>
struct LoopSignals : ControlSignals<T> {
  std::array<double, 2> disturbance{0.0, 0.0};
};

/// The kinematic half of the controller on the reference at t (control/stages.h).
template <typename T>
void EvaluateKinematicStage(const LoopModel& m, const ControllerGains<T>& g, double t, const T& x,
                            const T& y, const T& theta, const T& v_seen, const T& omega_seen,
                            const T& s1, const T& s2, LoopSignals<T>* s) {
  s->desired = ComputeDesiredMotion(m.reference->Evaluate(t));
  ComputeKinematicStage(m.structure, g.kinematic, t, x, y, theta, v_seen, omega_seen, s1, s2, s);
}

/// The dynamic half (control/stages.h).
template <typename T>
void EvaluateDynamicStage(const LoopModel& m, const ControllerGains<T>& g, const T& v_seen,
                          const T& omega_seen, const T& s4, const T& s5, LoopSignals<T>* s) {
  ComputeDynamicStage(m.robot, m.structure, g.dynamic, v_seen, omega_seen, s4, s5, s);
}

/// The torque limit the wheels really see: the controller's own clip, then the plant's.
inline double AppliedTorqueLimit(const RobotParams& robot, const PlantParams& plant) {
  return std::min(robot.torque_limit, plant.body.torque_limit);
}
inline double AppliedTorqueLimit(const LoopModel& m) {
  return AppliedTorqueLimit(m.robot, m.Plant());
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
  const BodyAccel<T> a = PlantAccel(m.Plant(), s->tau, x[kStV], x[kStOmega]);
  // theta read once: xdot may alias x for the compiler, and one value lets it fuse sin and cos.
  const T theta = x[kStTheta];
  xdot[kStX] = x[kStV] * cos(theta);
  xdot[kStY] = x[kStV] * sin(theta);
  xdot[kStTheta] = x[kStOmega];
  xdot[kStV] = a.v + s->disturbance[0];
  xdot[kStOmega] = a.omega + s->disturbance[1];
  xdot[kStS1] = s->kin.s1_dot;
  xdot[kStS2] = s->kin.s2_dot;
  xdot[kStS4] = s->dyn.s4_dot;
  xdot[kStS5] = s->dyn.s5_dot;
}

}  // namespace biotrack
