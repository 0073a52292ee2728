// The filters inside the sampled loop (docs/theory.md 6), end to end through the simulator.
//
// In this loop the plant's velocity update over one sample is exactly the velocity filter's
// model: with the torque held and no disturbance, v' and omega' are constant over the sample,
// so q_k = q_{k-1} + Gamma tau_{k-1} (CVODES integrates a constant to rtol 1e-8), plus the
// process noise drawn once per sample. The KF is then optimal and its error covariance
// reaches the scalar Riccati steady state per channel whatever the controller does with the
// estimate (the torque it feeds back is known to the filter).

#include <cmath>
#include <fstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "biotrack/config/config_io.h"
#include "biotrack/estimation/filters.h"
#include "biotrack/sim/simulator.h"
#include "test_util.h"

namespace biotrack {
namespace {

// Covariances the unit tests and the paper configs do not use.
constexpr double kWv = 3.0e-4, kWw = 5.0e-5, kNv = 1.0e-4, kNw = 2.0e-4;

SimConfig LineConfig(const std::string& velocity_filter, const std::string& pose_filter,
                     double duration, const std::string& faults) {
  const std::string yaml =
      "reference: {type: line, start: [0.0, 2.0], velocity: [1.0, 0.0]}\n"
      "simulation: {mode: sampled, duration: " +
      FormatNumber(duration) +
      ", sample_time: 0.01}\n"
      "noise:\n"
      "  velocity: {process_cov: [" +
      FormatNumber(kWv) + ", " + FormatNumber(kWw) + "], meas_cov: [" + FormatNumber(kNv) + ", " +
      FormatNumber(kNw) +
      "]}\n"
      "  pose: {process_cov: [2.0e-8, 2.0e-8, 1.0e-8], meas_cov: [2.0e-8, 2.0e-8, 1.0e-8]}\n"
      "estimation:\n"
      "  velocity_filter: {type: " +
      velocity_filter + "}\n  pose_filter: {type: " + pose_filter + "}\nfaults: " + faults +
      "\nseed: 7\n";
  return ParseSimConfig(YAML::Load(yaml), "test", ".", {});
}

using testing::SteadyPosterior;

/// Four standard deviations of a measured RMSE's sampling spread, relative (see
/// filters_test.cc: AR(1) error with coefficient 1 - K_ss).
double RmseTolerance(double w, double n, long samples) {
  const double rho = 1.0 - RandomWalkSteadyGain(w, n);
  return 4.0 * 0.5 *
         std::sqrt(2.0 / static_cast<double>(samples) * (1 + rho * rho) / (1 - rho * rho));
}

TEST(SampledEstimation, KalmanVelocityRmseEqualsTheRiccatiBound) {
  const SimConfig c = LineConfig("kf", "ekf", 200.0, "[]");
  const SimulationResult r = Simulate(c, NoTrajectory());
  ASSERT_TRUE(r.ok()) << r.message;
  const long n = r.rmse.samples;
  ASSERT_EQ(n, 20001);
  // About 2.5 % for v and 1.5 % for omega at 20001 samples.
  EXPECT_NEAR(r.rmse.v / std::sqrt(SteadyPosterior(kWv, kNv)), 1.0, RmseTolerance(kWv, kNv, n));
  EXPECT_NEAR(r.rmse.omega / std::sqrt(SteadyPosterior(kWw, kNw)), 1.0, RmseTolerance(kWw, kNw, n));
  EXPECT_EQ(r.velocity_switches, 0);
}

TEST(SampledEstimation, AsifMatchesKalmanWithoutFaults) {
  // Same seed, so the same noise draws: the two runs differ only through the ASIF's rare
  // switches (and the controller's reaction to them). The acceptance bound is 3 %.
  const SimulationResult kf = Simulate(LineConfig("kf", "ekf", 200.0, "[]"), NoTrajectory());
  // The defaults (switch_c 4, post_switch_c 4) and the paper's filter (3.09, the switch's
  // boundary after it) both match the KF.
  const SimulationResult asif = Simulate(LineConfig("asif", "aesif", 200.0, "[]"), NoTrajectory());
  const SimulationResult paper = Simulate(
      LineConfig("asif, switch_c: 3.09, post_switch_c: 0", "aesif", 200.0, "[]"), NoTrajectory());
  ASSERT_TRUE(kf.ok() && asif.ok() && paper.ok());
  for (const SimulationResult* r : {&asif, &paper}) {
    EXPECT_NEAR(r->rmse.v / kf.rmse.v, 1.0, 0.03);
    EXPECT_NEAR(r->rmse.omega / kf.rmse.omega, 1.0, 0.03);
  }
  // The switch is alive and as rare as the rule predicts: in steady state channel i fires
  // when |z~_i| > c sqrt(S_i) (estimation/filters.h), with probability erfc(c / sqrt(2)) per
  // channel whatever W / N is (0.2 % at c = 3.09, so about 80 of 20001 samples for two
  // channels). The binomial spread is about 11 % of that count; allow a factor 2. (At the
  // default c = 4 the rate is 0.013 % for the two channels, 2.5 samples: too few to test.)
  const double rate = 2.0 * std::erfc(3.09 / std::sqrt(2.0));
  const double expected = rate * static_cast<double>(paper.rmse.samples);
  EXPECT_GT(paper.velocity_switches, 0.5 * expected);
  EXPECT_LT(paper.velocity_switches, 2.0 * expected);
  EXPECT_LT(asif.velocity_switches, paper.velocity_switches);
}

TEST(SampledEstimation, AsifBeatsKalmanAfterAVelocityModelFault) {
  // docs/theory.md 5.9: from 12 s the filters' velocity model has F = diag(1.5, 1.5). The KF trusts
  // the wrong model and settles on a biased estimate; the ASIF switches to its fixed boundary and
  // follows the measurement, so its RMSE stays near sqrt(N_v). Required: at least 5x better.
  const std::string fault = "[{at: 12.0, model: velocity, kind: state_scale, factors: [1.5, 1.5]}]";
  const SimulationResult kf = Simulate(LineConfig("kf", "ekf", 20.0, fault), NoTrajectory());
  const SimulationResult asif = Simulate(LineConfig("asif", "aesif", 20.0, fault), NoTrajectory());
  ASSERT_TRUE(kf.ok() && asif.ok());
  EXPECT_GT(kf.rmse.v, 5.0 * asif.rmse.v);
  // The switch holds on (nearly) every one of the 800 samples after the fault.
  EXPECT_GT(asif.velocity_switches, 760);
}

TEST(SampledEstimation, FaultChangesOnlyTheFiltersModel) {
  // The measurements (and the truth before the fault) do not depend on the filters' model:
  // up to the fault the two runs are identical sample for sample.
  const std::string fault = "[{at: 4.0, model: pose, kind: state_scale, factors: [1.5, 1.5, 1.2]}]";
  const SimulationResult a = Simulate(LineConfig("kf", "ukf", 6.0, "[]"));
  const SimulationResult b = Simulate(LineConfig("kf", "ukf", 6.0, fault));
  ASSERT_TRUE(a.ok() && b.ok());
  for (size_t k = 0; k < 400; ++k)
    ASSERT_EQ(a.trajectory.rows[k][kColXHat], b.trajectory.rows[k][kColXHat]) << k;
  EXPECT_NE(a.trajectory.rows[400][kColXHat], b.trajectory.rows[400][kColXHat]);
}

TEST(PaperTablesCommand, WritesBothTablesForTheFourConfigs) {
  const std::string out = biotrack::testing::TempDir("paper-tables");
  // 20 seeds, as the README's tables (0.15 s for the 120 runs).
  const auto r = biotrack::testing::RunBiotrack("paper-tables --seeds 20 --threads 1 --configs " +
                                                biotrack::testing::SourcePath("configs/paper") +
                                                " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Table 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Table 2"), std::string::npos) << r.output;
  std::ifstream f(out + "/tables.json");
  ASSERT_TRUE(f.good());
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["seeds"].size(), 20u);
  for (const char* table : {"table1_normal", "table2_faulty"})
    for (const char* col : {"kf_ukf", "asif_aesif"})
      for (const char* state : {"v", "omega", "x", "y", "theta"}) {
        const nlohmann::json& e = j[table][col]["rmse"][state];
        EXPECT_GT(e["mean"].get<double>(), 0.0) << table << col << state;
        EXPECT_TRUE(e.contains("paper")) << table << col << state;
      }
  // The 4 s pose fault's two readings side by side. The literal one (x+ = 1.5 x + ...) moves the
  // KF's prediction by 0.5 x, metres, at every faulty step; the increment one (x+ = x + 1.5 v dt
  // cos theta) by 0.5 v dt, 5 mm: x's RMSE differs by about x / (v dt) = 4 m / 1 cm, over 100x.
  const nlohmann::json& literal = j["table2_faulty"]["kf_ukf"]["rmse"]["x"];
  const nlohmann::json& increment = j["table2_faulty_increment_scale"]["kf_ukf"]["rmse"]["x"];
  EXPECT_GT(literal["mean"].get<double>(), 100 * increment["mean"].get<double>());
  // The counts are the tables' own: Table 1's column once and one Table 2 per reading, a cell
  // within a factor 1.43 where 0.7 < ours / paper < 1.43, within 2 sd where |ours - paper| <=
  // 2 sd.
  const nlohmann::json& readings = j["fault_readings"];
  for (const auto& [reading, table] :
       {std::pair<const char*, const char*>{"state_scale", "table2_faulty"},
        {"increment_scale", "table2_faulty_increment_scale"}}) {
    int factor = 0, two_sd = 0;
    for (const auto& [t, cols] :
         {std::pair<std::string, std::vector<const char*>>{"table1_normal", {"kf_ukf"}},
          {table, {"kf_ukf", "asif_aesif"}}})
      for (const char* col : cols)
        for (const char* state : {"v", "omega", "x", "y", "theta"}) {
          const nlohmann::json& e = j[t][col]["rmse"][state];
          const double mean = e["mean"].get<double>(), paper = e["paper"].get<double>();
          factor += mean / paper > 0.7 && mean / paper < 1.43;
          two_sd += std::abs(mean - paper) <= 2 * e["sd"].get<double>();
        }
    EXPECT_EQ(readings[reading]["cells"].get<int>(), 15) << reading;
    EXPECT_EQ(readings[reading]["within_factor_1_43"].get<int>(), factor) << reading;
    EXPECT_EQ(readings[reading]["within_2_sd"].get<int>(), two_sd) << reading;
  }
  // The README's counts (the runs are seeded: exact).
  EXPECT_EQ(readings["state_scale"]["within_factor_1_43"].get<int>(), 8);
  EXPECT_EQ(readings["state_scale"]["within_2_sd"].get<int>(), 5);
  EXPECT_EQ(readings["increment_scale"]["within_factor_1_43"].get<int>(), 10);
  EXPECT_EQ(readings["increment_scale"]["within_2_sd"].get<int>(), 6);
  EXPECT_EQ(readings["favoured"], "increment_scale");
  // Table 1 has no fault: no torque from a first fault.
  EXPECT_TRUE(j["table1_normal"]["kf_ukf"]["max_torque_from_first_fault"].is_null());
  EXPECT_NE(r.output.find("the 4 s pose fault's two readings"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace biotrack
