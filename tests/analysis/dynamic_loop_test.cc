// The dynamic loop's margin, settled error and divergence criterion against the closed forms
// of docs/theory.md 4.3 (analysis/biotrack/analysis/dynamic_loop.h).

#include "biotrack/analysis/dynamic_loop.h"

#include <gtest/gtest.h>

#include <cmath>

namespace biotrack::analysis {
namespace {

DynamicChannel Bsmc(double k, double A, double B, double D) {
  DynamicChannel c;
  c.law = DynamicLawType::kBioinspiredSmc;
  c.k = k;
  c.neuron = {A, B, D};
  return c;
}

// The bisection stops with lo <= true margin <= hi and hi - lo <= 1 % of lo; this checks
// exactly that bracket against the closed form (a 1e-9 slack for the margin's own round-off).
void ExpectBracket(const MarginResult& m, double exact) {
  EXPECT_LE(m.margin, exact * (1 + 1e-9));
  EXPECT_GE(m.failed_at, exact * (1 - 1e-9));
  EXPECT_LE(m.failed_at - m.margin, 0.01 * m.margin + 1e-12);
}

TEST(DynamicLoop, MarginIsKBForSeveralGainsWithBEqualD) {
  for (const auto& [k, A, B] :
       {std::array<double, 3>{1.0, 8.0, 4.0}, {2.0, 5.0, 1.5}, {0.5, 3.0, 3.0}, {0.7, 8.0, 2.5}}) {
    SCOPED_TRACE("k " + std::to_string(k) + " B " + std::to_string(B));
    const DynamicChannel c = Bsmc(k, A, B, B);
    EXPECT_DOUBLE_EQ(AnalyticMargin(c), k * B);
    ExpectBracket(NumericalMargin(c, 1), k * B);
    ExpectBracket(NumericalMargin(c, -1), k * B);
  }
}

TEST(DynamicLoop, AngularChannelUsesK5AndNeuron5) {
  DynamicGains<double> g;
  g.k4 = 1.0;
  g.neuron4 = {8, 4, 4};
  g.k5 = 0.6;
  g.neuron5 = {6, 2.5, 2.5};
  const DynamicChannel c = ChannelOf(DynamicLawType::kBioinspiredSmc, g, 1);
  ExpectBracket(NumericalMargin(c, 1), 0.6 * 2.5);
}

TEST(DynamicLoop, UnequalBoundsGiveKDForPositiveAndKBForNegativeDisturbances) {
  // delta > 0 drives s towards -D, delta < 0 towards B (docs/theory.md 4.3: margin k min(B, D)).
  const DynamicChannel c = Bsmc(1.0, 8.0, 3.0, 2.0);
  ExpectBracket(NumericalMargin(c, 1), 2.0);
  ExpectBracket(NumericalMargin(c, -1), 3.0);
  EXPECT_DOUBLE_EQ(AnalyticMargin(c), 2.0);
}

TEST(DynamicLoop, SmcMarginIsC) {
  DynamicChannel c;
  c.law = DynamicLawType::kSmc;
  c.C = 2.0;
  c.phi = 1.0;
  // At delta = C the equilibrium e* = -phi sits on the layer's edge and is still reached, so
  // the bracket's upper end is above C (the largest surviving disturbance is C itself).
  const MarginResult m = NumericalMargin(c, 1);
  EXPECT_LE(m.margin, 2.0 * (1 + 1e-9));
  EXPECT_GE(m.margin, 2.0 / 1.01);
}

TEST(DynamicLoop, SettledErrorMatchesClosedForm) {
  // The criterion stops once |e'| <= eta delta. Quasi-statically
  //   |e'| = (k B - delta)(|e*| - |e|) / (A + |e|),
  // so | |e| - |e*| | <= eta delta (A + |e*|) / (k B - delta); the neuron's own lag adds at
  // most eta delta / (A + |e|) to |e'| (k |s'| <= eta delta), a second-order term. Twice the
  // bound is the tolerance.
  const DynamicLoopOptions o;
  for (const auto& [k, A, B] : {std::array<double, 3>{1.0, 8.0, 4.0}, {2.0, 5.0, 1.5}}) {
    for (const double frac : {0.125, 0.25, 0.5, 0.8}) {
      const DynamicChannel c = Bsmc(k, A, B, B);
      const double delta = frac * k * B;
      const double exact = A * delta / (k * B - delta);
      const DynamicLoopRun r = RunDynamicLoop(c, delta);
      ASSERT_TRUE(r.settled) << delta;
      const double tol = 2 * o.eta * delta * (A + exact) / (k * B - delta);
      EXPECT_NEAR(std::abs(r.e), exact, tol) << "k " << k << " delta " << delta;
      EXPECT_LT(r.e, 0.0);  // a positive disturbance makes v exceed v_r
      EXPECT_NEAR(PredictedSettledError(c, delta).value(), exact, 1e-12 * exact);
    }
  }
}

TEST(DynamicLoop, SmcSettledErrorIsPhiDeltaOverC) {
  DynamicChannel c;
  c.law = DynamicLawType::kSmc;
  c.C = 2.0;
  c.phi = 0.5;
  // Inside the layer e' = -(C/phi)(e - e*), so |e - e*| = (phi/C)|e'| <= (phi/C) eta delta.
  const DynamicLoopRun r = RunDynamicLoop(c, 1.0);
  ASSERT_TRUE(r.settled);
  EXPECT_NEAR(r.e, -0.25, 2 * 0.25 * 1e-4);
}

TEST(DynamicLoop, CriterionSeparatesSettlingFromDiverging) {
  const DynamicChannel c = Bsmc(1.0, 8.0, 4.0, 4.0);
  // 2 % above the margin: |e'| >= delta - k D = 0.08 for ever; it never passes the rate test
  // and |e| grows at least linearly.
  const DynamicLoopRun up = RunDynamicLoop(c, 4.08);
  EXPECT_FALSE(up.settled);
  EXPECT_TRUE(up.diverged);
  EXPECT_GT(std::abs(up.e), 0.08 * up.t_end * 0.99);
  EXPECT_LE(up.e_rate, -0.08);
  // 2 % below: settles, slowly (time constant (A + |e*|)/(k B - delta) ~ 5e3 s), at e*.
  const DynamicLoopRun down = RunDynamicLoop(c, 3.92);
  EXPECT_TRUE(down.settled);
  EXPECT_GT(down.t_end, 1e3);
  EXPECT_NEAR(std::abs(down.e), 8 * 3.92 / 0.08, 2 * 1e-4 * 3.92 * (8 + 392) / 0.08);
}

TEST(DynamicLoop, ShortHorizonCannotSettleNearTheMargin) {
  // docs/theory.md 4.3: at delta = 3.5 with k B = 4 the error is still drifting at 200 s (e* =
  // -56).
  const DynamicChannel c = Bsmc(1.0, 8.0, 4.0, 4.0);
  DynamicLoopOptions shortrun;
  shortrun.horizon = 200.0;
  const DynamicLoopRun r = RunDynamicLoop(c, 3.5, shortrun);
  EXPECT_FALSE(r.settled);
  EXPECT_GT(std::abs(r.e), 40.0);
  EXPECT_LT(std::abs(r.e), 56.0);
  const DynamicLoopRun full = RunDynamicLoop(c, 3.5);
  EXPECT_TRUE(full.settled);
  EXPECT_NEAR(std::abs(full.e), 56.0, 2 * 1e-4 * 3.5 * (8 + 56) / 0.5);
}

TEST(DynamicLoop, DivergenceBoundStopsARun) {
  const DynamicChannel c = Bsmc(1.0, 8.0, 4.0, 4.0);
  DynamicLoopOptions o;
  o.divergence_bound = 50.0;
  const DynamicLoopRun r = RunDynamicLoop(c, 6.0, o);
  EXPECT_TRUE(r.diverged);
  EXPECT_GT(std::abs(r.e), 50.0);
  EXPECT_LT(r.t_end, 1e3);  // stopped early, not at the horizon
}

}  // namespace
}  // namespace biotrack::analysis
