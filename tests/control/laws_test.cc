// The helpers and laws of control/laws.h against closed forms and finite differences.
#include "biotrack/control/laws.h"

#include <gtest/gtest.h>

#include <cmath>

namespace biotrack {
namespace {

TEST(Math, SincAndItsDerivativeNearZero) {
  // Across the series/direct switch at |x| = 1e-2 both forms agree to round-off of the direct
  // form there (its cancellation costs ~4 digits: 1e-12 is safe).
  for (double x : {1e-2 * (1 - 1e-12), 1e-2 * (1 + 1e-12)}) {
    EXPECT_NEAR(Sinc(x), std::sin(x) / x, 1e-15);
    EXPECT_NEAR(SincPrime(x), (x * std::cos(x) - std::sin(x)) / (x * x), 1e-12);
  }
  EXPECT_EQ(Sinc(0.0), 1.0);
  EXPECT_EQ(SincPrime(0.0), 0.0);
  // sinc'(x) = -x/3 + x^3/30 + O(x^5) near zero.
  EXPECT_DOUBLE_EQ(SincPrime(1e-6), -1e-6 / 3 + 1e-18 / 30);
  // Central differences of sinc (step 1e-5: truncation ~1e-11, round-off ~1e-11).
  for (double x : {-2.0, -1e-3, 3e-3, 0.5, 3.0}) {
    const double h = 1e-5;
    EXPECT_NEAR(SincPrime(x), (Sinc(x + h) - Sinc(x - h)) / (2 * h), 1e-9);
  }
}

TEST(Math, WrapAngleIntoMinusPiPi) {
  EXPECT_DOUBLE_EQ(WrapAngle(kPi), kPi);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-15);
  EXPECT_NEAR(WrapAngle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(WrapAngle(-7.0), -7.0 + 2 * kPi, 1e-15);
  EXPECT_NEAR(WrapAngle(100.0), 100.0 - 32 * kPi, 1e-13);
}

TEST(Laws, ErrorRatesMatchFiniteDifferencesOfTheErrors) {
  // Eq. (9) against central differences of eq. (8) along a robot moving with constant (v, w)
  // behind a circle reference. Step 1e-5: error ~1e-10 for O(1) second derivatives.
  const CircleReference ref(3, 3, 3, 1, -kPi / 2);
  const double v = 1.3, w = -0.4;
  auto pose = [&](double t) {  // exact unicycle with constant v, w from (0.2, -0.1, 0.3)
    const double th0 = 0.3;
    return std::array<double, 3>{0.2 + v / w * (std::sin(th0 + w * t) - std::sin(th0)),
                                 -0.1 - v / w * (std::cos(th0 + w * t) - std::cos(th0)),
                                 th0 + w * t};
  };
  auto errors = [&](double t) {
    const auto p = pose(t);
    return ComputeTrackingErrors(ComputeDesiredMotion(ref.Evaluate(t)), p[0], p[1], p[2]);
  };
  for (double t : {0.1, 1.7, 4.0}) {
    const DesiredMotion d = ComputeDesiredMotion(ref.Evaluate(t));
    const TrackingErrors<double> rate = TrackingErrorRates(d, errors(t), v, w);
    const double h = 1e-5;
    const TrackingErrors<double> ep = errors(t + h), em = errors(t - h);
    EXPECT_NEAR(rate.e1, (ep.e1 - em.e1) / (2 * h), 1e-8);
    EXPECT_NEAR(rate.e2, (ep.e2 - em.e2) / (2 * h), 1e-8);
    EXPECT_NEAR(rate.e3, (ep.e3 - em.e3) / (2 * h), 1e-8);
  }
}

TEST(Laws, AnalyticCommandRatesMatchFiniteDifferences) {
  // v_r' and w_r' (docs/theory.md 3.7 b) against central differences of v_r, w_r along a robot
  // moving with constant (v, w). The neuron states advance linearly with their rate at the centre
  // point, which is exact to first order, all a central difference sees up to O(h^2).
  const CircleReference ref(3, 3, 3, 1, -kPi / 2);
  ControllerStructure law;
  law.ramp_time_constant = 0.5;
  KinematicGains<double> g{1.0, 1.5, 2.0, {4, 2, 2}, {3, 1.5, 2.5}};
  for (KinematicLawType type : {KinematicLawType::kBackstepping, KinematicLawType::kBioinspired}) {
    law.kinematic = type;
    const double v = 1.3, w = -0.4, th0 = 0.3, s1_0 = 0.4, s2_0 = -0.2;
    const double t0 = 0.8, h = 1e-5;
    // The command at t0 + dt, neuron states advanced by r * dt.
    auto at_shift = [&](double dt, const KinematicOutput<double>* r) {
      const double x = 0.2 + v / w * (std::sin(th0 + w * (t0 + dt)) - std::sin(th0));
      const double y = -0.1 - v / w * (std::cos(th0 + w * (t0 + dt)) - std::cos(th0));
      const DesiredMotion d = ComputeDesiredMotion(ref.Evaluate(t0 + dt));
      KinematicInput<double> in;
      in.e = ComputeTrackingErrors(d, x, y, th0 + w * (t0 + dt));
      in.e_dot = TrackingErrorRates(d, in.e, v, w);
      in.speed = RampedSpeed(d, t0 + dt, law.ramp_time_constant);
      in.omega_d = d.omega;
      in.omega_d_dot = d.omega_dot;
      in.s1 = s1_0 + (r ? r->s1_dot * dt : 0.0);
      in.s2 = s2_0 + (r ? r->s2_dot * dt : 0.0);
      return EvaluateKinematicLaw(law, g, in);
    };
    const KinematicOutput<double> c = at_shift(0.0, nullptr);
    const KinematicOutput<double> p = at_shift(h, &c), m = at_shift(-h, &c);
    // 1e-7: central differences with h = 1e-5 of O(1)-curvature signals (truncation ~1e-10),
    // plus the neuron's linearisation, exact at first order.
    EXPECT_NEAR(c.v_r_dot, (p.v_r - m.v_r) / (2 * h), 1e-7);
    EXPECT_NEAR(c.omega_r_dot, (p.omega_r - m.omega_r) / (2 * h), 1e-7);
  }
}

TEST(Laws, InitialCommandsOfThePaperScenarios) {
  // Claim C6: CB's v_r(0) = k1 e1 + v_d: 2*3 + 3 = 9 on the circle from the origin (e1 = 3).
  const CircleReference circle(3, 3, 3, 1, -kPi / 2);
  const DesiredMotion d = ComputeDesiredMotion(circle.Evaluate(0.0));
  KinematicInput<double> in;
  in.e = ComputeTrackingErrors(d, 0.0, 0.0, 0.0);
  EXPECT_NEAR(in.e.e1, 3.0, 1e-15);
  in.e_dot = TrackingErrorRates(d, in.e, 0.0, 0.0);
  in.speed = RampedSpeed(d, 0.0, 0.0);
  in.omega_d = d.omega;
  ControllerStructure cb{KinematicLawType::kBackstepping, Neuron2Input::kE3, DynamicLawType::kSmc,
                         0.0};
  const KinematicGains<double> g{2.0, 2.0, 2.0, {4, 2, 2}, {4, 2, 2}};
  EXPECT_NEAR(EvaluateKinematicLaw(cb, g, in).v_r, 9.0, 1e-14);
  // BB with the ramp starts at v_r(0) = 0 (neuron at rest, ramped speed 0) and w_r(0) = w_d.
  ControllerStructure bb{KinematicLawType::kBioinspired, Neuron2Input::kE3,
                         DynamicLawType::kBioinspiredSmc, 0.5};
  in.speed = RampedSpeed(d, 0.0, 0.5);
  const KinematicOutput<double> o = EvaluateKinematicLaw(bb, g, in);
  EXPECT_EQ(o.v_r, 0.0);
  EXPECT_NEAR(o.omega_r, 1.0, 1e-15);
}

}  // namespace
}  // namespace biotrack
