#include "biotrack/workflows/run_files.h"

#include <charconv>

#include "biotrack/config/config_io.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/csv.h"
#include "biotrack/tuning/noise_fit.h"

namespace biotrack {

namespace {
// The header row of a log in the format fit-noise, fit-model and `biotrack filter` read.
std::string Header(const std::vector<std::string>& cols) {
  std::string s;
  for (const std::string& c : cols) s += (s.empty() ? "" : ",") + c;
  return s + "\n";
}
std::string Table(const Trajectory& tr, const std::vector<int>& cols,
                  const std::vector<const char*>& names) {
  std::string out;
  out.reserve(tr.rows.size() * cols.size() * 12);
  for (size_t j = 0; j < names.size(); ++j) {
    if (j) out += ',';
    out += names[j];
  }
  out += '\n';
  for (const OutputRow& r : tr.rows) {
    for (size_t j = 0; j < cols.size(); ++j) {
      if (j) out += ',';
      AppendCsvNumber(&out, r[cols[j]]);
    }
    out += '\n';
  }
  return out;
}
}  // namespace

std::string TrajectoryCsv(const Trajectory& tr) {
  const std::vector<int> cols = tr.Columns();
  std::vector<const char*> names;
  for (int c : cols) names.push_back(ColumnNames()[c]);
  return Table(tr, cols, names);
}

std::string VelocityLogCsv(const Trajectory& tr) {
  // Row k's torque is the one held over [t_k, t_k+1]; the log pairs each measurement with the
  // torque applied before it, which is what a filter's predict step takes.
  std::string out = Header(NoiseLogColumns(NoiseModel::kVelocity));
  for (size_t k = 0; k < tr.rows.size(); ++k) {
    const OutputRow& r = tr.rows[k];
    const double tl = k ? tr.rows[k - 1][kColTauL] : 0.0;
    const double trr = k ? tr.rows[k - 1][kColTauR] : 0.0;
    AppendCsvNumber(&out, r[kColT]);
    for (double x : {tl, trr, r[kColVMeas], r[kColOmegaMeas]}) {
      out += ',';
      AppendCsvNumber(&out, x);
    }
    out += '\n';
  }
  return out;
}

std::string PoseLogCsv(const Trajectory& tr) {
  // Row k's (v, omega) are the velocity estimates used to predict from t_k-1 to t_k, and
  // var_v, var_omega, cov_v_omega their covariance (the velocity filter's P at t_k-1; zero at
  // k = 0 and without a velocity filter).
  std::vector<std::string> cols = NoiseLogColumns(NoiseModel::kPose);
  cols.insert(cols.end(), PoseInputCovColumns().begin(), PoseInputCovColumns().end());
  std::string out = Header(cols);
  for (size_t k = 0; k < tr.rows.size(); ++k) {
    const OutputRow& r = tr.rows[k];
    const OutputRow* prev = k ? &tr.rows[k - 1] : nullptr;
    auto before = [&](int col) { return prev ? (*prev)[col] : 0.0; };
    AppendCsvNumber(&out, r[kColT]);
    for (double x :
         {before(kColVHat), before(kColOmegaHat), r[kColXMeas], r[kColYMeas], r[kColThetaMeas],
          before(kColVVarHat), before(kColOmegaVarHat), before(kColVOmegaCovHat)}) {
      out += ',';
      AppendCsvNumber(&out, x);
    }
    out += '\n';
  }
  return out;
}

namespace {
nlohmann::json Triple(const ErrorTriple& e) {
  return nlohmann::json{{"e1", e.e1}, {"e2", e.e2}, {"e3", e.e3}};
}
}  // namespace

nlohmann::json ErrorMetricsJson(const ErrorMetrics& m) {
  return nlohmann::json{
      {"ise", Triple(m.ise)}, {"iae", Triple(m.iae)}, {"final_error", Triple(m.final_error)}};
}

nlohmann::json MetricsJson(const Metrics& m) {
  using nlohmann::json;
  json j = ErrorMetricsJson(m);
  j.update(json{{"max_abs",
                 {{"vr", m.max_abs.vr},
                  {"wr", m.max_abs.wr},
                  {"v", m.max_abs.v},
                  {"omega", m.max_abs.omega},
                  {"tau_l", m.max_abs.tau_l},
                  {"tau_r", m.max_abs.tau_r}}},
                {"max_step",
                 {{"vr", m.max_step.vr},
                  {"wr", m.max_step.wr},
                  {"tau_l", m.max_step.tau_l},
                  {"tau_r", m.max_step.tau_r}}},
                {"torque_total_variation", m.torque_total_variation},
                {"control_energy", m.control_energy},
                {"max_torque_demand", m.max_torque_demand},
                {"saturation_fraction", m.saturation_fraction},
                {"samples", m.samples}});
  return j;
}

nlohmann::json SummaryJson(const SimulationResult& r) {
  using nlohmann::json;
  json j{{"status", RunStatusName(r.status)},
         {"end_time", r.end_time},
         {"metrics", MetricsJson(r.metrics)},
         {"solver",
          {{"rhs_evaluations", r.solver.rhs_evaluations},
           {"steps", r.solver.steps},
           {"wall_seconds", r.solver.wall_seconds}}}};
  if (!r.message.empty()) j["message"] = r.message;
  if (r.trajectory.estimation) {
    j["rmse"] = {{"v", r.rmse.v},
                 {"omega", r.rmse.omega},
                 {"x", r.rmse.x},
                 {"y", r.rmse.y},
                 {"theta", r.rmse.theta}};
    j["filter_switches"] = {{"velocity", r.velocity_switches}, {"pose", r.pose_switches}};
    j["metrics_perceived"] = ErrorMetricsJson(r.metrics_perceived);
  }
  return j;
}

void WriteRunDirectory(const std::string& dir, const SimConfig& config,
                       const SimulationResult& result) {
  WriteFileAtomically(dir + "/config.resolved.yaml", SimConfigToYaml(config));
  WriteFileAtomically(dir + "/trajectory.csv", TrajectoryCsv(result.trajectory));
  if (result.trajectory.estimation) {
    WriteFileAtomically(dir + "/velocity_log.csv", VelocityLogCsv(result.trajectory));
    WriteFileAtomically(dir + "/pose_log.csv", PoseLogCsv(result.trajectory));
  }
  WriteFileAtomically(dir + "/summary.json", SummaryJson(result).dump(2) + "\n");
}

}  // namespace biotrack
