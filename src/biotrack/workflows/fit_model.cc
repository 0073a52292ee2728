#include "biotrack/workflows/fit_model.h"

#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/csv.h"
#include "biotrack/io/result_folder.h"
#include "biotrack/workflows/fit_noise.h"

namespace biotrack::workflows {

ModelFitResult RunModelFit(const std::string& log_path, const SimConfig& config, int input_delay,
                           const std::string& config_name) {
  if (input_delay < -1 || input_delay > kLongestInputDelay)
    throw InputError("input delay: expected a whole number of samples in 0.." +
                     std::to_string(kLongestInputDelay) +
                     " (or none: found from the data), found " + std::to_string(input_delay));
  ModelFitOptions o;
  o.robot = LoggedRobot(config);
  o.source = log_path;
  o.input_delay = input_delay;
  const auto& nv = config.noise.velocity;
  for (int i = 0; i < 2; ++i) {
    if (nv.process_cov.rows() == 2) o.process_cov[i] = nv.process_cov(i, i);
    if (nv.meas_cov.rows() == 2) o.meas_cov[i] = nv.meas_cov(i, i);
  }
  const std::string invalid = o.Validate();
  if (!invalid.empty()) throw InputError(config_name + ": " + invalid);
  const std::string text = ReadFile(log_path);
  const NoiseLog log = ParseNoiseLog(text, log_path, NoiseModel::kVelocity, false);
  ModelFitResult r = FitModel(log, o);
  r.start_time = ParseCsv(text, log_path, {"t"}).Column("t", log_path)[0];
  if (!r.converged)
    throw NumericalError("fit-model: the maximum-likelihood fit did not converge: " + r.message);
  return r;
}

void WriteModelFitFolder(const std::string& dir, const ModelFitResult& r,
                         const std::string& log_path) {
  ResultFolder folder(dir, {"model.yaml", "model_fit.csv", "report"});
  WriteFileAtomically(folder.path() + "/model.yaml", ModelFitToYaml(r, log_path));
  WriteFileAtomically(folder.path() + "/model_fit.csv", ModelFitCsv(r));
  folder.Commit();
}

}  // namespace biotrack::workflows
