#pragma once
// The tests' own generator of robot velocity logs with friction and bias, written from the
// continuous plant (not from the fitter's discretisation): per channel x' = g u - b x + d
// integrated by classical RK4 with 20 substeps per sample over the held torque, plus process
// noise w ~ N(0, W) once per sample and measurement noise n ~ N(0, N); the torques are random
// piecewise-constant levels (a new (tau_l, tau_r) pair every `hold` samples) from a fixed seed
// (SplitMix64).

#include <array>
#include <cmath>
#include <cstdint>

#include "biotrack/core/random.h"
#include "biotrack/model/robot.h"
#include "biotrack/tuning/noise_fit.h"

namespace biotrack::testing {

struct ModelTruth {
  RobotParams robot;  ///< mass, inertia, half_track, wheel_radius
  std::array<double, 2> friction{0.0, 0.0}, bias{0.0, 0.0};
  std::array<double, 2> process_var{1e-5, 1e-5}, meas_var{1e-4, 1e-4};
};

/// A robot no other test uses, with friction and bias.
inline ModelTruth DefaultTruth() {
  ModelTruth t;
  t.robot.mass = 7.3;
  t.robot.inertia = 0.23;
  t.robot.half_track = 0.4;
  t.robot.wheel_radius = 0.1;
  t.friction = {0.6, 1.1};
  t.bias = {0.15, -0.3};
  t.process_var = {2e-5, 5e-5};
  t.meas_var = {1e-4, 4e-4};
  return t;
}

/// One held sample of x' = g u - b x + d by RK4 with `substeps` steps.
inline double Rk4Hold(double x, double g, double u, double b, double d, double dt,
                      int substeps = 20) {
  const double h = dt / substeps;
  auto f = [&](double y) { return g * u - b * y + d; };
  for (int i = 0; i < substeps; ++i) {
    const double k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

/// A velocity log (row k's torques held over [t_{k-1}, t_k]) of `truth` with `samples` rows.
/// `amplitude` [N m] scales the random torque levels; `hold` samples between level changes.
inline NoiseLog GenerateModelLog(const ModelTruth& truth, int samples, std::uint64_t seed,
                                 double dt = 0.01, double amplitude = 0.0, int hold = 50) {
  SplitMix64 rng(seed);
  const RobotParams& r = truth.robot;
  const double g[2] = {1.0 / (r.mass * r.wheel_radius),
                       r.half_track / (r.inertia * r.wheel_radius)};
  // Default levels: up to 2 m/s^2 and 4 rad/s^2 of commanded acceleration.
  const double amp_v = amplitude > 0.0 ? amplitude : 2.0 / g[0];
  const double amp_w = amplitude > 0.0 ? amplitude : 4.0 / g[1];
  NoiseLog log;
  log.model = NoiseModel::kVelocity;
  log.sample_time = dt;
  log.inputs.resize(samples, 2);
  log.measurements.resize(samples, 2);
  std::array<double, 2> x{0.3, 0.0};
  double tl = 0.0, tr = 0.0;
  for (int k = 0; k < samples; ++k) {
    if (k > 0) {
      if ((k - 1) % hold == 0) {
        const double sum = amp_v * (2.0 * rng.Uniform() - 1.0);  // tau_l + tau_r
        const double dif = amp_w * (2.0 * rng.Uniform() - 1.0);  // tau_r - tau_l
        tl = 0.5 * (sum - dif);
        tr = 0.5 * (sum + dif);
      }
      const double u[2] = {tl + tr, tr - tl};
      for (int c = 0; c < 2; ++c)
        x[c] = Rk4Hold(x[c], g[c], u[c], truth.friction[c], truth.bias[c], dt) +
               std::sqrt(truth.process_var[c]) * rng.Normal();
      log.inputs.row(k) << tl, tr;
    } else {
      log.inputs.row(k) << 0.0, 0.0;
    }
    for (int c = 0; c < 2; ++c)
      log.measurements(k, c) = x[c] + std::sqrt(truth.meas_var[c]) * rng.Normal();
  }
  return log;
}

}  // namespace biotrack::testing
