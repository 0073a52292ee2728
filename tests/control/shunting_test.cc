// The shunting neuron against its closed forms (docs/theory.md 3.1).
#include "biotrack/control/shunting.h"

#include <gtest/gtest.h>

#include <cmath>

namespace biotrack {
namespace {

const NeuronGains<double> kPaperNeuron4{8.0, 4.0, 4.0};
const NeuronGains<double> kUnequal{3.0, 2.5, 0.7};

TEST(Shunting, SteadyStateIsBeOverAPlusAbsE) {
  // For B = D the steady state is B e / (A + |e|): the rate must vanish there.
  for (double e : {-50.0, -1.0, -1e-3, 0.0, 2e-4, 0.7, 123.0}) {
    const double s = ShuntingSteadyState(kPaperNeuron4, e);
    EXPECT_DOUBLE_EQ(s, 4.0 * e / (8.0 + std::abs(e)));
    // 1e-13: a rate of order (A + |e|) |s| evaluated in double precision.
    EXPECT_NEAR(ShuntingRate(kPaperNeuron4, s, e), 0.0, 1e-13 * (8.0 + std::abs(e)) * 4.0);
  }
  // Unequal bounds: B f(e) / (A + e) above zero, -D g(e) / (A - e) below.
  EXPECT_DOUBLE_EQ(ShuntingSteadyState(kUnequal, 2.0), 2.5 * 2.0 / 5.0);
  EXPECT_DOUBLE_EQ(ShuntingSteadyState(kUnequal, -2.0), -0.7 * 2.0 / 5.0);
}

TEST(Shunting, HoldUpdateIsTheExactSolutionOfTheLinearOde) {
  // With e held the ODE is s' = -(A + |e|) s + B f(e) - D g(e): s(dt) is closed form. Compare
  // with many tiny explicit Euler steps (error O(h), h = 1e-7 -> below 1e-6).
  for (double e : {-3.0, 0.4, 5.0}) {
    double s = 0.3;
    const double dt = 0.05;
    const int n = 500000;
    for (int i = 0; i < n; ++i) s += (dt / n) * ShuntingRate(kUnequal, s, e);
    EXPECT_NEAR(ShuntingHoldUpdate(kUnequal, 0.3, e, dt), s, 1e-6);
  }
}

TEST(Shunting, HoldUpdateKeepsTheInvariantIntervalUnderHugeInputs) {
  // [-D, B] is forward invariant (docs/theory.md 3.1); explicit Euler leaves it once dt (A + |e|) >
  // 1, the exact update never does, however large e and dt are.
  double s = 0.0;
  for (double e : {1e3, -1e6, 1e9, -1e12, 7.0, -1e15}) {
    for (double dt : {0.01, 1.0, 100.0}) {
      s = ShuntingHoldUpdate(kUnequal, s, e, dt);
      EXPECT_LE(s, kUnequal.B);
      EXPECT_GE(s, -kUnequal.D);
    }
  }
  // One explicit Euler step from s = 0 gives dt B e, outside [-D, B] once dt e > 1: with the
  // paper's dt = 0.01 and neuron 4, e = 150 (a conventional-command spike) lands at 6 > B = 4.
  const double euler = 0.0 + 0.01 * ShuntingRate(kPaperNeuron4, 0.0, 150.0);
  const double exact = ShuntingHoldUpdate(kPaperNeuron4, 0.0, 150.0, 0.01);
  EXPECT_LT(exact, 4.0);
  EXPECT_GT(euler, 4.0);
}

}  // namespace
}  // namespace biotrack
