// biotrack fit-noise end to end: a good log gives noise.yaml whose estimation block pastes into
// a simulation config; bad logs exit 1 with a message naming the column or the line.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "biotrack/config/config_io.h"
#include "biotrack/tuning/noise_fit.h"
#include "noise_log_generator.h"
#include "test_util.h"

namespace biotrack {
namespace {

using testing::Diag;
using testing::RunBiotrack;

using testing::WriteText;

std::string GoodVelocityCsv(int samples = 1000) {
  return testing::NoiseLogToCsv(testing::GenerateVelocityLog(RobotParams{}, Diag({2e-4, 5e-5}),
                                                             Diag({1e-4, 2e-4}), samples, 5));
}

// Replaces the text of data row `row` (0-based, after the header) by `text`.
std::string ReplaceRow(const std::string& csv, int row, const std::string& text) {
  size_t b = csv.find('\n') + 1;
  for (int i = 0; i < row; ++i) b = csv.find('\n', b) + 1;
  const size_t e = csv.find('\n', b);
  return csv.substr(0, b) + text + csv.substr(e);
}

TEST(NoiseFitCli, WritesNoiseYamlWhoseEstimationBlockParses) {
  const std::string dir = testing::TempDir("fit-noise-good");
  const std::string log = WriteText(dir, "velocity_log.csv", GoodVelocityCsv());
  // Without a robot the velocity model is refused (the log is not in a run directory).
  const auto none = RunBiotrack("fit-noise " + log + " --model velocity --out " + dir + "/fit");
  EXPECT_EQ(none.exit_code, 1) << none.output;
  EXPECT_NE(none.output.find("--config"), std::string::npos) << none.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/fit/noise.yaml"));
  // The log's generator used the paper's robot (RobotParams{}), which circle_bb_bsmc.yaml has.
  const std::string paper = std::string(BIOTRACK_SOURCE_DIR) + "/configs/paper/circle_bb_bsmc.yaml";
  const auto r = RunBiotrack("fit-noise " + log + " --model velocity --config " + paper +
                             " --out " + dir + "/fit");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("robot (velocity model) from " + paper + ": mass 5 kg"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("switch_c"), std::string::npos) << r.output;
  const YAML::Node y = YAML::LoadFile(dir + "/fit/noise.yaml");
  for (const char* key : {"model", "process_cov", "meas_cov", "process_cov_stderr",
                          "meas_cov_stderr", "log_likelihood", "samples", "estimation"})
    EXPECT_TRUE(y[key]) << key;
  EXPECT_EQ(y["model"].as<std::string>(), "velocity");
  EXPECT_EQ(y["samples"].as<int>(), 1000);
  EXPECT_EQ(y["process_cov"].size(), 2u);
  // The estimation block is a valid part of a simulation config.
  YAML::Node root(YAML::NodeType::Map);
  root["simulation"]["mode"] = "sampled";  // filters need the sampled loop
  root["estimation"] = y["estimation"];
  const SimConfig c = ParseSimConfig(root, "noise.yaml", ".", {});
  EXPECT_EQ(c.estimation.velocity_filter.type, FilterConfig::Type::kAsif);
  EXPECT_DOUBLE_EQ(c.estimation.velocity_filter.process_cov(0, 0),
                   y["process_cov"][0].as<double>());
  EXPECT_DOUBLE_EQ(c.estimation.velocity_filter.switch_c, y["switch"]["switch_c"].as<double>());
}

TEST(NoiseFitCli, FullPoseAlsEstimationBlockParses) {
  const std::string dir = testing::TempDir("fit-noise-pose-full");
  const std::string csv = testing::NoiseLogToCsv(
      testing::GeneratePoseLog(Diag({5e-8, 3e-8, 2e-8}), Diag({1e-7, 2e-7, 5e-8}), 1000, 6));
  const std::string log = WriteText(dir, "pose_log.csv", csv);
  const auto r = RunBiotrack("fit-noise " + log + " --model pose --full --method als -q --out " +
                             dir + "/fit");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node y = YAML::LoadFile(dir + "/fit/noise.yaml");
  EXPECT_EQ(y["process_cov"][0].size(), 3u);  // rows
  YAML::Node root(YAML::NodeType::Map);
  root["simulation"]["mode"] = "sampled";  // filters need the sampled loop
  root["estimation"] = y["estimation"];
  const SimConfig c = ParseSimConfig(root, "noise.yaml", ".", {});
  EXPECT_EQ(c.estimation.pose_filter.type, FilterConfig::Type::kAesif);
}

// The simulator's own velocity log (workflows/run_files.cc, VelocityLogCsv) follows the velocity
// model exactly (held torque, d = 0, process noise once per sample), so the fit must give back the
// config's W = N = diag[1.5e-4, 1e-4] within 4 standard errors (probability 6e-5 per entry of a
// false failure). 40 s = 4000 samples: relative standard errors of about 5 %.
TEST(NoiseFitCli, RecoversTheSimulatorsVelocityNoise) {
  const std::string dir = testing::TempDir("fit-noise-sim");
  const std::string config = testing::SourcePath("configs/paper/noisy_line_bb_bsmc.yaml");
  const auto sim = RunBiotrack("simulate " + config +
                               " --set simulation.duration=40 --seed 2 -q --out " + dir + "/run");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto r =
      RunBiotrack("fit-noise " + dir + "/run/velocity_log.csv --model velocity --config " + config +
                  " -q --out " + dir + "/fit");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node y = YAML::LoadFile(dir + "/fit/noise.yaml");
  const double truth[2] = {1.5e-4, 1e-4};
  for (const char* key : {"process_cov", "meas_cov"})
    for (int i = 0; i < 2; ++i) {
      const double est = y[key][i].as<double>();
      const double se = y[std::string(key) + "_stderr"][i].as<double>();
      EXPECT_LE(std::abs(est - truth[i]), 4.0 * se) << key << i << " est " << est;
      EXPECT_LT(se, 0.1 * truth[i]) << key << i;
    }
  // Without --config the robot comes from the run directory's config.resolved.yaml, and the fit
  // is the same (the same robot): the identical noise.yaml.
  const auto beside = RunBiotrack("fit-noise " + dir +
                                  "/run/velocity_log.csv --model velocity --out " + dir + "/fit2");
  ASSERT_EQ(beside.exit_code, 0) << beside.output;
  EXPECT_NE(beside.output.find("from " + dir + "/run/config.resolved.yaml"), std::string::npos)
      << beside.output;
  EXPECT_EQ(YAML::LoadFile(dir + "/fit2/noise.yaml")["process_cov"][0].as<double>(),
            y["process_cov"][0].as<double>());
}

struct BadLog {
  const char* name;
  std::string csv;
  std::string expect;  // in the message
};

// A robot with viscous friction (configs/model/friction_robot.yaml, 60 s = 6000 samples): the
// run's config.resolved.yaml holds the plant's friction, so the fit beside it uses the model
// with friction and gives back W = N = diag[1.5e-4, 1e-4] within 4 standard errors. A config
// without the friction is refused (exit 1, nothing written): fit-model's model explains the log
// far better (log-likelihood up by hundreds against the 20 a correct model exceeds with
// probability 1e-6), which the message says, naming fit-model.
TEST(NoiseFitCli, UsesTheLoggedRobotsFrictionAndRefusesAModelWithout) {
  const std::string dir = testing::TempDir("fit-noise-friction");
  const auto sim =
      RunBiotrack("simulate " + testing::SourcePath("configs/model/friction_robot.yaml") +
                  " --set simulation.duration=60 --seed 4 -q --out " + dir + "/run");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const std::string log = dir + "/run/velocity_log.csv";
  const auto r = RunBiotrack("fit-noise " + log + " --model velocity --out " + dir + "/fit");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("viscous_friction [0.8, 0.3]"), std::string::npos) << r.output;
  const YAML::Node y = YAML::LoadFile(dir + "/fit/noise.yaml");
  const double truth[2] = {1.5e-4, 1e-4};
  for (const char* key : {"process_cov", "meas_cov"})
    for (int i = 0; i < 2; ++i)
      EXPECT_LE(std::abs(y[key][i].as<double>() - truth[i]),
                4.0 * y[std::string(key) + "_stderr"][i].as<double>())
          << key << " " << i;
  const std::string bare = WriteText(
      dir, "bare.yaml", "robot: {mass: 28.0, inertia: 1.2, half_track: 0.3, wheel_radius: 0.1}\n");
  const auto refused = RunBiotrack("fit-noise " + log + " --model velocity --config " + bare +
                                   " --out " + dir + "/fit-bare");
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find("misses dynamics the log has"), std::string::npos)
      << refused.output;
  EXPECT_NE(refused.output.find("fit-model"), std::string::npos) << refused.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/fit-bare/noise.yaml"));
  // ALS fits the frictionless model only: refused with friction, naming mle.
  const auto als =
      RunBiotrack("fit-noise " + log + " --model velocity --method als --out " + dir + "/fit-als");
  EXPECT_EQ(als.exit_code, 1) << als.output;
  EXPECT_NE(als.output.find("--method mle"), std::string::npos) << als.output;
}

// A variance without a finite standard error, or with one beyond ten times itself, is refused
// by name; a determined fit passes.
TEST(NoiseFitUnidentified, NamesTheUndeterminedVariance) {
  NoiseFitResult r;
  r.model = NoiseModel::kVelocity;
  r.process_cov = Diag({1e-4, 2e-4});
  r.meas_cov = Diag({3e-4, 4e-4});
  r.process_cov_stderr = Diag({1e-5, 2e-5});
  r.meas_cov_stderr = Diag({3e-5, 4e-5});
  EXPECT_EQ(NoiseFitUnidentified(r), "");
  r.meas_cov(0, 0) = 3.78e-10;
  r.meas_cov_stderr(0, 0) = std::nan("");
  r.message = "no standard errors: the observed information is not positive definite";
  const std::string m = NoiseFitUnidentified(r);
  EXPECT_NE(m.find("meas_cov v = 3.78e-10"), std::string::npos) << m;
  EXPECT_NE(m.find("not positive definite"), std::string::npos) << m;
  EXPECT_NE(m.find("fit-model"), std::string::npos) << m;
  r.meas_cov_stderr(0, 0) = 4e-9;  // finite, but 10.6 times the value
  EXPECT_NE(NoiseFitUnidentified(r).find("times the value"), std::string::npos);
  r.meas_cov_stderr(0, 0) = 3.7e-9;  // 9.8 times: still determined
  EXPECT_EQ(NoiseFitUnidentified(r), "");
}

TEST(NoiseFitCli, BadLogsExitOneNamingColumnOrLine) {
  const std::string good = GoodVelocityCsv(300);
  std::string no_omega = good;
  no_omega.replace(0, no_omega.find('\n'), "t,tau_l,tau_r,v_meas,w_meas");
  // Row 10 is file line 12 (header on line 1).
  const std::string nan_row = ReplaceRow(good, 10, "0.1,0.2,0.3,nan,0.1");
  const std::string inf_row = ReplaceRow(good, 20, "0.2,inf,0.3,0.4,0.1");
  const std::string jump = ReplaceRow(good, 30, "0.305,0.2,0.3,0.4,0.1");
  std::string few = good.substr(0, good.find('\n') + 1);
  for (int k = 0; k < 50; ++k)
    few += FormatNumber(0.01 * k) + ",0,0," + std::to_string(k % 3) + ",1\n";
  const BadLog cases[] = {
      {"missing", no_omega, "missing column 'omega_meas'"},
      {"nan", nan_row, ":12: column 'v_meas'"},
      {"inf", inf_row, ":22: column 'tau_l'"},
      {"jump", jump, ":32: column 't'"},
      {"few", few, "too few samples"},
  };
  const std::string dir = testing::TempDir("fit-noise-bad");
  for (const BadLog& c : cases) {
    const std::string log = WriteText(dir, std::string(c.name) + ".csv", c.csv);
    const auto r = RunBiotrack("fit-noise " + log + " --model velocity --out " + dir + "/out");
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.name << ": " << r.output;
  }
  // A pose log given to the velocity model names the first missing column.
  const std::string pose =
      WriteText(dir, "pose.csv",
                testing::NoiseLogToCsv(testing::GeneratePoseLog(Diag({5e-8, 3e-8, 2e-8}),
                                                                Diag({1e-7, 2e-7, 5e-8}), 200, 1)));
  const auto r = RunBiotrack("fit-noise " + pose + " --model velocity --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("missing column 'tau_l'"), std::string::npos) << r.output;
  // Bad options.
  const auto rate = RunBiotrack("fit-noise " + pose + " --model pose --false-switch-rate 2 --out " +
                                dir + "/out");
  EXPECT_EQ(rate.exit_code, 1) << rate.output;
  EXPECT_NE(rate.output.find("false_switch_rate"), std::string::npos) << rate.output;
  const auto model = RunBiotrack("fit-noise " + pose + " --model speed --out " + dir + "/out");
  EXPECT_EQ(model.exit_code, 1) << model.output;
}

}  // namespace
}  // namespace biotrack
