// The closed-loop simulator against closed forms, the paper's identities and itself.
#include "biotrack/sim/simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "biotrack/config/config_io.h"
#include "biotrack/sim/internal/ode_solver.h"
#include "test_util.h"

namespace biotrack {
namespace {

using testing::SourcePath;

SimConfig Paper(const std::string& name) {
  return LoadSimConfig(SourcePath("configs/paper/" + name));
}

int Decay(double, const double* y, double* ydot, void*) {
  ydot[0] = -2.0 * y[0];
  ydot[1] = y[0] - y[1];
  return 0;
}

TEST(OdeSolver, ExponentialDecayToTolerance) {
  // y0' = -2 y0, y1' = y0 - y1 from (1, 0): y0 = e^-2t, y1 = e^-t - e^-2t. Global error of a
  // controlled run stays within a small multiple of rtol (100x here, over 3 time constants).
  for (bool bdf : {false, true}) {
    OdeSolver::Options o;
    o.rtol = 1e-10;
    o.atol = 1e-14;
    o.bdf = bdf;
    OdeSolver s(2, &Decay, nullptr, o);
    const double y0[2] = {1.0, 0.0};
    double y[2];
    for (int run = 0; run < 2; ++run) {  // the second run reuses the memory (CVodeReInit)
      s.Start(0.0, y0);
      for (double t : {0.5, 1.0, 3.0}) {
        ASSERT_EQ(s.Advance(t, y), OdeSolver::Status::kOk);
        EXPECT_NEAR(y[0], std::exp(-2 * t), 1e-8 * std::exp(-2 * t));
        EXPECT_NEAR(y[1], std::exp(-t) - std::exp(-2 * t), 1e-8 * std::exp(-t));
      }
    }
  }
}

struct HeldInput {
  double u = 0;
};
int FirstOrderWithHeldInput(double, const double* y, double* ydot, void* user) {
  ydot[0] = -3.0 * y[0] + static_cast<HeldInput*>(user)->u;
  ydot[1] = 0.0;
  return 0;
}

TEST(OdeSolver, ZeroOrderHoldRecursion) {
  // x' = -a x + u with u held over each sample and the solver restarted at every sample (as the
  // sampled loop does) must follow the exact discretisation
  //   x[k+1] = exp(-a dt) x[k] + (1 - exp(-a dt)) / a * u[k]
  // to the integrator's tolerance (rtol 1e-10: 1e-9 over 50 restarts).
  HeldInput in;
  OdeSolver::Options o;
  o.rtol = 1e-10;
  o.atol = 1e-14;
  OdeSolver s(2, &FirstOrderWithHeldInput, &in, o);
  const double a = 3.0, dt = 0.1;
  double y[2] = {1.0, 0.0}, exact = 1.0;
  for (int k = 0; k < 50; ++k) {
    in.u = std::sin(0.7 * k) * 4.0;
    s.Start(k * dt, y);
    s.SetStopTime((k + 1) * dt);
    ASSERT_EQ(s.Advance((k + 1) * dt, y), OdeSolver::Status::kOk);
    exact = std::exp(-a * dt) * exact + (1 - std::exp(-a * dt)) / a * in.u;
    ASSERT_NEAR(y[0], exact, 1e-9) << k;
  }
}

TEST(Simulator, AStiffLoopEndsOnItsStepBudgetNotMinutesLater) {
  // A plant of 1e-9 kg makes the continuous circle stiff (about 1.2 M steps per simulated
  // second: 13 s for 7 s of it); the budget, 1e4 steps per simulated second over at least one
  // second, ends it at the first output row past 1e4 steps.
  SimConfig c = Paper("circle_bb_bsmc.yaml");
  c.plant.mass = 1e-9;
  ASSERT_EQ(MaxStepsPerSecond(c.simulation), 1e4);  // the default: the key is absent
  // ... and not written, so every config's text, and the campaign and problem hashes made of
  // it, stay what they were before the key existed.
  EXPECT_EQ(SimConfigToYaml(c).find("max_steps_per_second"), std::string::npos);
  const SimulationResult r = Simulate(c, NoTrajectory());
  EXPECT_EQ(r.status, RunStatus::kIntegratorFailed) << r.message;
  EXPECT_NE(r.message.find("simulation.max_steps_per_second"), std::string::npos) << r.message;
  EXPECT_GT(r.solver.steps, 10000);
  EXPECT_LT(r.end_time, 1.0);  // within the first simulated second
  // The rule is steps > rate * max(t, 1): the paper circle needs a rate of 153 (its first
  // second's 150 steps or so; bisected with the command, `--set
  // simulation.max_steps_per_second=N`): it runs to its end under 160 and stops under 145 once
  // its steps pass 145 max(t, 1).
  SimConfig paper = Paper("circle_bb_bsmc.yaml");
  paper.simulation.max_steps_per_second = 160;
  EXPECT_EQ(Simulate(paper, NoTrajectory()).status, RunStatus::kOk);
  paper.simulation.max_steps_per_second = 145;
  const SimulationResult tight = Simulate(paper, NoTrajectory());
  EXPECT_EQ(tight.status, RunStatus::kIntegratorFailed);
  EXPECT_GT(static_cast<double>(tight.solver.steps), 145 * std::max(tight.end_time, 1.0));
  // .inf never stops a run: the stiff one goes on past where the budget stopped it (0.05 s of
  // it, about 60 000 steps).
  c.simulation.max_steps_per_second = std::numeric_limits<double>::infinity();
  c.simulation.duration = 0.05;
  const SimulationResult free_run = Simulate(c, NoTrajectory());
  EXPECT_GT(free_run.solver.steps, r.solver.steps);
  EXPECT_NEAR(free_run.end_time, 0.05, 1e-12);
}

// The SMC with a boundary layer phi = 1e-7 (its default 1) switches at nearly every step once it
// slides (from t = 0.5 s on the paper circle): steps of 2e-8 s at order 1. Its run ends on the
// budget, whose message names the state with the largest error, and within one output interval:
// a single interval used to run until CVODES's own 100 000 steps per call, with a message
// naming neither the budget nor a state, and so did a run with the budget at .inf.
TEST(Simulator, ASwitchingLoopEndsOnItsBudgetWithinAnIntervalAndNamesTheState) {
  SimConfig c = Paper("circle_cb_smc.yaml");
  c.controller.dynamic.phi4 = c.controller.dynamic.phi5 = 1e-7;
  const SimulationResult r = Simulate(c, NoTrajectory());
  EXPECT_EQ(r.status, RunStatus::kIntegratorFailed) << r.message;
  EXPECT_NE(r.message.find("simulation.max_steps_per_second"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("the largest error in state omega"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("at order 1"), std::string::npos) << r.message;
  EXPECT_EQ(r.solver.steps, 10001);  // the budget over the first second, 1e4, and one more
  // .inf: one interval takes more than 100 000 steps (0.50 to 0.51 s), and the run goes on.
  c.simulation.max_steps_per_second = std::numeric_limits<double>::infinity();
  c.simulation.duration = 0.52;
  const SimulationResult free_run = Simulate(c, NoTrajectory());
  EXPECT_EQ(free_run.status, RunStatus::kOk) << free_run.message;
  EXPECT_GT(free_run.solver.steps, 100000);
}

// The key's help says the shipped continuous configs (every simulation config under configs/ but
// the tuning problems) need at most 178 steps per simulated second
// (the Fig. 7 BB config, at rtol 3e-11 under its sinusoid; bisected with the command, `--set
// simulation.max_steps_per_second=N`: it fails at 176).
TEST(Simulator, EveryShippedContinuousConfigRunsWithinTheDocumentedRate) {
  int continuous = 0;
  std::vector<std::filesystem::path> files;
  for (const char* dir : {"configs/paper", "configs/plant", "configs/model", "configs/estimation",
                          "configs/warehouse", "configs/campaign"})
    for (const auto& entry : std::filesystem::directory_iterator(testing::SourcePath(dir)))
      files.push_back(entry.path());
  for (const auto& path : files) {
    if (path.extension() != ".yaml") continue;
    SimConfig c = LoadSimConfig(path.string());
    if (c.simulation.mode != SimulationConfig::Mode::kContinuous) continue;
    ++continuous;
    c.simulation.max_steps_per_second = 178;
    EXPECT_EQ(Simulate(c, NoTrajectory()).status, RunStatus::kOk) << path;
  }
  EXPECT_GE(continuous, 8);  // configs/paper's 5, the heavier plant, model/'s configs
}

TEST(Simulator, CsvReferenceFollowsItsPoints) {
  // A CSV of timed points on the paper circle: the spline reference matches the circle to its
  // interpolation error (h = 0.05 s on a radius-3 circle: h^4/384 * 3 ~ 5e-8; 1e-6 margin), so
  // the tracking errors of the two runs agree closely.
  const std::string dir = testing::TempDir("csv-reference");
  {
    std::ofstream f(dir + "/path.csv");
    f.precision(17);
    f << "t,x,y\n";
    for (int k = 0; k <= 500; ++k) {
      const double t = 0.05 * k;
      f << t << "," << 3 + 3 * std::sin(t) << "," << 3 - 3 * std::cos(t) << "\n";
    }
  }
  SimConfig circle = Paper("circle_bb_bsmc.yaml");
  circle.simulation.duration = 10.0;
  SimConfig csv = circle;
  csv.reference.type = ReferenceConfig::Type::kCsv;
  csv.reference.file = "path.csv";
  csv.base_dir = dir;
  const SimulationResult a = Simulate(circle), b = Simulate(csv);
  ASSERT_TRUE(b.ok()) << b.message;
  // The natural spline's free ends differ from the circle near t = 0 (zero curvature there),
  // so compare the references after 1 s, and require both loops to converge (the transients
  // differ: the spline's omega_d starts near 0 instead of 1).
  for (size_t k = 100; k < a.trajectory.rows.size(); ++k) {
    ASSERT_NEAR(a.trajectory.rows[k][kColXd], b.trajectory.rows[k][kColXd], 1e-6) << k;
    ASSERT_NEAR(a.trajectory.rows[k][kColYd], b.trajectory.rows[k][kColYd], 1e-6) << k;
    ASSERT_NEAR(WrapAngle(a.trajectory.rows[k][kColThetad] - b.trajectory.rows[k][kColThetad]), 0.0,
                1e-5)
        << k;
  }
  const OutputRow& end = b.trajectory.rows.back();
  const OutputRow& start = b.trajectory.rows.front();
  EXPECT_LT(std::hypot(end[kColE1], end[kColE2]), 0.05 * std::hypot(start[kColE1], start[kColE2]));
}

TEST(Simulator, ZeroErrorStaysZero) {
  // Starting on the reference with its velocities and no ramp, every error is an equilibrium:
  // the loop must stay there to the integrator's accuracy: rtol 1e-8 on states of size ~6 over
  // 20 s of accumulation gives errors of a few 1e-8, so 1e-7.
  SimConfig c = Paper("circle_bb_bsmc.yaml");
  c.controller.kinematic.ramp_time_constant = 0.0;
  c.initial_state = {3.0, 0.0, 0.0, 3.0, 1.0};  // x_d(0) = (3, 0), heading 0, v_d = 3, w_d = 1
  const SimulationResult r = Simulate(c);
  ASSERT_TRUE(r.ok()) << r.message;
  for (const OutputRow& row : r.trajectory.rows)
    for (int col : {kColE1, kColE2, kColE3, kColE4, kColE5}) ASSERT_NEAR(row[col], 0.0, 1e-7);
}

TEST(Simulator, BioinspiredCommandsAreBounded) {
  // Claim C7 / Remark 1: |v_r| <= k1 max(B1, D1) + v_d, for the circle (v_d = 3) and the step
  // path (v_d = 1). Holds exactly (the neuron stays inside [-D, B]).
  for (const char* name : {"circle_bb_bsmc.yaml", "step_path_bb_bsmc.yaml"}) {
    const SimConfig c = Paper(name);
    const SimulationResult r = Simulate(c);
    ASSERT_TRUE(r.ok());
    const double vd = c.reference.type == ReferenceConfig::Type::kCircle ? 3.0 : 1.0;
    EXPECT_LE(r.metrics.max_abs.vr, c.controller.kinematic.k1 * 2.0 + vd) << name;
    for (const OutputRow& row : r.trajectory.rows) {
      ASSERT_LE(row[kColS1], 2.0);
      ASSERT_GE(row[kColS1], -2.0);
    }
  }
}

// Sign changes of the left torque's increments over t >= 10 s, and their count.
std::pair<int, int> TorqueIncrementSignChanges(const SimulationResult& r) {
  std::vector<double> d;
  const auto& rows = r.trajectory.rows;
  for (size_t k = 1; k < rows.size(); ++k)
    if (rows[k - 1][kColT] >= 10.0 - 1e-9) d.push_back(rows[k][kColTauL] - rows[k - 1][kColTauL]);
  int changes = 0;
  for (size_t k = 1; k < d.size(); ++k) changes += (d[k] > 0) != (d[k - 1] > 0);
  return {changes, static_cast<int>(d.size()) - 1};
}

TEST(Simulator, TheSmcChattersBelowTheClosedFormBoundaryLayer) {
  // Fig. 4's chattering: the held torque's term C sat(e4 / phi) has the discrete multiplier
  // 1 - C h / phi on e4, outside (-1, 1) for phi < C h / 2 = 2 * 0.01 / 2 = 0.01. The
  // shipped chattering config (phi = 1e-3) flips at every sample over 10-20 s; on either side
  // of the closed form, 5 % away, at every sample or only where a smooth torque turns (5 of 999
  // on the step path: its extrema; 1 % of the samples bounds that).
  const SimConfig chatter = Paper("step_path_cb_smc_chattering.yaml");
  ASSERT_EQ(chatter.controller.dynamic.phi4, 1e-3);
  const auto [changes, of] = TorqueIncrementSignChanges(Simulate(chatter));
  EXPECT_EQ(changes, of);
  EXPECT_GT(of, 990);
  for (const double phi : {0.0095, 0.0105, 1.0}) {
    SimConfig c = Paper("step_path_cb_smc.yaml");
    c.controller.dynamic.phi4 = c.controller.dynamic.phi5 = phi;
    const auto [n, m] = TorqueIncrementSignChanges(Simulate(c));
    if (phi < 0.01) {
      EXPECT_EQ(n, m) << "phi = " << phi;
    } else {
      EXPECT_LT(n, m / 100) << "phi = " << phi;
    }
  }
}

TEST(Simulator, ConventionalSpeedJumps) {
  // Claim C6: CB's v_r(0) = k1 e1 + v_d = 2*3 + 3 = 9 on the circle, and on the step path
  // (variant A) v_r jumps by k1 * 9 = 18 at t = 8 s (e1 jumps by 9 there).
  const SimulationResult circle = Simulate(Paper("circle_cb_smc.yaml"));
  EXPECT_NEAR(circle.trajectory.rows.front()[kColVr], 9.0, 1e-12);
  SimConfig step = Paper("step_path_cb_smc.yaml");
  ASSERT_EQ(step.reference.variant,
            ReferenceConfig::StepVariant::kC);                // the paper's text: no jump in x
  step.reference.variant = ReferenceConfig::StepVariant::kA;  // its printed x = 11 + t
  step.simulation.mode = SimulationConfig::Mode::kContinuous;
  step.simulation.reference_derivative = SimulationConfig::ReferenceDerivative::kAnalytic;
  const SimulationResult r = Simulate(step);
  ASSERT_TRUE(r.ok());
  const auto& rows = r.trajectory.rows;
  // Row 800 is t = 8 (the new branch); the state is continuous, so the jump is k1 * 9 plus the
  // one-sample drift of v_r (|v_r'| * 0.01, well below 0.5).
  EXPECT_NEAR(rows[800][kColT], 8.0, 1e-12);
  EXPECT_NEAR(rows[800][kColVr] - rows[799][kColVr], 18.0, 0.5);
}

TEST(Simulator, SampledLoopApproachesTheContinuousOne) {
  // Noise-free sampled BB+BSMC circle against the continuous loop: the zero-order hold is a
  // first-order approximation, so halving the sample time should halve the deviation (ratio
  // between 1.6 and 2.5 allows for the second-order terms at these sample times).
  SimConfig c = Paper("circle_bb_bsmc.yaml");
  c.simulation.duration = 10.0;
  const SimulationResult cont = Simulate(c);
  double prev = 0;
  for (double dt : {0.004, 0.002, 0.001}) {
    SimConfig s = c;
    s.simulation.mode = SimulationConfig::Mode::kSampled;
    s.simulation.sample_time = dt;
    ValidateSimConfig(&s);
    const SimulationResult r = Simulate(s);
    ASSERT_TRUE(r.ok());
    const OutputRow& a = r.trajectory.rows.back();
    const OutputRow& b = cont.trajectory.rows.back();
    const double dev = std::hypot(a[kColX] - b[kColX], a[kColY] - b[kColY]);
    if (prev > 0) {
      EXPECT_GT(prev / dev, 1.6) << dt;
      EXPECT_LT(prev / dev, 2.5) << dt;
    }
    prev = dev;
  }
  EXPECT_LT(prev, 1e-2);
}

TEST(Simulator, ExactHoldAgreesWithCvodes) {
  // The two sampled plant integrators on the same run: CVODES at rtol 1e-12 is within 1e-9 of
  // the closed form (measured 6e-10 on the step path), so they must agree to 1e-8.
  for (const char* name : {"step_path_cb_smc.yaml", "circle_bb_bsmc.yaml"}) {
    SimConfig a = Paper(name);
    a.simulation.mode = SimulationConfig::Mode::kSampled;
    a.disturbance.type = DisturbanceParams::Type::kSinusoid;
    a.disturbance.amplitude = {0.5, 0.3};
    SimConfig b = a;
    b.simulation.plant_integrator = SimulationConfig::PlantIntegrator::kCvodes;
    b.simulation.rtol = 1e-12;
    b.simulation.atol = 1e-14;
    const SimulationResult ra = Simulate(a), rb = Simulate(b);
    ASSERT_EQ(ra.trajectory.rows.size(), rb.trajectory.rows.size());
    for (size_t k = 0; k < ra.trajectory.rows.size(); ++k)
      for (int col = kColX; col <= kColOmega; ++col)
        ASSERT_NEAR(ra.trajectory.rows[k][col], rb.trajectory.rows[k][col],
                    1e-8 * (1 + std::abs(rb.trajectory.rows[k][col])))
            << name << " row " << k;
  }
}

TEST(Simulator, ReusedSimulatorAndMetricsOnlyRunsAreIdentical) {
  Simulator sim;
  const SimConfig c = Paper("step_path_bb_bsmc.yaml");
  const SimulationResult a = sim.Run(c);
  const SimulationResult b = sim.Run(Paper("circle_cb_smc.yaml"));
  const SimulationResult again = sim.Run(c, NoTrajectory());
  EXPECT_EQ(a.metrics.ise.e1, again.metrics.ise.e1);
  EXPECT_EQ(a.metrics.torque_total_variation, again.metrics.torque_total_variation);
  EXPECT_TRUE(again.trajectory.rows.empty());
  EXPECT_NE(a.metrics.ise.e1, b.metrics.ise.e1);
}

TEST(Simulator, MetricsAreTheTrapezoidRuleOfTheTable) {
  const SimulationResult r = Simulate(Paper("circle_bb_bsmc.yaml"));
  double ise = 0, tv = 0;
  const auto& rows = r.trajectory.rows;
  for (size_t k = 1; k < rows.size(); ++k) {
    const double h = rows[k][kColT] - rows[k - 1][kColT];
    ise +=
        0.5 * h * (rows[k][kColE2] * rows[k][kColE2] + rows[k - 1][kColE2] * rows[k - 1][kColE2]);
    tv += std::abs(rows[k][kColTauL] - rows[k - 1][kColTauL]) +
          std::abs(rows[k][kColTauR] - rows[k - 1][kColTauR]);
  }
  EXPECT_NEAR(r.metrics.ise.e2, ise, 1e-12 * ise);
  EXPECT_NEAR(r.metrics.torque_total_variation, tv, 1e-12 * tv);
}

TEST(Simulator, TheUnwrappedHeadingIsNotADivergence) {
  // On a small circle at 10 rad/s the heading passes 40 rad within 10 s while the other states
  // stay small (|v| <= k1 B1 + v_d = 7, |w| about 10): with a threshold of 20 that is a healthy
  // run, not a divergence.
  for (auto mode : {SimulationConfig::Mode::kContinuous, SimulationConfig::Mode::kSampled}) {
    SimConfig c = Paper("circle_bb_bsmc.yaml");
    c.simulation.mode = mode;
    c.simulation.duration = 10.0;
    c.reference.radius = 0.5;
    c.reference.angular_rate = 10.0;
    c.simulation.divergence_threshold = 20.0;
    const SimulationResult r = Simulate(c);
    EXPECT_EQ(r.status, RunStatus::kOk) << r.message;
    EXPECT_GT(std::abs(r.trajectory.rows.back()[kColTheta]), 20.0);
  }
}

TEST(Simulator, BlowUpEndsWithADivergedStatus) {
  // A constant disturbance above the BSMC margin k4 B4 = 4 (docs/theory.md 4.3) makes e4 grow
  // without bound; with a low divergence threshold the run must stop with status "diverged".
  for (auto mode : {SimulationConfig::Mode::kContinuous, SimulationConfig::Mode::kSampled}) {
    SimConfig c = Paper("circle_bb_bsmc.yaml");
    c.simulation.mode = mode;
    c.disturbance.type = DisturbanceParams::Type::kConstant;
    c.disturbance.value = {6.0, 0.0};
    c.simulation.divergence_threshold = 50.0;
    const SimulationResult r = Simulate(c);
    EXPECT_EQ(r.status, RunStatus::kDiverged);
    EXPECT_LT(r.end_time, c.simulation.duration);
    EXPECT_FALSE(r.message.empty());
  }
}

// A sample the deployed controller refuses is its own outcome, not a divergence: a line 1e200 m
// away gives errors beyond the controller's 1e150 bound at t = 0 while the plant sits at rest.
TEST(Simulator, ASampleTheControllerRefusesEndsWithControllerRefused) {
  SimConfig c = Paper("circle_bb_bsmc.yaml");
  c.simulation.mode = SimulationConfig::Mode::kSampled;
  c.reference = ReferenceConfig{};
  c.reference.type = ReferenceConfig::Type::kLine;
  c.reference.start = {1e200, 0.0};
  const SimulationResult r = Simulate(c);
  EXPECT_EQ(r.status, RunStatus::kControllerRefused);
  EXPECT_EQ(r.end_time, 0.0);
  EXPECT_NE(r.message.find("exceed 1e150"), std::string::npos) << r.message;
}

// A plant whose true state leaves the controller's measurement range has diverged (it is not the
// controller refusing a reading): a constant push of 100 m/s^2, 25 times the BSMC margin, drives
// the sampled circle's turn rate past 50 rad/s. A sensor fault alone beyond the range (outliers
// of 1e7 m on a robot well inside it) is the controller's refusal.
TEST(Simulator, AStateBeyondTheMeasurementRangeHasDivergedAndAFaultyReadingIsRefused) {
  SimConfig c = Paper("circle_bb_bsmc.yaml");
  c.simulation.mode = SimulationConfig::Mode::kSampled;
  c.controller.measurement_range.turn_rate = 50.0;
  c.disturbance.type = DisturbanceParams::Type::kConstant;
  c.disturbance.value = {100.0, 0.0};
  const SimulationResult r = Simulate(c);
  EXPECT_EQ(r.status, RunStatus::kDiverged) << r.message;
  EXPECT_LT(r.end_time, c.simulation.duration);
  EXPECT_NE(r.message.find("left the controller's measurement_range"), std::string::npos)
      << r.message;
  // The same push under the 1e6 default divergence threshold and the default range: diverged too.
  c.controller.measurement_range = MeasurementRange{};
  EXPECT_EQ(Simulate(c).status, RunStatus::kDiverged);

  YAML::Node root = LoadYamlFile(SourcePath("configs/paper/estimation_normal_kf_ukf.yaml"));
  root["faults"] =
      YAML::Load("[{at: 1.0, model: pose, kind: outliers, size: [1e7, 0, 0], rate: 1}]");
  const SimConfig faulty = ParseSimConfig(root, "faulty", SourcePath("configs/paper"), {});
  // An initial state beyond the range is a refusal at t = 0, not a divergence.
  SimConfig far = Paper("circle_bb_bsmc.yaml");
  far.simulation.mode = SimulationConfig::Mode::kSampled;
  far.controller.measurement_range.position = 1.0;
  far.initial_state.x = 2.0;
  const SimulationResult refused = Simulate(far);
  EXPECT_EQ(refused.status, RunStatus::kControllerRefused) << refused.message;
  EXPECT_EQ(refused.end_time, 0.0);
  const SimulationResult f = Simulate(faulty);
  EXPECT_EQ(f.status, RunStatus::kControllerRefused) << f.message;
  EXPECT_NEAR(f.end_time, 1.0, 1e-9);  // the first faulty sample (1e-9: the output grid's sum)
  EXPECT_NE(f.message.find("measurement_range"), std::string::npos) << f.message;
}

// Every outcome is written as one word and read back as itself; any other word is refused.
TEST(RunStatus, EachWordNamesOneStatusAndReadsBack) {
  std::set<std::string> words;
  for (const RunStatus s :
       {RunStatus::kOk, RunStatus::kDiverged, RunStatus::kIntegratorFailed,
        RunStatus::kControllerRefused, RunStatus::kInvalidSample, RunStatus::kCostOverflow}) {
    const std::string w = RunStatusName(s);
    EXPECT_TRUE(words.insert(w).second) << w;
    EXPECT_EQ(w.find_first_of(",\"\n "), std::string::npos) << w;  // a CSV-safe word
    RunStatus back = RunStatus::kOk;
    ASSERT_TRUE(ParseRunStatus(w, &back)) << w;
    EXPECT_EQ(back, s);
  }
  RunStatus back = RunStatus::kDiverged;
  EXPECT_FALSE(ParseRunStatus("OK", &back));
  EXPECT_FALSE(ParseRunStatus("", &back));
  EXPECT_EQ(back, RunStatus::kDiverged);
}

}  // namespace
}  // namespace biotrack
