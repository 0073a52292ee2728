#include "biotrack/deploy/load.h"

#include "biotrack/config/build.h"

namespace biotrack {

runtime::ControllerParams ControllerParamsFromDeployment(const DeploymentFile& d) {
  const SimConfig defaults;
  const SimConfig config = ApplyDeployment(defaults, d);
  std::shared_ptr<const Reference> reference;
  if (d.parameters.Find("reference")) reference = BuildReference(config.reference, config.base_dir);
  runtime::ControllerParams p = ControllerParamsFromConfig(config, std::move(reference));
  std::string problem = p.Validate();
  if (problem.empty()) problem = runtime::TrialStepProblem(p);
  if (!problem.empty()) throw InputError(d.file + ": " + problem);
  return p;
}

runtime::ControllerParams LoadControllerParams(const std::string& path) {
  return ControllerParamsFromDeployment(ReadDeploymentFile(path));
}

std::string ExportDeployable(const SimConfig& config, const ExportOptions& options,
                             const std::string& file) {
  const std::string text = ExportConfig(config, options);
  try {
    ControllerParamsFromDeployment(ParseDeployment(text, file));
  } catch (const InputError& e) {
    throw InputError(
        "export: " + options.source +
        " gives a deployment the runtime would refuse, so nothing was written: " + e.what());
  }
  return text;
}

}  // namespace biotrack
