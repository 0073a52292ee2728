// Joint tuning of the controller and its filters (tuning/problem.h): filter parameters as tuning
// parameters (the covariance scales searched in log x), noise seeds held fixed across candidates
// (common random numbers: a candidate's cost is the mean of plain Simulate costs on the seeds
// NoiseSeed derives, whatever the order or the thread count), and the re-score on fresh seeds.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "biotrack/config/config_io.h"
#include "biotrack/config/estimation.h"
#include "biotrack/core/error.h"
#include "biotrack/deploy/export.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/problem.h"
#include "biotrack/tuning/report.h"
#include "biotrack/tuning/tuner.h"
#include "test_util.h"

namespace biotrack::tuning {
namespace {

// A problem on the paper's noisy line (sampled, ASIF + AESIF in the loop), 2 s, k4 and the
// velocity filter's process covariance scale searched; `extra` is appended.
std::string WriteJointProblem(const std::string& name, const std::string& extra) {
  const std::string dir = testing::TempDir(name);
  const std::string path = dir + "/problem.yaml";
  std::ofstream(path) << "base: " << testing::SourcePath("configs/paper/noisy_line_bb_bsmc.yaml")
                      << "\nscenarios:\n  - name: line\n    set: {simulation.duration: 2.0}\n"
                         "parameters:\n"
                         "  controller.dynamic.k4: [0.5, 2.0]\n"
                         "  estimation.velocity_filter.process_cov_scale: [0.1, 1000.0]\n"
                         "objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}}\n"
                      << extra;
  return path;
}

double SeedRunCost(SimConfig c, const TuningProblem& p, const std::vector<double>& x) {
  ApplyParameters(p, x, &c);
  const SimulationResult r = Simulate(c);
  EXPECT_TRUE(r.ok()) << r.message;
  return r.metrics.ise.e1 + r.metrics.ise.e2 + r.metrics.ise.e3;
}

TEST(TuningJoint, CostIsTheMeanOfPlainRunsOnTheDerivedSeeds) {
  const TuningProblem p =
      LoadTuningProblem(WriteJointProblem("joint_crn", "noise_seeds: 3\nrescore_seeds: 0\n"));
  const Scenario& s = p.scenarios[0];
  ASSERT_EQ(s.noise_seeds, 3);
  ASSERT_EQ(NumRuns(s), 3u);
  // Seed 0 is the config's own (one realisation is what `simulate` runs); the others differ.
  EXPECT_EQ(RunConfig(s, 0).seed, s.config.seed);
  EXPECT_EQ(RunConfig(s, 1).seed, NoiseSeed(s.config.seed, 1));
  EXPECT_NE(RunConfig(s, 1).seed, RunConfig(s, 2).seed);
  EXPECT_NE(RunConfig(s, 1).seed, s.config.seed);
  const std::vector<double> x{1.3, 50.0};
  std::vector<double> costs;
  for (int j = 0; j < 3; ++j) {
    SimConfig c = s.config;
    c.seed = NoiseSeed(s.config.seed, j);
    costs.push_back(SeedRunCost(c, p, x));
  }
  // The premise: the realisations differ (else the mean would not be tested).
  EXPECT_GT(*std::max_element(costs.begin(), costs.end()),
            1.001 * *std::min_element(costs.begin(), costs.end()));
  Evaluator ev(p, 1);
  const Evaluation e = ev.Evaluate(x, false);
  ASSERT_TRUE(e.all_ok) << e.scenarios[0].message;
  const double mean = (costs[0] + costs[1] + costs[2]) / 3;
  // The same runs through the same Simulator code: only the order of a 3-term sum differs.
  EXPECT_NEAR(e.cost, mean, 1e-12 * mean);
  ASSERT_EQ(e.scenarios[0].seed_costs.size(), 3u);
  for (size_t j = 0; j < 3; ++j) EXPECT_NEAR(e.scenarios[0].seed_costs[j], costs[j], 1e-12 * mean);
  // The spread by hand: sample standard deviation and its standard error over K = 3.
  double ss = 0;
  for (double c : costs) ss += (c - mean) * (c - mean);
  const SeedSpread sp = SpreadOf(e);
  EXPECT_NEAR(sp.scenarios[0].sd, std::sqrt(ss / 2), 1e-9 * std::sqrt(ss / 2));
  EXPECT_NEAR(sp.standard_error, std::sqrt(ss / 2) / std::sqrt(3.0), 1e-9 * std::sqrt(ss / 2));
}

TEST(TuningJoint, ACandidateScoresTheSameInAnyOrderAndThreadCount) {
  const TuningProblem p =
      LoadTuningProblem(WriteJointProblem("joint_order", "noise_seeds: 4\nrescore_seeds: 0\n"));
  const std::vector<double> a{0.8, 3.0}, b{1.7, 400.0};
  Evaluator one(p, 1), two(p, 2);
  const Evaluation a1 = one.Evaluate(a, false), b1 = one.Evaluate(b, false);
  const Evaluation b2 = two.Evaluate(b, false), a2 = two.Evaluate(a, false);
  // Common random numbers: the same seeds for every candidate, so the cost is a function of the
  // parameters alone, bit for bit.
  EXPECT_EQ(a1.cost, a2.cost);
  EXPECT_EQ(b1.cost, b2.cost);
  EXPECT_NE(a1.cost, b1.cost);
  EXPECT_EQ(a1.scenarios[0].seed_costs, a2.scenarios[0].seed_costs);
}

TEST(TuningJoint, OneSeedIsTheConfigAsSimulateRunsIt) {
  const TuningProblem p = LoadTuningProblem(WriteJointProblem("joint_one", "rescore_seeds: 0\n"));
  ASSERT_EQ(NumRuns(p.scenarios[0]), 1u);
  const std::vector<double> x{1.1, 20.0};
  Evaluator ev(p, 1);
  const double cost = ev.Evaluate(x, false).cost;
  // The identical run: bit-equal.
  EXPECT_EQ(cost, SeedRunCost(p.scenarios[0].config, p, x));
}

TEST(TuningJoint, TheScaleParametersMultiplyTheCovariancesTheFilterAssumes) {
  const TuningProblem p = LoadTuningProblem(WriteJointProblem("joint_scale", ""));
  ASSERT_EQ(p.parameters.size(), 2u);
  const Parameter& q = p.parameters[1];
  EXPECT_FALSE(q.is_gain());
  EXPECT_TRUE(q.log_scale);  // the covariance scales default to log x
  EXPECT_EQ(q.base, 1.0);
  SimConfig c = p.scenarios[0].config;
  ApplyParameters(p, {1.0, 250.0}, &c);
  EXPECT_EQ(c.estimation.velocity_filter.process_cov_scale, 250.0);
  const FilterParams<2> f =
      VelocityFilterParams(c.estimation.velocity_filter, c.noise.velocity, Eigen::Vector2d::Zero());
  // Q = 250 W (the filter takes the noise truth, scaled), P0 = initial_cov_scale Q; R unchanged.
  const Eigen::Matrix2d w = c.noise.velocity.process_cov;
  EXPECT_TRUE(f.process_cov.isApprox(250.0 * w, 1e-15));
  EXPECT_TRUE(
      f.initial_cov.isApprox(c.estimation.velocity_filter.initial_cov_scale * 250.0 * w, 1e-15));
  EXPECT_TRUE(f.meas_cov.isApprox(c.noise.velocity.meas_cov, 1e-15));
  // The tuned value reaches tuned.yaml's text and back.
  const SimConfig back =
      ParseSimConfig(YAML::Load(SimConfigToYaml(TunedConfig(p, {1.0, 250.0}))), "t", ".", {});
  EXPECT_EQ(back.estimation.velocity_filter.process_cov_scale, 250.0);
}

TEST(TuningJoint, ExportsCarryTheScaledCovariances) {
  SimConfig c = LoadSimConfig(testing::SourcePath("configs/paper/noisy_line_bb_bsmc.yaml"));
  c.estimation.velocity_filter.process_cov_scale = 40.0;
  c.estimation.pose_filter.meas_cov_scale = 0.5;
  ExportOptions o;
  o.format = ExportFormat::kJson;
  const std::string text = ExportConfig(c, o);
  // The deployment states the covariances the filter uses, scales multiplied in.
  // The covariances carry the scales, the filter blocks do not; the provenance records them (for
  // `export --check`, which divides them out of the noise it simulates).
  const nlohmann::json j = nlohmann::json::parse(text).at("parameters");
  EXPECT_FALSE(j.at("estimation").at("velocity_filter").contains("process_cov_scale")) << text;
  EXPECT_FALSE(j.at("estimation").at("pose_filter").contains("meas_cov_scale")) << text;
  const auto& rec = j.at("provenance").at("biotrack_export").at("filter_cov_scales");
  EXPECT_EQ(rec.at("velocity_filter").at("process_cov_scale").get<double>(), 40.0);
  EXPECT_EQ(rec.at("pose_filter").at("meas_cov_scale").get<double>(), 0.5);
  const SimConfig defaults;
  const SimConfig d = ApplyDeployment(defaults, ParseDeployment(text, "d.json"));
  const FilterParams<2> want =
      VelocityFilterParams(c.estimation.velocity_filter, c.noise.velocity, Eigen::Vector2d::Zero());
  const FilterParams<2> got =
      VelocityFilterParams(d.estimation.velocity_filter, d.noise.velocity, Eigen::Vector2d::Zero());
  // Printed at round-trip precision: equal to the last bit or one rounding.
  EXPECT_TRUE(got.process_cov.isApprox(want.process_cov, 1e-15));
  EXPECT_TRUE(got.meas_cov.isApprox(want.meas_cov, 1e-15));
  const FilterParams<3> pw =
      PoseFilterParams(c.estimation.pose_filter, c.noise.pose, Eigen::Vector3d::Zero());
  const FilterParams<3> pg =
      PoseFilterParams(d.estimation.pose_filter, d.noise.pose, Eigen::Vector3d::Zero());
  EXPECT_TRUE(pg.meas_cov.isApprox(pw.meas_cov, 1e-15));
  EXPECT_TRUE(pg.meas_cov.isApprox(0.5 * c.noise.pose.meas_cov, 1e-15));
}

TEST(TuningJoint, LogScaleMapsTheUnitBoxGeometrically) {
  Parameter q;
  q.lower = 0.1;
  q.upper = 1000.0;
  q.log_scale = true;
  // The middle of the unit box is the geometric mean, sqrt(0.1 * 1000) = 10.
  EXPECT_NEAR(FromUnit(q, 0.5), 10.0, 1e-13);
  EXPECT_NEAR(FromUnit(q, 0.25), 1.0, 1e-14);
  EXPECT_EQ(FromUnit(q, 0.0), 0.1);
  EXPECT_EQ(FromUnit(q, 1.0), 1000.0);
  for (double x : {0.1, 0.37, 5.0, 999.0}) EXPECT_NEAR(FromUnit(q, ToUnit(q, x)), x, 1e-13 * x);
  // dx/du = x ln(upper / lower), against a central difference (h = 1e-6: error ~h^2 x ln^2).
  const double u = 0.6, h = 1e-6;
  const double fd = (FromUnit(q, u + h) - FromUnit(q, u - h)) / (2 * h);
  EXPECT_NEAR(UnitDerivative(q, FromUnit(q, u)), fd, 1e-6 * fd);
  q.log_scale = false;
  EXPECT_NEAR(FromUnit(q, 0.5), 500.05, 1e-12);
  EXPECT_EQ(UnitDerivative(q, 3.0), 999.9);
}

TEST(TuningJoint, ScaleAndFormsOfAParameterAreRead) {
  // The map form, with an explicit scale either way.
  const std::string dir = testing::TempDir("joint_forms_map");
  std::ofstream(dir + "/problem.yaml")
      << "base: " << testing::SourcePath("configs/paper/noisy_line_bb_bsmc.yaml")
      << "\nparameters:\n"
         "  controller.dynamic.k4: {range: [0.1, 100.0], scale: log}\n"
         "  estimation.pose_filter.meas_cov_scale: {range: [0.5, 2.0], scale: linear}\n"
         "  estimation.velocity_filter.switch_c: [2.0, 6.0]\n"
         "objective: {ise: {e1: 1.0}}\n";
  const TuningProblem p = LoadTuningProblem(dir + "/problem.yaml");
  EXPECT_TRUE(p.parameters[0].is_gain());
  EXPECT_TRUE(p.parameters[0].log_scale);
  EXPECT_FALSE(p.parameters[1].log_scale);
  EXPECT_FALSE(p.parameters[2].log_scale);
  EXPECT_EQ(p.parameters[2].base, 3.09);  // the paper's config pins its switch
}

std::string LoadError(const std::string& name, const std::string& base, const std::string& body) {
  const std::string dir = testing::TempDir(name);
  std::ofstream(dir + "/problem.yaml") << "base: " << testing::SourcePath(base) << "\n" << body;
  try {
    LoadTuningProblem(dir + "/problem.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(TuningJoint, AFilterParameterThatCannotActIsRefusedByName) {
  const std::string obj = "objective: {ise: {e1: 1.0}}\n";
  // The continuous circle has no filters.
  std::string m = LoadError("joint_err1", "configs/paper/circle_bb_bsmc.yaml",
                            "parameters: {estimation.velocity_filter.process_cov_scale: [1, "
                            "10]}\n" +
                                obj);
  EXPECT_NE(m.find("parameters.estimation.velocity_filter.process_cov_scale"), std::string::npos)
      << m;
  EXPECT_NE(m.find("no estimation block"), std::string::npos) << m;
  // A KF has no switch.
  m = LoadError("joint_err2", "configs/paper/estimation_normal_kf_ukf.yaml",
                "parameters: {estimation.velocity_filter.switch_c: [2, 5]}\n" + obj);
  EXPECT_NE(m.find("without a switch"), std::string::npos) << m;
  // A near miss names the key it meant.
  m = LoadError("joint_err3", "configs/paper/noisy_line_bb_bsmc.yaml",
                "parameters: {estimation.velocity_filter.proces_cov_scale: [1, 10]}\n" + obj);
  EXPECT_NE(m.find("did you mean 'estimation.velocity_filter.process_cov_scale'"),
            std::string::npos)
      << m;
  m = LoadError("joint_err4", "configs/paper/noisy_line_bb_bsmc.yaml",
                "parameters: {controller.dynamic.k4: {range: [1, 2], scale: cubic}}\n" + obj);
  EXPECT_NE(m.find("parameters.controller.dynamic.k4.scale"), std::string::npos) << m;
  m = LoadError("joint_err5", "configs/paper/noisy_line_bb_bsmc.yaml",
                "parameters: {controller.dynamic.k4: [1, 2]}\nnoise_seeds: 0\n" + obj);
  EXPECT_NE(m.find("noise_seeds"), std::string::npos) << m;
}

TEST(TuningJoint, FreshSeedsAreNotTuningSeedsAndReScoreTheResult) {
  const TuningProblem p = LoadTuningProblem(
      WriteJointProblem("joint_fresh",
                        "noise_seeds: 2\nrescore_seeds: 3\n"
                        "optimizer: {algorithm: LN_COBYLA, max_evaluations: 4, seed: 1}\n"
                        "verification: {skip: [tracking, lyapunov]}\n"));
  const TuningProblem f = WithFreshSeeds(p, 3);
  std::set<std::uint64_t> tuning, fresh;
  for (size_t k = 0; k < NumRuns(p.scenarios[0]); ++k)
    tuning.insert(RunConfig(p.scenarios[0], k).seed);
  for (size_t k = 0; k < NumRuns(f.scenarios[0]); ++k)
    fresh.insert(RunConfig(f.scenarios[0], k).seed);
  ASSERT_EQ(fresh.size(), 3u);
  for (std::uint64_t s : fresh) EXPECT_EQ(tuning.count(s), 0u) << s;
  // Disjoint for any noise_seeds: the fresh stream is another stream, not later indices.
  for (int j = 0; j < 50; ++j)
    for (int i = 0; i < 10; ++i) EXPECT_NE(FreshSeed(1, i), NoiseSeed(1, j));

  Evaluator ev(p, 2);
  const TuneResult r = Tune(ev, TuneOptions{});
  ASSERT_TRUE(r.rescored);
  std::vector<double> costs;
  for (int j = 0; j < 3; ++j) {
    SimConfig c = p.scenarios[0].config;
    c.seed = FreshSeed(c.seed, j);
    costs.push_back(SeedRunCost(c, p, r.x_best));
  }
  const double mean = (costs[0] + costs[1] + costs[2]) / 3;
  EXPECT_NEAR(r.rescore.cost, mean, 1e-12 * mean);
  // tuning.json reports both, with the agreement rule.
  const nlohmann::json j = nlohmann::json::parse(TuningJson(p, r));
  const auto& ns = j.at("noise_seeds");
  EXPECT_NEAR(ns.at("fresh").at("cost").get<double>(), mean, 1e-9 * mean);
  EXPECT_EQ(ns.at("fresh").at("scenarios")[0].at("costs").size(), 3u);
  EXPECT_EQ(ns.at("tuning").at("scenarios")[0].at("costs").size(), 2u);
  // The rule by hand: |tuning - fresh| <= 2 sqrt(se_t^2 + se_f^2), with the sample standard
  // deviations of the two tuning seeds' and the three fresh seeds' costs (one scenario).
  const std::vector<double> t = r.final.scenarios[0].seed_costs;
  ASSERT_EQ(t.size(), 2u);
  const double tm = (t[0] + t[1]) / 2,
               se_t = std::abs(t[0] - t[1]) / std::sqrt(2.0) / std::sqrt(2.0);
  double ss = 0;
  for (double c : costs) ss += (c - mean) * (c - mean);
  const double se_f = std::sqrt(ss / 2) / std::sqrt(3.0);
  EXPECT_NEAR(ns.at("tuning").at("standard_error").get<double>(), se_t, 1e-9 * tm);
  EXPECT_NEAR(ns.at("fresh").at("standard_error").get<double>(), se_f, 1e-9 * mean);
  EXPECT_EQ(ns.at("agree").get<bool>(),
            std::abs(tm - mean) <= 2 * std::sqrt(se_t * se_t + se_f * se_f));
}

TEST(TuningJoint, ASearchWhoseRunsAreDispatchedEndsBitForBitWhereTheLocalOneDoes) {
  // What Python's tune(client=) does, without the cluster: every run is made by another
  // Evaluator of the same problem (the re-score's by one of its fresh seeds, as a worker builds
  // it), one record per run, handed back in reverse order.
  const TuningProblem p = LoadTuningProblem(
      WriteJointProblem("joint_dispatch",
                        "noise_seeds: 2\nrescore_seeds: 3\n"
                        "optimizer: {algorithm: LN_COBYLA, max_evaluations: 4, seed: 1}\n"
                        "verification: {skip: [tracking, lyapunov]}\n"));
  std::map<int, std::unique_ptr<Evaluator>> workers;
  std::map<int, int> batches;  // by fresh_seeds
  auto dispatch = [&](const RunBatch& b) {
    EXPECT_EQ(b.problem_hash, p.hash);
    ++batches[b.fresh_seeds];
    std::unique_ptr<Evaluator>& w = workers[b.fresh_seeds];
    if (!w) {
      w = std::make_unique<Evaluator>(p, 1);
      if (b.fresh_seeds > 0) w = w->FreshSeeds(b.fresh_seeds);
    }
    std::vector<std::string> records;
    for (size_t u = b.num_runs; u-- > 0;) records.push_back(w->Runs(b.x, b.gradient, u, u + 1));
    return records;
  };
  Evaluator local(p, 2), dispatched(p, 1, dispatch);
  const TuneResult a = Tune(local, TuneOptions{}), b = Tune(dispatched, TuneOptions{});
  EXPECT_GE(batches[0], b.evaluations);  // one batch an evaluation (and the result's re-run)
  EXPECT_EQ(batches[3], 1);              // the re-score, on three fresh seeds
  ASSERT_TRUE(a.rescored && b.rescored);
  // Bit for bit: the same runs, summed in the same order.
  EXPECT_EQ(a.x_best, b.x_best);
  EXPECT_EQ(a.final.cost, b.final.cost);
  EXPECT_EQ(a.rescore.cost, b.rescore.cost);
  EXPECT_EQ(a.final.scenarios[0].seed_costs, b.final.scenarios[0].seed_costs);
  EXPECT_EQ(a.evaluations, b.evaluations);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t i = 0; i < a.history.size(); ++i)
    EXPECT_EQ(a.history[i].evaluation.cost, b.history[i].evaluation.cost) << i;
}

TEST(TuningJoint, SeedsAgreeWithinTwoCombinedStandardErrors) {
  SeedSpread a, b;
  a.scenarios.resize(1);
  a.scenarios[0].costs = {9.0, 11.0};  // more than one tuning seed: its own standard error
  a.cost = 10.0;
  a.standard_error = 0.3;
  b.standard_error = 0.4;  // combined 0.5: agree within 1.0
  b.cost = 10.99;
  EXPECT_TRUE(SeedsAgree(a, b));
  b.cost = 11.01;
  EXPECT_FALSE(SeedsAgree(a, b));
}

TEST(TuningJoint, WithOneTuningSeedTheFreshSpreadStandsInForItsError) {
  // One tuning seed has no spread of its own: the fresh per-seed sd is its standard error (a
  // single draw of sd sigma), not 0, which would flag an honest draw half the time.
  SeedSpread t, f;
  t.scenarios.resize(1);
  t.scenarios[0].costs = {5.0};
  t.cost = 5.0;
  f.scenarios.resize(1);
  f.scenarios[0].costs = {4.0, 6.0, 4.5, 5.5};
  f.scenarios[0].sd = 0.9;
  f.sd = 0.9;
  f.standard_error = 0.45;
  f.cost = 6.5;
  EXPECT_EQ(TuningStandardError(t, f), 0.9);
  // |5 - 6.5| = 1.5 <= 2 sqrt(0.81 + 0.2025) = 2.01
  EXPECT_TRUE(SeedsAgree(t, f));
  f.cost = 7.1;  // 2.1 > 2.01
  EXPECT_FALSE(SeedsAgree(t, f));
}

TEST(TuningJoint, TheTotalSpreadIsOverPerSeedTotalsWhenScenariosShareTheirSeeds) {
  // Two scenarios on the same seeds, perfectly correlated: the total's sd is that of the sums
  // (2 sd), not sqrt(2) sd.
  Evaluation e;
  e.scenarios.resize(2);
  e.scenarios[0].seed_costs = {1.0, 2.0, 3.0};
  e.scenarios[1].seed_costs = {1.0, 2.0, 3.0};
  e.scenarios[0].cost = e.scenarios[1].cost = 2.0;
  const SeedSpread s = SpreadOf(e);
  EXPECT_DOUBLE_EQ(s.scenarios[0].sd, 1.0);
  EXPECT_DOUBLE_EQ(s.sd, 2.0);
  EXPECT_DOUBLE_EQ(s.standard_error, 2.0 / std::sqrt(3.0));
  EXPECT_DOUBLE_EQ(s.cost, 4.0);
}

TEST(TuningJoint, SeedsAndCampaignSamplesRunSampleMajor) {
  const TuningProblem p = LoadTuningProblem(
      WriteJointProblem("joint_campaign",
                        "noise_seeds: 2\nrescore_seeds: 0\ncampaign:\n  samples: 2\n  vary:\n"
                        "    plant.mass: {uniform: [4.5, 5.5]}\n"));
  const Scenario& s = p.scenarios[0];
  ASSERT_EQ(NumRuns(s), 4u);
  EXPECT_EQ(RunName(s, 3), "line sample 1 seed 1");
  EXPECT_EQ(RunConfig(s, 3).seed, NoiseSeed(s.samples[1].seed, 1));
  EXPECT_EQ(RunConfig(s, 2).plant.mass, s.samples[1].plant.mass);
  const std::vector<double> x{1.2, 30.0};
  double expected = 0;  // the mean over samples of each sample's mean over its seeds
  for (size_t k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) {
      SimConfig c = s.samples[k];
      c.seed = NoiseSeed(c.seed, j);
      expected += SeedRunCost(c, p, x) / 4;
    }
  Evaluator ev(p, 2);
  const Evaluation e = ev.Evaluate(x, false);
  EXPECT_NEAR(e.cost, expected, 1e-12 * expected);
  ASSERT_EQ(e.scenarios[0].sample_costs.size(), 2u);
  ASSERT_EQ(e.scenarios[0].seed_costs.size(), 2u);
}

TEST(TuningJoint, NoiseFreeScenariosRunOnceAndUnsetScalesAreNotWritten) {
  // The circle is continuous and noise-free: a scenario-level noise_seeds is refused, the
  // problem's applies only where there is noise.
  std::string m = LoadError(
      "joint_quiet", "configs/paper/circle_bb_bsmc.yaml",
      "scenarios:\n  - {name: c, noise_seeds: 3}\nparameters: {controller.dynamic.k4: [0.5, "
      "2]}\nobjective: {ise: {e1: 1.0}}\n");
  EXPECT_NE(m.find("scenarios[0].noise_seeds"), std::string::npos) << m;
  m = LoadError("joint_quiet2", "configs/paper/circle_bb_bsmc.yaml",
                "noise_seeds: 3\nparameters: {controller.dynamic.k4: [0.5, 2]}\nobjective: {ise: "
                "{e1: 1.0}}\n");
  EXPECT_NE(m.find("no scenario draws noise"), std::string::npos) << m;
  m = LoadError("joint_rescore1", "configs/paper/noisy_line_bb_bsmc.yaml",
                "rescore_seeds: 1\nparameters: {controller.dynamic.k4: [0.5, 2]}\nobjective: "
                "{ise: {e1: 1.0}}\n");
  EXPECT_NE(m.find("rescore_seeds"), std::string::npos) << m;
  m = LoadError("joint_vary", "configs/paper/noisy_line_bb_bsmc.yaml",
                "parameters: {controller.dynamic.k4: [0.5, 2]}\nobjective: {ise: {e1: 1.0}}\n"
                "campaign: {samples: 2, vary: {controller.dynamic.k4: {uniform: [1, 2]}}}\n");
  EXPECT_NE(m.find("campaign.vary.controller.dynamic.k4"), std::string::npos) << m;
  // A config that does not set the scales writes none (its text, and so every hash of it, is
  // what it was before the keys existed).
  const SimConfig c = LoadSimConfig(testing::SourcePath("configs/paper/noisy_line_bb_bsmc.yaml"));
  EXPECT_EQ(SimConfigToYaml(c).find("process_cov_scale"), std::string::npos);
  EXPECT_EQ(SimConfigToYaml(c).find("meas_cov_scale"), std::string::npos);
}

}  // namespace
}  // namespace biotrack::tuning
