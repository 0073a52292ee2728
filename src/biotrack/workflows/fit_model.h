#pragma once
// `biotrack fit-model`, one definition for the command and the Python module: the starting point
// (the config's plant: its half track and wheel radius known, its mass, inertia, friction, bias
// and velocity noise where the search starts), the fit with its refusals (a bad log or starting
// point: InputError; a fit that does not converge: NumericalError), and the result folder.

#include <string>

#include "biotrack/config/config.h"
#include "biotrack/tuning/model_fit.h"

namespace biotrack::workflows {

/// Fits the robot to the velocity log at `log_path` from `config`'s robot; `input_delay` -1
/// finds it from the data, else pins it (0..kLongestInputDelay). `config_name` names the config in
/// messages.
ModelFitResult RunModelFit(const std::string& log_path, const SimConfig& config, int input_delay,
                           const std::string& config_name);

/// Writes DIR/model.yaml and DIR/model_fit.csv, replacing a previous result as a whole.
void WriteModelFitFolder(const std::string& dir, const ModelFitResult& result,
                         const std::string& log_path);

}  // namespace biotrack::workflows
