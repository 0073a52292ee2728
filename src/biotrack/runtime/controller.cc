#include "biotrack/runtime/controller.h"

#include <algorithm>
#include <cmath>

#include "biotrack/control/shunting.h"
#include "biotrack/core/error.h"
#include "biotrack/runtime/parameter_table.h"

namespace biotrack::runtime {

namespace {

bool Finite(double a) { return std::isfinite(a); }
bool Finite(const Pose& p) { return Finite(p.x) && Finite(p.y) && Finite(p.theta); }
bool Finite(const Velocity& q) { return Finite(q.v) && Finite(q.omega); }
bool Finite(const DesiredMotion& d) {
  return Finite(d.x) && Finite(d.y) && Finite(d.theta) && Finite(d.v) && Finite(d.omega) &&
         Finite(d.v_dot) && Finite(d.omega_dot);
}
bool Finite(const VelocityCommand& c) {
  return Finite(c.v_r) && Finite(c.omega_r) && Finite(c.v_r_dot) && Finite(c.omega_r_dot);
}

// Within the deployment's measurement range (and so finite: a NaN fails every comparison).
bool Plausible(const MeasurementRange& r, const Pose& p) {
  return std::abs(p.x) <= r.position && std::abs(p.y) <= r.position &&
         std::abs(p.theta) <= r.heading;
}
bool Plausible(const MeasurementRange& r, const Velocity& q) {
  return std::abs(q.v) <= r.speed && std::abs(q.omega) <= r.turn_rate;
}
bool PlausibleRates(const MeasurementRange& r, double v_dot, double omega_dot) {
  return std::abs(v_dot) <= r.acceleration && std::abs(omega_dot) <= r.angular_acceleration;
}
// A planner's desired motion.
bool Plausible(const MeasurementRange& r, const DesiredMotion& d) {
  return Plausible(r, Pose{d.x, d.y, d.theta}) && Plausible(r, Velocity{d.v, d.omega}) &&
         PlausibleRates(r, d.v_dot, d.omega_dot);
}
// The checks of a given desired motion: finite, then plausible.
Status CheckDesired(const MeasurementRange& r, const DesiredMotion& d) {
  if (!Finite(d)) return Status::kNonFiniteDesired;
  if (!Plausible(r, d)) return Status::kImplausibleDesired;
  return Status::kOk;
}

Status CheckTime(bool started, double t_prev, double t, double dt) {
  if (!Finite(t)) return Status::kNonFiniteTime;
  if (!started) return Status::kOk;
  if (!(t > t_prev)) return Status::kTimeNotAdvancing;
  if (t - t_prev < 0.5 * dt) return Status::kTooEarly;
  if (t - t_prev >= kMaxGapPeriods * dt) return Status::kTimeJump;
  return Status::kOk;
}

// Within kMaxStateMagnitude (and so finite).
bool InRange(double a) { return std::abs(a) <= kMaxStateMagnitude; }
bool InRange(const ControlSignals<double>& s) {
  for (const double a : {s.e.e1, s.e.e2, s.e.e3, s.kin.v_r, s.kin.omega_r, s.kin.v_r_dot,
                         s.kin.omega_r_dot, s.e4, s.e5, s.tau.left, s.tau.right})
    if (!InRange(a)) return false;
  return true;
}
bool InRange(const Pose& p) { return InRange(p.x) && InRange(p.y) && InRange(p.theta); }
bool InRange(const Velocity& q) { return InRange(q.v) && InRange(q.omega); }
// A covariance a caller hands the kinematic stage (odometry's "unknown" is often NaN or -1:
// refused, not propagated into the pose filter), within the state's magnitude bound.
bool ValidCovariance(const Eigen::Matrix2d& c) {
  return IsInputCovariance(c) && InRange(c(0, 0)) && InRange(c(1, 1));
}
bool InRange(const VelocityCommand& c) {
  return InRange(c.v_r) && InRange(c.omega_r) && InRange(c.v_r_dot) && InRange(c.omega_r_dot);
}

// How a call advances from the last one (file comment of controller.h, "Missed samples"): the
// hold length of the neurons and backward differences, and how many filter predictions.
struct Elapsed {
  double hold = 0;
  int periods = 1;
};
Elapsed ElapsedSince(double t_prev, double t, double dt) {
  const double h = t - t_prev;
  if (!(h > 1.5 * dt)) return {dt, 1};
  const double n = std::round(h / dt);
  return {h, n >= kMaxCatchUpPeriods ? kMaxCatchUpPeriods : static_cast<int>(n)};
}

std::string Number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

template <int N>
std::string CheckFilter(const FilterSpec<N>& f, const char* key) {
  if (f.kind == FilterKind::kNone) return "";
  const std::string k(key);
  const FilterParams<N>& p = f.params;
  if (!p.process_cov.allFinite() || !p.meas_cov.allFinite() || !p.initial_cov.allFinite() ||
      !p.initial_state.allFinite())
    return k + ": every covariance and the initial state must be finite";
  Eigen::Matrix<double, N, N> L;
  if (!SmallCholesky<N>(p.meas_cov, &L)) return k + ".meas_cov: must be positive definite";
  for (int i = 0; i < N; ++i)
    if (!(p.fixed_boundary[i] > 0))
      return k + ".fixed_boundary[" + std::to_string(i) + "] = " + Number(p.fixed_boundary[i]) +
             ": must be > 0";
  return FilterParamsProblem<N>(f.kind, p, k);
}

// The torque allocation's coefficients (0.5 m r, 0.5 I r / l: model/robot.h) and their inverses
// (Mbar^-1 Bbar) must be normal positive numbers: a mass of 5e-324 passes "> 0" but makes the
// allocation 0 and its inverse inf, so every step and every closed form would be inf or NaN.
std::string RobotModelProblem(const RobotParams& r) {
  const double cv = 0.5 * r.mass * r.wheel_radius;
  const double cw = 0.5 * r.inertia * r.wheel_radius / r.half_track;
  for (const double c : {cv, cw, 1.0 / cv, 1.0 / cw})
    if (!std::isnormal(c))
      return "robot: mass " + Number(r.mass) + " kg, inertia " + Number(r.inertia) +
             " kg m^2, half_track " + Number(r.half_track) + " m and wheel_radius " +
             Number(r.wheel_radius) + " m give the torque allocation 0.5 m r = " + Number(cv) +
             ", 0.5 I r / l = " + Number(cw) +
             ": both and their inverses must be normal positive numbers (the values are at the "
             "edge of double range)";
  return "";
}

// The one validated copy of the parameters both stages of a controller share.
std::shared_ptr<const ControllerParams> ValidatedModel(const ControllerParams& params) {
  const std::string problem = params.Validate();
  if (!problem.empty()) throw InputError(problem);
  return std::make_shared<const ControllerParams>(params);
}

}  // namespace

const char* StatusText(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kNonFiniteTime:
      return "refused: the time is not finite";
    case Status::kTimeNotAdvancing:
      return "refused: the time does not advance past the last accepted call";
    case Status::kNonFiniteMeasurement:
      return "refused: a measurement is not finite";
    case Status::kNonFiniteDesired:
      return "refused: a desired-motion value is not finite";
    case Status::kNoReference:
      return "refused: the deployment carries no reference; call step_desired with the desired "
             "motion";
    case Status::kNonFiniteResult:
      return "refused: the torque or the state the call leaves would not be finite or would "
             "exceed 1e150 in magnitude (a measurement at the edge of double range); state "
             "rolled back";
    case Status::kTimeJump:
      return "refused: the time jumps 1000 periods or more past the last accepted call (a clock "
             "glitch; reset after a real pause)";
    case Status::kTooEarly:
      return "refused: less than half a period after the last accepted call (the previous "
             "command holds until the next period)";
    case Status::kNoMeasurement:
      return "refused: the first step after create or reset needs both the pose and the "
             "velocity measurement";
    case Status::kImplausibleMeasurement:
      return "refused: a measurement lies beyond the deployment's controller.measurement_range "
             "(a broken sensor or a driver's \"no reading\" value)";
    case Status::kImplausibleDesired:
      return "refused: a given desired motion lies beyond the deployment's "
             "controller.measurement_range";
  }
  return "unknown status";
}

std::string ControllerParams::Validate() const {
  // Every number against its range in the one table (runtime/parameter_table.h).
  std::string m = CheckParameterTable(ParameterTable(*this));
  if (!m.empty()) return m;
  if (!(m = RobotModelProblem(robot)).empty()) return m;
  if (!(m = CheckFilter(velocity_filter, "estimation.velocity_filter")).empty()) return m;
  return CheckFilter(pose_filter, "estimation.pose_filter");
}

// ---------------------------------------------------------------------------------------------
// Kinematic stage

KinematicStage::KinematicStage(const ControllerParams& params, const FilterFaults* faults)
    : KinematicStage(ValidatedModel(params), faults) {}

KinematicStage::KinematicStage(std::shared_ptr<const ControllerParams> model,
                               const FilterFaults* faults)
    : p_(std::move(model)) {
  filter_ =
      MakeFilter(p_->pose_filter.kind,
                 PoseModel(p_->sample_time, faults ? faults->pose : std::vector<ModelFault<3>>{}),
                 p_->pose_filter.params, "estimation.pose_filter");
  initial_ = Save();
}

void KinematicStage::Reset() { Restore(initial_); }

Status KinematicStage::Check(double t, const Pose& pose, const Velocity& velocity, bool has_pose,
                             bool has_velocity) const {
  const Status s = CheckTime(st_.started, st_.t_prev, t, p_->sample_time);
  if (s != Status::kOk) return s;
  if (!st_.started && (!has_pose || !has_velocity)) return Status::kNoMeasurement;
  if ((has_pose && !Finite(pose)) || (has_velocity && !Finite(velocity)))
    return Status::kNonFiniteMeasurement;
  const MeasurementRange& r = p_->measurement_range;
  if ((has_pose && !Plausible(r, pose)) || (has_velocity && !Plausible(r, velocity)))
    return Status::kImplausibleMeasurement;
  return Status::kOk;
}

Status KinematicStage::Step(double t, const Pose& pose, const Velocity& velocity,
                            const DesiredMotion& desired, VelocityCommand* command,
                            const Eigen::Matrix2d* velocity_cov, bool has_pose) {
  return Serve(t, pose, velocity, desired, true, command, velocity_cov, has_pose);
}

Status KinematicStage::Serve(double t, const Pose& pose, const Velocity& velocity,
                             const DesiredMotion& desired, bool given, VelocityCommand* command,
                             const Eigen::Matrix2d* velocity_cov, bool has_pose) {
  Status s = Check(t, pose, velocity, has_pose);
  // A given desired motion is a reading (finite and in range); the carried reference's is the
  // file's own, taken wherever it goes (a looping path's unwrapped heading grows), as the
  // combined step takes it.
  if (s == Status::kOk && given) s = CheckDesired(p_->measurement_range, desired);
  if (s == Status::kOk && !given && !Finite(desired)) s = Status::kNonFiniteDesired;
  if (s != Status::kOk) return s;
  if (velocity_cov && !ValidCovariance(*velocity_cov)) return Status::kNonFiniteMeasurement;
  const Data saved = Save();
  st_.sig.desired = desired;
  VelocityCommand out;
  Advance(t, pose, velocity, &out, has_pose,
          velocity_cov ? *velocity_cov : Eigen::Matrix2d::Zero().eval());
  if (!InRange(out) || !InRange(st_.sig) || !InRange(st_.pose_hat)) {
    Restore(saved);
    return Status::kNonFiniteResult;
  }
  *command = out;
  return Status::kOk;
}

Status KinematicStage::StepReference(double t, const Pose& pose, const Velocity& velocity,
                                     VelocityCommand* command, const Eigen::Matrix2d* velocity_cov,
                                     bool has_pose) {
  if (!p_->reference) return Status::kNoReference;
  const Status s = Check(t, pose, velocity, has_pose);
  if (s != Status::kOk) return s;
  const double t_rel = st_.started ? t - st_.t0 : 0.0;
  return Serve(t, pose, velocity, ComputeDesiredMotion(p_->reference->Evaluate(t_rel)), false,
               command, velocity_cov, has_pose);
}

// Expects st_.sig.desired set and the inputs checked.
void KinematicStage::Advance(double t, const Pose& pose, const Velocity& velocity,
                             VelocityCommand* command, bool has_pose,
                             const Eigen::Matrix2d& velocity_cov) {
  const double dt = p_->sample_time;
  const bool bb = p_->structure.kinematic == KinematicLawType::kBioinspired;
  const bool first = !st_.started;
  Elapsed el;
  if (first) {
    st_.started = true;
    st_.t0 = t;
  } else {
    el = ElapsedSince(st_.t_prev, t, dt);
    if (bb) {
      st_.s1 = ShuntingHoldUpdate(p_->gains.kinematic.neuron1, st_.s1, st_.u1, el.hold);
      st_.s2 = ShuntingHoldUpdate(p_->gains.kinematic.neuron2, st_.s2, st_.u2, el.hold);
    }
  }
  const double t_rel = t - st_.t0;
  Eigen::Vector3d p = has_pose
                          ? Eigen::Vector3d(pose.x, pose.y, pose.theta)
                          : Eigen::Vector3d(st_.pose_hat.x, st_.pose_hat.y, st_.pose_hat.theta);
  if (filter_) {
    const Eigen::Vector2d u(st_.velocity_prev.v, st_.velocity_prev.omega);
    filter_->SetInputCovariance(st_.velocity_cov_prev);
    PredictAndCorrect<3>(*filter_, u, t_rel, dt, el.periods, has_pose ? &p : nullptr);
    p = filter_->state();
  }
  st_.pose_hat = {p[0], p[1], p[2]};
  ComputeKinematicStage(p_->structure, p_->gains.kinematic, t_rel, p[0], p[1], p[2], velocity.v,
                        velocity.omega, st_.s1, st_.s2, &st_.sig);
  if (p_->backward_difference) {
    st_.sig.kin.v_r_dot = first ? 0.0 : (st_.sig.kin.v_r - st_.vr_prev) / el.hold;
    st_.sig.kin.omega_r_dot = first ? 0.0 : (st_.sig.kin.omega_r - st_.wr_prev) / el.hold;
  }
  st_.vr_prev = st_.sig.kin.v_r;
  st_.wr_prev = st_.sig.kin.omega_r;
  st_.u1 = st_.sig.e.e1;
  st_.u2 = p_->structure.neuron2_input == Neuron2Input::kE3 ? st_.sig.e.e3 : st_.sig.e.e2;
  st_.t_prev = t;
  st_.velocity_prev = velocity;
  st_.velocity_cov_prev =
      p_->pose_filter.params.velocity_input_cov ? velocity_cov : Eigen::Matrix2d::Zero();
  *command = {st_.sig.kin.v_r, st_.sig.kin.omega_r, st_.sig.kin.v_r_dot, st_.sig.kin.omega_r_dot};
}

// ---------------------------------------------------------------------------------------------
// Dynamic stage

DynamicStage::DynamicStage(const ControllerParams& params, const FilterFaults* faults)
    : DynamicStage(ValidatedModel(params), faults) {}

DynamicStage::DynamicStage(std::shared_ptr<const ControllerParams> model,
                           const FilterFaults* faults)
    : p_(std::move(model)) {
  filter_ = MakeFilter(p_->velocity_filter.kind,
                       VelocityModel(p_->robot, p_->sample_time,
                                     faults ? faults->velocity : std::vector<ModelFault<2>>{}),
                       p_->velocity_filter.params, "estimation.velocity_filter");
  initial_ = Save();
}

void DynamicStage::Reset() { Restore(initial_); }

Status DynamicStage::Check(double t, const Velocity& velocity, bool has_velocity) const {
  const Status s = CheckTime(st_.started, st_.t_prev, t, p_->sample_time);
  if (s != Status::kOk) return s;
  if (!st_.started && !has_velocity) return Status::kNoMeasurement;
  if (has_velocity && !Finite(velocity)) return Status::kNonFiniteMeasurement;
  if (has_velocity && !Plausible(p_->measurement_range, velocity))
    return Status::kImplausibleMeasurement;
  return Status::kOk;
}

void DynamicStage::Estimate(double t, const Velocity& velocity, bool has_velocity) {
  const double dt = p_->sample_time;
  Elapsed el;
  if (!st_.started) {
    st_.started = true;
    st_.t0 = t;
  } else {
    el = ElapsedSince(st_.t_prev, t, dt);
    if (p_->structure.dynamic == DynamicLawType::kBioinspiredSmc) {
      st_.s4 = ShuntingHoldUpdate(p_->gains.dynamic.neuron4, st_.s4, st_.u4, el.hold);
      st_.s5 = ShuntingHoldUpdate(p_->gains.dynamic.neuron5, st_.s5, st_.u5, el.hold);
    }
  }
  const double t_rel = t - st_.t0;
  Eigen::Vector2d q = has_velocity ? Eigen::Vector2d(velocity.v, velocity.omega)
                                   : Eigen::Vector2d(st_.q_hat.v, st_.q_hat.omega);
  if (filter_) {
    const Eigen::Vector2d u(st_.tau_prev.left, st_.tau_prev.right);
    PredictAndCorrect<2>(*filter_, u, t_rel, dt, el.periods, has_velocity ? &q : nullptr);
    q = filter_->state();
  }
  st_.q_hat = {q[0], q[1]};
  st_.t_prev = t;
}

void DynamicStage::Command(const VelocityCommand& c, ControlSignals<double>* sig) {
  sig->kin.v_r = c.v_r;
  sig->kin.omega_r = c.omega_r;
  sig->kin.v_r_dot = c.v_r_dot;
  sig->kin.omega_r_dot = c.omega_r_dot;
  ComputeDynamicStage(p_->robot, p_->structure, p_->gains.dynamic, st_.q_hat.v, st_.q_hat.omega,
                      st_.s4, st_.s5, sig);
  st_.u4 = sig->e4;
  st_.u5 = sig->e5;
  st_.tau_prev = sig->tau;
  st_.sig = *sig;
}

Status DynamicStage::Step(double t, const VelocityCommand& command, const Velocity& velocity,
                          WheelTorques<double>* torque, bool has_velocity) {
  Status s = Check(t, velocity, has_velocity);
  // The command is taken as the kinematic stage produced it (finite; what it leaves is held to
  // kMaxStateMagnitude after the fact), as the combined step takes its own: a range check here
  // would refuse, where the combined step does not, a law's v_r beyond the robot's speed while
  // an error is large, or a backward difference's rate at a path's jump.
  if (s == Status::kOk && !Finite(command)) s = Status::kNonFiniteDesired;
  if (s != Status::kOk) {
    *torque = st_.tau_prev;
    return s;
  }
  const Data saved = Save();
  Estimate(t, velocity, has_velocity);
  ControlSignals<double> sig = st_.sig;
  Command(command, &sig);
  if (!InRange(sig) || !InRange(st_.q_hat)) {
    Restore(saved);
    *torque = st_.tau_prev;
    return Status::kNonFiniteResult;
  }
  *torque = sig.tau;
  return Status::kOk;
}

// ---------------------------------------------------------------------------------------------
// Both stages

Controller::Controller(const ControllerParams& params, const FilterFaults* faults)
    : Controller(ValidatedModel(params), faults) {}

Controller::Controller(std::shared_ptr<const ControllerParams> model, const FilterFaults* faults)
    : kin_(model, faults), dyn_(model, faults) {}

void Controller::Reset() {
  kin_.Reset();
  dyn_.Reset();
  sig_ = ControlSignals<double>{};
}

Status Controller::Step(double t, const Measurement& z, WheelTorques<double>* torque) {
  return Run(t, z, nullptr, torque);
}

Status Controller::StepDesired(double t, const Measurement& z, const DesiredMotion& desired,
                               WheelTorques<double>* torque) {
  return Run(t, z, &desired, torque);
}

Status Controller::Run(double t, const Measurement& z, const DesiredMotion* desired,
                       WheelTorques<double>* torque) {
  // Every check before anything changes: a refused call leaves the state as it was.
  Status s = kin_.Check(t, z.pose, z.velocity, z.has_pose, z.has_velocity);
  if (s == Status::kOk) s = dyn_.Check(t, z.velocity, z.has_velocity);
  if (s == Status::kOk && desired) s = CheckDesired(kin_.p_->measurement_range, *desired);
  if (s == Status::kOk && !desired && !kin_.p_->reference) s = Status::kNoReference;
  if (s != Status::kOk) {
    *torque = dyn_.st_.tau_prev;
    return s;
  }
  const KinematicStage::Data kin_saved = kin_.Save();
  const DynamicStage::Data dyn_saved = dyn_.Save();
  const ControlSignals<double> sig_saved = sig_;

  const double t_rel = kin_.st_.started ? t - kin_.st_.t0 : 0.0;
  kin_.st_.sig.desired =
      desired ? *desired : ComputeDesiredMotion(kin_.p_->reference->Evaluate(t_rel));
  dyn_.Estimate(t, z.velocity, z.has_velocity);
  VelocityCommand command;
  kin_.Advance(t, z.pose, dyn_.st_.q_hat, &command, z.has_pose, velocity_covariance());
  sig_ = kin_.st_.sig;
  dyn_.Command(command, &sig_);
  if (!InRange(sig_) || !InRange(kin_.st_.pose_hat) || !InRange(dyn_.st_.q_hat)) {
    kin_.Restore(kin_saved);
    dyn_.Restore(dyn_saved);
    sig_ = sig_saved;
    *torque = dyn_.st_.tau_prev;
    return Status::kNonFiniteResult;
  }
  *torque = sig_.tau;
  return Status::kOk;
}

bool InMeasurementRange(const MeasurementRange& range, const Pose& pose, const Velocity& velocity) {
  return Plausible(range, pose) && Plausible(range, velocity);
}

std::string TrialStepProblem(const ControllerParams& params) {
  Controller c(params);
  const DesiredMotion d =
      params.reference ? ComputeDesiredMotion(params.reference->Evaluate(0.0)) : DesiredMotion{};
  // 0.1 off toward zero, within the range (a range close to the start must not refuse it).
  const auto off = [](double x, double bound) {
    return std::clamp(x - std::copysign(0.1, x), -bound, bound);
  };
  const MeasurementRange& r = params.measurement_range;
  const Measurement z{{off(d.x, r.position), off(d.y, r.position), off(d.theta, r.heading)},
                      {off(d.v, r.speed), off(d.omega, r.turn_rate)}};
  WheelTorques<double> tau;
  for (int k = 0; k < 2; ++k) {
    const double t = k * params.sample_time;
    const Status s = params.reference ? c.Step(t, z, &tau) : c.StepDesired(t, z, d, &tau);
    if (s != Status::kOk)
      return std::string("a trial step ") + (k == 0 ? "at the start" : "one period in") +
             " (the desired motion at t = 0, each measured state 0.1 off it) was " + StatusText(s) +
             ": the parameters give the controller no usable step";
  }
  return "";
}

}  // namespace biotrack::runtime
