// Deployment export (the README): the three formats carry the config's numbers with
// legal ROS 2 types, read back to a config that simulates identically, and --check exits 2
// beyond the dynamic-loop margin and 0 within it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <tuple>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/deploy/check.h"
#include "biotrack/deploy/export.h"
#include "biotrack/deploy/load.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/sim/simulator.h"
#include "test_util.h"

namespace biotrack {
namespace {

using testing::RunBiotrack;
using testing::TempDir;

// Gains no other test uses, a finite torque limit, a non-default control period, a full
// velocity covariance (exported row-major) and a tuned-style provenance block with a list of
// maps (which rcl cannot hold and must become a string).
constexpr const char* kConfig = R"(
robot: {mass: 4.3, inertia: 0.137, half_track: 0.61, wheel_radius: 0.21, torque_limit: 12.5,
        viscous_friction: [0.21, 0.37], accel_bias: [0.05, -0.03]}
reference: {type: line, start: [0.0, 1.5], velocity: [0.8, 0.1]}
controller:
  kinematic:
    law: bioinspired
    k1: 1.37
    k2: 3.1
    k3: 2.45
    neuron1: {A: 5.5, B: 1.75, D: 1.9}
    neuron2: {A: 3.25, B: 2.2, D: 2.05}
    neuron2_input: e3
    ramp_time_constant: 0.35
  dynamic:
    law: bioinspired_smc
    k4: 0.85
    k5: 1.15
    neuron4: {A: 7.5, B: 3.3, D: 3.6}
    neuron5: {A: 6.5, B: 2.9, D: 2.7}
    C4: 2.75
    C5: 1.85
    phi4: 0.6
    phi5: 0.45
  measurement_range: {position: 80.5, heading: 500.25, speed: 4.5, turn_rate: 6.25}
simulation: {mode: sampled, duration: 4.0, sample_time: 0.02}
estimation:
  velocity_filter: {type: asif, meas_cov: [[1.6e-4, 2.0e-5], [2.0e-5, 1.1e-4]], switch_c: 4.5,
                    post_switch_c: 3.5}
  pose_filter: {type: aesif}
seed: 7
provenance:
  tool_version: 0.0.9
  seed: 3
  cost_before: 12.5
  constraints: [{name: max_torque, value: 11.2}]
  bounds: [1, 2.5]
)";

// The config's numbers that every format must carry, by parameter path.
const std::map<std::string, double>& ExpectedNumbers() {
  static const std::map<std::string, double> m = {
      {"robot.mass", 4.3},
      {"robot.inertia", 0.137},
      {"robot.half_track", 0.61},
      {"robot.wheel_radius", 0.21},
      {"robot.torque_limit", 12.5},
      {"controller.kinematic.k1", 1.37},
      {"controller.kinematic.k2", 3.1},
      {"controller.kinematic.k3", 2.45},
      {"controller.kinematic.neuron1.A", 5.5},
      {"controller.kinematic.neuron1.D", 1.9},
      {"controller.kinematic.neuron2.B", 2.2},
      {"controller.kinematic.ramp_time_constant", 0.35},
      {"controller.dynamic.k4", 0.85},
      {"controller.dynamic.k5", 1.15},
      {"controller.dynamic.neuron4.B", 3.3},
      {"controller.dynamic.neuron5.D", 2.7},
      {"controller.dynamic.C4", 2.75},
      {"controller.dynamic.C5", 1.85},
      {"controller.dynamic.phi4", 0.6},
      {"controller.dynamic.phi5", 0.45},
      {"sample_time", 0.02},
      {"estimation.velocity_filter.switch_c", 4.5},
  };
  return m;
}

std::string WriteConfig(const std::string& dir) {
  const std::string path = dir + "/gains.yaml";
  WriteFileAtomically(path, kConfig);
  return path;
}

// Read through const nodes and copies only: assigning one YAML::Node to another rebinds the
// tree it came from.
YAML::Node At(const YAML::Node& n, const std::string& dotted) {
  const auto dot = dotted.find('.');
  const YAML::Node child = n[dotted.substr(0, dot)];
  return dot == std::string::npos ? child : At(child, dotted.substr(dot + 1));
}

// rcl's types for a plain YAML scalar: bool, int, float, else string; quoted = string.
enum class RclType { kBool, kInt, kFloat, kString };
RclType Classify(const YAML::Node& n) {
  if (n.Tag() == "!") return RclType::kString;
  const std::string& s = n.Scalar();
  if (s == "true" || s == "false") return RclType::kBool;
  if (std::regex_match(s, std::regex(R"([-+]?[0-9]+)"))) return RclType::kInt;
  // A float both rcl (strtod) and YAML 1.1 readers (PyYAML: a dot in the mantissa) accept.
  if (std::regex_match(s, std::regex(R"([-+]?[0-9]+\.[0-9]*([eE][-+][0-9]+)?)")) || s == ".inf" ||
      s == "-.inf" || s == ".nan")
    return RclType::kFloat;
  return RclType::kString;
}

// Walks ros__parameters: every leaf is a scalar or a non-empty list of scalars of one type.
void ExpectLegalTypes(const YAML::Node& n, const std::string& path) {
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it)
      ExpectLegalTypes(it->second, path + "." + it->first.as<std::string>());
    return;
  }
  if (n.IsScalar()) return;  // any of the four
  ASSERT_TRUE(n.IsSequence()) << path << " is neither a map, a scalar nor a list";
  ASSERT_GT(n.size(), 0u) << path << ": rcl cannot type an empty list";
  const RclType first = Classify(n[0]);
  for (const auto& item : n) {
    ASSERT_TRUE(item.IsScalar()) << path << ": a list of non-scalars";
    EXPECT_EQ(static_cast<int>(Classify(item)), static_cast<int>(first))
        << path << ": a list of mixed types";
  }
}

TEST(Export, RosFileIsNodeRosParametersWithLegalTypesAndTheConfigsNumbers) {
  const std::string dir = TempDir("export-ros");
  const std::string config = WriteConfig(dir);
  const auto r =
      RunBiotrack("export " + config + " --format ros2 --node my_tracker --namespace ns1 --out " +
                  dir + "/p.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node root = YAML::LoadFile(dir + "/p.yaml");
  ASSERT_TRUE(root.IsMap());
  ASSERT_EQ(root.size(), 1u);
  const YAML::Node params = root["ns1"]["my_tracker"]["ros__parameters"];
  ASSERT_TRUE(params.IsMap()) << "expected ns1: my_tracker: ros__parameters:";
  ExpectLegalTypes(params, "ros__parameters");
  for (const auto& [path, value] : ExpectedNumbers()) {
    const YAML::Node n = At(params, path);
    ASSERT_TRUE(n.IsScalar()) << path;
    EXPECT_EQ(static_cast<int>(Classify(n)), static_cast<int>(RclType::kFloat))
        << path << " = " << n.Scalar() << " must look like a float";
    EXPECT_EQ(n.as<double>(), value) << path;  // exact: FormatNumber round-trips
  }
  EXPECT_EQ(At(params, "controller.kinematic.law").Scalar(), "bioinspired");
  EXPECT_EQ(At(params, "controller.dynamic.law").Scalar(), "bioinspired_smc");
  // The full covariance, row-major; the pose filter's, taken from the noise truth, diagonal.
  const YAML::Node meas = At(params, "estimation.velocity_filter.meas_cov");
  ASSERT_EQ(meas.size(), 4u);
  EXPECT_EQ(meas[1].as<double>(), 2.0e-5);
  EXPECT_EQ(meas[3].as<double>(), 1.1e-4);
  EXPECT_EQ(At(params, "estimation.pose_filter.process_cov").size(), 3u);
  // Provenance: the export's own, and the tuned block with the list of maps as a string.
  EXPECT_EQ(At(params, "provenance.biotrack_export.tool_version").Tag(), "!");
  EXPECT_EQ(static_cast<int>(Classify(At(params, "provenance.seed"))),
            static_cast<int>(RclType::kInt));
  EXPECT_EQ(static_cast<int>(Classify(At(params, "provenance.constraints"))),
            static_cast<int>(RclType::kString));
  EXPECT_EQ(At(params, "provenance.bounds")[0].Scalar(), "1.0");  // int + float -> floats
}

TEST(Export, Nav2TemplateIsRefusedAndAWholeNav2FileStillReadsBack) {
  const std::string dir = TempDir("export-nav2");
  const std::string config = WriteConfig(dir);
  // biotrack ships no Nav2 plugin class, so it writes no plugin block naming one.
  const auto refused =
      RunBiotrack("export " + config + " --format ros2 --template nav2 --out " + dir + "/n.yaml");
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find("no Nav2 controller plugin"), std::string::npos) << refused.output;
  EXPECT_EQ(refused.output.find("BioinspiredController"), std::string::npos) << refused.output;
  const auto r = RunBiotrack("export " + config + " --format ros2 --node controller_server --out " +
                             dir + "/n.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadFile(dir + "/n.yaml").find("BioinspiredController"), std::string::npos);

  // Inside a whole parameter file (another node first), --check still finds biotrack's node:
  // k4 min(B4, D4) = 2.805 decides.
  YAML::Node file = YAML::LoadFile(dir + "/n.yaml");
  YAML::Node other_node;
  other_node["ros__parameters"]["use_sim_time"] = true;
  YAML::Node multi;
  multi["bt_navigator"] = other_node;
  multi["controller_server"] = file["controller_server"];
  YAML::Emitter out;
  out << multi;
  WriteFileAtomically(dir + "/nav2_full.yaml", out.c_str());
  EXPECT_EQ(RunBiotrack("export --check " + dir +
                        "/nav2_full.yaml --disturbance-bound 2.75,0 --scope dynamic")
                .exit_code,
            0);
  EXPECT_EQ(
      RunBiotrack("export --check " + dir + "/nav2_full.yaml --disturbance-bound 2.81,0").exit_code,
      2);
}

TEST(Export, JsonCarriesTheSameNumbers) {
  const std::string dir = TempDir("export-json");
  const std::string config = WriteConfig(dir);
  const auto r =
      RunBiotrack("export " + config + " --format json --node my_tracker --out " + dir + "/p.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(ReadFile(dir + "/p.json"));
  EXPECT_EQ(j["node"], "my_tracker");
  for (const auto& [path, value] : ExpectedNumbers()) {
    const nlohmann::json& n =
        j["parameters"]
         [nlohmann::json::json_pointer("/" + std::regex_replace(path, std::regex("\\."), "/"))];
    ASSERT_TRUE(n.is_number_float()) << path;
    EXPECT_EQ(n.get<double>(), value) << path;
  }
}

TEST(Export, HeaderCompilesAndHoldsTheNumbers) {
  const std::string dir = TempDir("export-header");
  const std::string config = WriteConfig(dir);
  const auto r = RunBiotrack("export " + config + " --format header --node my_tracker --out " +
                             dir + "/gains.h");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // static_asserts prove the values are constexpr; the program prints others to compare.
  WriteFileAtomically(dir + "/main.cc", R"(#include "gains.h"
#include <cmath>
#include <cstdio>
#include <cstring>
constexpr auto& p = my_tracker::kParameters;
static_assert(p.controller.dynamic.k4 == 0.85, "k4");
static_assert(p.controller.dynamic.neuron4.B == 3.3, "B4");
static_assert(p.robot.torque_limit == 12.5, "torque limit");
static_assert(p.robot.viscous_friction[1] == 0.37 && p.robot.accel_bias[1] == -0.03, "drift");
static_assert(p.estimation.velocity_filter.meas_cov.size() == 4, "full covariance");
int main() {
  std::printf("%.17g %.17g %.17g %s %s\n", p.controller.kinematic.k1, p.sample_time,
              p.estimation.velocity_filter.meas_cov[1], p.controller.kinematic.law,
              p.provenance.biotrack_export.tool_version);
  return 0;
}
)");
  const std::string exe = dir + "/prog";
  const std::string cmd = "c++ -std=c++17 -Wall -Werror -o " + exe + " " + dir + "/main.cc 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "the header does not compile: " << cmd;
  FILE* pipe = popen(exe.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buf[512] = {};
  ASSERT_NE(fgets(buf, sizeof buf, pipe), nullptr);
  pclose(pipe);
  std::istringstream out(buf);
  double k1, dt, cov;
  std::string law, version;
  out >> k1 >> dt >> cov >> law >> version;
  EXPECT_EQ(k1, 1.37);
  EXPECT_EQ(dt, 0.02);
  EXPECT_EQ(cov, 2.0e-5);
  EXPECT_EQ(law, "bioinspired");
  EXPECT_FALSE(version.empty());
}

// Read back, each format gives the same config: the same YAML and bit-identical metrics.
TEST(Export, EveryFormatReadsBackToAConfigThatSimulatesIdentically) {
  const std::string dir = TempDir("export-roundtrip");
  const SimConfig original = LoadSimConfig(WriteConfig(dir));
  const SimulationResult expected = Simulate(original, NoTrajectory());
  ASSERT_TRUE(expected.ok()) << expected.message;
  struct Case {
    ExportFormat format;
    bool nav2;
  };
  for (const Case c : {Case{ExportFormat::kRos2, false}, Case{ExportFormat::kJson, false},
                       Case{ExportFormat::kHeader, false}}) {
    ExportOptions o;
    o.format = c.format;
    o.nav2 = c.nav2;
    o.node = "rt";
    const DeploymentFile d = ParseDeployment(ExportConfig(original, o), "roundtrip");
    EXPECT_EQ(static_cast<int>(d.format), static_cast<int>(c.format));
    EXPECT_EQ(d.nav2, c.nav2);
    const SimConfig back = ApplyDeployment(original, d);
    // Everything but the provenance block (which gains the export's own entries) is the same;
    // the filter covariances the original took from `noise` are now explicit, with the same
    // values, so compare the controller-facing parts and the simulation.
    auto deployed_part = [](const SimConfig& x) {
      SimConfig part;
      part.robot = x.robot;
      part.controller = x.controller;
      part.simulation = x.simulation;
      return SimConfigToYaml(part);
    };
    EXPECT_EQ(deployed_part(back), deployed_part(original));
    const SimulationResult got = Simulate(back, NoTrajectory());
    ASSERT_TRUE(got.ok()) << got.message;
    // Exact equality: the same doubles in, the same deterministic run out.
    EXPECT_EQ(got.metrics.ise.e1, expected.metrics.ise.e1);
    EXPECT_EQ(got.metrics.ise.e2, expected.metrics.ise.e2);
    EXPECT_EQ(got.metrics.ise.e3, expected.metrics.ise.e3);
    EXPECT_EQ(got.metrics.max_abs.tau_l, expected.metrics.max_abs.tau_l);
    EXPECT_EQ(got.metrics.torque_total_variation, expected.metrics.torque_total_variation);
    EXPECT_EQ(got.rmse.v, expected.rmse.v);
    EXPECT_EQ(got.metrics.samples, expected.metrics.samples);
  }
}

// The model's friction and bias, and the measurement range, reach the runtime through every
// format; a file without them (written before they existed) still loads, as a model with
// neither and the default range.
TEST(Export, TheModelsFrictionAndBiasAndTheMeasurementRangeReachTheRuntimeAndMayBeAbsent) {
  const std::string dir = TempDir("export-drift");
  const SimConfig original = LoadSimConfig(WriteConfig(dir));
  for (ExportFormat f : {ExportFormat::kRos2, ExportFormat::kJson, ExportFormat::kHeader}) {
    ExportOptions o;
    o.format = f;
    o.node = "rt";
    const runtime::ControllerParams p =
        ControllerParamsFromDeployment(ParseDeployment(ExportConfig(original, o), "drift"));
    EXPECT_EQ(p.robot.viscous_friction, (std::array<double, 2>{0.21, 0.37}));
    EXPECT_EQ(p.robot.accel_bias, (std::array<double, 2>{0.05, -0.03}));
    EXPECT_EQ(p.measurement_range.position, 80.5);
    EXPECT_EQ(p.measurement_range.heading, 500.25);
    EXPECT_EQ(p.measurement_range.speed, 4.5);
    EXPECT_EQ(p.measurement_range.turn_rate, 6.25);
    // The velocity filter's boundary after a switch travels with the estimation block.
    EXPECT_GT(p.velocity_filter.params.switched_boundary[0], 0.0);
  }
  ExportOptions o;
  o.format = ExportFormat::kJson;
  nlohmann::json j = nlohmann::json::parse(ExportConfig(original, o));
  nlohmann::json* robot = nullptr;
  std::function<void(nlohmann::json&)> find = [&](nlohmann::json& n) {
    if (!n.is_object()) return;
    if (n.contains("robot") && n["robot"].contains("viscous_friction")) robot = &n["robot"];
    for (auto& [k, v] : n.items()) find(v);
  };
  find(j);
  ASSERT_NE(robot, nullptr) << j.dump();
  robot->erase("viscous_friction");
  robot->erase("accel_bias");
  // A group with some of its keys: the others have their defaults.
  j["parameters"]["controller"]["measurement_range"] = {{"speed", 2.5}};
  const runtime::ControllerParams partial =
      ControllerParamsFromDeployment(ParseDeployment(j.dump(), "partial"));
  EXPECT_EQ(partial.measurement_range.speed, 2.5);
  EXPECT_EQ(partial.measurement_range.position, MeasurementRange().position);
  ASSERT_EQ(j["parameters"]["controller"].erase("measurement_range"), 1u);
  const runtime::ControllerParams p =
      ControllerParamsFromDeployment(ParseDeployment(j.dump(), "old"));
  EXPECT_EQ(p.robot.viscous_friction, (std::array<double, 2>{0.0, 0.0}));
  EXPECT_EQ(p.robot.accel_bias, (std::array<double, 2>{0.0, 0.0}));
  EXPECT_EQ(p.robot.mass, 4.3);
  const MeasurementRange defaults;
  EXPECT_EQ(p.measurement_range.position, defaults.position);
  EXPECT_EQ(p.measurement_range.speed, defaults.speed);
}

// The pose filter's input_uncertainty travels with the file in every format (the default,
// velocity_filter); a file without the key, written before it existed, took the input as exact.
TEST(Export, ThePoseFiltersInputUncertaintyTravelsAndIsNoneWhenAbsent) {
  const std::string dir = TempDir("export-input-uncertainty");
  SimConfig original = LoadSimConfig(WriteConfig(dir));
  ASSERT_NE(original.estimation.pose_filter.type, FilterConfig::Type::kNone);
  for (ExportFormat f : {ExportFormat::kRos2, ExportFormat::kJson, ExportFormat::kHeader}) {
    ExportOptions o;
    o.format = f;
    o.node = "rt";
    EXPECT_TRUE(ControllerParamsFromDeployment(ParseDeployment(ExportConfig(original, o), "iu"))
                    .pose_filter.params.velocity_input_cov);
  }
  ExportOptions o;
  o.format = ExportFormat::kJson;
  nlohmann::json j = nlohmann::json::parse(ExportConfig(original, o));
  int erased = 0;
  std::function<void(nlohmann::json&)> strip = [&](nlohmann::json& n) {
    if (!n.is_object()) return;
    if (n.contains("pose_filter") && n["pose_filter"].is_object())
      erased += static_cast<int>(n["pose_filter"].erase("input_uncertainty"));
    for (auto& [k, v] : n.items()) strip(v);
  };
  strip(j);
  ASSERT_EQ(erased, 1) << j.dump();
  EXPECT_FALSE(ControllerParamsFromDeployment(ParseDeployment(j.dump(), "old"))
                   .pose_filter.params.velocity_input_cov);
  // Likewise an ASIF without post_switch_c (a file from before the default 4) takes the
  // switch's boundary after a switch: switched_boundary 0.
  std::function<void(nlohmann::json&)> strip_post = [&](nlohmann::json& n) {
    if (!n.is_object()) return;
    if (n.contains("velocity_filter") && n["velocity_filter"].is_object())
      erased += static_cast<int>(n["velocity_filter"].erase("post_switch_c"));
    for (auto& [k, v] : n.items()) strip_post(v);
  };
  ASSERT_GT(ControllerParamsFromDeployment(ParseDeployment(j.dump(), "new"))
                .velocity_filter.params.switched_boundary[0],
            0.0);
  strip_post(j);
  ASSERT_EQ(erased, 2) << j.dump();
  EXPECT_EQ(ControllerParamsFromDeployment(ParseDeployment(j.dump(), "old"))
                .velocity_filter.params.switched_boundary,
            Eigen::Vector2d::Zero());
  original.estimation.pose_filter.input_uncertainty = FilterConfig::InputUncertainty::kNone;
  EXPECT_FALSE(ControllerParamsFromDeployment(ParseDeployment(ExportConfig(original, o), "none"))
                   .pose_filter.params.velocity_input_cov);
}

// A deployment with a velocity filter only (the pose filter `none`, which has no
// input_uncertainty or post_switch_c) loads in every format, and checks.
TEST(Export, AVelocityFilterOnlyDeploymentLoads) {
  const std::string dir = TempDir("export-velocity-only");
  SimConfig c = LoadSimConfig(WriteConfig(dir));
  c.estimation.pose_filter = FilterConfig{};
  c.estimation.velocity_filter.type = FilterConfig::Type::kKf;
  for (ExportFormat f : {ExportFormat::kRos2, ExportFormat::kJson, ExportFormat::kHeader}) {
    ExportOptions o;
    o.format = f;
    o.node = "rt";
    const runtime::ControllerParams p =
        ControllerParamsFromDeployment(ParseDeployment(ExportConfig(c, o), "velocity-only"));
    EXPECT_EQ(p.pose_filter.kind, FilterKind::kNone);
    EXPECT_EQ(p.velocity_filter.kind, FilterKind::kKalman);
  }
}

// k4 min(B4, D4) = 0.85 * 3.3 = 2.805 m/s^2, k5 min(B5, D5) = 1.15 * 2.7 = 3.105 rad/s^2. A bound
// just above a margin must fail. Below it, --check also runs the verifier, whose numerical
// margin is bisected to 1 % and reported as the bracket's lower end: a bound must be more than
// 1 % below the margin to pass for sure, so 2 % below (2.75, 3.04) is used.
TEST(ExportCheck, ExitsTwoBeyondTheBsmcMarginAndZeroWithin) {
  const std::string dir = TempDir("export-check");
  const std::string config = WriteConfig(dir);
  for (const char* fmt : {"ros2", "json", "header"}) {
    const std::string file = dir + "/p." + fmt;
    ASSERT_EQ(RunBiotrack("export " + config + " --format " + fmt + " --out " + file).exit_code, 0);
    EXPECT_EQ(
        RunBiotrack("export --check " + file + " --disturbance-bound 2.75,3.04 --scope dynamic")
            .exit_code,
        0)
        << fmt;
    EXPECT_EQ(RunBiotrack("export --check " + file + " --disturbance-bound 2.81,3.04").exit_code, 2)
        << fmt;
    EXPECT_EQ(RunBiotrack("export --check " + file + " --disturbance-bound 2.75,3.11").exit_code, 2)
        << fmt;
  }
}

TEST(ExportCheck, SmcMarginIsTheSwitchingGain) {
  const std::string dir = TempDir("export-check-smc");
  const std::string config = WriteConfig(dir);
  ASSERT_EQ(RunBiotrack("export " + config +
                        " --set controller.dynamic.law=smc --format json --out " + dir + "/s.json")
                .exit_code,
            0);
  // C4 = 2.75 m/s^2, C5 = 1.85 rad/s^2; passing bounds 2 % below (see above).
  EXPECT_EQ(
      RunBiotrack("export --check " + dir + "/s.json --disturbance-bound 2.69,1.81 --scope dynamic")
          .exit_code,
      0);
  EXPECT_EQ(
      RunBiotrack("export --check " + dir + "/s.json --disturbance-bound 2.76,1.81").exit_code, 2);
  EXPECT_EQ(
      RunBiotrack("export --check " + dir + "/s.json --disturbance-bound 2.69,1.86").exit_code, 2);
}

TEST(ExportCheck, UnreadableInputExitsOne) {
  const std::string dir = TempDir("export-check-bad");
  WriteFileAtomically(dir + "/junk.yaml", "a: [1, 2\n");
  WriteFileAtomically(dir + "/other.yaml", "node: {not_params: 1}\n");
  ASSERT_EQ(RunBiotrack("export " + WriteConfig(dir) + " --format json --out " + dir + "/ok.json")
                .exit_code,
            0);
  nlohmann::json j = nlohmann::json::parse(ReadFile(dir + "/ok.json"));
  j["parameters"]["robot"]["mass"] = -1.0;
  WriteFileAtomically(dir + "/bad.json", j.dump());
  EXPECT_EQ(RunBiotrack("export --check " + dir + "/missing.yaml").exit_code, 1);
  EXPECT_EQ(RunBiotrack("export --check " + dir + "/junk.yaml").exit_code, 1);
  EXPECT_EQ(RunBiotrack("export --check " + dir + "/other.yaml").exit_code, 1);
  const auto bad = RunBiotrack("export --check " + dir + "/bad.json");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("robot.mass"), std::string::npos) << bad.output;
  EXPECT_EQ(RunBiotrack("export --check " + dir + "/bad.json --disturbance-bound 1").exit_code, 1);
}

// A repeated key is refused by name, in both file formats (JSON and yaml-cpp keep one of the
// two silently: k4 = 1.0 then 0.05 deployed 0.05), as a config refuses it.
TEST(ExportCheck, ARepeatedKeyIsRefusedNamingIt) {
  const std::string dir = TempDir("export-check-dup");
  const std::string config = WriteConfig(dir);
  ASSERT_EQ(RunBiotrack("export " + config + " --format json --out " + dir + "/ok.json").exit_code,
            0);
  ASSERT_EQ(RunBiotrack("export " + config + " --format ros2 --out " + dir + "/ok.yaml").exit_code,
            0);
  EXPECT_EQ(RunBiotrack("export --check " + dir + "/ok.json").exit_code, 0);
  EXPECT_EQ(RunBiotrack("export --check " + dir + "/ok.yaml").exit_code, 0);
  // JSON: a second "k4" right after the first one inside "dynamic".
  std::string json = ReadFile(dir + "/ok.json");
  const auto at = json.find("\"k4\"");
  ASSERT_NE(at, std::string::npos);
  json.insert(at, "\"k4\": 0.05, ");
  WriteFileAtomically(dir + "/dup.json", json);
  const auto rj = RunBiotrack("export --check " + dir + "/dup.json");
  EXPECT_EQ(rj.exit_code, 1) << rj.output;
  EXPECT_NE(rj.output.find("parameters.controller.dynamic.k4: given twice"), std::string::npos)
      << rj.output;
  // ROS 2 YAML: the same key twice in one block.
  std::string yaml = ReadFile(dir + "/ok.yaml");
  const auto line = yaml.find("k4:");
  ASSERT_NE(line, std::string::npos);
  const auto bol = yaml.rfind('\n', line) + 1;
  const std::string indent = yaml.substr(bol, line - bol);
  yaml.insert(bol, indent + "k4: 0.05\n");
  WriteFileAtomically(dir + "/dup.yaml", yaml);
  const auto ry = RunBiotrack("export --check " + dir + "/dup.yaml");
  EXPECT_EQ(ry.exit_code, 1) << ry.output;
  EXPECT_NE(ry.output.find("k4: given twice"), std::string::npos) << ry.output;
  // The C++ header: a field twice in one struct (a hand edit, or a provenance key).
  ExportOptions o;
  o.format = ExportFormat::kHeader;
  std::string header = ExportConfig(LoadSimConfig(config), o);
  const auto k4 = header.find("double k4 = ");
  ASSERT_NE(k4, std::string::npos);
  const auto k4_line = header.rfind('\n', k4) + 1;
  header.insert(k4_line, header.substr(k4_line, header.find('\n', k4) + 1 - k4_line));
  try {
    ParseDeployment(header, "dup.h");
    ADD_FAILURE() << "a repeated header field was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k4: given twice in the same struct"), std::string::npos)
        << e.what();
  }
}

// A file whose numbers pass their ranges but leave the controller no finite step is refused
// when loaded, by export --check and by whatever creates a controller from it: a mass of 5e-324
// (the allocation 0.5 m r underflows to 0) by the robot model's check, a gain of 1e308 by the
// trial step (its v_r is 1e307).
TEST(ExportCheck, AFileOnWhichNoStepRunsIsRefused) {
  const std::string dir = TempDir("export-check-unsteppable");
  const SimConfig original = LoadSimConfig(WriteConfig(dir));
  ExportOptions o;
  o.format = ExportFormat::kJson;
  const nlohmann::json good = nlohmann::json::parse(ExportConfig(original, o));
  EXPECT_NO_THROW(ControllerParamsFromDeployment(ParseDeployment(good.dump(), "good.json")));
  auto edited = [&](const char* what, const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = good;
    edit(j["parameters"]);
    const std::string path = dir + "/" + what + ".json";
    WriteFileAtomically(path, j.dump());
    return path;
  };
  const std::pair<std::string, const char*> cases[] = {
      {edited("tiny_mass", [](nlohmann::json& p) { p["robot"]["mass"] = 5e-324; }),
       "give the torque allocation 0.5 m r = 0"},
      {edited("huge_gain", [](nlohmann::json& p) { p["controller"]["kinematic"]["k1"] = 1e308; }),
       "a trial step at the start"}};
  for (const auto& [path, why] : cases) {
    const auto r = RunBiotrack("export --check " + path);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(why), std::string::npos) << r.output;
    EXPECT_THROW(LoadControllerParams(path), InputError);
  }
}

// Waypoints travel as a flat [x0, y0, x1, y1, ...] list and read back into exactly the config's
// points through every format (straight into the config, not a YAML node per number), and the
// reader's checks still name a bad point.
TEST(ExportCheck, WaypointsReadBackExactlyAndABadPointIsNamed) {
  const std::string dir = TempDir("export-waypoints");
  SimConfig original = LoadSimConfig(WriteConfig(dir));
  original.reference.type = ReferenceConfig::Type::kWaypoints;
  original.reference.points.clear();
  for (int i = 0; i < 500; ++i)  // numbers no short decimal holds exactly: a lossy path shows
    original.reference.points.push_back({0.1 * i + 1.0 / 3.0, std::sin(0.05 * i) / 7.0});
  for (ExportFormat f : {ExportFormat::kRos2, ExportFormat::kJson, ExportFormat::kHeader}) {
    ExportOptions o;
    o.format = f;
    o.node = "rt";
    const SimConfig back =
        ApplyDeployment(original, ParseDeployment(ExportConfig(original, o), "wp"));
    ASSERT_EQ(static_cast<int>(back.reference.type),
              static_cast<int>(ReferenceConfig::Type::kWaypoints));
    EXPECT_EQ(back.reference.points, original.reference.points) << static_cast<int>(f);
  }
  ExportOptions o;
  o.format = ExportFormat::kJson;
  const nlohmann::json good = nlohmann::json::parse(ExportConfig(original, o));
  auto refused = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = good;
    edit(j["parameters"]["reference"]["points"]);
    try {
      ApplyDeployment(original, ParseDeployment(j.dump(), "wp.json"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused([](nlohmann::json& p) {
              p[7] = ".nan";
            }).find("wp.json: parameters: reference.points[3][1]: expected a finite number"),
            std::string::npos);
  EXPECT_NE(refused([](nlohmann::json& p) {
              p[4] = p[2];
              p[5] = p[3];
            }).find("reference.points[2]: repeats the point before it"),
            std::string::npos);
  EXPECT_NE(refused([](nlohmann::json& p) {
              p = nlohmann::json::array({1.0, 2.0});
            }).find("reference.points: expected at least two points, found 1"),
            std::string::npos);
}

// A provenance block of many keys (a long tuning history) reads back whole and in order: each
// map is built by appending (it was a lookup per key, quadratic: 30 000 keys took 13.6 s).
TEST(ExportCheck, AProvenanceOfManyKeysReadsBackWholeAndInOrder) {
  const std::string dir = TempDir("export-many-keys");
  const SimConfig original = LoadSimConfig(WriteConfig(dir));
  ExportOptions o;
  o.format = ExportFormat::kJson;
  nlohmann::json j = nlohmann::json::parse(ExportConfig(original, o));
  constexpr int kKeys = 5000;
  nlohmann::json& history_out = j["parameters"]["provenance"]["history"];
  for (int i = 0; i < kKeys; ++i) history_out["key" + std::to_string(i)] = i;
  const SimConfig back = ApplyDeployment(original, ParseDeployment(j.dump(), "many.json"));
  const YAML::Node history = YAML::Load(back.provenance_yaml)["history"];
  ASSERT_TRUE(history.IsMap());
  ASSERT_EQ(history.size(), static_cast<size_t>(kKeys));
  // nlohmann::json keeps object keys sorted; the tree is read in that order.
  std::vector<std::string> sorted;
  for (int i = 0; i < kKeys; ++i) sorted.push_back("key" + std::to_string(i));
  std::sort(sorted.begin(), sorted.end());
  size_t k = 0;
  for (auto it = history.begin(); it != history.end(); ++it, ++k) {
    ASSERT_EQ(it->first.Scalar(), sorted[k]);
    ASSERT_EQ(it->second.as<int>(), std::stoi(sorted[k].substr(3)));
  }
}

// A deployed filter states its covariances (without one the config reader would take the
// simulator's `noise`, which a robot does not have), and the top level is export's.
TEST(ExportCheck, AFilterWithoutItsCovarianceOrAForeignTopLevelIsRefused) {
  const std::string dir = TempDir("export-check-cov");
  ASSERT_EQ(
      RunBiotrack("export " + testing::SourcePath("configs/paper/estimation_normal_kf_ukf.yaml") +
                  " --format json --out " + dir + "/kf.json")
          .exit_code,
      0);
  const nlohmann::json ok = nlohmann::json::parse(ReadFile(dir + "/kf.json"));
  for (const char* filter : {"velocity_filter", "pose_filter"})
    for (const char* cov : {"process_cov", "meas_cov"}) {
      nlohmann::json j = ok;
      ASSERT_TRUE(j["parameters"]["estimation"][filter].contains(cov)) << filter << cov;
      j["parameters"]["estimation"][filter].erase(cov);
      WriteFileAtomically(dir + "/bad.json", j.dump());
      const auto r = RunBiotrack("export --check " + dir + "/bad.json");
      EXPECT_EQ(r.exit_code, 1) << r.output;
      EXPECT_NE(r.output.find(std::string("estimation.") + filter + "." + cov + ": missing"),
                std::string::npos)
          << r.output;
    }
  // The top level: the format version is 1 (an integer), and nothing else is there.
  for (const auto& [key, value, word] :
       std::vector<std::tuple<std::string, nlohmann::json, std::string>>{
           {"biotrack_deployment", 2, "expected 1"},
           {"biotrack_deployment", "1", "expected 1"},
           {"gains", 1.0, "unknown top-level key"},
           {"node", 3, "expected a string"}}) {
    nlohmann::json j = ok;
    j[key] = value;
    WriteFileAtomically(dir + "/bad.json", j.dump());
    const auto r = RunBiotrack("export --check " + dir + "/bad.json");
    EXPECT_EQ(r.exit_code, 1) << key << r.output;
    EXPECT_NE(r.output.find(word), std::string::npos) << r.output;
  }
}

// A JSON file saved with a UTF-8 byte order mark is still JSON (it was read as ROS 2 YAML), and a
// control period too short for the checked run is refused naming sample_time (the message named
// simulation.duration, a key the file does not have).
TEST(ExportCheck, AByteOrderMarkIsSkippedAndATinyPeriodIsNamed) {
  const std::string dir = TempDir("export-check-bom");
  ASSERT_EQ(RunBiotrack("export " + WriteConfig(dir) + " --format json --out " + dir + "/ok.json")
                .exit_code,
            0);
  const std::string text = ReadFile(dir + "/ok.json");
  WriteFileAtomically(dir + "/bom.json", "\xEF\xBB\xBF" + text);
  const auto b = RunBiotrack("export --check " + dir + "/bom.json");
  EXPECT_EQ(b.exit_code, RunBiotrack("export --check " + dir + "/ok.json").exit_code) << b.output;
  EXPECT_NE(b.output.find("json deployment"), std::string::npos) << b.output;
  nlohmann::json j = nlohmann::json::parse(text);
  j["parameters"]["sample_time"] = 1e-300;
  WriteFileAtomically(dir + "/tiny.json", j.dump());
  const auto t = RunBiotrack("export --check " + dir + "/tiny.json");
  EXPECT_EQ(t.exit_code, 1) << t.output;
  EXPECT_NE(t.output.find("sample_time: expected a control period >="), std::string::npos)
      << t.output;
  EXPECT_EQ(t.output.find("simulation.duration"), std::string::npos) << t.output;
}

// A CSV reference named relative to the deployment file is read from the file's folder (it was
// read from the working directory of the command).
TEST(ExportCheck, ARelativeCsvReferenceIsTheFilesNeighbour) {
  const std::string dir = TempDir("export-check-csv");
  std::filesystem::create_directories(dir + "/cfg");
  std::filesystem::create_directories(dir + "/dep");
  std::string rows = "t,x,y\n";
  for (int k = 0; k <= 25; ++k) rows += std::to_string(k) + "," + std::to_string(k) + ",0\n";
  WriteFileAtomically(dir + "/cfg/ref.csv", rows);
  WriteFileAtomically(dir + "/dep/ref.csv", rows);
  WriteFileAtomically(dir + "/cfg/c.yaml",
                      "reference: {type: csv, file: ref.csv}\n"
                      "simulation: {mode: sampled, duration: 3.0, sample_time: 0.01}\n");
  ASSERT_EQ(RunBiotrack("export " + dir + "/cfg/c.yaml --format json --out " + dir + "/dep/d.json")
                .exit_code,
            0);
  nlohmann::json j = nlohmann::json::parse(ReadFile(dir + "/dep/d.json"));
  ASSERT_EQ(j["parameters"]["reference"]["file"], dir + "/cfg/ref.csv");  // written absolute
  j["parameters"]["reference"]["file"] = "ref.csv";                       // edited: relative
  WriteFileAtomically(dir + "/dep/d.json", j.dump());
  const auto r = RunBiotrack("export --check " + dir + "/dep/d.json");
  EXPECT_NE(r.exit_code, 1) << r.output;  // read (0 or 2 is the verdict)
  EXPECT_EQ(r.output.find("ref.csv"), std::string::npos) << r.output;  // no complaint about it
  std::filesystem::remove(dir + "/dep/ref.csv");
  const auto gone = RunBiotrack("export --check " + dir + "/dep/d.json");
  EXPECT_EQ(gone.exit_code, 1) << gone.output;
  EXPECT_NE(gone.output.find(dir + "/dep/ref.csv"), std::string::npos) << gone.output;
}

TEST(ExportCheck, ConditionsCoverEveryGain) {
  SimConfig c;
  const DeploymentCheck r = CheckDeployment(c, {0.5, 0.5});
  EXPECT_TRUE(r.pass());
  EXPECT_DOUBLE_EQ(r.velocity_margin, 4.0);  // paper: k4 = 1, B4 = D4 = 4 (docs/theory.md 4.3)
  c.controller.dynamic.k5 = -1.0;            // only code can set this: the loader refuses it
  EXPECT_FALSE(CheckDeployment(c, {0.0, 0.0}).pass());
}

TEST(Report, DrawsFiguresAndAnHtmlPageThatShowsThem) {
  const std::string dir = TempDir("report");
  const std::string config = WriteConfig(dir);
  ASSERT_EQ(RunBiotrack("simulate " + config + " --out " + dir + "/run -q").exit_code, 0);
  const auto r = RunBiotrack("report " + dir + "/run --out " + dir + "/rep");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string page = ReadFile(dir + "/rep/report.html");
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/rep")) {
    if (e.path().extension() != ".png") continue;
    const std::string png = ReadFile(e.path().string());
    EXPECT_EQ(png.substr(1, 3), "PNG") << e.path();
    EXPECT_GT(png.size(), 10000u) << e.path() << " is too small to be a drawn figure";
    EXPECT_NE(page.find(e.path().filename().string()), std::string::npos) << e.path();
    ++pngs;
  }
  EXPECT_GE(pngs, 4);  // path, velocities, torques, errors (+ estimates here)
  EXPECT_TRUE(std::filesystem::exists(dir + "/rep/estimates.png"));
  EXPECT_NE(page.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(page.find("ise.e1"), std::string::npos);  // the run's numbers
  EXPECT_EQ(RunBiotrack("report " + dir + "/nothing-here").exit_code, 1);
}

}  // namespace
}  // namespace biotrack

namespace biotrack {
namespace {

using testing::RunBiotrack;
using testing::TempDir;

// What the runtime needs of the writer: JSON's "no torque limit" is null (and reads back as
// none), ROS 2 parameter names are legal ROS names even for free-text provenance keys, and
// --check flags an integer where the runtime declares a double, with one verdict line and no
// empty sections.
TEST(Export, WritesWhatTheRuntimeAndRos2Read) {
  const std::string dir = TempDir("export-runtime");
  const std::string config = dir + "/c.yaml";
  WriteFileAtomically(config, R"(
robot: {torque_limit: .inf}
reference: {type: circle, center: [1.0, 2.0], radius: 1.5, angular_rate: 0.4, phase: 0.0}
controller:
  kinematic: {law: bioinspired}
  dynamic: {law: bioinspired_smc}
simulation: {mode: sampled, duration: 2.0, sample_time: 0.01}
provenance:
  constraints:
    "k5*B5 > 1.2*delta5": {value: 4.0, limit: 1.2}
    "2nd constraint": {value: 1.0, limit: 0.5}
)");
  ASSERT_EQ(RunBiotrack("export " + config + " --format json --out " + dir + "/d.json").exit_code,
            0);
  const nlohmann::json j = nlohmann::json::parse(ReadFile(dir + "/d.json"));
  EXPECT_TRUE(j["parameters"]["robot"]["torque_limit"].is_null());
  const SimConfig defaults;
  const SimConfig back = ApplyDeployment(defaults, ReadDeploymentFile(dir + "/d.json"));
  EXPECT_TRUE(std::isinf(back.robot.torque_limit));
  EXPECT_EQ(back.reference.radius, 1.5);  // the reference travels with the gains

  ASSERT_EQ(RunBiotrack("export " + config + " --format ros2 --out " + dir + "/d.yaml").exit_code,
            0);
  const YAML::Node ros = YAML::LoadFile(dir + "/d.yaml");
  const std::regex legal(R"([A-Za-z][A-Za-z0-9_]*)");
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& n,
                                                                        const std::string& path) {
    if (!n.IsMap()) return;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      EXPECT_TRUE(std::regex_match(key, legal) || key == "ros__parameters") << path << key;
      walk(it->second, path + key + ".");
    }
  };
  walk(ros, "");
  EXPECT_EQ(ros["biotrack_controller"]["ros__parameters"]["provenance"]["constraints"]
               ["k5_B5_1_2_delta5"]["name"]
                   .Scalar(),
            "k5*B5 > 1.2*delta5");

  // A hand-edited integer: ROS 2 would refuse it for a parameter declared as a double.
  std::string text = ReadFile(dir + "/d.yaml");
  const auto at = text.find("mass: 5.0");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 9, "mass: 5");
  WriteFileAtomically(dir + "/int.yaml", text);
  const auto r = RunBiotrack("export --check " + dir + "/int.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("robot.mass: an integer (5) where the runtime declares a double"),
            std::string::npos)
      << r.output;
  // The same for a list parameter written as integers (a double array in ROS 2).
  std::string list = ReadFile(dir + "/d.yaml");
  const auto fr = list.find("viscous_friction: [0.0, 0.0]");
  ASSERT_NE(fr, std::string::npos) << list;
  list.replace(fr, 28, "viscous_friction: [0, 0]");
  WriteFileAtomically(dir + "/intlist.yaml", list);
  const auto rl = RunBiotrack("export --check " + dir + "/intlist.yaml");
  EXPECT_EQ(rl.exit_code, 2) << rl.output;
  EXPECT_NE(rl.output.find("robot.viscous_friction: a list of integers"), std::string::npos)
      << rl.output;
  const auto ok = RunBiotrack("export --check " + dir + "/d.yaml");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  int verdicts = 0;
  std::istringstream lines(ok.output);
  std::string line, prev;
  while (std::getline(lines, line)) {
    verdicts += line.rfind("verdict:", 0) == 0;
    // A section title (no indent, ends in ':') must have an indented line under it.
    if (!prev.empty() && prev[0] != ' ' && prev.back() == ':') {
      EXPECT_TRUE(!line.empty() && line[0] == ' ') << "empty section '" << prev << "'";
    }
    prev = line;
  }
  EXPECT_EQ(verdicts, 1) << ok.output;
}

}  // namespace
}  // namespace biotrack
