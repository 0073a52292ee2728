// The tuner's torque constraint is on the commanded torque (before saturation), and the share
// of the run with a wheel at its limit is a metric the objective and the constraints can use.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "biotrack/config/config_io.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/problem.h"
#include "tuning_test_util.h"

namespace biotrack::tuning {
namespace {

using testing::SourcePath;

SimConfig Circle(double limit) {
  SimConfig c = LoadSimConfig(SourcePath("configs/paper/circle_bb_bsmc.yaml"),
                              {ParseOverride("simulation.duration=4.0")});
  c.robot.torque_limit = limit;
  return c;
}

double PeakDemand(const SimulationResult& r) {
  double peak = 0;
  for (const OutputRow& row : r.trajectory.rows)
    peak = std::max({peak, std::abs(row[kColTauLCmd]), std::abs(row[kColTauRCmd])});
  return peak;
}

TEST(TuningTorque, MaxTorqueAtTheLimitIsInfeasibleWhenTheDemandExceedsIt) {
  // Half the unsaturated run's peak demand as both the wheels' limit and max_torque: the
  // applied torque can never exceed it (the old, after-saturation measure always passed), but
  // the demand does.
  const double limit = 0.5 * PeakDemand(Simulate(Circle(kInf)));
  const SimulationResult saturated = Simulate(Circle(limit));
  const double demand = PeakDemand(saturated);
  ASSERT_GT(demand, limit);
  EXPECT_GT(saturated.metrics.saturation_fraction, 0.0);
  EXPECT_NEAR(saturated.metrics.max_torque_demand, demand, 1e-12);

  const std::string problem = testing::WriteProblem(
      "tuning_torque_demand",
      "scenarios:\n  - {name: circle, set: {simulation.duration: 4.0, robot.torque_limit: " +
          FormatNumber(limit) +
          "}}\n"
          "parameters:\n  controller.dynamic.k4: [0.5, 5.0]\n"
          "objective: {ise: {e1: 1.0}}\n"
          "constraints: {max_torque: " +
          FormatNumber(limit) + "}\n");
  const TuningProblem p = LoadTuningProblem(problem);
  Evaluator ev(p, 1);
  const Evaluation e = ev.Evaluate({1.0}, false);  // the base gain k4 = 1
  bool found = false;
  for (const ConstraintValue& c : e.constraints)
    if (c.name == "max_torque") {
      found = true;
      EXPECT_NEAR(c.value, demand, 1e-9 * demand);
      EXPECT_FALSE(c.satisfied());
    }
  EXPECT_TRUE(found);
  EXPECT_FALSE(e.feasible);
}

TEST(TuningTorque, SaturationFractionIsTheShareOfSaturatedSamples) {
  const double limit = 0.5 * PeakDemand(Simulate(Circle(kInf)));
  const SimulationResult r = Simulate(Circle(limit));
  long saturated = 0;
  for (const OutputRow& row : r.trajectory.rows)
    saturated += std::abs(row[kColTauLCmd]) >= limit || std::abs(row[kColTauRCmd]) >= limit;
  EXPECT_DOUBLE_EQ(r.metrics.saturation_fraction,
                   static_cast<double>(saturated) / static_cast<double>(r.trajectory.rows.size()));
  EXPECT_EQ(Simulate(Circle(kInf)).metrics.saturation_fraction, 0.0);

  // As a constraint: a share below the run's is infeasible, above it feasible.
  auto feasible = [&](double share) {
    const std::string problem = testing::WriteProblem(
        "tuning_saturation_share",
        "scenarios:\n  - {name: circle, set: {simulation.duration: 4.0, robot.torque_limit: " +
            FormatNumber(limit) +
            "}}\n"
            "parameters:\n  controller.dynamic.k4: [0.5, 5.0]\n"
            "objective: {ise: {e1: 1.0}, saturation_fraction: 2.0}\n"
            "constraints: {max_saturation_fraction: " +
            FormatNumber(share) + "}\n");
    const TuningProblem p = LoadTuningProblem(problem);
    Evaluator ev(p, 1);
    const Evaluation e = ev.Evaluate({1.0}, false);
    // tune --resume checks a stored evaluation against these names, in this order.
    std::vector<std::string> names;
    for (const ConstraintValue& c : e.constraints) names.push_back(c.name);
    EXPECT_EQ(ConstraintNames(p), names);
    // The objective carries the weighted share: cost = ISE(e1) + 2 * share.
    EXPECT_NEAR(e.cost, r.metrics.ise.e1 + 2.0 * r.metrics.saturation_fraction, 1e-9);
    return e.feasible;
  };
  EXPECT_FALSE(feasible(0.5 * r.metrics.saturation_fraction));
  EXPECT_TRUE(feasible(std::min(1.0, 1.5 * r.metrics.saturation_fraction)));
}

}  // namespace
}  // namespace biotrack::tuning
