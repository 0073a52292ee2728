// `biotrack filter` (workflows/filter_log.h): the config's filter over a log with the log's own
// inputs. On a sampled run's own logs it reproduces the run's estimates (model fault with an end,
// dropouts, outliers included), the KF's scalar Riccati recursion by hand, and the refusals.
#include "biotrack/workflows/filter_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/io/csv.h"
#include "biotrack/sim/simulator.h"
#include "test_util.h"

namespace biotrack::workflows {
namespace {

using testing::CommandResult;
using testing::RunBiotrack;
using testing::SourcePath;
using testing::TempDir;

using testing::WriteText;

// Every estimate of the run, from its own logs through `biotrack filter`: the same filter code
// on the same doubles (the logs print each double to round trip), so equal to the last bit.
TEST(FilterLog, ReproducesASampledRunsEstimatesFromItsOwnLogs) {
  const std::string dir = TempDir("filter-log-reproduce");
  const std::string cfg = WriteText(
      dir, "c.yaml",
      "reference: {type: line, start: [0.0, 2.0], velocity: [1.0, 0.0]}\n"
      "simulation: {mode: sampled, duration: 6.0, sample_time: 0.01}\n"
      "noise:\n"
      "  velocity: {process_cov: [1.5e-6, 1.0e-6], meas_cov: [1.5e-4, 1.0e-4]}\n"
      "  pose: {process_cov: [2.0e-8, 2.0e-8, 1.0e-8], meas_cov: [2.0e-8, 2.0e-8, 1.0e-8]}\n"
      "estimation:\n"
      "  velocity_filter: {type: asif, post_switch_c: 4}\n"
      "  pose_filter: {type: aesif}\n"
      "faults:\n"
      "  - {at: 2.0, until: 4.0, model: velocity, kind: state_scale, factors: [1.5, 1.5]}\n"
      "  - {at: 1.0, until: 1.3, model: velocity, kind: dropout}\n"
      "  - {at: 3.0, until: 3.2, model: pose, kind: dropout}\n"
      "  - {at: 0.0, model: pose, kind: outliers, size: [0.01, 0.01, 0.0], rate: 0.02}\n");
  const CommandResult sim = RunBiotrack("simulate " + cfg + " -q --out " + dir + "/run");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  for (const char* log : {"velocity_log.csv", "pose_log.csv"}) {
    const CommandResult f =
        RunBiotrack("filter " + dir + "/run/" + log + " --out " + dir + "/f-" + log);
    ASSERT_EQ(f.exit_code, 0) << f.output;
  }
  const CsvTable tr = ReadCsv(dir + "/run/trajectory.csv", {"v_hat", "x_hat"});
  const CsvTable vel = ReadCsv(dir + "/f-velocity_log.csv/estimates.csv", {"v_hat", "switched"});
  const CsvTable pose = ReadCsv(dir + "/f-pose_log.csv/estimates.csv", {"x_hat", "switched"});
  ASSERT_EQ(tr.rows(), 601u);
  ASSERT_EQ(vel.rows(), tr.rows());
  ASSERT_EQ(pose.rows(), tr.rows());
  for (const char* c : {"v_hat", "omega_hat"})
    for (size_t k = 0; k < tr.rows(); ++k)
      ASSERT_EQ(vel.Column(c, "")[k], tr.Column(c, "")[k]) << c << " row " << k;
  for (const char* c : {"x_hat", "y_hat", "theta_hat"})
    for (size_t k = 0; k < tr.rows(); ++k)
      ASSERT_EQ(pose.Column(c, "")[k], tr.Column(c, "")[k]) << c << " row " << k;
  // The console counts the rows without a reading: 30 velocity, 20 pose.
  const CommandResult f =
      RunBiotrack("filter " + dir + "/run/velocity_log.csv --out " + dir + "/again");
  EXPECT_NE(f.output.find("30 without a reading"), std::string::npos) << f.output;
}

// A KF on (v, omega) with zero torque and no friction: F = I, so per channel
//   P-_k = P_(k-1) + W,  K_k = P-_k / (P-_k + N),  x_k = x_(k-1) + K_k (z_k - x_(k-1)),
//   P_k = (1 - K_k) P-_k,  with P_(-1) = initial_cov_scale W and x_(-1) the initial state;
// a row without a reading keeps x and adds W to P.
TEST(FilterLog, TheKalmanFilterIsItsScalarRiccatiRecursion) {
  SimConfig c;
  c.simulation.mode = SimulationConfig::Mode::kSampled;
  c.simulation.sample_time = 0.1;
  c.simulation.duration = 1.0;
  c.estimation.enabled = true;
  c.estimation.velocity_filter.type = FilterConfig::Type::kKf;
  c.noise.velocity.process_cov = Eigen::Vector2d(0.5, 2.0).asDiagonal();
  c.noise.velocity.meas_cov = Eigen::Vector2d(1.0, 0.25).asDiagonal();
  c.initial_state.v = 0.2;
  ValidateSimConfig(&c);
  FilterLog log;
  log.kind = NoiseModel::kVelocity;
  log.source = "(test)";
  const int n = 12;
  log.inputs = Eigen::MatrixXd::Zero(n, 2);
  log.measurements.resize(n, 2);
  for (int k = 0; k < n; ++k) {
    log.t.push_back(0.1 * k);
    log.measurements.row(k) << 1.0 + 0.1 * k, -0.5;
  }
  log.measurements.row(5).setConstant(NAN);  // a dropout
  const FilterEstimates e = RunFilterOnLog(c, log);
  EXPECT_EQ(e.dropouts, 1);
  const double W[2] = {0.5, 2.0}, N[2] = {1.0, 0.25}, x0[2] = {0.2, 0.0};
  for (int ch = 0; ch < 2; ++ch) {
    double x = x0[ch], P = 10.0 * W[ch];
    for (int k = 0; k < n; ++k) {
      const double prior = P + W[ch];
      if (k == 5) {
        P = prior;
      } else {
        const double K = prior / (prior + N[ch]);
        x += K * (log.measurements(k, ch) - x);
        P = (1 - K) * prior;
      }
      // Joseph form against the short form, O(1) numbers: a few ulps.
      EXPECT_NEAR(e.estimates(k, ch), x, 1e-14) << ch << " " << k;
      EXPECT_NEAR(e.variances(k, ch), P, 1e-14) << ch << " " << k;
    }
  }
}

TEST(FilterLog, RefusesWhatItCannotFilter) {
  const std::string dir = TempDir("filter-log-refuse");
  const std::string cfg =
      WriteText(dir, "c.yaml",
                "simulation: {mode: sampled, duration: 1.0, sample_time: 0.01}\n"
                "estimation: {velocity_filter: {type: kf}}\n");
  auto run = [&](const std::string& log_text, const std::string& extra = "") {
    const std::string log = WriteText(dir, "log.csv", log_text);
    return RunBiotrack("filter " + log + " --config " + cfg + " " + extra + " --out " + dir +
                       "/out");
  };
  CommandResult r = run("t,tau_l,tau_r,v_meas,omega_meas\n0,0,0,1,2\n0.01,0,0,1,\n");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("1 of the 2 measurement"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("log.csv:3"), std::string::npos) << r.output;
  r = run("t,tau_l,tau_r,v_meas,omega_meas\n0,0,0,1,2\n0.02,0,0,1,2\n0.04,0,0,1,2\n");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("is not simulation.sample_time"), std::string::npos) << r.output;
  r = run("t,tau_l,tau_r,v_meas,omega_meas\n0,0,0,1,2\n0.01,0,0,oops,2\n");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("found 'oops'"), std::string::npos) << r.output;
  r = run("t,v,omega,x_meas,y_meas,theta_meas\n0,0,0,1,2,0\n0.01,0,0,1,2,0\n");
  EXPECT_EQ(r.exit_code, 1);  // the config has no pose filter
  EXPECT_NE(r.output.find("estimation.pose_filter.type is none"), std::string::npos) << r.output;
  r = run("t,a,b\n0,1,2\n");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("is neither log"), std::string::npos) << r.output;
  // Empty and nan cells are a row without a reading.
  r = run("t,tau_l,tau_r,v_meas,omega_meas\n0,0,0,1,2\n0.01,0,0,,\n0.02,0,0,nan,nan\n");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 without a reading"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace biotrack::workflows
