// Faults with an end and faults of the sensors: measurement_bias, dropout, stuck and outliers
// read back from the run's own log against the run without them (the measurement noise is the
// same draw in both: meas - true isolates what the fault added), model faults and step
// disturbances with `until` against closed forms, and the validation of every new key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "biotrack/config/config_io.h"
#include "biotrack/config/schema.h"
#include "biotrack/core/error.h"
#include "biotrack/estimation/process_model.h"
#include "biotrack/model/disturbance.h"
#include "biotrack/sim/simulator.h"

namespace biotrack {
namespace {

// The estimation line of configs/paper/estimation_normal_asif_aesif.yaml, 10 s.
const char* kLine =
    "reference: {type: line, start: [0.0, 2.0], velocity: [1.0, 0.0]}\n"
    "controller:\n"
    "  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}\n"
    "  dynamic: {law: bioinspired_smc, k4: 1.0, k5: 1.0}\n"
    "simulation: {mode: sampled, duration: 10.0, sample_time: 0.01}\n"
    "noise:\n"
    "  velocity: {process_cov: [1.5e-4, 1.0e-4], meas_cov: [1.5e-4, 1.0e-4]}\n"
    "  pose: {process_cov: [2.0e-8, 2.0e-8, 1.0e-8], meas_cov: [2.0e-8, 2.0e-8, 1.0e-8]}\n"
    "estimation:\n"
    "  velocity_filter: {type: asif}\n"
    "  pose_filter: {type: aesif}\n"
    "seed: 7\n";

SimConfig Line(const std::string& faults) {
  return ParseSimConfig(YAML::Load(std::string(kLine) + faults), "test.yaml", ".", {});
}

const int kMeas[5] = {kColXMeas, kColYMeas, kColThetaMeas, kColVMeas, kColOmegaMeas};
const int kTrue[5] = {kColX, kColY, kColTheta, kColV, kColOmega};

// Row k, component i: what the fault added to the reading, (meas - true)_fault - (meas - true)_0.
double Added(const SimulationResult& f, const SimulationResult& clean, size_t k, int i) {
  const OutputRow& a = f.trajectory.rows[k];
  const OutputRow& b = clean.trajectory.rows[k];
  return (a[kMeas[i]] - a[kTrue[i]]) - (b[kMeas[i]] - b[kTrue[i]]);
}

// |x| <= 30 m on this run and the noise is 1e-2 or less: two sums of such terms agree to a few
// ulps of 30, far inside 1e-12.
constexpr double kRound = 1e-12;

TEST(MeasurementFaults, ABiasWithAnEndReadsBackFromTheLog) {
  const SimConfig clean = Line("");
  const SimConfig biased = Line(
      "faults:\n"
      "  - {at: 2.0, until: 3.5, model: pose, kind: measurement_bias, bias: [0.1, -0.05, 0.02]}\n"
      "  - {at: 5.0, until: 9.0, model: velocity, kind: measurement_bias, bias: [0.05, -0.02]}\n");
  Simulator sim;
  const SimulationResult a = sim.Run(biased), b = sim.Run(clean);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a.trajectory.rows.size(), 1001u);
  const double pose_bias[3] = {0.1, -0.05, 0.02}, vel_bias[2] = {0.05, -0.02};
  int pose_rows = 0, vel_rows = 0;
  for (size_t k = 0; k < a.trajectory.rows.size(); ++k) {
    const double t = a.trajectory.rows[k][kColT];
    const bool pose_on = t >= 2.0 - 1e-9 && t < 3.5 - 1e-9;
    const bool vel_on = t >= 5.0 - 1e-9 && t < 9.0 - 1e-9;
    pose_rows += pose_on;
    vel_rows += vel_on;
    for (int i = 0; i < 3; ++i)
      ASSERT_NEAR(Added(a, b, k, i), pose_on ? pose_bias[i] : 0.0, kRound) << "t = " << t;
    for (int i = 0; i < 2; ++i)
      ASSERT_NEAR(Added(a, b, k, 3 + i), vel_on ? vel_bias[i] : 0.0, kRound) << "t = " << t;
  }
  EXPECT_EQ(pose_rows, 150);  // [2, 3.5) at 10 ms
  EXPECT_EQ(vel_rows, 400);   // [5, 9)
  // The controller acted on the biased readings: the true path differs from the clean run's.
  EXPECT_GT(std::abs(a.trajectory.rows[400][kColY] - b.trajectory.rows[400][kColY]), 1e-4);
}

TEST(MeasurementFaults, ADropoutLeavesNanCellsAndTheFiltersPredict) {
  const SimConfig c = Line(
      "faults:\n"
      "  - {at: 3.0, until: 3.5, model: velocity, kind: dropout}\n"
      "  - {at: 6.0, until: 6.2, model: pose, kind: dropout}\n");
  const SimulationResult r = Simulator().Run(c);
  ASSERT_TRUE(r.ok()) << r.message;
  int vel_nan = 0, pose_nan = 0;
  for (const OutputRow& row : r.trajectory.rows) {
    const double t = row[kColT];
    const bool vel_off = t >= 3.0 - 1e-9 && t < 3.5 - 1e-9;
    const bool pose_off = t >= 6.0 - 1e-9 && t < 6.2 - 1e-9;
    EXPECT_EQ(std::isnan(row[kColVMeas]), vel_off) << t;
    EXPECT_EQ(std::isnan(row[kColOmegaMeas]), vel_off) << t;
    EXPECT_EQ(std::isnan(row[kColXMeas]), pose_off) << t;
    EXPECT_EQ(std::isnan(row[kColThetaMeas]), pose_off) << t;
    vel_nan += vel_off;
    pose_nan += pose_off;
    // The estimates stay finite through the gap (the filters predict).
    EXPECT_TRUE(std::isfinite(row[kColVHat]) && std::isfinite(row[kColXHat])) << t;
  }
  EXPECT_EQ(vel_nan, 50);
  EXPECT_EQ(pose_nan, 20);
}

TEST(MeasurementFaults, AStuckSensorRepeatsItsLastReading) {
  const SimConfig c = Line("faults:\n  - {at: 4.0, until: 5.0, model: pose, kind: stuck}\n");
  const SimulationResult r = Simulator().Run(c);
  ASSERT_TRUE(r.ok());
  const OutputRow& before = r.trajectory.rows[399];  // t = 3.99
  for (size_t k = 400; k < 500; ++k)
    for (int col : {kColXMeas, kColYMeas, kColThetaMeas})
      EXPECT_EQ(r.trajectory.rows[k][col], before[col]) << k;  // the same double: a copy
  // Before and after the window the readings move (the robot drives at 1 m/s).
  EXPECT_NE(r.trajectory.rows[500][kColXMeas], before[kColXMeas]);
  EXPECT_NE(r.trajectory.rows[398][kColXMeas], before[kColXMeas]);
}

TEST(MeasurementFaults, OutliersAreSpikesOfTheirSizeAtTheirRate) {
  const SimConfig clean = Line("");
  const SimConfig spiky = Line(
      "faults:\n  - {at: 0.0, model: velocity, kind: outliers, size: [0.5, 0.2], "
      "rate: 0.05}\n");
  Simulator sim;
  const SimulationResult a = sim.Run(spiky), b = sim.Run(clean);
  ASSERT_TRUE(a.ok() && b.ok());
  const double size[2] = {0.5, 0.2};
  int spikes[2] = {0, 0};
  for (size_t k = 0; k < a.trajectory.rows.size(); ++k)
    for (int i = 0; i < 2; ++i) {
      const double d = Added(a, b, k, 3 + i);
      // Each reading is the clean one, or the clean one plus or minus exactly `size`.
      const bool spike = std::abs(std::abs(d) - size[i]) < kRound;
      ASSERT_TRUE(spike || std::abs(d) < kRound) << "row " << k << " adds " << d;
      spikes[i] += spike;
    }
  // Binomial(1001, 0.05): mean 50, sd 6.9; 5 sd either side (the draw is seeded, so this
  // checks the rate reaches the draw, not luck).
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(spikes[i], 50 - 35) << i;
    EXPECT_LT(spikes[i], 50 + 35) << i;
  }
}

TEST(ModelFaults, AFaultWithAnEndStopsScaling) {
  const std::vector<ModelFault<2>> faults = {
      ModelFault<2>{8.0, true, Eigen::Vector2d(1.5, 2.0), 14.0}};
  Eigen::Vector2d s, g;
  const double dt = 0.01;
  for (const double t : {7.99, 14.0, 14.01, 20.0}) {
    ActiveScales(faults, t, dt, &s, &g);
    EXPECT_EQ(s, Eigen::Vector2d::Ones()) << t;
  }
  for (const double t : {8.0, 10.0, 13.99}) {
    ActiveScales(faults, t, dt, &s, &g);
    EXPECT_EQ(s, Eigen::Vector2d(1.5, 2.0)) << t;
    EXPECT_EQ(g, Eigen::Vector2d::Ones()) << t;
  }
}

TEST(StepDisturbance, APulseIntegratesToItsOverlap) {
  DisturbanceParams p;
  p.type = DisturbanceParams::Type::kStep;
  p.value = {2.0, -1.0};
  p.at = 3.0;
  p.until = 4.5;
  const Disturbance d(p, RobotParams{}, 1);
  EXPECT_EQ(d.Evaluate(2.99)[0], 0.0);
  EXPECT_EQ(d.Evaluate(3.0)[0], 2.0);
  EXPECT_EQ(d.Evaluate(4.49)[1], -1.0);
  EXPECT_EQ(d.Evaluate(4.5)[0], 0.0);
  EXPECT_EQ(d.Breakpoints(10.0), (std::vector<double>{3.0, 4.5}));
  // Over [t0, t0 + s] the first integral is value x overlap; the second value x the integral of
  // the overlap so far (closed forms; rounding only).
  struct Span {
    double t0, s, overlap, second_per_value;
  };
  const Span spans[] = {
      {0.0, 2.0, 0.0, 0.0},                          // before
      {2.5, 1.0, 0.5, 0.125},                        // across the start
      {3.5, 0.5, 0.5, 0.125},                        // inside
      {4.0, 1.0, 0.5, 0.5 * 0.5 * 0.5 + 0.5 * 0.5},  // across the end
      {2.0, 4.0, 1.5, 0.5 * 1.5 * 1.5 + 1.5 * 1.5},  // over all of it
      {5.0, 1.0, 0.0, 0.0},                          // after
  };
  for (const Span& sp : spans) {
    const Disturbance::Integrals in = d.Integrate(sp.t0, sp.s);
    EXPECT_NEAR(in.first[0], 2.0 * sp.overlap, 1e-15) << sp.t0;
    EXPECT_NEAR(in.second[0], 2.0 * sp.second_per_value, 1e-14) << sp.t0;
    EXPECT_NEAR(in.first[1], -sp.overlap, 1e-15) << sp.t0;
  }
  // Through the lag exp(-b (s - u)): int_a^e exp(-b (t1 - u)) du for the whole pulse.
  const double b = 0.7, t0 = 2.0, s = 4.0, t1 = t0 + s;
  const Disturbance::Integrals damped = d.IntegrateDamped(t0, s, {b, 0.0});
  const double expect = (std::exp(-b * (t1 - 4.5)) - std::exp(-b * (t1 - 3.0))) / b;
  EXPECT_NEAR(damped.first[0], 2.0 * expect, 1e-14);  // rounding of exp and phi1
  EXPECT_NEAR(damped.first[1], -1.5, 1e-15);          // b = 0 on this channel: the overlap
}

void ExpectRefused(const std::string& faults, const std::string& key, const std::string& what) {
  try {
    Line(faults);
    ADD_FAILURE() << "accepted: " << faults;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(key), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

TEST(FaultConfig, EveryNewKeyIsValidated) {
  ExpectRefused("faults: [{at: 5, until: 5, model: pose, kind: dropout}]", "faults[0].until",
                "must be after at");
  ExpectRefused("faults: [{at: 1, model: velocity, kind: measurement_bias, bias: [1, 2, 3]}]",
                "faults[0].bias", "expected 2 values");
  ExpectRefused("faults: [{at: 1, model: pose, kind: outliers, size: [1, 1, 1], rate: 0}]",
                "faults[0].rate", "(0, 1]");
  ExpectRefused("faults: [{at: 0, model: pose, kind: dropout}]", "faults[0].at", "after t = 0");
  ExpectRefused("faults: [{at: 1, model: pose, kind: stuck, factors: [1, 1, 1]}]",
                "faults[0].factors", "");
  ExpectRefused("disturbance: {type: step, value: [1, 0], at: 4, until: 2}", "disturbance.until",
                "must be after");
  // A measurement fault needs measurements.
  YAML::Node n = YAML::Load(std::string(kLine) + "faults: [{at: 1, model: pose, kind: stuck}]\n");
  n.remove("estimation");
  try {
    ParseSimConfig(n, "test.yaml", ".", {});
    ADD_FAILURE() << "a measurement fault without an estimation block was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("faults[0].kind: a measurement fault needs measurements"),
              std::string::npos)
        << e.what();
  }
}

// The filters' type-dependent defaults are written into a validated config (and so into
// config.resolved.yaml and the exports): ASIF/AESIF switch at 4 with the boundary 4 sqrt(S) after,
// SIF/ESIF at 3.09 with no such key; a given value stays.
TEST(FilterDefaults, ValidationFillsInTheTypesDefaults) {
  const SimConfig c = Line("");  // asif + aesif
  EXPECT_EQ(c.estimation.velocity_filter.switch_c, 4.0);
  EXPECT_EQ(c.estimation.velocity_filter.post_switch_c, 4.0);
  EXPECT_EQ(c.estimation.pose_filter.switch_c, 4.0);
  YAML::Node n = YAML::Load(kLine);
  n["estimation"]["velocity_filter"] = YAML::Load("{type: sif}");
  n["estimation"]["pose_filter"] = YAML::Load("{type: aesif, switch_c: 3.09, post_switch_c: 0}");
  const SimConfig s = ParseSimConfig(n, "test.yaml", ".", {});
  EXPECT_EQ(s.estimation.velocity_filter.switch_c, 3.09);
  EXPECT_TRUE(std::isnan(s.estimation.velocity_filter.post_switch_c));
  EXPECT_EQ(s.estimation.pose_filter.switch_c, 3.09);
  EXPECT_EQ(s.estimation.pose_filter.post_switch_c, 0.0);
  EXPECT_NE(SimConfigToYaml(c).find("post_switch_c: 4"), std::string::npos);
}

TEST(FaultConfig, TheSchemaListsEachKindsKeys) {
  std::string bias_when, rate_when, factors_when;
  for (const SchemaEntry& e : SimConfigSchema()) {
    if (e.key == "faults[].bias") bias_when = e.when;
    if (e.key == "faults[].rate") rate_when = e.when;
    if (e.key == "faults[].factors") factors_when = e.when;
  }
  EXPECT_EQ(bias_when, "kind: measurement_bias");
  EXPECT_EQ(rate_when, "kind: outliers");
  EXPECT_EQ(factors_when, "kind: state_scale, increment_scale");
}

}  // namespace
}  // namespace biotrack
