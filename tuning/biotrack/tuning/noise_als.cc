// Autocovariance least squares (Odelson, Rajamani, Rawlings, Automatica 42:303-308, 2006).
//
// A constant-gain filter x = f(x, u) + L e (e = z - f(x, u), L the steady-state Kalman gain of
// the initial guess, F = H = I) has the prediction error eps_{k+1} = Abar eps_k + w_k - L n_k,
// Abar = I - L, and the innovation e_k = eps_k + n_k. In steady state
//     P = Abar P Abar' + W + L N L',   C_0 = E[e_k e_k'] = P + N,
//     C_j = E[e_{k+j} e_k'] = Abar^j P - Abar^{j-1} L N    (j >= 1),
// all linear in (W, N). Stacking C_0..C_{M-1} gives A theta = b with b the sample
// autocovariances; theta is found by least squares with non-negative variances (Ceres, bounds).
// Every entry (a, c) of C_j is divided by sqrt(C0_aa C0_cc) of the data so channels in different
// units weigh alike. Standard errors: the unconstrained estimate is linear in the per-sample
// products e_{k+j} e_k', so its variance is estimated by batch means over contiguous blocks.

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <glog/logging.h>
#include <Eigen/Dense>

#include "biotrack/tuning/internal/noise_filter.h"
#include "biotrack/tuning/noise_fit.h"

namespace biotrack::noise_internal {

namespace {

constexpr int kLags = 10;

// r = G x - h with the Jacobian G: the whole ALS problem as one residual block.
class LinearResidual final : public ceres::CostFunction {
 public:
  LinearResidual(Eigen::MatrixXd g, Eigen::VectorXd h) : g_(std::move(g)), h_(std::move(h)) {
    set_num_residuals(static_cast<int>(g_.rows()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(g_.cols()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::VectorXd> xv(x[0], g_.cols());
    Eigen::Map<Eigen::VectorXd>(residuals, g_.rows()) = g_ * xv - h_;
    if (jacobians && jacobians[0])
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], g_.rows(), g_.cols()) = g_;
    return true;
  }

 private:
  Eigen::MatrixXd g_;
  Eigen::VectorXd h_;
};

struct Entry {
  bool meas;  // false: W, true: N
  int i, j;
};

}  // namespace

void FitAls(const FilterData& data, int dim, bool full, const Eigen::MatrixXd& w0,
            const Eigen::MatrixXd& n0, NoiseFitResult* r) {
  const int d = dim;
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(d, d);
  // Steady-state gain of the guess (Riccati iteration with F = H = I; a contraction).
  Eigen::MatrixXd p = n0, gain = eye;
  for (int it = 0; it < 100000; ++it) {
    const Eigen::MatrixXd pm = p + w0;
    const Eigen::MatrixXd k = pm * (pm + n0).inverse();
    const Eigen::MatrixXd next = (eye - k) * pm;
    const bool done = (next - p).norm() <= 1e-14 * p.norm();
    p = next;
    gain = k;
    if (done) break;
  }
  const Eigen::MatrixXd abar = eye - gain;

  // Innovations of the constant-gain filter.
  const int m = data.n - 1;
  Eigen::MatrixXd e(m, d);
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(data.z.data(), d);
  Eigen::VectorXd xm(d), inn(d);
  for (int k = 1; k < data.n; ++k) {
    const double* u = &data.u[2 * k];
    if (!data.pose) {
      xm << data.decay[0] * x[0] + u[0], data.decay[1] * x[1] + u[1];
    } else {
      xm << x[0] + u[0] * std::cos(x[2]), x[1] + u[0] * std::sin(x[2]), x[2] + u[1];
    }
    for (int i = 0; i < d; ++i) inn[i] = data.z[d * k + i] - xm[i];
    if (data.pose) inn[2] = WrapAngle(inn[2]);
    e.row(k - 1) = inn.transpose();
    x = xm + gain * inn;
  }
  // Skip the start-up transient: until ||Abar^k|| < 1e-8 (at most a quarter of the log).
  int burn = 0;
  {
    Eigen::MatrixXd a = eye;
    while (a.norm() > 1e-8 && burn < m / 4) {
      a = a * abar;
      ++burn;
    }
  }
  const int usable = m - burn - (kLags - 1);
  const int blocks = std::max(10, std::min(50, usable / 200));
  const int block_size = usable / blocks;

  // Sample autocovariances, per block and overall, entry (a, c) of lag j at index (j d + a) d + c.
  const int rows = kLags * d * d;
  Eigen::MatrixXd block_b = Eigen::MatrixXd::Zero(rows, blocks);
  for (int bl = 0; bl < blocks; ++bl)
    for (int s = 0; s < block_size; ++s) {
      const int k = burn + bl * block_size + s;
      for (int j = 0; j < kLags; ++j)
        for (int a = 0; a < d; ++a)
          for (int c = 0; c < d; ++c) block_b((j * d + a) * d + c, bl) += e(k + j, a) * e(k, c);
    }
  block_b /= block_size;
  const Eigen::VectorXd b = block_b.rowwise().mean();
  Eigen::VectorXd weight(rows);
  for (int j = 0; j < kLags; ++j)
    for (int a = 0; a < d; ++a)
      for (int c = 0; c < d; ++c)
        weight[(j * d + a) * d + c] = 1.0 / std::sqrt(b[a * d + a] * b[c * d + c]);

  // Design matrix, one column per fitted entry, scaled by the guess's size of that entry.
  std::vector<Entry> entries;
  for (int meas = 0; meas < 2; ++meas)
    for (int i = 0; i < d; ++i)
      for (int j = i; j < d; ++j)
        if (full || i == j) entries.push_back({meas == 1, i, j});
  const int np = static_cast<int>(entries.size());
  Eigen::MatrixXd design(rows, np);
  Eigen::VectorXd scale(np);
  // vec(Abar P Abar') = (Abar (x) Abar) vec(P), column-major vec.
  Eigen::MatrixXd kron(d * d, d * d);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) kron.block(i * d, j * d, d, d) = abar(i, j) * abar;
  const Eigen::MatrixXd kron_inv = (Eigen::MatrixXd::Identity(d * d, d * d) - kron).inverse();
  for (int q = 0; q < np; ++q) {
    const Entry& en = entries[q];
    Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(d, d);
    basis(en.i, en.j) = basis(en.j, en.i) = 1.0;
    const Eigen::MatrixXd& g = en.meas ? n0 : w0;
    scale[q] = std::sqrt(g(en.i, en.i) * g(en.j, en.j));
    const Eigen::MatrixXd wq = en.meas ? Eigen::MatrixXd::Zero(d, d) : basis;
    const Eigen::MatrixXd nq = en.meas ? basis : Eigen::MatrixXd::Zero(d, d);
    const Eigen::MatrixXd qsum = wq + gain * nq * gain.transpose();
    Eigen::MatrixXd pq(d, d);
    Eigen::Map<Eigen::VectorXd>(pq.data(), d * d) =
        kron_inv * Eigen::Map<const Eigen::VectorXd>(qsum.data(), d * d);
    Eigen::MatrixXd apow = eye;  // Abar^(j-1)
    for (int j = 0; j < kLags; ++j) {
      Eigen::MatrixXd cj;
      if (j == 0) {
        cj = pq + nq;
      } else {
        cj = apow * abar * pq - apow * gain * nq;
        apow = apow * abar;
      }
      for (int a = 0; a < d; ++a)
        for (int c = 0; c < d; ++c) design((j * d + a) * d + c, q) = cj(a, c) * scale[q];
    }
  }
  const Eigen::MatrixXd gw = weight.asDiagonal() * design;
  const Eigen::VectorXd hw = weight.asDiagonal() * b;

  ceres::Problem problem;
  std::vector<double> xs(np, 1.0);
  problem.AddResidualBlock(new LinearResidual(gw, hw), nullptr, xs.data());
  for (int q = 0; q < np; ++q)
    if (entries[q].i == entries[q].j) problem.SetParameterLowerBound(xs.data(), q, 1e-6);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.logging_type = ceres::SILENT;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-15;
  so.gradient_tolerance = 1e-15;
  so.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  // Ceres' own warnings (a residual that is not finite at a trial point, ...) would flood the
  // terminal, -q or not; the fit reports its outcome in its result.
  FLAGS_minloglevel = std::max(FLAGS_minloglevel, 3);
  ceres::Solve(so, &problem, &summary);
  r->converged = summary.termination_type == ceres::CONVERGENCE;
  r->iterations = static_cast<int>(summary.iterations.size());
  r->message = summary.BriefReport();

  // Batch means of the unconstrained linear estimator.
  const Eigen::MatrixXd phi = gw.colPivHouseholderQr().solve(Eigen::MatrixXd(weight.asDiagonal()));
  const Eigen::MatrixXd block_theta = phi * block_b;  // np x blocks
  const Eigen::VectorXd mean_theta = block_theta.rowwise().mean();
  Eigen::VectorXd se(np);
  for (int q = 0; q < np; ++q) {
    const double var = (block_theta.row(q).transpose().array() - mean_theta[q]).square().sum() /
                       (blocks - 1) / blocks;
    se[q] = std::sqrt(var) * scale[q];
  }
  r->process_cov = Eigen::MatrixXd::Zero(d, d);
  r->meas_cov = Eigen::MatrixXd::Zero(d, d);
  r->process_cov_stderr = Eigen::MatrixXd::Zero(d, d);
  r->meas_cov_stderr = Eigen::MatrixXd::Zero(d, d);
  for (int q = 0; q < np; ++q) {
    const Entry& en = entries[q];
    Eigen::MatrixXd& cov = en.meas ? r->meas_cov : r->process_cov;
    Eigen::MatrixXd& sem = en.meas ? r->meas_cov_stderr : r->process_cov_stderr;
    cov(en.i, en.j) = cov(en.j, en.i) = xs[q] * scale[q];
    sem(en.i, en.j) = sem(en.j, en.i) = se[q];
  }
}

}  // namespace biotrack::noise_internal
