// Reading and validating noise logs (the README).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "biotrack/config/config_io.h"
#include "biotrack/control/laws.h"
#include "biotrack/core/error.h"
#include "biotrack/core/math.h"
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

namespace {

// The readings a robot can give: MeasurementRange's defaults, which the deployed controller
// refuses beyond (a log scaled by 1e40 is a log in other units, not a robot to identify).
double PlausibleReading(const std::string& column, const MeasurementRange& r, const char** unit) {
  if (column == "v_meas" || column == "v") return *unit = "m/s", r.speed;
  if (column == "omega_meas" || column == "omega") return *unit = "rad/s", r.turn_rate;
  if (column == "theta_meas") return *unit = "rad", r.heading;
  if (column == "x_meas" || column == "y_meas") return *unit = "m", r.position;
  return *unit = "", kInf;
}

// An isolated spike: a reading beyond both its neighbours, on the same side, by more than
// kSpikeScale robust standard deviations of the column's second differences
// r_k = z_k - (z_(k-1) + z_(k+1)) / 2 (1.4826 x their median absolute deviation: a few spikes
// do not move it). Gaussian noise never reaches 30 of them (P ~ 1e-197 a row); smooth motion
// changes r by its acceleration times dt^2. A zero deviation (readings that repeat: a
// quantised or noise-free column) leaves the check out. Theta is unwrapped first.
constexpr double kSpikeScale = 30;

std::string ThreeDigits(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

void RefuseSpikes(const CsvTable& table, const std::string& file, const std::string& column,
                  std::vector<double> z) {
  const size_t n = z.size();
  if (n < 7) return;
  if (column == "theta_meas")
    for (size_t k = 1; k < n; ++k) z[k] = z[k - 1] + std::remainder(z[k] - z[k - 1], 2 * kPi);
  std::vector<double> r(n - 2);
  for (size_t k = 1; k + 1 < n; ++k) r[k - 1] = z[k] - 0.5 * (z[k - 1] + z[k + 1]);
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double centre = median(r);
  std::vector<double> deviation(r.size());
  for (size_t i = 0; i < r.size(); ++i) deviation[i] = std::abs(r[i] - centre);
  const double scale = 1.4826 * median(std::move(deviation));
  if (!(scale > 0)) return;
  const double limit = kSpikeScale * scale;
  // A one-row glitch of size s leaves r_k = s and r_(k-1) = r_(k+1) = -s/2; a reversal of the
  // motion (a torque or bang-bang switch at a speed peak) leaves r_k = a dt but r_(k+-1) ~ 0,
  // and a jump leaves +-s/2 of opposite signs: only the first is refused.
  std::vector<size_t> rows;
  for (size_t k = 2; k + 2 < n; ++k) {  // r[k - 1] is row k's second difference
    const double rk = r[k - 1], rp = r[k - 2], rn = r[k];
    const double sign = rk > 0 ? 1.0 : -1.0;
    if (std::abs(rk) > limit && -sign * rp > 0.5 * limit && -sign * rn > 0.5 * limit)
      rows.push_back(k);
  }
  if (rows.empty()) return;
  const size_t k = rows[0];
  std::string also;
  for (size_t i = 1; i < rows.size() && i < 4; ++i)
    also += (i > 1 ? ", " : "") + std::to_string(table.lines[rows[i]]);
  if (rows.size() > 4) also += ", ...";
  throw InputError(
      file + ":" + std::to_string(table.lines[k]) + ": column '" + column +
      "': " + FormatNumber(table.Column(column, file)[k]) +
      " stands out from the readings before and "
      "after it by " +
      ThreeDigits(std::min(std::abs(z[k] - z[k - 1]), std::abs(z[k] - z[k + 1])) / scale) +
      " times the column's noise (robust sd of its second differences " + ThreeDigits(scale) +
      "): a glitch (a dropped or corrupted reading) that a Gaussian noise model cannot explain, "
      "and that would skew every fitted number" +
      (rows.size() > 1 ? " (" + std::to_string(rows.size()) + " such rows; also lines " + also + ")"
                       : std::string()) +
      "; remove or repair the row" + (rows.size() > 1 ? "s" : "") + " before fitting");
}

}  // namespace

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
  const MeasurementRange range;
  for (int j = 1; j < static_cast<int>(cols.size()); ++j) {
    const std::string& name = cols[static_cast<size_t>(j)];
    const char* unit = "";
    const double plausible = PlausibleReading(name, range, &unit);
    const std::vector<double>& c = table.Column(name, file);
    for (int k = 0; k < n; ++k)
      if (std::abs(c[static_cast<size_t>(k)]) > plausible)
        throw InputError(file + ":" + std::to_string(table.lines[static_cast<size_t>(k)]) +
                         ": column '" + name + "': " + FormatNumber(c[static_cast<size_t>(k)]) +
                         " is beyond the " + FormatNumber(plausible) + " " + unit +
                         " a robot's reading can be (the deployed controller refuses it too): is "
                         "the log scaled, in other units than SI, or (a position) far from the "
                         "origin, as a georeferenced one is (subtract a local origin)?");
  }
  for (int j = 0; j < d; ++j)
    RefuseSpikes(table, file, cols[3 + j], table.Column(cols[3 + j], file));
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
