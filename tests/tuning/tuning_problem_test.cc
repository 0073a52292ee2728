// The tuning problem file (docs/config.md): a valid file loads with its ties and
// conditions; bad files fail end to end with exit code 1 and a message naming the key and line.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <thread>

#include "biotrack/core/error.h"
#include "biotrack/tuning/conditions.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/internal/gains.h"
#include "biotrack/tuning/problem.h"
#include "test_util.h"
#include "tuning/tuning_test_util.h"

namespace biotrack::tuning {
namespace {

const char* kValid = R"(scenarios:
  - {name: circle, set: {simulation.duration: 2.0}}
  - name: line
    set:
      simulation.duration: 2.0
      reference: {type: line, start: [0.0, 1.0], velocity: [1.0, 0.0]}
parameters:
  controller.dynamic.k4: [0.5, 5.0]
  controller.dynamic.neuron4.B: [1.0, 8.0]
tie: {controller.dynamic.neuron4.D: controller.dynamic.neuron4.B}
objective: {ise: {e1: 1.0, e2: 2.0}, control_energy: 0.5}
constraints:
  max_torque: 30.0
  disturbance_bound: [0.5, 0.5]
  conditions: ["k4*B4 > 1.2*delta4", "A4 - 2*k4 >= 0"]
optimizer: {algorithm: LD_MMA, max_evaluations: 10, seed: 3}
)";

TEST(TuningProblem, LoadsScenariosTiesAndConditions) {
  const std::string dir = testing::TempDir("tuning_problem_valid");
  const TuningProblem p = LoadTuningProblem(testing::WriteProblemInDir(dir, kValid));
  ASSERT_EQ(p.scenarios.size(), 2u);
  EXPECT_EQ(p.scenarios[1].config.reference.type, ReferenceConfig::Type::kLine);  // subtree set
  EXPECT_EQ(p.scenarios[1].config.reference.start[1], 1.0);
  ASSERT_EQ(p.parameters.size(), 2u);
  ASSERT_EQ(p.parameters[1].tied_slots.size(), 1u);
  EXPECT_EQ(std::string(GainKey(p.parameters[1].tied_slots[0])), "controller.dynamic.neuron4.D");
  EXPECT_EQ(p.objective.ise[1], 2.0);
  EXPECT_EQ(p.optimizer.algorithm, "LD_MMA");
  EXPECT_EQ(p.optimizer.seed, 3u);

  // Conditions evaluate to their slack: k4 B4 - 1.2 delta4 at k4 = 2, B4 = 3, delta4 = 0.5.
  Evaluator ev(p, 1);
  const Evaluation e = ev.Evaluate({2.0, 3.0}, false);
  double slack0 = 0, slack1 = 0, margin4 = 0;
  for (const ConstraintValue& c : e.constraints) {
    if (c.name == "k4*B4 > 1.2*delta4") slack0 = c.value;
    if (c.name == "A4 - 2*k4 >= 0") slack1 = c.value;
    if (c.name == "disturbance_margin4") margin4 = c.value;
  }
  EXPECT_DOUBLE_EQ(slack0, 2.0 * 3.0 - 1.2 * 0.5);
  EXPECT_DOUBLE_EQ(slack1, 8.0 - 2.0 * 2.0);  // A4 = 8 from the base config
  EXPECT_DOUBLE_EQ(margin4, 2.0 * 3.0);       // k4 min(B4, D4) with D4 tied to B4
}

// Evaluators on several threads share one problem and so its conditions (evaluate
// --params-file --threads N): concurrent slacks must each be the closed form of their own values,
// k4 B4 - 1.2 delta4 (exact: one rounding per operation, the same in muparser as here).
TEST(TuningProblem, ConditionSlacksAreRightFromSeveralThreadsAtOnce) {
  ConditionSet set;
  set.Add("k4*B4 > 1.2*delta4", "test");
  const std::vector<std::string>& names = ConditionVariables();
  const auto index = [&](const std::string& n) {
    return static_cast<size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  const size_t k4 = index("k4"), b4 = index("B4"), d4 = index("delta4");
  ASSERT_LT(d4, names.size());
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      std::vector<double> v(names.size(), 1.0);
      for (int i = 0; i < 20000; ++i) {
        v[k4] = 1.0 + t + 1e-4 * i;
        v[b4] = 2.0 + 0.5 * t;
        v[d4] = 0.25 * t;
        if (set.Slack(0, v) != v[k4] * v[b4] - 1.2 * v[d4]) ++wrong;
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong.load(), 0);
}

struct BadCase {
  const char* name;
  std::string body;
  const char* key;   // the message must name it
  const char* line;  // and this "file:line"
};

class ProblemErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(ProblemErrors, ExitOneNamingKeyAndLine) {
  const BadCase& c = GetParam();
  const std::string dir = testing::TempDir(std::string("tuning_problem_") + c.name);
  const std::string path = testing::WriteProblemInDir(dir, c.body);
  const testing::CommandResult r = testing::RunBiotrack("evaluate " + path);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(c.key), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(std::string("problem.yaml:") + c.line), std::string::npos) << r.output;
  const testing::CommandResult t = testing::RunBiotrack("tune " + path + " --out " + dir + "/out");
  EXPECT_EQ(t.exit_code, 1) << t.output;
}

const std::string kTail = "objective: {ise: {e1: 1.0}}\n";
INSTANTIATE_TEST_SUITE_P(
    Files, ProblemErrors,
    ::testing::Values(
        BadCase{"unknown_gain", "parameters:\n  controller.dynamic.k9: [1, 2]\n" + kTail,
                "parameters.controller.dynamic.k9", "3"},
        BadCase{"bounds_order", "parameters:\n  controller.dynamic.k4: [3, 2]\n" + kTail,
                "parameters.controller.dynamic.k4", "3"},
        BadCase{"bad_condition",
                "parameters:\n  controller.dynamic.k4: [1, 2]\n" + kTail +
                    "constraints:\n  conditions: [\"k4*B4 > \"]\n",
                "constraints.conditions[0]", "6"},
        BadCase{"unknown_variable",
                "parameters:\n  controller.dynamic.k4: [1, 2]\n" + kTail +
                    "constraints:\n  conditions: [\"k4*Q4 > 1\"]\n",
                "constraints.conditions[0]", "6"},
        BadCase{"tie_not_parameter",
                "parameters:\n  controller.dynamic.k4: [1, 2]\n" + kTail +
                    "tie: {controller.dynamic.neuron4.D: controller.dynamic.neuron4.B}\n",
                "tie.controller.dynamic.neuron4.D", "5"},
        BadCase{"algorithm",
                "parameters:\n  controller.dynamic.k4: [1, 2]\n" + kTail +
                    "optimizer: {algorithm: LD_FASTEST}\n",
                "optimizer.algorithm", "5"},
        BadCase{"objective_key",
                "parameters:\n  controller.dynamic.k4: [1, 2]\n" +
                    std::string("objective: {ise: {e1: 1.0}, isee: 2}\n"),
                "objective.isee", "4"},
        BadCase{"scenario_set",
                "scenarios:\n  - {name: a, set: {robot.mass: -1}}\n" +
                    std::string("parameters:\n  controller.dynamic.k4: [1, 2]\n") + kTail,
                "robot.mass", "3"},
        BadCase{"negative_weight",
                "parameters:\n  controller.dynamic.k4: [1, 2]\nobjective: {ise: {e1: -1.0}}\n",
                "objective.ise.e1", "4"}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace biotrack::tuning
