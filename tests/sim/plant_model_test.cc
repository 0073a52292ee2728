// The `plant:` block (the real robot, apart from the controller's `robot:` model): its config,
// the exact held-torque hold with viscous friction, and the closed loop's steady state under a
// mismatch, against closed forms; the friction and bias of the controller's model
// (robot.viscous_friction, robot.accel_bias), which it compensates and its velocity filter
// predicts with.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/model/disturbance.h"
#include "biotrack/sim/internal/plant_hold.h"
#include "biotrack/sim/simulator.h"
#include "test_util.h"

namespace biotrack {
namespace {

using testing::SourcePath;

SimConfig FromYaml(const std::string& text, const std::vector<Override>& overrides = {}) {
  YAML::Node root = YAML::Load(text);
  for (const auto& o : overrides) ApplyOverride(root, o);
  return ParseSimConfig(root, "test.yaml", ".", overrides);
}

TEST(PlantConfig, AbsentKeysFallBackToTheRobot) {
  const SimConfig c = FromYaml(
      "robot: {mass: 4.0, inertia: 0.2, torque_limit: 3.0}\n"
      "plant: {mass: 6.0, viscous_friction: [0.3, 0.1]}\n");
  const PlantParams p = ResolvedPlant(c);
  EXPECT_EQ(p.body.mass, 6.0);
  EXPECT_EQ(p.body.inertia, 0.2);
  EXPECT_EQ(p.body.torque_limit, 3.0);
  EXPECT_EQ(p.body.half_track, c.robot.half_track);
  EXPECT_EQ(p.body.viscous_friction[0], 0.3);
  EXPECT_EQ(p.body.viscous_friction[1], 0.1);
  EXPECT_TRUE(PlantDiffers(c));
  // The controller's model is untouched.
  EXPECT_EQ(c.robot.mass, 4.0);
  // Without a plant block the plant is the robot, also after --set robot.* (nothing resolved
  // at load time).
  const SimConfig d = FromYaml("robot: {mass: 4.0}\n", {ParseOverride("robot.mass=7.5")});
  EXPECT_EQ(ResolvedPlant(d).body.mass, 7.5);
  EXPECT_FALSE(PlantDiffers(d));
  const SimConfig e = FromYaml("{}\n", {ParseOverride("plant.inertia=0.4")});
  EXPECT_EQ(ResolvedPlant(e).body.inertia, 0.4);
  EXPECT_EQ(e.robot.inertia, RobotParams{}.inertia);
}

TEST(PlantConfig, WrittenBackOnlyWithTheKeysGiven) {
  const SimConfig c = FromYaml("plant: {inertia: 0.3}\n");
  const std::string yaml = SimConfigToYaml(c);
  const YAML::Node n = YAML::Load(yaml);
  EXPECT_TRUE(n["plant"]["inertia"]);
  EXPECT_FALSE(n["plant"]["mass"]);  // still falls back to robot.mass after a round trip
  const SimConfig back = ParseSimConfig(n, "back.yaml", ".", {});
  EXPECT_EQ(ResolvedPlant(back).body.inertia, 0.3);
  EXPECT_TRUE(std::isnan(back.plant.mass));
}

TEST(PlantConfig, BadValuesNameTheKey) {
  for (const char* text : {"plant: {mass: -1}\n", "plant: {viscous_friction: [0.1, -0.2]}\n",
                           "plant: {viscous_friction: 0.1}\n", "plant: {mas: 3}\n"}) {
    try {
      FromYaml(text);
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("plant."), std::string::npos) << e.what();
    }
  }
}

TEST(LagIntegrals, MatchQuadrature) {
  // int_0^s e^(lambda (s-u)) e^(i f u) du and its integral against composite Simpson with 20000
  // panels (truncation ~1e-18 for these smooth integrands; the sum of 2e4 terms carries ~2e4 eps
  // ~ 2e-12 relative round-off, hence 1e-11), across both branches of the evaluation
  // (small arguments: series; large: recursions) and a full period (f s = 2 pi).
  const double cases[][3] = {{-0.5, 0.0, 0.3},  {-3.0, 0.0, 2.0},     {-1e-6, 2.0, 0.4},
                             {-2.0, 7.0, 0.5},  {-0.1, 2 * kPi, 1.0}, {-40.0, 0.3, 0.2},
                             {-1e-9, 0.0, 1e-3}};
  for (const auto& cs : cases) {
    const double lambda = cs[0], f = cs[1], s = cs[2];
    const int n = 20000;
    std::complex<double> once = 0.0, twice = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double u = s * i / n;
      const double w = ((i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2)) * s / (3.0 * n);
      const std::complex<double> g = std::polar(1.0, f * u);
      once += w * std::exp(lambda * (s - u)) * g;
      // twice = int_0^s int_0^v e^(lambda (v-u)) g(u) du dv = int_0^s g(u) (1 - e^(lambda (s-u)))
      // / (-lambda) du, i.e. (s - u) phi1(lambda (s - u)).
      const double r = s - u;
      const double phi = std::abs(lambda * r) < 1e-8 ? r : std::expm1(lambda * r) / lambda;
      twice += w * phi * g;
    }
    const LagIntegrals li = LagOfExponential(lambda, f, s);
    EXPECT_NEAR(std::abs(li.once - once), 0.0, 1e-11 * s) << lambda << " " << f << " " << s;
    EXPECT_NEAR(std::abs(li.twice - twice), 0.0, 1e-11 * s * s) << lambda << " " << f << " " << s;
    if (f == 0.0) {  // the real path: no imaginary part at all
      EXPECT_EQ(li.once.imag(), 0.0);
      EXPECT_EQ(li.twice.imag(), 0.0);
    }
  }
}

TEST(PlantHold, FrictionClosedForm) {
  // Constant acceleration a, friction b, no turn: v(h) = v0 e^(-b h) + a (1 - e^(-b h)) / b and
  // the distance int_0^h v = v0 (1 - e^(-b h))/b + a (h - (1 - e^(-b h))/b) / b along theta.
  const double v0 = 0.7, a = 1.5, b = 0.8, h = 0.6, th = 0.4;
  PlantState s{0.0, 0.0, th, v0, 0.0};
  AdvancePlantHeld(Disturbance(), BodyAccel<double>{a, 0.0}, {b, 0.3}, 0.0, h, &s);
  const double e = std::exp(-b * h), p1 = (1 - e) / b;
  EXPECT_NEAR(s.v, v0 * e + a * p1, 1e-15);
  const double dist = v0 * p1 + a * (h - p1) / b;
  EXPECT_NEAR(s.x, dist * std::cos(th), 1e-14);
  EXPECT_NEAR(s.y, dist * std::sin(th), 1e-14);
  // omega from 0 under a_w = 0 stays 0 whatever the friction.
  EXPECT_EQ(s.omega, 0.0);
  EXPECT_NEAR(s.theta, th, 1e-16);
}

TEST(PlantHold, FrictionAgreesWithFineRungeKuttaUnderEveryDisturbance) {
  // The hold with friction against classical RK4 (4000 steps over 0.5 s; global error ~h^4 ~
  // 1e-14 here) of v' = a_v - b_v v + delta_v, omega' = a_w - b_w omega + delta_w; the step
  // disturbance split at its time.
  using T = DisturbanceParams::Type;
  for (const std::array<double, 2> b :
       {std::array<double, 2>{0.4, 2.5}, std::array<double, 2>{1e-7, 30.0}}) {
    for (T type : {T::kNone, T::kConstant, T::kSinusoid, T::kStep, T::kNoise}) {
      DisturbanceParams dp;
      dp.type = type;
      dp.value = {0.6, -0.3};
      dp.amplitude = {0.5, 0.8};
      dp.frequency = {2.0, 7.0};
      dp.phase = {0.1, -1.0};
      dp.at = 0.37;
      dp.std_dev = {0.4, 0.2};
      dp.bandwidth = 6.0;
      const Disturbance d(dp, RobotParams{}, 42);
      const BodyAccel<double> a{0.8, -2.5};
      PlantState exact{0.5, -1.0, 2.0, 1.2, 3.0};
      const double t0 = 0.2, h = 0.5;
      AdvancePlantHeld(d, a, b, t0, h, &exact);
      double y[5] = {0.5, -1.0, 2.0, 1.2, 3.0};
      bool after = false;
      auto f = [&](double t, const double* s, double* ds) {
        auto dv = d.Evaluate(t);
        if (type == T::kStep)
          dv = after ? std::array<double, 2>{0.6, -0.3} : std::array<double, 2>{0.0, 0.0};
        ds[0] = s[3] * std::cos(s[2]);
        ds[1] = s[3] * std::sin(s[2]);
        ds[2] = s[4];
        ds[3] = a.v - b[0] * s[3] + dv[0];
        ds[4] = a.omega - b[1] * s[4] + dv[1];
      };
      auto rk4 = [&](double ta, double tb, int n) {
        const double dt = (tb - ta) / n;
        for (int i = 0; i < n; ++i) {
          const double t = ta + i * dt;
          double k1[5], k2[5], k3[5], k4[5], tmp[5];
          f(t, y, k1);
          for (int j = 0; j < 5; ++j) tmp[j] = y[j] + 0.5 * dt * k1[j];
          f(t + 0.5 * dt, tmp, k2);
          for (int j = 0; j < 5; ++j) tmp[j] = y[j] + 0.5 * dt * k2[j];
          f(t + 0.5 * dt, tmp, k3);
          for (int j = 0; j < 5; ++j) tmp[j] = y[j] + dt * k3[j];
          f(t + dt, tmp, k4);
          for (int j = 0; j < 5; ++j) y[j] += dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
        }
      };
      if (type == T::kStep) {
        rk4(t0, 0.37, 1400);
        after = true;
        rk4(0.37, t0 + h, 2600);
      } else {
        rk4(t0, t0 + h, 4000);
      }
      // 1e-10: RK4's global error with the stiffer b_w = 30 (h b = 0.004 per step) and
      // round-off of 4000 steps.
      for (int j = 0; j < 5; ++j) {
        const double got[5] = {exact.x, exact.y, exact.theta, exact.v, exact.omega};
        EXPECT_NEAR(got[j], y[j], 1e-10) << static_cast<int>(type) << " state " << j;
      }
    }
  }
}

// A straight line at speed V, CB kinematics + BSMC, plant heavier than the model (m = rho m^)
// with forward friction b_v. Steady state (all rates zero, on the line, v = V, omega = 0):
//   plant   0 = (m^/m) a_v - b_v V  with a_v = k4 s4   =>  s4* = rho b_v V / k4
//   neuron4 0 = -A s + (B - s) e4  (e4 > 0)           =>  e4* = A s4* / (B - s4*)
//   CB law  v_r = k1 e1 + V cos e3 = V + e4*, e3 = 0  =>  e1* = e4* / k1
// Without friction (or mismatch alone on a line: v_r' = 0) e4* = e1* = 0.
SimConfig LineWithFriction(double rho, double bv) {
  SimConfig c = FromYaml(
      "reference: {type: line, start: [0, 0], velocity: [1.0, 0.0]}\n"
      "initial_state: {v: 1.0}\n"
      "controller: {kinematic: {law: backstepping}, dynamic: {law: bioinspired_smc}}\n"
      "simulation: {duration: 80.0, sample_time: 0.01}\n");
  c.plant.mass = rho * c.robot.mass;
  c.plant.viscous_friction = {bv, 0.7};
  return c;
}

TEST(PlantLoop, SteadyStateUnderFrictionAndMismatchMatchesTheClosedForm) {
  const double rho = 1.5, bv = 0.2;
  for (auto mode : {SimulationConfig::Mode::kContinuous, SimulationConfig::Mode::kSampled}) {
    SimConfig c = LineWithFriction(rho, bv);
    c.simulation.mode = mode;
    ValidateSimConfig(&c);
    const DynamicConfig& d = c.controller.dynamic;
    const double s = rho * bv * 1.0 / d.k4;
    const double e4 = d.neuron4.A * s / (d.neuron4.B - s);
    const double e1 = e4 / c.controller.kinematic.k1;
    const SimulationResult r = Simulate(c);
    ASSERT_TRUE(r.ok()) << r.message;
    const OutputRow& last = r.trajectory.rows.back();
    // 1e-3 relative: the loop's slowest mode has decayed by e^-10 or more by t = 80 s
    // (measured: the error changes by < 1e-6 over the last 10 s); the sampled loop has the
    // same fixed point (constant inputs: the hold is exact).
    EXPECT_NEAR(last[kColE4], e4, 1e-3 * e4) << static_cast<int>(mode);
    EXPECT_NEAR(last[kColE1], e1, 1e-3 * e1) << static_cast<int>(mode);
    EXPECT_NEAR(last[kColV], 1.0, 1e-6);
    EXPECT_NEAR(last[kColS4], s, 1e-3 * s);
  }
  // The same loop with the robot as its own plant has no steady error at all.
  SimConfig c = LineWithFriction(1.0, 0.0);
  c.plant.viscous_friction = {0.0, 0.0};
  ValidateSimConfig(&c);
  const SimulationResult r = Simulate(c);
  EXPECT_LT(std::abs(r.trajectory.rows.back()[kColE1]), 1e-8);
}

TEST(PlantLoop, SaturatedMismatchedSampledLoopApproachesTheContinuousOne) {
  // Plant heavier, with friction and a torque limit of its own (the controller's model has
  // none): the sampled loop's zero-order hold is a first-order approximation of the continuous
  // one, so the deviation must shrink about in proportion to the sample time (ratio > 1.5).
  SimConfig c = LoadSimConfig(SourcePath("configs/paper/circle_bb_bsmc.yaml"));
  c.simulation.duration = 8.0;
  c.plant.mass = 1.4 * c.robot.mass;
  c.plant.inertia = 0.8 * c.robot.inertia;
  c.plant.torque_limit = 1.0;
  c.plant.viscous_friction = {0.3, 0.2};
  ValidateSimConfig(&c);
  const SimulationResult cont = Simulate(c);
  ASSERT_TRUE(cont.ok());
  bool saturated = false;
  for (const OutputRow& row : cont.trajectory.rows)
    saturated = saturated || std::abs(row[kColTauL]) > 1.0 || std::abs(row[kColTauR]) > 1.0;
  EXPECT_TRUE(saturated);  // the plant's limit is active (the controller's output exceeds it)
  double prev = 0;
  for (double dt : {0.004, 0.002}) {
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
      EXPECT_GT(prev / dev, 1.5);
    }
    prev = dev;
  }
  EXPECT_LT(prev, 2e-2);
  // The exact hold and CVODES on the plant (rtol 1e-12) agree with friction and saturation.
  SimConfig a = c;
  a.simulation.mode = SimulationConfig::Mode::kSampled;
  SimConfig b = a;
  b.simulation.plant_integrator = SimulationConfig::PlantIntegrator::kCvodes;
  b.simulation.rtol = 1e-12;
  b.simulation.atol = 1e-14;
  const SimulationResult ra = Simulate(a), rb = Simulate(b);
  ASSERT_EQ(ra.trajectory.rows.size(), rb.trajectory.rows.size());
  for (size_t k = 0; k < ra.trajectory.rows.size(); k += 50)
    for (int col = kColX; col <= kColOmega; ++col)
      ASSERT_NEAR(ra.trajectory.rows[k][col], rb.trajectory.rows[k][col],
                  1e-7 * (1 + std::abs(rb.trajectory.rows[k][col])))
          << "row " << k;
}

TEST(RobotDrift, PlantFrictionAndBiasFallBackToTheModelsAndRoundTrip) {
  const SimConfig c = FromYaml(
      "robot: {viscous_friction: [0.4, 0.2], accel_bias: [0.1, -0.05]}\n"
      "plant: {mass: 6.0}\n");
  const PlantParams p = ResolvedPlant(c);
  EXPECT_EQ(p.body.viscous_friction, (std::array<double, 2>{0.4, 0.2}));
  EXPECT_EQ(p.body.accel_bias, (std::array<double, 2>{0.1, -0.05}));
  // The model's drift alone is no mismatch: the plant has it too.
  const SimConfig same = FromYaml("robot: {viscous_friction: [0.4, 0.2], accel_bias: [0.1, 0]}\n");
  EXPECT_FALSE(PlantDiffers(same));
  const SimConfig other =
      FromYaml("robot: {viscous_friction: [0.4, 0.2]}\nplant: {viscous_friction: [0.5, 0.2]}\n");
  EXPECT_TRUE(PlantDiffers(other));
  EXPECT_TRUE(PlantDiffers(FromYaml("plant: {accel_bias: [0.0, 0.3]}\n")));
  // Written back: the model's keys always, the plant's only when given.
  const YAML::Node n = YAML::Load(SimConfigToYaml(c));
  EXPECT_EQ(n["robot"]["accel_bias"][1].as<double>(), -0.05);
  EXPECT_FALSE(n["plant"]["viscous_friction"]);
  EXPECT_FALSE(n["plant"]["accel_bias"]);
  for (const char* text : {"robot: {viscous_friction: [-0.1, 0]}\n",
                           "robot: {accel_bias: [.nan, 0]}\n", "robot: {accel_bias: 0.1}\n"}) {
    try {
      FromYaml(text);
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("robot."), std::string::npos) << e.what();
    }
  }
}

// A robot with friction and a bias that its model holds exactly is, to the controller, the
// frictionless robot: the law asks for a, the feedforward adds b q - d, the plant takes b q and
// adds d, so v' = a + delta as without them (claim C1 with drift). The continuous loops must
// agree to the integrator's tolerance along the whole run.
TEST(RobotDrift, ACompensatedModelTracksLikeTheFrictionlessRobot) {
  SimConfig plain = LoadSimConfig(SourcePath("configs/paper/circle_bb_bsmc.yaml"));
  plain.simulation.duration = 10.0;
  plain.simulation.rtol = 1e-10;
  plain.simulation.atol = 1e-12;
  SimConfig drift = plain;
  drift.robot.viscous_friction = {0.8, 0.3};
  drift.robot.accel_bias = {0.25, -0.1};
  ValidateSimConfig(&plain);
  ValidateSimConfig(&drift);
  const SimulationResult a = Simulate(plain), b = Simulate(drift);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  ASSERT_EQ(a.trajectory.rows.size(), b.trajectory.rows.size());
  double worst = 0, torque_gap = 0;
  for (size_t k = 0; k < a.trajectory.rows.size(); ++k) {
    for (int col : {kColX, kColY, kColTheta, kColV, kColOmega, kColE4, kColS4})
      worst = std::max(worst, std::abs(a.trajectory.rows[k][col] - b.trajectory.rows[k][col]));
    torque_gap = std::max(
        torque_gap, std::abs(a.trajectory.rows[k][kColTauL] - b.trajectory.rows[k][kColTauL]));
  }
  // rtol 1e-10 over a 10 s run: the two solutions differ by rounding and step choice only.
  EXPECT_LT(worst, 1e-7);
  // ... while the torques differ by the compensation itself (m r / 2 (b_v v - d_v) ~ 1 N m).
  EXPECT_GT(torque_gap, 0.1);
}

// Partial compensation on the line of LineWithFriction: the model has friction b^ < the plant's
// b and the plant is heavier (m = rho m^). At steady state (v = V, omega = 0)
//   0 = (m^/m)(k4 s4 + b^ V) - b V   =>   s4* = (rho b - b^) V / k4
// and e4*, e1* follow as before; with b^ = rho b the error vanishes. Both modes: the hold is exact
// for constant inputs and the compensation uses the sampled v = V.
TEST(RobotDrift, SteadyStateUnderPartialCompensationMatchesTheClosedForm) {
  const double rho = 1.5, b = 0.2;
  for (const double b_model : {0.1, rho * b}) {
    for (auto mode : {SimulationConfig::Mode::kContinuous, SimulationConfig::Mode::kSampled}) {
      SimConfig c = LineWithFriction(rho, b);
      c.robot.viscous_friction = {b_model, 0.7};
      c.simulation.mode = mode;
      ValidateSimConfig(&c);
      const DynamicConfig& d = c.controller.dynamic;
      const double s = (rho * b - b_model) * 1.0 / d.k4;
      const double e4 = d.neuron4.A * s / (d.neuron4.B - s);
      const double e1 = e4 / c.controller.kinematic.k1;
      const SimulationResult r = Simulate(c);
      ASSERT_TRUE(r.ok()) << r.message;
      const OutputRow& last = r.trajectory.rows.back();
      // 1e-3 relative as in SteadyStateUnderFrictionAndMismatchMatchesTheClosedForm; 1e-8
      // absolute where the closed form is 0 (the slowest mode has decayed by e^-10).
      EXPECT_NEAR(last[kColE4], e4, 1e-3 * e4 + 1e-8) << b_model << " " << static_cast<int>(mode);
      EXPECT_NEAR(last[kColE1], e1, 1e-3 * e1 + 1e-8) << b_model << " " << static_cast<int>(mode);
      EXPECT_NEAR(last[kColS4], s, 1e-3 * s + 1e-8) << b_model << " " << static_cast<int>(mode);
    }
  }
}

// The velocity filter on a robot with friction: a KF whose model lacks it predicts v too high
// every period by delta = (1 - e^(-b dt)) v, so in steady state its estimate is biased by
// (1 - K) / K delta, K the steady Kalman gain of W / N = 1/100 (P^- = (W + sqrt(W^2 + 4 W N)) / 2,
// K = P^- / (P^- + N) = 0.095). With the plant's friction in robot: the prediction is the plant's
// exact hold and the bias goes. Means over the second half of a 20 s sampled line: the estimate's
// sd is about 4e-3 m/s with a correlation time of 1/K = 10 periods, so over 1000 samples a mean's
// standard error is about 4e-4; the unbiased case is held to 2e-3 (5 standard errors), the biased
// one to the closed form at the run's mean speed within 10 % (v changes slowly, not constant).
TEST(RobotDrift, TheVelocityFilterIsUnbiasedWithTheModelsFriction) {
  const double b = 0.8, dt = 0.01, w = 1.5e-6, n_var = 1.5e-4;
  struct Means {
    double bias = 0, v = 0;
  };
  auto run = [&](bool modelled) {
    SimConfig c = FromYaml(
        "robot: {mass: 28.0, inertia: 1.2}\n"
        "plant: {viscous_friction: [0.8, 0.3]}\n"
        "reference: {type: line, start: [0, 0], velocity: [1.0, 0.0]}\n"
        "simulation: {mode: sampled, duration: 20.0, sample_time: 0.01}\n"
        "noise: {velocity: {process_cov: [1.5e-6, 1.0e-6], meas_cov: [1.5e-4, 1.0e-4]}}\n"
        "estimation: {velocity_filter: {type: kf}, pose_filter: {type: ekf}}\n");
    if (modelled) c.robot.viscous_friction = {0.8, 0.3};
    ValidateSimConfig(&c);
    const SimulationResult r = Simulate(c);
    EXPECT_TRUE(r.ok()) << r.message;
    Means m;
    int n = 0;
    for (const OutputRow& row : r.trajectory.rows)
      if (row[kColT] >= 10.0) {
        m.bias += row[kColVHat] - row[kColV];
        m.v += row[kColV];
        ++n;
      }
    m.bias /= n;
    m.v /= n;
    return m;
  };
  const Means with = run(true), without = run(false);
  EXPECT_LT(std::abs(with.bias), 2e-3);
  const double p_minus = (w + std::sqrt(w * w + 4 * w * n_var)) / 2;
  const double k = p_minus / (p_minus + n_var);
  const double expected = (1 - k) / k * (1 - std::exp(-b * dt)) * without.v;
  EXPECT_NEAR(without.bias, expected, 0.1 * expected) << "mean v " << without.v;
}

}  // namespace
}  // namespace biotrack
