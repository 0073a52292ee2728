// The filters a config builds: the covariances a filter assumes, faults reaching only their
// model, and the checks the factory makes. (The order in which the runtime runs them is checked
// in tests/runtime/controller_test.cc.)

#include <cmath>

#include <gtest/gtest.h>

#include "biotrack/config/config.h"
#include "biotrack/config/estimation.h"
#include "biotrack/core/error.h"

namespace biotrack {
namespace {

TEST(StateEstimator, AFilterAssumesItsOwnCovariancesWhenGiven) {
  // A KF that assumes N' = 4 N (mis-specified) reaches the Riccati steady state of what it
  // assumes, not of the truth: P = P- N' / (P- + N') with P- = (W + sqrt(W^2 + 4 W N')) / 2.
  NoiseModelConfig truth;
  truth.process_cov = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();
  truth.meas_cov = Eigen::Vector2d(1e-4, 1e-4).asDiagonal();
  FilterConfig f;
  f.type = FilterConfig::Type::kKf;
  f.meas_cov = Eigen::Vector2d(4e-4, 4e-4).asDiagonal();
  const auto kf = MakeVelocityFilter(f, truth, RobotParams{}, 0.01, {}, Eigen::Vector2d::Zero());
  for (int k = 0; k < 2000; ++k) {
    kf->Predict(Eigen::Vector2d::Zero(), 0.01 * k);
    kf->Update(Eigen::Vector2d::Zero());
  }
  const double w = 1e-4, n = 4e-4;
  const double prior = 0.5 * (w + std::sqrt(w * w + 4 * w * n));
  const double expected = prior * n / (prior + n);
  // Converged to rounding after 2000 steps (geometric rate (1 - K)^2).
  EXPECT_NEAR(kf->covariance()(0, 0), expected, 1e-12 * expected);
  EXPECT_NEAR(kf->covariance()(1, 1), expected, 1e-12 * expected);
}

// post_switch_c sets the boundary after a switch to c sqrt(S_ii) of what the filter assumes
// (S_ii = P-_ii + N_ii at the Riccati steady state); 0 makes it the switch's own (0 entries:
// fixed_boundary is used); absent, it is the default c = 4.
TEST(StateEstimator, PostSwitchCSetsTheBoundaryAfterASwitch) {
  NoiseModelConfig truth;
  truth.process_cov = Eigen::Vector2d(1e-6, 4e-6).asDiagonal();
  truth.meas_cov = Eigen::Vector2d(1e-4, 2e-4).asDiagonal();
  FilterConfig f;
  f.type = FilterConfig::Type::kAsif;
  const FilterParams<2> absent = VelocityFilterParams(f, truth, Eigen::Vector2d::Zero());
  f.post_switch_c = 0.0;
  EXPECT_EQ(VelocityFilterParams(f, truth, Eigen::Vector2d::Zero()).switched_boundary,
            Eigen::Vector2d::Zero());
  f.post_switch_c = 4.0;
  const FilterParams<2> p = VelocityFilterParams(f, truth, Eigen::Vector2d::Zero());
  EXPECT_EQ(absent.switched_boundary, p.switched_boundary);
  EXPECT_EQ(kDefaultPostSwitchC, 4.0);
  for (int i = 0; i < 2; ++i) {
    const double w = truth.process_cov(i, i), n = truth.meas_cov(i, i);
    const double prior = 0.5 * (w + std::sqrt(w * w + 4 * w * n));
    // A few roundings of numbers of order sqrt(1e-4): 1e-15 relative.
    EXPECT_NEAR(p.switched_boundary[i], 4.0 * std::sqrt(prior + n), 1e-15 * p.switched_boundary[i]);
  }
}

TEST(StateEstimator, FaultsReachOnlyTheirModel) {
  // A velocity fault changes the velocity filter's prediction and leaves the pose filter's.
  std::vector<FaultConfig> faults(1);
  faults[0].at = 0.0;
  faults[0].model = FaultConfig::Model::kVelocity;
  faults[0].factors = {1.5, 1.5};
  NoiseConfig noise;
  FilterConfig vf, pf;
  vf.type = FilterConfig::Type::kKf;
  pf.type = FilterConfig::Type::kEkf;
  const Eigen::Vector2d q0(1.0, 0.5);
  const Eigen::Vector3d p0(1.0, 2.0, 0.3);
  auto v_ok = MakeVelocityFilter(vf, noise.velocity, RobotParams{}, 0.01, {}, q0);
  auto v_bad = MakeVelocityFilter(vf, noise.velocity, RobotParams{}, 0.01, faults, q0);
  auto p_ok = MakePoseFilter(pf, noise.pose, 0.01, {}, p0);
  auto p_bad = MakePoseFilter(pf, noise.pose, 0.01, faults, p0);
  for (auto* f : {v_ok.get(), v_bad.get()}) f->Predict(Eigen::Vector2d::Zero(), 0.0);
  for (auto* f : {p_ok.get(), p_bad.get()}) f->Predict(Eigen::Vector2d(1.0, 0.1), 0.0);
  EXPECT_TRUE(v_bad->state().isApprox(1.5 * q0, 1e-15));
  EXPECT_TRUE(v_ok->state() == q0);
  EXPECT_TRUE(p_bad->state() == p_ok->state());
}

TEST(StateEstimator, RejectsAUkfWithoutSpread) {
  // alpha^2 (n + kappa) must be > 0: kappa = -3 with n = 3 collapses every sigma point.
  NoiseConfig noise;
  FilterConfig pf;
  pf.type = FilterConfig::Type::kUkf;
  pf.ukf_kappa = -3.0;
  EXPECT_THROW(MakePoseFilter(pf, noise.pose, 0.01, {}, Eigen::Vector3d::Zero()), InputError);
  pf.ukf_kappa = 0.0;
  EXPECT_NE(MakePoseFilter(pf, noise.pose, 0.01, {}, Eigen::Vector3d::Zero()), nullptr);
  pf.type = FilterConfig::Type::kNone;
  EXPECT_EQ(MakePoseFilter(pf, noise.pose, 0.01, {}, Eigen::Vector3d::Zero()), nullptr);
}

}  // namespace
}  // namespace biotrack
