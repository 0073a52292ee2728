#pragma once
// The per-sample controller that ships: the code a robot runs is the code `biotrack simulate`
// runs in sampled mode (the simulator drives its controller through this class).
//
// One call per control period, at time t with what the robot sensed:
//   1. velocity filter (KF / SIF / ASIF, or none): predict with the torque held since the last
//      call, update with the measured (v, omega)                        -> (v_hat, omega_hat)
//   2. pose filter (EKF / UKF / ESIF / AESIF, or none): predict with the previous call's
//      (v_hat, omega_hat), update with the measured (x, y, theta)       -> pose estimate
//   3. kinematic stage (control/stages.h): desired motion (the reference at t, or given by a
//      planner), errors e1..e3, CB or BB                                -> v_r, omega_r, rates
//   4. dynamic stage: e4, e5, SMC or BSMC, allocation, saturation       -> wheel torques
// Neurons (s1, s2 of BB; s4, s5 of BSMC) advance by the exact hold update between calls: over
// one period their inputs were those of the last call (control/shunting.h). With
// backward_difference the rates of v_r, omega_r are (v_r - v_r,prev) / period (zero on the
// first call) instead of the analytic ones.
//
// Time: t is any clock in seconds; the controller's own time is t - t_first (the first call
// after construction or Reset), which drives the reference, the speed ramp and nothing else.
// A simulation starts at t = 0, so its times are the controller's.
//
// Missed samples: a call more than 1.5 periods after the last one advances the neurons by the
// time that actually elapsed (the exact hold is exact for any length, the torque having been
// held that long) and predicts the filters over round(elapsed / period) periods, at most
// kMaxCatchUpPeriods; backward differences divide by the elapsed time.
//
// Timing: a call between half a period and 1.5 periods after the last counts as one period
// (jitter); one sooner than half a period is refused (kTooEarly: a duplicate, or calls at twice
// the rate, would otherwise advance the neurons and filters by a whole period each), and one
// kMaxGapPeriods periods or more later is refused (kTimeJump: a clock glitch; Reset after a
// real pause).
//
// Plausibility: a measurement beyond the deployment's controller.measurement_range (|x|, |y| <=
// position, |theta| <= heading, |v| <= speed, |omega| <= turn_rate; defaults 1e6 m, 1e6 rad,
// 1e3 m/s, 1e3 rad/s) is refused (kImplausibleMeasurement), and so is a given desired motion
// (pose, speeds, and |v'|, |omega'| <= acceleration, angular_acceleration: 1e4 each;
// kImplausibleDesired): a broken sensor's or planner's 1e20 would otherwise be accepted without
// a torque limit and command a torque of that order. The carried reference's desired motion is
// the file's own and is not checked, nor is a velocity command (the kinematic law's output,
// which may exceed the robot's speed while an error is large), so the two stages apart give the
// combined step's torques for every input; a command arriving from another process is the
// caller's to validate.
//
// Real time: everything is allocated and validated at construction; Step, StepDesired and the
// stages allocate nothing, throw nothing, take no lock and do bounded work. Bad input is
// refused with a status and changes nothing: a non-finite measurement, desired motion or time,
// a time that does not advance, comes too early or jumps ahead, Step without a reference. A
// refused call leaves the torque at the previous command (zero before the first); a call whose
// result would not be finite or would leave an error, command, estimate or torque beyond
// kMaxStateMagnitude (a broken sensor at the edge of double range) is refused after the fact
// and rolled back.
//
// The two stages can run apart, as a ROS 2 robot runs them: the kinematic stage in a Nav2
// controller plugin (pose, velocity -> a Twist of v_r, omega_r) and the dynamic stage in a
// ros2_control effort controller (v_r, omega_r, their rates, measured velocity -> torques).

#include <memory>
#include <string>

#include "biotrack/control/stages.h"
#include "biotrack/estimation/filter_factory.h"
#include "biotrack/estimation/process_model.h"
#include "biotrack/model/robot.h"
#include "biotrack/reference/reference.h"

namespace biotrack::runtime {

/// Status of a call; 0 is success. The C ABI returns these numbers.
enum class Status : int {
  kOk = 0,
  kNonFiniteTime = 1,
  kTimeNotAdvancing = 2,
  kNonFiniteMeasurement = 3,
  kNonFiniteDesired = 4,
  kNoReference = 5,
  kNonFiniteResult = 6,
  // 7 is the C ABI's BIOTRACK_BAD_ARGUMENT (a null pointer), which never reaches this class.
  kTimeJump = 8,        ///< more than kMaxGapPeriods periods after the last accepted call
  kTooEarly = 9,        ///< less than half a period after the last accepted call
  kNoMeasurement = 10,  ///< the first call (after construction or Reset) lacks a measurement
  kImplausibleMeasurement = 11,  ///< a measurement beyond ControllerParams::measurement_range
  kImplausibleDesired = 12,      ///< a given desired motion beyond measurement_range
};
/// A short English description of a status, for logs.
const char* StatusText(Status s);

inline constexpr int kMaxCatchUpPeriods = 10;
/// A call this many periods or more after the last accepted one is refused (kTimeJump): a clock
/// glitch, or a pause after which the robot should Reset. Accepting it would drive the reference
/// that far ahead and, refused or not, every later call at the real time would look like time
/// running backwards.
inline constexpr int kMaxGapPeriods = 1000;
/// What an accepted call may leave in the controller: every error, command, estimate and torque
/// within this magnitude (a measurement at the edge of double range, DBL_MAX as a sensor driver's
/// "no reading", would otherwise be accepted and poison every later call).
inline constexpr double kMaxStateMagnitude = 1e150;

/// One filter: its kind and what it assumes (initial state, P0, W, N, delta_fix, UKF weights).
template <int N>
struct FilterSpec {
  FilterKind kind = FilterKind::kNone;
  FilterParams<N> params;
};

/// Everything the controller needs, plain values. Validate() before constructing.
struct ControllerParams {
  RobotParams robot;  ///< the controller's model of the robot (allocation, velocity filter)
  ControllerStructure structure;
  ControllerGains<double> gains;
  MeasurementRange measurement_range;  ///< beyond it a reading is refused (kImplausible*)
  double sample_time = 0.01;           ///< control period [s]
  bool backward_difference = false;
  FilterSpec<2> velocity_filter;               ///< state (v, omega)
  FilterSpec<3> pose_filter;                   ///< state (x, y, theta)
  std::shared_ptr<const Reference> reference;  ///< null: Step refuses, StepDesired serves

  /// Empty when valid; otherwise a message naming the field, the value and the rule.
  std::string Validate() const;
};

/// Simulation only: model faults of the filters' process models (never of the plant).
struct FilterFaults {
  std::vector<ModelFault<2>> velocity;
  std::vector<ModelFault<3>> pose;
};

struct Pose {
  double x = 0, y = 0, theta = 0;
};
struct Velocity {
  double v = 0, omega = 0;
};
/// What the robot sensed. A group flagged absent (a sensor that delivered no reading this
/// period: a dropout) is not read: its filter predicts without an update, and without a filter
/// the value the last accepted call acted on holds. The first call after construction or Reset
/// needs both (kNoMeasurement otherwise).
struct Measurement {
  Pose pose;
  Velocity velocity;
  bool has_pose = true;
  bool has_velocity = true;
};

/// The kinematic stage's output: what a Nav2 controller plugin returns (as a Twist) and the
/// dynamic stage takes.
struct VelocityCommand {
  double v_r = 0, omega_r = 0, v_r_dot = 0, omega_r_dot = 0;
};

/// Pose filter, BB neurons s1, s2, the kinematic law.
class KinematicStage {
 public:
  explicit KinematicStage(const ControllerParams& params, const FilterFaults* faults = nullptr);
  void Reset();
  /// `pose` as measured, `velocity` as the controller sees it (filtered by the dynamic stage
  /// or by odometry), `desired` from a planner or the reference. `velocity_cov`: the covariance
  /// of `velocity` (the dynamic stage's velocity_covariance(), or odometry's), which the pose
  /// filter's next prediction propagates when its input_uncertainty is velocity_filter; null:
  /// the velocity is taken as exact. A covariance that is not finite, symmetric and positive
  /// semidefinite is refused (kNonFiniteMeasurement). `has_pose` false: no pose reading this
  /// period (a dropout, as Measurement::has_pose), `pose` is not read.
  Status Step(double t, const Pose& pose, const Velocity& velocity, const DesiredMotion& desired,
              VelocityCommand* command, const Eigen::Matrix2d* velocity_cov = nullptr,
              bool has_pose = true);
  /// Step with the reference the controller carries (kNoReference without one).
  Status StepReference(double t, const Pose& pose, const Velocity& velocity,
                       VelocityCommand* command, const Eigen::Matrix2d* velocity_cov = nullptr,
                       bool has_pose = true);

  const ControlSignals<double>& signals() const { return st_.sig; }
  const Pose& pose_estimate() const { return st_.pose_hat; }
  double s1() const { return st_.s1; }
  double s2() const { return st_.s2; }
  bool pose_switched() const { return filter_ && filter_->switched(); }
  bool started() const { return st_.started; }

 private:
  friend class Controller;
  struct State {
    bool started = false;
    double t0 = 0, t_prev = 0;
    double s1 = 0, s2 = 0;  ///< neuron states at the last call
    double u1 = 0, u2 = 0;  ///< their inputs at the last call (e1, e3 or e2)
    double vr_prev = 0, wr_prev = 0;
    Velocity velocity_prev;  ///< the pose filter's input for the next prediction
    /// Its covariance (the velocity filter's P when it has one and the pose filter takes it).
    Eigen::Matrix2d velocity_cov_prev = Eigen::Matrix2d::Zero();
    ControlSignals<double> sig;  ///< of the last accepted call
    Pose pose_hat;
  };
  /// Everything a call changes, as one value (the state and the filter's): Reset and the
  /// rollback of a refused call are one Restore each.
  struct Data {
    State st;
    typename Filter<3>::Snapshot filter;
  };
  KinematicStage(std::shared_ptr<const ControllerParams> model, const FilterFaults* faults);
  Data Save() const { return {st_, filter_ ? filter_->Save() : typename Filter<3>::Snapshot{}}; }
  void Restore(const Data& d) {
    st_ = d.st;
    if (filter_) filter_->Restore(d.filter);
  }
  Status Check(double t, const Pose& pose, const Velocity& velocity, bool has_pose = true,
               bool has_velocity = true) const;
  /// Step on `desired`: `given` by a caller (a reading, checked against the range) or the
  /// carried reference's (the file's own, not).
  Status Serve(double t, const Pose& pose, const Velocity& velocity, const DesiredMotion& desired,
               bool given, VelocityCommand* command, const Eigen::Matrix2d* velocity_cov,
               bool has_pose);
  /// `has_pose` false: a dropout (Measurement).
  void Advance(double t, const Pose& pose, const Velocity& velocity, VelocityCommand* command,
               bool has_pose = true, const Eigen::Matrix2d& velocity_cov = Eigen::Matrix2d::Zero());

  std::shared_ptr<const ControllerParams> p_;  ///< the model, shared with the dynamic stage
  std::unique_ptr<Filter<3>> filter_;
  Data initial_;
  State st_;
};

/// Velocity filter, BSMC neurons s4, s5, the dynamic law and the torque allocation.
class DynamicStage {
 public:
  explicit DynamicStage(const ControllerParams& params, const FilterFaults* faults = nullptr);
  void Reset();
  /// `velocity` as measured; torque [N m] (left, right). `has_velocity` false: no velocity
  /// reading this period (a dropout, as Measurement::has_velocity), `velocity` is not read.
  Status Step(double t, const VelocityCommand& command, const Velocity& velocity,
              WheelTorques<double>* torque, bool has_velocity = true);

  const Velocity& velocity_estimate() const { return st_.q_hat; }
  /// The velocity filter's covariance after the last call, symmetrised (zero without a filter):
  /// what the pose filter propagates and the logs record (cov_v_omega is its one off-diagonal).
  Eigen::Matrix2d velocity_covariance() const {
    if (!filter_) return Eigen::Matrix2d::Zero();
    const Eigen::Matrix2d& P = filter_->covariance();
    return 0.5 * (P + P.transpose());
  }
  const WheelTorques<double>& torque() const { return st_.tau_prev; }
  double s4() const { return st_.s4; }
  double s5() const { return st_.s5; }
  double e4() const { return st_.sig.e4; }
  double e5() const { return st_.sig.e5; }
  bool velocity_switched() const { return filter_ && filter_->switched(); }

 private:
  friend class Controller;
  struct State {
    bool started = false;
    double t0 = 0, t_prev = 0;
    double s4 = 0, s5 = 0, u4 = 0, u5 = 0;
    WheelTorques<double> tau_prev{0.0, 0.0};
    ControlSignals<double> sig;  ///< of the last accepted call
    Velocity q_hat;
  };
  /// As KinematicStage::Data.
  struct Data {
    State st;
    typename Filter<2>::Snapshot filter;
  };
  DynamicStage(std::shared_ptr<const ControllerParams> model, const FilterFaults* faults);
  Data Save() const { return {st_, filter_ ? filter_->Save() : typename Filter<2>::Snapshot{}}; }
  void Restore(const Data& d) {
    st_ = d.st;
    if (filter_) filter_->Restore(d.filter);
  }
  Status Check(double t, const Velocity& velocity, bool has_velocity = true) const;
  /// Filter step: advances time, neurons and the filter; sets the velocity estimate.
  /// `has_velocity` false: a dropout (Measurement).
  void Estimate(double t, const Velocity& velocity, bool has_velocity = true);
  /// Law step on the velocity estimate and the command.
  void Command(const VelocityCommand& command, ControlSignals<double>* sig);

  std::shared_ptr<const ControllerParams> p_;  ///< the model, shared with the kinematic stage
  std::unique_ptr<Filter<2>> filter_;
  Data initial_;
  State st_;
};

/// Both stages in the order of the file comment. The parameters are one validated, immutable
/// model both stages share; what a call changes is each stage's Data, so a call refused after
/// the fact restores both whole.
class Controller {
 public:
  /// `params` must pass Validate() (InputError otherwise); `faults` is for the simulator.
  explicit Controller(const ControllerParams& params, const FilterFaults* faults = nullptr);
  void Reset();
  double period() const { return kin_.p_->sample_time; }
  bool has_reference() const { return kin_.p_->reference != nullptr; }
  /// The model the controller runs (what its parameter table reads).
  const ControllerParams& params() const { return *kin_.p_; }

  /// Follows the carried reference.
  Status Step(double t, const Measurement& z, WheelTorques<double>* torque);
  /// Follows `desired` (x_d, y_d, theta_d, v_d, omega_d, v_d', omega_d').
  Status StepDesired(double t, const Measurement& z, const DesiredMotion& desired,
                     WheelTorques<double>* torque);

  /// The signals of the last accepted call (desired motion, errors, v_r, omega_r, e4, e5,
  /// torques), the neuron states it used, and the estimates it acted on.
  const ControlSignals<double>& signals() const { return sig_; }
  double s1() const { return kin_.s1(); }
  double s2() const { return kin_.s2(); }
  double s4() const { return dyn_.s4(); }
  double s5() const { return dyn_.s5(); }
  Measurement estimate() const { return {kin_.pose_estimate(), dyn_.velocity_estimate()}; }
  /// The velocity filter's covariance after the last call (zero without a velocity filter).
  Eigen::Matrix2d velocity_covariance() const { return dyn_.velocity_covariance(); }
  bool velocity_switched() const { return dyn_.velocity_switched(); }
  bool pose_switched() const { return kin_.pose_switched(); }
  const WheelTorques<double>& torque() const { return dyn_.torque(); }

 private:
  Controller(std::shared_ptr<const ControllerParams> model, const FilterFaults* faults);
  Status Run(double t, const Measurement& z, const DesiredMotion* desired,
             WheelTorques<double>* torque);
  KinematicStage kin_;
  DynamicStage dyn_;
  ControlSignals<double> sig_;
};

/// True when the pose and velocity lie within the range (the check a measurement passes).
bool InMeasurementRange(const MeasurementRange& range, const Pose& pose, const Velocity& velocity);

/// Empty when a controller of `params` (which pass Validate) takes its first two steps, one
/// period apart, from the desired motion at t = 0 (the reference's, or rest at the origin
/// without one) with every measured state 0.1 (m, rad, m/s, rad/s) off it toward zero, within
/// the measurement range; otherwise what refused them. Parameters at the edge of double range (a
/// mass of 5e-324, gains of 1e308) pass Validate, yet no step on them gives a finite torque: a
/// deployment is refused on them.
std::string TrialStepProblem(const ControllerParams& params);

}  // namespace biotrack::runtime
