// Feasible means verified (issue "one loop, one truth"): the deployed closed forms the tuner
// holds at every evaluation, and the final phase that verifies its result with verify's code.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "biotrack/analysis/deployed.h"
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
                                      "control_period4", "control_period5"}));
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

TEST(TuningVerified, ABoundBeyondTheWheelsIsRefusedBeforeTheSearch) {
  // 2 tau / (m r) = 2 * 1 / (6 * 0.5) = 0.67 m/s^2 < 1.
  std::string text = kSampledProblem;
  text.replace(text.find("robot.torque_limit: 8.0"), 23, "robot.torque_limit: 1.0");
  text.replace(text.find("[0.5, 0.2]"), 10, "[1.0, 0.2]");
  const TuningProblem p = LoadTuningProblem(testing::WriteProblem("verified_auth", text));
  Evaluator ev(p, 1);
  EXPECT_THROW(Tune(ev, {}), InputError);
}

}  // namespace
}  // namespace biotrack::tuning
