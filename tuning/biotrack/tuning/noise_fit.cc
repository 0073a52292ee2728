// Maximum-likelihood noise fitting through the KF/EKF recursion, standard errors, the ASIF
// switch threshold and noise.yaml (see noise_fit.h for the models and the method).

#include "biotrack/tuning/noise_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>

#include <ceres/autodiff_first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <glog/logging.h>
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/estimation/process_model.h"
#include "biotrack/tuning/internal/noise_filter.h"
#include "biotrack/tuning/internal/split_jet.h"

namespace biotrack {

using noise_internal::FilterData;
using noise_internal::Mat;
using noise_internal::NoVisit;
using noise_internal::RunFilter;

std::string NoiseFitOptions::Validate() const {
  auto num = [](double x) { return FormatNumber(x); };
  if (!(false_switch_rate > 0.0 && false_switch_rate < 0.5))
    return "false_switch_rate = " + num(false_switch_rate) + ": must be in (0, 0.5)";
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
  return "";
}

namespace {

FilterData MakeFilterData(const NoiseLog& log, const RobotParams& robot) {
  FilterData d;
  d.pose = log.model == NoiseModel::kPose;
  d.n = log.samples();
  d.dt = log.sample_time;
  const int dim = log.dim();
  d.z.resize(static_cast<size_t>(d.n) * dim);
  d.u.resize(static_cast<size_t>(d.n) * 2);
  // The velocity model is the controller's filter's (estimation/process_model.h VelocityModel):
  // x_k = a x_(k-1) + u_k with u_k its increment from x = 0 (Gamma tau_k, or with friction and
  // bias phi Gamma tau_k + c d) and F = diag(a).
  const VelocityModel velocity(robot, d.dt);
  if (!d.pose) {
    Eigen::Matrix2d f;
    velocity.Propagate(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), 0.0, &f);
    d.decay_on = robot.HasDrift();
    d.decay[0] = f(0, 0);
    d.decay[1] = f(1, 1);
  }
  if (d.pose && log.input_cov.rows() == d.n) {
    d.u_cov.resize(static_cast<size_t>(d.n) * 3);
    const double dt2 = d.dt * d.dt;  // the covariance of (v dt, omega dt)
    for (int k = 0; k < d.n; ++k)
      for (int j = 0; j < 3; ++j) d.u_cov[3 * k + j] = dt2 * log.input_cov(k, j);
  }
  for (int k = 0; k < d.n; ++k) {
    for (int i = 0; i < dim; ++i) d.z[dim * k + i] = log.measurements(k, i);
    const double a = log.inputs(k, 0), b = log.inputs(k, 1);
    if (d.pose) {
      d.u[2 * k] = a * d.dt;
      d.u[2 * k + 1] = b * d.dt;
    } else {
      const Eigen::Vector2d inc =
          velocity.Propagate(Eigen::Vector2d::Zero(), Eigen::Vector2d(a, b), 0.0, nullptr);
      d.u[2 * k] = inc[0];
      d.u[2 * k + 1] = inc[1];
    }
  }
  return d;
}

// Moment estimates from the one-step differences y_k = z_k - f(z_{k-1}, u_k) = w + n_k - F n_{k-1}
// with F ~ I: E[y y'] = W + 2N, E[y_{k+1} y_k'] = -N. Diagonal, floored to stay positive.
void MomentGuess(const FilterData& d, int dim, Eigen::MatrixXd* w0, Eigen::MatrixXd* n0) {
  Eigen::MatrixXd y(d.n - 1, dim);
  for (int k = 1; k < d.n; ++k) {
    const double* z = &d.z[dim * k];
    const double* zp = &d.z[dim * (k - 1)];
    const double* u = &d.u[2 * k];
    if (!d.pose) {
      y(k - 1, 0) = z[0] - d.decay[0] * zp[0] - u[0];
      y(k - 1, 1) = z[1] - d.decay[1] * zp[1] - u[1];
    } else {
      y(k - 1, 0) = z[0] - zp[0] - u[0] * std::cos(zp[2]);
      y(k - 1, 1) = z[1] - zp[1] - u[0] * std::sin(zp[2]);
      y(k - 1, 2) = WrapAngle(z[2] - zp[2] - u[1]);
    }
  }
  *w0 = Eigen::MatrixXd::Zero(dim, dim);
  *n0 = Eigen::MatrixXd::Zero(dim, dim);
  const int m = d.n - 1;
  for (int i = 0; i < dim; ++i) {
    const double mean = y.col(i).mean();
    const Eigen::VectorXd c = y.col(i).array() - mean;
    const double c0 = c.squaredNorm() / m;
    const double c1 = c.head(m - 1).dot(c.tail(m - 1)) / (m - 1);
    (*n0)(i, i) = std::max(-c1, 0.01 * c0);
    (*w0)(i, i) = std::max(c0 - 2.0 * (*n0)(i, i), 0.01 * c0);
  }
}

// Parameters: for each covariance, log variances (diagonal) or the Cholesky factor L with
// log L_ii and L_ij / s_j below the diagonal (s_j = the initial sqrt of the variance, so every
// parameter is dimensionless and the problem well scaled).
template <int D, bool kFull>
struct Param {
  static constexpr int kPerCov = kFull ? D * (D + 1) / 2 : D;
  static constexpr int kCount = 2 * kPerCov;
  template <typename T>
  static void Unpack(const T* th, const double* scale, Mat<T, D>* m) {
    using std::exp;
    if constexpr (!kFull) {
      m->setZero();
      for (int i = 0; i < D; ++i) (*m)(i, i) = exp(th[i]);
    } else {
      Mat<T, D> l = Mat<T, D>::Zero();
      int idx = 0;
      for (int i = 0; i < D; ++i)
        for (int j = 0; j <= i; ++j, ++idx) l(i, j) = i == j ? exp(th[idx]) : th[idx] * scale[j];
      *m = l * l.transpose();
    }
  }
  static void Pack(const Eigen::MatrixXd& m, const double* scale, double* th) {
    if constexpr (!kFull) {
      for (int i = 0; i < D; ++i) th[i] = std::log(m(i, i));
    } else {
      const Eigen::MatrixXd l = m.llt().matrixL();
      int idx = 0;
      for (int i = 0; i < D; ++i)
        for (int j = 0; j <= i; ++j, ++idx)
          th[idx] = i == j ? std::log(l(i, i)) : l(i, j) / scale[j];
    }
  }
};

template <int D, bool kFull>
struct NegLogLikelihood {
  using P = Param<D, kFull>;
  const FilterData* data = nullptr;
  double scale_w[D] = {}, scale_n[D] = {};
  double weight = 1.0;  ///< the cost is weight * (-log L); 1/n keeps it O(1) for the line search
  template <typename T>
  bool operator()(const T* th, T* cost) const {
    Mat<T, D> w, nm;
    P::Unpack(th, scale_w, &w);
    P::Unpack(th + P::kPerCov, scale_n, &nm);
    const T nll = RunFilter<T, D>(*data, w, nm, NoVisit{});
    if (!std::isfinite(Value(nll))) return false;
    *cost = nll * weight;
    return true;
  }
};

template <int D>
Mat<double, D> Fixed(const Eigen::MatrixXd& m) {
  return m;
}

// Steady-state gain of the per-channel random walk with W_ii, N_ii (docs/theory.md 5.3's K_ss),
// and the steady innovation sd sqrt(N_ii / (1 - K_ss)), as the filters use them.
struct SteadyChannel {
  double gain, sd;
};
SteadyChannel Steady(double w, double n) {
  const double pm = 0.5 * (w + std::sqrt(w * w + 4.0 * w * n));
  const double gain = pm / (pm + n);
  return {gain, std::sqrt(n / (1.0 - gain))};
}

// One filter pass with W = w, N = nm: returns -log L and puts in *stat the switch statistic of
// each sample (docs/theory.md 5.3: s_k = max_i delta_tv,i K_ss,i / sd_i), for SwitchThreshold.
// The visitor leaves the recursion's arithmetic alone, so -log L is NoVisit's to the bit.
template <int D>
double SwitchPass(const FilterData& data, const Mat<double, D>& w, const Mat<double, D>& nm,
                  std::vector<double>* stat) {
  SteadyChannel ch[D];
  for (int i = 0; i < D; ++i) ch[i] = Steady(w(i, i), nm(i, i));
  stat->clear();
  stat->reserve(data.n);
  return RunFilter<double, D>(data, w, nm, [&](int, const auto& e, const auto& s, const auto& pm) {
    // delta_tv = S (S - N)^-1 |e| with S - N = P- (H = I).
    const Eigen::Matrix<double, D, 1> delta = s * pm.inverse() * e.cwiseAbs();
    double m = 0.0;
    for (int i = 0; i < D; ++i) m = std::max(m, delta[i] * ch[i].gain / ch[i].sd);
    stat->push_back(m);
  });
}

// The switch threshold from SwitchPass's statistic at r's covariances.
template <int D>
void SwitchThreshold(std::vector<double> stat, NoiseFitResult* r) {
  const Mat<double, D> w = r->process_cov, nm = r->meas_cov;
  if (stat.empty()) return;
  const size_t count = stat.size();
  // The switch fires when s_k > c: with c the order statistic of index count - 1 - m, at most
  // m = floor(rate count) samples switch.
  const size_t m = static_cast<size_t>(std::floor(r->false_switch_rate * count));
  const size_t idx = count - 1 - std::min(m, count - 1);
  std::nth_element(stat.begin(), stat.begin() + static_cast<long>(idx), stat.end());
  r->switch_c = stat[idx];
  size_t above = 0;
  for (double s : stat) above += s > r->switch_c;
  r->observed_switch_rate = static_cast<double>(above) / count;
  r->fixed_boundary.resize(D);
  for (int i = 0; i < D; ++i) {
    const SteadyChannel ch = Steady(w(i, i), nm(i, i));
    r->fixed_boundary[i] = r->switch_c * ch.sd / ch.gain;
  }
}

// Observed information: the Hessian of -log L at th by forward differences of the exact gradient
// (g0 = the gradient at th), symmetrized. With dimensionless parameters the step 1e-5 leaves a
// relative truncation error of order 1e-5 (the third derivatives are of the size of the second),
// far below the sampling error of the standard errors themselves; rounding adds about
// 1e-16 n / 1e-5, negligible. kP gradient passes, the columns shared between two threads, each
// column's gradient in one pass on its thread (the same bits as the split pass; a whole jet does
// less work than the two halves together); false when one cannot be evaluated.
template <int kP, typename F>
bool ObservedInformation(const noise_internal::SplitJetGradient<F, kP>& grad, const double* th,
                         const double* g0, Eigen::Matrix<double, kP, kP>* h) {
  constexpr double kStep = 1e-5;
  bool ok[kP] = {};
  auto columns = [&](int first) {
    for (int j = first; j < kP; j += 2) {
      double tp[kP], gp[kP] = {}, cost = 0.0;
      std::copy(th, th + kP, tp);
      tp[j] += kStep;
      ok[j] = grad.EvaluateOnThisThread(tp, &cost, gp);
      for (int i = 0; i < kP; ++i) (*h)(i, j) = (gp[i] - g0[i]) / kStep;
    }
  };
  noise_internal::OnTwoThreads([&] { columns(0); }, [&] { columns(1); });
  for (int j = 0; j < kP; ++j)
    if (!ok[j]) return false;
  *h = (0.5 * (*h + h->transpose())).eval();
  return true;
}

template <int kP>
struct NewtonOutcome {
  bool converged = false;
  int steps = 0;
  /// The last accepted point (the start, or better); a fallback goes on from it.
  Eigen::Matrix<double, kP, 1> theta;
  /// The whole log's, at theta once converged (the search ends on its test).
  Eigen::Matrix<double, kP, kP> information;
  bool have_information = false;
  std::string message;
};

// The log's first rows, for the matrix of the first Newton steps.
FilterData Prefix(const FilterData& data, int rows) {
  FilterData p = data;
  p.n = rows;
  const int dim = data.pose ? 3 : 2;
  p.z.resize(static_cast<size_t>(rows) * dim);
  p.u.resize(static_cast<size_t>(rows) * 2);
  if (!p.u_cov.empty()) p.u_cov.resize(static_cast<size_t>(rows) * 3);
  return p;
}

// The MLE by Newton steps theta -= M^-1 g on -log L (total: weight 1), each step one gradient
// pass of the whole log, in two phases:
//  1. M = the observed information of the log's first rows (a quarter of the log, at most
//     20 000) at theta, scaled to the whole log's rows: kP + 1 passes of those rows, 0.4 of a
//     whole pass for an hour's log, recomputed after a step of a standard error or more or one
//     that had to be shortened (the information per row is about the same along a log). The
//     steps converge quickly while far off (the ALS start can be 100 standard errors off), then
//     linearly at the rate of the rows' difference, about a tenth; the phase ends when a step
//     is below kNear standard errors, or when the first rows' information is not positive
//     definite (a log whose first rows do not excite the model).
//  2. M = the whole log's observed information (kP passes, which the standard errors need
//     anyway), recomputed after a step of kNear or more or a shortened one, and Newton steps on
//     it until a step is below kTolerance standard errors.
// A step that does not lower the cost (but for rounding) is halved. A log under 20 000 rows
// skips the first phase. At most max_steps steps; on failure (no convergence, a matrix that is
// not positive definite in the second phase, a likelihood that cannot be evaluated) the outcome
// says why and keeps the best point reached. On an hour's pose log: 4 + 1 steps, about 14
// passes of the whole log where BFGS took 32.
template <typename F, int kP>
NewtonOutcome<kP> NewtonMle(const FilterData& data, const F& total,
                            const noise_internal::SplitJetGradient<F, kP>& grad, const double* th0,
                            int max_steps) {
  const int prefix_rows = std::min(20000, data.n / 4);
  constexpr double kNear = 0.1, kTolerance = 1e-4;
  using Vec = Eigen::Matrix<double, kP, 1>;
  using MatP = Eigen::Matrix<double, kP, kP>;
  NewtonOutcome<kP> out;
  Vec theta = Eigen::Map<const Vec>(th0), g;
  out.theta = theta;
  double cost;
  auto finite = [](const Vec& v) { return v.allFinite(); };
  if (!grad.Evaluate(theta.data(), &cost, g.data()) || !finite(g)) {
    out.message = "Newton: the likelihood could not be evaluated at the start";
    return out;
  }
  const bool use_prefix = prefix_rows >= 5000;
  const FilterData prefix = use_prefix ? Prefix(data, prefix_rows) : FilterData{};
  F fp = total;
  fp.data = &prefix;
  const noise_internal::SplitJetGradient<F, kP> grad_prefix(fp);
  int phase = use_prefix ? 1 : 2;
  double last_step = INFINITY;
  MatP m;
  bool prefix_current = false;  // m is the first rows' information near theta
  for (;;) {
    if (phase == 1 && !prefix_current) {
      Vec gp;
      double cp;
      if (!grad_prefix.Evaluate(theta.data(), &cp, gp.data()) ||
          !ObservedInformation<kP>(grad_prefix, theta.data(), gp.data(), &m) || !m.allFinite()) {
        phase = 2;  // the whole log's information instead
        continue;
      }
      m *= static_cast<double>(data.n - 1) / (prefix_rows - 1);
      prefix_current = true;
    } else if (phase == 2) {
      // Kept after a full step below kNear standard errors: over that step the information
      // changes by about kNear times its relative standard error, 0.1 / sqrt(n) (the third
      // derivatives are of the size of the second in these parameters), far below what the
      // tests and the standard errors can tell.
      if (!out.have_information &&
          (!ObservedInformation<kP>(grad, theta.data(), g.data(), &out.information) ||
           !out.information.allFinite())) {
        out.message = "Newton: the likelihood could not be evaluated near the optimum";
        return out;
      }
      out.have_information = true;
      m = out.information;
    }
    const Eigen::LLT<MatP> llt(m);
    if (llt.info() != Eigen::Success) {
      if (phase == 1) {  // the first rows do not determine the model: the whole log's
        phase = 2;
        continue;
      }
      out.message = "Newton: the whole log's observed information is not positive definite";
      return out;
    }
    const Vec step = -llt.solve(g);
    last_step = std::sqrt(-g.dot(step));  // in standard errors
    if (!std::isfinite(last_step)) {
      out.message = "Newton: the step is not finite";
      return out;
    }
    if (phase == 2 && last_step < kTolerance) break;
    if (phase == 1 && last_step < kNear) {
      phase = 2;
      continue;
    }
    if (out.steps >= max_steps) {
      out.message = "Newton: no convergence in " + std::to_string(max_steps) + " steps";
      return out;
    }
    // Accept a step that lowers the cost by a part of its prediction, allowing 1e-12 of the
    // cost for the rounding of a sum over n rows. On an hour's log (|cost| 7.6e6 nats) that is
    // 7.6e-6 nats, the predicted decrease of a step of 4e-3 standard errors: steps that short
    // are taken on the quadratic model's word, which near the optimum is exact to rounding, and
    // the convergence test reads the gradient, not the cost.
    double taken = 0.0;  // the accepted fraction of the step
    for (double alpha = 1.0; alpha > 1e-9 && taken == 0.0; alpha *= 0.5) {
      const Vec trial = theta + alpha * step;
      Vec gt;
      double ct;
      if (grad.Evaluate(trial.data(), &ct, gt.data()) && finite(gt) &&
          ct <= cost + 1e-4 * alpha * g.dot(step) + 1e-12 * std::abs(cost)) {
        theta = trial;
        g = gt;
        cost = ct;
        taken = alpha;
      }
    }
    if (taken == 0.0) {
      out.message = "Newton: no step lowers the cost";
      return out;
    }
    out.theta = theta;
    ++out.steps;
    // The first rows' information is recomputed after a step of a standard error or more (it
    // only sets the rate), the whole log's after one of kNear or more (its test decides), and
    // either after a shortened step (the matrix that proposed it was off).
    const bool shortened = taken < 1.0;
    if (shortened || last_step >= 1.0) prefix_current = false;
    if (shortened || last_step >= kNear) out.have_information = false;
  }
  out.converged = true;
  out.theta = theta;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2g", last_step);
  out.message = "Newton: " + std::to_string(out.steps) + " steps" +
                (use_prefix ? " (the first on the first " + std::to_string(prefix_rows) +
                                  " rows' observed information)"
                            : std::string()) +
                "; last step " + buf + " standard errors";
  return out;
}

template <int D, bool kFull>
void FitMle(const FilterData& data, const Eigen::MatrixXd& w0, const Eigen::MatrixXd& n0,
            const NoiseFitOptions& o, NoiseFitResult* r, std::vector<double>* switch_stat) {
  using P = Param<D, kFull>;
  using F = NegLogLikelihood<D, kFull>;
  constexpr int kP = P::kCount;
  F f;
  f.data = &data;
  f.weight = 1.0 / (data.n - 1);
  for (int i = 0; i < D; ++i) {
    f.scale_w[i] = std::sqrt(w0(i, i));
    f.scale_n[i] = std::sqrt(n0(i, i));
  }
  double th[kP];
  P::Pack(w0, f.scale_w, th);
  P::Pack(n0, f.scale_n, th + P::kPerCov);

  F total = f;
  total.weight = 1.0;
  const noise_internal::SplitJetGradient<F, kP> grad_fn(total);
  Eigen::Matrix<double, kP, kP> h;  // the observed information at th, once known
  bool have_h = false;
  if (o.solver == NoiseFitSolver::kNewton) {
    const NewtonOutcome<kP> nw =
        NewtonMle<F, kP>(data, total, grad_fn, th, std::min(o.max_iterations, 100));
    r->iterations = nw.steps;
    r->message = nw.message;
    r->converged = nw.converged;
    std::copy(nw.theta.data(), nw.theta.data() + kP, th);  // the start, or better
    h = nw.information;
    have_h = nw.converged;
  }
  if (!r->converged) {  // BFGS: chosen, or on from where Newton's steps stopped
    ceres::GradientProblem problem(new noise_internal::SplitJetGradient<F, kP>(f));
    ceres::GradientProblemSolver::Options so;
    so.line_search_direction_type = ceres::BFGS;
    so.max_num_iterations = o.max_iterations;
    // The cost is -log L / n. A relative change of 1e-11 is about 1e-10 |log L| nats in total,
    // which moves the parameters by a tiny fraction of a standard error.
    so.function_tolerance = 1e-11;
    so.gradient_tolerance = 1e-10;
    so.parameter_tolerance = 1e-10;
    so.logging_type = ceres::SILENT;
    ceres::GradientProblemSolver::Summary summary;
    // Ceres' own warnings (a residual that is not finite at a trial point, ...) would flood the
    // terminal, -q or not; the fit reports its outcome in its result.
    FLAGS_minloglevel = std::max(FLAGS_minloglevel, 3);
    ceres::Solve(so, problem, th, &summary);
    r->iterations += static_cast<int>(summary.iterations.size());
    r->message = (r->message.empty() ? "" : r->message + "; then ") + summary.BriefReport();
    // A line search that stops for lack of progress at the optimum is not a failure: accept it
    // when the gradient of -log L / n is below 1e-3 / sqrt(n), which moves the estimate by about
    // 1e-3 of a standard error (the per-sample curvature is of order 1 in these parameters).
    const double g_max =
        summary.iterations.empty() ? INFINITY : summary.iterations.back().gradient_max_norm;
    r->converged = summary.termination_type == ceres::CONVERGENCE ||
                   (summary.termination_type != ceres::USER_FAILURE &&
                    g_max * std::sqrt(static_cast<double>(data.n)) < 1e-3);
  }

  Mat<double, D> w, nm;
  P::Unpack(th, f.scale_w, &w);
  P::Unpack(th + P::kPerCov, f.scale_n, &nm);
  r->process_cov = w;
  r->meas_cov = nm;
  r->log_likelihood = -SwitchPass<D>(data, w, nm, switch_stat);
  r->process_cov_stderr = Eigen::MatrixXd::Constant(D, D, std::nan(""));
  r->meas_cov_stderr = Eigen::MatrixXd::Constant(D, D, std::nan(""));
  if (!std::isfinite(r->log_likelihood)) {
    r->converged = false;
    return;
  }

  // Observed information: the Hessian of -log L by forward differences of the exact gradient
  // (ObservedInformation), the Newton path's own at its last point.
  double cost, g0[kP];
  const bool ok =
      have_h || (grad_fn.Evaluate(th, &cost, g0) && ObservedInformation<kP>(grad_fn, th, g0, &h));
  if (!ok) {
    r->message += "; no standard errors: the likelihood could not be evaluated near the optimum";
    return;
  }
  const Eigen::LLT<Eigen::Matrix<double, kP, kP>> llt(h);
  if (llt.info() != Eigen::Success) {
    r->message += "; no standard errors: the observed information is not positive definite";
    return;
  }
  const Eigen::Matrix<double, kP, kP> cov_th = llt.solve(Eigen::Matrix<double, kP, kP>::Identity());
  // Delta method: J = d(entries of W, N) / d(theta), by forward-mode autodiff of the unpacking.
  using Jet = ceres::Jet<double, kP>;
  Jet tj[kP];
  for (int i = 0; i < kP; ++i) tj[i] = Jet(th[i], i);
  Mat<Jet, D> wj, nj;
  P::Unpack(tj, f.scale_w, &wj);
  P::Unpack(tj + P::kPerCov, f.scale_n, &nj);
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) {
      if (!kFull && i != j) {
        r->process_cov_stderr(i, j) = r->meas_cov_stderr(i, j) = 0.0;
        continue;
      }
      const Eigen::Matrix<double, kP, 1> jw = wj(i, j).v, jn = nj(i, j).v;
      r->process_cov_stderr(i, j) = std::sqrt(jw.dot(cov_th * jw));
      r->meas_cov_stderr(i, j) = std::sqrt(jn.dot(cov_th * jn));
    }
}

template <int D>
double LogLikelihoodD(const FilterData& data, const Eigen::MatrixXd& w, const Eigen::MatrixXd& n) {
  return -RunFilter<double, D>(data, Fixed<D>(w), Fixed<D>(n), NoVisit{});
}

}  // namespace

double NoiseLogLikelihood(const NoiseLog& log, const RobotParams& robot,
                          const Eigen::MatrixXd& process_cov, const Eigen::MatrixXd& meas_cov) {
  const int d = log.dim();
  BIOTRACK_CHECK(process_cov.rows() == d && process_cov.cols() == d);
  BIOTRACK_CHECK(meas_cov.rows() == d && meas_cov.cols() == d);
  if (Eigen::LLT<Eigen::MatrixXd>(process_cov).info() != Eigen::Success ||
      Eigen::LLT<Eigen::MatrixXd>(meas_cov).info() != Eigen::Success)
    return std::nan("");
  const FilterData data = MakeFilterData(log, robot);
  return d == 2 ? LogLikelihoodD<2>(data, process_cov, meas_cov)
                : LogLikelihoodD<3>(data, process_cov, meas_cov);
}

NoiseFitResult FitNoise(const NoiseLog& log, const NoiseFitOptions& options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw InputError("fit-noise options: " + invalid);
  const int d = log.dim();
  BIOTRACK_CHECK(log.measurements.cols() == d && log.inputs.cols() == 2 &&
                 log.inputs.rows() == log.measurements.rows());
  if (log.samples() < MinimumNoiseLogSamples(log.model, options.full))
    throw InputError("noise log: too few samples for the " +
                     std::string(NoiseModelName(log.model)) + " model: expected at least " +
                     std::to_string(MinimumNoiseLogSamples(log.model, options.full)) + ", found " +
                     std::to_string(log.samples()));
  const auto start = std::chrono::steady_clock::now();
  NoiseFitResult r;
  r.model = log.model;
  r.method = options.method;
  r.full = options.full;
  r.samples = log.samples();
  r.sample_time = log.sample_time;
  r.false_switch_rate = options.false_switch_rate;
  FilterData data = MakeFilterData(log, options.robot);
  // ALS fits a fixed-gain filter's innovations and has no place for a time-varying input
  // covariance: its W includes the input's error (for input_uncertainty none).
  if (options.method == NoiseFitMethod::kAls) data.u_cov.clear();
  r.input_cov = !data.u_cov.empty();
  if (data.decay_on && options.method == NoiseFitMethod::kAls)
    throw InputError(
        "fit-noise: --method als fits the frictionless velocity model (F = I), and the robot "
        "has viscous friction or a bias (robot.viscous_friction, robot.accel_bias); use "
        "--method mle, which fits the model with them");
  Eigen::MatrixXd w0, n0;
  MomentGuess(data, d, &w0, &n0);
  std::vector<double> switch_stat;  // SwitchPass's, at the estimate
  if (options.method == NoiseFitMethod::kMle) {
    // Start from the ALS estimate (linear, milliseconds): it lies within about a hundred
    // standard errors of the optimum on an hour's log, a few on short ones, far nearer than the
    // moment guess, which stays when ALS fails.
    NoiseFitResult als;
    noise_internal::FitAls(data, d, options.full, w0, n0, &als);
    if (als.converged && Eigen::LLT<Eigen::MatrixXd>(als.process_cov).info() == Eigen::Success &&
        Eigen::LLT<Eigen::MatrixXd>(als.meas_cov).info() == Eigen::Success) {
      w0 = als.process_cov;
      n0 = als.meas_cov;
    }
    if (d == 2)
      options.full ? FitMle<2, true>(data, w0, n0, options, &r, &switch_stat)
                   : FitMle<2, false>(data, w0, n0, options, &r, &switch_stat);
    else
      options.full ? FitMle<3, true>(data, w0, n0, options, &r, &switch_stat)
                   : FitMle<3, false>(data, w0, n0, options, &r, &switch_stat);
  } else {
    noise_internal::FitAls(data, d, options.full, w0, n0, &r);
    const bool pd = Eigen::LLT<Eigen::MatrixXd>(r.process_cov).info() == Eigen::Success &&
                    Eigen::LLT<Eigen::MatrixXd>(r.meas_cov).info() == Eigen::Success;
    r.log_likelihood = pd ? -(d == 2 ? SwitchPass<2>(data, r.process_cov, r.meas_cov, &switch_stat)
                                     : SwitchPass<3>(data, r.process_cov, r.meas_cov, &switch_stat))
                          : std::nan("");
    if (!pd) {
      r.converged = false;
      r.message += "; the estimate is not positive definite";
    }
  }
  if (r.converged)
    d == 2 ? SwitchThreshold<2>(std::move(switch_stat), &r)
           : SwitchThreshold<3>(std::move(switch_stat), &r);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

std::string NoiseFitUnidentified(const NoiseFitResult& r) {
  const bool vel = r.model == NoiseModel::kVelocity;
  static const char* const kVel[2] = {"v", "omega"};
  static const char* const kPose[3] = {"x", "y", "theta"};
  for (int which = 0; which < 2; ++which) {
    const Eigen::MatrixXd& m = which == 0 ? r.process_cov : r.meas_cov;
    const Eigen::MatrixXd& se = which == 0 ? r.process_cov_stderr : r.meas_cov_stderr;
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j <= i; ++j) {
        if (!r.full && i != j) continue;
        const double scale = std::sqrt(std::abs(m(i, i) * m(j, j)));
        if (std::isfinite(se(i, j)) && se(i, j) <= kMaxNoiseRelativeStderr * scale) continue;
        const std::string name = std::string(which == 0 ? "process_cov" : "meas_cov") + " " +
                                 (vel ? kVel[i] : kPose[i]) +
                                 (i == j ? "" : std::string(",") + (vel ? kVel[j] : kPose[j]));
        std::string why = std::isfinite(se(i, j))
                              ? "its standard error " + FormatNumber(se(i, j)) + " exceeds " +
                                    FormatNumber(kMaxNoiseRelativeStderr) + " times the value"
                              : "it has no standard error (" +
                                    (r.message.empty() ? std::string("the information at the "
                                                                     "optimum is singular")
                                                       : r.message) +
                                    ")";
        return "fit-noise: the log does not determine " + name + " = " + FormatNumber(m(i, j)) +
               ": " + why +
               (vel ? ". The likely cause: the velocity model lacks dynamics the robot has "
                      "(viscous friction, a constant bias): run `biotrack fit-model` on the log "
                      "and make its robot: block (viscous_friction, accel_bias) the robot of "
                      "--config (plant: where set, else robot:); "
                      "else the log does not excite the model (torques that barely change)"
                    : ". The likely cause: the pose log's velocities do not match its poses "
                      "(another robot, a lag), or the log does not excite the model") +
               ". Nothing was written";
      }
  }
  return "";
}

namespace {
std::string CovYaml(const Eigen::MatrixXd& m, bool full) {
  std::string s = "[";
  for (int i = 0; i < m.rows(); ++i) {
    if (i) s += ", ";
    if (!full) {
      s += FormatNumber(m(i, i));
    } else {
      s += "[";
      for (int j = 0; j < m.cols(); ++j) {
        if (j) s += ", ";
        // Written symmetric exactly (the config reader checks symmetry).
        s += FormatNumber(i <= j ? m(i, j) : m(j, i));
      }
      s += "]";
    }
  }
  return s + "]";
}
std::string ListYaml(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + FormatNumber(v[i]);
  return s + "]";
}
}  // namespace

std::string NoiseFitToYaml(const NoiseFitResult& r) {
  const bool vel = r.model == NoiseModel::kVelocity;
  std::ostringstream y;
  y << "# biotrack fit-noise: " << (vel ? "velocity (KF)" : "pose (EKF)") << " model, method "
    << NoiseFitMethodName(r.method) << (r.full ? ", full covariances" : ", diagonal covariances")
    << "\n";
  y << "model: " << NoiseModelName(r.model) << "\n";
  y << "method: " << NoiseFitMethodName(r.method) << "\n";
  y << "process_cov: " << CovYaml(r.process_cov, r.full) << "\n";
  y << "meas_cov: " << CovYaml(r.meas_cov, r.full) << "\n";
  y << "process_cov_stderr: " << CovYaml(r.process_cov_stderr, r.full) << "\n";
  y << "meas_cov_stderr: " << CovYaml(r.meas_cov_stderr, r.full) << "\n";
  y << "log_likelihood: " << FormatNumber(r.log_likelihood) << "\n";
  y << "samples: " << r.samples << "\n";
  y << "sample_time: " << FormatNumber(r.sample_time) << "\n";
  y << "converged: " << (r.converged ? "true" : "false") << "\n";
  y << "iterations: " << r.iterations << "\n";
  if (!r.fixed_boundary.empty()) {
    y << "switch:  # ASIF/AESIF fixed-boundary switch (docs/theory.md 5.3) from this fault-free "
         "log\n";
    y << "  target_false_switch_rate: " << FormatNumber(r.false_switch_rate) << "\n";
    y << "  switch_c: " << FormatNumber(r.switch_c) << "\n";
    y << "  fixed_boundary: " << ListYaml(r.fixed_boundary) << "\n";
    y << "  observed_switch_rate: " << FormatNumber(r.observed_switch_rate) << "\n";
  }
  y << "# Paste into a simulation config:\n";
  y << "estimation:\n";
  y << "  " << (vel ? "velocity_filter" : "pose_filter") << ":\n";
  y << "    type: " << (vel ? "asif" : "aesif") << "\n";
  y << "    process_cov: " << CovYaml(r.process_cov, r.full) << "\n";
  y << "    meas_cov: " << CovYaml(r.meas_cov, r.full) << "\n";
  if (!r.fixed_boundary.empty()) {
    y << "    switch_c: " << FormatNumber(r.switch_c) << "\n";
    y << "    fixed_boundary: " << ListYaml(r.fixed_boundary) << "\n";
  }
  // The W above pairs with the filter that treats the input as the fit did.
  if (!vel) y << "    input_uncertainty: " << (r.input_cov ? "velocity_filter" : "none") << "\n";
  return y.str();
}

std::string NoiseFitSummary(const NoiseFitResult& r) {
  const bool vel = r.model == NoiseModel::kVelocity;
  static const char* const kVel[] = {"v", "omega"};
  static const char* const kPose[] = {"x", "y", "theta"};
  const char* const* names = vel ? kVel : kPose;
  char buf[256];
  std::string s;
  std::snprintf(buf, sizeof buf,
                "fit-noise: %s model, %d samples, dt %g s, method %s (%s), %s after %d "
                "iterations, %.3f s\n",
                NoiseModelName(r.model), r.samples, r.sample_time, NoiseFitMethodName(r.method),
                r.full ? "full" : "diagonal", r.converged ? "converged" : "NOT converged",
                r.iterations, r.seconds);
  s += buf;
  auto block = [&](const char* title, const Eigen::MatrixXd& m, const Eigen::MatrixXd& se) {
    s += std::string("  ") + title + "\n";
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j <= i; ++j) {
        if (!r.full && i != j) continue;
        std::snprintf(buf, sizeof buf, "    %-14s %12.5g  +- %-10.3g (%.1f %%)\n",
                      (std::string(names[i]) + (i == j ? "" : "," + std::string(names[j]))).c_str(),
                      m(i, j), se(i, j), 100.0 * se(i, j) / std::abs(m(i, j)));
        s += buf;
      }
  };
  if (!vel)
    s += r.input_cov
             ? "  W is the pose's own process noise: the fit propagated the log's input covariance "
               "(var_v, var_omega, cov_v_omega), for input_uncertainty: velocity_filter\n"
             : "  W includes the input's error (the fit took the input as exact), for "
               "input_uncertainty: none\n";
  block("process_cov W (variance  +- standard error)", r.process_cov, r.process_cov_stderr);
  block("meas_cov N", r.meas_cov, r.meas_cov_stderr);
  std::snprintf(buf, sizeof buf, "  log_likelihood %.10g\n", r.log_likelihood);
  s += buf;
  if (!r.fixed_boundary.empty()) {
    std::snprintf(buf, sizeof buf,
                  "  switch threshold for a false-switch rate <= %g: switch_c = %.4g (observed "
                  "rate %.4g), fixed_boundary = %s\n",
                  r.false_switch_rate, r.switch_c, r.observed_switch_rate,
                  ListYaml(r.fixed_boundary).c_str());
    s += buf;
  }
  if (!r.converged) s += "  solver: " + r.message + "\n";
  return s;
}

}  // namespace biotrack
