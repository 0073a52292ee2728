// biotrack export CONFIG --format ros2|json|header: a deployment file; --check FILE re-validates
// one (the README).

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "biotrack/analysis/verify.h"
#include "biotrack/core/error.h"
#include "biotrack/deploy/check.h"
#include "biotrack/deploy/export.h"
#include "biotrack/io/atomic_file.h"
#include "common.h"

namespace biotrack::app {

namespace {

struct ExportArgs {
  std::string config;
  std::string format;
  std::string node;
  std::string ros_namespace;
  std::string template_name;
  std::string check;
  std::string bound = "0,0";
  CommonOptions common;
};

std::array<double, 2> ParseBound(const std::string& text) {
  const auto comma = text.find(',');
  auto fail = [&]() -> std::array<double, 2> {
    throw InputError(
        "--disturbance-bound: expected dv,dw (two numbers >= 0 [m/s^2, rad/s^2]), "
        "found '" +
        text + "'");
  };
  if (comma == std::string::npos) return fail();
  std::array<double, 2> b{};
  // from_chars, not stod: no hex floats, no leading blanks, no locale.
  const std::string parts[2] = {text.substr(0, comma), text.substr(comma + 1)};
  for (int i = 0; i < 2; ++i) {
    const std::string& p = parts[i];
    const auto [end, ec] = std::from_chars(p.data(), p.data() + p.size(), b[i]);
    if (p.empty() || ec != std::errc() || end != p.data() + p.size()) return fail();
  }
  if (!(b[0] >= 0) || !(b[1] >= 0) || !std::isfinite(b[0]) || !std::isfinite(b[1])) return fail();
  return b;
}

// Reads FILE back into a SimConfig and runs on it the deployment's own checks (every gain
// positive, the analytic margins) and then the conditions and numerical margins of `biotrack
// verify` (issue 7: conditions and margins; the Lyapunov checks and the tracking margin are
// verify's own job).
int RunCheck(const ExportArgs& a) {
  const DeploymentFile d = ReadDeploymentFile(a.check);
  const SimConfig defaults;
  const SimConfig config = ApplyDeployment(defaults, d);
  const std::array<double, 2> bound = ParseBound(a.bound);
  const DeploymentCheck r = CheckDeployment(config, bound);
  if (!a.common.quiet()) {
    static const char* names[] = {"ros2", "json", "header"};
    std::printf("%s: %s deployment%s%s, disturbance bound delta4 = %s m/s^2, delta5 = %s rad/s^2\n",
                a.check.c_str(), names[static_cast<int>(d.format)], d.nav2 ? " (nav2)" : "",
                d.node.empty() ? "" : (" for node " + d.node).c_str(),
                FormatNumber(bound[0]).c_str(), FormatNumber(bound[1]).c_str());
    for (const auto& c : r.conditions)
      if (!c.holds || a.common.verbosity > 0 || c.id.rfind("gain_positive", 0) != 0)
        std::printf("  %-4s %-26s %s > %s\n", c.holds ? "ok" : "FAIL", c.expression.c_str(),
                    FormatNumber(c.lhs).c_str(), FormatNumber(c.rhs).c_str());
  }
  analysis::VerifyOptions vo;
  vo.dv = bound[0];
  vo.dw = bound[1];
  vo.compute_tracking_margin = false;
  vo.check_lyapunov = false;
  const analysis::VerifyReport report = analysis::Verify(config, vo);
  const bool pass = r.pass() && report.pass;
  if (!a.common.quiet()) {
    std::printf("%s", analysis::FormatSummary(report).c_str());
    std::printf("verdict: %s\n", pass ? "pass" : "fail");
  }
  return pass ? kExitOk : kExitVerificationFailed;
}

int RunExport(const ExportArgs& a) {
  if (a.config.empty()) throw InputError("export: expected CONFIG (or --check FILE)");
  ExportOptions o;
  if (a.format == "ros2") {
    o.format = ExportFormat::kRos2;
  } else if (a.format == "json") {
    o.format = ExportFormat::kJson;
  } else if (a.format == "header") {
    o.format = ExportFormat::kHeader;
  } else {
    throw InputError("--format: expected ros2 | json | header, found '" + a.format + "'");
  }
  if (!a.template_name.empty() && a.template_name != "nav2")
    throw InputError("--template: expected nav2, found '" + a.template_name + "'");
  o.nav2 = a.template_name == "nav2";
  o.node = !a.node.empty() ? a.node : o.nav2 ? "controller_server" : "biotrack_controller";
  o.ros_namespace = a.ros_namespace;
  o.source = a.config;
  const std::string problem = o.Validate();
  if (!problem.empty()) throw InputError(problem);
  const SimConfig config = LoadConfigWithOptions(a.config, a.common);
  const std::string text = ExportConfig(config, o);
  const std::string out = a.common.out.empty()
                              ? a.common.OutDir("export") + "/" + o.node + ExportExtension(o.format)
                              : a.common.out;
  if (std::filesystem::is_directory(out))
    throw InputError("--out " + out + ": is a folder; expected the deployment file's path");
  WriteFileAtomically(out, text);
  if (!a.common.quiet()) std::printf("wrote %s\n", out.c_str());
  return kExitOk;
}

}  // namespace

void RegisterExport(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* sub = root.add_subcommand(
      "export",
      "Write a deployment file (ROS 2 parameters, JSON or a C++17 header) with the robot, the "
      "controller's gains and switches, the control period and the estimation block of CONFIG; "
      "or, with --check FILE, read one back and re-run the stability conditions on it.");
  sub->add_option("config", args->config, "Simulation config (YAML), e.g. a tuned.yaml");
  sub->add_option("--format", args->format, "ros2 | json | header")
      ->check(CLI::IsMember({"ros2", "json", "header"}));
  sub->add_option("--node", args->node,
                  "ROS node name (default biotrack_controller; controller_server with nav2); the "
                  "header's namespace");
  sub->add_option("--namespace", args->ros_namespace, "ROS namespace level above the node");
  sub->add_option("--template", args->template_name,
                  "nav2: put the gains in a Nav2 controller_server plugin block (FollowPath)");
  sub->add_option("--check", args->check,
                  "Read a deployment file of any format back and check it (exit 2 on failure)");
  sub->add_option("--disturbance-bound", args->bound,
                  "dv,dw: the disturbance bound --check holds the margins to [m/s^2, rad/s^2] "
                  "(default 0,0)");
  AddCommonOptions(sub, &args->common);
  sub->footer(
      "Examples:\n"
      "  biotrack export configs/paper/circle_bb_bsmc.yaml --format ros2 --node tracker "
      "--out tracker.yaml\n"
      "  biotrack export runs/tune/tuned.yaml --format ros2 --template nav2 --out nav2.yaml\n"
      "  biotrack export configs/paper/circle_bb_bsmc.yaml --format header --out gains.h\n"
      "  biotrack export --check tracker.yaml --disturbance-bound 0.5,0.5\n"
      "--out is the file to write (default runs/export-<timestamp>/<node>.<ext>).\n"
      "Exit codes: 0 ok, 1 bad input or unreadable file, 2 a condition failed (--check).");
  commands->push_back(
      {sub, [args, sub]() {
         if (!args->check.empty()) {
           if (!args->config.empty() || !args->format.empty())
             throw InputError("export --check FILE takes no CONFIG or --format");
           return RunCheck(*args);
         }
         if (sub->count("--disturbance-bound"))
           throw InputError("--disturbance-bound: applies to --check only");
         if (args->config.empty())
           throw InputError("export: expected CONFIG --format ros2|json|header, or --check FILE");
         if (args->format.empty())
           throw InputError("export: expected --format ros2 | json | header");
         return RunExport(*args);
       }});
}

}  // namespace biotrack::app
