// biotrack fit-model's fitter: the held-torque discretisation against RK4, the filter's
// likelihood against the dense Gaussian density, recovery of a known robot (with friction and
// bias) from the tests' own generator, coverage of the standard errors over 20 seeds, refusal
// of logs that do not identify a parameter, and the Ljung-Box statistic's chi-square tail.

#include <gtest/gtest.h>

#include <array>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include <ceres/jet.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "biotrack/core/error.h"
#include "biotrack/tuning/model_fit.h"
#include "model_log_generator.h"

namespace biotrack {
namespace {

using testing::DefaultTruth;
using testing::GenerateModelLog;
using testing::ModelTruth;

ModelFitOptions OptionsFor(const ModelTruth& t) {
  ModelFitOptions o;
  o.robot = t.robot;
  // The user's belief: 30 % off in mass and inertia, no friction, no bias.
  o.robot.mass = 1.3 * t.robot.mass;
  o.robot.inertia = 0.7 * t.robot.inertia;
  return o;
}

double Gain(const RobotParams& r, int c) {
  return c == 0 ? 1.0 / (r.mass * r.wheel_radius) : r.half_track / (r.inertia * r.wheel_radius);
}

TEST(ModelFit, HoldFactorIsSmoothThroughZeroAndMatchesTheClosedForm) {
  // phi(z) = (1 - e^-z) / z: phi(0) = 1, phi'(0) = -1/2; on both sides of the series' switch
  // at |z| = 1e-2 it equals the closed form to rounding (a few ulps: 2e-15 relative).
  EXPECT_DOUBLE_EQ(HoldFactor(0.0), 1.0);
  for (double z :
       {-0.5, -1e-2 - 1e-9, -1e-2 + 1e-9, -1e-6, 1e-6, 1e-2 - 1e-9, 1e-2 + 1e-9, 0.3, 4.0}) {
    // expm1 in long double: no cancellation, a 64-bit mantissa.
    const double exact = static_cast<double>(-std::expm1(-static_cast<long double>(z)) / z);
    EXPECT_NEAR(HoldFactor(z), exact, 2e-15 * std::abs(exact)) << z;
  }
  using J = ceres::Jet<double, 1>;
  // d phi / dz = (e^-z (1 + z) - 1) / z^2, -1/2 at 0; the expm1 branch's derivative loses
  // eps / z^2 at most (2e-12 at the switch), the series' is exact to 2e-16.
  EXPECT_NEAR(HoldFactor(J(0.0, 0)).v[0], -0.5, 1e-15);
  for (double z : {-1e-2 - 1e-9, -1e-2 + 1e-9, 1e-3, 1e-2 - 1e-9, 1e-2 + 1e-9, 0.7}) {
    const double exact = (std::exp(-z) * (1.0 + z) - 1.0) / (z * z);
    EXPECT_NEAR(HoldFactor(J(z, 0)).v[0], exact, 1e-10) << z;
  }
}

TEST(ModelFit, HeldTorqueStepMatchesFineRk4) {
  // The exact sampled plant x_k = a x + (1 - a) / b (g u + d), a = e^{-b dt}, against RK4 with
  // 2000 substeps (local error ~ (b h)^5 / 120, below 1e-20): agreement to 1e-13 relative, for
  // zero, tiny, moderate and strong friction.
  const double dt = 0.02, g = 1.7, u = 0.8, d = -0.25, x0 = 0.4;
  for (double b : {0.0, 1e-12, 1e-7, 0.01, 0.6, 3.0, 40.0}) {
    double a, c;
    HoldCoefficients(b, dt, &a, &c);
    const double closed = a * x0 + c * (g * u + d);
    const double rk4 = testing::Rk4Hold(x0, g, u, b, d, dt, 2000);
    EXPECT_NEAR(closed, rk4, 1e-13 * std::abs(rk4)) << "b = " << b;
  }
}

TEST(ModelFit, FilterLikelihoodEqualsTheDenseGaussianDensity) {
  // With x_0 | z_0 ~ N(z_0, N) (the filter's start), z_1..z_{n-1} are jointly Gaussian:
  //   mean_k = a^k z_0 + sum_{i<=k} a^{k-i} c (g u_i + d)
  //   cov_jk = a^{j+k} N + sum_{i<=min(j,k)} a^{j-i} a^{k-i} W + [j = k] N.
  // -log L from the scalar Kalman filter must equal the dense density to rounding.
  ModelTruth t = DefaultTruth();
  const NoiseLog log = GenerateModelLog(t, 40, 3, 0.05);
  const int n = log.samples();
  for (int c = 0; c < 2; ++c) {
    const double g = 1.1 * Gain(t.robot, c), b = 0.8, d = 0.2, w = 3e-4, nm = 2e-4;
    double a, cc;
    HoldCoefficients(b, log.sample_time, &a, &cc);
    Eigen::VectorXd mean(n - 1), z(n - 1);
    Eigen::MatrixXd cov(n - 1, n - 1);
    for (int k = 1; k < n; ++k) {
      const double uk =
          c == 0 ? log.inputs(k, 0) + log.inputs(k, 1) : log.inputs(k, 1) - log.inputs(k, 0);
      mean[k - 1] = (k == 1 ? log.measurements(0, c) : mean[k - 2]) * a + cc * (g * uk + d);
      z[k - 1] = log.measurements(k, c);
    }
    for (int j = 1; j < n; ++j)
      for (int k = 1; k < n; ++k) {
        double s = std::pow(a, j + k) * nm + (j == k ? nm : 0.0);
        for (int i = 1; i <= std::min(j, k); ++i) s += std::pow(a, j - i + k - i) * w;
        cov(j - 1, k - 1) = s;
      }
    const Eigen::LLT<Eigen::MatrixXd> llt(cov);
    const Eigen::VectorXd r = z - mean;
    const Eigen::MatrixXd l = llt.matrixL();
    const double logdet = 2.0 * l.diagonal().array().log().sum();
    const double dense =
        0.5 * (logdet + r.dot(llt.solve(r)) + (n - 1) * std::log(2.0 * 3.14159265358979323846));
    const double kf = ModelChannelNegLogLikelihood(log, t.robot, c, g, b, d, w, nm);
    EXPECT_NEAR(kf, dense, 1e-9 * std::abs(dense)) << "channel " << c;
  }
}

// Recovery on a known truth: 6000 samples at 10 ms (60 s of random torque steps).
TEST(ModelFit, RecoversAKnownRobotWithFrictionAndBias) {
  const ModelTruth t = DefaultTruth();
  const NoiseLog log = GenerateModelLog(t, 6000, 11);
  // The documented pairing pinned, so the fit scores every row (the likelihood check below
  // compares with the truth's over the whole log); the delay search is tested further down.
  ModelFitOptions o = OptionsFor(t);
  o.input_delay = 0;
  const ModelFitResult r = FitModel(log, o);
  EXPECT_EQ(r.skipped_rows, 0);
  ASSERT_TRUE(r.converged) << r.message;
  // Goals of the issue: mass and inertia within 3 %, friction within 10 %, covariances within
  // 20 %; every error within 4 standard errors.
  auto check = [](const char* name, double est, double se, double truth, double rel) {
    EXPECT_NEAR(est, truth, rel * std::abs(truth)) << name;
    EXPECT_LT(std::abs(est - truth), 4.0 * se) << name << " se " << se;
    EXPECT_GT(se, 0.0) << name;
  };
  check("mass", r.robot.mass, r.mass_stderr, t.robot.mass, 0.03);
  check("inertia", r.robot.inertia, r.inertia_stderr, t.robot.inertia, 0.03);
  for (int c = 0; c < 2; ++c) {
    check("friction", r.friction[c], r.friction_stderr[c], t.friction[c], 0.10);
    check("process_cov", r.process_cov[c], r.process_cov_stderr[c], t.process_var[c], 0.20);
    check("meas_cov", r.meas_cov[c], r.meas_cov_stderr[c], t.meas_var[c], 0.20);
    // The bias has no percentage goal: within 4 standard errors.
    EXPECT_LT(std::abs(r.bias[c] - t.bias[c]), 4.0 * r.bias_stderr[c]) << c;
    // The model is right: innovations white at the 0.1 % level (fails 1 in 1000 by chance).
    EXPECT_GT(r.whiteness[c].p_value, 1e-3) << c;
  }
  EXPECT_EQ(r.robot.half_track, t.robot.half_track);
  EXPECT_EQ(r.robot.wheel_radius, t.robot.wheel_radius);
  // The likelihood at the estimate is at least that at the truth (it is the maximum). Slack
  // 1e-6: the fit stops at a relative change of 1e-14 (model_fit.cc's function tolerance) and
  // the sum over the samples rounds at about 1e-16 a term; both stay below 1e-6 for any
  // log-likelihood under 1e8 in size, while a missed maximum is off by far more.
  double truth_ll = 0.0;
  for (int c = 0; c < 2; ++c)
    truth_ll -= ModelChannelNegLogLikelihood(log, t.robot, c, Gain(t.robot, c), t.friction[c],
                                             t.bias[c], t.process_var[c], t.meas_var[c]);
  EXPECT_GE(r.log_likelihood, truth_ll - 1e-6);
}

TEST(ModelFit, ZeroFrictionIsFittedThroughTheLimit) {
  // A frictionless robot: b = 0 sits inside the parameter space (a = 1, c = dt), the estimate
  // is within 4 standard errors of 0.
  ModelTruth t = DefaultTruth();
  t.friction = {0.0, 0.0};
  const ModelFitResult r = FitModel(GenerateModelLog(t, 3000, 5), OptionsFor(t));
  ASSERT_TRUE(r.converged) << r.message;
  for (int c = 0; c < 2; ++c) EXPECT_LT(std::abs(r.friction[c]), 4.0 * r.friction_stderr[c]);
  EXPECT_NEAR(r.robot.mass, t.robot.mass, 4.0 * r.mass_stderr);
}

TEST(ModelFit, StandardErrorsCoverTheTruthOver20Seeds) {
  // 20 logs x 10 parameters: the share of |error| < 1.96 se should be 95 %; with 200 draws
  // (binomial sd 1.5 %) accept 88-100 %. The mean squared z-score should be 1 (its sd over 200
  // draws is about 0.1): accept 0.6-1.5.
  const ModelTruth t = DefaultTruth();
  int inside = 0, total = 0;
  double z2 = 0.0;
  for (int seed = 100; seed < 120; ++seed) {
    const ModelFitResult r = FitModel(GenerateModelLog(t, 2000, seed), OptionsFor(t));
    ASSERT_TRUE(r.converged) << seed << ": " << r.message;
    auto add = [&](double est, double se, double truth) {
      const double z = (est - truth) / se;
      inside += std::abs(z) < 1.96;
      z2 += z * z;
      ++total;
    };
    add(r.robot.mass, r.mass_stderr, t.robot.mass);
    add(r.robot.inertia, r.inertia_stderr, t.robot.inertia);
    for (int c = 0; c < 2; ++c) {
      add(r.friction[c], r.friction_stderr[c], t.friction[c]);
      add(r.bias[c], r.bias_stderr[c], t.bias[c]);
      add(r.process_cov[c], r.process_cov_stderr[c], t.process_var[c]);
      add(r.meas_cov[c], r.meas_cov_stderr[c], t.meas_var[c]);
    }
  }
  const double share = static_cast<double>(inside) / total;
  EXPECT_GE(share, 0.88);
  EXPECT_GT(z2 / total, 0.6);
  EXPECT_LT(z2 / total, 1.5);
}

std::string RefusalMessage(const NoiseLog& log, const ModelFitOptions& o) {
  try {
    FitModel(log, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The log of a robot whose torque held over [t_(k-1), t_k] is row k - delay's: the documented
// log's torque column moved up by `delay` rows (its last rows dropped).
NoiseLog Delayed(const NoiseLog& log, int delay) {
  NoiseLog d = log;
  const int n = log.samples() - delay;
  d.measurements = log.measurements.topRows(n);
  d.inputs = log.inputs.bottomRows(n);
  return d;
}

// Each delay 0..2 is found from the data (the most likely of 0..3 over the same rows) and the
// robot identified there within 4 standard errors, as in RecoversAKnownRobotWithFrictionAndBias;
// every other candidate is less likely over the same rows.
TEST(ModelFit, FindsTheInputDelayFromTheData) {
  const ModelTruth t = DefaultTruth();
  const NoiseLog base = GenerateModelLog(t, 6003, 11);
  for (int delay = 0; delay <= 2; ++delay) {
    const NoiseLog log = Delayed(base, delay);
    const ModelFitResult r = FitModel(log, OptionsFor(t));
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_EQ(r.input_delay, delay);
    EXPECT_FALSE(r.input_delay_pinned);
    EXPECT_EQ(r.skipped_rows, kMaxInputDelay);
    ASSERT_EQ(r.input_delay_log_likelihood.size(), static_cast<size_t>(kMaxInputDelay + 1));
    EXPECT_EQ(r.input_delay_log_likelihood[delay], r.log_likelihood);
    for (int d = 0; d <= kMaxInputDelay; ++d) {
      if (d == delay) continue;
      EXPECT_LT(r.input_delay_log_likelihood[d], r.log_likelihood) << d;
    }
    auto near = [&](const char* name, double est, double se, double truth) {
      EXPECT_LT(std::abs(est - truth), 4.0 * se) << name << " delay " << delay;
    };
    near("mass", r.robot.mass, r.mass_stderr, t.robot.mass);
    near("inertia", r.robot.inertia, r.inertia_stderr, t.robot.inertia);
    for (int c = 0; c < 2; ++c) {
      near("friction", r.friction[c], r.friction_stderr[c], t.friction[c]);
      near("bias", r.bias[c], r.bias_stderr[c], t.bias[c]);
    }
    // Pinned, the delay is the one given (and the first rows after it are scored).
    ModelFitOptions pinned = OptionsFor(t);
    pinned.input_delay = delay;
    const ModelFitResult p = FitModel(log, pinned);
    EXPECT_TRUE(p.input_delay_pinned);
    EXPECT_EQ(p.input_delay, delay);
    EXPECT_EQ(p.skipped_rows, delay);
    EXPECT_TRUE(p.input_delay_log_likelihood.empty());
  }
}

// A delay beyond the first candidates (a 50 ms pipeline at 100 Hz: 5 samples; 13) makes delay 3
// win at the edge, which used to be reported, with white innovations and confident wrong
// values: the search widens (3 -> 6 -> 12 -> 24) and finds it, and the robot is identified there
// within 4 standard errors. The last round's candidates are compared over the rows after its
// largest; the ones below it are NaN. A log too short to widen further says the delay may be
// longer.
TEST(ModelFit, ADelayBeyondTheFirstCandidatesIsFoundByWideningTheSearch) {
  const ModelTruth t = DefaultTruth();
  const NoiseLog base = GenerateModelLog(t, 6048, 11);
  for (const auto& [delay, widest, lowest] :
       {std::array<int, 3>{5, 6, 3}, std::array<int, 3>{13, 24, 12}}) {
    const NoiseLog log = Delayed(base, delay);
    const ModelFitResult r = FitModel(log, OptionsFor(t));
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_EQ(r.input_delay, delay);
    EXPECT_FALSE(r.input_delay_at_edge);
    EXPECT_EQ(r.skipped_rows, widest);
    ASSERT_EQ(r.input_delay_log_likelihood.size(), static_cast<size_t>(widest + 1));
    for (int d = 0; d <= widest; ++d) {
      if (d < lowest) {
        EXPECT_TRUE(std::isnan(r.input_delay_log_likelihood[d])) << d;
      } else if (d != delay) {
        EXPECT_LT(r.input_delay_log_likelihood[d], r.log_likelihood) << d;
      }
    }
    EXPECT_LT(std::abs(r.robot.mass - t.robot.mass), 4.0 * r.mass_stderr) << delay;
    EXPECT_LT(std::abs(r.robot.inertia - t.robot.inertia), 4.0 * r.inertia_stderr) << delay;
    EXPECT_EQ(ModelFitSummary(r).find("nan"), std::string::npos);  // only the compared ones
  }
  // 49 samples of delay: beyond the widest search, whose largest candidate (48) wins and says so.
  const ModelFitResult far = FitModel(Delayed(base, 49), OptionsFor(t));
  EXPECT_EQ(far.input_delay, kLongestInputDelay);
  EXPECT_TRUE(far.input_delay_at_edge);
  EXPECT_NE(ModelFitSummary(far).find("the delay may be longer"), std::string::npos);
}

// No differential torque: the heading channel cannot be identified, the forward one is. The
// fit gives the mass, b_v, d_v and the v noise within 4 standard errors and names the rest.
TEST(ModelFit, ALogWithoutDifferentialTorqueGivesTheForwardChannelAndNamesTheInertia) {
  const ModelTruth t = DefaultTruth();
  NoiseLog log = GenerateModelLog(t, 2000, 7);
  log.inputs.col(1) = log.inputs.col(0);  // tau_r = tau_l: the heading channel never driven
  const ModelFitResult r = FitModel(log, OptionsFor(t));
  EXPECT_TRUE(r.channel_identified[0]);
  EXPECT_FALSE(r.channel_identified[1]);
  EXPECT_LT(std::abs(r.robot.mass - t.robot.mass), 4.0 * r.mass_stderr);
  EXPECT_LT(std::abs(r.friction[0] - t.friction[0]), 4.0 * r.friction_stderr[0]);
  EXPECT_LT(std::abs(r.bias[0] - t.bias[0]), 4.0 * r.bias_stderr[0]);
  EXPECT_LT(std::abs(r.meas_cov[0] - t.meas_var[0]), 4.0 * r.meas_cov_stderr[0]);
  std::string all;
  for (const std::string& u : r.unidentified) all += u + "\n";
  EXPECT_NE(all.find("robot.inertia: channel omega is not identified"), std::string::npos) << all;
  EXPECT_NE(all.find("tau_r - tau_l"), std::string::npos) << all;
  EXPECT_EQ(all.find("robot.mass"), std::string::npos) << all;
  // model.yaml leaves the inertia out of robot: and gives the forward channel in partial:.
  const YAML::Node y = YAML::Load(ModelFitToYaml(r, "log.csv"));
  EXPECT_TRUE(y["robot"]["mass"]);
  EXPECT_FALSE(y["robot"]["inertia"]);
  EXPECT_FALSE(y["robot"]["viscous_friction"]);
  EXPECT_EQ(y["partial"]["robot.viscous_friction[0]"].as<double>(), r.friction[0]);
  EXPECT_EQ(y["fit"]["unidentified"].size(), r.unidentified.size());
  EXPECT_FALSE(y["fit"]["whiteness"]["omega"]["fitted"].as<bool>());  // no statistics invented
  EXPECT_TRUE(y["fit"]["whiteness"]["v"]["p_value"]);
  // Neither channel driven: nothing is identifiable, refused naming both.
  log.inputs.col(0).setConstant(0.5);
  log.inputs.col(1).setConstant(0.5);
  const std::string m = RefusalMessage(log, OptionsFor(t));
  EXPECT_NE(m.find("robot.mass is not identifiable"), std::string::npos) << m;
  EXPECT_NE(m.find("robot.inertia is not identifiable"), std::string::npos) << m;
  EXPECT_NE(m.find("nothing in this log is identifiable"), std::string::npos) << m;
}

// No process noise (W = 0): the likelihood is flat as log W -> -inf, so W is held at its value
// at the optimum and named, and the robot is still identified (within 4 standard errors, which
// are those with W held there).
TEST(ModelFit, ALogWithoutProcessNoiseStillGivesTheRobot) {
  ModelTruth t = DefaultTruth();
  t.process_var = {0.0, 0.0};
  const NoiseLog log = GenerateModelLog(t, 4000, 13);
  const ModelFitResult r = FitModel(log, OptionsFor(t));
  ASSERT_TRUE(r.channel_identified[0] && r.channel_identified[1]);
  EXPECT_LT(std::abs(r.robot.mass - t.robot.mass), 4.0 * r.mass_stderr);
  EXPECT_LT(std::abs(r.robot.inertia - t.robot.inertia), 4.0 * r.inertia_stderr);
  for (int c = 0; c < 2; ++c) {
    EXPECT_LT(std::abs(r.friction[c] - t.friction[c]), 4.0 * r.friction_stderr[c]) << c;
    EXPECT_LT(std::abs(r.meas_cov[c] - t.meas_var[c]), 4.0 * r.meas_cov_stderr[c]) << c;
  }
  std::string all;
  for (const std::string& u : r.unidentified) all += u + "\n";
  EXPECT_NE(all.find("noise.velocity.process_cov[0]"), std::string::npos) << all;
  EXPECT_NE(all.find("the log shows no such noise"), std::string::npos) << all;
}

TEST(ModelFit, RefusesAWeaklyExcitedLogNamingTheMass) {
  // Torque levels of 2 mN m: the commanded acceleration (under 3e-3 m/s^2) moves the velocity
  // by about 1e-3 m/s per level, a tenth of the measurement noise's sd, so the mass comes out
  // with a relative standard error far above 25 %.
  const ModelTruth t = DefaultTruth();
  const NoiseLog log = GenerateModelLog(t, 2000, 9, 0.01, 2e-3);
  const std::string m = RefusalMessage(log, OptionsFor(t));
  EXPECT_NE(m.find("robot.mass is not identifiable from this log"), std::string::npos) << m;
  EXPECT_NE(m.find("relative standard error"), std::string::npos) << m;
}

TEST(ModelFit, RefusesTooShortALog) {
  const ModelTruth t = DefaultTruth();
  const std::string m = RefusalMessage(GenerateModelLog(t, 150, 7), OptionsFor(t));
  // 200 scored rows (20 per fitted number) after the kMaxInputDelay a delay search skips.
  EXPECT_NE(m.find("expected at least 203"), std::string::npos) << m;
}

TEST(ModelFit, LjungBoxTailIsTheChiSquareSurvivalFunction) {
  // Closed forms: chi2 with 2 dof has survival e^{-q/2}; with 1 dof erfc(sqrt(q/2)).
  for (double q : {0.1, 1.0, 3.0, 10.0, 40.0}) {
    EXPECT_NEAR(RegularizedGammaQ(1.0, q / 2), std::exp(-q / 2), 1e-14) << q;
    EXPECT_NEAR(RegularizedGammaQ(0.5, q / 2), std::erfc(std::sqrt(q / 2)), 1e-13) << q;
  }
  // Q(3, x) = e^-x (1 + x + x^2 / 2) (chi2 with 6 dof).
  for (double x : {0.5, 2.0, 4.0, 9.0})
    EXPECT_NEAR(RegularizedGammaQ(3.0, x), std::exp(-x) * (1 + x + x * x / 2), 1e-14) << x;
  // An AR(1) series with rho = 0.5 is far from white; an iid one is white.
  SplitMix64 rng(4);
  std::vector<double> iid(3000), ar(3000);
  double s = 0.0;
  for (int k = 0; k < 3000; ++k) {
    iid[k] = rng.Normal();
    s = 0.5 * s + rng.Normal();
    ar[k] = s;
  }
  EXPECT_GT(LjungBox(iid, 20).p_value, 1e-3);
  EXPECT_LT(LjungBox(ar, 20).p_value, 1e-10);
  EXPECT_NEAR(LjungBox(ar, 20).max_abs_autocorrelation, 0.5, 0.05);  // rho_1 = 0.5
}

}  // namespace
}  // namespace biotrack
