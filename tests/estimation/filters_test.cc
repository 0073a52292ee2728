// Every filter of docs/theory.md 5 on one linear-Gaussian case, plus the checks
// that only some of them share: the Riccati steady state of the KF-like filters, the ASIF's
// equality with the KF while unswitched, the EKF/UKF agreement on a nearly linear step, the SIF
// gains, the fault switch and the angle wrap.
//
// The case: every channel a random walk with input, x_k = x_{k-1} + b(u_k) + w_k, measured as
// z_k = x_k + n_k, with diagonal W and N. For the velocity filters b = Gamma tau (the model of
// docs/theory.md 5.5 is exactly this); for the pose filters v_hat = 0, so the unicycle model of
// docs/theory.md 5.6 reduces to x, y constant and theta += omega dt, also exactly linear with F =
// I.

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "biotrack/core/random.h"
#include "biotrack/estimation/filter_factory.h"
#include "biotrack/estimation/filters.h"
#include "biotrack/estimation/process_model.h"
#include "test_util.h"

namespace biotrack {
namespace {

constexpr double kDt = 0.01;

// Covariances no other test or config uses, with W != N so K_ss is not the golden ratio.
const Eigen::Matrix2d kVelocityW = Eigen::Vector2d(2.0e-4, 5.0e-5).asDiagonal();
const Eigen::Matrix2d kVelocityN = Eigen::Vector2d(1.0e-4, 3.0e-4).asDiagonal();
const Eigen::Matrix3d kPoseW = Eigen::Vector3d(1.0e-6, 4.0e-6, 2.0e-6).asDiagonal();
const Eigen::Matrix3d kPoseN = Eigen::Vector3d(3.0e-6, 1.0e-6, 2.0e-6).asDiagonal();

enum class Kind { kKalman, kUnscented, kSliding, kAdaptive };

template <int N>
struct WalkSetup {
  WalkSetup(const Eigen::Matrix<double, N, N>& w, const Eigen::Matrix<double, N, N>& n,
            const Eigen::Matrix<double, N, 1>& start = Eigen::Matrix<double, N, 1>::Zero())
      : W(w), Nm(n), x0(start) {}
  Eigen::Matrix<double, N, N> W, Nm;  ///< truth and filter alike
  Eigen::Matrix<double, N, 1> x0;     ///< true and estimated initial state
  double switch_c = 3.09;             // the default (estimation/filters.h)
};

template <class Model>
std::unique_ptr<Filter<Model::kDim>> Make(Kind kind, const Model& model,
                                          const WalkSetup<Model::kDim>& s) {
  FilterParams<Model::kDim> p;
  p.process_cov = s.W;
  p.meas_cov = s.Nm;
  p.initial_state = s.x0;
  p.initial_cov = 10.0 * s.W;
  p.fixed_boundary = DefaultFixedBoundary<Model::kDim>(s.W, s.Nm, s.switch_c);
  switch (kind) {
    case Kind::kKalman:
      return std::make_unique<ExtendedKalmanFilter<Model>>(model, p);
    case Kind::kUnscented:
      return std::make_unique<UnscentedKalmanFilter<Model>>(model, p);
    case Kind::kSliding:
      return std::make_unique<SlidingInnovationFilter<Model>>(model, p);
    case Kind::kAdaptive:
      return std::make_unique<AdaptiveSlidingInnovationFilter<Model>>(model, p);
  }
  return nullptr;
}

/// What one run of the standard case records.
struct Trace {
  std::vector<double> rmse;       ///< per channel, over all steps
  std::vector<double> final_cov;  ///< diagonal of the last posterior P
  bool always_symmetric = true, always_spd = true;
  bool sliding_gains_in_unit_interval = true;  ///< checked on steps that used the SIF gain
  long sliding_steps = 0;
  long switches = 0, switches_after_fault = 0, steps_after_fault = 0;
};

/// Runs `filter` on the random walk of model `truth` (no faults) for `steps` samples.
template <class Model>
Trace RunRandomWalk(Filter<Model::kDim>* filter, bool sliding_kind, const Model& truth,
                    const WalkSetup<Model::kDim>& s, long steps, std::uint64_t seed,
                    double fault_time = kInf) {
  constexpr int N = Model::kDim;
  using Vector = Eigen::Matrix<double, N, 1>;
  SplitMix64 rng(seed);
  const Eigen::Matrix<double, N, N> Lw = s.W.llt().matrixL(), Ln = s.Nm.llt().matrixL();
  auto gauss = [&] {
    Vector u;
    for (int i = 0; i < N; ++i) u[i] = rng.Normal();
    return u;
  };
  Trace tr;
  Vector x = s.x0, sq = Vector::Zero();
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * kDt;
    // Torques for the velocity model; (v, omega) = (0, 0.3) for the pose model (v = 0 keeps
    // the unicycle linear).
    const Eigen::Vector2d u =
        N == 2 ? Eigen::Vector2d(std::sin(0.7 * t), std::cos(0.3 * t)) : Eigen::Vector2d(0.0, 0.3);
    x = truth.Propagate(x, u, t, nullptr) + Lw * gauss();
    const Vector z = x + Ln * gauss();
    filter->Predict(u, t);
    filter->Update(z);
    const Eigen::Matrix<double, N, N>& P = filter->covariance();
    if (!(P == P.transpose())) tr.always_symmetric = false;
    if (P.llt().info() != Eigen::Success) tr.always_spd = false;
    const bool used_sliding = sliding_kind || filter->switched();
    if (used_sliding) {
      ++tr.sliding_steps;
      const Eigen::Matrix<double, N, N>& K = filter->gain();
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
          const bool ok = i == j ? (K(i, i) >= 0.0 && K(i, i) <= 1.0) : K(i, j) == 0.0;
          if (!ok) tr.sliding_gains_in_unit_interval = false;
        }
    }
    tr.switches += filter->switched();
    if (t >= fault_time) {
      ++tr.steps_after_fault;
      tr.switches_after_fault += filter->switched();
    }
    Vector e = filter->state() - x;
    if (Model::IsAngle(2)) e[2] = WrapAngle(e[2]);
    sq += e.cwiseProduct(e);
  }
  for (int i = 0; i < N; ++i) {
    tr.rmse.push_back(std::sqrt(sq[i] / static_cast<double>(steps)));
    tr.final_cov.push_back(filter->covariance()(i, i));
  }
  return tr;
}

using testing::SteadyPosterior;

/// Relative standard deviation of a measured RMSE over n samples of an AR(1) error with
/// coefficient rho = 1 - K (the steady KF's error recursion e_k = (1 - K)(e_{k-1} - w_k) + K n_k):
/// Var(mean e^2) = (2 P^2 / n) (1 + rho^2) / (1 - rho^2), and RMSE = sqrt(mean e^2) halves the
/// relative spread.
double RmseRelativeSigma(double w, double n_cov, long samples) {
  const double rho = 1.0 - RandomWalkSteadyGain(w, n_cov);
  return 0.5 * std::sqrt(2.0 / static_cast<double>(samples) * (1 + rho * rho) / (1 - rho * rho));
}

struct FilterCase {
  std::string name;
  bool pose;
  Kind kind;
};

const std::vector<FilterCase>& AllFilters() {
  static const std::vector<FilterCase> cases = {
      {"kf", false, Kind::kKalman},     {"sif", false, Kind::kSliding},
      {"asif", false, Kind::kAdaptive}, {"ekf", true, Kind::kKalman},
      {"ukf", true, Kind::kUnscented},  {"esif", true, Kind::kSliding},
      {"aesif", true, Kind::kAdaptive},
  };
  return cases;
}

/// The standard case for one filter: velocity or pose, W and N of this file.
Trace RunCase(const FilterCase& c, long steps, std::uint64_t seed, double switch_c = 3.09) {
  const bool sliding = c.kind == Kind::kSliding;
  if (!c.pose) {
    const VelocityModel model(RobotParams{}, kDt);
    WalkSetup<2> s{kVelocityW, kVelocityN};
    s.switch_c = switch_c;
    auto f = Make(c.kind, model, s);
    return RunRandomWalk(f.get(), sliding, model, s, steps, seed);
  }
  const PoseModel model(kDt);
  WalkSetup<3> s{kPoseW, kPoseN};
  s.switch_c = switch_c;
  auto f = Make(c.kind, model, s);
  return RunRandomWalk(f.get(), sliding, model, s, steps, seed);
}

std::vector<double> Diagonal(const Eigen::MatrixXd& m) {
  std::vector<double> d;
  for (int i = 0; i < m.rows(); ++i) d.push_back(m(i, i));
  return d;
}

TEST(EveryFilter, CovarianceStaysSymmetricPositiveDefinite) {
  for (const FilterCase& c : AllFilters()) {
    const Trace tr = RunCase(c, 4000, 11);
    EXPECT_TRUE(tr.always_symmetric) << c.name;
    EXPECT_TRUE(tr.always_spd) << c.name;
    // Every filter tracks the walk (one that ignored the measurements would drift like
    // sqrt(k W)): the KF-like ones below the measurement sigma they filter (their steady
    // posterior is below N), the SIFs inside their boundary layer delta_fix (the SIF's
    // existence subspace, docs/theory.md 5.2), which is wider than sqrt(N).
    const Eigen::MatrixXd W = c.pose ? Eigen::MatrixXd(kPoseW) : Eigen::MatrixXd(kVelocityW);
    const Eigen::MatrixXd Nm = c.pose ? Eigen::MatrixXd(kPoseN) : Eigen::MatrixXd(kVelocityN);
    for (int i = 0; i < Nm.rows(); ++i) {
      const double bound = c.kind == Kind::kSliding
                               ? 5.0 * std::sqrt(Nm(i, i)) / RandomWalkSteadyGain(W(i, i), Nm(i, i))
                               : std::sqrt(Nm(i, i));
      EXPECT_LT(tr.rmse[i], bound) << c.name << " channel " << i;
    }
  }
}

TEST(EveryFilter, KalmanLikeFiltersReachTheRiccatiSteadyStateAndItsRmse) {
  // KF, EKF and UKF (and the ASIF when its switch is disabled) on this linear case are the same
  // filter, so all reach the scalar Riccati steady state per channel (diagonal W, N, F = I).
  const long steps = 20000;
  for (const FilterCase& c : AllFilters()) {
    if (c.kind == Kind::kSliding) continue;
    const double c_switch = c.kind == Kind::kAdaptive ? 1e12 : 3.09;  // never switches
    const Trace tr = RunCase(c, steps, 23, c_switch);
    EXPECT_EQ(tr.switches, 0) << c.name;
    const std::vector<double> w =
        Diagonal(c.pose ? Eigen::MatrixXd(kPoseW) : Eigen::MatrixXd(kVelocityW));
    const std::vector<double> n =
        Diagonal(c.pose ? Eigen::MatrixXd(kPoseN) : Eigen::MatrixXd(kVelocityN));
    for (size_t i = 0; i < w.size(); ++i) {
      const double p = SteadyPosterior(w[i], n[i]);
      // P converges geometrically (factor (1 - K)^2 per step); after 20000 steps only rounding
      // is left: 1e-12 relative.
      EXPECT_NEAR(tr.final_cov[i], p, 1e-12 * p) << c.name << " channel " << i;
      // The measured RMSE is sqrt(P) within four standard deviations of its sampling spread
      // (about 2 % here); the initial transient (P0 = 10 W, x0 exact) is negligible in 20000.
      const double tol = 4.0 * RmseRelativeSigma(w[i], n[i], steps);
      EXPECT_NEAR(tr.rmse[i] / std::sqrt(p), 1.0, tol) << c.name << " channel " << i;
    }
  }
}

template <class Model>
void ExpectAdaptiveEqualsKalmanWhileUnswitched(const Model& model, const WalkSetup<Model::kDim>& s,
                                               long steps, long min_unswitched) {
  constexpr int N = Model::kDim;
  auto kf = Make(Kind::kKalman, model, s);
  auto asif = Make(Kind::kAdaptive, model, s);
  SplitMix64 rng(5);
  Eigen::Matrix<double, N, 1> x = s.x0;
  long unswitched = 0;
  for (long k = 0; k < steps; ++k) {
    const double t = k * kDt;
    const Eigen::Vector2d u(0.0, 0.2);
    for (int i = 0; i < N; ++i) x[i] += std::sqrt(s.W(i, i)) * rng.Normal();
    x = model.Propagate(x, u, t, nullptr);
    Eigen::Matrix<double, N, 1> z = x;
    for (int i = 0; i < N; ++i) z[i] += std::sqrt(s.Nm(i, i)) * rng.Normal();
    kf->Predict(u, t);
    asif->Predict(u, t);
    kf->Update(z);
    asif->Update(z);
    if (asif->switched()) break;
    ++unswitched;
    // Exactly equal: the unswitched ASIF gain is computed by the KF's own code
    // (docs/theory.md 5.3).
    ASSERT_TRUE(asif->state() == kf->state()) << "step " << k;
    ASSERT_TRUE(asif->covariance() == kf->covariance()) << "step " << k;
  }
  EXPECT_GE(unswitched, min_unswitched);
}

TEST(AdaptiveSlidingInnovationFilter, EqualsTheKalmanFilterExactlyWhileUnswitched) {
  // With the default c = 3.09 until the first switch, and with a boundary no innovation reaches
  // for the whole run.
  const VelocityModel vel(RobotParams{}, kDt);
  const PoseModel pose(kDt);
  WalkSetup<2> sv{kVelocityW, kVelocityN};
  WalkSetup<3> sp{kPoseW, kPoseN};
  // With c = 3.09 the switch fires on 1-2 % of these steps (next test), so the first switch may
  // come early; the run with the unreachable boundary is the full comparison.
  ExpectAdaptiveEqualsKalmanWhileUnswitched(vel, sv, 3000, 1);
  ExpectAdaptiveEqualsKalmanWhileUnswitched(pose, sp, 3000, 1);
  sv.switch_c = sp.switch_c = 1e12;
  ExpectAdaptiveEqualsKalmanWhileUnswitched(vel, sv, 3000, 3000);
  ExpectAdaptiveEqualsKalmanWhileUnswitched(pose, sp, 3000, 3000);
}

TEST(AdaptiveSlidingInnovationFilter, SwitchFiresUnderAFaultAndRarelyWithout) {
  // Without a fault the switch tests |z~_i| > c sqrt(N_ii) K_i / K_ss,i ~ c sqrt(N_ii / S_ii)
  // innovation sigmas, 5 / sqrt(S/N) >= 2.5 sigmas for these covariances, so it fires on well
  // under 2 % of the steps per channel in expectation; allow 5 % (the binomial spread over
  // 4000 steps is far smaller). Under a state_scale fault of 1.5 in the filter's model with the
  // state near 1, the prior is off by ~0.5, hundreds of boundary widths: it fires on (nearly)
  // every step after the fault.
  const long steps = 4000;
  const double fault_time = 20.0;  // step 2000
  {
    const VelocityModel truth(RobotParams{}, kDt);
    WalkSetup<2> s{kVelocityW, kVelocityN, Eigen::Vector2d(1.0, 0.5)};
    auto healthy = Make(Kind::kAdaptive, truth, s);
    const Trace ok = RunRandomWalk(healthy.get(), false, truth, s, steps, 31);
    EXPECT_LT(ok.switches, steps / 20) << "velocity, no fault";
    EXPECT_GT(ok.switches, 0) << "velocity, no fault: the test would not notice a dead switch";
    const VelocityModel faulty(RobotParams{}, kDt,
                               {ModelFault<2>{fault_time, true, Eigen::Vector2d(1.5, 1.5)}});
    auto f = Make(Kind::kAdaptive, faulty, s);
    const Trace bad = RunRandomWalk(f.get(), false, truth, s, steps, 31, fault_time);
    EXPECT_GT(bad.switches_after_fault, 0.95 * bad.steps_after_fault) << "velocity, fault";
    EXPECT_TRUE(bad.sliding_gains_in_unit_interval);
  }
  {
    const PoseModel truth(kDt);
    WalkSetup<3> s{kPoseW, kPoseN, Eigen::Vector3d(1.0, 2.0, 0.5)};
    auto healthy = Make(Kind::kAdaptive, truth, s);
    const Trace ok = RunRandomWalk(healthy.get(), false, truth, s, steps, 37);
    EXPECT_LT(ok.switches, steps / 20) << "pose, no fault";
    const PoseModel faulty(kDt, {ModelFault<3>{fault_time, true, Eigen::Vector3d(1.5, 1.5, 1.2)}});
    auto f = Make(Kind::kAdaptive, faulty, s);
    const Trace bad = RunRandomWalk(f.get(), false, truth, s, steps, 37, fault_time);
    EXPECT_GT(bad.switches_after_fault, 0.95 * bad.steps_after_fault) << "pose, fault";
  }
}

TEST(SlidingInnovationFilter, GainsStayInTheUnitIntervalPerChannel) {
  // SIF/ESIF on every step; the ASIF/AESIF on the steps where they switched.
  for (const FilterCase& c : AllFilters()) {
    if (c.kind != Kind::kSliding && c.kind != Kind::kAdaptive) continue;
    const Trace tr = RunCase(c, 4000, 43, c.kind == Kind::kSliding ? 5.0 : 1.0);
    EXPECT_TRUE(tr.sliding_gains_in_unit_interval) << c.name;
    EXPECT_GT(tr.sliding_steps, 0) << c.name;
  }
}

TEST(UnscentedKalmanFilter, AgreesWithTheEkfOnANearlyLinearStep) {
  // One prediction of the unicycle model with v dt = 0.01 and sigma_theta = 1e-3: the UKF
  // captures the second-order term the EKF drops, E[cos(theta)] = cos(theta_hat)(1 - s^2/2 ...),
  // so the means may differ by up to v dt s^2 / 2 and the covariances by terms of order
  // (v dt)^2 (3 s^2)^2 (the sigma points sit sqrt(3) s out). A wrong Jacobian would differ in
  // P(0,2) by v dt s^2 = 1e-8, far above these tolerances.
  const PoseModel model(kDt);
  FilterParams<3> p;
  p.process_cov = kPoseW;
  p.meas_cov = kPoseN;
  p.initial_state = Eigen::Vector3d(1.0, 2.0, 0.7);
  const double s_theta = 1e-3;
  p.initial_cov = Eigen::Vector3d(4e-6, 1e-6, s_theta * s_theta).asDiagonal();
  p.initial_cov(0, 1) = p.initial_cov(1, 0) = 1e-6;
  ExtendedKalmanFilter<PoseModel> ekf(model, p);
  UnscentedKalmanFilter<PoseModel> ukf(model, p);
  const Eigen::Vector2d u(1.0, 0.4);
  ekf.Predict(u, 0.0);
  ukf.Predict(u, 0.0);
  const double vdt = u[0] * kDt;
  const double mean_tol = vdt * s_theta * s_theta;
  const double cov_tol = 10.0 * vdt * vdt * std::pow(3.0 * s_theta * s_theta, 2);
  EXPECT_LT((ukf.state() - ekf.state()).cwiseAbs().maxCoeff(), mean_tol);
  EXPECT_LT((ukf.covariance() - ekf.covariance()).cwiseAbs().maxCoeff(), cov_tol);
  // And the update (H = I) is the same formula for both.
  const Eigen::Vector3d z(1.001, 2.002, 0.6995);
  ekf.Update(z);
  ukf.Update(z);
  EXPECT_LT((ukf.state() - ekf.state()).cwiseAbs().maxCoeff(), 2 * mean_tol);
}

TEST(PoseFilters, ThetaInnovationIsWrappedAcrossPlusMinusPi) {
  // Estimate just below +pi, measurement just above -pi: the same heading 0.01 rad further on.
  // The correction must move theta up by at most 0.01, not by K (-2 pi + 0.01) downwards.
  for (const FilterCase& c : AllFilters()) {
    if (!c.pose) continue;
    const PoseModel model(kDt);
    WalkSetup<3> s{kPoseW, Eigen::Vector3d(1e-6, 1e-6, 1e-4).asDiagonal()};
    s.W(2, 2) = 1e-4;
    s.x0 = Eigen::Vector3d(0.0, 0.0, kPi - 0.005);
    auto f = Make(c.kind, model, s);
    f->Predict(Eigen::Vector2d(0.0, 0.0), 0.0);
    f->Update(Eigen::Vector3d(0.0, 0.0, -kPi + 0.005));
    const double moved = f->state()[2] - (kPi - 0.005);
    EXPECT_GT(moved, 0.0) << c.name;
    EXPECT_LE(moved, 0.01 + 1e-15) << c.name;
  }
}

TEST(ProcessModels, JacobiansMatchFiniteDifferences) {
  // Central differences with step h have error O(h^2 f'''), here below 1e-9 for h = 1e-5.
  const std::vector<ModelFault<3>> pose_faults = {{0.0, true, Eigen::Vector3d(1.5, 1.5, 1.2)},
                                                  {0.0, false, Eigen::Vector3d(1.1, 0.9, 1.3)}};
  for (const PoseModel& m : {PoseModel(kDt), PoseModel(kDt, pose_faults)}) {
    const Eigen::Vector3d p(1.0, -2.0, 0.8);
    const Eigen::Vector2d u(1.3, -0.4);
    Eigen::Matrix3d F, Fd;
    m.Propagate(p, u, 1.0, &F);
    const double h = 1e-5;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(j);
      Fd.col(j) =
          (m.Propagate(p + e, u, 1.0, nullptr) - m.Propagate(p - e, u, 1.0, nullptr)) / (2 * h);
    }
    EXPECT_LT((F - Fd).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(ProcessModels, FaultsFollowEquation79AndTheIncrementReading) {
  const double v = 1.2, w = -0.5, th = 0.3;
  const Eigen::Vector3d p(2.0, 3.0, th);
  const Eigen::Vector2d u(v, w);
  const Eigen::Vector3d f(1.5, 1.5, 1.2);
  const PoseModel literal(kDt, {ModelFault<3>{4.0, true, f}});
  const PoseModel increment(kDt, {ModelFault<3>{4.0, false, f}});
  const Eigen::Vector3d d(v * std::cos(th) * kDt, v * std::sin(th) * kDt, w * kDt);
  // Before the fault time both are the correct model; from it, eq. 79 scales the state
  // (x+ = 1.5 x + v cos(theta) dt, ...) and the alternative reading the increment.
  EXPECT_LT((literal.Propagate(p, u, 3.99, nullptr) - (p + d)).norm(), 1e-15);
  EXPECT_LT((literal.Propagate(p, u, 4.0, nullptr) - (f.cwiseProduct(p) + d)).norm(), 1e-15);
  EXPECT_LT((increment.Propagate(p, u, 4.0, nullptr) - (p + f.cwiseProduct(d))).norm(), 1e-15);
  // Velocity: Gamma = dt Mbar^-1 Bbar = 0.01 [[0.4, 0.4], [-20, 20]] for the paper's robot.
  const VelocityModel vel(RobotParams{}, kDt,
                          {ModelFault<2>{12.0, true, Eigen::Vector2d(1.5, 1.5)}});
  const Eigen::Vector2d q(1.0, 0.1), tau(2.0, 3.0);
  const Eigen::Vector2d gtau(0.004 * 5.0, 0.2 * 1.0);
  EXPECT_LT((vel.Propagate(q, tau, 11.0, nullptr) - (q + gtau)).norm(), 1e-15);
  EXPECT_LT((vel.Propagate(q, tau, 12.0, nullptr) - (1.5 * q + gtau)).norm(), 1e-15);
}

// With friction b and a bias d in the model the velocity model is the exact step of
// q' = Mbar^-1 Bbar tau - b q + d over dt with tau held: per channel
//   q_k = e^(-b dt) q_(k-1) + (1 - e^(-b dt)) / b (g tau + d),   F = diag(e^(-b dt)),
// and a state_scale fault multiplies the decayed state. 1e-15: a few roundings of numbers of
// order 1 (the hold factor is exact to 3e-19 below b dt = 1e-2, expm1 above).
TEST(ProcessModels, VelocityModelWithFrictionAndBiasIsTheExactHeldStep) {
  RobotParams robot;
  robot.viscous_friction = {0.5, 2.0};
  robot.accel_bias = {0.1, -0.2};
  const double dt = 0.05;
  const VelocityModel vel(robot, dt, {ModelFault<2>{1.0, true, Eigen::Vector2d(1.5, 1.5)}});
  const Eigen::Vector2d q(0.3, -0.4), tau(1.2, 0.7);
  // g tau for the paper's robot: (tau_l + tau_r) / (m r), l (tau_r - tau_l) / (I r).
  const Eigen::Vector2d gtau((1.2 + 0.7) / 2.5, (0.7 - 1.2) / 0.05);
  Eigen::Vector2d expected, decay;
  for (int c = 0; c < 2; ++c) {
    const double b = robot.viscous_friction[c];
    decay[c] = std::exp(-b * dt);
    expected[c] = decay[c] * q[c] + (1 - decay[c]) / b * (gtau[c] + robot.accel_bias[c]);
  }
  Eigen::Matrix2d F;
  EXPECT_LT((vel.Propagate(q, tau, 0.5, &F) - expected).norm(), 1e-15);
  EXPECT_LT((F - Eigen::Matrix2d(decay.asDiagonal())).norm(), 1e-15);
  const Eigen::Vector2d faulty = 1.5 * decay.cwiseProduct(q) + (expected - decay.cwiseProduct(q));
  EXPECT_LT((vel.Propagate(q, tau, 1.0, &F) - faulty).norm(), 1e-15);
  EXPECT_LT((F - 1.5 * Eigen::Matrix2d(decay.asDiagonal())).norm(), 1e-15);
  // Without friction and bias it is the frictionless form q + Gamma tau, bit for bit.
  const VelocityModel plain(RobotParams{}, dt);
  EXPECT_EQ(plain.Propagate(q, tau, 0.5, nullptr), Eigen::Vector2d(q + plain.gamma() * tau));
  EXPECT_LT((plain.gamma() * tau - dt * gtau).norm(), 1e-15);
}

// After a switch the boundary is switched_boundary where it is set (estimation.*.post_switch_c):
// each channel's gain is min(|z~_i| / delta_sw,i, 1), so the posterior is x^- + K z~ with that
// K, and a channel without its own entry keeps delta_fix. One update from a known prior: exact
// up to rounding (1e-15 of values of order 1).
// An uncertain input (SetInputCovariance C): the prediction's covariance gains B C B^T with
// B = d p_k / d u at the estimate before the step, for the EKF's linearised prediction and the
// UKF's sigma points alike; the mean is unchanged. Pose model: B = dt [[cos th, 0], [sin th, 0],
// [0, 1]]; velocity model: B = Gamma.
TEST(EveryFilter, AnUncertainInputAddsItsCovarianceThroughTheInputJacobian) {
  const Eigen::Vector3d p0(0.3, -0.2, 0.7);
  const Eigen::Vector2d u(1.2, -0.4);
  Eigen::Matrix2d C;
  C << 4e-4, 1e-4, 1e-4, 2e-4;
  Eigen::Matrix<double, 3, 2> B;
  B << std::cos(0.7) * kDt, 0.0, std::sin(0.7) * kDt, 0.0, 0.0, kDt;
  const Eigen::Matrix3d expect = B * C * B.transpose();
  const PoseModel pose(kDt);
  for (Kind kind : {Kind::kKalman, Kind::kUnscented, Kind::kAdaptive}) {
    auto exact = Make(kind, pose, WalkSetup<3>(kPoseW, kPoseN, p0));
    auto uncertain = Make(kind, pose, WalkSetup<3>(kPoseW, kPoseN, p0));
    uncertain->SetInputCovariance(C);
    exact->Predict(u, 0.0);
    uncertain->Predict(u, 0.0);
    EXPECT_EQ(uncertain->state(), exact->state());
    // Rounding of sums of 1e-5-sized entries: far below the 1e-8 entries of B C B^T.
    EXPECT_LT((uncertain->covariance() - exact->covariance() - expect).cwiseAbs().maxCoeff(), 1e-18)
        << static_cast<int>(kind);
  }
  RobotParams robot;
  const VelocityModel vel(robot, kDt);
  auto exact = Make(Kind::kKalman, vel, WalkSetup<2>(kVelocityW, kVelocityN));
  auto uncertain = Make(Kind::kKalman, vel, WalkSetup<2>(kVelocityW, kVelocityN));
  uncertain->SetInputCovariance(C);
  exact->Predict(u, 0.0);
  uncertain->Predict(u, 0.0);
  const Eigen::Matrix2d gvel = vel.gamma() * C * vel.gamma().transpose();
  // A few ulps of P's 2e-3-sized entries, from which the 1e-9-sized term is told apart.
  EXPECT_LT((uncertain->covariance() - exact->covariance() - gvel).cwiseAbs().maxCoeff(),
            8 * std::numeric_limits<double>::epsilon() * exact->covariance().maxCoeff());
  EXPECT_GT(gvel.maxCoeff(),
            1e3 * 8 * std::numeric_limits<double>::epsilon() * exact->covariance().maxCoeff());
}

TEST(AdaptiveSlidingInnovationFilter, TheBoundaryAfterASwitchIsItsOwnSetting) {
  const VelocityModel vel(RobotParams{}, kDt);
  FilterParams<2> p;
  p.process_cov = kVelocityW;
  p.meas_cov = kVelocityN;
  p.initial_state = Eigen::Vector2d(0.3, -0.2);
  p.initial_cov = kVelocityW;
  p.fixed_boundary = Eigen::Vector2d(0.05, 0.08);
  p.switched_boundary = Eigen::Vector2d(0.4, 0.0);  // v: its own; omega: delta_fix
  auto f = MakeFilter(FilterKind::kAdaptiveSlidingInnovation, vel, p, "test");
  const Eigen::Vector2d zero_tau(0.0, 0.0);
  f->Predict(zero_tau, kDt);
  const Eigen::Vector2d prior = f->state();
  const Eigen::Vector2d r(0.3, 0.02);  // v far beyond delta_fix / K: switched
  f->Update(prior + r);
  ASSERT_TRUE(f->switched());
  const Eigen::Vector2d k(std::min(0.3 / 0.4, 1.0), std::min(0.02 / 0.08, 1.0));
  EXPECT_LT((f->state() - (prior + k.cwiseProduct(r))).norm(), 1e-15);
  // InnovationSdBoundary is c sqrt(S_ii), S_ii = N_ii / (1 - K_ss,i): the innovation's sd.
  const Eigen::Vector2d d = InnovationSdBoundary<2>(kVelocityW, kVelocityN, 4.0);
  for (int i = 0; i < 2; ++i) {
    const double pm =
        0.5 * (kVelocityW(i, i) + std::sqrt(kVelocityW(i, i) * kVelocityW(i, i) +
                                            4.0 * kVelocityW(i, i) * kVelocityN(i, i)));
    EXPECT_NEAR(d[i], 4.0 * std::sqrt(pm + kVelocityN(i, i)), 1e-15) << i;
  }
}

}  // namespace
}  // namespace biotrack
