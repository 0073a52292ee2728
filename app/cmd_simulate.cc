// biotrack simulate CONFIG: one closed-loop run (the README).

#include <cstdio>
#include <iostream>

#include "biotrack/campaign/campaign.h"
#include "biotrack/config/build.h"
#include "biotrack/io/result_folder.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/workflows/run_files.h"
#include "common.h"
#include "count_option.h"

namespace biotrack::app {

namespace {
struct SimulateArgs {
  std::string config;
  CommonOptions common;
  std::optional<std::uint64_t> sample;  ///< replay sample k of the config's campaign
};
}  // namespace

void RegisterSimulate(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = root.add_subcommand(
      "simulate",
      "Run one closed-loop simulation of CONFIG and write trajectory.csv, summary.json and "
      "config.resolved.yaml (which reproduces the run) into --out.");
  sub->add_option("config", args->config, "Simulation config (YAML); see configs/paper/")
      ->required();
  sub->add_option("--sample", args->sample,
                  "Replay sample k of the config's campaign block (as `campaign` ran it)")
      ->check(CountValidator());
  AddCommonOptions(sub, &args->common);
  sub->footer(
      "Example:\n  biotrack simulate configs/paper/circle_bb_bsmc.yaml --out runs/circle\n"
      "  biotrack simulate configs/paper/circle_bb_bsmc.yaml --set disturbance.type=constant "
      "--set disturbance.value=[1,0]\n"
      "Exit codes: 0 ok, 1 bad config, 3 the loop diverged or the integrator failed.");
  commands->push_back(
      {sub, [args]() {
         SimConfig config = LoadConfigWithOptions(args->config, args->common);
         if (args->sample)
           config =
               SampleConfig(config, CampaignSpecFromConfig(config, args->config), *args->sample);
         const std::string dir = args->common.OutDir("simulate");
         if (const std::string w = PathEndWarning(config); !w.empty() && !args->common.quiet())
           std::fprintf(stderr, "warning: %s\n", w.c_str());
         const SimulationResult r = Simulate(config);
         {
           ResultFolder folder(
               dir, {"trajectory.csv", "summary.json", "config.resolved.yaml", "velocity_log.csv",
                     "pose_log.csv", "report"});  // the old run stays whole until the new one is
           WriteRunDirectory(folder.path(), config, r);
           folder.Commit();
         }
         // A failed run's status line shows even under -q: it is the reason for the exit code.
         if (args->common.quiet() && !r.ok())
           std::fprintf(stderr, "status %s  t_end %.3f s%s%s\n", RunStatusName(r.status),
                        r.end_time, r.message.empty() ? "" : "  ", r.message.c_str());
         if (!args->common.quiet()) {
           const Metrics& m = r.metrics;
           std::printf(
               "status %s  t_end %.3f s  ISE e1 %.4g e2 %.4g e3 %.4g  "
               "max |vr| %.4g |wr| %.4g |tau| %.4g  (%ld steps, %.3g ms)\n",
               RunStatusName(r.status), r.end_time, m.ise.e1, m.ise.e2, m.ise.e3, m.max_abs.vr,
               m.max_abs.wr, std::max(m.max_abs.tau_l, m.max_abs.tau_r), r.solver.steps,
               1e3 * r.solver.wall_seconds);
           if (!r.message.empty()) std::printf("%s\n", r.message.c_str());
           std::printf("wrote %s/{trajectory.csv,summary.json,config.resolved.yaml}\n",
                       dir.c_str());
         }
         return r.ok() ? kExitOk : kExitNumericalFailure;
       }});
}

}  // namespace biotrack::app
