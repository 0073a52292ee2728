// biotrack fit-model LOG.csv --config ROBOT.yaml: the robot's mass, inertia, viscous friction,
// constant bias and velocity noise from a velocity log (tuning/biotrack/tuning/model_fit.h).

#include <cstdio>

#include "biotrack/tuning/model_fit.h"
#include "biotrack/workflows/fit_model.h"
#include "common.h"

namespace biotrack::app {

namespace {
struct FitModelArgs {
  std::string log;
  std::string config;
  int input_delay = -1;  ///< -1: found from the data
  CommonOptions common;
};
}  // namespace

void RegisterFitModel(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<FitModelArgs>();
  CLI::App* sub = root.add_subcommand(
      "fit-model",
      "Identify the robot from a velocity log: mass, inertia, viscous friction (b_v, b_w), a "
      "constant acceleration bias (d_v, d_w) and the velocity process and measurement noise, "
      "by maximum likelihood through the velocity Kalman filter (Ceres, automatic derivatives, "
      "exact discretisation of the held torque), with standard errors. Writes --out/model.yaml "
      "(a robot block with the friction and bias, to paste as the controller's model; the "
      "noise block, standard errors, a campaign block of the "
      "identified spread for robust tuning, the log-likelihood and an innovation whiteness "
      "test) and --out/model_fit.csv (measured and predicted velocities, for `report`).");
  sub->add_option("log", args->log,
                  "Velocity log CSV with columns t,tau_l,tau_r,v_meas,omega_meas: uniform t, "
                  "row k's torques held over [t_(k-1), t_k] (simulate writes one as "
                  "velocity_log.csv)")
      ->required();
  sub->add_option("--config", args->config,
                  "Simulation config of the robot: half_track and wheel_radius (of plant:, "
                  "else robot:) are taken as known; mass, inertia, viscous_friction, "
                  "accel_bias (plus a constant disturbance) and noise.velocity give the "
                  "starting point")
      ->required();
  sub->add_option("--input-delay", args->input_delay,
                  "Pin the input delay in whole samples (0 = the documented pairing; 1 = rows "
                  "that pair each torque with the measurement read before it was applied); "
                  "default: found from the data, the most likely of 0..3, widened up to 48 "
                  "while the largest candidate wins")
      ->check(CLI::Range(0, kLongestInputDelay));
  AddCommonOptions(sub, &args->common);
  sub->footer(
      "Example:\n"
      "  biotrack fit-model runs/real/velocity_log.csv --config configs/paper/circle_bb_bsmc.yaml "
      "--out runs/model\n"
      "  biotrack report runs/model\n"
      "The log should excite both channels (tau_l + tau_r and tau_r - tau_l changing often): a "
      "channel the log does not identify is left out of model.yaml's robot: block and named in "
      "fit.unidentified (exit 0), a variance the log shows none of (no process noise) is held "
      "at its optimum and named, and a log that identifies neither channel is refused. The "
      "input delay (which row's torque is held over which interval) is found from the data "
      "unless --input-delay pins it; model.yaml's fit: block gives it with the likelihood of "
      "each candidate.\n"
      "Exit codes: 0 ok (also a partial fit), 1 bad log, config or a log that identifies "
      "neither channel, 3 the optimizer failed.");
  commands->push_back({sub, [args]() {
                         const SimConfig cfg = LoadConfigWithOptions(args->config, args->common);
                         const ModelFitResult r = workflows::RunModelFit(
                             args->log, cfg, args->input_delay, args->config);
                         const std::string dir = args->common.OutDir("fit-model");
                         workflows::WriteModelFitFolder(dir, r, args->log);
                         if (!args->common.quiet())
                           std::printf("%swrote %s/model.yaml and %s/model_fit.csv\n",
                                       ModelFitSummary(r).c_str(), dir.c_str(), dir.c_str());
                         if (args->common.verbosity > 0)
                           std::printf("solver: %s\n", r.message.c_str());
                         return kExitOk;
                       }});
}

}  // namespace biotrack::app
