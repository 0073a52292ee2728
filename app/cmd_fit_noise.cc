// biotrack fit-noise LOG.csv --model velocity|pose: process and measurement noise covariances
// from a log (the README; tuning/biotrack/tuning/noise_fit.h).

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/result_folder.h"
#include "biotrack/tuning/noise_fit.h"
#include "biotrack/workflows/fit_noise.h"
#include "common.h"

namespace biotrack::app {

namespace {
struct FitNoiseArgs {
  std::string log;
  std::string model;
  std::string config;
  std::string method = "mle";
  bool full = false;
  double false_switch_rate = 0.01;
  CommonOptions common;
};

struct RobotChoice {
  RobotParams robot;
  std::string source;  ///< the file it came from
};

// The velocity model's input matrix and drift depend on the robot the log was recorded on: it
// comes from --config, or from the config.resolved.yaml that `simulate` wrote beside the log;
// never from a silent default.
RobotChoice RobotForVelocityModel(const FitNoiseArgs& a) {
  if (!a.config.empty())
    return {workflows::LoggedRobot(LoadConfigWithOptions(a.config, a.common)), a.config};
  const std::string beside = workflows::ConfigBesideLog(a.log);
  if (!beside.empty())
    return {workflows::LoggedRobot(LoadConfigWithOptions(beside, a.common)), beside};
  throw InputError(workflows::NoRobotForVelocityFit(a.log, "--config"));
}
}  // namespace

void RegisterFitNoise(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<FitNoiseArgs>();
  CLI::App* sub = root.add_subcommand(
      "fit-noise",
      "Fit the process and measurement noise covariances (W, N) of the velocity model (KF) or "
      "the pose model (EKF) to LOG.csv by maximum likelihood of the filter innovations (Ceres, "
      "automatic differentiation), with standard errors, and the ASIF/AESIF switch threshold "
      "for a target false-switch rate. Writes --out/noise.yaml.");
  sub->add_option("log", args->log,
                  "Log CSV: velocity t,tau_l,tau_r,v_meas,omega_meas; pose "
                  "t,v,omega,x_meas,y_meas,theta_meas (the README)")
      ->required();
  sub->add_option("--model", args->model, "velocity or pose")
      ->required()
      ->check(CLI::IsMember({"velocity", "pose"}));
  sub->add_option("--config", args->config,
                  "Simulation config (or a file with just a robot: block) of the robot the log was "
                  "recorded on: its plant (plant:, else robot:) gives the velocity model's input "
                  "matrix, friction and bias; required for --model velocity unless the log sits "
                  "in a run directory with its config.resolved.yaml");
  sub->add_option("--method", args->method,
                  "mle (maximum likelihood, default) or als (autocovariance least squares)")
      ->check(CLI::IsMember({"mle", "als"}));
  sub->add_flag("--full", args->full, "Fit full covariance matrices (default: diagonal)");
  sub->add_option("--false-switch-rate", args->false_switch_rate,
                  "Target fraction of falsely switched samples for the ASIF/AESIF threshold "
                  "(default 0.01)");
  AddCommonOptions(sub, &args->common, kOptOut | kOptSet);  // no random draws
  sub->footer(
      "Example:\n  biotrack simulate configs/paper/noisy_line_bb_bsmc.yaml --out runs/line\n"
      "  biotrack fit-noise runs/line/velocity_log.csv --model velocity --out runs/fit\n"
      "A fit that leaves a variance undetermined (no finite standard error, or one above ten "
      "times the value: typically a velocity model without the robot's friction; run fit-model "
      "first) is refused and nothing is written.\n"
      "Exit codes: 0 ok, 1 bad log or options or a log that does not determine the noise, 3 the "
      "optimizer failed.");
  commands->push_back(
      {sub, [args]() {
         NoiseFitOptions o;
         o.method = args->method == "als" ? NoiseFitMethod::kAls : NoiseFitMethod::kMle;
         o.full = args->full;
         o.false_switch_rate = args->false_switch_rate;
         const std::string invalid = o.Validate();
         if (!invalid.empty()) throw InputError(invalid);
         const NoiseModel model = args->model == "pose" ? NoiseModel::kPose : NoiseModel::kVelocity;
         const NoiseLog log = ReadNoiseLog(args->log, model, o.full);
         std::string robot_line;
         if (model == NoiseModel::kVelocity) {
           const RobotChoice rc = RobotForVelocityModel(*args);
           o.robot = rc.robot;
           robot_line = workflows::LoggedRobotLine(rc.robot, rc.source);
           if (!args->common.quiet()) std::printf("%s\n", robot_line.c_str());
         }
         const NoiseFitResult r = workflows::RunNoiseFit(log, o);
         const std::string dir = args->common.OutDir("fit-noise");
         ResultFolder folder(dir, {"noise.yaml"});
         WriteFileAtomically(
             folder.path() + "/noise.yaml",
             NoiseFitToYaml(r) + (robot_line.empty() ? "" : "# " + robot_line + "\n"));
         folder.Commit();
         if (!args->common.quiet())
           std::printf("%swrote %s/noise.yaml\n", NoiseFitSummary(r).c_str(), dir.c_str());
         if (args->common.verbosity > 0) std::printf("solver: %s\n", r.message.c_str());
         return kExitOk;
       }});
}

}  // namespace biotrack::app
