// biotrack fit-model end to end: a good log gives model.yaml with every block of the issue's
// format (and its campaign block parses as a campaign's vary); --config is required; logs that
// fail fit-noise's checks, or do not identify the model, exit 1 naming the problem.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "biotrack/config/config_io.h"
#include "biotrack/tuning/model_fit.h"
#include "model_log_generator.h"
#include "noise_log_generator.h"
#include "test_util.h"

namespace biotrack {
namespace {

using testing::RunBiotrack;

using testing::WriteText;

// The truth's geometry with a believed mass and inertia 20 % off.
std::string RobotYaml(const testing::ModelTruth& t) {
  return "robot: {mass: " + FormatNumber(1.2 * t.robot.mass) +
         ", inertia: " + FormatNumber(0.8 * t.robot.inertia) +
         ", half_track: " + FormatNumber(t.robot.half_track) +
         ", wheel_radius: " + FormatNumber(t.robot.wheel_radius) + "}\n";
}

TEST(ModelFitCli, WritesModelYamlInTheDocumentedFormat) {
  const testing::ModelTruth t = testing::DefaultTruth();
  const std::string dir = testing::TempDir("fit-model-good");
  const std::string log =
      WriteText(dir, "log.csv", testing::NoiseLogToCsv(testing::GenerateModelLog(t, 3000, 21)));
  const std::string robot = WriteText(dir, "robot.yaml", RobotYaml(t));
  const auto r = RunBiotrack("fit-model " + log + " --config " + robot + " --out " + dir + "/m");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Ljung-Box"), std::string::npos) << r.output;
  const YAML::Node y = YAML::LoadFile(dir + "/m/model.yaml");
  // Every estimate within 4 of its standard errors of the truth (a false failure has
  // probability about 6e-5 per number).
  auto near = [&](const char* name, double est, double se, double truth) {
    EXPECT_GT(se, 0.0) << name;
    EXPECT_LE(std::abs(est - truth), 4.0 * se) << name << " " << est << " vs " << truth;
  };
  const YAML::Node se = y["standard_errors"];
  near("mass", y["robot"]["mass"].as<double>(), se["robot.mass"].as<double>(), t.robot.mass);
  near("inertia", y["robot"]["inertia"].as<double>(), se["robot.inertia"].as<double>(),
       t.robot.inertia);
  EXPECT_EQ(y["robot"]["half_track"].as<double>(), t.robot.half_track);
  EXPECT_EQ(y["robot"]["wheel_radius"].as<double>(), t.robot.wheel_radius);
  for (int c = 0; c < 2; ++c) {
    near("friction", y["robot"]["viscous_friction"][c].as<double>(),
         se["robot.viscous_friction"][c].as<double>(), t.friction[c]);
    near("bias", y["robot"]["accel_bias"][c].as<double>(), se["robot.accel_bias"][c].as<double>(),
         t.bias[c]);
    near("W", y["noise"]["velocity"]["process_cov"][c].as<double>(),
         se["noise.velocity.process_cov"][c].as<double>(), t.process_var[c]);
    near("N", y["noise"]["velocity"]["meas_cov"][c].as<double>(),
         se["noise.velocity.meas_cov"][c].as<double>(), t.meas_var[c]);
  }
  // The friction and bias are the controller's model now: no plant or disturbance block.
  EXPECT_FALSE(y["plant"]);
  EXPECT_FALSE(y["disturbance"]);
  // The campaign block carries (estimate, standard error) of each plant quantity.
  const YAML::Node vary = y["campaign"]["vary"];
  EXPECT_EQ(vary["plant.mass"]["normal"][0].as<double>(), y["robot"]["mass"].as<double>());
  EXPECT_EQ(vary["plant.mass"]["normal"][1].as<double>(), se["robot.mass"].as<double>());
  EXPECT_EQ(vary["plant.inertia"]["normal"][1].as<double>(), se["robot.inertia"].as<double>());
  EXPECT_EQ(vary["plant.accel_bias"]["normal"][1].size(), 2u);
  EXPECT_EQ(vary["plant.viscous_friction"]["normal"][0].size(), 2u);
  EXPECT_TRUE(y["fit"]["log_likelihood"].IsScalar());
  for (const char* ch : {"v", "omega"}) {
    const YAML::Node w = y["fit"]["whiteness"][ch];
    EXPECT_EQ(w["lags"].as<int>(), 20) << ch;
    EXPECT_GE(w["p_value"].as<double>(), 0.0) << ch;
    EXPECT_LE(w["p_value"].as<double>(), 1.0) << ch;
  }
  // The robot block pastes into a simulation config as the controller's whole model.
  YAML::Node root(YAML::NodeType::Map);
  root["robot"] = y["robot"];
  const SimConfig c = ParseSimConfig(root, "model.yaml", ".", {});
  EXPECT_EQ(c.robot.mass, y["robot"]["mass"].as<double>());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(c.robot.viscous_friction[i], y["robot"]["viscous_friction"][i].as<double>());
    EXPECT_EQ(c.robot.accel_bias[i], y["robot"]["accel_bias"][i].as<double>());
  }
  // model_fit.csv: one row per log row, for `report`.
  std::ifstream csv(dir + "/m/model_fit.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,v_meas,v_pred,v_pred_sd,omega_meas,omega_pred,omega_pred_sd");
  int rows = 0;
  while (std::getline(csv, line)) rows += !line.empty();
  EXPECT_EQ(rows, 3000 - kMaxInputDelay);  // the rows a delay search scores
  EXPECT_EQ(y["fit"]["input_delay"].as<int>(), 0);
  EXPECT_EQ(y["fit"]["input_delay_log_likelihood"].size(), static_cast<size_t>(kMaxInputDelay + 1));
  // --input-delay pins it (and scores every row after the first N).
  const auto pinned = RunBiotrack("fit-model " + log + " --config " + robot +
                                  " --input-delay 1 -q --out " + dir + "/m1");
  ASSERT_EQ(pinned.exit_code, 0) << pinned.output;
  const YAML::Node y1 = YAML::LoadFile(dir + "/m1/model.yaml");
  EXPECT_EQ(y1["fit"]["input_delay"].as<int>(), 1);
  EXPECT_FALSE(y1["fit"]["input_delay_found"].as<bool>());
  EXPECT_EQ(y1["fit"]["samples"].as<int>(), 2999);
}

// The simulator's own log of a robot with a plant block (mass, inertia, friction) and a bias,
// in closed loop under a controller that believes another robot: fit-model must find the plant
// (the simulator's exact hold with friction and per-sample process noise is fit-model's model),
// every number within 4 standard errors (a false failure has probability about 6e-5 each).
TEST(ModelFitCli, IdentifiesTheSimulatorsPlant) {
  const std::string dir = testing::TempDir("fit-model-sim");
  const auto sim = RunBiotrack("simulate " + testing::SourcePath("configs/model/real_robot.yaml") +
                               " --set simulation.duration=40 --seed 3 -q --out " + dir + "/run");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto r = RunBiotrack("fit-model " + dir + "/run/velocity_log.csv --config " +
                             testing::SourcePath("configs/paper/circle_bb_bsmc.yaml") +
                             " -q --out " + dir + "/m");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node y = YAML::LoadFile(dir + "/m/model.yaml");
  const YAML::Node se = y["standard_errors"];
  // The truth: configs/model/real_robot.yaml's plant and noise.
  auto near = [&](const char* name, double est, double s, double truth) {
    EXPECT_LE(std::abs(est - truth), 4.0 * s) << name << " " << est << " vs " << truth;
  };
  near("mass", y["robot"]["mass"].as<double>(), se["robot.mass"].as<double>(), 6.0);
  near("inertia", y["robot"]["inertia"].as<double>(), se["robot.inertia"].as<double>(), 0.13);
  const double friction[2] = {0.3, 0.5}, bias[2] = {0.2, -0.1}, w[2] = {1.5e-4, 1e-4};
  for (int c = 0; c < 2; ++c) {
    near("friction", y["robot"]["viscous_friction"][c].as<double>(),
         se["robot.viscous_friction"][c].as<double>(), friction[c]);
    near("bias", y["robot"]["accel_bias"][c].as<double>(), se["robot.accel_bias"][c].as<double>(),
         bias[c]);
    near("W", y["noise"]["velocity"]["process_cov"][c].as<double>(),
         se["noise.velocity.process_cov"][c].as<double>(), w[c]);
    near("N", y["noise"]["velocity"]["meas_cov"][c].as<double>(),
         se["noise.velocity.meas_cov"][c].as<double>(), w[c]);
  }
}

TEST(ModelFitCli, ConfigIsRequired) {
  const std::string dir = testing::TempDir("fit-model-noconfig");
  const std::string log =
      WriteText(dir, "log.csv",
                testing::NoiseLogToCsv(testing::GenerateModelLog(testing::DefaultTruth(), 500, 2)));
  const auto r = RunBiotrack("fit-model " + log + " --out " + dir + "/m");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--config"), std::string::npos) << r.output;
}

TEST(ModelFitCli, BadOrNonIdentifyingLogsExitOne) {
  const testing::ModelTruth t = testing::DefaultTruth();
  const std::string dir = testing::TempDir("fit-model-bad");
  const std::string robot = WriteText(dir, "robot.yaml", RobotYaml(t));
  NoiseLog same = testing::GenerateModelLog(t, 600, 3);
  same.inputs.col(1) = same.inputs.col(0);
  std::string good = testing::NoiseLogToCsv(testing::GenerateModelLog(t, 600, 3));
  std::string no_tau = good;
  no_tau.replace(0, no_tau.find('\n'), "t,tau_l,tau_x,v_meas,omega_meas");
  // Row 30 (file line 32) with a t off the uniform grid.
  size_t b = good.find('\n') + 1;
  for (int i = 0; i < 30; ++i) b = good.find('\n', b) + 1;
  const std::string jump =
      good.substr(0, b) + "0.305,0.2,0.3,0.4,0.1" + good.substr(good.find('\n', b));
  const struct {
    const char* name;
    std::string csv;
    std::string expect;
  } cases[] = {
      {"missing", no_tau, "missing column 'tau_r'"},
      {"jump", jump, ":32: column 't'"},
  };
  for (const auto& c : cases) {
    const std::string log = WriteText(dir, std::string(c.name) + ".csv", c.csv);
    const auto r = RunBiotrack("fit-model " + log + " --config " + robot + " --out " + dir + "/m");
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(log), std::string::npos) << c.name << ": " << r.output;
  }
  // No differential torque: a partial fit (exit 0) that names the inertia and writes no
  // inertia into robot:.
  {
    const std::string log =
        WriteText(dir, "no_differential_torque.csv", testing::NoiseLogToCsv(same));
    const auto r = RunBiotrack("fit-model " + log + " --config " + robot + " --out " + dir + "/p");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("robot.inertia is not identifiable"), std::string::npos) << r.output;
    const YAML::Node y = YAML::LoadFile(dir + "/p/model.yaml");
    EXPECT_FALSE(y["robot"]["inertia"]);
    EXPECT_TRUE(y["robot"]["mass"]);
  }
  // Malformed files get the reader's messages (file, line, column), never a crash.
  std::string nan_cell = good;
  b = good.find('\n') + 1;
  for (int i = 0; i < 40; ++i) b = good.find('\n', b) + 1;
  nan_cell = good.substr(0, b) + "0.4,1.0,1.0,nan,0.001" + good.substr(good.find('\n', b));
  const struct {
    const char* name;
    std::string csv;
    std::string expect;
  } files[] = {
      {"empty", "", "empty"},
      {"header_only", "t,tau_l,tau_r,v_meas,omega_meas\n", "found 0"},
      {"binary", std::string("t,tau_l\x01\x02\x03\n\x7f\x05", 14), "binary"},
      {"nan_cell", nan_cell, ":42: column 'v_meas'"},
      {"short", good.substr(0, good.find('\n', 0)) + "\n0,1,1,0.1,0.2\n0.01,1,2,0.3,0.1\n",
       "too few samples"},
  };
  for (const auto& c : files) {
    const std::string log = WriteText(dir, std::string(c.name) + ".csv", c.csv);
    const auto r = RunBiotrack("fit-model " + log + " --config " + robot + " --out " + dir + "/m");
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.name << ": " << r.output;
  }
  const auto missing = RunBiotrack("fit-model " + dir + "/nothing.csv --config " + robot);
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("nothing.csv"), std::string::npos) << missing.output;
  // A config with an invalid geometry is refused before the log is read.
  const std::string bad_robot = WriteText(dir, "bad_robot.yaml", "robot: {wheel_radius: -0.1}\n");
  const auto r = RunBiotrack("fit-model " + dir + "/missing.csv --config " + bad_robot);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("wheel_radius"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace biotrack
