// Recovery of known covariances by fit-noise's two methods on logs from the tests' own generator
// (noise_log_generator.h), for both models.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <yaml-cpp/yaml.h>

#include "biotrack/config/config_io.h"
#include "noise_log_generator.h"

namespace biotrack {
namespace {

using testing::Diag;
using testing::GeneratePoseLog;
using testing::GenerateVelocityLog;

// Every entry within 4 standard errors of the truth: a correct fit fails one such check with
// probability 6e-5 (normal tail), so a failure means a biased estimate or a too-small standard
// error. The standard error itself must be a useful size (the bound below), so the check cannot
// pass by reporting huge errors.
void ExpectRecovered(const NoiseFitResult& r, const Eigen::MatrixXd& w, const Eigen::MatrixXd& n,
                     double max_relative_se, bool off_diagonal = false) {
  ASSERT_TRUE(r.converged) << r.message;
  for (int i = 0; i < w.rows(); ++i)
    for (int j = 0; j <= i; ++j) {
      if (i != j && !off_diagonal) continue;
      for (int which = 0; which < 2; ++which) {
        const double truth = which ? n(i, j) : w(i, j);
        const double est = which ? r.meas_cov(i, j) : r.process_cov(i, j);
        const double se = which ? r.meas_cov_stderr(i, j) : r.process_cov_stderr(i, j);
        const std::string what = std::string(which ? "N" : "W") + "(" + std::to_string(i) + "," +
                                 std::to_string(j) + ")";
        EXPECT_LE(std::abs(est - truth), 4.0 * se) << what << " est " << est << " truth " << truth;
        EXPECT_GT(se, 0.0) << what;
        const double size = std::sqrt((which ? n : w)(i, i) * (which ? n : w)(j, j));
        EXPECT_LT(se, max_relative_se * size) << what;
      }
    }
}

TEST(NoiseFitRecovery, VelocityDiagonalMle) {
  const RobotParams robot;
  const Eigen::MatrixXd w = Diag({2e-4, 5e-5}), n = Diag({1e-4, 4e-4});
  const NoiseLog log = GenerateVelocityLog(robot, w, n, 4000, 11);
  NoiseFitOptions o;
  const NoiseFitResult r = FitNoise(log, o);
  std::printf("%s", NoiseFitSummary(r).c_str());
  // With 4000 samples the relative standard errors are a few percent (about 3-8 % here).
  ExpectRecovered(r, w, n, 0.15);
}

TEST(NoiseFitRecovery, PoseDiagonalMle) {
  const Eigen::MatrixXd w = Diag({2e-8, 1e-8, 4e-9}), n = Diag({1e-7, 2e-7, 4e-8});
  const NoiseLog log = GeneratePoseLog(w, n, 4000, 12);
  const NoiseFitResult r = FitNoise(log, NoiseFitOptions{});
  std::printf("%s", NoiseFitSummary(r).c_str());
  ExpectRecovered(r, w, n, 0.3);
}

TEST(NoiseFitRecovery, VelocityAls) {
  const RobotParams robot;
  const Eigen::MatrixXd w = Diag({2e-4, 5e-5}), n = Diag({1e-4, 4e-4});
  const NoiseLog log = GenerateVelocityLog(robot, w, n, 4000, 11);
  NoiseFitOptions o;
  o.method = NoiseFitMethod::kAls;
  const NoiseFitResult r = FitNoise(log, o);
  std::printf("%s", NoiseFitSummary(r).c_str());
  ExpectRecovered(r, w, n, 0.3);
}

TEST(NoiseFitRecovery, PoseAls) {
  const Eigen::MatrixXd w = Diag({2e-8, 1e-8, 4e-9}), n = Diag({1e-7, 2e-7, 4e-8});
  const NoiseLog log = GeneratePoseLog(w, n, 4000, 12);
  NoiseFitOptions o;
  o.method = NoiseFitMethod::kAls;
  const NoiseFitResult r = FitNoise(log, o);
  std::printf("%s", NoiseFitSummary(r).c_str());
  ExpectRecovered(r, w, n, 0.5);
}

TEST(NoiseFitRecovery, VelocityFullMle) {
  const RobotParams robot;
  Eigen::MatrixXd w(2, 2), n(2, 2);
  w << 2e-4, 6e-5, 6e-5, 8e-5;
  n << 1e-4, -8e-5, -8e-5, 4e-4;
  const NoiseLog log = GenerateVelocityLog(robot, w, n, 4000, 13);
  NoiseFitOptions o;
  o.full = true;
  const NoiseFitResult r = FitNoise(log, o);
  std::printf("%s", NoiseFitSummary(r).c_str());
  ExpectRecovered(r, w, n, 0.2, true);
}

TEST(NoiseFitRecovery, PoseFullMle) {
  Eigen::MatrixXd w(3, 3), n(3, 3);
  w << 2e-8, 5e-9, 0, 5e-9, 1e-8, 0, 0, 0, 4e-9;
  n << 1e-7, 0, 2e-8, 0, 2e-7, 0, 2e-8, 0, 4e-8;
  const NoiseLog log = GeneratePoseLog(w, n, 4000, 14);
  NoiseFitOptions o;
  o.full = true;
  const NoiseFitResult r = FitNoise(log, o);
  std::printf("%s", NoiseFitSummary(r).c_str());
  ExpectRecovered(r, w, n, 0.5, true);
}

}  // namespace
}  // namespace biotrack
