// Every entry point users hand input to, driven end to end through the built command with
// malformed input: each case must exit 1 (bad input: never a signal, an abort or the numerical
// code 3) with a message that names what is wrong (the file, the key or column, the line).
// Also: a loop driven to blow up ends with a "diverged" status, and a tune killed with SIGKILL
// leaves only complete files and resumes.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "reliability/reliability_util.h"

namespace biotrack {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::SourcePath;
using testing::TempDir;

// Runs `biotrack ARGS` as RunBiotrack does, under coreutils `timeout`: a hang is killed after
// kMalformedHangSeconds (exit 137) instead of stalling the suite. Every case below is refused while
// reading its input, in well under a second on this machine; the bound only catches hangs.
constexpr int kMalformedHangSeconds = 20;
CommandResult RunBounded(const std::string& args) {
  return testing::RunBounded(args, kMalformedHangSeconds);
}
using testing::kCircle;
using testing::Slurp;
using testing::Write;

std::string ReplaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

// One malformed input: files written into a fresh folder (their names relative to it), the
// command line with @ standing for that folder, and the words the message must contain.
struct Case {
  std::string name;
  std::map<std::string, std::string> files;
  std::string args;
  std::vector<std::string> must_contain;
};

void RunCases(const std::string& suite, const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    const std::string dir = TempDir("reliability-" + suite + "-" + c.name);
    for (const auto& [name, text] : c.files) {
      fs::create_directories(fs::path(dir + "/" + name).parent_path());
      Write(dir + "/" + name, text);
    }
    const CommandResult r = RunBounded(ReplaceAll(c.args, "@", dir));
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << c.args << "\n" << r.output;
    for (const std::string& word : c.must_contain)
      EXPECT_NE(r.output.find(ReplaceAll(word, "@", dir)), std::string::npos)
          << c.name << ": the message lacks '" << word << "':\n"
          << r.output;
  }
}

// ---------------------------------------------------------------------------------------------
// Simulation configs

TEST(MalformedInputs, SimulationConfigs) {
  const std::string sim = "simulate @/c.yaml -q --out @/out";
  std::string binary;
  for (int i = 0; i < 2000; ++i) binary += static_cast<char>((i * 7919) % 256);
  const std::vector<Case> cases = {
      {"empty", {{"c.yaml", ""}}, sim, {"c.yaml", "empty"}},
      {"only_comments", {{"c.yaml", "# nothing\n"}}, sim, {"c.yaml", "empty"}},
      {"truncated",
       {{"c.yaml", "robot: {mass: 5.0,\ncontroller:\n  kin"}},
       sim,
       {"c.yaml:", "not valid YAML"}},
      {"binary", {{"c.yaml", binary}}, sim, {"c.yaml", "binary"}},
      {"missing", {}, sim, {"c.yaml", "no such file"}},
      {"folder", {}, "simulate @ -q --out @/out", {"no such file"}},
      {"top_list", {{"c.yaml", "- 1\n- 2\n"}}, sim, {"c.yaml", "top level"}},
      {"deep_flow",
       {{"c.yaml", "a: " + std::string(100000, '[') + std::string(100000, ']')}},
       sim,
       {"c.yaml", "nested"}},
      {"huge_number",
       {{"c.yaml", "robot:\n  mass: 1e400\n"}},
       sim,
       {"c.yaml:2", "robot.mass", "finite", "1e400"}},
      {"nan",
       {{"c.yaml", "controller: {dynamic: {k4: .nan}}\n"}},
       sim,
       {"c.yaml:1", "controller.dynamic.k4", "finite"}},
      {"inf_not_allowed", {{"c.yaml", "robot: {inertia: .inf}\n"}}, sim, {"robot.inertia"}},
      {"negative",
       {{"c.yaml", "controller:\n  kinematic:\n    neuron1: {A: -4}\n"}},
       sim,
       {"c.yaml:3", "controller.kinematic.neuron1.A", "> 0", "'-4'"}},
      {"zero",
       {{"c.yaml", "simulation: {sample_time: 0}\n"}},
       sim,
       {"simulation.sample_time", "> 0"}},
      {"wrong_type_top", {{"c.yaml", "robot: 5\n"}}, sim, {"c.yaml:1", "robot", "map"}},
      {"wrong_type_deep",
       {{"c.yaml", "controller: {kinematic: {neuron2: [1, 2]}}\n"}},
       sim,
       {"controller.kinematic.neuron2", "map"}},
      {"wrong_type_leaf",
       {{"c.yaml", "initial_state: {theta: north}\n"}},
       sim,
       {"initial_state.theta", "'north'"}},
      {"wrong_type_enum",
       {{"c.yaml", "simulation: {mode: [sampled]}\n"}},
       sim,
       {"simulation.mode", "continuous | sampled"}},
      {"unknown_top", {{"c.yaml", "robott: {}\n"}}, sim, {"robott", "did you mean 'robot'"}},
      {"unknown_deep",
       {{"c.yaml", "controller:\n  dynamic:\n    neuron4: {Q: 1}\n"}},
       sim,
       {"c.yaml:3", "controller.dynamic.neuron4.Q", "unknown key"}},
      {"unknown_filter_key",
       {{"c.yaml",
         "simulation: {mode: sampled}\nestimation: {velocity_filter: {type: kf, alpha: 1}}\n"}},
       sim,
       {"estimation.velocity_filter.alpha", "unknown key"}},
      {"repeated_key",
       {{"c.yaml", "robot: {mass: 5}\nrobot: {mass: 6}\n"}},
       sim,
       {"c.yaml:2", "robot", "twice"}},
      {"duration_1e12",
       {{"c.yaml", "simulation: {duration: 1.0e12}\n"}},
       sim,
       {"simulation.duration"}},
      {"duration_1e12_coarse_grid",
       {{"c.yaml", "simulation: {duration: 1.0e12, sample_time: 1.0e6}\n"}},
       sim,
       {"simulation.duration", "1e+06"}},
      {"sample_time_1e-12",
       {{"c.yaml", "simulation: {sample_time: 1.0e-12}\n"}},
       sim,
       {"simulation.duration", "output samples", "limit"}},
      {"samples_1e9",
       {{"c.yaml", "simulation: {duration: 1.0e5, sample_time: 1.0e-4}\n"}},
       sim,
       {"output samples", "limit"}},
      {"seed_negative", {{"c.yaml", "seed: -1\n"}}, sim, {"seed", "whole number"}},
      {"csv_missing",
       {{"c.yaml", "reference: {type: csv, file: ref.csv}\n"}},
       sim,
       {"ref.csv", "no such file"}},
      {"csv_empty",
       {{"c.yaml", "reference: {type: csv, file: ref.csv}\n"}, {"ref.csv", ""}},
       sim,
       {"ref.csv", "empty"}},
      {"csv_missing_column",
       {{"c.yaml", "reference: {type: csv, file: ref.csv}\n"}, {"ref.csv", "t,x\n0,0\n1,1\n"}},
       sim,
       {"ref.csv:1", "'y'"}},
      {"csv_nan_cell",
       {{"c.yaml", "reference: {type: csv, file: ref.csv}\n"},
        {"ref.csv", "t,x,y\n0,0,0\n1,nan,0\n2,2,0\n"}},
       sim,
       {"ref.csv:3", "'x'", "'nan'"}},
      {"csv_time_backwards",
       {{"c.yaml", "reference: {type: csv, file: ref.csv}\n"},
        {"ref.csv", "t,x,y\n0,0,0\n2,1,0\n1,2,0\n"}},
       sim,
       {"ref.csv:4", "'t'", "increase"}},
      {"csv_short_row",
       {{"c.yaml", "reference: {type: csv, file: ref.csv}\n"}, {"ref.csv", "t,x,y\n0,0,0\n1,1\n"}},
       sim,
       {"ref.csv:3", "3 cells"}},
      {"csv_binary",
       {{"c.yaml", "reference: {type: csv, file: ref.csv}\n"}, {"ref.csv", binary}},
       sim,
       {"ref.csv", "binary"}},
      {"waypoints_one",
       {{"c.yaml", "reference: {type: waypoints, points: [[0, 0]]}\n"}},
       sim,
       {"reference.points", "two points"}},
      {"waypoints_repeated",
       {{"c.yaml", "reference: {type: waypoints, points: [[0, 0], [1, 1], [1, 1]]}\n"}},
       sim,
       {"reference.points[2]", "repeats"}},
      {"waypoints_3d",
       {{"c.yaml", "reference: {type: waypoints, points: [[0, 0, 0], [1, 1]]}\n"}},
       sim,
       {"reference.points[0]", "[x, y]"}},
      {"waypoints_text",
       {{"c.yaml", "reference: {type: waypoints, points: [[a, 0], [1, 1]]}\n"}},
       sim,
       {"reference.points[0]", "'a'"}},
      {"fault_dimension",
       {{"c.yaml", "faults: [{at: 4.0, model: pose, factors: [1.5, 1.5]}]\n"}},
       sim,
       {"faults[0].factors", "3 factors"}},
      {"fault_kind",
       {{"c.yaml", "faults: [{at: 4.0, model: pose, kind: drop}]\n"}},
       sim,
       {"faults[0].kind", "state_scale"}},
      {"fault_not_list", {{"c.yaml", "faults: {at: 4.0}\n"}}, sim, {"faults", "list"}},
      {"fault_time_nan",
       {{"c.yaml", "faults: [{at: .nan, model: velocity, factors: [1, 1]}]\n"}},
       sim,
       {"faults[0].at"}},
      {"covariance_not_pd",
       {{"c.yaml", "noise: {velocity: {process_cov: [[1, 2], [2, 1]]}}\n"}},
       sim,
       {"noise.velocity.process_cov", "positive definite"}},
  };
  RunCases("config", cases);
}

TEST(MalformedInputs, FiftyMegabytesOfJunkIsRefusedQuickly) {
  const std::string dir = TempDir("reliability-junk");
  // Printable junk from a fixed-seed generator: YAML punctuation, letters, newlines.
  const std::string alphabet = "abc: -[]{}\n\t,#&*!|>%@`\"'";
  std::string junk(50u << 20, ' ');
  std::uint64_t s = 1;
  for (char& ch : junk) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    ch = alphabet[(s >> 33) % alphabet.size()];
  }
  Write(dir + "/junk.yaml", junk);
  const CommandResult r = RunBounded("simulate " + dir + "/junk.yaml -q --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("junk.yaml"), std::string::npos) << r.output;
}

// ---------------------------------------------------------------------------------------------
// --set

TEST(MalformedInputs, SetOverrides) {
  const std::string sim = "simulate " + kCircle + " -q --out @/out --set ";
  const std::vector<Case> cases = {
      {"no_equals", {}, sim + "robot.mass", {"--set robot.mass", "no '='"}},
      {"empty_key", {}, sim + "=5", {"--set =5", "no key"}},
      {"empty_value", {}, sim + "robot.mass=", {"--set robot.mass=", "value"}},
      {"empty_part", {}, sim + "robot..mass=5", {"--set robot..mass=5", "empty part"}},
      {"trailing_dot", {}, sim + "robot.=5", {"--set robot.=5", "empty part"}},
      {"bad_yaml", {}, sim + "'robot.mass=[1,'", {"--set robot.mass=[1,", "not valid YAML"}},
      {"unknown_key", {}, sim + "robot.wheel_radiu=1", {"did you mean 'wheel_radius'"}},
      {"through_scalar",
       {},
       sim + "robot.mass.value=5",
       {"--set robot.mass.value=5", "robot.mass"}},
      {"bad_value",
       {},
       sim + "controller.dynamic.k4=-2",
       {"--set controller.dynamic.k4=-2", "> 0"}},
      {"cross_field",
       {},
       sim + "simulation.duration=1e12",
       {"--set simulation.duration=1e12", "simulation.duration"}},
      {"list_item", {}, sim + "'faults=[{at: 1}]'", {"--set faults=", "faults[0].factors"}},
      {"seed_negative",
       {},
       "simulate " + kCircle + " -q --out @/out --seed -1",
       {"--seed", "'-1'"}},
      {"seed_overflow",
       {},
       "simulate " + kCircle + " -q --out @/out --seed 99999999999999999999999",
       {"--seed"}},
      {"out_is_a_file", {{"f", ""}}, "simulate " + kCircle + " -q --out @/f", {"@/f"}},
  };
  RunCases("set", cases);
}

// ---------------------------------------------------------------------------------------------
// Tuning problems (tune, evaluate) and --params

std::string ProblemWith(const std::string& body) {
  return "base: " + kCircle + "\nscenarios: [{name: c, set: {simulation.duration: 1.0}}]\n" + body;
}
const std::string kParams = "parameters: {controller.dynamic.k4: [0.5, 2.0]}\n";
const std::string kObjective = "objective: {ise: {e1: 1.0}}\n";

TEST(MalformedInputs, TuningProblems) {
  const std::string tune = "tune @/p.yaml -q --out @/out";
  const std::string eval = "evaluate @/p.yaml -q";
  const std::vector<Case> cases = {
      {"empty", {{"p.yaml", ""}}, tune, {"p.yaml", "empty"}},
      {"missing_base", {{"p.yaml", kParams + kObjective}}, tune, {"p.yaml", "base"}},
      {"base_not_found",
       {{"p.yaml", "base: nowhere.yaml\n" + kParams + kObjective}},
       tune,
       {"p.yaml:1", "base", "nowhere.yaml", "no such file"}},
      {"bad_parameter_key",
       {{"p.yaml", ProblemWith("parameters: {controller.dynamic.k44: [0.5, 2]}\n" + kObjective)}},
       tune,
       {"p.yaml:3", "parameters.controller.dynamic.k44", "did you mean"}},
      {"not_a_gain",
       {{"p.yaml", ProblemWith("parameters: {robot.mass: [1, 2]}\n" + kObjective)}},
       eval,
       {"parameters.robot.mass", "not a tunable gain"}},
      {"bounds_reversed",
       {{"p.yaml", ProblemWith("parameters: {controller.dynamic.k4: [2.0, 0.5]}\n" + kObjective)}},
       tune,
       {"p.yaml:3", "parameters.controller.dynamic.k4", "lower < upper"}},
      {"tie_to_unknown",
       {{"p.yaml", ProblemWith(kParams + "tie: {controller.dynamic.k5: controller.dynamic.k55}\n" +
                               kObjective)}},
       tune,
       {"p.yaml:4", "tie.controller.dynamic.k5", "controller.dynamic.k55"}},
      {"bad_condition",
       {{"p.yaml",
         ProblemWith(kParams + kObjective + "constraints: {conditions: [\"k4 >> B4\"]}\n")}},
       tune,
       {"p.yaml:5", "constraints.conditions[0]", "k4 >> B4"}},
      {"condition_unknown_variable",
       {{"p.yaml",
         ProblemWith(kParams + kObjective + "constraints: {conditions: [\"k9 > 1\"]}\n")}},
       eval,
       {"constraints.conditions[0]", "k9"}},
      {"condition_without_comparison",
       {{"p.yaml", ProblemWith(kParams + kObjective + "constraints: {conditions: [\"k4*B4\"]}\n")}},
       tune,
       {"constraints.conditions[0]", "comparison"}},
      {"unknown_objective_term",
       {{"p.yaml", ProblemWith(kParams + "objective: {ise: {e1: 1.0}, overshoot: 1}\n")}},
       tune,
       {"p.yaml:4", "objective.overshoot", "unknown key"}},
      {"unknown_error_term",
       {{"p.yaml", ProblemWith(kParams + "objective: {ise: {e4: 1.0}}\n")}},
       tune,
       {"objective.ise.e4"}},
      {"bad_optimizer",
       {{"p.yaml", ProblemWith(kParams + kObjective + "optimizer: {algorithm: LD_NOPE}\n")}},
       tune,
       {"p.yaml:5", "optimizer.algorithm", "LD_NOPE"}},
      {"zero_evaluations",
       {{"p.yaml", ProblemWith(kParams + kObjective + "optimizer: {max_evaluations: 0}\n")}},
       tune,
       {"optimizer.max_evaluations", "'0'"}},
      {"1e12_evaluations",
       {{"p.yaml", ProblemWith(kParams + kObjective + "optimizer: {max_evaluations: 1.0e12}\n")}},
       tune,
       {"optimizer.max_evaluations", "1000000"}},
      {"scenario_name_escapes",
       {{"p.yaml",
         "base: " + kCircle + "\nscenarios: [{name: ../../escape}]\n" + kParams + kObjective}},
       tune,
       {"scenarios[0].name", "plain name"}},
      {"scenario_bad_set",
       {{"p.yaml", "base: " + kCircle + "\nscenarios: [{name: s, set: {robot.mas: 6}}]\n" +
                       kParams + kObjective}},
       tune,
       {"p.yaml:2", "scenarios[0].set.robot.mas", "did you mean 'mass'"}},
      {"scenario_absurd_run",
       {{"p.yaml", "base: " + kCircle +
                       "\nscenarios: [{name: s, set: {simulation.duration: 1.0e12}}]\n" + kParams +
                       kObjective}},
       tune,
       {"scenarios[0].set.simulation.duration"}},
      {"repeated_key",
       {{"p.yaml", ProblemWith(kParams + kObjective + kObjective)}},
       tune,
       {"objective", "twice"}},
      {"out_is_a_file",
       {{"p.yaml", ProblemWith(kParams + kObjective)}, {"f", ""}},
       "tune @/p.yaml -q --out @/f",
       {"--out", "@/f"}},
      {"resume_without_checkpoint",
       {{"p.yaml", ProblemWith(kParams + kObjective)}},
       "tune @/p.yaml -q --resume --out @/out",
       {"checkpoint.json", "no checkpoint"}},
      {"resume_from_garbage",
       {{"p.yaml", ProblemWith(kParams + kObjective)},
        {"out/checkpoint.json", "{\"evaluations\": ["}},
       "tune @/p.yaml -q --resume --out @/out",
       {"checkpoint.json", "not a tuning checkpoint"}},
  };
  RunCases("problem", cases);
}

TEST(MalformedInputs, EvaluateParams) {
  const std::string eval = "evaluate @/p.yaml -q --params ";
  const std::map<std::string, std::string> files = {{"p.yaml", ProblemWith(kParams + kObjective)}};
  const std::vector<Case> cases = {
      {"not_json", files, eval + "'{k4: 1'", {"--params", "not valid JSON"}},
      {"empty", files, eval + "''", {"--params", "not valid JSON"}},
      {"not_object", files, eval + "'[1, 2]'", {"--params", "JSON object", "[1,2]"}},
      {"non_numeric",
       files,
       eval + "'{\"controller.dynamic.k4\": \"fast\"}'",
       {"--params", "controller.dynamic.k4", "a number", "\"fast\""}},
      {"not_positive",
       files,
       eval + "'{\"controller.dynamic.k4\": -1}'",
       {"controller.dynamic.k4", "> 0"}},
      {"overflow", files, eval + "'{\"controller.dynamic.k4\": 1e400}'", {"--params"}},
      {"unknown_key",
       files,
       eval + "'{\"controller.dynamic.k5\": 1}'",
       {"controller.dynamic.k5", "not a parameter", "p.yaml"}},
      {"repeated_key",
       files,
       eval + "'{\"controller.dynamic.k4\": 1, \"controller.dynamic.k4\": 2}'",
       {"controller.dynamic.k4", "twice"}},
      {"deep",
       files,
       eval + "'" + std::string(20000, '[') + std::string(20000, ']') + "'",
       {"--params", "JSON object"}},
  };
  RunCases("params", cases);
}

// ---------------------------------------------------------------------------------------------
// Noise logs (fit-noise)

std::string NoiseLog(int rows, const std::function<std::string(int)>& row) {
  std::string s = "t,tau_l,tau_r,v_meas,omega_meas\n";
  for (int k = 0; k < rows; ++k) s += row(k) + "\n";
  return s;
}
std::string GoodRow(int k) {
  // Deterministic "noise": a pseudo-random sequence from the row index.
  const double a = ((k * 7919) % 1000) / 1.0e5, b = ((k * 104729) % 1000) / 1.0e5;
  return std::to_string(0.01 * k) + ",1.0,1.0," + std::to_string(a) + "," + std::to_string(b);
}

TEST(MalformedInputs, NoiseLogs) {
  const std::string fit = "fit-noise @/log.csv --model velocity -q --out @/out";
  const std::vector<Case> cases = {
      {"empty", {{"log.csv", ""}}, fit, {"log.csv", "empty"}},
      {"header_only",
       {{"log.csv", "t,tau_l,tau_r,v_meas,omega_meas\n"}},
       fit,
       {"log.csv", "found 0"}},
      {"missing_column",
       {{"log.csv", "t,tau_l,tau_r,v_meas\n0,1,1,0\n"}},
       fit,
       {"log.csv:1", "'omega_meas'"}},
      {"repeated_column",
       {{"log.csv", "t,tau_l,tau_r,v_meas,omega_meas,t\n0,1,1,0,0,0\n"}},
       fit,
       {"log.csv:1", "'t'", "twice"}},
      {"non_uniform_t",
       {{"log.csv", NoiseLog(300,
                             [](int k) {
                               return k == 150 ? ReplaceAll(GoodRow(k), "1.500000,", "1.505000,")
                                               : GoodRow(k);
                             })}},
       fit,
       {"log.csv:152", "'t'", "uniform"}},
      {"nan_cell",
       {{"log.csv",
         NoiseLog(300, [](int k) { return k == 40 ? "0.400000,1.0,1.0,nan,0.001" : GoodRow(k); })}},
       fit,
       {"log.csv:42", "'v_meas'", "'nan'"}},
      {"binary",
       {{"log.csv", std::string("t,tau_l\x01\x02\x03\n\x7f\x05", 14)}},
       fit,
       {"log.csv", "binary"}},
      {"too_few_rows", {{"log.csv", NoiseLog(20, GoodRow)}}, fit, {"log.csv", "too few samples"}},
      {"missing", {}, fit, {"log.csv", "no such file"}},
  };
  RunCases("noise", cases);
}

// ---------------------------------------------------------------------------------------------
// Deployment files (export --check)

TEST(MalformedInputs, DeploymentFiles) {
  const std::string dir = TempDir("reliability-deploy-src");
  ASSERT_EQ(
      RunBounded("export " + kCircle + " --format ros2 -q --out " + dir + "/d.yaml").exit_code, 0);
  ASSERT_EQ(
      RunBounded("export " + kCircle + " --format json -q --out " + dir + "/d.json").exit_code, 0);
  const std::string ros = Slurp(dir + "/d.yaml"), json = Slurp(dir + "/d.json");
  ASSERT_NE(ros.find("        k4: 1.0\n"), std::string::npos);  // the premise of "no_gain"
  const std::string check = "export --check @/d --disturbance-bound 0.5,0.5 -q";
  const std::vector<Case> cases = {
      {"empty", {{"d", ""}}, check, {"/d", "empty"}},
      {"truncated",
       {{"d", ros.substr(0, ros.find("    controller:"))}},
       check,
       {"/d", "missing 'controller'"}},
      {"truncated_json", {{"d", json.substr(0, json.size() / 2)}}, check, {"/d", "JSON"}},
      {"simulation_config", {{"d", Slurp(kCircle)}}, check, {"/d", "ros__parameters"}},
      {"csv", {{"d", "t,x,y\n0,0,0\n"}}, check, {"/d", "ROS 2 parameter file"}},
      {"no_gain",
       {{"d", ReplaceAll(ros, "        k4: 1.0\n", "")}},
       check,
       {"/d", "controller.dynamic.k4", "missing"}},
      {"gain_negative",
       {{"d", ReplaceAll(ros, "k4: 1.0", "k4: -1.0")}},
       check,
       {"/d", "controller.dynamic.k4", "> 0"}},
      {"gain_text",
       {{"d", ReplaceAll(ros, "k4: 1.0", "k4: fast")}},
       check,
       {"/d", "controller.dynamic.k4", "'fast'"}},
      {"absurd_period",
       {{"d", ReplaceAll(ros, "sample_time: 0.01", "sample_time: 1.0e+12")}},
       check,
       {"/d", "sample_time"}},
      {"deep_json",
       {{"d", "{\"biotrack_deployment\": 1, \"parameters\": {\"robot\": " +
                  std::string(200000, '[') + std::string(200000, ']') + "}}"}},
       check,
       {"/d", "nested"}},
      {"binary", {{"d", std::string("\x01\x02\0\x03", 4)}}, check, {"/d", "binary"}},
  };
  RunCases("deploy", cases);
}

// ---------------------------------------------------------------------------------------------
// verify --disturbance-bound, report

TEST(MalformedInputs, VerifyBoundsAndReportFolders) {
  const std::string verify = "verify " + kCircle + " -q --out @/out --disturbance-bound ";
  const std::vector<Case> cases = {
      {"one_number", {}, verify + "1", {"--disturbance-bound", "dv,dw"}},
      {"empty_part", {}, verify + "1,", {"--disturbance-bound", "dw"}},
      {"text", {}, verify + "a,b", {"--disturbance-bound", "'a'"}},
      {"negative", {}, verify + "-1,1", {"--disturbance-bound", "'-1'"}},
      {"nan", {}, verify + "nan,1", {"--disturbance-bound", "'nan'"}},
      {"inf", {}, verify + "1,inf", {"--disturbance-bound", "'inf'"}},
      {"three", {}, verify + "1,2,3", {"--disturbance-bound"}},
      {"missing", {}, "verify " + kCircle + " -q --out @/out", {"--disturbance-bound"}},
      {"hex_float", {}, verify + "0x1p3,1", {"--disturbance-bound", "'0x1p3'"}},
      {"check_bound_text",
       {},
       "export --check " + SourcePath("fuzz/corpus/deploy/circle_bb_bsmc_ros2.yaml") +
           " -q --disturbance-bound '1;1'",
       {"--disturbance-bound", "1;1"}},
      {"report_missing", {}, "report @/nowhere -q", {"nowhere", "no such folder"}},
      // Files of the wrong shape and an --out that is a file: one message, never a traceback.
      {"report_tuning_list", {{"tuning.json", "[1, 2]"}}, "report @ -q", {"tuning.json", "a list"}},
      {"report_summary_shape",
       {{"summary.json", "{\"metrics\": 5}"}, {"campaign.csv", "sample,seed,status\n0,1,ok\n"}},
       "report @ -q",
       {"summary.json", "'metrics'", "expected an object"}},
      {"report_out_file",
       {{"tuning.json", "{}"}, {"taken", "x"}},
       "report @ -q --out @/taken",
       {"--out", "is a file"}},
  };
  RunCases("verify", cases);
  // An empty run folder: report needs python3 with matplotlib; without it the message says so,
  // which is exit 1 too.
  const std::string empty = TempDir("reliability-report-empty");
  const CommandResult r = RunBounded("report " + empty + " -q");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(r.output.find("no run files") != std::string::npos ||
              r.output.find("matplotlib") != std::string::npos)
      << r.output;
}

// ---------------------------------------------------------------------------------------------
// A loop driven to blow up: a constant disturbance a thousand times the velocity loop's margin
// (k4 B4 = 4 m/s^2 for the paper's gains) and a divergence threshold the states cross within
// a fraction of a second.

TEST(MalformedInputs, ABlownUpLoopEndsWithTheDivergedStatus) {
  for (const char* mode : {"continuous", "sampled"}) {
    const std::string dir = TempDir(std::string("reliability-blowup-") + mode);
    const CommandResult r =
        RunBounded("simulate " + kCircle + " -q --out " + dir +
                   " --set 'disturbance={type: constant, value: [4000.0, 4000.0]}' --set "
                   "simulation.divergence_threshold=50 --set simulation.mode=" +
                   mode);
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << mode << ": " << r.output;
    const nlohmann::json summary = nlohmann::json::parse(Slurp(dir + "/summary.json"));
    EXPECT_EQ(summary.at("status"), "diverged") << mode;
    EXPECT_LT(summary.at("end_time").get<double>(), 20.0) << mode;  // stopped early
  }
}

// ---------------------------------------------------------------------------------------------
// A tune killed with SIGKILL mid-run leaves only complete files (every output goes through a
// temporary name and a rename) and resumes from its checkpoint.

TEST(MalformedInputs, AKilledTuneLeavesCompleteFilesAndResumes) {
  const std::string dir = TempDir("reliability-kill");
  // A global search of cheap evaluations (one 20 s circle each, about 3 ms) that runs for about
  // 4 s here: long enough to be killed after its first checkpoint (written after 2 s).
  Write(dir + "/p.yaml", "base: " + kCircle +
                             "\nscenarios: [{name: circle}]\n"
                             "parameters:\n"
                             "  controller.kinematic.k1: [0.2, 5.0]\n"
                             "  controller.kinematic.k2: [0.2, 10.0]\n"
                             "  controller.kinematic.k3: [0.2, 10.0]\n"
                             "  controller.dynamic.k4: [0.2, 10.0]\n"
                             "  controller.dynamic.k5: [0.2, 10.0]\n"
                             "  controller.dynamic.neuron4.A: [0.5, 30.0]\n"
                             "objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}}\n"
                             "optimizer: {algorithm: GN_ISRES, max_evaluations: 1500, seed: 3}\n");
  const std::string out = dir + "/out";
  const std::string pid_file = dir + "/pid";
  ASSERT_EQ(
      std::system(("cd " + dir + " && (" + std::string(BIOTRACK_BINARY) + " tune p.yaml -q --out " +
                   out + " > log 2>&1 & echo $! > " + pid_file + ")")
                      .c_str()),
      0);
  const pid_t pid = static_cast<pid_t>(std::stol(Slurp(pid_file)));
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(out + "/checkpoint.json") &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(kMalformedHangSeconds))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(out + "/checkpoint.json")) << Slurp(dir + "/log");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(kill(pid, SIGKILL), 0) << "the run ended before it could be killed";
  // Gone, or a zombie nobody reaps (its shell parent has exited): either way it writes no more.
  auto running = [pid] {
    const std::string stat = Slurp("/proc/" + std::to_string(pid) + "/stat");
    const auto paren = stat.rfind(')');
    return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] != 'Z';
  };
  for (int i = 0; i < 500 && running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_FALSE(running());

  // Every file that is not a temporary is complete: the checkpoint is JSON with its record.
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) continue;
    if (e.path().extension() == ".json") {
      EXPECT_TRUE(nlohmann::json::accept(Slurp(e.path().string()))) << name;
    }
  }
  const nlohmann::json ck = nlohmann::json::parse(Slurp(out + "/checkpoint.json"));
  const size_t recorded = ck.at("evaluations").size();
  EXPECT_GT(recorded, 0u);
  EXPECT_FALSE(fs::exists(out + "/tuned.yaml"));  // killed before the end
  // A stale temporary from the killed run is never read by the next one.
  Write(out + "/checkpoint.json.tmp.999999", "{\"evaluations\": [garbage");

  // Not a hang check: the resumed search is real work (about 3 s in Release, over 20 s under
  // AddressSanitizer), bounded by ctest's timeout rather than RunBounded's hang limit.
  const CommandResult r = testing::RunBiotrack("tune " + dir + "/p.yaml --resume --out " + out);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 2) << r.output;
  const std::regex cached(R"((\d+) from the checkpoint)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, cached)) << r.output;
  EXPECT_EQ(std::stoul(m[1]), recorded);
  const nlohmann::json tuning = nlohmann::json::parse(Slurp(out + "/tuning.json"));
  EXPECT_GT(tuning.at("evaluations").get<size_t>(), recorded);
  EXPECT_TRUE(fs::exists(out + "/tuned.yaml"));
}

}  // namespace
}  // namespace biotrack
