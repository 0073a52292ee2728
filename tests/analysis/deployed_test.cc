// The dynamic loops as deployed (analysis/deployed.h) against closed forms worked out here.
//
// Paper robot (m = 5 kg, I = 0.1 kg m^2, l = 1 m, r = 0.5 m) and dynamic gains (k = 1, A = 8,
// B = D = 4; SMC C = 2, phi = 1). The controller allocates tau = (m^ r^ / 2) a_v per wheel;
// the plant answers v' = 2 tau / (m r), so (v_r' = 0)
//   e' = -rho k s - delta,  rho_v = m^ r^ / (m r),  and with a per-wheel limit tau_max the
//   wheels give at most a_v,max = 2 tau_max / (m r) (a_w,max = 2 l tau_max / (r I)).
// The equilibrium rho k s* = -delta needs s* in (-D, B) and |tau| < tau_max:
//   deployed margin = min(rho k min(B, D), a_max).
// Both channels at once need tau_l,r = (m r / 2) delta_v -/+ (I r / (2 l)) delta_w inside the
// limit: the corner holds iff delta_v / a_v,max + delta_w / a_w,max < 1.
// Held-torque sampled loop at e = s = 0 (alpha = e^(-A h)):
//   [e, s]+ = [[1, -h rho k], [(B/A)(1 - alpha), alpha]] [e, s]
//   det = alpha + h rho k B (1 - alpha) / A, trace = 1 + alpha
// det < 1 iff h < A / (rho k B) (Jury: the trace condition holds for every h > 0), so the
// largest period is A / (rho k B) = 2 s for the paper gains and rho = 1; SMC: 2 phi / (rho C).
#include "biotrack/analysis/deployed.h"

#include <gtest/gtest.h>

#include <cmath>

#include "biotrack/analysis/verify.h"
#include "biotrack/config/config_io.h"
#include "biotrack/sim/simulator.h"
#include "test_util.h"

namespace biotrack::analysis {
namespace {

SimConfig Paper() {
  return LoadSimConfig(testing::SourcePath("configs/paper/circle_bb_bsmc.yaml"));
}

// The dynamic-loop certificate (scope dynamic, no tracking runs): the loop scope is tested in
// scope_test.cc.
VerifyOptions Fast(double dv, double dw) {
  VerifyOptions o;
  o.dv = dv;
  o.dw = dw;
  o.scope = VerifyScope::kDynamic;
  o.check_tracking_at_bound = false;
  o.compute_tracking_margin = false;
  o.check_lyapunov = false;
  o.compute_control_period = false;
  return o;
}

TEST(DeployedLoop, TorqueAuthorityAndMismatchMarginsMatchTheClosedForms) {
  struct Case {
    double plant_mass, limit, expect_v, expect_w;
  };
  // 2 N m: a_v,max = 2*2/(5*0.5) = 1.6 < k D = 4; a_w,max = 2*1*2/(0.5*0.1) = 80 > 4.
  // plant 8 kg: rho_v = 5/8, margin 0.625 * 4 = 2.5. Both: a_v,max = 2*2/(8*0.5) = 1.0.
  const Case cases[] = {{5.0, 2.0, 1.6, 4.0}, {8.0, kInf, 2.5, 4.0}, {8.0, 2.0, 1.0, 4.0}};
  for (const Case& k : cases) {
    SimConfig c = Paper();
    c.plant.mass = k.plant_mass;
    c.plant.torque_limit = k.limit;
    const DeployedLoop d = DeployedLoopOf(c);
    EXPECT_NEAR(DeployedAnalyticMargin(d, 0), k.expect_v, 1e-12);
    EXPECT_NEAR(DeployedAnalyticMargin(d, 1), k.expect_w, 1e-12);
    for (int ch = 0; ch < 2; ++ch)
      for (int sign : {1, -1}) {
        const MarginResult r = DeployedNumericalMargin(d, ch, sign);
        const double expect = ch == 0 ? k.expect_v : k.expect_w;
        // The bisection stops at a 1 % bracket; the settling criterion is met to ~0.5 % of the
        // margin (dynamic_loop.h), hence 2 %.
        EXPECT_NEAR(r.margin, expect, 0.02 * expect) << k.plant_mass << " " << k.limit << " " << ch;
        EXPECT_GE(r.failed_at, r.margin);
      }
  }
}

TEST(DeployedLoop, VerifyFailsOnTheDeployedMarginThatTheNominalOneWouldPass) {
  // The user: 12 kg, 0.08 m wheels, 3 N m per wheel: a_v,max = 2*3/(12*0.08) = 6.25.
  SimConfig c = Paper();
  c.robot.mass = 12.0;
  c.robot.wheel_radius = 0.08;
  c.robot.torque_limit = 3.0;
  c.controller.dynamic.k4 = 10.0;  // nominal margin k4 D4 = 40
  c.controller.dynamic.k5 = 10.0;
  const VerifyReport r = Verify(c, Fast(8.0, 8.0));
  EXPECT_NEAR(r.velocity.torque_authority, 6.25, 1e-12);
  EXPECT_NEAR(r.velocity.deployed, 6.25, 0.02 * 6.25);
  EXPECT_GT(r.velocity.numerical, 30.0);
  EXPECT_FALSE(r.pass);
  bool named = false;
  for (const std::string& s : r.reasons)
    named = named || s.find("as deployed") != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_NE(FormatSummary(r).find("note: torque limit 3"), std::string::npos);
  const nlohmann::json j = ToJson(r);
  EXPECT_NEAR(j["margins"]["velocity"]["deployed"].get<double>(), 6.25, 0.02 * 6.25);
  EXPECT_NEAR(j["margins"]["velocity"]["torque_authority"].get<double>(), 6.25, 1e-12);
}

TEST(DeployedLoop, CornersFollowTheSharedTorqueDiamond) {
  // I = 2: a_w,max = 2*1*2/(0.5*2) = 4 with a 2 N m limit, a_v,max = 1.6; each channel alone
  // holds up to 1.6 and min(4, k5 D5 = 4) = 4.
  SimConfig c = Paper();
  c.robot.inertia = 2.0;
  c.robot.torque_limit = 2.0;
  const DeployedLoop d = DeployedLoopOf(c);
  // 1.0/1.6 + 2.0/4 = 1.125 > 1: every corner needs 112.5 % of the limit.
  for (const CornerCheck& k : CheckCorners(d, 1.0, 2.0)) {
    EXPECT_NEAR(k.torque_share, 1.125, 1e-12);
    EXPECT_FALSE(k.predicted);
    EXPECT_FALSE(k.holds) << k.name;
  }
  // 0.6/1.6 + 1.5/4 = 0.75 < 1: all hold.
  for (const CornerCheck& k : CheckCorners(d, 0.6, 1.5)) {
    EXPECT_NEAR(k.torque_share, 0.75, 1e-12);
    EXPECT_TRUE(k.holds) << k.name;
  }
  const VerifyReport bad = Verify(c, Fast(1.0, 2.0));
  EXPECT_FALSE(bad.pass);
  bool corner = false;
  for (const std::string& s : bad.reasons)
    corner = corner || s.find("corner (+delta_v, +delta_omega)") != std::string::npos;
  EXPECT_TRUE(corner);
  // Each channel alone is inside its deployed margin, so only the corners fail the verdict.
  EXPECT_GT(bad.velocity.deployed, 1.0);
  EXPECT_GT(bad.angular.deployed, 2.0);
  EXPECT_TRUE(Verify(c, Fast(0.6, 1.5)).pass);
}

TEST(DeployedLoop, HeldTorquePeriodLimitIsTheClosedForm) {
  SimConfig c = Paper();
  for (double plant_mass : {5.0, 8.0}) {
    c.plant.mass = plant_mass;
    const DeployedLoop d = DeployedLoopOf(c);
    const double rho = 5.0 / plant_mass;
    const double h_star = 8.0 / (rho * 1.0 * 4.0);  // A / (rho k B)
    const PeriodLimit p = MaxDynamicPeriod(d, 0, 0.01);
    EXPECT_NEAR(p.linear, h_star, 1e-12);
    EXPECT_TRUE(p.confirmed) << p.ratio_below << " " << p.ratio_above;
    // On the boundary det = 1 with complex eigenvalues: radius 1 (to round-off).
    EXPECT_NEAR(HeldLoopSpectralRadius(d, 0, h_star), 1.0, 1e-9);
    // Below it, complex pair: radius sqrt(det).
    const double h = 0.5 * h_star, alpha = std::exp(-8.0 * h);
    const double det = alpha + h * rho * 4.0 * (1 - alpha) / 8.0;
    EXPECT_NEAR(HeldLoopSpectralRadius(d, 0, h), std::sqrt(det), 1e-12);
  }
  // SMC: 2 phi / (rho C) = 2 * 1 / 2 = 1 s.
  c.plant.mass = PlantConfig::kUnset;
  c.controller.dynamic.law = DynamicLawType::kSmc;
  const PeriodLimit smc = MaxDynamicPeriod(DeployedLoopOf(c), 1, 0.01);
  EXPECT_NEAR(smc.linear, 1.0, 1e-12);
  EXPECT_TRUE(smc.confirmed);
}

TEST(DeployedLoop, SampledConfigBeyondThePeriodLimitFails) {
  SimConfig c = Paper();
  c.simulation.mode = SimulationConfig::Mode::kSampled;
  c.simulation.sample_time = 2.5;  // > A / (k B) = 2 s
  c.simulation.duration = 20.0;
  ValidateSimConfig(&c);
  VerifyOptions o = Fast(0.1, 0.1);
  o.compute_control_period = true;
  const VerifyReport r = Verify(c, o);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.velocity.deployed, 0.0);
  bool named = false;
  for (const std::string& s : r.reasons)
    named = named || s.find("largest stable period 2 s") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(DeployedLoop, WithFiltersInTheLoopTheMarginsSayTheyLeaveThemOut) {
  // The paper's noisy line (ASIF + AESIF in the sampled loop) and the same config without the
  // estimation block: only the first is named as leaving the filters out.
  const SimConfig with = LoadSimConfig(testing::SourcePath("configs/paper/noisy_line_bb_bsmc.yaml"),
                                       {ParseOverride("simulation.duration=4")});
  SimConfig without = with;
  without.estimation = EstimationConfig{};
  VerifyOptions o = Fast(0.1, 0.1);
  auto says = [](const VerifyReport& r) {
    for (const std::string& w : r.warnings)
      if (w.find("filters' lag, noise and switching are left out") != std::string::npos)
        return true;
    return false;
  };
  EXPECT_TRUE(says(Verify(with, o)));
  EXPECT_FALSE(says(Verify(without, o)));
}

TEST(DeployedLoop, TrackingPeriodBisectionBracketsTheCriterion) {
  // Whatever the value, the bisection's ends must straddle the criterion: the sampled loop
  // (whole number of periods not shorter than the run) keeps 0.1 m at max_period and misses it
  // at failed_at, and no period beyond the dynamic limit can track.
  SimConfig c = Paper();
  c.simulation.duration = 20.0;
  const TrackingPeriod t = MaxTrackingPeriod(c, 0.1, 0.01, 2.0);
  ASSERT_GT(t.max_period, 0.0);
  ASSERT_TRUE(t.bounded);
  EXPECT_LT(t.max_period, 2.0);
  EXPECT_LE(t.failed_at - t.max_period, 0.011 * t.max_period);
  auto error = [&](double h) {
    SimConfig s = c;
    s.simulation.mode = SimulationConfig::Mode::kSampled;
    s.simulation.sample_time = h;
    s.simulation.duration = std::ceil(20.0 / h - 1e-9) * h;
    const SimulationResult r = Simulate(s);
    double worst = 0;
    for (const OutputRow& row : r.trajectory.rows)
      if (row[kColT] >= 0.75 * s.simulation.duration)
        worst = std::max(worst, std::hypot(row[kColXd] - row[kColX], row[kColYd] - row[kColY]));
    return r.ok() ? worst : kInf;
  };
  EXPECT_LE(error(t.max_period), 0.1);
  EXPECT_GT(error(t.failed_at), 0.1);
}

TEST(DeployedLoop, FrictionEquivalentDisturbanceOnALine) {
  // CB on a line from the reference at its speed V = 1. With rho = 1 the reference part
  // (1 - rho) v_r' vanishes and the friction part is b_v max |v| >= b_v V (v(0) = V; the robot
  // falls behind, then catches up above V). With rho = 5/8 the reference part is
  // (3/8) max |v_r'| along the nominal run (v_r' by central differences, as the report takes it).
  SimConfig c = LoadSimConfig(testing::SourcePath("configs/paper/circle_bb_bsmc.yaml"),
                              {ParseOverride("reference={type: line, start: [0, 0], velocity: "
                                             "[1.0, 0.0]}"),
                               ParseOverride("controller.kinematic.law=backstepping"),
                               ParseOverride("initial_state.v=1.0")});
  c.plant.viscous_friction = {0.3, 0.0};
  const MismatchDisturbance m = EquivalentDisturbance(c);
  ASSERT_TRUE(m.ok);
  const SimulationResult run = Simulate(c);
  double vmax = 0;
  for (const OutputRow& row : run.trajectory.rows) vmax = std::max(vmax, std::abs(row[kColV]));
  EXPECT_GE(m.friction[0], 0.3 - 1e-12);
  EXPECT_NEAR(m.friction[0], 0.3 * vmax, 1e-12);
  EXPECT_EQ(m.reference[0], 0.0);
  // The same friction in the controller's model is compensated: nothing is left of it.
  SimConfig compensated = c;
  compensated.robot.viscous_friction = {0.3, 0.0};
  EXPECT_EQ(EquivalentDisturbance(compensated).friction[0], 0.0);

  c.plant.viscous_friction = {0.0, 0.0};
  c.plant.mass = 8.0;
  const MismatchDisturbance r = EquivalentDisturbance(c);
  const auto& rows = Simulate(c).trajectory.rows;
  double rate = 0;
  for (size_t k = 1; k + 1 < rows.size(); ++k)
    rate = std::max(rate, std::abs((rows[k + 1][kColVr] - rows[k - 1][kColVr]) /
                                   (rows[k + 1][kColT] - rows[k - 1][kColT])));
  EXPECT_GT(rate, 0.0);
  // The ends use one-sided differences; they may only add to the interior's maximum.
  EXPECT_GE(r.reference[0], 0.375 * rate - 1e-12);
  EXPECT_EQ(r.friction[0], 0.0);
}

// A loop too slow to settle within the search's horizon (k4 = 1e-8: closed form k4 min(B4, D4) =
// 4e-8) reads as failing at every delta: its numerical margin ends far below the closed form, and
// the report says that figure is where the search stopped. The paper's gains (3.969 against 4)
// get no such note.
TEST(DeployedLoop, ANumericalMarginFarBelowTheClosedFormIsNamedAsTheSearchsStop) {
  SimConfig c = Paper();
  auto stop_note = [](const VerifyReport& r, const std::string& closed_form) {
    for (const std::string& n : r.notes)
      if (n.find("numerical margin") != std::string::npos &&
          n.find("not a measured margin") != std::string::npos)
        return closed_form.empty() ||
               n.find("far below the closed form " + closed_form) != std::string::npos;
    return false;
  };
  EXPECT_FALSE(stop_note(Verify(c, Fast(0.5, 0.5)), ""));  // no such note, whatever its numbers
  c.controller.dynamic.k4 = 1e-8;
  const VerifyReport r = Verify(c, Fast(0.0, 0.0));
  EXPECT_NEAR(r.velocity.analytic, 4e-8, 1e-22);  // k4 min(B4, D4), to rounding
  EXPECT_LT(r.velocity.numerical, 0.5 * r.velocity.analytic);
  EXPECT_TRUE(stop_note(r, "4e-08"));
  // A bound the figure "reaches" fails, and the reason says what the figure is.
  const VerifyReport tiny = Verify(c, Fast(1e-12, 0.0));
  EXPECT_FALSE(tiny.pass);
  bool named = false;
  for (const std::string& why : tiny.reasons)
    named = named || why.find("where the search stopped, far below the closed form 4e-08") !=
                         std::string::npos;
  EXPECT_TRUE(named);
}

// Huge gains (k4 = k5 = A = B = D = 1e6: closed form k min(B, D) = 1e12) are measured, not cut
// at the search's first cap of 1e6 (where it used to stop at 2^19 = 5.2e5, with a note blaming
// small gains). The criterion counts |e| > divergence_bound L as diverged, and the settled error
// A delta / (k B - delta) reaches L at delta = k B L / (A + L) = 0.9901e12: the bracket holds
// that point, 1 % below the closed form.
TEST(DeployedLoop, HugeGainsAreMeasuredUpToTheirClosedForm) {
  SimConfig c = Paper();
  for (NeuronConfig* n : {&c.controller.dynamic.neuron4, &c.controller.dynamic.neuron5})
    *n = {1e6, 1e6, 1e6};
  c.controller.dynamic.k4 = c.controller.dynamic.k5 = 1e6;
  const VerifyReport r = Verify(c, Fast(0.5, 0.5));
  const double L = DynamicLoopOptions{}.divergence_bound;
  const double cut = 1e12 * L / (1e6 + L);
  for (const LoopMargin* m : {&r.velocity, &r.angular}) {
    EXPECT_DOUBLE_EQ(m->analytic, 1e12);
    EXPECT_FALSE(m->capped);
    EXPECT_LE(m->numerical, cut);
    EXPECT_GE(m->failed_at, cut);
    EXPECT_LE(m->failed_at, 1.01 * m->numerical);  // the search's relative tolerance, 1 %
  }
  for (const std::string& n : r.notes) EXPECT_EQ(n.find("far below the closed form"), n.npos) << n;
}

}  // namespace
}  // namespace biotrack::analysis
