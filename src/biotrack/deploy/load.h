#pragma once
// A deployment file as the runtime controller's parameters: read (any of the three formats),
// applied and validated exactly as `biotrack export --check` does, so a file the command
// accepts builds a controller and a file it refuses fails with the same message.

#include <string>

#include "biotrack/deploy/export.h"
#include "biotrack/runtime/controller.h"

namespace biotrack {

/// The controller a deployment describes. The reference is the file's `reference` block
/// (none: StepDesired only); the filters start from its `initial_state`. InputError if bad.
runtime::ControllerParams ControllerParamsFromDeployment(const DeploymentFile& deployment);

/// ReadDeploymentFile + ControllerParamsFromDeployment.
runtime::ControllerParams LoadControllerParams(const std::string& path);

/// What `biotrack export` writes: ExportConfig, read back as the runtime's create reads it (the
/// same code), so that no file is written that create would refuse (InputError naming
/// options.source, then the reader's message about `file`, the path it is meant for).
std::string ExportDeployable(const SimConfig& config, const ExportOptions& options,
                             const std::string& file);

}  // namespace biotrack
