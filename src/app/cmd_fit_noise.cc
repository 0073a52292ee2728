// biotrack fit-noise LOG.csv --model velocity|pose: process and measurement noise covariances
// from a log (interfaces sections 1 and 5; tuning/biotrack/tuning/noise_fit.h).

#include <cstdio>
#include <iostream>

#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/result_folder.h"
#include "biotrack/tuning/noise_fit.h"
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

RobotParams RobotFromArgs(const FitNoiseArgs& a) {
  if (!a.config.empty()) return LoadConfigWithOptions(a.config, a.common).robot;
  // No config: the paper's robot, with any --set overrides applied to the defaults.
  YAML::Node root(YAML::NodeType::Map);
  const std::vector<Override> overrides = a.common.Overrides();
  for (const Override& o : overrides) ApplyOverride(root, o);
  return ParseSimConfig(root, "(default config)", ".", overrides).robot;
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
                  "t,v,omega,x_meas,y_meas,theta_meas (interfaces section 5)")
      ->required();
  sub->add_option("--model", args->model, "velocity or pose")
      ->required()
      ->check(CLI::IsMember({"velocity", "pose"}));
  sub->add_option("--config", args->config,
                  "Simulation config whose robot gives the velocity model's input matrix "
                  "(default: the paper's robot)");
  sub->add_option("--method", args->method,
                  "mle (maximum likelihood, default) or als (autocovariance least squares)")
      ->check(CLI::IsMember({"mle", "als"}));
  sub->add_flag("--full", args->full, "Fit full covariance matrices (default: diagonal)");
  sub->add_option("--false-switch-rate", args->false_switch_rate,
                  "Target fraction of falsely switched samples for the ASIF/AESIF threshold "
                  "(default 0.01)");
  AddCommonOptions(sub, &args->common);
  sub->footer(
      "Example:\n  biotrack simulate configs/paper/noisy_line_bb_bsmc.yaml --out runs/line\n"
      "  biotrack fit-noise runs/line/velocity_log.csv --model velocity --out runs/fit\n"
      "Exit codes: 0 ok, 1 bad log or options, 3 the optimizer failed.");
  commands->push_back(
      {sub, [args]() {
         NoiseFitOptions o;
         o.method = args->method == "als" ? NoiseFitMethod::kAls : NoiseFitMethod::kMle;
         o.full = args->full;
         o.false_switch_rate = args->false_switch_rate;
         o.robot = RobotFromArgs(*args);
         const std::string invalid = o.Validate();
         if (!invalid.empty()) throw InputError(invalid);
         const NoiseModel model = args->model == "pose" ? NoiseModel::kPose : NoiseModel::kVelocity;
         const NoiseLog log = ReadNoiseLog(args->log, model, o.full);
         const NoiseFitResult r = FitNoise(log, o);
         const std::string dir = args->common.OutDir("fit-noise");
         if (!r.converged)
           throw NumericalError("fit-noise: the " + std::string(NoiseFitMethodName(o.method)) +
                                " fit did not converge: " + r.message);
         ResultFolder folder(dir, {"noise.yaml"});
         WriteFileAtomically(folder.path() + "/noise.yaml", NoiseFitToYaml(r));
         folder.Commit();
         if (!args->common.quiet())
           std::printf("%swrote %s/noise.yaml\n", NoiseFitSummary(r).c_str(), dir.c_str());
         if (args->common.verbosity > 0) std::printf("solver: %s\n", r.message.c_str());
         return kExitOk;
       }});
}

}  // namespace biotrack::app
