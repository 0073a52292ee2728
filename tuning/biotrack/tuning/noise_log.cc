// Reading and validating noise logs (the README).

#include <cmath>
#include <string>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/csv.h"
#include "biotrack/tuning/noise_fit.h"

namespace biotrack {

const char* NoiseModelName(NoiseModel m) {
  return m == NoiseModel::kVelocity ? "velocity" : "pose";
}
const char* NoiseFitMethodName(NoiseFitMethod m) {
  return m == NoiseFitMethod::kMle ? "mle" : "als";
}

std::vector<std::string> NoiseLogColumns(NoiseModel model) {
  if (model == NoiseModel::kVelocity) return {"t", "tau_l", "tau_r", "v_meas", "omega_meas"};
  return {"t", "v", "omega", "x_meas", "y_meas", "theta_meas"};
}

const std::vector<std::string>& PoseInputCovColumns() {
  static const std::vector<std::string> names = {"var_v", "var_omega", "cov_v_omega"};
  return names;
}

Eigen::MatrixXd ReadPoseInputCov(const CsvTable& table, const std::string& file) {
  const std::vector<std::string>& names = PoseInputCovColumns();
  if (table.Find(names[0]) < 0) return Eigen::MatrixXd(0, 3);
  const int n = static_cast<int>(table.rows());
  Eigen::MatrixXd out(n, 3);
  for (int j = 0; j < 3; ++j) {
    const std::vector<double>& c = table.Column(names[static_cast<size_t>(j)], file);
    for (int k = 0; k < n; ++k) {
      const double x = c[static_cast<size_t>(k)];
      if (!std::isfinite(x) || (j < 2 && x < 0))
        throw InputError(file + ":" + std::to_string(table.lines[static_cast<size_t>(k)]) +
                         ": column '" + names[static_cast<size_t>(j)] +
                         "': expected a finite number" + (j < 2 ? " >= 0" : "") + ", found " +
                         FormatNumber(x));
      out(k, j) = x;
    }
  }
  return out;
}

int MinimumNoiseLogSamples(NoiseModel model, bool full) {
  const int d = model == NoiseModel::kVelocity ? 2 : 3;
  const int fitted = full ? d * (d + 1) : 2 * d;
  return std::max(100, 20 * fitted);
}

NoiseLog ParseNoiseLog(const std::string& text, const std::string& file, NoiseModel model,
                       bool full) {
  const std::vector<std::string> cols = NoiseLogColumns(model);
  // ParseCsv names the missing column and the line and column of a non-finite cell.
  const CsvTable table = ParseCsv(text, file, cols);
  const int n = static_cast<int>(table.rows());
  const int need = MinimumNoiseLogSamples(model, full);
  if (n < need)
    throw InputError(file + ": too few samples for the " + std::string(NoiseModelName(model)) +
                     " model: expected at least " + std::to_string(need) + " data rows" +
                     (full ? " (full covariances)" : "") + ", found " + std::to_string(n));
  NoiseLog log;
  log.model = model;
  log.sample_time = UniformStep(table, table.Column("t", file), file);
  const int d = log.dim();
  log.inputs.resize(n, 2);
  log.measurements.resize(n, d);
  for (int j = 0; j < 2; ++j) {
    const std::vector<double>& c = table.Column(cols[1 + j], file);
    for (int k = 0; k < n; ++k) log.inputs(k, j) = c[k];
  }
  for (int j = 0; j < d; ++j) {
    const std::vector<double>& c = table.Column(cols[3 + j], file);
    for (int k = 0; k < n; ++k) log.measurements(k, j) = c[k];
  }
  // Values so large that their powers in the likelihood overflow (1e300, or 1e90 whose
  // variance squared is 1e360: a log in the wrong units, or scaled) leave it without a finite
  // value: name the cell rather than let the optimizer fail on NaN.
  constexpr double kMaxMagnitude = 1e50;
  for (int j = 1; j < static_cast<int>(cols.size()); ++j) {
    const std::vector<double>& c = table.Column(cols[static_cast<size_t>(j)], file);
    for (int k = 0; k < n; ++k)
      if (std::abs(c[static_cast<size_t>(k)]) > kMaxMagnitude)
        throw InputError(
            file + ":" + std::to_string(table.lines[static_cast<size_t>(k)]) + ": column '" +
            cols[static_cast<size_t>(j)] + "': " + FormatNumber(c[static_cast<size_t>(k)]) +
            " is beyond 1e50 in magnitude (the likelihood's powers of it overflow); expected the "
            "log in SI units (m/s, rad/s, N m, m, rad): is it scaled?");
  }
  if (model == NoiseModel::kPose) log.input_cov = ReadPoseInputCov(table, file);
  // A channel that never changes carries no noise to fit (and would make every variance 0).
  for (int j = 0; j < d; ++j) {
    bool varies = false;
    for (int k = 1; k < n && !varies; ++k)
      varies = log.measurements(k, j) != log.measurements(0, j);
    if (!varies)
      throw InputError(file + ": column '" + cols[3 + j] +
                       "': expected noisy measurements, found the same value on every row");
  }
  return log;
}

NoiseLog ReadNoiseLog(const std::string& path, NoiseModel model, bool full) {
  return ParseNoiseLog(ReadFile(path), path, model, full);
}

}  // namespace biotrack
