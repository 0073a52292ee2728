// The closed-form hold integrator (sim/internal/plant_hold.h) and the disturbance's integrals.
#include "biotrack/sim/internal/plant_hold.h"

#include <gtest/gtest.h>

#include <cmath>

#include "biotrack/model/disturbance.h"

namespace biotrack {
namespace {

Disturbance Make(DisturbanceParams::Type type) {
  DisturbanceParams p;
  p.type = type;
  p.value = {0.6, -0.3};
  p.amplitude = {0.5, 0.8};
  p.frequency = {2.0, 7.0};
  p.phase = {0.1, -1.0};
  p.at = 0.37;
  p.std_dev = {0.4, 0.2};
  p.bandwidth = 6.0;
  return Disturbance(p, RobotParams{}, 42);
}

TEST(Disturbance, IntegralsMatchQuadrature) {
  // First and second integrals against composite Simpson with 20000 panels (error ~1e-15).
  using T = DisturbanceParams::Type;
  for (T type : {T::kConstant, T::kSinusoid, T::kStep, T::kNoise}) {
    const Disturbance d = Make(type);
    const double t0 = 0.2, s = 0.5;
    const int n = 20000;
    double first[2] = {0, 0}, second[2] = {0, 0};
    // The second integral is int_0^s (s - u) delta(t0 + u) du.
    for (int i = 0; i <= n; ++i) {
      const double u = s * i / n;
      const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
      const auto dv = d.Evaluate(t0 + u);
      for (int c = 0; c < 2; ++c) {
        first[c] += w * dv[c] * s / (3 * n);
        second[c] += w * (s - u) * dv[c] * s / (3 * n);
      }
    }
    const Disturbance::Integrals in = d.Integrate(t0, s);
    // The step's kink inside the span limits Simpson to ~1e-5 there.
    const double tol = type == T::kStep ? 1e-4 : 1e-10;
    for (int c = 0; c < 2; ++c) {
      EXPECT_NEAR(in.first[c], first[c], tol) << static_cast<int>(type);
      EXPECT_NEAR(in.second[c], second[c], tol) << static_cast<int>(type);
    }
  }
}

TEST(PlantHold, ConstantAccelerationClosedForm) {
  // No disturbance, w = 0 and a_w = 0: straight line, x = x0 + v0 h + a h^2/2 along theta.
  PlantState s{1.0, 2.0, 0.3, 0.5, 0.0};
  AdvancePlantHeld(Disturbance(), BodyAccel<double>{2.0, 0.0}, 0.0, 0.4, &s);
  const double d = 0.5 * 0.4 + 0.5 * 2.0 * 0.16;
  EXPECT_NEAR(s.x, 1.0 + d * std::cos(0.3), 1e-15);
  EXPECT_NEAR(s.y, 2.0 + d * std::sin(0.3), 1e-15);
  EXPECT_NEAR(s.v, 1.3, 1e-15);
  // Constant v and w: an arc of radius v / w.
  PlantState a{0.0, 0.0, 0.0, 2.0, 0.5};
  AdvancePlantHeld(Disturbance(), BodyAccel<double>{0.0, 0.0}, 0.0, 3.0, &a);
  EXPECT_NEAR(a.x, 4.0 * std::sin(1.5), 1e-13);
  EXPECT_NEAR(a.y, 4.0 * (1 - std::cos(1.5)), 1e-13);
  EXPECT_NEAR(a.theta, 1.5, 1e-15);
}

TEST(PlantHold, AgreesWithFineRungeKuttaUnderEveryDisturbance) {
  // Classical RK4 with 4000 steps over 0.5 s (global error ~h^4 ~ 1e-15 for these smooth
  // fields). The step disturbance is integrated in two pieces split at its time, each with its
  // own constant value, so RK4 never straddles the jump.
  using T = DisturbanceParams::Type;
  for (T type : {T::kNone, T::kConstant, T::kSinusoid, T::kStep, T::kNoise}) {
    const Disturbance d = Make(type);
    const BodyAccel<double> a{0.8, -2.5};
    PlantState exact{0.5, -1.0, 2.0, 1.2, 3.0};
    const double t0 = 0.2, h = 0.5;
    AdvancePlantHeld(d, a, t0, h, &exact);
    double y[5] = {0.5, -1.0, 2.0, 1.2, 3.0};
    bool after_step = false;
    auto f = [&](double t, const double* s, double* ds) {
      auto dv = d.Evaluate(t);
      if (type == T::kStep)
        dv = after_step ? std::array<double, 2>{0.6, -0.3} : std::array<double, 2>{0.0, 0.0};
      ds[0] = s[3] * std::cos(s[2]);
      ds[1] = s[3] * std::sin(s[2]);
      ds[2] = s[4];
      ds[3] = a.v + dv[0];
      ds[4] = a.omega + dv[1];
    };
    auto rk4 = [&](double ta, double tb, int n) {
      const double dt = (tb - ta) / n;
      for (int i = 0; i < n; ++i) {
        const double t = ta + i * dt;
        double k1[5], k2[5], k3[5], k4[5], tmp[5];
        f(t, y, k1);
        for (int j = 0; j < 5; ++j) tmp[j] = y[j] + 0.5 * dt * k1[j];
        f(t + 0.5 * dt, tmp, k2);
        for (int j = 0; j < 5; ++j) tmp[j] = y[j] + 0.5 * dt * k2[j];
        f(t + 0.5 * dt, tmp, k3);
        for (int j = 0; j < 5; ++j) tmp[j] = y[j] + dt * k3[j];
        f(t + dt, tmp, k4);
        for (int j = 0; j < 5; ++j) y[j] += dt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
      }
    };
    if (type == T::kStep) {
      rk4(t0, 0.37, 1400);
      after_step = true;
      rk4(0.37, t0 + h, 2600);
    } else {
      rk4(t0, t0 + h, 4000);
    }
    // 1e-11: RK4's global error at this step plus round-off of 4000 steps.
    EXPECT_NEAR(exact.x, y[0], 1e-11) << static_cast<int>(type);
    EXPECT_NEAR(exact.y, y[1], 1e-11) << static_cast<int>(type);
    EXPECT_NEAR(exact.theta, y[2], 1e-11) << static_cast<int>(type);
    EXPECT_NEAR(exact.v, y[3], 1e-11) << static_cast<int>(type);
    EXPECT_NEAR(exact.omega, y[4], 1e-11) << static_cast<int>(type);
  }
}

}  // namespace
}  // namespace biotrack
