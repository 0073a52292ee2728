// Reading noise logs (the README): columns by name in any order, extra columns
// ignored, the sample time from t, and the errors that name what is wrong.

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "biotrack/core/error.h"
#include "biotrack/tuning/noise_fit.h"
#include "tuning/noise_log_generator.h"

namespace biotrack {
namespace {

std::string PoseCsv(int rows, bool constant_theta = false) {
  std::string s = "theta_meas,extra,t,omega,v,y_meas,x_meas\n";
  for (int k = 0; k < rows; ++k) {
    const double t = 0.02 * k;
    s += std::to_string(constant_theta ? 0.5 : 0.001 * (k % 7)) + ",hello," + std::to_string(t) +
         ",0.1,1.0," + std::to_string(0.01 * k) + "," + std::to_string(0.03 * (k % 5)) + "\n";
  }
  return s;
}

TEST(NoiseFitLog, ColumnsByNameExtraColumnsIgnored) {
  const NoiseLog log = ParseNoiseLog(PoseCsv(200), "pose.csv", NoiseModel::kPose);
  EXPECT_EQ(log.samples(), 200);
  EXPECT_NEAR(log.sample_time, 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(log.inputs(3, 0), 1.0);          // v
  EXPECT_DOUBLE_EQ(log.inputs(3, 1), 0.1);          // omega
  EXPECT_DOUBLE_EQ(log.measurements(3, 0), 0.09);   // x_meas
  EXPECT_DOUBLE_EQ(log.measurements(3, 1), 0.03);   // y_meas
  EXPECT_DOUBLE_EQ(log.measurements(3, 2), 0.003);  // theta_meas
}

void ExpectInputError(const std::string& csv, NoiseModel model, bool full,
                      const std::string& part) {
  try {
    ParseNoiseLog(csv, "log.csv", model, full);
    ADD_FAILURE() << "no error, expected one containing " << part;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(NoiseFitLog, Errors) {
  // 20 rows per fitted number: the full pose model fits 12, so it needs 240 rows.
  EXPECT_EQ(MinimumNoiseLogSamples(NoiseModel::kPose, true), 240);
  EXPECT_EQ(MinimumNoiseLogSamples(NoiseModel::kVelocity, false), 100);
  ExpectInputError(PoseCsv(200), NoiseModel::kPose, true, "expected at least 240 data rows");
  ExpectInputError(PoseCsv(200, true), NoiseModel::kPose, false, "column 'theta_meas'");
  ExpectInputError(PoseCsv(200), NoiseModel::kVelocity, false, "missing column 'tau_l'");
  ExpectInputError("", NoiseModel::kVelocity, false, "empty");
}

// PoseCsv with t as 1.766e9 s + the time since its start, in `per_second` units.
std::string EpochPoseCsv(double per_second) {
  std::string s = "t,v,omega,x_meas,y_meas,theta_meas\n";
  char line[160];
  for (int k = 0; k < 200; ++k) {
    std::snprintf(line, sizeof line, "%.17g,1.0,0.1,%g,%g,%g\n", (1.766e9 + 0.02 * k) * per_second,
                  0.03 * (k % 5), 0.01 * k, 0.001 * (k % 7));
    s += line;
  }
  return s;
}

TEST(NoiseFitLog, TimesSince1970InSecondsAreReadAndFinerUnitsAreNamed) {
  // Unix seconds: the step is the 0.02 s, to what 1.766e9 s can resolve (~2e-7 s).
  EXPECT_NEAR(ParseNoiseLog(EpochPoseCsv(1), "pose.csv", NoiseModel::kPose).sample_time, 0.02,
              1e-6);
  // Milliseconds (1.766e12), microseconds (1.766e15), nanoseconds (1.766e18): each past the
  // year 5000 as seconds, each named with its divisor.
  ExpectInputError(EpochPoseCsv(1e3), NoiseModel::kPose, false,
                   "milliseconds (divide the column by 1e3)");
  ExpectInputError(EpochPoseCsv(1e6), NoiseModel::kPose, false,
                   "microseconds (divide the column by 1e6)");
  ExpectInputError(EpochPoseCsv(1e9), NoiseModel::kPose, false,
                   "nanoseconds (divide the column by 1e9)");
}

// A pose log of 2000 noisy rows (noise sd 0.01 m and rad) whose heading is wrapped to
// (-pi, pi], so it jumps by 2 pi where it crosses pi.
std::string WrappedPoseCsv(int spike_row, double spike) {
  NoiseLog log = testing::GeneratePoseLog(testing::Diag({1e-6, 1e-6, 1e-6}),
                                          testing::Diag({1e-4, 1e-4, 1e-4}), 2000, 7);
  for (int k = 0; k < log.samples(); ++k)
    log.measurements(k, 2) = std::remainder(log.measurements(k, 2), 2 * 3.141592653589793);
  if (spike_row >= 0) log.measurements(spike_row, 0) += spike;
  return testing::NoiseLogToCsv(log);
}

TEST(NoiseFitLog, AnIsolatedGlitchIsNamedByItsLineAndAWrappedHeadingIsNot) {
  // The generated heading turns through more than pi over the 20 s (0.2 + 0.5 sin: >= 4 rad),
  // so the wrap is in the log, and is not a glitch; 2000 Gaussian rows never reach 30 sd.
  const std::string clean = WrappedPoseCsv(-1, 0);
  EXPECT_EQ(ParseNoiseLog(clean, "pose.csv", NoiseModel::kPose).samples(), 2000);
  // One x reading 1 m off (100 sd of its noise) at data row 900: line 902 with the header.
  ExpectInputError(WrappedPoseCsv(900, 1.0), NoiseModel::kPose, false,
                   "log.csv:902: column 'x_meas': ");
  ExpectInputError(WrappedPoseCsv(900, 1.0), NoiseModel::kPose, false, "a glitch");
  // 0.05 m (5 sd of the noise, about 4 of the second differences' sd): noise, not a glitch.
  EXPECT_NO_THROW(ParseNoiseLog(WrappedPoseCsv(900, 0.05), "pose.csv", NoiseModel::kPose));
  // Reversals are motion, not glitches: x as a triangle wave of slope 0.01 m a row (a
  // bang-bang drive) with noise of about 1e-4 m, each turn 80 sd of the second differences.
  NoiseLog tri = testing::GeneratePoseLog(testing::Diag({1e-6, 1e-6, 1e-6}),
                                          testing::Diag({1e-4, 1e-4, 1e-4}), 2000, 7);
  for (int k = 0; k < tri.samples(); ++k)
    tri.measurements(k, 0) = 0.01 * std::abs((k % 100) - 50) + 1e-4 * std::sin(1.7 * k);
  EXPECT_NO_THROW(ParseNoiseLog(testing::NoiseLogToCsv(tri), "pose.csv", NoiseModel::kPose));
}

TEST(NoiseFitLog, ReadingsNoRobotGivesAreNamedWithTheUnits) {
  // A velocity of 1e40 m/s (a log scaled by 1e40): beyond the deployed controller's 1e3 m/s.
  ExpectInputError(EpochPoseCsv(1).replace(EpochPoseCsv(1).find(",1.0,"), 5, ",1e40,"),
                   NoiseModel::kPose, false, "column 'v': 1e+40 is beyond the 1000.0 m/s");
}

}  // namespace
}  // namespace biotrack
