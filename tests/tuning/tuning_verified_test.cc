// Feasible means verified (issue "one loop, one truth"): the deployed closed forms the tuner
// holds at every evaluation, and the final phase that verifies its result with verify's code.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "biotrack/analysis/deployed.h"
#include "biotrack/analysis/steady_tracking.h"
#include "biotrack/core/error.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/result_check.h"
#include "biotrack/tuning/tuner.h"
#include "tuning_test_util.h"

namespace biotrack::tuning {
namespace {

const ConstraintValue& Named(const Evaluation& e, const std::string& name) {
  for (const ConstraintValue& c : e.constraints)
    if (c.name == name) return c;
  ADD_FAILURE() << "no constraint " << name;
  return e.constraints.front();
}

// A sampled scenario on a plant 20 % heavier than the controller's model, with a torque limit.
const char* kSampledProblem = R"(scenarios:
  - name: sampled
    set: {simulation.mode: sampled, simulation.sample_time: 0.02, robot.torque_limit: 8.0,
          plant: {mass: 6.0, inertia: 0.12}, verification.tracking_tolerance: 1.0}
parameters:
  controller.dynamic.k4: [0.2, 40.0]
  controller.dynamic.neuron4.A: [0.5, 30.0]
  controller.dynamic.neuron4.B: [0.5, 10.0]
tie:
  controller.dynamic.neuron4.D: controller.dynamic.neuron4.B
objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}}
constraints: {disturbance_bound: [0.5, 0.2]}
optimizer: {max_evaluations: 30}
)";

TEST(TuningVerified, DeployedMarginsAndPeriodsAreTheClosedForms) {
  const TuningProblem p = LoadTuningProblem(testing::WriteProblem("verified_cf", kSampledProblem));
  ASSERT_EQ(ConstraintNames(p),
            (std::vector<std::string>{"disturbance_margin4", "disturbance_margin5",
                                      "control_period4", "control_period5", "steady_tracking"}));
  Evaluator ev(p, 1);
  const std::vector<double> x = {30.0, 2.0, 4.0};  // k4, A4, B4 (= D4)
  const Evaluation e = ev.Evaluate(x, false);
  // rho_v = (m^ r^) / (m r) = 5 / 6; authority 2 tau / (m r) = 16 / 3 m/s^2 (plant m = 6, r = 0.5).
  const double rho = 5.0 / 6.0, authority = 2.0 * 8.0 / (6.0 * 0.5);
  // Closed forms of analysis/deployed.h (rounding only).
  EXPECT_NEAR(Named(e, "disturbance_margin4").value, std::min(rho * 30.0 * 4.0, authority), 1e-12);
  EXPECT_NEAR(Named(e, "control_period4").value, 2.0 / (rho * 30.0 * 4.0) / 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(Named(e, "control_period4").limit, 1.5);  // the default safety factor
  // 2 / (rho 120) = 0.02 s: the period reaches the loop's limit, the point is infeasible.
  EXPECT_FALSE(Named(e, "control_period4").satisfied());
  EXPECT_FALSE(e.feasible);
  const Evaluation ok = ev.Evaluate({2.0, 2.0, 4.0}, false);  // 2 / (rho 8) = 0.3 s = 15 h
  EXPECT_TRUE(Named(ok, "control_period4").satisfied());
}

TEST(TuningVerified, SteadyTrackingIsTheClosedFormOverTheRunsInUnitsOfTheTolerance) {
  const TuningProblem p = LoadTuningProblem(testing::WriteProblem("verified_st", kSampledProblem));
  ASSERT_TRUE(HasSteadyTracking(p));
  Evaluator ev(p, 1);
  for (const std::vector<double>& x :
       {std::vector<double>{2.0, 2.0, 4.0}, std::vector<double>{0.3, 20.0, 1.0}}) {
    const Evaluation e = ev.Evaluate(x, false);
    const ConstraintValue& c = Named(e, "steady_tracking");
    // The scenario's config with the gains, through analysis/steady_tracking.h directly.
    SimConfig run = p.scenarios[0].config;
    ApplyParameters(p, x, &run.controller);
    const double error = analysis::WorstSteadyTracking(run, 0.5, 0.2).position_error;
    if (std::isfinite(error))
      EXPECT_DOUBLE_EQ(c.value, error / 1.0);  // the scenario's tolerance is 1 m
    else
      EXPECT_EQ(c.value, kFailurePenalty);  // no equilibrium
    EXPECT_EQ(c.limit, 1.0);
    EXPECT_TRUE(c.upper);
    // The optimizer holds r <= steady_tracking_share (0.5): smooth <= 1 exactly there.
    EXPECT_EQ(c.smooth <= 1.0, std::isfinite(error) && error <= 0.5) << c.smooth;
  }
  // k4 = 0.3, B4 = 1: rho k4 B4 = 0.25 < delta_v = 0.5, no equilibrium (first point holds).
  EXPECT_EQ(Named(ev.Evaluate({0.3, 20.0, 1.0}, false), "steady_tracking").value, kFailurePenalty);
  EXPECT_LT(Named(ev.Evaluate({2.0, 2.0, 4.0}, false), "steady_tracking").value, 1.0);
}

TEST(TuningVerified, SkippingAPeriodRemovesItsConstraint) {
  const TuningProblem p = LoadTuningProblem(testing::WriteProblem(
      "verified_skip",
      std::string(kSampledProblem) + "verification: {skip: [control_period, deployed_margins]}\n"));
  EXPECT_FALSE(HasPeriodConstraints(p));
  Evaluator ev(p, 1);
  // Nominal margin k4 min(B4, D4) once deployed_margins is skipped.
  EXPECT_NEAR(Named(ev.Evaluate({30.0, 2.0, 4.0}, false), "disturbance_margin4").value, 120.0,
              1e-12);
}

TEST(TuningVerified, TheResultPassesVerifyAtTheBound) {
  // Without a bound (0, 0): tuned.yaml is the paper circle with the gains, whose own tolerance
  // (0.1 m) the paper's circle meets only undisturbed; the sampled scenario keeps its 1 m.
  std::string text = kSampledProblem;
  const std::string bound = "constraints: {disturbance_bound: [0.5, 0.2]}\n";
  text.erase(text.find(bound), bound.size());
  const TuningProblem p = LoadTuningProblem(testing::WriteProblem("verified_tune", text));
  ASSERT_FALSE(p.constraints.has_disturbance_bound);
  Evaluator ev(p, 1);
  const TuneResult r = Tune(ev, {});
  ASSERT_TRUE(r.verification.run);
  EXPECT_TRUE(r.Feasible()) << (r.verification.reasons.empty() ? ""
                                                               : r.verification.reasons[0].second);
  // The period the result keeps, by its own closed form.
  const double k4 = r.x_best[0], A4 = r.x_best[1], B4 = r.x_best[2];
  EXPECT_GT(A4 / ((5.0 / 6.0) * k4 * B4), 1.5 * 0.02);
  // And verify's own verdict on the tuned config at the bound, loop scope.
  analysis::VerifyOptions o = ResultVerifyOptions(p);
  EXPECT_EQ(o.scope, analysis::VerifyScope::kLoop);
  EXPECT_TRUE(analysis::Verify(TunedConfig(p, r.x_best), o).pass);
}

TEST(TuningVerified, TheFinalPhaseTracksEverySampleOfARobustProblem) {
  // robust_paper.yaml: 2 scenarios x K = 4 samples (each its own plant mass), 4 corners each.
  const TuningProblem p = LoadTuningProblem(testing::SourcePath("configs/tune/robust_paper.yaml"));
  const ResultVerification v = VerifyResult(p, BaseParameters(p));
  ASSERT_EQ(v.scenarios.size(), 8u);
  EXPECT_EQ(v.scenarios[0].first, "step_path sample 0");
  EXPECT_EQ(v.scenarios[7].first, "circle sample 3");
  for (const auto& [name, t] : v.scenarios) EXPECT_EQ(t.corners.size(), 4u) << name;
  // The paper's gains lose the path at this bound: the verdict fails on the tracking, and the
  // tuned config is not verified once a run has decided.
  EXPECT_FALSE(v.pass);
  EXPECT_FALSE(v.config_verified);
}

TEST(TuningVerified, ATunedConfigThatIsOneOfTheRunsReusesItsTracking) {
  // One scenario, no `set`: tuned.yaml is that scenario's config, so Verify does not run its
  // corners again and the report carries the scenario's, in the verdict.
  const TuningProblem p = LoadTuningProblem(testing::WriteProblem("verified_same", R"(scenarios:
  - name: circle
parameters:
  controller.dynamic.k4: [0.5, 10.0]
objective: {ise: {e1: 1.0}}
constraints: {disturbance_bound: [0.02, 0.01]}
optimizer: {max_evaluations: 10}
)"));
  const std::vector<double> x = {4.0};
  const ResultVerification v = VerifyResult(p, x);
  ASSERT_TRUE(v.config_verified) << (v.reasons.empty() ? "" : v.reasons[0].second);
  ASSERT_EQ(v.scenarios.size(), 1u);
  const analysis::TrackingAtBound& t = v.report.tracking_at_bound;
  EXPECT_TRUE(t.computed && t.in_verdict);
  ASSERT_EQ(t.corners.size(), v.scenarios[0].second.corners.size());
  // verify's own run of the same corners gives the same numbers (the same deterministic runs).
  const analysis::TrackingAtBound own = analysis::CheckTrackingAtBound(
      TunedConfig(p, x), 0.02, 0.01, TunedConfig(p, x).verification.tracking_tolerance);
  for (size_t i = 0; i < own.corners.size(); ++i)
    EXPECT_EQ(t.corners[i].max_position_error, own.corners[i].max_position_error);
}

// A 28 kg warehouse robot at 50 Hz with KF + EKF, its plant 10 % heavier with friction, 5 N m
// wheels (the issue's user robot). Without control_period4/5 the search's optimum puts the velocity
// loop's largest stable period A4 / (rho k4 B4) below the 0.02 s control period; with them the
// result keeps 1.5x and passes verify at the bound.
TEST(TuningVerified, TheControlPeriodHoldsWhereTheUnconstrainedOptimumBreaksIt) {
  const std::string dir = testing::TempDir("verified_period");
  std::ofstream(dir + "/robot.yaml")
      << R"(robot: {mass: 28.0, inertia: 1.2, half_track: 0.25, wheel_radius: 0.1, torque_limit: 5.0}
plant: {mass: 30.8, inertia: 1.32, viscous_friction: [0.3, 0.2]}
reference: {type: figure_eight, center: [0.0, 0.0], size: [3.0, 2.0], angular_rate: 0.3, phase: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0}
  dynamic: {law: bioinspired_smc, k4: 1.0, k5: 1.0}
simulation: {mode: sampled, duration: 30.0, sample_time: 0.02}
estimation: {velocity_filter: {type: kf}, pose_filter: {type: ekf, input_uncertainty: none}}
)";
  // The pose filter as the issue's user had it (its input taken as exact, the only filter then):
  // with the velocity filter's covariance in the pose prediction this problem's free optimum
  // keeps the period (1.24x), and the test would show nothing.
  const std::string problem = R"(base: robot.yaml
scenarios:
  - name: eight
  - name: lane
    set: {reference: {type: line, start: [0.0, 0.5], velocity: [0.8, 0.0]}}
parameters:
  controller.kinematic.k1: [0.2, 5.0]
  controller.kinematic.k2: [0.2, 10.0]
  controller.dynamic.k4: [0.2, 30.0]
  controller.dynamic.k5: [0.2, 30.0]
  controller.dynamic.neuron4.A: [0.5, 30.0]
  controller.dynamic.neuron4.B: [0.5, 10.0]
  controller.dynamic.neuron5.A: [0.5, 30.0]
  controller.dynamic.neuron5.B: [0.5, 10.0]
tie:
  controller.dynamic.neuron4.D: controller.dynamic.neuron4.B
  controller.dynamic.neuron5.D: controller.dynamic.neuron5.B
objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}}
constraints: {max_torque: 5.0, disturbance_bound: [0.5, 1.0]}
optimizer: {max_evaluations: 200, seed: 1}
)";
  const double rho = 28.0 / 30.8, h = 0.02;  // rho_v = m^ r^ / (m r), the same wheels
  auto period_ratio = [&](const TuningProblem& p, const std::vector<double>& x) {
    const SimConfig c = TunedConfig(p, x);
    const DynamicConfig& d = c.controller.dynamic;
    return d.neuron4.A / (rho * d.k4 * std::max(d.neuron4.B, d.neuron4.D)) / h;
  };
  // Free of control_period4/5 and of the search's closed form steady_tracking (with which this
  // search ends where the period holds); the final phase still simulates the tracking.
  std::ofstream(dir + "/free.yaml")
      << problem << "verification: {skip: [control_period, steady_tracking]}\n";
  const TuningProblem free = LoadTuningProblem(dir + "/free.yaml");
  Evaluator ev_free(free, 1);
  const TuneResult rf = Tune(ev_free, {});
  EXPECT_LT(period_ratio(free, rf.x_best), 1.0);  // the period reaches the loop's limit
  const analysis::VerifyReport vf =
      analysis::Verify(TunedConfig(free, rf.x_best), ResultVerifyOptions(free));
  const std::vector<analysis::VerifyCheck> failed = vf.FailedChecks();
  EXPECT_NE(std::find(failed.begin(), failed.end(), analysis::VerifyCheck::kControlPeriod),
            failed.end());

  std::ofstream(dir + "/held.yaml") << problem;
  const TuningProblem held = LoadTuningProblem(dir + "/held.yaml");
  Evaluator ev(held, 1);
  const TuneResult r = Tune(ev, {});
  EXPECT_TRUE(r.Feasible()) << (r.verification.reasons.empty() ? ""
                                                               : r.verification.reasons[0].second);
  EXPECT_GT(period_ratio(held, r.x_best), 1.5);  // the safety factor, by the closed form
  EXPECT_TRUE(analysis::Verify(TunedConfig(held, r.x_best), ResultVerifyOptions(held)).pass);
}

TEST(TuningVerified, ABoundBeyondTheWheelsIsRefusedBeforeTheSearch) {
  // 2 tau / (m r) = 2 * 1 / (6 * 0.5) = 0.67 m/s^2 < 1.
  std::string text = kSampledProblem;
  text.replace(text.find("robot.torque_limit: 8.0"), 23, "robot.torque_limit: 1.0");
  text.replace(text.find("[0.5, 0.2]"), 10, "[1.0, 0.2]");
  const TuningProblem p = LoadTuningProblem(testing::WriteProblem("verified_auth", text));
  Evaluator ev(p, 1);
  EXPECT_THROW(Tune(ev, {}), InputError);
}

TEST(TuningVerified, EveryVerifyCheckHasItsWordAndASkipNameTheProblemAccepts) {
  // The words verify.json, tuning.json and the console have always used, in the enum's order
  // (kTrackingAtBound last: a check added after it must be added here).
  const std::vector<std::string> expected = {
      "margin_search", "dynamic_margins", "corners",         "control_period",   "hard_conditions",
      "lyapunov",      "tracking_margin", "tracking_period", "tracking_at_bound"};
  std::vector<std::string> words;
  for (int i = 0; i <= static_cast<int>(analysis::VerifyCheck::kTrackingAtBound); ++i) {
    const auto c = static_cast<analysis::VerifyCheck>(i);
    words.push_back(analysis::VerifyCheckName(c));
    // What tune's verification.skip turns off: a name the problem reader accepts, or nothing
    // (the paper's corrected conditions, always in the verdict).
    const std::string skip = SkipNameOf(c);
    const std::vector<std::string>& accepted = VerificationCheckNames();
    if (c == analysis::VerifyCheck::kHardConditions)
      EXPECT_EQ(skip, "");
    else
      EXPECT_NE(std::find(accepted.begin(), accepted.end(), skip), accepted.end()) << words.back();
  }
  EXPECT_EQ(words, expected);
  EXPECT_EQ(SkipNameOf(analysis::VerifyCheck::kMarginSearch), "deployed_margins");
  EXPECT_EQ(SkipNameOf(analysis::VerifyCheck::kTrackingPeriod), "tracking");
}

}  // namespace
}  // namespace biotrack::tuning
