// biotrack filter LOG.csv --config CONFIG: the config's velocity or pose filter over a log, with
// the log's own inputs (src/biotrack/workflows/filter_log.h).

#include <cstdio>

#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/result_folder.h"
#include "biotrack/workflows/filter_log.h"
#include "biotrack/workflows/fit_noise.h"
#include "common.h"

namespace biotrack::app {

namespace {
struct FilterArgs {
  std::string log;
  std::string config;
  CommonOptions common;
};
}  // namespace

void RegisterFilter(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<FilterArgs>();
  CLI::App* sub = root.add_subcommand(
      "filter",
      "Run the config's velocity filter over a velocity log, or its pose filter over a pose log, "
      "with the log's own inputs (a log from any controller), as the sampled loop runs it: per "
      "row, predict with the row's input, then update with its measurement (a row with empty or "
      "nan measurement cells predicts only). Writes --out/estimates.csv.");
  sub->add_option("log", args->log,
                  "Log CSV, its header decides which filter runs: velocity "
                  "t,tau_l,tau_r,v_meas,omega_meas (row k's torque held over [t_k-1, t_k]) or "
                  "pose t,v,omega,x_meas,y_meas,theta_meas (row k's velocity used to predict "
                  "into t_k); uniform t at the config's simulation.sample_time")
      ->required();
  sub->add_option("--config", args->config,
                  "Simulation config whose estimation block is the filter (type, covariances, "
                  "switch_c, ...), with its robot (the velocity model), initial state, sample "
                  "time and model faults; default: the config.resolved.yaml beside the log");
  AddCommonOptions(sub, &args->common, kOptOut | kOptSet);  // no random draws
  sub->footer(
      "Example:\n"
      "  biotrack simulate configs/estimation/sensor_faults.yaml --out runs/faults\n"
      "  biotrack filter runs/faults/velocity_log.csv --out runs/faults-filter\n"
      "estimates.csv: t, then v_hat,omega_hat,var_v,var_omega (velocity) or "
      "x_hat,y_hat,theta_hat,var_x,var_y,var_theta (pose), then switched (1 where the ASIF/AESIF "
      "used its switched gain). On a simulate run's own log it reproduces the run's estimates.\n"
      "Exit codes: 0 ok, 1 bad log, config or options.");
  commands->push_back(
      {sub, [args]() {
         std::string config = args->config;
         if (config.empty()) config = workflows::ConfigBesideLog(args->log);
         if (config.empty())
           throw InputError("no config for " + args->log +
                            ": give --config (the robot and filter the log is "
                            "to be filtered with); none sits beside the log");
         const SimConfig c = LoadConfigWithOptions(config, args->common);
         const workflows::FilterLog log = workflows::ReadFilterLog(args->log);
         const workflows::FilterEstimates e = workflows::RunFilterOnLog(c, log);
         const std::string dir = args->common.OutDir("filter");
         ResultFolder folder(dir, {"estimates.csv"});
         WriteFileAtomically(folder.path() + "/estimates.csv", workflows::EstimatesCsv(e));
         folder.Commit();
         if (!args->common.quiet())
           std::printf("%s (config %s)\nwrote %s/estimates.csv\n",
                       workflows::FilterSummaryLine(e).c_str(), config.c_str(), dir.c_str());
         return kExitOk;
       }});
}

}  // namespace biotrack::app
