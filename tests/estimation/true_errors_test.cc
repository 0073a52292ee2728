// True and perceived tracking errors of the sampled loop with filters (issue 22, "one loop, one
// truth"). With an `estimation` block the controller acts on its filters' estimates; the errors
// it perceives go in e1_hat..e5_hat and metrics_perceived, while e1..e5 and metrics are the true
// errors: the plant's pose (x, y, theta) against the reference (xd, yd, thetad), and the
// commanded v_r, omega_r against the plant's v, omega. Without estimation the two are the same
// and the output is what it always was.
//
// Every check recomputes from the row's own columns with the formulas written out again here
// (docs/theory.md 2.2, 3.4), not through the library's ComputeTrackingErrors.

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "biotrack/config/build.h"
#include "biotrack/config/config_io.h"
#include "biotrack/runtime/controller.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/workflows/run_files.h"
#include "test_util.h"

namespace biotrack {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// Rounding of one error recomputed here against the library's: the 20 s line reaches x ~ 20 m,
// where a double's spacing is 3.6e-15 m; xd - x, one product with a correctly rounded cos or
// sin and one sum each add a few of those, so the two computations can differ by ~1e-14.
// 1e-12 leaves a margin of 100 and is still 8 orders below the true-vs-perceived differences
// (~1e-4 m, checked below), so swapped columns cannot pass.
constexpr double kRound = 1e-12;
// A trapezoid integral of ~2000 such errors over 20 s: |d ISE| <= 2 |e| kRound T ~ 1e-10 for
// |e| <= 2.5; IAE likewise. Compared as 1e-9 (1 + |value|): 10x that, and far below the
// true-vs-perceived ISE differences (>= 1e-6, checked below).
constexpr double kIntegral = 1e-9;

struct FilterPair {
  const char* velocity;
  const char* pose;
};
// The two pairs the shipped configs use (configs/paper/estimation_*: KF + UKF, ASIF + AESIF),
// KF + EKF, and no filters at all (the controller acts on the raw measurements).
const FilterPair kPairs[] = {{"kf", "ukf"}, {"asif", "aesif"}, {"kf", "ekf"}, {"none", "none"}};

// configs/paper/noisy_line_bb_bsmc.yaml (the line x = t, y = 2, noise of docs/theory.md 5.8,
// sampled every 10 ms, 20 s) with the given filters.
SimConfig NoisyLine(const FilterPair& p) {
  return LoadSimConfig(
      testing::SourcePath("configs/paper/noisy_line_bb_bsmc.yaml"),
      {ParseOverride(std::string("estimation.velocity_filter={type: ") + p.velocity + "}"),
       ParseOverride(std::string("estimation.pose_filter={type: ") + p.pose + "}")});
}

std::string Name(const FilterPair& p) { return std::string(p.velocity) + "+" + p.pose; }

// e1..e5 of a row from the pose in columns (x, y, theta) and the velocity in (v, omega):
// e1 = cos(th) ex + sin(th) ey, e2 = -sin(th) ex + cos(th) ey, e3 = thd - th (wrapped),
// e4 = v_r - v, e5 = omega_r - omega.
std::array<double, 5> ErrorsFrom(const OutputRow& r, int x, int y, int theta, int v, int omega) {
  const double ex = r[kColXd] - r[x], ey = r[kColYd] - r[y];
  const double c = std::cos(r[theta]), s = std::sin(r[theta]);
  return {c * ex + s * ey, -s * ex + c * ey, std::remainder(r[kColThetad] - r[theta], kTwoPi),
          r[kColVr] - r[v], r[kColWr] - r[omega]};
}
std::array<double, 5> TrueErrors(const OutputRow& r) {
  return ErrorsFrom(r, kColX, kColY, kColTheta, kColV, kColOmega);
}
std::array<double, 5> PerceivedErrors(const OutputRow& r) {
  return ErrorsFrom(r, kColXHat, kColYHat, kColThetaHat, kColVHat, kColOmegaHat);
}

// Checks columns e1_col .. e1_col + 4 of every row against `errors` of the row.
template <typename F>
void ExpectErrorColumns(const OutputRows& rows, int e1_col, F errors, const std::string& what) {
  ASSERT_FALSE(rows.empty()) << what;
  for (const OutputRow& r : rows) {
    const std::array<double, 5> e = errors(r);
    ASSERT_NEAR(r[e1_col], e[0], kRound) << what << " t = " << r[kColT];
    ASSERT_NEAR(r[e1_col + 1], e[1], kRound) << what << " t = " << r[kColT];
    // The heading error modulo 2 pi (both are wrapped, perhaps to different ends of +-pi).
    ASSERT_NEAR(std::remainder(r[e1_col + 2] - e[2], kTwoPi), 0.0, kRound)
        << what << " t = " << r[kColT];
    // One subtraction of the same two doubles: exact.
    ASSERT_EQ(r[e1_col + 3], e[3]) << what << " t = " << r[kColT];
    ASSERT_EQ(r[e1_col + 4], e[4]) << what << " t = " << r[kColT];
  }
}

// ISE, IAE (trapezoid rule on the output grid) and final value of e1..e3 given by `errors`.
template <typename F>
ErrorMetrics Trapezoid(const OutputRows& rows, F errors) {
  ErrorMetrics m;
  double* ise[3] = {&m.ise.e1, &m.ise.e2, &m.ise.e3};
  double* iae[3] = {&m.iae.e1, &m.iae.e2, &m.iae.e3};
  for (size_t k = 1; k < rows.size(); ++k) {
    const double h = rows[k][kColT] - rows[k - 1][kColT];
    const std::array<double, 5> a = errors(rows[k - 1]), b = errors(rows[k]);
    for (int i = 0; i < 3; ++i) {
      *ise[i] += 0.5 * h * (a[i] * a[i] + b[i] * b[i]);
      *iae[i] += 0.5 * h * (std::abs(a[i]) + std::abs(b[i]));
    }
  }
  const std::array<double, 5> last = errors(rows.back());
  m.final_error = {last[0], last[1], last[2]};
  return m;
}

void ExpectTriple(const ErrorTriple& got, const ErrorTriple& want, const std::string& what) {
  EXPECT_NEAR(got.e1, want.e1, kIntegral * (1 + std::abs(want.e1))) << what << " e1";
  EXPECT_NEAR(got.e2, want.e2, kIntegral * (1 + std::abs(want.e2))) << what << " e2";
  EXPECT_NEAR(got.e3, want.e3, kIntegral * (1 + std::abs(want.e3))) << what << " e3";
}
void ExpectMetrics(const ErrorMetrics& got, const ErrorMetrics& want, const std::string& what) {
  ExpectTriple(got.ise, want.ise, what + " ise");
  ExpectTriple(got.iae, want.iae, what + " iae");
  ExpectTriple(got.final_error, want.final_error, what + " final_error");
}
ErrorMetrics ErrorsOf(const Metrics& m) { return {m.ise, m.iae, m.final_error}; }

TEST(TrueErrors, ColumnsAreTheTrueErrorsAndTheHatColumnsThePerceivedOnes) {
  for (const FilterPair& p : kPairs) {
    const SimulationResult r = Simulate(NoisyLine(p));
    ASSERT_TRUE(r.ok()) << Name(p) << ": " << r.message;
    const OutputRows& rows = r.trajectory.rows;
    ASSERT_EQ(rows.size(), 2001u) << Name(p);
    // (a) e1..e5 from the plant's state, (b) e1_hat..e5_hat from the estimates.
    ExpectErrorColumns(rows, kColE1, TrueErrors, Name(p) + " true");
    ExpectErrorColumns(rows, kColE1Hat, PerceivedErrors, Name(p) + " perceived");
    // Both written to trajectory.csv, the perceived ones after the estimates and measurements,
    // then the velocity filter's covariance.
    const std::vector<int> cols = r.trajectory.Columns();
    ASSERT_GE(cols.size(), 8u);
    EXPECT_EQ(std::vector<int>(cols.end() - 8, cols.end()),
              (std::vector<int>{kColE1Hat, kColE2Hat, kColE3Hat, kColE4Hat, kColE5Hat, kColVVarHat,
                                kColOmegaVarHat, kColVOmegaCovHat}));
    const std::string csv = TrajectoryCsv(r.trajectory);
    const std::string header = csv.substr(0, csv.find('\n'));
    const std::string tail =
        ",e1_hat,e2_hat,e3_hat,e4_hat,e5_hat,var_v_hat,var_omega_hat,cov_v_omega_hat";
    ASSERT_GT(header.size(), tail.size());
    EXPECT_EQ(header.substr(header.size() - tail.size()), tail) << Name(p);
    EXPECT_NE(header.find(",e1,e2,e3,e4,e5,"), std::string::npos) << header;
  }
}

TEST(TrueErrors, PerceivedColumnsAreTheErrorsTheControllerActedOn) {
  // A fresh deployed controller fed the run's measurements perceives exactly e1_hat..e5_hat
  // (the same code on the same doubles: bit for bit).
  for (const FilterPair& p : kPairs) {
    const SimConfig c = NoisyLine(p);
    const SimulationResult r = Simulate(c);
    ASSERT_TRUE(r.ok()) << Name(p) << ": " << r.message;
    runtime::Controller ctl(ControllerParamsFromConfig(c, BuildReference(c.reference, c.base_dir)));
    for (const OutputRow& row : r.trajectory.rows) {
      WheelTorques<double> tau;
      ASSERT_EQ(ctl.Step(row[kColT],
                         {{row[kColXMeas], row[kColYMeas], row[kColThetaMeas]},
                          {row[kColVMeas], row[kColOmegaMeas]}},
                         &tau),
                runtime::Status::kOk);
      const ControlSignals<double>& s = ctl.signals();
      ASSERT_EQ(row[kColE1Hat], s.e.e1) << Name(p) << " t = " << row[kColT];
      ASSERT_EQ(row[kColE2Hat], s.e.e2) << Name(p) << " t = " << row[kColT];
      ASSERT_EQ(row[kColE3Hat], s.e.e3) << Name(p) << " t = " << row[kColT];
      ASSERT_EQ(row[kColE4Hat], s.e4) << Name(p) << " t = " << row[kColT];
      ASSERT_EQ(row[kColE5Hat], s.e5) << Name(p) << " t = " << row[kColT];
    }
  }
}

TEST(TrueErrors, MetricsAreTheTrueOnesAndMetricsPerceivedThePerceivedOnes) {
  for (const FilterPair& p : kPairs) {
    const SimulationResult r = Simulate(NoisyLine(p));
    ASSERT_TRUE(r.ok()) << Name(p) << ": " << r.message;
    const OutputRows& rows = r.trajectory.rows;
    // (c) recomputed from the true columns and from the estimate columns.
    const ErrorMetrics truth = Trapezoid(rows, TrueErrors);
    const ErrorMetrics seen = Trapezoid(rows, PerceivedErrors);
    ExpectMetrics(ErrorsOf(r.metrics), truth, Name(p) + " metrics");
    ExpectMetrics(r.metrics_perceived, seen, Name(p) + " metrics_perceived");
    // A search keeping no table gets the same numbers.
    const SimulationResult bare = Simulate(NoisyLine(p), NoTrajectory());
    EXPECT_EQ(bare.metrics.ise.e1, r.metrics.ise.e1) << Name(p);
    EXPECT_EQ(bare.metrics_perceived.ise.e1, r.metrics_perceived.ise.e1) << Name(p);
    // summary.json carries both.
    const nlohmann::json j = SummaryJson(r);
    EXPECT_EQ(j["metrics"]["ise"]["e1"].get<double>(), r.metrics.ise.e1) << Name(p);
    EXPECT_EQ(j["metrics_perceived"]["ise"]["e1"].get<double>(), r.metrics_perceived.ise.e1);
    EXPECT_EQ(j["metrics_perceived"]["final_error"]["e3"].get<double>(),
              r.metrics_perceived.final_error.e3);
    EXPECT_EQ(j["metrics_perceived"].size(), 3u) << j["metrics_perceived"].dump();
  }
}

TEST(TrueErrors, TrueAndPerceivedDiffer) {
  // (d) The filters' estimates are off by the estimation error (the pose noise's standard
  // deviation is 1.4e-4 m, the velocity's 1.2e-2 m/s), so the two sets of errors differ by far
  // more than the rounding the checks above allow: swapped columns fail them.
  for (const FilterPair& p : kPairs) {
    const SimulationResult r = Simulate(NoisyLine(p));
    ASSERT_TRUE(r.ok()) << Name(p) << ": " << r.message;
    const OutputRows& rows = r.trajectory.rows;
    double max_d1 = 0, max_d4 = 0, sq4 = 0, sq5 = 0;
    for (const OutputRow& row : rows) {
      max_d1 = std::max(max_d1, std::abs(row[kColE1] - row[kColE1Hat]));
      max_d4 = std::max(max_d4, std::abs(row[kColE4] - row[kColE4Hat]));
      // e4 - e4_hat = v_hat - v: the velocity filter's error, whose RMS summary.json reports.
      sq4 += (row[kColE4Hat] - row[kColE4]) * (row[kColE4Hat] - row[kColE4]);
      sq5 += (row[kColE5Hat] - row[kColE5]) * (row[kColE5Hat] - row[kColE5]);
    }
    const double n = static_cast<double>(rows.size());
    EXPECT_GT(max_d1, 1e6 * kRound) << Name(p);  // measured 6e-4 .. 8e-4 m
    EXPECT_GT(max_d4, 1e-3) << Name(p);          // measured 3e-2 .. 4e-2 m/s
    // RMS of a difference of two doubles against the RMSE summed in the simulator: rounding
    // of 2000 squares, ~1e-13 relative; 1e-9 is generous.
    EXPECT_NEAR(std::sqrt(sq4 / n), r.rmse.v, 1e-9 * r.rmse.v) << Name(p);
    EXPECT_NEAR(std::sqrt(sq5 / n), r.rmse.omega, 1e-9 * r.rmse.omega) << Name(p);
    // The metrics differ by far more than the recomputation tolerance (measured: ISE e1 by
    // 5e-5 .. 6e-5 m^2 s, final e1 by 1e-4 .. 2e-4 m).
    EXPECT_GT(std::abs(r.metrics.ise.e1 - r.metrics_perceived.ise.e1), 1e-6) << Name(p);
    EXPECT_GT(std::abs(r.metrics.final_error.e1 - r.metrics_perceived.final_error.e1), 1e-6)
        << Name(p);
  }
}

TEST(TrueErrors, WithoutEstimationNothingChanges) {
  // (e) Without an `estimation` block the controller sees the true state: no e*_hat columns,
  // no metrics_perceived, e1..e5 the controller's own errors bit for bit (what FillRow always
  // wrote) and the true ones, the metrics their integrals. Sampled (both plant integrators)
  // and continuous.
  std::vector<SimConfig> configs;
  SimConfig line = NoisyLine(kPairs[0]);
  line.estimation = EstimationConfig{};
  ValidateSimConfig(&line);
  configs.push_back(line);
  SimConfig circle = LoadSimConfig(testing::SourcePath("configs/paper/circle_bb_bsmc.yaml"));
  circle.simulation.mode = SimulationConfig::Mode::kSampled;
  ValidateSimConfig(&circle);
  configs.push_back(circle);
  circle.simulation.plant_integrator = SimulationConfig::PlantIntegrator::kExact;
  configs.push_back(circle);
  configs.push_back(LoadSimConfig(testing::SourcePath("configs/paper/step_path_cb_smc.yaml")));
  for (size_t i = 0; i < configs.size(); ++i) {
    const SimConfig& c = configs[i];
    const std::string what = "config " + std::to_string(i);
    const SimulationResult r = Simulate(c);
    ASSERT_TRUE(r.ok()) << what << ": " << r.message;
    const std::string csv = TrajectoryCsv(r.trajectory);
    EXPECT_EQ(csv.substr(0, csv.find('\n')).find("_hat"), std::string::npos) << what;
    EXPECT_FALSE(SummaryJson(r).contains("metrics_perceived")) << what;
    EXPECT_EQ(r.metrics_perceived.ise.e1, 0.0) << what;
    ExpectErrorColumns(r.trajectory.rows, kColE1, TrueErrors, what);
    ExpectMetrics(ErrorsOf(r.metrics), Trapezoid(r.trajectory.rows, TrueErrors), what);
    if (c.simulation.mode != SimulationConfig::Mode::kSampled) continue;
    runtime::Controller ctl(ControllerParamsFromConfig(c, BuildReference(c.reference, c.base_dir)));
    for (const OutputRow& row : r.trajectory.rows) {
      WheelTorques<double> tau;
      ASSERT_EQ(
          ctl.Step(row[kColT],
                   {{row[kColX], row[kColY], row[kColTheta]}, {row[kColV], row[kColOmega]}}, &tau),
          runtime::Status::kOk);
      const ControlSignals<double>& s = ctl.signals();
      ASSERT_EQ(row[kColE1], s.e.e1) << what << " t = " << row[kColT];
      ASSERT_EQ(row[kColE2], s.e.e2) << what << " t = " << row[kColT];
      ASSERT_EQ(row[kColE3], s.e.e3) << what << " t = " << row[kColT];
      ASSERT_EQ(row[kColE4], s.e4) << what << " t = " << row[kColT];
      ASSERT_EQ(row[kColE5], s.e5) << what << " t = " << row[kColT];
    }
  }
}

}  // namespace
}  // namespace biotrack
