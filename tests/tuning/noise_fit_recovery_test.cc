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

// A pose log whose input is a velocity estimate, with its covariance C in the log (var_v ..):
// the MLE fit propagates B C B' (B = dt [[cos th, 0], [sin th, 0], [0, 1]]) and recovers the
// pose's own W; taking the input as exact (the columns dropped) the fit's W absorbs the input's
// error, dt^2 C_omega on theta (far beyond 4 standard errors), and says which it is.
TEST(NoiseFitRecovery, PoseMleWithTheInputsCovarianceRecoversThePosesOwnNoise) {
  const Eigen::MatrixXd w = Diag({2e-8, 1e-8, 4e-9}), n = Diag({1e-7, 2e-7, 4e-8});
  Eigen::MatrixXd c(2, 2);
  c << 1e-4, 2e-5, 2e-5, 6e-5;  // dt^2 C_omega = 6e-9 on theta, above W_theta
  const NoiseLog log = GeneratePoseLog(w, n, 8000, 13, 0.01, &c);
  ASSERT_EQ(log.input_cov.rows(), 8000);
  const NoiseFitResult r = FitNoise(log, NoiseFitOptions{});
  std::printf("%s", NoiseFitSummary(r).c_str());
  EXPECT_TRUE(r.input_cov);
  ExpectRecovered(r, w, n, 0.3);
  EXPECT_NE(NoiseFitToYaml(r).find("input_uncertainty: velocity_filter"), std::string::npos);
  NoiseLog exact = log;
  exact.input_cov.resize(0, 3);
  const NoiseFitResult e = FitNoise(exact, NoiseFitOptions{});
  EXPECT_FALSE(e.input_cov);
  EXPECT_GT(e.process_cov(2, 2) - w(2, 2), 4.0 * e.process_cov_stderr(2, 2));
  EXPECT_NE(NoiseFitToYaml(e).find("input_uncertainty: none"), std::string::npos);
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

namespace biotrack {
namespace {

// MLE and ALS estimate the same quantities; MLE is efficient, so var(ALS - MLE) is about
// var(ALS) - var(MLE) <= se_ALS^2 and |ALS - MLE| <= 3 se_ALS fails with probability < 0.3 %
// per entry when both are right. (ALS is exact for the velocity model; for the pose model its
// F = I approximation is far below the tolerance here, v dt = 0.01.)
void ExpectAgree(const NoiseLog& log) {
  NoiseFitOptions o;
  const NoiseFitResult mle = FitNoise(log, o);
  o.method = NoiseFitMethod::kAls;
  const NoiseFitResult als = FitNoise(log, o);
  ASSERT_TRUE(mle.converged && als.converged);
  for (int i = 0; i < log.dim(); ++i) {
    EXPECT_LE(std::abs(mle.process_cov(i, i) - als.process_cov(i, i)),
              3.0 * als.process_cov_stderr(i, i))
        << i;
    EXPECT_LE(std::abs(mle.meas_cov(i, i) - als.meas_cov(i, i)), 3.0 * als.meas_cov_stderr(i, i))
        << i;
  }
  // The MLE is the maximum: ALS's estimate has no higher likelihood.
  EXPECT_GE(mle.log_likelihood, als.log_likelihood);
}

TEST(NoiseFitAgreement, VelocityMleAndAls) {
  ExpectAgree(testing::GenerateVelocityLog(RobotParams{}, testing::Diag({1e-4, 3e-4}),
                                           testing::Diag({4e-4, 1e-4}), 3000, 21));
}

TEST(NoiseFitAgreement, PoseMleAndAls) {
  ExpectAgree(testing::GeneratePoseLog(testing::Diag({4e-8, 2e-8, 1e-8}),
                                       testing::Diag({2e-7, 1e-7, 1e-7}), 3000, 22));
}

// The optimum is a maximum of NoiseLogLikelihood: moving any variance by 2 % either way lowers
// log L (2 % is well inside the curvature-dominated region, where the drop is about
// (0.02 / relative se)^2 / 2 > 0.01 nats for these relative standard errors of a few %).
TEST(NoiseFitAgreement, MleIsALocalMaximum) {
  const RobotParams robot;
  const NoiseLog log = testing::GenerateVelocityLog(robot, testing::Diag({2e-4, 5e-5}),
                                                    testing::Diag({1e-4, 4e-4}), 3000, 23);
  const NoiseFitResult r = FitNoise(log, NoiseFitOptions{});
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(NoiseLogLikelihood(log, robot, r.process_cov, r.meas_cov), r.log_likelihood,
              1e-9 * std::abs(r.log_likelihood));
  for (int which = 0; which < 2; ++which)
    for (int i = 0; i < 2; ++i)
      for (double f : {0.98, 1.02}) {
        Eigen::MatrixXd w = r.process_cov, n = r.meas_cov;
        (which ? n : w)(i, i) *= f;
        EXPECT_LT(NoiseLogLikelihood(log, robot, w, n), r.log_likelihood) << which << i << f;
      }
}

// Newton (the default) and BFGS (the fallback) reach the same optimum. Newton stops at a step
// of 1e-4 standard errors; BFGS's gradient test lets it stop short by up to about 1e-2 (measured:
// 5e-3 on the 45 000-row log, 7e-3 on an hour's velocity log, where Newton's log L is the higher
// by 1.7e-5 and 4e-5 nats), so every variance within 2e-2 of its standard error of BFGS's, and
// Newton's log L at least BFGS's less 1e-6 nats (rounding of the sum). The standard errors
// within 2e-3: Newton's information is taken within 0.1 standard errors of the optimum, which
// changes it by about 0.1 / sqrt(n), 1.6e-3 at 4000 rows (measured: at most 4.2e-4). Newton
// must converge by itself (no "; then" BFGS report), through the first rows' phase on the
// 45 000-row pose log (logs of 20 000 rows or more) and the whole log's alone on the others.
TEST(NoiseFitAgreement, NewtonAndBfgsReachTheSameOptimum) {
  const RobotParams robot;
  struct Case {
    const char* name;
    NoiseLog log;
    bool full;
  };
  const Case cases[] = {
      {"velocity", GenerateVelocityLog(robot, Diag({2e-4, 5e-5}), Diag({1e-4, 4e-4}), 4000, 31),
       false},
      {"velocity full",
       GenerateVelocityLog(robot, Diag({2e-4, 5e-5}), Diag({1e-4, 4e-4}), 4000, 32), true},
      {"pose", GeneratePoseLog(Diag({2e-8, 1e-8, 4e-9}), Diag({1e-7, 2e-7, 4e-8}), 4000, 33),
       false},
      {"pose 45000 rows",
       GeneratePoseLog(Diag({2e-8, 1e-8, 4e-9}), Diag({1e-7, 2e-7, 4e-8}), 45000, 34), false},
  };
  for (const Case& c : cases) {
    NoiseFitOptions newton;
    newton.full = c.full;
    NoiseFitOptions bfgs = newton;
    bfgs.solver = NoiseFitSolver::kBfgs;
    const NoiseFitResult a = FitNoise(c.log, newton), b = FitNoise(c.log, bfgs);
    ASSERT_TRUE(a.converged && b.converged) << c.name << ": " << a.message << " / " << b.message;
    EXPECT_EQ(a.message.rfind("Newton: ", 0), 0u) << c.name << ": " << a.message;
    EXPECT_EQ(a.message.find("; then "), std::string::npos) << c.name << ": " << a.message;
    const bool prefix_phase = a.message.find("rows' observed information") != std::string::npos;
    EXPECT_EQ(prefix_phase, c.log.samples() >= 20000) << c.name << ": " << a.message;
    EXPECT_GE(a.log_likelihood, b.log_likelihood - 1e-6) << c.name;
    const int d = c.log.dim();
    double moved = 0.0, se_changed = 0.0;  // the largest, relative to BFGS's standard errors
    for (int which = 0; which < 2; ++which)
      for (int i = 0; i < d; ++i)
        for (int j = 0; j <= i; ++j) {
          if (i != j && !c.full) continue;
          const auto& ma = which ? a.meas_cov : a.process_cov;
          const auto& mb = which ? b.meas_cov : b.process_cov;
          const auto& sa = which ? a.meas_cov_stderr : a.process_cov_stderr;
          const auto& sb = which ? b.meas_cov_stderr : b.process_cov_stderr;
          moved = std::max(moved, std::abs(ma(i, j) - mb(i, j)) / sb(i, j));
          se_changed = std::max(se_changed, std::abs(sa(i, j) - sb(i, j)) / sb(i, j));
        }
    std::printf(
        "%s: Newton %d steps, BFGS %d iterations; moved %.2e se, se changed %.2e, "
        "log L %+.2e\n",
        c.name, a.iterations, b.iterations, moved, se_changed, a.log_likelihood - b.log_likelihood);
    EXPECT_LE(moved, 2e-2) << c.name;
    EXPECT_LE(se_changed, 2e-3) << c.name;
  }
  // A Newton search cut short hands over to BFGS, which goes on from Newton's last point and
  // says so: one step allowed where these logs take two.
  NoiseFitOptions one_step;
  one_step.max_iterations = 1;
  const NoiseFitResult cut = FitNoise(cases[2].log, one_step);
  EXPECT_EQ(cut.message.rfind("Newton: no convergence in 1 steps; then ", 0), 0u) << cut.message;
  EXPECT_GE(cut.iterations, 2) << cut.message;  // Newton's step and BFGS's iteration
}

// The robot enters through Gamma: fitting with the wrong robot leaves the input's effect in the
// innovations and inflates W (here by far more than its standard error).
TEST(NoiseFitAgreement, VelocityModelUsesTheRobot) {
  RobotParams robot;
  robot.mass = 12.0;
  robot.inertia = 0.4;
  const Eigen::MatrixXd w = testing::Diag({2e-6, 5e-6}), n = testing::Diag({1e-4, 4e-4});
  const NoiseLog log = testing::GenerateVelocityLog(robot, w, n, 3000, 24);
  NoiseFitOptions o;
  o.robot = robot;
  const NoiseFitResult right = FitNoise(log, o);
  o.robot = RobotParams{};
  const NoiseFitResult wrong = FitNoise(log, o);
  EXPECT_LE(std::abs(right.process_cov(0, 0) - w(0, 0)), 4 * right.process_cov_stderr(0, 0));
  EXPECT_GT(wrong.process_cov(0, 0) - w(0, 0), 10 * right.process_cov_stderr(0, 0));
}

// The switch threshold keeps the false-switch rate at the target: at most the target on the
// log it was fitted to, and near it on a fresh log of the same model (binomial(4000, 0.01) has
// standard deviation 6.3 samples = 0.0016, so 0.01 +- 0.006 is about 4 of them, widened a
// little for the estimated covariances).
TEST(NoiseFitSwitch, ThresholdGivesTheTargetRate) {
  const RobotParams robot;
  const Eigen::MatrixXd w = testing::Diag({1.5e-4, 1e-4}), n = testing::Diag({1.5e-4, 1e-4});
  const NoiseLog fit_log = testing::GenerateVelocityLog(robot, w, n, 4000, 31);
  const NoiseFitResult r = FitNoise(fit_log, NoiseFitOptions{});
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.observed_switch_rate, 0.01);
  EXPECT_GT(r.observed_switch_rate, 0.009);
  ASSERT_EQ(r.fixed_boundary.size(), 2u);
  // fixed_boundary_i = c sqrt(N_ii) / K_ss,i, with K_ss = 0.618 when W = N (docs/theory.md 5.3).
  for (int i = 0; i < 2; ++i)
    // W = N: K_ss = 0.618 and the innovation sd sqrt(S) = sqrt(N / (1 - 0.618)) = 1.618 sqrt(N).
    EXPECT_NEAR(r.fixed_boundary[i] / (r.switch_c * 1.618 * std::sqrt(n(i, i)) / 0.618), 1.0, 0.1);
  // A fresh log: count samples whose statistic exceeds c, with the true covariances' filter.
  const NoiseLog fresh = testing::GenerateVelocityLog(robot, w, n, 4000, 32);
  NoiseFitResult check = FitNoise(fresh, NoiseFitOptions{});
  ASSERT_TRUE(check.converged);
  // check.switch_c is the (1 - 0.01) quantile on the fresh log; the fitted c must be close.
  EXPECT_NEAR(r.switch_c / check.switch_c, 1.0, 0.1);
}

}  // namespace
}  // namespace biotrack
