#pragma once
// The filters of docs/theory.md 5 behind one interface, Filter<N>: Predict, Update, state,
// covariance, the gain of the last update and whether the ASIF/AESIF switch fired.
//
// Every filter measures the whole state, z = x + n with H = C = I (docs/theory.md 5.5, 5.6), so
// C^+ = H^+ = I throughout. Notation: W the process- and N the measurement-noise covariance
// the filter assumes (spec "noise-covariance notation"), x^- and P^- the prediction, z~ the
// innovation z - x^- with angle channels wrapped into (-pi, pi].
//
//   ExtendedKalmanFilter<Model>  docs/theory.md 5.1 / 5.4: x^- = f(x, u), P^- = F P F^T + W,
//        S = P^- + N, K = P^- S^-1, x = x^- + K z~. On the linear velocity model f = F x + Gamma u
//        this is exactly the KF of docs/theory.md 5.1 (the "kf" of the config); on the pose model
//        it is the EKF ("ekf").
//   UnscentedKalmanFilter<Model> docs/theory.md 5.7: sigma points chi_0 = x, chi_i / chi_{i+n} =
//        x +- column_i(chol((n + lambda) P)), lambda = alpha^2 (n + kappa) - n; weights
//        Wm_0 = lambda / (n + lambda), Wc_0 = Wm_0 + 1 - alpha^2 + beta, W_i = 1 / (2 (n +
//        lambda)); P^- = sum Wc_i (chi_i^- - x^-)(...)^T + W. H = I is linear, so the update is the
//        KF's.
//   SlidingInnovationFilter<Model>  docs/theory.md 5.2 / 5.4 (SIF, ESIF): linearised prediction as
//   the
//        EKF; K = diag(min(|z~| / delta, 1)) (every entry in [0, 1]); P does not enter the gain.
//   AdaptiveSlidingInnovationFilter<Model>  docs/theory.md 5.3 / 5.4 (ASIF, AESIF): the
//   time-varying
//        boundary delta_tv = diag(S (S - N)^-1 |Z~|) = diag(S P^-^-1) . |z~| is only the fault
//        indicator; when max_i delta_tv,i / delta_fix,i > 1 the SIF gain with delta_fix is used
//        (switched() is then true), otherwise K = C^+ (S - N) S^-1 = P^- S^-1 (with C = I,
//        C P^- C^T = P^-), computed by the same code as the KF's gain, so an unswitched ASIF
//        is the KF bit for bit.
//
// Every covariance update is the Joseph form P = (I - K) P^- (I - K)^T + K N K^T, valid for
// any gain, then symmetrised; gains come from Cholesky solves (small unrolled loops), never
// inverses. Fixed-size Eigen types: nothing is allocated per step.
//
// delta_fix (docs/theory.md 5.3 [A], as calibrated by this project): delta_fix,i = c sqrt(S_ii) /
// K_ss,i, where S_ii = P_i + N_ii is the steady innovation variance and K_ss,i = P_i / S_ii the
// steady-state gain of the scalar random-walk KF with W_ii, N_ii, and
// P_i = (W_ii + sqrt(W_ii^2 + 4 W_ii N_ii)) / 2 its steady prediction variance. As delta_tv =
// |z~| / K, the ASIF switches when an innovation exceeds c of its standard deviations, a false
// alarm rate of 2 (1 - Phi(c)) per channel whatever W / N is. docs/theory.md's c sqrt(N_ii) / K_ss
// with c = 5 is the same rule at W = N (sqrt(S) = 1.618 sqrt(N) there), so the paper's c is 5
// / 1.618 = 3.09 (the SIF/ESIF default; the config's ASIF/AESIF default is 4, measured,
// docs/theory.md 5.3); at W = 10 N docs/theory.md's form switched on 28 % of fault-free samples and
// lost 7 % RMSE against the KF. At the switch the SIF gain min(|z~| / delta_fix, 1) equals K_ss, so
// the gain is continuous there. A configured fixed_boundary overrides it. The SIF/ESIF use the
// same delta.
//
// The boundary after a switch (ASIF/AESIF, switched_boundary): the SIF gain of a switched update
// is min(|z~_i| / delta_sw,i, 1) with delta_sw = fixed_boundary by default (the paper's ASIF, the
// gain continuous at the switch). The switch is global, so a channel whose innovation is small
// then gets |z~| / delta_fix = K_ss |z~| / (c sqrt(S)), far below its Kalman gain when W << N;
// delta_sw,i = c_sw sqrt(S_ii) (estimation.*.post_switch_c) gives the switched channels the gain
// of an innovation that size, at the price of a gain that jumps at the switch.

#include <cmath>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "biotrack/core/error.h"
#include "biotrack/core/math.h"

namespace biotrack {

/// What a filter assumes and how it starts.
template <int N>
struct FilterParams {
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  Matrix process_cov = Matrix::Identity();  ///< W
  Matrix meas_cov = Matrix::Identity();     ///< N
  Vector initial_state = Vector::Zero();
  Matrix initial_cov = Matrix::Identity();  ///< P0
  Vector fixed_boundary = Vector::Ones();   ///< delta_fix (SIF, ESIF, ASIF, AESIF)
  /// ASIF/AESIF: delta of the SIF gain once switched; an entry <= 0 takes fixed_boundary's.
  Vector switched_boundary = Vector::Zero();
  double ukf_alpha = 1.0, ukf_beta = 2.0, ukf_kappa = 0.0;
  /// Pose filter in the controller: its input (the velocity estimate) carries the velocity
  /// filter's covariance (SetInputCovariance); false: the input is taken as exact.
  bool velocity_input_cov = false;
};

/// Steady-state gain of the scalar random-walk KF with process variance w and measurement
/// variance n (the positive root of the Riccati equation P^2 - w P - w n = 0 for P^-).
inline double RandomWalkSteadyGain(double w, double n) {
  const double p = 0.5 * (w + std::sqrt(w * w + 4.0 * w * n));
  return p / (p + n);
}

/// c sqrt(S_ii) per channel, S_ii = N_ii / (1 - K_ss,i) the steady innovation variance of the
/// random-walk KF: an innovation of c standard deviations (the boundary after a switch).
template <int N>
Eigen::Matrix<double, N, 1> InnovationSdBoundary(const Eigen::Matrix<double, N, N>& W,
                                                 const Eigen::Matrix<double, N, N>& Nm, double c) {
  Eigen::Matrix<double, N, 1> d;
  for (int i = 0; i < N; ++i)
    d[i] = c * std::sqrt(Nm(i, i) / (1.0 - RandomWalkSteadyGain(W(i, i), Nm(i, i))));
  return d;
}

/// The default fixed boundary: c sqrt(S_ii) / K_ss,i per channel (see the top of this file).
template <int N>
Eigen::Matrix<double, N, 1> DefaultFixedBoundary(const Eigen::Matrix<double, N, N>& W,
                                                 const Eigen::Matrix<double, N, N>& Nm, double c) {
  Eigen::Matrix<double, N, 1> d;
  for (int i = 0; i < N; ++i) {
    const double k = RandomWalkSteadyGain(W(i, i), Nm(i, i));
    d[i] = k > 0 ? c * std::sqrt(Nm(i, i) / (1.0 - k)) / k : kInf;  // S = N / (1 - K_ss)
  }
  return d;
}

/// Cholesky factor L (A = L L^T, lower) of a small symmetric matrix; false if A is not
/// positive definite. Plain loops: for 2x2 and 3x3 Eigen's blocked solvers cost more than the
/// arithmetic.
template <int N>
bool SmallCholesky(const Eigen::Matrix<double, N, N>& A, Eigen::Matrix<double, N, N>* L) {
  L->setZero();
  for (int j = 0; j < N; ++j) {
    double d = A(j, j);
    for (int k = 0; k < j; ++k) d -= (*L)(j, k) * (*L)(j, k);
    if (!(d > 0.0)) return false;
    const double ljj = std::sqrt(d);
    (*L)(j, j) = ljj;
    for (int i = j + 1; i < N; ++i) {
      double v = A(i, j);
      for (int k = 0; k < j; ++k) v -= (*L)(i, k) * (*L)(j, k);
      (*L)(i, j) = v / ljj;
    }
  }
  return true;
}

/// X = A^-1 B from the Cholesky factor L of A (forward, then back substitution per column).
template <int N>
Eigen::Matrix<double, N, N> CholeskySolve(const Eigen::Matrix<double, N, N>& L,
                                          const Eigen::Matrix<double, N, N>& B) {
  Eigen::Matrix<double, N, N> X;
  for (int c = 0; c < N; ++c) {
    double y[N];
    for (int i = 0; i < N; ++i) {
      double v = B(i, c);
      for (int k = 0; k < i; ++k) v -= L(i, k) * y[k];
      y[i] = v / L(i, i);
    }
    for (int i = N - 1; i >= 0; --i) {
      double v = y[i];
      for (int k = i + 1; k < N; ++k) v -= L(k, i) * X(k, c);
      X(i, c) = v / L(i, i);
    }
  }
  return X;
}

/// The interface every filter implements.
template <int N>
class Filter {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  using Input = Eigen::Vector2d;
  virtual ~Filter() = default;
  /// Predicts the state at sample time t from the last estimate and the input u held since.
  virtual void Predict(const Input& u, double t) = 0;
  /// Corrects the prediction with z = x + n.
  virtual void Update(const Vector& z) = 0;
  /// The covariance of the input u of the next Predict calls (default 0: u exact). The
  /// prediction then adds B C_u B^T to P^-, B = d x_k / d u at the prior estimate: the pose
  /// filter's input is the velocity filter's estimate, whose error times the period moves the
  /// pose as process noise would (docs/theory.md 5.6).
  void SetInputCovariance(const Eigen::Matrix2d& c) { input_cov_ = c; }
  /// A sample without a measurement (a dropout): the prediction stands as the estimate, no
  /// gain is applied (K = 0) and nothing switched.
  void SkipUpdate() {
    K_.setZero();
    switched_ = false;
  }
  const Vector& state() const { return x_; }
  const Matrix& covariance() const { return P_; }
  /// The gain K of the last Update.
  const Matrix& gain() const { return K_; }
  /// ASIF/AESIF: the last Update used the fixed boundary. Always false for the others.
  bool switched() const { return switched_; }

  /// Everything a filter changes while it runs (the rest is fixed at construction), so a
  /// caller can keep a copy and put it back: a reset, or a step it refuses after the fact.
  struct Snapshot {
    Vector x = Vector::Zero();
    Matrix P = Matrix::Zero();
    Matrix K = Matrix::Zero();
    bool switched = false;
    Eigen::Matrix2d input_cov = Eigen::Matrix2d::Zero();
  };
  Snapshot Save() const { return {x_, P_, K_, switched_, input_cov_}; }
  void Restore(const Snapshot& s) {
    x_ = s.x;
    P_ = s.P;
    K_ = s.K;
    switched_ = s.switched;
    input_cov_ = s.input_cov;
  }

 protected:
  Vector x_ = Vector::Zero();
  Matrix P_ = Matrix::Identity();
  Matrix K_ = Matrix::Zero();
  bool switched_ = false;
  Eigen::Matrix2d input_cov_ = Eigen::Matrix2d::Zero();
};

/// One sample of a filter in the loop, as the controller's stages and `biotrack filter` run it:
/// `periods` predictions with the input u held, the last into time t (one period dt apart), then
/// the update with z, or none (null z: no reading, SkipUpdate).
template <int N>
void PredictAndCorrect(Filter<N>& f, const Eigen::Vector2d& u, double t, double dt, int periods,
                       const Eigen::Matrix<double, N, 1>* z) {
  for (int i = periods - 1; i >= 0; --i) f.Predict(u, t - i * dt);
  if (z)
    f.Update(*z);
  else
    f.SkipUpdate();
}

/// What SetInputCovariance accepts from outside (odometry, a log, Python): finite, exactly
/// symmetric, positive semidefinite (to 1e-12 on the determinant's terms).
inline bool IsInputCovariance(const Eigen::Matrix2d& c) {
  if (!c.allFinite() || !(c(0, 0) >= 0) || !(c(1, 1) >= 0) || c(0, 1) != c(1, 0)) return false;
  return c(0, 1) * c(0, 1) <= c(0, 0) * c(1, 1) * (1 + 1e-12);
}

/// Shared parts: the model, the assumed covariances, the linearised prediction, the updates.
template <class Model>
class FilterBase : public Filter<Model::kDim> {
 public:
  static constexpr int kN = Model::kDim;
  using Vector = Eigen::Matrix<double, kN, 1>;
  using Matrix = Eigen::Matrix<double, kN, kN>;
  using Input = Eigen::Vector2d;

  FilterBase(Model model, const FilterParams<kN>& p) : model_(std::move(model)), params_(p) {
    this->x_ = p.initial_state;
    this->P_ = p.initial_cov;
  }

 protected:
  /// x^- = f(x, u), P^- = F P F^T + W with F = df/dx at the last estimate
  /// (docs/theory.md 5.1, 5.4).
  void LinearizedPredict(const Input& u, double t) {
    Matrix F;
    const Matrix Q = ProcessCov(u, t);
    this->x_ = model_.Propagate(this->x_, u, t, &F);
    this->P_ = F * this->P_ * F.transpose() + Q;
  }
  /// W, plus B C_u B^T at the estimate before the prediction when the input is uncertain.
  Matrix ProcessCov(const Input& u, double t) const {
    if (this->input_cov_.isZero(0.0)) return params_.process_cov;
    const Eigen::Matrix<double, kN, 2> B = model_.InputJacobian(this->x_, u, t);
    const Matrix Q = params_.process_cov + B * this->input_cov_ * B.transpose();
    return 0.5 * (Q + Q.transpose());
  }
  /// z - x^-, angle channels wrapped.
  Vector Innovation(const Vector& z) const {
    Vector r = z - this->x_;
    for (int i = 0; i < kN; ++i)
      if (Model::IsAngle(i)) r[i] = WrapAngle(r[i]);
    return r;
  }
  /// K = P^- S^-1 from S K^T = P^- (S and P^- symmetric), S = P^- + N.
  /// S is positive definite whenever N is (P^- is PSD), which the config loader checks.
  static Matrix KalmanGain(const Matrix& P_prior, const Matrix& S) {
    Matrix L;
    const bool ok = SmallCholesky<kN>(S, &L);
    BIOTRACK_CHECK(ok);
    return CholeskySolve<kN>(L, P_prior).transpose();
  }
  /// K = diag(min(|z~| / delta, 1)) (docs/theory.md 5.2).
  static Matrix SlidingGain(const Vector& innovation, const Vector& delta) {
    Vector k;
    for (int i = 0; i < kN; ++i) k[i] = std::min(std::abs(innovation[i]) / delta[i], 1.0);
    return k.asDiagonal();
  }
  /// x = x^- + K z~ and the Joseph form P = (I - K) P^- (I - K)^T + K N K^T, symmetrised.
  void Correct(const Matrix& K, const Vector& innovation) {
    this->K_ = K;
    this->x_ += K * innovation;
    const Matrix I_K = Matrix::Identity() - K;
    const Matrix P = I_K * this->P_ * I_K.transpose() + K * params_.meas_cov * K.transpose();
    this->P_ = 0.5 * (P + P.transpose());
  }
  void KalmanUpdate(const Vector& z) {
    const Matrix S = this->P_ + params_.meas_cov;
    Correct(KalmanGain(this->P_, S), Innovation(z));
  }

  Model model_;
  FilterParams<kN> params_;
};

/// KF on the linear velocity model, EKF on the pose model (docs/theory.md 5.1, 5.4).
template <class Model>
class ExtendedKalmanFilter final : public FilterBase<Model> {
 public:
  using Base = FilterBase<Model>;
  using Base::Base;
  void Predict(const typename Base::Input& u, double t) override { this->LinearizedPredict(u, t); }
  void Update(const typename Base::Vector& z) override { this->KalmanUpdate(z); }
};

/// SIF on the velocity model, ESIF on the pose model (docs/theory.md 5.2, 5.4), fixed boundary
/// delta.
template <class Model>
class SlidingInnovationFilter final : public FilterBase<Model> {
 public:
  using Base = FilterBase<Model>;
  using Base::Base;
  void Predict(const typename Base::Input& u, double t) override { this->LinearizedPredict(u, t); }
  void Update(const typename Base::Vector& z) override {
    const typename Base::Vector r = this->Innovation(z);
    this->Correct(Base::SlidingGain(r, this->params_.fixed_boundary), r);
  }
};

/// ASIF on the velocity model, AESIF on the pose model (docs/theory.md 5.3, 5.4).
template <class Model>
class AdaptiveSlidingInnovationFilter final : public FilterBase<Model> {
 public:
  using Base = FilterBase<Model>;
  using Base::Base;
  using typename Base::Matrix;
  using typename Base::Vector;
  void Predict(const typename Base::Input& u, double t) override { this->LinearizedPredict(u, t); }
  void Update(const Vector& z) override {
    const Vector r = this->Innovation(z);
    const Matrix& P_prior = this->P_;
    const Matrix S = P_prior + this->params_.meas_cov;
    // delta_tv,i = [S (S - N)^-1]_ii |z~_i| = [P^-^-1 S]_ii |z~_i| (S, P^- symmetric). A P^- that
    // is not positive definite means a zero KF gain, for which any innovation is a fault.
    Matrix L;
    bool fault = !SmallCholesky<Base::kN>(P_prior, &L);
    if (!fault) {
      const Matrix A = CholeskySolve<Base::kN>(L, S);
      for (int i = 0; i < Base::kN; ++i)
        if (A(i, i) * std::abs(r[i]) > this->params_.fixed_boundary[i]) fault = true;
    }
    this->switched_ = fault;
    if (fault) {
      Vector delta = this->params_.fixed_boundary;
      for (int i = 0; i < Base::kN; ++i)
        if (this->params_.switched_boundary[i] > 0) delta[i] = this->params_.switched_boundary[i];
      this->Correct(Base::SlidingGain(r, delta), r);
    } else
      this->Correct(Base::KalmanGain(P_prior, S), r);
  }
};

/// The UKF of docs/theory.md 5.7 (additive noise).
template <class Model>
class UnscentedKalmanFilter final : public FilterBase<Model> {
 public:
  using Base = FilterBase<Model>;
  using typename Base::Matrix;
  using typename Base::Vector;
  static constexpr int kN = Base::kN;

  /// Requires alpha^2 (n + kappa) > 0 (the sigma-point spread), checked by the factory.
  UnscentedKalmanFilter(Model model, const FilterParams<kN>& p) : Base(std::move(model), p) {
    const double a2 = p.ukf_alpha * p.ukf_alpha;
    spread_ = a2 * (kN + p.ukf_kappa);  // n + lambda
    const double lambda = spread_ - kN;
    wm0_ = lambda / spread_;
    wc0_ = wm0_ + 1.0 - a2 + p.ukf_beta;
    wi_ = 1.0 / (2.0 * spread_);
  }

  void Predict(const typename Base::Input& u, double t) override {
    const Matrix L = SquareRoot(spread_ * this->P_);
    Eigen::Matrix<double, kN, 2 * kN + 1> chi;
    chi.col(0) = this->model_.Propagate(this->x_, u, t, nullptr);
    for (int i = 0; i < kN; ++i) {
      chi.col(1 + i) = this->model_.Propagate(this->x_ + L.col(i), u, t, nullptr);
      chi.col(1 + kN + i) = this->model_.Propagate(this->x_ - L.col(i), u, t, nullptr);
    }
    // Mean as chi_0 plus the weighted (wrapped) deviations from it: the weights sum to 1, so
    // this is sum Wm_i chi_i, and it stays right when sigma points straddle +-pi.
    Vector mean_offset = Vector::Zero();
    for (int j = 1; j <= 2 * kN; ++j) mean_offset += wi_ * Deviation(chi.col(j), chi.col(0));
    const Vector mean = chi.col(0) + mean_offset;
    Matrix P = this->ProcessCov(u, t);
    for (int j = 0; j <= 2 * kN; ++j) {
      const Vector d = Deviation(chi.col(j), mean);
      P += (j == 0 ? wc0_ : wi_) * d * d.transpose();
    }
    this->x_ = mean;
    this->P_ = 0.5 * (P + P.transpose());
  }
  void Update(const Vector& z) override { this->KalmanUpdate(z); }

 private:
  static Vector Deviation(const Vector& a, const Vector& b) {
    Vector d = a - b;
    for (int i = 0; i < kN; ++i)
      if (Model::IsAngle(i)) d[i] = WrapAngle(d[i]);
    return d;
  }
  /// Lower Cholesky factor; for a matrix rounding has made indefinite, the symmetric square
  /// root with negative eigenvalues clipped to zero.
  static Matrix SquareRoot(const Matrix& M) {
    Matrix L;
    if (SmallCholesky<kN>(M, &L)) return L;
    const Eigen::SelfAdjointEigenSolver<Matrix> es(M);
    return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
           es.eigenvectors().transpose();
  }

  double spread_ = 3.0, wm0_ = 0.0, wc0_ = 2.0, wi_ = 1.0 / 6.0;
};

}  // namespace biotrack
