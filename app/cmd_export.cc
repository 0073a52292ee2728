// biotrack export CONFIG --format ros2|json|header: a deployment file; --check FILE re-validates
// one (the README).

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "biotrack/analysis/verify.h"
#include "biotrack/config/build.h"
#include "biotrack/core/error.h"
#include "biotrack/deploy/check.h"
#include "biotrack/deploy/export.h"
#include "biotrack/deploy/load.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/runtime/parameter_table.h"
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
  bool bound_given = false;
  std::optional<double> tracking_tolerance;
  std::string scope = "loop";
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

// Every runtime parameter (runtime/parameter_table.h) the file holds as an integer.
std::vector<std::string> IntegersWhereDoublesAreDeclared(const SimConfig& config,
                                                         const DeploymentFile& d) {
  runtime::ControllerParams params = ControllerParamsFromConfig(config, nullptr);
  std::vector<std::string> out;
  for (const runtime::ParameterEntry& e : runtime::ParameterTable(params)) {
    // A list parameter's entries are NAME[i] in the table, one double array NAME in the file.
    const std::string name = e.info->key;
    if (e.info->size > 1 && e.name != name + "[0]") continue;  // the list once
    const ParamValue* v = &d.parameters;
    size_t start = 0;
    while (v && start <= name.size()) {
      const size_t dot = name.find('.', start);
      const std::string key =
          name.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      v = v->type == ParamValue::Type::kGroup ? v->Find(key) : nullptr;
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    if (v && v->type == ParamValue::Type::kInteger)
      out.push_back(name + ": an integer (" + std::to_string(v->i) +
                    ") where the runtime declares a double; write " + std::to_string(v->i) + ".0");
    if (v && v->type == ParamValue::Type::kIntegerList)
      out.push_back(name +
                    ": a list of integers where the runtime declares a list of doubles; "
                    "write each number with a decimal point (0.0, not 0)");
  }
  return out;
}

// Reads FILE back into a SimConfig and runs on it the deployment's own checks (every gain
// positive, the analytic margins) and then the conditions, numerical margins and deployed-loop
// analysis of `biotrack verify` (torque limit, control period, corners; the Lyapunov checks and
// the full-loop tracking bisections are verify's own job).
int RunCheck(const ExportArgs& a) {
  const DeploymentFile d = ReadDeploymentFile(a.check);
  // What the runtime's create refuses (a value out of its range, no usable trial step), refused
  // here by the same code, before any analysis.
  ControllerParamsFromDeployment(d);
  const SimConfig defaults;
  // A deployed controller runs sampled at the file's control period: check that loop.
  SimConfig config = ApplyDeployment(defaults, d);
  config.simulation.mode = SimulationConfig::Mode::kSampled;
  // The tracking at the bound runs the file's controller on the plant it models (a deployment
  // holds no plant), with noise as its filters assume it (it holds no other), over the run
  // length and tolerance tune verified with when the provenance records them.
  // A tuned filter's covariance scales (export records them) are divided out: the noise is the
  // one the config assumed, not the inflated covariance the tuned filter runs with.
  const RecordedProvenance provenance = ReadRecordedProvenance(d);
  bool scales_divided = false;
  if (config.estimation.enabled) {
    auto truth = [&](const FilterConfig& f,
                     const std::optional<RecordedProvenance::CovScales>& scales,
                     NoiseModelConfig* n) {
      if (f.type == FilterConfig::Type::kNone) return;
      const RecordedProvenance::CovScales s = scales.value_or(RecordedProvenance::CovScales{});
      scales_divided = scales_divided || scales.has_value();
      n->process_cov = f.process_cov / s.process;
      n->meas_cov = f.meas_cov / s.meas;
    };
    truth(config.estimation.velocity_filter, provenance.velocity_filter_scales,
          &config.noise.velocity);
    truth(config.estimation.pose_filter, provenance.pose_filter_scales, &config.noise.pose);
  }
  if (provenance.tracking_tolerance)
    config.verification.tracking_tolerance = *provenance.tracking_tolerance;
  if (provenance.duration) {
    const double h = config.simulation.sample_time;
    config.simulation.duration = std::max(h, std::round(*provenance.duration / h) * h);
  }
  const std::optional<std::array<double, 2>> recorded = provenance.disturbance_bound;
  const bool given = a.bound_given;
  const std::array<double, 2> bound =
      given ? ParseBound(a.bound) : recorded.value_or(std::array<double, 2>{0.0, 0.0});
  const DeploymentCheck r = CheckDeployment(config, bound);
  if (!a.common.quiet()) {
    std::printf("%s: %s deployment%s%s, disturbance bound delta4 = %s m/s^2, delta5 = %s rad/s^2\n",
                a.check.c_str(), ExportFormatName(d.format), d.nav2 ? " (nav2)" : "",
                d.node.empty() ? "" : (" for node " + d.node).c_str(),
                FormatNumber(bound[0]).c_str(), FormatNumber(bound[1]).c_str());
    if (!given)
      std::printf("  (%s; --disturbance-bound dv,dw sets another)\n",
                  recorded ? "the bound recorded in the file's provenance"
                           : "no bound recorded in the file's provenance: 0,0");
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
  vo.tracking_tolerance = a.tracking_tolerance;
  vo.scope = analysis::ParseScope(a.scope);
  const analysis::VerifyReport report = analysis::Verify(config, vo);
  // A ROS 2 node declares every runtime parameter as a double and refuses an integer for it.
  const std::vector<std::string> types = IntegersWhereDoublesAreDeclared(config, d);
  const bool types_ok = types.empty() || d.format != ExportFormat::kRos2;
  const bool pass = r.pass() && report.pass && types_ok;
  if (!a.common.quiet()) {
    for (const std::string& t : types)
      std::printf("  %-4s %s\n", d.format == ExportFormat::kRos2 ? "FAIL" : "note", t.c_str());
    std::printf("%s", analysis::FormatSummary(report, /*with_verdict=*/false).c_str());
    if (vo.scope == analysis::VerifyScope::kLoop)
      std::printf(
          "  (tracking at the bound: the file's controller on the plant it models, over %s s%s; "
          "a deployment file holds no plant)\n",
          FormatNumber(config.simulation.duration).c_str(),
          !config.estimation.enabled ? ""
          : scales_divided ? ", noise as its filters assume it, their tuned covariance scales "
                             "divided out"
                           : ", noise as its filters assume it");
    std::printf("verdict: %s (scope %s)\n", pass ? "pass" : "fail", analysis::ScopeName(vo.scope));
  }
  return pass ? kExitOk : kExitVerificationFailed;
}

int RunExport(const ExportArgs& a) {
  if (a.config.empty()) throw InputError("export: expected CONFIG (or --check FILE)");
  ExportOptions o;
  o.format = ParseExportFormat(a.format, "--format");
  if (!a.template_name.empty() && a.template_name != "nav2")
    throw InputError("--template: expected nav2, found '" + a.template_name + "'");
  o.nav2 = a.template_name == "nav2";
  o.node = !a.node.empty() ? a.node : "biotrack_controller";
  o.ros_namespace = a.ros_namespace;
  o.source = a.config;
  const std::string problem = o.Validate();
  if (!problem.empty()) throw InputError(problem);
  const SimConfig config = LoadConfigWithOptions(a.config, a.common);
  const std::string out = a.common.out.empty()
                              ? a.common.OutDir("export") + "/" + o.node + ExportExtension(o.format)
                              : a.common.out;
  if (std::filesystem::is_directory(out))
    throw InputError("--out " + out + ": is a folder; expected the deployment file's path");
  // Nothing is written that the runtime's create would refuse (no usable trial step).
  WriteFileAtomically(out, ExportDeployable(config, o, out));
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
                  "ROS node name (default biotrack_controller); the header's namespace");
  sub->add_option("--namespace", args->ros_namespace, "ROS namespace level above the node");
  sub->add_option("--template", args->template_name,
                  "(removed: nav2 named a plugin class biotrack does not ship)");
  sub->add_option("--check", args->check,
                  "Read a deployment file of any format back and check it (exit 2 on failure)");
  sub->add_option("--disturbance-bound", args->bound,
                  "dv,dw: the disturbance bound --check holds the margins to [m/s^2, rad/s^2] "
                  "(default: the bound recorded in the file's provenance by `biotrack tune`, "
                  "else 0,0)");
  sub->add_option("--tracking-tolerance", args->tracking_tolerance,
                  "--check: position tolerance [m] of the tracking at the bound (default: the "
                  "one `biotrack tune` verified with, from the provenance, else 0.1)");
  sub->add_option("--scope", args->scope,
                  "--check: loop (default: the dynamic-loop checks and tracking at the bound) "
                  "or dynamic (the dynamic-loop checks alone), as for `biotrack verify`")
      ->check(CLI::IsMember({"loop", "dynamic"}));
  AddCommonOptions(sub, &args->common);
  sub->footer(
      "Examples:\n"
      "  biotrack export configs/paper/circle_bb_bsmc.yaml --format ros2 --node tracker "
      "--out tracker.yaml\n"
      "  biotrack export runs/tune/tuned.yaml --format json --out runs/deploy/tracker.json\n"
      "  biotrack export configs/paper/circle_bb_bsmc.yaml --format header --out gains.h\n"
      "  biotrack export --check tracker.yaml --disturbance-bound 0.5,0.5\n"
      "--out is the file to write (default runs/export-<timestamp>/<node>.<ext>).\n"
      "Exit codes: 0 ok, 1 bad input or unreadable file, 2 a condition failed (--check).");
  commands->push_back(
      {sub, [args, sub]() {
         if (!args->check.empty()) {
           if (!args->config.empty() || !args->format.empty())
             throw InputError("export --check FILE takes no CONFIG or --format");
           args->bound_given = sub->count("--disturbance-bound") > 0;
           return RunCheck(*args);
         }
         for (const char* o : {"--disturbance-bound", "--tracking-tolerance", "--scope"})
           if (sub->count(o)) throw InputError(std::string(o) + ": applies to --check only");
         if (args->config.empty())
           throw InputError("export: expected CONFIG --format ros2|json|header, or --check FILE");
         if (args->format.empty())
           throw InputError("export: expected --format ros2 | json | header");
         return RunExport(*args);
       }});
}

}  // namespace biotrack::app
