// Robust tuning (a tuning problem's `campaign:` block, tuning/problem.h): the robust cost is the
// mean or the quantile of the per-sample costs of plain Simulate runs on SampleConfig's configs;
// its gradient matches central differences; a constraint broken on one sample only makes the
// point infeasible; and robust tuning beats nominal tuning on the worst sample.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "biotrack/campaign/campaign.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/sim/output.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/problem.h"
#include "biotrack/tuning/report.h"
#include "biotrack/tuning/tuner.h"
#include "test_util.h"
#include "tuning/tuning_test_util.h"

namespace biotrack::tuning {
namespace {

using testing::WriteProblem;

// A 3 s circle under a constant disturbance, k1 and k4 searched, 5 samples of mass and
// disturbance. `extra` adds to the campaign block, `constraints` is the constraints block.
std::string Problem(const std::string& campaign_extra, const std::string& constraints,
                    const std::string& scenario_set = "") {
  return "scenarios:\n  - name: circle\n    set: {simulation.duration: 3.0, disturbance: {type: "
         "constant, value: [0.5, 0.0]}" +
         scenario_set +
         "}\n"
         "parameters:\n"
         "  controller.kinematic.k1: [0.2, 5.0]\n"
         "  controller.dynamic.k4: [0.2, 10.0]\n"
         "objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}}\n" +
         constraints +
         "optimizer: {algorithm: LD_SLSQP, max_evaluations: 30, seed: 1}\n"
         "campaign:\n  samples: 5\n" +
         campaign_extra +
         "  vary:\n    robot.mass: {uniform: [4.0, 6.0]}\n"
         "    disturbance.value: {normal: [[0.5, 0.0], [0.4, 0.2]]}\n";
}

double PlainCost(const SimConfig& sample, const TuningProblem& p, const std::vector<double>& x,
                 double* peak_torque = nullptr) {
  SimConfig c = sample;
  ApplyParameters(p, x, &c.controller);
  const SimulationResult r = Simulate(c);
  EXPECT_TRUE(r.ok()) << r.message;
  if (peak_torque) {
    *peak_torque = 0;
    for (const OutputRow& row : r.trajectory.rows)
      *peak_torque = std::max({*peak_torque, std::abs(row[kColTauL]), std::abs(row[kColTauR])});
  }
  return r.metrics.ise.e1 + r.metrics.ise.e2 + r.metrics.ise.e3;
}

// Type 7 quantile, written out here independently of the campaign code.
double Type7(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double h = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

TEST(TuningRobust, CostIsTheStatisticOfPlainSimulateCostsOnTheSampleConfigs) {
  for (const std::string& extra : {std::string(""), std::string("  statistic: mean\n"),
                                   std::string("  statistic: quantile\n  quantile: 0.9\n")}) {
    const TuningProblem p =
        LoadTuningProblem(WriteProblem("tuning_robust_cost", Problem(extra, "")));
    ASSERT_TRUE(p.robust.enabled);
    ASSERT_EQ(p.scenarios[0].samples.size(), 5u);
    const std::vector<double> x{1.3, 2.1};
    std::vector<double> costs;
    for (std::uint64_t k = 0; k < 5; ++k)
      costs.push_back(PlainCost(SampleConfig(p.scenarios[0].config, p.robust.spec, k), p, x));
    // The premise: the spread matters (the samples' costs differ by more than 1 %).
    EXPECT_GT(*std::max_element(costs.begin(), costs.end()),
              1.01 * *std::min_element(costs.begin(), costs.end()));
    double expected = 0;
    if (p.robust.statistic == RobustSettings::Statistic::kMean) {
      for (double c : costs) expected += c / 5.0;
    } else {
      expected = Type7(costs, 0.9);
    }
    Evaluator ev(p, 2);
    const Evaluation e = ev.Evaluate(x, false);
    ASSERT_TRUE(e.all_ok);
    // The evaluator runs the same configs through the same Simulator code: the only differences
    // are the order of the sums, ~1e-15 relative; 1e-12 is tight.
    EXPECT_NEAR(e.cost, expected, 1e-12 * expected) << extra;
    ASSERT_EQ(e.scenarios[0].sample_costs.size(), 5u);
    for (size_t k = 0; k < 5; ++k)
      EXPECT_NEAR(e.scenarios[0].sample_costs[k], costs[k], 1e-12 * costs[k]) << k;
  }
}

TEST(TuningRobust, GradientMatchesCentralDifferences) {
  // 0.9 of 4 gaps is h = 3.6: the gradient interpolates two samples' gradients.
  std::vector<std::vector<double>> gradients;
  for (const std::string& extra : {std::string("  statistic: mean\n"),
                                   std::string("  statistic: quantile\n  quantile: 0.9\n")}) {
    const TuningProblem p = LoadTuningProblem(
        WriteProblem("tuning_robust_grad",
                     Problem(extra, "", ", simulation.rtol: 1.0e-12, simulation.atol: 1.0e-14")));
    Evaluator ev(p, 2);
    const std::vector<double> x{1.3, 2.1};
    const Evaluation e = ev.Evaluate(x, true);
    ASSERT_TRUE(e.all_ok);
    gradients.push_back(e.gradient);
    for (size_t j = 0; j < x.size(); ++j) {
      std::vector<double> xp = x, xm = x;
      const double h = 1e-5 * x[j];
      xp[j] += h;
      xm[j] -= h;
      const double fd = (ev.Evaluate(xp, false).cost - ev.Evaluate(xm, false).cost) / (2 * h);
      // Central difference error: truncation h^2 f'''/6 ~ 1e-10 relative, plus the solver's
      // noise rtol 1e-12 x cost / h ~ 1e-7 of the cost; the sensitivity gradient carries
      // rtol-level error. 1e-5 relative (+1e-7 absolute) covers both with a margin, and is far
      // below a wrong statistic's gradient (checked below).
      EXPECT_NEAR(e.gradient[j], fd, 1e-5 * std::abs(fd) + 1e-7) << extra << " j = " << j;
    }
  }
  // The two statistics' gradients differ by far more than the tolerance above, so the check
  // tells a wrong statistic's gradient from the right one.
  for (size_t j = 0; j < 2; ++j)
    EXPECT_GT(std::abs(gradients[0][j] - gradients[1][j]), 1e-3 * std::abs(gradients[0][j])) << j;
}

// Every number an evaluation gives, compared bit for bit.
void ExpectSameEvaluation(const Evaluation& a, const Evaluation& b) {
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.gradient, b.gradient);
  EXPECT_EQ(a.feasible, b.feasible);
  EXPECT_EQ(a.smooth_feasible, b.smooth_feasible);
  EXPECT_EQ(a.all_ok, b.all_ok);
  EXPECT_EQ(a.max_violation, b.max_violation);
  ASSERT_EQ(a.constraints.size(), b.constraints.size());
  for (size_t k = 0; k < a.constraints.size(); ++k) {
    EXPECT_EQ(a.constraints[k].value, b.constraints[k].value) << a.constraints[k].name;
    EXPECT_EQ(a.constraints[k].smooth, b.constraints[k].smooth) << a.constraints[k].name;
    EXPECT_EQ(a.constraints[k].smooth_gradient, b.constraints[k].smooth_gradient);
  }
  ASSERT_EQ(a.scenarios.size(), b.scenarios.size());
  for (size_t s = 0; s < a.scenarios.size(); ++s) {
    EXPECT_EQ(a.scenarios[s].status, b.scenarios[s].status);
    EXPECT_EQ(a.scenarios[s].sample_costs, b.scenarios[s].sample_costs);
    EXPECT_EQ(a.scenarios[s].seed_costs, b.scenarios[s].seed_costs);
    EXPECT_EQ(a.scenarios[s].metrics.ise.e1, b.scenarios[s].metrics.ise.e1);
    EXPECT_EQ(a.scenarios[s].metrics.max_torque_demand, b.scenarios[s].metrics.max_torque_demand);
  }
}

TEST(TuningRobust, RunsMadeElsewhereGiveTheSameEvaluationAndForeignRecordsAreRefused) {
  // The quantile (its gradient picks samples by order), normalize (the base gains' terms come
  // through the dispatcher too) and the smooth maxima (their states travel with the runs).
  std::string text = Problem("  statistic: quantile\n  quantile: 0.9\n",
                             "constraints: {max_torque: 40.0, max_linear_velocity: 3.0}\n");
  const std::string plain_objective = "objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}}";
  text.replace(
      text.find(plain_objective), plain_objective.size(),
      "objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}, control_energy: 0.1, normalize: true}");
  const TuningProblem p = LoadTuningProblem(WriteProblem("tuning_robust_dispatch", text));
  Evaluator worker(p, 2);
  ASSERT_EQ(worker.num_runs(), 5u);
  // Uneven ranges, handed back last first.
  int batches = 0;
  auto split = [&](const RunBatch& b) {
    ++batches;
    return std::vector<std::string>{worker.Runs(b.x, b.gradient, 3, 5),
                                    worker.Runs(b.x, b.gradient, 0, 3)};
  };
  Evaluator local(p, 1), dispatched(p, 1, split);
  const std::vector<double> x{1.3, 2.1};
  for (bool gradient : {false, true}) {
    const Evaluation a = local.Evaluate(x, gradient), b = dispatched.Evaluate(x, gradient);
    ASSERT_TRUE(a.all_ok && b.all_ok);
    ExpectSameEvaluation(a, b);
  }
  EXPECT_EQ(batches, 3);  // the base gains' terms (normalize) came through it too
  // What a dispatcher may not hand back, each named.
  auto refused = [&](RunDispatcher d) {
    Evaluator e(p, 1, std::move(d));
    try {
      e.Evaluate(x, false);
    } catch (const InputError& err) {
      return std::string(err.what());
    }
    return std::string("accepted");
  };
  auto has = [](const std::string& m, const std::string& what) {
    return m.find(what) != std::string::npos;
  };
  std::string m = refused([&](const RunBatch& b) {
    return std::vector<std::string>{worker.Runs(b.x, b.gradient, 0, 4)};
  });
  EXPECT_TRUE(has(m, "left out run 4 of 5")) << m;
  m = refused([&](const RunBatch& b) {
    return std::vector<std::string>{worker.Runs(b.x, b.gradient, 0, 5),
                                    worker.Runs(b.x, b.gradient, 2, 3)};
  });
  EXPECT_TRUE(has(m, "run 2, which another record gave too")) << m;
  m = refused([&](const RunBatch& b) {  // another point
    return std::vector<std::string>{worker.Runs({1.3, 2.2}, b.gradient, 0, 5)};
  });
  EXPECT_TRUE(has(m, "another point")) << m;
  m = refused([&](const RunBatch& b) {
    std::string r = worker.Runs(b.x, b.gradient, 0, 5);
    r.pop_back();
    return std::vector<std::string>{r};
  });
  EXPECT_TRUE(has(m, "cut short")) << m;
  // A worker that read another problem file (here: another disturbance spread).
  std::string other_text = text;
  other_text.replace(other_text.find("[0.4, 0.2]"), 10, "[0.4, 0.3]");
  Evaluator other(LoadTuningProblem(WriteProblem("tuning_robust_dispatch_other", other_text)), 1);
  m = refused([&](const RunBatch& b) {
    return std::vector<std::string>{other.Runs(b.x, b.gradient, 0, 5)};
  });
  EXPECT_TRUE(has(m, "another problem")) << m;
  EXPECT_THROW(worker.Runs(x, false, 4, 6), InputError);
  EXPECT_THROW(worker.Runs({1.0}, false, 0, 1), InputError);
}

TEST(TuningRobust, ConstraintBrokenOnOneSampleOnlyIsInfeasible) {
  const std::vector<double> x{1.3, 2.1};
  const TuningProblem loose = LoadTuningProblem(WriteProblem("tuning_robust_one", Problem("", "")));
  std::vector<double> peaks;
  for (size_t k = 0; k < 5; ++k) {
    double peak = 0;
    PlainCost(loose.scenarios[0].samples[k], loose, x, &peak);
    peaks.push_back(peak);
  }
  std::vector<double> sorted = peaks;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_GT(sorted[4], (1 + 1e-6) * sorted[3]);  // the premise: one sample's peak is largest
  // A torque bound between the largest peak and the others: only one sample breaks it. (The
  // smooth maximum bounds the exact one from above, so it breaks it too.)
  const double limit = 0.5 * (sorted[3] + sorted[4]);
  const TuningProblem p = LoadTuningProblem(
      WriteProblem("tuning_robust_one",
                   Problem("", "constraints: {max_torque: " + FormatNumber(limit) + "}\n")));
  Evaluator ev(p, 2);
  const Evaluation e = ev.Evaluate(x, false);
  ASSERT_TRUE(e.all_ok);
  EXPECT_FALSE(e.feasible);
  EXPECT_FALSE(e.smooth_feasible);
  // max_torque, then the closed forms of the gains (control_period4/5), which hold here.
  ASSERT_EQ(e.constraints.size(), 3u);
  ASSERT_EQ(e.constraints[0].name, "max_torque");
  EXPECT_FALSE(e.constraints[0].satisfied());
  EXPECT_TRUE(e.constraints[1].satisfied() && e.constraints[2].satisfied());
  // The constraint's value is the max over samples of their peaks (same runs: ~1e-15).
  EXPECT_NEAR(e.constraints[0].value, sorted[4], 1e-12 * sorted[4]);
  // Without the heaviest sample's spread the same point is feasible: a bound above all others.
  const TuningProblem q = LoadTuningProblem(WriteProblem(
      "tuning_robust_one",
      Problem("", "constraints: {max_torque: " + FormatNumber(1.05 * sorted[4]) + "}\n")));
  Evaluator evq(q, 2);
  EXPECT_TRUE(evq.Evaluate(x, false).feasible);
}

TEST(TuningRobust, CampaignBlockIsCheckedStrictly) {
  auto error_of = [](const std::string& extra) {
    try {
      LoadTuningProblem(WriteProblem("tuning_robust_bad", Problem(extra, "")));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("  statistic: median\n").find("campaign.statistic"), std::string::npos);
  EXPECT_NE(error_of("  statistic: median\n").find(":12:"), std::string::npos);  // its line
  EXPECT_NE(error_of("  statistic: quantile\n").find("campaign.quantile"), std::string::npos);
  EXPECT_NE(error_of("  statistic: quantile\n  quantile: 1.5\n").find("[0, 1]"), std::string::npos);
  EXPECT_NE(error_of("  quantile: 0.5\n").find("only with statistic: quantile"), std::string::npos);
  EXPECT_NE(error_of("  sample: 3\n").find("did you mean 'samples'"), std::string::npos);
  // A misspelt varied key fails at load, before a run.
  const std::string bad =
      WriteProblem("tuning_robust_bad",
                   "parameters: {controller.dynamic.k4: [0.2, 10.0]}\nobjective: {ise: "
                   "{e1: 1.0}}\ncampaign: {samples: 3, vary: {robot.mas: {uniform: [4, "
                   "6]}}}\n");
  EXPECT_THROW(LoadTuningProblem(bad), InputError);
}

// Robust against nominal tuning, same budget. The peak torque is at the start, where the
// kinematic law's commanded acceleration jumps: it grows with k1 and, through tau = m a, with the
// mass, while the tracking cost falls as k1 grows. So the torque bound is active at the optimum:
// tuned at the nominal 5 kg, k1 presses against the bound for 5 kg and the heavier samples (up
// to 6 kg) break it; tuned robustly, the bound holds for the heaviest sample. The disturbance
// spread makes the samples' costs differ too.
TEST(TuningRobust, RobustTuningBeatsNominalTuningOnTheWorstSample) {
  const std::string constraints = "constraints: {max_torque: 20.0}\n";
  const std::string robust_text = Problem("  statistic: mean\n", constraints);
  // The nominal problem: the same without its campaign block.
  const std::string nominal_text = robust_text.substr(0, robust_text.find("campaign:"));
  const TuningProblem robust = LoadTuningProblem(WriteProblem("tuning_robust_r", robust_text));
  const TuningProblem nominal = LoadTuningProblem(WriteProblem("tuning_robust_n", nominal_text));
  ASSERT_FALSE(nominal.robust.enabled);
  Evaluator ev_r(robust, 2), ev_n(nominal, 2);
  const TuneResult r = Tune(ev_r, {});
  const TuneResult n = Tune(ev_n, {});
  ASSERT_TRUE(n.final.feasible);  // nominally fine
  // Both results on all K samples.
  const Evaluation on_r = ev_r.Evaluate(r.x_best, false);
  const Evaluation on_n = ev_r.Evaluate(n.x_best, false);
  const double worst_r = *std::max_element(on_r.scenarios[0].sample_costs.begin(),
                                           on_r.scenarios[0].sample_costs.end());
  const double worst_n = *std::max_element(on_n.scenarios[0].sample_costs.begin(),
                                           on_n.scenarios[0].sample_costs.end());
  const double torque_r = on_r.constraints[0].value, torque_n = on_n.constraints[0].value;
  std::printf("nominal x = (%.6g, %.6g): worst-sample cost %.6g, worst-sample peak torque %.6g\n",
              n.x_best[0], n.x_best[1], worst_n, torque_n);
  std::printf("robust  x = (%.6g, %.6g): worst-sample cost %.6g, worst-sample peak torque %.6g\n",
              r.x_best[0], r.x_best[1], worst_r, torque_r);
  // The robust result holds the bound on every sample; the nominal one breaks it on the worst
  // (by more than the smooth maximum's 1-2 % margin, so this is the spread, not the margin).
  EXPECT_TRUE(on_r.feasible);
  EXPECT_LE(torque_r, 20.0);
  EXPECT_GT(torque_n, 20.0 * 1.05);
  EXPECT_LT(on_r.constraints[0].violation(), on_n.constraints[0].violation());

  // tuning.json records the statistic and K.
  const nlohmann::json j = nlohmann::json::parse(TuningJson(robust, r));
  EXPECT_EQ(j.at("campaign").at("samples"), 5);
  EXPECT_EQ(j.at("campaign").at("statistic"), "mean");
  EXPECT_EQ(j.at("scenarios")[0].at("final").at("sample_costs").size(), 5u);
  EXPECT_FALSE(nlohmann::json::parse(TuningJson(nominal, n)).contains("campaign"));
}

}  // namespace
}  // namespace biotrack::tuning

namespace biotrack::tuning {
namespace {

TEST(TuningRobust, RobustPaperProblemLoads) {
  const TuningProblem p = LoadTuningProblem(testing::SourcePath("configs/tune/robust_paper.yaml"));
  ASSERT_TRUE(p.robust.enabled);
  EXPECT_EQ(p.robust.samples, 4);
  EXPECT_EQ(p.robust.statistic, RobustSettings::Statistic::kMean);
  ASSERT_EQ(p.scenarios.size(), 2u);
  for (const Scenario& s : p.scenarios) {
    ASSERT_EQ(s.samples.size(), 4u);
    // The drawn masses are the plant's: in the stated range and different from sample to
    // sample, while the controller keeps its model (robot.mass of the paper config, 5 kg).
    for (const SimConfig& c : s.samples) {
      EXPECT_GE(c.plant.mass, 4.0);
      EXPECT_LT(c.plant.mass, 6.0);
      EXPECT_EQ(c.robot.mass, 5.0);
    }
    EXPECT_NE(s.samples[0].plant.mass, s.samples[1].plant.mass);
  }
  EXPECT_TRUE(p.continuous());
}

}  // namespace
}  // namespace biotrack::tuning
