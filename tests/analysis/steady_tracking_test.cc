// The closed-form steady tracking under a constant disturbance (analysis/steady_tracking.h):
// on a line the equilibrium is explicit (each neuron's steady state inverted once), and on a line
// or a circle (constant v_d, omega_d) it is the state a long simulation of the loop settles to.

#include "biotrack/analysis/steady_tracking.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "biotrack/config/config_io.h"
#include "biotrack/sim/simulator.h"
#include "test_util.h"

namespace biotrack::analysis {
namespace {

SimConfig Load(const std::string& file, const std::vector<std::string>& sets = {}) {
  std::vector<Override> o;
  for (const std::string& s : sets) o.push_back(ParseOverride(s));
  return LoadSimConfig(testing::SourcePath(file), o);
}

const std::string kLineRef = "reference={type: line, start: [0.0, 0.0], velocity: [1.0, 0.0]}";
const std::vector<std::string> kLine = {kLineRef};

// The inverse of s = c e / (A + |e|).
double Inverse(double A, double c, double s) { return A * s / (c - std::abs(s)); }

TEST(SteadyTracking, OnALineTheBbBsmcEquilibriumIsTheNeuronsInverted) {
  // Paper gains: k1 = 1, A1 = 4, B1 = D1 = 2; k3 = 2; k4 = k5 = 1, A = 8, B = D = 4; v_d = 1.
  const SimConfig c = Load("configs/paper/circle_bb_bsmc.yaml", kLine);
  const SteadyTrackingSetup s = SteadyTrackingSetupOf(c);
  ASSERT_EQ(s.motions.size(), 1u);  // a line: one motion over the last quarter
  const SteadyTrackingState st =
      SteadyTrackingAt(s, GainsFromConfig(c.controller).kinematic, s.motions[0], {0.2, 0.1});
  ASSERT_TRUE(st.exists);
  // rho k4 s4 = -delta_v: s4 = -0.2; e4 = A4 s4 / (D4 - |s4|); k1 s1 = e4 (omega_d = 0).
  const double e4 = Inverse(8, 4, -0.2), e5 = Inverse(8, 4, -0.1);
  const double e1 = Inverse(4, 2, e4 / 1.0);
  const double e2 = e5 / (2.0 * 1.0);  // k3 v_d e2 = e5 with e3 = 0
  // Tolerances: the root finder stops at 1e-13 of the bracket; the rest is rounding.
  EXPECT_NEAR(st.e4, e4, 1e-14);
  EXPECT_NEAR(st.e5, e5, 1e-14);
  EXPECT_NEAR(st.e1, e1, 1e-12);
  EXPECT_NEAR(st.e2, e2, 1e-12);
  EXPECT_NEAR(st.e3, 0.0, 1e-12);
  EXPECT_NEAR(st.position_error, std::hypot(e1, e2), 1e-12);
}

TEST(SteadyTracking, OnALineTheCbSmcEquilibriumIsLinear) {
  // CB/SMC: C sat(e4 / phi) = -delta_v, so e4 = -phi delta_v / C; k1 e1 = e4; k3 v_d e2 = e5.
  const SimConfig c = Load("configs/paper/circle_cb_smc.yaml", kLine);
  const DynamicConfig& d = c.controller.dynamic;
  const KinematicGains<double> k = GainsFromConfig(c.controller).kinematic;
  const SteadyTrackingSetup s = SteadyTrackingSetupOf(c);
  const SteadyTrackingState st = SteadyTrackingAt(s, k, s.motions[0], {0.3, -0.2});
  ASSERT_TRUE(st.exists);
  const double e4 = -d.phi4 * 0.3 / d.C4, e5 = d.phi5 * 0.2 / d.C5;
  EXPECT_NEAR(st.e1, e4 / k.k1, 1e-12);  // root finder, as above
  EXPECT_NEAR(st.e2, e5 / (k.k3 * 1.0), 1e-12);
}

TEST(SteadyTracking, BeyondWhatANeuronCanGiveThereIsNoEquilibriumAndTheExcessSaysByHowMuch) {
  const SimConfig c = Load("configs/paper/circle_bb_bsmc.yaml", kLine);
  const SteadyTrackingSetup s = SteadyTrackingSetupOf(c);
  const KinematicGains<double> k = GainsFromConfig(c.controller).kinematic;
  // The dynamic neuron: delta_v = 5 > k4 D4 = 4, excess 5 / 4 - 1 (exact in binary).
  const SteadyTrackingState dyn = SteadyTrackingAt(s, k, s.motions[0], {5.0, 0.0});
  EXPECT_FALSE(dyn.exists);
  EXPECT_EQ(dyn.position_error, kInf);
  EXPECT_DOUBLE_EQ(dyn.excess, 0.25);
  // The along-track neuron: delta_v = 2.5 holds the dynamic loop (|e4| = 8 2.5 / 1.5) but
  // k1 D1 = 2 < |e4|: the robot falls behind for good.
  const SteadyTrackingState kin = SteadyTrackingAt(s, k, s.motions[0], {2.5, 0.0});
  EXPECT_FALSE(kin.exists);
  EXPECT_NEAR(kin.excess, Inverse(8, 4, 2.5) / 2.0 - 1.0, 1e-14);
}

// The errors a long run of `c` under the constant disturbance delta ends with.
std::array<double, 3> SettledErrors(SimConfig c, const std::array<double, 2>& delta) {
  c.disturbance = DisturbanceParams{};
  c.disturbance.type = DisturbanceParams::Type::kConstant;
  c.disturbance.value = delta;
  c.simulation.duration = 120.0;
  const SimulationResult r = Simulate(c);
  EXPECT_TRUE(r.ok()) << r.message;
  const auto& row = r.trajectory.rows.back();
  return {row[kColE1], row[kColE2], row[kColE3]};
}

// The closed-form equilibrium of a line under delta = (0.2, -0.1) against where 120 s of the
// loop settle: 120 s is > 30 time constants of the slowest settling in these cases; the
// integrator's tolerance is 1e-9 of the state, so 1e-6 m leaves both far behind.
void ExpectSettlesWhereItSays(const SimConfig& c, const SteadyTrackingSetup& s) {
  const std::array<double, 2> delta{0.2, -0.1};
  const SteadyTrackingState st =
      SteadyTrackingAt(s, GainsFromConfig(c.controller).kinematic, s.motions[0], delta);
  ASSERT_TRUE(st.exists);
  const std::array<double, 3> e = SettledErrors(c, delta);
  EXPECT_NEAR(e[0], st.e1, 1e-6);
  EXPECT_NEAR(e[1], st.e2, 1e-6);
  EXPECT_NEAR(e[2], st.e3, 1e-6);
}

TEST(SteadyTracking, ALongRunOnALineWithAPlantMismatchAndFrictionSettlesWhereItSays) {
  // The plant 20 % heavier with viscous friction: rho_v = 5/6 and the demand -delta + b v_d.
  const SimConfig c = Load("configs/paper/circle_bb_bsmc.yaml",
                           {kLineRef, "plant.mass=6.0", "plant.viscous_friction=[0.3, 0.2]"});
  ExpectSettlesWhereItSays(c, SteadyTrackingSetupOf(c));
}

TEST(SteadyTracking, WhatTheModelsCompensationLeavesSettlesWhereItSays) {
  // The model holds part of the plant's friction and a bias the plant does not quite have: the
  // loop sees the residual friction b - rho b^ and bias d - rho d^ (analysis/deployed.h). (With
  // a plant bias that makes the along-track demand negative, these gains circle the equilibrium
  // instead of settling on it: the closed form gives the equilibrium, not its stability.)
  const SimConfig c = Load("configs/paper/circle_bb_bsmc.yaml",
                           {kLineRef, "plant.mass=6.0", "plant.viscous_friction=[0.3, 0.2]",
                            "robot.viscous_friction=[0.1, 0.05]", "robot.accel_bias=[0.05, -0.02]",
                            "plant.accel_bias=[0.0, 0.0]"});
  const SteadyTrackingSetup s = SteadyTrackingSetupOf(c);
  const double rho = 5.0 / 6.0;
  EXPECT_NEAR(s.friction[0], 0.3 - rho * 0.1, 1e-15);
  EXPECT_NEAR(s.bias[0], 0.0 - rho * 0.05, 1e-15);
  EXPECT_NEAR(s.bias[1], 0.0 - 1.0 * -0.02, 1e-15);  // rho_omega = 1: inertia unchanged
  ExpectSettlesWhereItSays(c, s);
}

// Gains under which the loop on the circle settles to its equilibrium (`biotrack tune
// configs/tune/paper.yaml`'s result, rounded). The closed form gives the equilibrium, not its
// stability: with the paper's gains under (0.3, 0.2) the robot circles around it instead.
const std::vector<std::string> kTunedGains = {
    "controller.kinematic.k1=1.335",
    "controller.kinematic.k2=5.649",
    "controller.kinematic.k3=1.304",
    "controller.kinematic.neuron1={A: 1.307, B: 1.338, D: 1.338}",
    "controller.kinematic.neuron2={A: 14.47, B: 9.348, D: 9.348}",
    "controller.dynamic.k4=8.267",
    "controller.dynamic.k5=7.354",
    "controller.dynamic.neuron4={A: 3.6, B: 9.149, D: 9.149}",
    "controller.dynamic.neuron5={A: 4.797, B: 8.192, D: 8.192}"};

TEST(SteadyTracking, ALongRunOnTheCircleSettlesWhereItSays) {
  // The paper circle (R = 3, 1 rad/s): v_d sin e3 = omega_d e1 couples the three errors.
  const SimConfig c = Load("configs/paper/circle_bb_bsmc.yaml", kTunedGains);
  const SteadyTrackingSetup s = SteadyTrackingSetupOf(c);
  ASSERT_EQ(s.motions.size(), 1u);  // constant v_d, omega_d
  for (const std::array<double, 2>& delta :
       {std::array<double, 2>{1.0, 1.0}, std::array<double, 2>{-1.0, 1.0}}) {
    const SteadyTrackingState st =
        SteadyTrackingAt(s, GainsFromConfig(c.controller).kinematic, s.motions[0], delta);
    ASSERT_TRUE(st.exists);
    EXPECT_GT(std::abs(st.e3), 1e-3);  // a curve: the heading error is not 0
    const std::array<double, 3> e = SettledErrors(c, delta);
    EXPECT_NEAR(e[0], st.e1, 1e-6);  // as above
    EXPECT_NEAR(e[1], st.e2, 1e-6);
    EXPECT_NEAR(e[2], st.e3, 1e-6);
  }
}

TEST(SteadyTracking, TheWorstCaseTakesEveryCornerAndTimeOfTheLastQuarter) {
  const SimConfig c = Load("configs/paper/circle_bb_bsmc.yaml",
                           {"reference={type: figure_eight, center: [0.0, 0.0], size: [3.0, 2.0], "
                            "angular_rate: 0.4, phase: 0.0}"});
  const SteadyTrackingSetup s = SteadyTrackingSetupOf(c);
  EXPECT_EQ(s.motions.size(), 24u);  // the motion changes along a figure eight
  for (double t : s.times) EXPECT_GE(t, kTrackingFrom * c.simulation.duration);
  const KinematicGains<double> k = GainsFromConfig(c.controller).kinematic;
  const SteadyTracking w = WorstSteadyTracking(s, k, 0.2, 0.1);
  double worst = 0;
  for (const std::array<double, 2>& d : BoundCorners(0.2, 0.1))
    for (const DesiredMotion& m : s.motions)
      worst = std::max(worst, SteadyTrackingAt(s, k, m, d).position_error);
  EXPECT_EQ(w.position_error, worst);
  EXPECT_EQ(WorstSteadyTracking(c, 0.2, 0.1).position_error, worst);
}

}  // namespace
}  // namespace biotrack::analysis
