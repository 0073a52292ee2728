// biotrack verify CONFIG --disturbance-bound dv,dw [--tracking-tolerance M] [--scope S]: stability
// conditions, margins, ultimate bounds, Lyapunov checks and tracking at the bound (the README), and
// biotrack verify --claims: the numerical checks behind the paper's claims (docs/theory.md 4.5).

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "biotrack/analysis/claims.h"
#include "biotrack/analysis/verify.h"
#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/result_folder.h"
#include "common.h"

namespace biotrack::app {

namespace {
struct VerifyArgs {
  std::string config;
  std::string bound;
  std::optional<double> tracking_tolerance;
  std::string scope = "loop";
  bool claims = false;
  std::string paper_configs = "configs/paper";
  CommonOptions common;
};

double ParseBoundPart(const std::string& text, const std::string& whole, const char* which) {
  // from_chars, not stod: no hex floats, no leading blanks, no locale.
  double x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(x) ||
      x < 0)
    throw InputError("--disturbance-bound " + whole + ": expected two finite numbers >= 0 as " +
                     "dv,dw; found '" + text + "' for " + which);
  return x;
}
}  // namespace

void RegisterVerify(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* sub = root.add_subcommand(
      "verify",
      "Check the stability conditions (the paper's and the derived ones), the disturbance "
      "margins of the velocity and angular loops (analytic and by simulation, as deployed: "
      "plant, torque limit, control period), the corners of the bound, the tracking margin, the "
      "ultimate bound, the Lyapunov decrease of V1, V2_paper and V2, and (scope loop, the "
      "default) whether the loop as configured keeps the position error within the tracking "
      "tolerance under each corner of the bound; write verify.json into --out. With --claims, "
      "run the checks behind the paper's claims C1-C18 instead and write claims.json.");
  sub->add_option("config", args->config, "Simulation config (YAML) whose gains are verified");
  sub->add_option("--disturbance-bound", args->bound,
                  "Bound on the constant disturbance: dv,dw in m/s^2 and rad/s^2 (required "
                  "with CONFIG)");
  sub->add_option("--tracking-tolerance", args->tracking_tolerance,
                  "Position tolerance [m] of the tracking at the bound (default: the config's "
                  "verification.tracking_tolerance, 0.1 m unless set); given here, the tracking "
                  "margin and the tracking period enter the verdict too");
  sub->add_option("--scope", args->scope,
                  "What the verdict covers: loop (default) = the dynamic-loop checks AND the "
                  "loop as configured tracking within the tolerance under each corner of the "
                  "bound; dynamic = the dynamic-loop checks alone (the paper's conditions, as "
                  "deployed), which do not say the robot tracks")
      ->check(CLI::IsMember({"loop", "dynamic"}));
  sub->add_flag("--claims", args->claims,
                "Run the checks of the paper's claims (docs/theory.md 4.5)");
  sub->add_option("--paper-configs", args->paper_configs,
                  "Folder of the paper configs used by --claims (default configs/paper)");
  AddCommonOptions(sub, &args->common);
  sub->footer(
      "Examples:\n"
      "  biotrack verify configs/paper/circle_bb_bsmc.yaml --disturbance-bound 0.5,0.5 --out "
      "runs/verify\n"
      "  biotrack verify runs/tune/tuned.yaml --disturbance-bound 1,1 --scope dynamic\n"
      "  biotrack verify --claims --out runs/claims\n"
      "Exit codes: 0 pass, 1 bad input, 2 verification failed, 3 a numerical library failed.");
  commands->push_back(
      {sub, [args, sub]() {
         if (args->claims) {
           if (!args->config.empty() || !args->bound.empty())
             throw InputError("verify --claims takes no CONFIG and no --disturbance-bound");
           if (sub->count("--scope") || args->tracking_tolerance)
             throw InputError("verify --claims takes no --scope and no --tracking-tolerance");
           // The claims are about the paper's own configs: a --set would be ignored.
           if (!args->common.sets.empty())
             throw InputError(
                 "verify --claims checks the paper's configs as the paper gives them "
                 "and takes no --set (verify CONFIG --set ... checks a changed one)");
           // A missing folder would turn every claim that reads a config into "not_run" and
           // still exit 0: refuse it, and a folder holding none of the configs the claims read.
           {
             const std::string& d = args->paper_configs;
             std::error_code ec;
             if (!std::filesystem::is_directory(d, ec))
               throw InputError("--paper-configs " + d +
                                ": no such folder; expected the folder of the paper configs "
                                "(configs/paper in the source tree)");
             bool any = false;
             for (const char* f :
                  {"noisy_line_bb_bsmc.yaml", "noisy_line_cb_smc.yaml",
                   "estimation_normal_kf_ukf.yaml", "estimation_faulty_kf_ukf.yaml"})
               any = any || std::filesystem::exists(d + "/" + f, ec);
             if (!any)
               throw InputError("--paper-configs " + d +
                                ": holds none of the paper configs the claims read "
                                "(noisy_line_bb_bsmc.yaml, estimation_normal_kf_ukf.yaml, ...)");
           }
           const analysis::ClaimsReport rep = analysis::RunClaims(args->paper_configs);
           const std::string dir = args->common.OutDir("claims");
           ResultFolder folder(dir, {"verify.json", "claims.json"});
           WriteFileAtomically(folder.path() + "/claims.json",
                               analysis::ToJson(rep).dump(2) + "\n");
           folder.Commit();
           if (!args->common.quiet())
             std::cout << analysis::FormatSummary(rep) << "wrote " << dir << "/claims.json\n";
           return kExitOk;
         }
         if (args->config.empty()) throw InputError("verify: CONFIG is required (or --claims)");
         if (args->bound.empty())
           throw InputError("verify " + args->config + ": --disturbance-bound dv,dw is required");
         const std::size_t comma = args->bound.find(',');
         if (comma == std::string::npos)
           throw InputError("--disturbance-bound " + args->bound +
                            ": expected two numbers dv,dw separated by a comma");
         analysis::VerifyOptions o;
         o.dv = ParseBoundPart(args->bound.substr(0, comma), args->bound, "dv");
         o.dw = ParseBoundPart(args->bound.substr(comma + 1), args->bound, "dw");
         o.tracking_tolerance = args->tracking_tolerance;
         o.scope = analysis::ParseScope(args->scope);
         if (args->common.seed) o.lyapunov.seed = *args->common.seed;
         const SimConfig config = LoadConfigWithOptions(args->config, args->common);
         o.Validate();
         const analysis::VerifyReport rep = analysis::Verify(config, o);
         const std::string dir = args->common.OutDir("verify");
         ResultFolder folder(dir, {"verify.json", "claims.json"});
         WriteFileAtomically(folder.path() + "/verify.json", analysis::ToJson(rep).dump(2) + "\n");
         folder.Commit();
         if (!args->common.quiet())
           std::cout << analysis::FormatSummary(rep) << "wrote " << dir << "/verify.json\n";
         return rep.pass ? kExitOk : kExitVerificationFailed;
       }});
}

}  // namespace biotrack::app
