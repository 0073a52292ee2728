#pragma once
// Internal to the noise fitting (noise_fit.cc, noise_als.cc): the KF/EKF recursion of
// docs/theory.md 5.1 and 5.4 written once, templated on the scalar so ceres::Jet differentiates it,
// and on the state dimension D (2: velocity model, 3: pose model; see noise_fit.h for the models).
//
// Per sample k = 1..n-1, from the posterior (x, P) at k-1:
//   predict   x- = f(x, u_k),  P- = F P F' + W          (velocity: f = x + Gamma tau_k, F = I;
//             with friction f = a x + u_k, F = diag(a), a = exp(-b dt); pose with the input's
//             covariance C_k: + B C_k B', B = d f / d u)
//   innovate  e = z_k - x- (theta wrapped),  S = P- + N = L L'
//   update    B = L^-1 P-,  a = L^-1 e,  x = x- + B' a,  P = P- - B' B     (K = P- S^-1 = B' L^-T)
//   -log L   += (2 sum log L_ii + a'a + D log 2 pi) / 2
// started at x = z_0, P = N. No allocation inside the loop.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "biotrack/core/math.h"

// GCC leaves the Jet arithmetic's Eigen assignment loops out of line in these long functions (a
// call per Jet product: 22 % of an hour's pose fit); flatten inlines every call into them.
#if defined(__GNUC__)
#define BIOTRACK_NOISE_FLATTEN __attribute__((flatten))
#else
#define BIOTRACK_NOISE_FLATTEN
#endif

namespace biotrack::noise_internal {

/// The log in the form the recursion reads: row-major arrays.
struct FilterData {
  bool pose = false;
  int n = 0;
  double dt = 0.0;
  std::vector<double> z;  ///< n x D measurements
  std::vector<double>
      u;  ///< n x 2: velocity Gamma tau_k (the increments), pose (v_k dt, omega_k dt)
  /// Velocity model with friction (model/robot.h): x_k = decay x_(k-1) + u_k per channel, F =
  /// diag(decay), u the held step's increment of the filter's VelocityModel (MakeFilterData).
  bool decay_on = false;
  double decay[2] = {1.0, 1.0};
  /// Pose: n x 3, the covariance of (v_k dt, omega_k dt) as (var, var, cov); empty: the input
  /// is exact. The prediction then adds B C B' with B = [[cos th, 0], [sin th, 0], [0, 1]].
  std::vector<double> u_cov;
};

template <typename T, int D>
using Mat = Eigen::Matrix<T, D, D>;
template <typename T, int D>
using Vec = Eigen::Matrix<T, D, 1>;

/// Lower Cholesky factor of a small SPD matrix and the reciprocals of its diagonal; false when
/// not positive definite.
template <typename T, int D>
BIOTRACK_NOISE_FLATTEN bool SmallCholesky(const Mat<T, D>& s, Mat<T, D>* l, Vec<T, D>* inv_diag) {
  l->setZero();
  for (int j = 0; j < D; ++j) {
    T d = s(j, j);
    for (int k = 0; k < j; ++k) d -= (*l)(j, k) * (*l)(j, k);
    if (!(Value(d) > 0.0)) return false;
    using std::sqrt;
    (*l)(j, j) = sqrt(d);
    (*inv_diag)[j] = T(1.0) / (*l)(j, j);
    for (int i = j + 1; i < D; ++i) {
      T x = s(i, j);
      for (int k = 0; k < j; ++k) x -= (*l)(i, k) * (*l)(j, k);
      (*l)(i, j) = x * (*inv_diag)[j];
    }
  }
  return true;
}

/// Solves L y = b in place for every column of b (L lower triangular, inv_diag = 1 / L_ii).
template <typename T, int D, int C>
BIOTRACK_NOISE_FLATTEN void ForwardSolve(const Mat<T, D>& l, const Vec<T, D>& inv_diag,
                                         Eigen::Matrix<T, D, C>* b) {
  for (int c = 0; c < b->cols(); ++c)
    for (int i = 0; i < D; ++i) {
      T x = (*b)(i, c);
      for (int k = 0; k < i; ++k) x -= l(i, k) * (*b)(k, c);
      (*b)(i, c) = x * inv_diag[i];
    }
}

/// Runs the filter; calls visit(k, e, S, P-) after each innovation (doubles or Jets). Returns
/// -log L, or NaN when a covariance stops being positive definite.
template <typename T, int D, typename Visitor>
BIOTRACK_NOISE_FLATTEN T RunFilter(const FilterData& data, const Mat<T, D>& w, const Mat<T, D>& nm,
                                   Visitor&& visit) {
  constexpr double kLog2Pi = 1.8378770664093454836;
  Vec<T, D> x;
  for (int i = 0; i < D; ++i) x[i] = T(data.z[i]);
  Mat<T, D> p = nm;
  Mat<T, D> pm, s, l, b;
  Vec<T, D> e, a, inv_diag;
  T nll(0.0), logdet(0.0);
  // The velocity model is time invariant: once P has converged (to rounding) S, L and B are
  // constant and only the state recursion remains.
  bool steady = false;
  for (int k = 1; k < data.n; ++k) {
    const double* u = &data.u[2 * k];
    const double* z = &data.z[D * k];
    if constexpr (D == 2) {
      if (data.decay_on) {
        x[0] = data.decay[0] * x[0] + T(u[0]);
        x[1] = data.decay[1] * x[1] + T(u[1]);
      } else {
        x[0] += T(u[0]);
        x[1] += T(u[1]);
      }
      if (steady) {
        for (int i = 0; i < D; ++i) e[i] = T(z[i]) - x[i];
        visit(k, e, s, pm);
        a = e;
        ForwardSolve<T, D, 1>(l, inv_diag, &a);
        x.noalias() += b.transpose() * a;
        nll += logdet + T(0.5) * a.squaredNorm() + T(0.5 * D * kLog2Pi);
        continue;
      }
      if (data.decay_on) {
        for (int i = 0; i < D; ++i)
          for (int j = 0; j < D; ++j) pm(i, j) = data.decay[i] * data.decay[j] * p(i, j) + w(i, j);
      } else {
        pm = p + w;
      }
    } else {
      using std::cos;
      using std::sin;
      const T c = cos(x[2]), sn = sin(x[2]);
      // F = I + g e3' with g = (-v dt sin(theta), v dt cos(theta), 0):
      // F P F' = P + g p3' + p3 g' + P33 g g', p3 = P e3.
      const T g0 = -u[0] * sn, g1 = u[0] * c;
      x[0] += u[0] * c;
      x[1] += u[0] * sn;
      x[2] += T(u[1]);
      const T p02 = p(0, 2), p12 = p(1, 2), p22 = p(2, 2);
      pm = p;
      pm(0, 0) += T(2.0) * g0 * p02 + p22 * g0 * g0;
      pm(1, 1) += T(2.0) * g1 * p12 + p22 * g1 * g1;
      pm(0, 1) += g0 * p12 + g1 * p02 + p22 * g0 * g1;
      pm(1, 0) = pm(0, 1);
      pm(0, 2) += g0 * p22;
      pm(2, 0) = pm(0, 2);
      pm(1, 2) += g1 * p22;
      pm(2, 1) = pm(1, 2);
      pm += w;
      if (!data.u_cov.empty()) {  // B C B' at the estimate before the step
        const double* cu = &data.u_cov[3 * k];
        pm(0, 0) += c * c * cu[0];
        pm(1, 1) += sn * sn * cu[0];
        pm(0, 1) += c * sn * cu[0];
        pm(1, 0) = pm(0, 1);
        pm(0, 2) += c * cu[2];
        pm(2, 0) = pm(0, 2);
        pm(1, 2) += sn * cu[2];
        pm(2, 1) = pm(1, 2);
        pm(2, 2) += T(cu[1]);
      }
    }
    for (int i = 0; i < D; ++i) e[i] = T(z[i]) - x[i];
    if constexpr (D == 3) e[2] = WrapAngle(e[2]);
    s = pm + nm;
    if (!SmallCholesky<T, D>(s, &l, &inv_diag)) return T(std::numeric_limits<double>::quiet_NaN());
    visit(k, e, s, pm);
    b = pm;
    ForwardSolve<T, D, D>(l, inv_diag, &b);
    a = e;
    ForwardSolve<T, D, 1>(l, inv_diag, &a);
    x.noalias() += b.transpose() * a;
    const Mat<T, D> p_prev = p;
    for (int i = 0; i < D; ++i)
      for (int j = 0; j <= i; ++j) {
        T acc = pm(i, j);
        for (int q = 0; q < D; ++q) acc -= b(q, i) * b(q, j);
        p(i, j) = acc;
        p(j, i) = acc;
      }
    using std::log;
    T det_l = l(0, 0);  // log det S / 2 = log prod L_ii
    for (int i = 1; i < D; ++i) det_l *= l(i, i);
    logdet = log(det_l);
    if constexpr (D == 2) {
      double change = 0.0, size = 0.0;
      for (int i = 0; i < D * D; ++i) {
        change = std::max(change, std::abs(Value(p(i)) - Value(p_prev(i))));
        size = std::max(size, std::abs(Value(p(i))));
      }
      steady = k > 2 && change <= 1e-15 * size;
    }
    nll += logdet + T(0.5) * a.squaredNorm() + T(0.5 * D * kLog2Pi);
  }
  return nll;
}

struct NoVisit {
  template <typename... A>
  void operator()(A&&...) const {}
};

}  // namespace biotrack::noise_internal

namespace biotrack {
struct NoiseFitResult;
}

namespace biotrack::noise_internal {
/// Autocovariance least squares (noise_als.cc): fills W, N, their standard errors, converged,
/// iterations and message of `r`. w0, n0: the initial guess that sets the suboptimal gain.
void FitAls(const FilterData& data, int dim, bool full, const Eigen::MatrixXd& w0,
            const Eigen::MatrixXd& n0, NoiseFitResult* r);
}  // namespace biotrack::noise_internal
