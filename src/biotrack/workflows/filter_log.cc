#include "biotrack/workflows/filter_log.h"

#include <charconv>
#include <cmath>
#include <memory>

#include "biotrack/config/config_io.h"
#include "biotrack/config/estimation.h"
#include "biotrack/core/error.h"
#include "biotrack/io/csv.h"

namespace biotrack::workflows {

namespace {

const char* FilterName(FilterConfig::Type t) {
  using T = FilterConfig::Type;
  switch (t) {
    case T::kNone:
      return "none";
    case T::kKf:
      return "kf";
    case T::kSif:
      return "sif";
    case T::kAsif:
      return "asif";
    case T::kEkf:
      return "ekf";
    case T::kUkf:
      return "ukf";
    case T::kEsif:
      return "esif";
    case T::kAesif:
      return "aesif";
  }
  return "?";
}

}  // namespace

FilterLog ReadFilterLog(const std::string& path) {
  // One read: `t` strict, the measurement columns of both kinds gappy (empty or nan: no
  // reading); the header then decides the kind, and the inputs are checked by name below.
  const CsvTable table =
      ReadCsv(path, {"t"}, {"v_meas", "omega_meas", "x_meas", "y_meas", "theta_meas"});
  // var_v, var_omega, cov_v_omega: optional in a pose log, finite where present (below).
  const bool velocity = table.Find("tau_l") >= 0 || table.Find("v_meas") >= 0;
  const bool pose = table.Find("x_meas") >= 0;
  if (velocity == pose)
    throw InputError(
        path + ": " +
        (velocity ? std::string("has columns of both logs") : std::string("is neither log")) +
        ": expected a velocity log (t,tau_l,tau_r,v_meas,omega_meas) or a pose log "
        "(t,v,omega,x_meas,y_meas,theta_meas)");
  FilterLog log;
  log.kind = velocity ? NoiseModel::kVelocity : NoiseModel::kPose;
  log.source = path;
  const std::vector<std::string> cols = NoiseLogColumns(log.kind);
  std::string all;
  for (const auto& c : cols) all += (all.empty() ? "" : ",") + c;
  for (const std::string& c : cols)
    if (table.Find(c) < 0)
      throw InputError(path + ": missing column '" + c + "' (a " + NoiseModelName(log.kind) +
                       " log has " + all + ")");
  const int n = static_cast<int>(table.rows());
  if (n == 0) throw InputError(path + ": no data rows");
  log.t = table.Column("t", path);  // uniform: RunFilterOnLog checks it
  log.inputs.resize(n, 2);
  log.measurements.resize(n, log.dim());
  for (int j = 0; j < 2; ++j) {
    const std::string& name = cols[static_cast<size_t>(1 + j)];
    const std::vector<double>& c = table.Column(name, path);
    for (int k = 0; k < n; ++k) {
      const double x = c[static_cast<size_t>(k)];
      if (!std::isfinite(x))  // the reader keeps what is not a number as NaN
        throw InputError(path + ":" + std::to_string(table.lines[static_cast<size_t>(k)]) +
                         ": column '" + name +
                         "': expected a finite number (an input has no "
                         "gaps)");
      log.inputs(k, j) = x;
    }
  }
  for (int j = 0; j < log.dim(); ++j) {
    const std::vector<double>& c = table.Column(cols[static_cast<size_t>(3 + j)], path);
    for (int k = 0; k < n; ++k) log.measurements(k, j) = c[static_cast<size_t>(k)];
  }
  if (log.kind == NoiseModel::kPose) log.input_cov = ReadPoseInputCov(table, path);
  log.lines = table.lines;
  return log;
}

struct LogFilter::Impl {
  std::unique_ptr<Filter<2>> velocity;
  std::unique_ptr<Filter<3>> pose;
  Filter<2>::Snapshot velocity0;
  Filter<3>::Snapshot pose0;
};

LogFilter::LogFilter(const SimConfig& config, NoiseModel kind)
    : kind_(kind), dt_(config.simulation.sample_time), impl_(std::make_unique<Impl>()) {
  const bool velocity = kind == NoiseModel::kVelocity;
  const std::string key = velocity ? "estimation.velocity_filter" : "estimation.pose_filter";
  const FilterConfig& fc =
      velocity ? config.estimation.velocity_filter : config.estimation.pose_filter;
  if (!config.estimation.enabled || fc.type == FilterConfig::Type::kNone)
    throw InputError("the config has no " + std::string(NoiseModelName(kind)) + " filter (" + key +
                     ".type is none): set it, e.g. --set '" + key +
                     "={type: " + (velocity ? "kf" : "ekf") + "}'");
  type_ = FilterName(fc.type);
  takes_input_cov_ =
      !velocity && fc.input_uncertainty == FilterConfig::InputUncertainty::kVelocityFilter;
  const InitialStateConfig& x0 = config.initial_state;
  if (velocity) {
    impl_->velocity = MakeVelocityFilter(fc, config.noise.velocity, config.robot, dt_,
                                         config.faults, Eigen::Vector2d(x0.v, x0.omega));
    impl_->velocity0 = impl_->velocity->Save();
  } else {
    impl_->pose = MakePoseFilter(fc, config.noise.pose, dt_, config.faults,
                                 Eigen::Vector3d(x0.x, x0.y, x0.theta));
    impl_->pose0 = impl_->pose->Save();
  }
}

LogFilter::~LogFilter() = default;
LogFilter::LogFilter(LogFilter&&) noexcept = default;
LogFilter& LogFilter::operator=(LogFilter&&) noexcept = default;

namespace {
// One row: one period's prediction, then the update (or none for a row without a reading).
template <int N>
void StepFilter(Filter<N>& f, double t, double dt, const Eigen::Vector2d& u,
                const Eigen::VectorXd& z) {
  const Eigen::Matrix<double, N, 1> zn = z.head<N>();
  PredictAndCorrect<N>(f, u, t, dt, 1, std::isnan(z[0]) ? nullptr : &zn);
}
}  // namespace

void LogFilter::Step(double t, const Eigen::Vector2d& u, const Eigen::VectorXd& z,
                     const Eigen::Matrix2d* u_cov) {
  if (!std::isfinite(t) || !u.allFinite())
    throw InputError("the time and the input must be finite");
  if (z.size() != dim())
    throw InputError("expected " + std::to_string(dim()) + " measurements, found " +
                     std::to_string(z.size()));
  const long missing = z.array().isNaN().count();
  if (missing != 0 && missing != dim())
    throw InputError(std::to_string(missing) + " of the " + std::to_string(dim()) +
                     " measurements are nan; a row without a reading has none");
  if (missing == 0 && !z.allFinite()) throw InputError("a measurement is infinite");
  if (takes_input_cov_) {
    const Eigen::Matrix2d c = u_cov ? *u_cov : Eigen::Matrix2d::Zero();
    if (!IsInputCovariance(c))
      throw InputError(
          "the input covariance must be finite, symmetric and positive "
          "semidefinite");
    impl_->pose->SetInputCovariance(c);
  }
  if (impl_->velocity)
    StepFilter(*impl_->velocity, t, dt_, u, z);
  else
    StepFilter(*impl_->pose, t, dt_, u, z);
}

void LogFilter::Reset() {
  if (impl_->velocity) impl_->velocity->Restore(impl_->velocity0);
  if (impl_->pose) impl_->pose->Restore(impl_->pose0);
}

Eigen::VectorXd LogFilter::state() const {
  return impl_->velocity ? Eigen::VectorXd(impl_->velocity->state())
                         : Eigen::VectorXd(impl_->pose->state());
}
Eigen::MatrixXd LogFilter::covariance() const {
  return impl_->velocity ? Eigen::MatrixXd(impl_->velocity->covariance())
                         : Eigen::MatrixXd(impl_->pose->covariance());
}
bool LogFilter::switched() const {
  return impl_->velocity ? impl_->velocity->switched() : impl_->pose->switched();
}

FilterEstimates RunFilterOnLog(const SimConfig& config, const FilterLog& log) {
  LogFilter filter(config, log.kind);
  const int n = static_cast<int>(log.t.size());
  if (n == 0) throw InputError(log.source + ": no data rows");
  if (log.inputs.rows() != n || log.measurements.rows() != n || log.inputs.cols() != 2 ||
      log.measurements.cols() != log.dim())
    throw InputError(log.source + ": expected " + std::to_string(n) + " rows of 2 inputs and " +
                     std::to_string(log.dim()) + " measurements");
  auto where = [&](int k) {
    const size_t i = static_cast<size_t>(k);
    return log.source +
           (i < log.lines.size() && log.lines[i] > 0 ? ":" + std::to_string(log.lines[i])
                                                     : " row " + std::to_string(k)) +
           " (t = " + FormatNumber(log.t[i]) + ")";
  };
  const bool with_cov = filter.takes_input_cov();
  if (with_cov && log.input_cov.rows() != n)
    throw InputError(log.source +
                     ": the config's pose filter takes its input's uncertainty "
                     "(estimation.pose_filter.input_uncertainty: velocity_filter) and the log has "
                     "no var_v,var_omega,cov_v_omega columns (pose_log.csv of simulate has them); "
                     "add them or --set estimation.pose_filter.input_uncertainty=none");
  const double dt = filter.period();
  if (n > 1) {
    // The log's rows as the CSV reader's (their file lines, or 1..n for arrays): the same
    // uniform-step check as every log biotrack reads.
    CsvTable rows;
    rows.lines = log.lines;
    if (rows.lines.size() != log.t.size())
      for (int k = 0; k < n; ++k) rows.lines.push_back(k + 1);
    const double h = UniformStep(rows, log.t, log.source,
                                 " (a missed sample is a row with empty measurement cells)");
    if (std::abs(h - dt) > 1e-6 * dt)
      throw InputError(log.source + ": its period " + FormatNumber(h) +
                       " s is not simulation.sample_time = " + FormatNumber(dt) +
                       " s of the config (the filter's W and N are per sample of it): give the "
                       "config of the robot the log was recorded on, or --set "
                       "simulation.sample_time=" +
                       FormatNumber(h));
  }
  FilterEstimates out;
  out.kind = log.kind;
  out.t = log.t;
  out.filter = filter.type();
  const int d = log.dim();
  out.estimates.resize(n, d);
  out.variances.resize(n, d);
  out.switched.assign(static_cast<size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    const size_t i = static_cast<size_t>(k);
    const Eigen::VectorXd z = log.measurements.row(k).transpose();
    try {
      Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
      if (with_cov)
        c << log.input_cov(k, 0), log.input_cov(k, 2), log.input_cov(k, 2), log.input_cov(k, 1);
      filter.Step(log.t[i] - log.t.front(), log.inputs.row(k).transpose(), z,
                  with_cov ? &c : nullptr);
    } catch (const InputError& e) {
      throw InputError(where(k) + ": " + e.what());
    }
    out.dropouts += std::isnan(z[0]);
    out.estimates.row(k) = filter.state().transpose();
    out.variances.row(k) = filter.covariance().diagonal().transpose();
    out.switched[i] = filter.switched() ? 1 : 0;
    out.switches += filter.switched();
  }
  return out;
}

std::string EstimatesCsv(const FilterEstimates& e) {
  std::string s = e.kind == NoiseModel::kVelocity
                      ? "t,v_hat,omega_hat,var_v,var_omega,switched\n"
                      : "t,x_hat,y_hat,theta_hat,var_x,var_y,var_theta,switched\n";
  const int d = static_cast<int>(e.estimates.cols());
  s.reserve(e.t.size() * static_cast<size_t>(2 * d + 2) * 12);
  for (size_t k = 0; k < e.t.size(); ++k) {
    const int r = static_cast<int>(k);
    AppendCsvNumber(&s, e.t[k]);
    for (int j = 0; j < d; ++j) {
      s += ',';
      AppendCsvNumber(&s, e.estimates(r, j));
    }
    for (int j = 0; j < d; ++j) {
      s += ',';
      AppendCsvNumber(&s, e.variances(r, j));
    }
    s += e.switched[k] ? ",1\n" : ",0\n";
  }
  return s;
}

std::string FilterSummaryLine(const FilterEstimates& e) {
  return std::string(NoiseModelName(e.kind)) + " filter " + e.filter + " over " +
         std::to_string(e.t.size()) + " rows: " + std::to_string(e.dropouts) +
         " without a reading (predicted only), " + std::to_string(e.switches) + " switched";
}

}  // namespace biotrack::workflows
