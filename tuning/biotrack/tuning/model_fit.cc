// biotrack fit-model: maximum likelihood of the plant (mass, inertia, friction, bias) and the
// velocity noise through the scalar Kalman filter of each channel (see model_fit.h).

#include "biotrack/tuning/model_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <ceres/autodiff_first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <glog/logging.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"

namespace biotrack {

namespace {

constexpr int kChannelParams = 5;  // per channel: log g, b, d, log W, log N
using Vec5 = Eigen::Matrix<double, kChannelParams, 1>;
using Mat5 = Eigen::Matrix<double, kChannelParams, kChannelParams>;
constexpr double kLog2Pi = 1.8378770664093454836;

const char* const kParamNames[2][kChannelParams] = {
    {"robot.mass", "robot.viscous_friction[0] (b_v)", "robot.accel_bias[0] (d_v)",
     "noise.velocity.process_cov[0]", "noise.velocity.meas_cov[0]"},
    {"robot.inertia", "robot.viscous_friction[1] (b_w)", "robot.accel_bias[1] (d_w)",
     "noise.velocity.process_cov[1]", "noise.velocity.meas_cov[1]"}};
const char* const kChannel[2] = {"v", "omega"};

struct ChannelData {
  int n = 0;
  double dt = 0.0;
  std::vector<double> z, u;  // u[k] is held over [t_{k-1}, t_k]; u[0] unused
};

// Rows skip.. of the log, with the torques of `delay` rows earlier: u[k] is the torque of log
// row skip + k - delay (delay <= skip), held over [t_(k-1), t_k] of the kept rows.
ChannelData MakeChannel(const NoiseLog& log, int c, int delay = 0, int skip = 0) {
  ChannelData d;
  d.n = log.samples() - skip;
  d.dt = log.sample_time;
  d.z.resize(d.n);
  d.u.resize(d.n);
  for (int k = 0; k < d.n; ++k) {
    d.z[k] = log.measurements(skip + k, c);
    const int row = skip + k - delay;
    const double tl = log.inputs(row, 0), tr = log.inputs(row, 1);
    d.u[k] = c == 0 ? tl + tr : tr - tl;
  }
  return d;
}

/// Input gain of the channel: g = 1 / (m r) or l / (I r) from the mass or inertia, and back.
double GainFromRobot(const RobotParams& r, int c) {
  return c == 0 ? 1.0 / (r.mass * r.wheel_radius) : r.half_track / (r.inertia * r.wheel_radius);
}
double MassOrInertiaFromGain(const RobotParams& r, int c, double g) {
  return c == 0 ? 1.0 / (g * r.wheel_radius) : r.half_track / (g * r.wheel_radius);
}

struct NoChannelVisit {
  void operator()(int, double, double) const {}
};

/// -log L of one channel through its scalar Kalman filter; visit(k, x_k^-, S_k) on doubles.
template <typename T, typename Visitor>
T ChannelNll(const ChannelData& data, const T* th, Visitor&& visit) {
  using std::exp;
  using std::log;
  const T g = exp(th[0]), b = th[1], d = th[2], w = exp(th[3]), nm = exp(th[4]);
  T a, c;
  HoldCoefficients(b, data.dt, &a, &c);
  const T cg = c * g, cd = c * d, a2 = a * a;
  T x(data.z[0]), p = nm;
  T inv_s(0.0), gain(0.0), half_log_s(0.0);
  T nll(0.0);
  bool steady = false;
  for (int k = 1; k < data.n; ++k) {
    const T xm = a * x + cg * data.u[k] + cd;
    if (!steady) {
      const T pm = a2 * p + w;
      const T s = pm + nm;
      if (!(Value(s) > 0.0) || !std::isfinite(Value(s)))
        return T(std::numeric_limits<double>::quiet_NaN());
      inv_s = T(1.0) / s;
      gain = pm * inv_s;
      half_log_s = T(0.5) * log(s);
      const T p_new = pm * nm * inv_s;
      // The filter is time invariant: once P has converged (to rounding) the gain is constant.
      steady = k > 2 && std::abs(Value(p_new) - Value(p)) <= 1e-15 * std::abs(Value(p));
      p = p_new;
    }
    const T e = data.z[k] - xm;
    if constexpr (std::is_same_v<T, double>) visit(k, xm, 1.0 / inv_s);
    nll += half_log_s + T(0.5) * e * e * inv_s;
    x = xm + gain * e;
  }
  return nll + T(0.5 * kLog2Pi * (data.n - 1));
}

/// The cost Ceres minimises: -log L at theta = theta0 + T phi.
struct ChannelCost {
  const ChannelData* data = nullptr;
  Vec5 th0 = Vec5::Zero();
  Mat5 tr = Mat5::Identity();
  template <typename J>
  bool operator()(const J* phi, J* cost) const {
    J th[kChannelParams];
    for (int i = 0; i < kChannelParams; ++i) {
      th[i] = J(th0[i]);
      for (int j = 0; j < kChannelParams; ++j) th[i] += tr(i, j) * phi[j];
    }
    const J nll = ChannelNll(*data, th, NoChannelVisit{});
    if (!std::isfinite(Value(nll))) return false;
    *cost = nll;
    return true;
  }
};
using CostFn = ceres::AutoDiffFirstOrderFunction<ChannelCost, kChannelParams>;

/// Hessian of the cost in phi by central differences of the exact gradient at phi, step h.
bool Hessian(const CostFn& fn, const Vec5& phi, const Vec5& step, Mat5* h) {
  for (int j = 0; j < kChannelParams; ++j) {
    Vec5 p = phi, m = phi;
    p[j] += step[j];
    m[j] -= step[j];
    double cp, cm;
    Vec5 gp, gm;
    if (!fn.Evaluate(p.data(), &cp, gp.data()) || !fn.Evaluate(m.data(), &cm, gm.data()))
      return false;
    h->col(j) = (gp - gm) / (2.0 * step[j]);
  }
  *h = (0.5 * (*h + h->transpose())).eval();
  return h->allFinite();
}

double Nll(const ChannelData& d, const Vec5& th) {
  return ChannelNll(d, th.data(), NoChannelVisit{});
}

/// A starting point from the log alone: per channel, instrumental variables for
/// z_k = alpha z_{k-1} + beta u_k + gamma + (w_k + n_k - alpha n_{k-1}), instruments
/// (z_{k-2}, u_{k-1}, 1), which are uncorrelated with that error even in closed loop (u_{k-1}
/// depends on measurements up to k-2 at most); W and N from the residual's moments
/// var = W + (1 + alpha^2) N, lag-1 covariance = -alpha N.
bool MomentStart(const ChannelData& d, Vec5* th) {
  const int m = d.n - 2;
  Eigen::MatrixXd x(m, 3), zi(m, 3);
  Eigen::VectorXd y(m);
  for (int i = 0; i < m; ++i) {
    const int k = i + 2;
    x.row(i) << d.z[k - 1], d.u[k], 1.0;
    zi.row(i) << d.z[k - 2], d.u[k - 1], 1.0;
    y[i] = d.z[k];
  }
  const Eigen::Matrix3d a = zi.transpose() * x;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (!lu.isInvertible()) return false;
  const Eigen::Vector3d coef = lu.solve(zi.transpose() * y);
  double alpha = coef[0];
  if (!(alpha > 0.0 && alpha <= 1.0 + 1e-9) || !std::isfinite(alpha)) return false;
  alpha = std::min(alpha, 1.0);
  const double b = -std::log(alpha) / d.dt;
  double a_unused, c;
  HoldCoefficients(b, d.dt, &a_unused, &c);
  const double g = coef[1] / c;
  if (!(g > 0.0) || !std::isfinite(g)) return false;
  const Eigen::VectorXd r = y - x * coef;
  const double mean = r.mean();
  const Eigen::VectorXd rc = r.array() - mean;
  const double c0 = rc.squaredNorm() / m;
  const double c1 = rc.head(m - 1).dot(rc.tail(m - 1)) / (m - 1);
  const double nm = std::max(-c1 / alpha, 0.01 * c0);
  const double w = std::max(c0 - (1.0 + alpha * alpha) * nm, 0.01 * c0);
  *th << std::log(g), b, coef[2] / c, std::log(w), std::log(nm);
  return th->allFinite();
}

struct ChannelFit {
  Vec5 th = Vec5::Zero();
  Mat5 cov = Mat5::Zero();  // of theta
  double nll = 0.0;
  bool converged = false;
  int iterations = 0;
  std::string message;
  double worst_conditioning = 1.0;
  int worst = 0;
  /// Variances (3: W, 4: N) the information does not determine (no such noise in the log):
  /// kept at their value at the optimum, without a standard error; the others' standard errors
  /// are those with these held there.
  bool dropped[kChannelParams] = {false, false, false, false, false};
  std::string dropped_why[kChannelParams];
};

std::string Sig3(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

[[noreturn]] void Unidentifiable(const std::string& source, int c, int i, const std::string& why) {
  throw InputError(source + ": " + kParamNames[c][i] +
                   " is not identifiable from this log: " + why +
                   "; a log for fit-model needs torques that excite both channels (tau_l + "
                   "tau_r and tau_r - tau_l each changing often, e.g. independent steps or "
                   "chirps, long enough for the velocity to respond)");
}

ChannelFit FitChannel(const ChannelData& d, int c, const Vec5& config_start,
                      const ModelFitOptions& o) {
  ChannelFit f;
  // The starting point: the config's values or the log's moments, whichever is more likely.
  Vec5 th0 = config_start;
  double best = Nll(d, th0);
  Vec5 moment;
  if (MomentStart(d, &moment)) {
    const double nm = Nll(d, moment);
    if (std::isfinite(nm) && (!std::isfinite(best) || nm < best)) {
      th0 = moment;
      best = nm;
    }
  }
  if (!std::isfinite(best))
    throw InputError(o.source + ": channel " + kChannel[c] +
                     ": the likelihood is not finite at the starting point (check the config's "
                     "robot and the log's units)");
  // Whitening: theta = theta0 + T phi with T = V |Lambda|^-1/2 from the information at the
  // start, so phi is in standard errors and BFGS starts with the right scale.
  double urms = 0.0;
  for (int k = 1; k < d.n; ++k) urms += d.u[k] * d.u[k];
  urms = std::sqrt(urms / (d.n - 1));
  const double dscale = std::max(std::abs(th0[2]), std::exp(th0[0]) * urms);
  ChannelCost cost;
  cost.data = &d;
  cost.th0 = th0;
  Mat5 h0;
  Vec5 step0;
  step0 << 1e-5, 1e-5, 1e-5 * dscale, 1e-5, 1e-5;
  {
    const CostFn raw(new ChannelCost(cost));
    if (!Hessian(raw, Vec5::Zero(), step0, &h0))
      throw InputError(o.source + ": channel " + kChannel[c] +
                       ": the likelihood could not be evaluated near the starting point");
  }
  for (int i = 0; i < kChannelParams; ++i)
    if (!(std::abs(h0(i, i)) > 0.0))
      Unidentifiable(o.source, c, i, "the likelihood does not depend on it at all");
  const Eigen::SelfAdjointEigenSolver<Mat5> eig(h0);
  const Vec5 lam = eig.eigenvalues().cwiseAbs();
  const double floor = 1e-12 * lam.maxCoeff();
  Vec5 scale;
  for (int i = 0; i < kChannelParams; ++i) scale[i] = 1.0 / std::sqrt(std::max(lam[i], floor));
  cost.tr = eig.eigenvectors() * scale.asDiagonal();

  ceres::GradientProblem problem(new CostFn(new ChannelCost(cost)));
  ceres::GradientProblemSolver::Options so;
  so.line_search_direction_type = ceres::BFGS;
  so.max_num_iterations = o.max_iterations;
  // phi is in standard errors: a gradient of 1e-7 is 1e-7 of a standard error from the optimum.
  so.gradient_tolerance = 1e-7;
  so.function_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  // As in fit-noise: Ceres' own warnings (a cost that is not finite at a trial point) would
  // reach the terminal, -q or not; the fit reports its outcome in its result.
  FLAGS_minloglevel = std::max(FLAGS_minloglevel, 3);
  Vec5 phi = Vec5::Zero();
  ceres::Solve(so, problem, phi.data(), &summary);
  f.iterations = static_cast<int>(summary.iterations.size());
  f.message = summary.BriefReport();
  const double g_max =
      summary.iterations.empty() ? INFINITY : summary.iterations.back().gradient_max_norm;
  // Accept a line search that stops for lack of progress when the gradient is below 1e-3 of
  // a standard error (the per-unit curvature in phi is about 1).
  f.converged = summary.termination_type == ceres::CONVERGENCE ||
                (summary.termination_type != ceres::USER_FAILURE && g_max < 1e-3);
  f.th = th0 + cost.tr * phi;
  f.nll = Nll(d, f.th);

  // Observed information at the optimum, in phi (steps of 1e-4 standard errors: truncation of
  // order 1e-8 relative, rounding negligible), then cov(theta) = T H_phi^-1 T'.
  const CostFn fn(new ChannelCost(cost));
  Mat5 hphi;
  if (!Hessian(fn, phi, Vec5::Constant(1e-4), &hphi))
    throw InputError(o.source + ": channel " + kChannel[c] +
                     ": the likelihood could not be evaluated near the optimum");
  // Conditioning per parameter, in theta (scale-invariant): r_i = 1 / (H_ii (H^-1)_ii).
  const Mat5 tinv = scale.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  const Mat5 hth = tinv.transpose() * hphi * tinv;
  const Vec5 dh = hth.diagonal();
  // A variance the log shows none of (no process noise) is held at its value at the optimum,
  // where the likelihood is flat in it, and named; any other parameter that is not determined
  // makes the channel unidentifiable.
  auto drop_variance = [&](int i, const std::string& why) {
    if (i != 3 && i != 4) return false;
    f.dropped[i] = true;
    f.dropped_why[i] = why;
    return true;
  };
  for (int i = 0; i < kChannelParams; ++i)
    if (!(dh[i] > 0.0) && !drop_variance(i, "its information at the optimum is not positive"))
      Unidentifiable(o.source, c, i, "its information at the optimum is not positive");
  for (;;) {
    std::vector<int> keep;
    for (int i = 0; i < kChannelParams; ++i)
      if (!f.dropped[i]) keep.push_back(i);
    const int m = static_cast<int>(keep.size());
    const Eigen::MatrixXd hk = hth(keep, keep);
    const Eigen::VectorXd sd = hk.diagonal().cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd corr = sd.asDiagonal() * hk * sd.asDiagonal();  // unit diagonal
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ceig(corr);
    if (ceig.eigenvalues()[0] <= 1e-10 * ceig.eigenvalues()[m - 1]) {
      int j;
      ceig.eigenvectors().col(0).cwiseAbs().maxCoeff(&j);
      const std::string why =
          "the information matrix is singular along it (condition number " +
          FormatNumber(ceig.eigenvalues()[m - 1] / std::max(ceig.eigenvalues()[0], 1e-300)) + ")";
      if (drop_variance(keep[j], why)) continue;
      Unidentifiable(o.source, c, keep[j], why);
    }
    const Eigen::MatrixXd cinv = corr.inverse();
    f.worst_conditioning = 1.0;
    int worst = 0;
    for (int i = 0; i < m; ++i) {
      const double r = 1.0 / cinv(i, i);
      if (r < f.worst_conditioning) {
        f.worst_conditioning = r;
        worst = i;
      }
    }
    f.worst = keep[worst];
    // A parameter whose information is almost all shared with the others (a variance
    // inflation above 1e6): the log cannot tell it from a combination of them.
    if (f.worst_conditioning < 1e-6) {
      int j = 0;
      double cmax = -1.0;
      for (int k = 0; k < m; ++k) {
        if (k == worst) continue;
        const double cc = std::abs(cinv(worst, k)) / std::sqrt(cinv(worst, worst) * cinv(k, k));
        if (cc > cmax) {
          cmax = cc;
          j = k;
        }
      }
      const std::string why = "only " + FormatNumber(f.worst_conditioning) +
                              " of its information is not shared with the other parameters "
                              "(most correlated with " +
                              kParamNames[c][keep[j]] + ", correlation " + FormatNumber(cmax) + ")";
      if (drop_variance(f.worst, why)) continue;
      Unidentifiable(o.source, c, f.worst, why);
    }
    const Eigen::MatrixXd ck = sd.asDiagonal() * cinv * sd.asDiagonal();
    f.cov = Mat5::Constant(std::nan(""));
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) f.cov(keep[i], keep[j]) = ck(i, j);
    // Mass, inertia and the variances are positive: a relative standard error (= the standard
    // error of their log) above kMaxRelativeStderr means the log does not pin them down.
    bool again = false;
    for (int i : {0, 3, 4}) {
      if (f.dropped[i]) continue;
      const double rel = std::sqrt(f.cov(i, i));
      if (!(rel > kMaxRelativeStderr)) continue;
      const std::string why = "its relative standard error is " + Sig3(100.0 * rel) +
                              " % (at most " + FormatNumber(100.0 * kMaxRelativeStderr) +
                              " % accepted)";
      if (!drop_variance(i, why)) Unidentifiable(o.source, c, i, why);
      again = true;
      break;
    }
    if (!again) break;
  }
  return f;
}

}  // namespace

std::string ModelFitOptions::Validate() const {
  auto num = [](double x) { return FormatNumber(x); };
  if (max_iterations < 1)
    return "max_iterations = " + std::to_string(max_iterations) + ": must be >= 1";
  const struct {
    const char* name;
    double value;
  } positive[] = {{"robot.mass", robot.mass},
                  {"robot.inertia", robot.inertia},
                  {"robot.half_track", robot.half_track},
                  {"robot.wheel_radius", robot.wheel_radius}};
  for (const auto& p : positive)
    if (!(p.value > 0.0 && std::isfinite(p.value)))
      return std::string(p.name) + " = " + num(p.value) + ": must be finite and > 0";
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(robot.viscous_friction[i]))
      return "robot.viscous_friction[" + std::to_string(i) +
             "] = " + num(robot.viscous_friction[i]) + ": must be finite";
    if (!std::isfinite(robot.accel_bias[i]))
      return "robot.accel_bias[" + std::to_string(i) + "] = " + num(robot.accel_bias[i]) +
             ": must be finite";
    if (!std::isfinite(process_cov[i]) || !std::isfinite(meas_cov[i]))
      return "noise.velocity: covariances must be finite";
  }
  return "";
}

double ModelChannelNegLogLikelihood(const NoiseLog& log, const RobotParams& robot, int channel,
                                    double gain, double friction, double bias, double process_var,
                                    double meas_var) {
  (void)robot;
  const ChannelData d = MakeChannel(log, channel);
  Vec5 th;
  th << std::log(gain), friction, bias, std::log(process_var), std::log(meas_var);
  return Nll(d, th);
}

double RegularizedGammaQ(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0)) return std::nan("");
  if (x == 0.0) return 1.0;
  const double lg = std::lgamma(a);
  if (x < a + 1.0) {
    // Series for P(a, x) = x^a e^-x / Gamma(a + 1) sum_n x^n / ((a + 1)...(a + n)).
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < 1e-16 * std::abs(sum)) break;
    }
    return std::max(0.0, 1.0 - sum * std::exp(-x + a * std::log(x) - lg));
  }
  // Continued fraction for Q(a, x) (modified Lentz).
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, cc = 1.0 / kTiny, dd = 1.0 / b, h = dd;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    dd = an * dd + b;
    if (std::abs(dd) < kTiny) dd = kTiny;
    cc = b + an / cc;
    if (std::abs(cc) < kTiny) cc = kTiny;
    dd = 1.0 / dd;
    const double del = dd * cc;
    h *= del;
    if (std::abs(del - 1.0) < 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - lg) * h;
}

WhitenessTest LjungBox(const std::vector<double>& x, int lags) {
  WhitenessTest t;
  const int n = static_cast<int>(x.size());
  lags = std::min(lags, n - 1);
  if (lags < 1) return t;
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= n;
  double c0 = 0.0;
  for (double v : x) c0 += (v - mean) * (v - mean);
  t.lags = lags;
  t.dof = lags;
  if (!(c0 > 0.0)) return t;
  for (int j = 1; j <= lags; ++j) {
    double cj = 0.0;
    for (int k = j; k < n; ++k) cj += (x[k] - mean) * (x[k - j] - mean);
    const double rho = cj / c0;
    t.max_abs_autocorrelation = std::max(t.max_abs_autocorrelation, std::abs(rho));
    t.statistic += rho * rho / (n - j);
  }
  t.statistic *= static_cast<double>(n) * (n + 2);
  t.p_value = RegularizedGammaQ(0.5 * t.dof, 0.5 * t.statistic);
  return t;
}

namespace {

// The fit at one input delay, scoring rows skip.. of the log. A channel the log does not
// identify is left out (named in `unidentified`); InputError only when neither channel is.
ModelFitResult FitModelAt(const NoiseLog& log, const ModelFitOptions& o, int delay, int skip) {
  const auto start = std::chrono::steady_clock::now();
  ModelFitResult r;
  r.samples = log.samples() - skip;
  r.skipped_rows = skip;
  r.input_delay = delay;
  r.sample_time = log.sample_time;
  r.robot = o.robot;
  r.measured = log.measurements.bottomRows(r.samples);
  r.predicted = Eigen::MatrixXd::Constant(r.samples, 2, std::nan(""));
  r.predicted_sd = Eigen::MatrixXd::Constant(r.samples, 2, std::nan(""));
  r.converged = true;
  static const char* const kInput[2] = {"tau_l + tau_r", "tau_r - tau_l"};
  std::string failures;
  for (int c = 0; c < 2; ++c) {
    const ChannelData d = MakeChannel(log, c, delay, skip);
    ChannelFit f;
    try {
      // An input that never changes cannot separate the gain from the bias.
      bool varies = false;
      for (int k = 2; k < d.n && !varies; ++k) varies = d.u[k] != d.u[1];
      if (!varies)
        Unidentifiable(o.source, c, 0,
                       std::string("the ") + (c ? "differential" : "total") + " torque " +
                           kInput[c] + " is " + FormatNumber(d.u[1]) +
                           " on every row, so its effect cannot be told from the bias " +
                           kParamNames[c][2]);
      Vec5 start_th;
      const double w0 = o.process_cov[c] > 0.0 ? o.process_cov[c] : 1e-4;
      const double n0 = o.meas_cov[c] > 0.0 ? o.meas_cov[c] : 1e-4;
      start_th << std::log(GainFromRobot(o.robot, c)), o.robot.viscous_friction[c],
          o.robot.accel_bias[c], std::log(w0), std::log(n0);
      f = FitChannel(d, c, start_th, o);
    } catch (const InputError& e) {
      r.channel_identified[c] = false;
      r.channel_why[c] = e.what();
      failures += std::string(failures.empty() ? "" : "; ") + e.what();
      for (int i = 0; i < kChannelParams; ++i)
        r.unidentified.push_back(std::string(kParamNames[c][i]) + ": channel " + kChannel[c] +
                                 " is not identified (" + e.what() + ")");
      r.channel_log_likelihood[c] = 0.0;
      continue;
    }
    r.converged = r.converged && f.converged;
    r.iterations += f.iterations;
    r.message += std::string(r.message.empty() ? "" : "; ") + kChannel[c] + ": " + f.message;
    const double g = std::exp(f.th[0]);
    const double mi = MassOrInertiaFromGain(o.robot, c, g);
    const double mi_se = mi * std::sqrt(f.cov(0, 0));  // d(1/g)/d(log g) = -1/g
    if (c == 0) {
      r.robot.mass = mi;
      r.mass_stderr = mi_se;
    } else {
      r.robot.inertia = mi;
      r.inertia_stderr = mi_se;
    }
    r.friction[c] = f.th[1];
    r.friction_stderr[c] = std::sqrt(f.cov(1, 1));
    r.bias[c] = f.th[2];
    r.bias_stderr[c] = std::sqrt(f.cov(2, 2));
    r.process_cov[c] = std::exp(f.th[3]);
    r.process_cov_stderr[c] = r.process_cov[c] * std::sqrt(f.cov(3, 3));
    r.meas_cov[c] = std::exp(f.th[4]);
    r.meas_cov_stderr[c] = r.meas_cov[c] * std::sqrt(f.cov(4, 4));
    for (int i : {3, 4})
      if (f.dropped[i]) {
        r.unidentified.push_back(std::string(kParamNames[c][i]) + ": " + f.dropped_why[i] +
                                 "; held at its value at the optimum, " +
                                 FormatNumber(std::exp(f.th[i])) +
                                 " (the log shows no such noise)");
      }
    r.channel_log_likelihood[c] = -f.nll;
    r.worst_conditioning[c] = f.worst_conditioning;
    r.worst_conditioned[c] = kParamNames[c][f.worst];
    // Predictions and standardised innovations at the estimate.
    std::vector<double> innov;
    innov.reserve(d.n);
    r.predicted(0, c) = d.z[0];
    r.predicted_sd(0, c) = std::sqrt(r.meas_cov[c]);
    ChannelNll(d, f.th.data(), [&](int k, double xm, double sv) {
      r.predicted(k, c) = xm;
      r.predicted_sd(k, c) = std::sqrt(sv);
      innov.push_back((d.z[k] - xm) / std::sqrt(sv));
    });
    r.whiteness[c] = LjungBox(innov, 20);
  }
  if (!r.channel_identified[0] && !r.channel_identified[1])
    throw InputError(failures + " (nothing in this log is identifiable)");
  r.log_likelihood = r.channel_log_likelihood[0] + r.channel_log_likelihood[1];
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace

ModelFitResult FitModel(const NoiseLog& log, const ModelFitOptions& o) {
  const std::string invalid = o.Validate();
  if (!invalid.empty()) throw InputError("fit-model options: " + invalid);
  BIOTRACK_CHECK(log.model == NoiseModel::kVelocity && log.measurements.cols() == 2 &&
                 log.inputs.cols() == 2 && log.inputs.rows() == log.measurements.rows());
  constexpr int kMinSamples = 20 * 2 * kChannelParams;  // 20 per fitted number, as fit-noise
  const int skipped = std::max(kMaxInputDelay, o.input_delay);  // the rows a fit leaves out
  if (log.samples() < kMinSamples + skipped)
    throw InputError(o.source + ": too few samples for fit-model: expected at least " +
                     std::to_string(kMinSamples + skipped) + " data rows" +
                     (o.input_delay > kMaxInputDelay
                          ? " (at --input-delay " + std::to_string(o.input_delay) + ")"
                          : std::string()) +
                     ", found " + std::to_string(log.samples()));
  if (o.input_delay >= 0) {
    ModelFitResult r = FitModelAt(log, o, o.input_delay, o.input_delay);
    r.input_delay_pinned = true;
    return r;
  }
  // The delay from the data: every candidate scores the same rows (those after the largest
  // delay), and the most likely wins. One that wins at the largest candidate may be beyond it
  // (a longer pipeline): the search widens, 3, 6, 12, 24, 48, over the candidates from that
  // edge on (each round scoring the rows after its own largest), until one wins inside.
  const auto start = std::chrono::steady_clock::now();
  // One round of the search: the candidates lo..hi, each scored over the rows after hi.
  struct Round {
    int lo = 0, hi = 0, best = -1;
    std::vector<ModelFitResult> fits;
    std::vector<double> ll;
  };
  std::string first_error;
  Round round{0, kMaxInputDelay, -1, {}, {}}, previous;
  while (true) {
    std::vector<ModelFitResult>& fits = round.fits;
    std::vector<double>& ll = round.ll;
    fits.assign(static_cast<size_t>(round.hi + 1), ModelFitResult{});
    ll.assign(static_cast<size_t>(round.hi + 1), std::nan(""));
    for (int delay = round.lo; delay <= round.hi; ++delay) {
      try {
        fits[delay] = FitModelAt(log, o, delay, round.hi);
        // Likelihoods compare only over the same channels: a candidate that loses a channel the
        // documented pairing fits is not comparable (it is marked NaN below unless it wins).
        ll[delay] = fits[delay].log_likelihood;
      } catch (const InputError& e) {
        if (first_error.empty()) first_error = e.what();
      }
    }
    int& best = round.best;
    for (int d = round.lo; d <= round.hi; ++d) {
      if (!std::isfinite(ll[d])) continue;
      if (best < 0) {
        best = d;
        continue;
      }
      const bool more_channels =
          fits[d].channel_identified[0] + fits[d].channel_identified[1] >
          fits[best].channel_identified[0] + fits[best].channel_identified[1];
      const bool same_channels = fits[d].channel_identified == fits[best].channel_identified;
      if (more_channels || (same_channels && ll[d] > ll[best])) best = d;
    }
    if (best < 0 && !previous.fits.empty()) {
      // Every candidate of a widened round failed: the previous round's result stands.
      round = std::move(previous);
      break;
    }
    // Widen only where the largest candidate wins clearly: one within
    // kDelayUndecidedLogLikelihood of a smaller one is undecided, and said so below.
    double runner_up = -std::numeric_limits<double>::infinity();
    for (int d = round.lo; d < round.hi; ++d)
      if (std::isfinite(ll[d])) runner_up = std::max(runner_up, ll[d]);
    const int next = std::min(2 * round.hi, kLongestInputDelay);
    if (best != round.hi || ll[round.hi] - runner_up <= kDelayUndecidedLogLikelihood ||
        round.hi >= kLongestInputDelay || log.samples() < kMinSamples + next)
      break;
    previous = round;
    round = Round{round.hi, next, -1, {}, {}};
  }
  const int best = round.best, lo = round.lo, hi = round.hi;
  const std::vector<ModelFitResult>& fits = round.fits;
  const std::vector<double>& ll = round.ll;
  if (best < 0) throw InputError(first_error);
  ModelFitResult r = fits[best];
  // The candidates of the last round; those below it (compared over fewer rows) are NaN.
  r.input_delay_log_likelihood.assign(static_cast<size_t>(hi + 1), std::nan(""));
  for (int d = lo; d <= hi; ++d)
    if (std::isfinite(ll[d]) && fits[d].channel_identified == r.channel_identified)
      r.input_delay_log_likelihood[d] = ll[d];
  for (int d = lo; d <= hi; ++d)
    if (d != best && r.input_delay_log_likelihood[d] >= ll[best] - kDelayUndecidedLogLikelihood)
      r.input_delay_rivals.push_back(d);
  // The widest search still prefers its largest candidate, clearly (else the rivals say it).
  if (best == hi && hi >= kLongestInputDelay) r.input_delay_at_edge = true;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

namespace {
std::string Pair(double a, double b) {
  return "[" + FormatNumber(a) + ", " + FormatNumber(b) + "]";
}
std::string Pair(const std::array<double, 2>& a) { return Pair(a[0], a[1]); }
}  // namespace

std::string ModelFitToYaml(const ModelFitResult& r, const std::string& log_path) {
  std::ostringstream y;
  const bool v_ok = r.channel_identified[0], w_ok = r.channel_identified[1];
  const bool both = v_ok && w_ok;
  y << "# biotrack fit-model " << log_path << ": maximum likelihood through the velocity Kalman "
    << "filter, " << r.samples << " samples at dt = " << FormatNumber(r.sample_time) << " s\n";
  if (r.input_delay != 0)
    y << "# input delay " << r.input_delay << " samples: the torque held over [t_(k-1), t_k] is "
      << "row k - " << r.input_delay << "'s (the documented pairing is 0; see fit.input_delay)\n";
  y << "# ready to paste as the controller's model: the dynamic law compensates the friction and\n"
       "# the bias, and the velocity filter predicts with them\n";
  if (!both)
    y << "# partial fit: channel " << (v_ok ? "omega" : "v")
      << " is not identified (fit.unidentified); its parameters are left out here and the "
         "identified channel's friction, bias and noise are in `partial:`\n";
  y << "robot: {";
  if (v_ok) y << "mass: " << FormatNumber(r.robot.mass) << ", ";
  if (w_ok) y << "inertia: " << FormatNumber(r.robot.inertia) << ", ";
  y << "half_track: " << FormatNumber(r.robot.half_track)
    << ", wheel_radius: " << FormatNumber(r.robot.wheel_radius)
    << ", torque_limit: " << FormatNumber(r.robot.torque_limit);
  if (both) y << ", viscous_friction: " << Pair(r.friction) << ", accel_bias: " << Pair(r.bias);
  y << "}\n";
  if (both)
    y << "noise: {velocity: {process_cov: " << Pair(r.process_cov)
      << ", meas_cov: " << Pair(r.meas_cov) << "}}\n";
  else {
    const int c = v_ok ? 0 : 1;
    const std::string i = "[" + std::to_string(c) + "]";
    y << "partial: {\"robot.viscous_friction" << i << "\": " << FormatNumber(r.friction[c])
      << ", \"robot.accel_bias" << i << "\": " << FormatNumber(r.bias[c])
      << ", \"noise.velocity.process_cov" << i << "\": " << FormatNumber(r.process_cov[c])
      << ", \"noise.velocity.meas_cov" << i << "\": " << FormatNumber(r.meas_cov[c]) << "}\n";
  }
  y << "standard_errors:\n";
  if (v_ok) y << "  robot.mass: " << FormatNumber(r.mass_stderr) << "\n";
  if (w_ok) y << "  robot.inertia: " << FormatNumber(r.inertia_stderr) << "\n";
  auto se_pair = [&](const char* key, const std::array<double, 2>& v) {
    if (both) {
      y << "  " << key << ": " << Pair(v) << "\n";
    } else {
      const int c = v_ok ? 0 : 1;
      y << "  \"" << key << "[" << c << "]\": " << FormatNumber(v[static_cast<size_t>(c)]) << "\n";
    }
  };
  se_pair("robot.viscous_friction", r.friction_stderr);
  se_pair("robot.accel_bias", r.bias_stderr);
  se_pair("noise.velocity.process_cov", r.process_cov_stderr);
  se_pair("noise.velocity.meas_cov", r.meas_cov_stderr);
  y << "# The identified uncertainty (estimate, standard error), for a campaign or robust tuning\n";
  y << "campaign:\n";
  y << "  vary:\n";
  if (v_ok) y << "    plant.mass: {normal: " << Pair(r.robot.mass, r.mass_stderr) << "}\n";
  if (w_ok) y << "    plant.inertia: {normal: " << Pair(r.robot.inertia, r.inertia_stderr) << "}\n";
  if (both) {
    y << "    plant.viscous_friction: {normal: [" << Pair(r.friction) << ", "
      << Pair(r.friction_stderr) << "]}\n";
    y << "    plant.accel_bias: {normal: [" << Pair(r.bias) << ", " << Pair(r.bias_stderr)
      << "]}\n";
  }
  y << "fit:\n";
  y << "  samples: " << r.samples << "\n";
  y << "  skipped_rows: " << r.skipped_rows << "\n";
  y << "  sample_time: " << FormatNumber(r.sample_time) << "\n";
  y << "  log_likelihood: " << FormatNumber(r.log_likelihood) << "\n";
  y << "  converged: " << (r.converged ? "true" : "false") << "\n";
  y << "  iterations: " << r.iterations << "\n";
  y << "  seconds: " << FormatNumber(r.seconds) << "\n";
  y << "  # whole samples between a torque's row and the interval it is held over (0: the "
       "documented pairing, row k held over [t_(k-1), t_k]; 1: rows pair a torque with the "
       "measurement read before it)\n";
  y << "  input_delay: " << r.input_delay << "\n";
  y << "  input_delay_documented: 0\n";
  y << "  input_delay_found: " << (r.input_delay_pinned ? "false" : "true") << "\n";
  y << "  # delays the log barely tells from the fitted one (log-likelihood within "
    << FormatNumber(kDelayUndecidedLogLikelihood) << ")\n";
  y << "  input_delay_rivals: [";
  for (size_t i = 0; i < r.input_delay_rivals.size(); ++i)
    y << (i ? ", " : "") << r.input_delay_rivals[i];
  y << "]\n";
  if (!r.input_delay_log_likelihood.empty()) {
    y << "  input_delay_log_likelihood: [";
    for (size_t d = 0; d < r.input_delay_log_likelihood.size(); ++d)
      y << (d ? ", " : "") << FormatNumber(r.input_delay_log_likelihood[d]);
    y << "]  # per delay 0.." << r.input_delay_log_likelihood.size() - 1
      << ", over the same rows; .nan: not compared (another round of the search)\n";
  }
  y << "  unidentified: [";
  for (size_t i = 0; i < r.unidentified.size(); ++i) {
    std::string e = r.unidentified[i];
    std::string q;
    for (char ch : e)
      q += ch == '"' ? std::string("\\\"") : ch == '\\' ? std::string("\\\\") : std::string(1, ch);
    y << (i ? ", " : "") << "\"" << q << "\"";
  }
  y << "]\n";
  y << "  # Ljung-Box test of the standardised innovations (white at the 5 % level when "
       "p_value > 0.05)\n";
  y << "  whiteness:\n";
  static const char* const kName[2] = {"v", "omega"};
  for (int c = 0; c < 2; ++c) {
    const WhitenessTest& w = r.whiteness[c];
    if (!r.channel_identified[c]) {
      y << "    " << kName[c] << ": {fitted: false}\n";
      continue;
    }
    y << "    " << kName[c] << ": {lags: " << w.lags << ", statistic: " << FormatNumber(w.statistic)
      << ", dof: " << w.dof << ", p_value: " << FormatNumber(w.p_value)
      << ", max_abs_autocorrelation: " << FormatNumber(w.max_abs_autocorrelation)
      << ", white: " << (w.p_value > 0.05 ? "true" : "false") << "}\n";
  }
  y << "  # per channel, the smallest share of a parameter's information not shared with the "
       "others (1 = orthogonal)\n";
  y << "  conditioning:\n";
  for (int c = 0; c < 2; ++c) {
    if (!r.channel_identified[c]) {
      y << "    " << kName[c] << ": {fitted: false}\n";
      continue;
    }
    y << "    " << kName[c] << ": {worst: " << FormatNumber(r.worst_conditioning[c])
      << ", parameter: \"" << r.worst_conditioned[c] << "\"}\n";
  }
  return y.str();
}

std::string ModelFitCsv(const ModelFitResult& r) {
  std::string s = "t,v_meas,v_pred,v_pred_sd,omega_meas,omega_pred,omega_pred_sd\n";
  for (int k = 0; k < r.samples; ++k) {
    s += FormatNumber(r.start_time + (r.skipped_rows + k) * r.sample_time);
    for (int c = 0; c < 2; ++c)
      for (double x : {r.measured(k, c), r.predicted(k, c), r.predicted_sd(k, c)})
        s += "," + (std::isnan(x) ? std::string("nan") : FormatNumber(x));  // nan: not fitted
    s += "\n";
  }
  return s;
}

std::string ModelFitSummary(const ModelFitResult& r) {
  char buf[512];
  std::string s;
  std::snprintf(buf, sizeof buf, "fit-model: %d samples, dt %g s, %s after %d iterations, %.3f s\n",
                r.samples, r.sample_time, r.converged ? "converged" : "NOT converged", r.iterations,
                r.seconds);
  s += buf;
  // The input delay, and the likelihood of the others.
  std::string alternatives;
  for (size_t d = 0; d < r.input_delay_log_likelihood.size(); ++d) {
    if (!std::isfinite(r.input_delay_log_likelihood[d])) continue;  // not compared
    std::snprintf(buf, sizeof buf, "%s%zu: %.1f", alternatives.empty() ? "" : ", ", d,
                  r.input_delay_log_likelihood[d]);
    alternatives += buf;
  }
  s += "  input delay " + std::to_string(r.input_delay) + " sample" +
       (r.input_delay == 1 ? "" : "s") + " (" +
       (r.input_delay_pinned ? std::string("--input-delay")
                             : "found from the data; log-likelihood per delay " + alternatives) +
       ")\n";
  if (r.input_delay != 0)
    s += "  note: not the documented pairing (0: row k's torques held over [t_(k-1), t_k]): the "
         "torque held over [t_(k-1), t_k] is row k - " +
         std::to_string(r.input_delay) +
         "'s (1: rows that pair each torque with the measurement read before it was applied, "
         "as a controller logging \"what I read, what I commanded\" writes them); the fit uses "
         "that\n";
  if (r.input_delay_at_edge)
    s += "  note: the likelihood still rises at the largest delay searched (" +
         std::to_string(r.input_delay) +
         " samples): the delay may be longer than the log lets the search go (a longer log, or "
         "--input-delay, pins it)\n";
  for (int d : r.input_delay_rivals) {
    std::snprintf(buf, sizeof buf,
                  "  note: the log barely tells delay %d from %d (log-likelihoods %.1f and %.1f): "
                  "its torques change little from one row to the next; pin --input-delay if "
                  "you know it\n",
                  r.input_delay, d, r.log_likelihood, r.input_delay_log_likelihood[d]);
    s += buf;
  }
  const bool v_ok = r.channel_identified[0], w_ok = r.channel_identified[1];
  auto line = [&](bool ok, const char* name, double v, double se) {
    if (ok)
      std::snprintf(buf, sizeof buf, "  %-34s %12.6g  +- %-10.3g\n", name, v, se);
    else
      std::snprintf(buf, sizeof buf, "  %-34s %12s\n", name, "not identified");
    s += buf;
  };
  line(v_ok, "robot.mass [kg]", r.robot.mass, r.mass_stderr);
  line(w_ok, "robot.inertia [kg m^2]", r.robot.inertia, r.inertia_stderr);
  line(v_ok, "robot.viscous_friction b_v [1/s]", r.friction[0], r.friction_stderr[0]);
  line(w_ok, "robot.viscous_friction b_w [1/s]", r.friction[1], r.friction_stderr[1]);
  line(v_ok, "robot.accel_bias d_v [m/s^2]", r.bias[0], r.bias_stderr[0]);
  line(w_ok, "robot.accel_bias d_w [rad/s^2]", r.bias[1], r.bias_stderr[1]);
  line(v_ok, "noise.velocity.process_cov v", r.process_cov[0], r.process_cov_stderr[0]);
  line(w_ok, "noise.velocity.process_cov omega", r.process_cov[1], r.process_cov_stderr[1]);
  line(v_ok, "noise.velocity.meas_cov v", r.meas_cov[0], r.meas_cov_stderr[0]);
  line(w_ok, "noise.velocity.meas_cov omega", r.meas_cov[1], r.meas_cov_stderr[1]);
  std::snprintf(buf, sizeof buf, "  log_likelihood %.10g\n", r.log_likelihood);
  s += buf;
  static const char* const kName[2] = {"v", "omega"};
  for (int c = 0; c < 2; ++c) {
    if (!r.channel_identified[c]) continue;
    const WhitenessTest& w = r.whiteness[c];
    std::snprintf(buf, sizeof buf,
                  "  innovations %-5s Ljung-Box Q = %.4g (%d lags), p = %.3g: %s\n", kName[c],
                  w.statistic, w.lags, w.p_value,
                  w.p_value > 0.05 ? "white" : "NOT white at 5 % (the model misses dynamics)");
    s += buf;
  }
  for (int c = 0; c < 2; ++c)
    if (!r.channel_identified[c])
      s += std::string("  note: channel ") + kName[c] +
           " not identified, its five numbers left out of model.yaml's robot: and noise blocks: " +
           r.channel_why[c] + "\n";
  for (const std::string& u : r.unidentified)
    if (u.find(": channel ") == std::string::npos) s += "  note: not identified: " + u + "\n";
  if (!r.converged) s += "  solver: " + r.message + "\n";
  return s;
}

}  // namespace biotrack
