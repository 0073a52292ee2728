#include "biotrack/sim/simulator.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "biotrack/config/build.h"
#include "biotrack/control/laws.h"
#include "biotrack/core/error.h"
#include "biotrack/core/random.h"
#include "biotrack/core/stop.h"
#include "biotrack/sim/closed_loop.h"
#include "biotrack/sim/internal/continuous_driver.h"
#include "biotrack/sim/internal/ode_solver.h"
#include "biotrack/sim/internal/plant_hold.h"
#include "biotrack/sim/internal/sensor_faults.h"
#include "biotrack/sim/internal/time_grid.h"

namespace biotrack {

namespace {

using Clock = std::chrono::steady_clock;

// What the C callbacks see: the model, the gains and scratch for the signals.
struct ContinuousData {
  LoopModel model;
  ControllerGains<double> gains;
  LoopSignals<double> signals;
};

int ContinuousRhs(double t, const double* y, double* ydot, void* user) {
  auto* d = static_cast<ContinuousData*>(user);
  ContinuousLoopRhs(d->model, d->gains, t, y, ydot, &d->signals);
  for (int i = 0; i < kLoopStates; ++i)
    if (!std::isfinite(ydot[i])) return 1;  // recoverable: CVODES retries with a smaller step
  return 0;
}

// The sampled plant between samples: torque held, disturbance acting continuously.
struct PlantData {
  PlantParams plant;
  const Disturbance* disturbance = nullptr;
  BodyAccel<double> held{};
};
inline constexpr int kPlantStates = 5;

int PlantRhs(double t, const double* y, double* ydot, void* user) {
  auto* d = static_cast<PlantData*>(user);
  const std::array<double, 2> dist = d->disturbance->Evaluate(t);
  ydot[0] = y[3] * std::cos(y[2]);
  ydot[1] = y[3] * std::sin(y[2]);
  ydot[2] = y[4];
  ydot[3] = d->held.v - d->plant.body.viscous_friction[0] * y[3] + dist[0];
  ydot[4] = d->held.omega - d->plant.body.viscous_friction[1] * y[4] + dist[1];
  for (int i = 0; i < kPlantStates; ++i)
    if (!std::isfinite(ydot[i])) return 1;
  return 0;
}

void FillRow(double t, const double* x, double s1, double s2, double s4, double s5,
             const ControlSignals<double>& s, OutputRow* r) {
  OutputRow& row = *r;
  row.fill(0.0);
  row[kColT] = t;
  row[kColX] = x[0];
  row[kColY] = x[1];
  row[kColTheta] = x[2];
  row[kColV] = x[3];
  row[kColOmega] = x[4];
  row[kColXd] = s.desired.x;
  row[kColYd] = s.desired.y;
  row[kColThetad] = s.desired.theta;
  row[kColE1] = s.e.e1;
  row[kColE2] = s.e.e2;
  row[kColE3] = s.e.e3;
  row[kColE4] = s.e4;
  row[kColE5] = s.e5;
  row[kColVr] = s.kin.v_r;
  row[kColWr] = s.kin.omega_r;
  row[kColTauL] = s.tau.left;
  row[kColTauR] = s.tau.right;
  row[kColS1] = s1;
  row[kColS2] = s2;
  row[kColS4] = s4;
  row[kColS5] = s5;
  row[kColTauLCmd] = s.tau_cmd.left;
  row[kColTauRCmd] = s.tau_cmd.right;
}

// Every state beyond the threshold or non-finite, except the heading (index 2 in both the loop
// and the plant state), which is unwrapped and grows without bound on a circle: it only has to
// stay finite.

// Correlated Gaussian noise with covariance L L^T; fixed size, so a draw allocates nothing.
template <int N>
struct GaussianSource {
  Eigen::Matrix<double, N, N> chol = Eigen::Matrix<double, N, N>::Zero();
  void Init(const Covariance& cov) { chol = Eigen::Matrix<double, N, N>(cov).llt().matrixL(); }
  Eigen::Matrix<double, N, 1> Draw(SplitMix64* rng) const {
    Eigen::Matrix<double, N, 1> u;
    for (int i = 0; i < N; ++i) u[i] = rng->Normal();
    return chol * u;
  }
};

}  // namespace

struct Simulator::Impl {
  ContinuousData continuous;
  PlantData plant;
  std::unique_ptr<OdeSolver> loop_solver, plant_solver;
  OdeSolver::Options loop_options, plant_options;

  OdeSolver& LoopSolver(const OdeSolver::Options& o) {
    if (!loop_solver || o.rtol != loop_options.rtol || o.atol != loop_options.atol ||
        o.bdf != loop_options.bdf) {
      loop_solver = std::make_unique<OdeSolver>(kLoopStates, &ContinuousRhs, &continuous, o);
      loop_options = o;
    }
    return *loop_solver;
  }
  OdeSolver& PlantSolver(const OdeSolver::Options& o) {
    if (!plant_solver || o.rtol != plant_options.rtol || o.atol != plant_options.atol ||
        o.bdf != plant_options.bdf) {
      plant_solver = std::make_unique<OdeSolver>(kPlantStates, &PlantRhs, &plant, o);
      plant_options = o;
    }
    return *plant_solver;
  }

  void RunContinuous(const SimConfig& c, const RunOptions& opt, SimulationResult* res);
  void RunSampled(const SimConfig& c, const RunOptions& opt, SimulationResult* res);
};

Simulator::Simulator() : impl_(std::make_unique<Impl>()) {}
Simulator::~Simulator() = default;

SimulationResult Simulator::Run(const SimConfig& config, const RunOptions& options) {
  SimulationResult res;
  res.trajectory.bioinspired_kinematic =
      config.controller.kinematic.law == KinematicLawType::kBioinspired;
  res.trajectory.bioinspired_dynamic =
      config.controller.dynamic.law == DynamicLawType::kBioinspiredSmc;
  res.trajectory.estimation = config.estimation.enabled;
  res.trajectory.saturating = std::isfinite(config.robot.torque_limit) ||
                              std::isfinite(ResolvedPlant(config).body.torque_limit);
  if (config.simulation.mode == SimulationConfig::Mode::kContinuous)
    impl_->RunContinuous(config, options, &res);
  else
    impl_->RunSampled(config, options, &res);
  return res;
}

SimulationResult Simulate(const SimConfig& config, const RunOptions& options) {
  Simulator sim;
  return sim.Run(config, options);
}

namespace {}  // namespace

void Simulator::Impl::RunContinuous(const SimConfig& c, const RunOptions& opt,
                                    SimulationResult* res) {
  const std::unique_ptr<Reference> reference =
      BuildReference(c.reference, c.base_dir, c.simulation.duration);
  const Disturbance disturbance = BuildDisturbance(c);
  ContinuousData& d = continuous;
  d.model = {c.robot, StructureFromConfig(c.controller), reference.get(), &disturbance,
             ResolvedPlant(c)};
  d.gains = GainsFromConfig(c.controller);
  const SimulationConfig& sc = c.simulation;
  OdeSolver::Options o;
  o.rtol = sc.rtol;
  o.atol = sc.atol;
  o.bdf = sc.method == SimulationConfig::Method::kBdf;
  o.max_steps = 100000;
  OdeSolver& solver = LoopSolver(o);
  solver.ResetCounters();

  const long n = OutputCount(sc);
  const std::vector<double> breaks = MergedBreakpoints(*reference, disturbance, sc.duration);
  double y[kLoopStates] = {c.initial_state.x,
                           c.initial_state.y,
                           c.initial_state.theta,
                           c.initial_state.v,
                           c.initial_state.omega,
                           0,
                           0,
                           0,
                           0};
  double ydot[kLoopStates];
  MetricsAccumulator metrics;
  if (opt.record_trajectory) res->trajectory.rows.reserve(static_cast<size_t>(n) + 1);
  const double torque_limit = AppliedTorqueLimit(d.model);

  auto record = [&](double t) {
    ContinuousLoopRhs(d.model, d.gains, t, y, ydot, &d.signals);
    OutputRow row;
    FillRow(t, y, y[kStS1], y[kStS2], y[kStS4], y[kStS5], d.signals, &row);
    MarkSaturation(torque_limit, &row);
    metrics.Add(row);
    if (opt.on_row) opt.on_row(row);
    ThrowIfStopRequested();  // a StopScope of this thread (core/stop.h)
    if (opt.record_trajectory) res->trajectory.rows.push_back(row);
    res->end_time = t;
  };
  // CVODES on the loop state, as DriveContinuousRun steps it.
  struct Stepper {
    OdeSolver& solver;
    double* y;
    StepOutcome Advance(double t_out) {
      switch (solver.Advance(t_out, y)) {
        case OdeSolver::Status::kOk:
          return StepOutcome::kOk;
        case OdeSolver::Status::kStoppedByRhs:
          return StepOutcome::kStoppedByRhs;
        case OdeSolver::Status::kFailed:
          break;
      }
      return StepOutcome::kFailed;
    }
    void Restart(double t0) { solver.Start(t0, y); }
    void SetStopTime(double t) { solver.SetStopTime(t); }
    double Time() const { return solver.time(); }
    std::string Error() const { return solver.last_error(); }
    long Steps() const { return solver.total_steps(); }
    std::string LastSteps() const { return solver.DescribeLastSteps(kLoopStateNames, kLoopStates); }
    void SetStepLimit(long n) { solver.SetMaxSteps(n); }
  } stepper{solver, y};

  const auto start = Clock::now();
  DriveContinuousRun(sc, breaks, y, kLoopStates, stepper, record, &res->status, &res->message);
  res->solver.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  res->solver.steps = solver.total_steps();
  res->solver.rhs_evaluations = solver.total_rhs_evaluations();
  res->metrics = metrics.metrics();
}

void Simulator::Impl::RunSampled(const SimConfig& c, const RunOptions& opt, SimulationResult* res) {
  const std::shared_ptr<const Reference> reference =
      BuildReference(c.reference, c.base_dir, c.simulation.duration);
  const Disturbance disturbance = BuildDisturbance(c);
  // The controller is the deployed one (runtime/controller.h); faults reach only its filters.
  const runtime::FilterFaults faults = FilterFaultsFromConfig(c);
  runtime::Controller controller(ControllerParamsFromConfig(c, reference), &faults);
  const SimulationConfig& sc = c.simulation;
  SensorFaults sensors(c.faults, c.seed, sc.sample_time);  // measurement faults
  plant.plant = ResolvedPlant(c);
  plant.disturbance = &disturbance;
  OdeSolver::Options o;
  o.rtol = sc.rtol;
  o.atol = sc.atol;
  o.bdf = sc.method == SimulationConfig::Method::kBdf;
  o.max_steps = 100000;
  OdeSolver& solver = PlantSolver(o);
  solver.ResetCounters();

  const bool estimating = c.estimation.enabled;
  const bool exact_plant = sc.plant_integrator == SimulationConfig::PlantIntegrator::kExact;
  long quadrature_pieces = 0;
  SplitMix64 rng(DeriveSeed(c.seed, 0x5a3e));
  GaussianSource<2> w_vel, n_vel;
  GaussianSource<3> w_pose, n_pose;
  double y[kPlantStates] = {c.initial_state.x, c.initial_state.y, c.initial_state.theta,
                            c.initial_state.v, c.initial_state.omega};
  if (estimating) {
    w_vel.Init(c.noise.velocity.process_cov);
    n_vel.Init(c.noise.velocity.meas_cov);
    w_pose.Init(c.noise.pose.process_cov);
    n_pose.Init(c.noise.pose.meas_cov);
  }
  WheelTorques<double> tau{0.0, 0.0};
  MetricsAccumulator metrics;
  ErrorAccumulator perceived(kColE1Hat);
  double sq[5] = {0, 0, 0, 0, 0};
  const long n = OutputCount(sc);
  if (opt.record_trajectory) res->trajectory.rows.reserve(static_cast<size_t>(n) + 1);
  const auto start = Clock::now();

  for (long k = 0; k <= n; ++k) {
    const double t = OutputTime(sc, k, n);
    // What the controller is given: the true state, or with estimation a noisy measurement.
    runtime::Measurement z{{y[0], y[1], y[2]}, {y[3], y[4]}};
    if (estimating) {
      const Eigen::Vector2d nv = n_vel.Draw(&rng);
      const Eigen::Vector3d np = n_pose.Draw(&rng);
      z = {{y[0] + np[0], y[1] + np[1], y[2] + np[2]}, {y[3] + nv[0], y[4] + nv[1]}};
      sensors.Apply(t, &z);
    }
    const runtime::Status status = controller.Step(t, z, &tau);
    const runtime::Measurement seen = controller.estimate();
    if (estimating && status == runtime::Status::kOk) {
      res->velocity_switches += controller.velocity_switched();
      res->pose_switches += controller.pose_switched();
      const double err[5] = {seen.velocity.v - y[3], seen.velocity.omega - y[4], seen.pose.x - y[0],
                             seen.pose.y - y[1], WrapAngle(seen.pose.theta - y[2])};
      for (int i = 0; i < 5; ++i) sq[i] += err[i] * err[i];
    }
    OutputRow row;
    FillRow(t, y, controller.s1(), controller.s2(), controller.s4(), controller.s5(),
            controller.signals(), &row);
    row[kColTauL] = tau.left;  // the torque applied (held if the controller refused)
    row[kColTauR] = tau.right;
    MarkSaturation(AppliedTorqueLimit(c.robot, plant.plant), &row);
    if (estimating) {
      // e1..e5 the true errors (the plant's state), e*_hat the controller's (its estimates).
      const ControlSignals<double>& sig = controller.signals();
      row[kColE1Hat] = row[kColE1];
      row[kColE2Hat] = row[kColE2];
      row[kColE3Hat] = row[kColE3];
      row[kColE4Hat] = row[kColE4];
      row[kColE5Hat] = row[kColE5];
      const TrackingErrors<double> e = ComputeTrackingErrors(sig.desired, y[0], y[1], y[2]);
      row[kColE1] = e.e1;
      row[kColE2] = e.e2;
      row[kColE3] = e.e3;
      row[kColE4] = sig.kin.v_r - y[3];
      row[kColE5] = sig.kin.omega_r - y[4];
      row[kColVHat] = seen.velocity.v;
      row[kColOmegaHat] = seen.velocity.omega;
      row[kColXHat] = seen.pose.x;
      row[kColYHat] = seen.pose.y;
      row[kColThetaHat] = seen.pose.theta;
      const Eigen::Matrix2d pv = controller.velocity_covariance();
      row[kColVVarHat] = pv(0, 0);
      row[kColOmegaVarHat] = pv(1, 1);
      row[kColVOmegaCovHat] = pv(0, 1);
      // A dropout's row has no reading: its measurement cells are nan.
      row[kColVMeas] = z.has_velocity ? z.velocity.v : std::nan("");
      row[kColOmegaMeas] = z.has_velocity ? z.velocity.omega : std::nan("");
      row[kColXMeas] = z.has_pose ? z.pose.x : std::nan("");
      row[kColYMeas] = z.has_pose ? z.pose.y : std::nan("");
      row[kColThetaMeas] = z.has_pose ? z.pose.theta : std::nan("");
    }
    metrics.Add(row);
    if (estimating) perceived.Add(row);
    if (opt.on_row) opt.on_row(row);
    ThrowIfStopRequested();  // a StopScope of this thread (core/stop.h)
    if (opt.record_trajectory) res->trajectory.rows.push_back(row);
    res->end_time = t;
    if (StateDiverged(y, kPlantStates, sc.divergence_threshold)) {
      res->status = RunStatus::kDiverged;
      res->message = DivergenceMessage(t, sc.divergence_threshold);
      break;
    }
    // The plant's own state beyond the controller's measurement range after the first sample:
    // the robot has left what it can be, and the run has diverged (a reading made implausible
    // by a sensor fault alone, or an initial state beyond the range, is the controller's
    // refusal).
    if (status == runtime::Status::kImplausibleMeasurement && k > 0 &&
        !runtime::InMeasurementRange(c.controller.measurement_range, {y[0], y[1], y[2]},
                                     {y[3], y[4]})) {
      res->status = RunStatus::kDiverged;
      res->message = "at t = " + std::to_string(t) +
                     " s the robot's state left the controller's measurement_range (diverged)";
      break;
    }
    if (status != runtime::Status::kOk) {
      res->status = RunStatus::kControllerRefused;
      res->message =
          "at t = " + std::to_string(t) + " s the controller " + runtime::StatusText(status);
      break;
    }
    if (k == n) break;

    // Hold the torque over [t, t + dt] and integrate the plant.
    // The plant: its own torque limit, Mbar^-1 Bbar and bias; friction acts inside the hold.
    plant.held = TorqueToAccel(plant.plant.body, SaturateTorques(plant.plant.body, tau));
    plant.held.v += plant.plant.body.accel_bias[0];
    plant.held.omega += plant.plant.body.accel_bias[1];
    const double t_next = OutputTime(sc, k + 1, n);
    OdeSolver::Status st = OdeSolver::Status::kOk;
    if (exact_plant) {
      PlantState ps{y[0], y[1], y[2], y[3], y[4]};
      quadrature_pieces += AdvancePlantHeld(disturbance, plant.held,
                                            plant.plant.body.viscous_friction, t, t_next - t, &ps);
      y[0] = ps.x;
      y[1] = ps.y;
      y[2] = ps.theta;
      y[3] = ps.v;
      y[4] = ps.omega;
      if (StateDiverged(y, kPlantStates, kInf)) st = OdeSolver::Status::kStoppedByRhs;
    } else {
      solver.Start(t, y);
      solver.SetStopTime(t_next);
      st = solver.Advance(t_next, y);
    }
    if (st != OdeSolver::Status::kOk) {
      res->status = StateDiverged(y, kPlantStates, sc.divergence_threshold) ||
                            st == OdeSolver::Status::kStoppedByRhs
                        ? RunStatus::kDiverged
                        : RunStatus::kIntegratorFailed;
      res->message = "at t = " + std::to_string(solver.time()) + " s: " + solver.last_error();
      break;
    }
    if (estimating) {  // process noise, once per sample (docs/theory.md 5.8)
      const Eigen::Vector2d wv = w_vel.Draw(&rng);
      const Eigen::Vector3d wp = w_pose.Draw(&rng);
      y[3] += wv[0];
      y[4] += wv[1];
      y[0] += wp[0];
      y[1] += wp[1];
      y[2] += wp[2];
    }
  }
  res->solver.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  // With the exact plant, "steps" counts quadrature sub-intervals and "rhs_evaluations" the
  // Gauss-Legendre nodes evaluated (6 per sub-interval).
  res->solver.steps = exact_plant ? quadrature_pieces : solver.total_steps();
  res->solver.rhs_evaluations =
      exact_plant ? 6 * quadrature_pieces : solver.total_rhs_evaluations();
  res->metrics = metrics.metrics();
  if (estimating) res->metrics_perceived = perceived.metrics();
  if (estimating && metrics.metrics().samples > 0) {
    const double m = static_cast<double>(metrics.metrics().samples);
    res->rmse = {std::sqrt(sq[0] / m), std::sqrt(sq[1] / m), std::sqrt(sq[2] / m),
                 std::sqrt(sq[3] / m), std::sqrt(sq[4] / m), metrics.metrics().samples};
  }
}

}  // namespace biotrack
