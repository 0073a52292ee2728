// Are the standard errors honest? Over 20 seeds, about 95 % of the true values must lie within
// two reported standard errors of the estimates, and the reported standard errors must match the
// actual scatter of the estimates.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "noise_log_generator.h"

namespace biotrack {
namespace {

using testing::Diag;

struct Coverage {
  int values = 0, outside = 0;
  double sum_z2 = 0.0;
};

Coverage RunSeeds(const std::function<NoiseLog(std::uint64_t)>& make, const Eigen::MatrixXd& w,
                  const Eigen::MatrixXd& n, NoiseFitMethod method, bool full = false) {
  Coverage c;
  NoiseFitOptions o;
  o.method = method;
  o.full = full;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const NoiseFitResult r = FitNoise(make(1000 + seed), o);
    EXPECT_TRUE(r.converged) << r.message;
    for (int i = 0; i < w.rows(); ++i)
      for (int j = full ? 0 : i; j <= i; ++j)
        for (int which = 0; which < 2; ++which) {
          const double z = which ? (r.meas_cov(i, j) - n(i, j)) / r.meas_cov_stderr(i, j)
                                 : (r.process_cov(i, j) - w(i, j)) / r.process_cov_stderr(i, j);
          ++c.values;
          c.outside += std::abs(z) > 2.0;
          c.sum_z2 += z * z;
        }
  }
  std::printf("%d of %d true values outside 2 standard errors; rms(error / stderr) = %.3f\n",
              c.outside, c.values, std::sqrt(c.sum_z2 / c.values));
  return c;
}

// Tolerances. With honest standard errors the number of misses is binomial(values, 0.05):
// for 80 values (velocity) P(misses >= 11) = 0.0021, for 120 (pose) P(misses >= 14) = 0.0028,
// so those are the limits. rms(error / stderr) must be 1; over 80-120 values pooled its
// sampling spread is about 1/sqrt(2 values) = 6-8 %, and [0.75, 1.3] is more than 3 of those
// either side: a standard error 30 % too small or too large fails.
void ExpectHonest(const Coverage& c, int max_outside) {
  EXPECT_LE(c.outside, max_outside);
  const double rms = std::sqrt(c.sum_z2 / c.values);
  EXPECT_GT(rms, 0.75);
  EXPECT_LT(rms, 1.3);
}

TEST(NoiseFitCoverage, VelocityMle) {
  const RobotParams robot;
  const Eigen::MatrixXd w = Diag({2e-4, 5e-5}), n = Diag({1e-4, 2e-4});
  auto make = [&](std::uint64_t s) { return testing::GenerateVelocityLog(robot, w, n, 2000, s); };
  ExpectHonest(RunSeeds(make, w, n, NoiseFitMethod::kMle), 10);
}

TEST(NoiseFitCoverage, PoseMle) {
  const Eigen::MatrixXd w = Diag({5e-8, 3e-8, 2e-8}), n = Diag({1e-7, 2e-7, 5e-8});
  auto make = [&](std::uint64_t s) { return testing::GeneratePoseLog(w, n, 1500, s); };
  ExpectHonest(RunSeeds(make, w, n, NoiseFitMethod::kMle), 13);
}

// Full covariances: 3 entries per matrix, 120 values, the same limit as the pose model's.
TEST(NoiseFitCoverage, VelocityFullMle) {
  const RobotParams robot;
  Eigen::MatrixXd w(2, 2), n(2, 2);
  w << 2e-4, 5e-5, 5e-5, 8e-5;
  n << 1e-4, -6e-5, -6e-5, 3e-4;
  auto make = [&](std::uint64_t s) { return testing::GenerateVelocityLog(robot, w, n, 2000, s); };
  ExpectHonest(RunSeeds(make, w, n, NoiseFitMethod::kMle, true), 13);
}

TEST(NoiseFitCoverage, VelocityAls) {
  const RobotParams robot;
  const Eigen::MatrixXd w = Diag({2e-4, 5e-5}), n = Diag({1e-4, 2e-4});
  auto make = [&](std::uint64_t s) { return testing::GenerateVelocityLog(robot, w, n, 2000, s); };
  ExpectHonest(RunSeeds(make, w, n, NoiseFitMethod::kAls), 10);
}

}  // namespace
}  // namespace biotrack
