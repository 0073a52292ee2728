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

}  // namespace biotrack
