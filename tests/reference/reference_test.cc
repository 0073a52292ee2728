// References: derivatives against finite differences, desired motion against closed forms.
#include "biotrack/reference/reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "biotrack/core/math.h"

namespace biotrack {
namespace {

// Central differences of each derivative level (step 1e-5: truncation ~1e-10 times the next
// derivative, round-off ~1e-11 / 1e-5; 1e-6 covers both for the O(10) derivatives here).
void ExpectDerivativesConsistent(const Reference& r, double t) {
  const double h = 1e-5;
  const ReferenceSample p = r.Evaluate(t + h), m = r.Evaluate(t - h), c = r.Evaluate(t);
  EXPECT_NEAR(c.dx, (p.x - m.x) / (2 * h), 1e-6) << "t=" << t;
  EXPECT_NEAR(c.dy, (p.y - m.y) / (2 * h), 1e-6) << "t=" << t;
  EXPECT_NEAR(c.ddx, (p.dx - m.dx) / (2 * h), 1e-6) << "t=" << t;
  EXPECT_NEAR(c.ddy, (p.dy - m.dy) / (2 * h), 1e-6) << "t=" << t;
  EXPECT_NEAR(c.dddx, (p.ddx - m.ddx) / (2 * h), 1e-6) << "t=" << t;
  EXPECT_NEAR(c.dddy, (p.ddy - m.ddy) / (2 * h), 1e-6) << "t=" << t;
}

TEST(Reference, AnalyticDerivativesOfEverySmoothType) {
  const CircleReference circle(3, 3, 3, 1, -kPi / 2);
  const FigureEightReference eight(1, -2, 4, 2.5, 0.7, 0.3);
  const LineReference line(0, 2, 1, 0.5);
  const auto spline = SplineReference::ThroughWaypoints({{0, 0}, {2, 1}, {4, -1}, {5, 3}}, 1.2);
  for (double t : {0.05, 1.3, 2.9, 7.7}) {
    ExpectDerivativesConsistent(circle, t);
    ExpectDerivativesConsistent(eight, t);
    ExpectDerivativesConsistent(line, t);
  }
  // Inside spline segments (the third derivative jumps only at knots).
  for (double t : {0.3, 2.0, 3.5}) ExpectDerivativesConsistent(*spline, t);
}

TEST(Reference, DesiredMotionOfThePaperCircle) {
  // docs/theory.md 6.2: v_d = 3, w_d = 1, theta_d = t (wrapped), constant: v_d' = w_d' = 0.
  const CircleReference circle(3, 3, 3, 1, -kPi / 2);
  for (double t : {0.0, 1.0, 4.0}) {
    const DesiredMotion d = ComputeDesiredMotion(circle.Evaluate(t));
    EXPECT_NEAR(d.v, 3.0, 1e-14);
    EXPECT_NEAR(d.omega, 1.0, 1e-14);
    EXPECT_NEAR(WrapAngle(d.theta - t), 0.0, 1e-14);
    EXPECT_NEAR(d.v_dot, 0.0, 1e-14);
    EXPECT_NEAR(d.omega_dot, 0.0, 1e-14);
    EXPECT_NEAR(d.x, 3 + 3 * std::sin(t), 1e-14);
    EXPECT_NEAR(d.y, 3 - 3 * std::cos(t), 1e-14);
  }
}

TEST(Reference, DesiredRatesMatchFiniteDifferences) {
  // v_d' and w_d' (which needs the third derivative) against differences of v_d and w_d.
  const FigureEightReference eight(0, 0, 4, 2, 0.6, 0.1);
  for (double t : {0.4, 2.2, 5.0}) {
    const double h = 1e-5;
    const DesiredMotion c = ComputeDesiredMotion(eight.Evaluate(t));
    const DesiredMotion p = ComputeDesiredMotion(eight.Evaluate(t + h));
    const DesiredMotion m = ComputeDesiredMotion(eight.Evaluate(t - h));
    EXPECT_NEAR(c.v_dot, (p.v - m.v) / (2 * h), 1e-7);
    EXPECT_NEAR(c.omega_dot, (p.omega - m.omega) / (2 * h), 1e-7);
  }
}

TEST(Reference, StepPathVariantsAndBreakpoint) {
  // docs/theory.md 6.1: the switch at 8 s, jumps (9, 1), (1, 1), (0, 1) for A, B, C.
  using V = StepPathReference::Variant;
  const std::pair<V, double> cases[] = {{V::kA, 9.0}, {V::kB, 1.0}, {V::kC, 0.0}};
  for (auto [variant, jump] : cases) {
    const StepPathReference r(variant);
    EXPECT_NEAR(r.Evaluate(8.0).x - (2.0 + 8.0), jump, 1e-12);
    EXPECT_EQ(r.Evaluate(8.0).y - r.Evaluate(7.999).y, 1.0);
    ASSERT_EQ(r.Breakpoints(20.0).size(), 1u);
    EXPECT_EQ(r.Breakpoints(20.0)[0], 8.0);
    EXPECT_TRUE(r.Breakpoints(5.0).empty());
  }
}

TEST(Reference, SplineInterpolatesItsPointsAndContinuesLinearly) {
  const auto s = SplineReference::ThroughWaypoints({{0, 0}, {3, 4}, {6, 0}}, 2.0);
  // Knot times are chord lengths / speed: 5/2 and 10/2.
  const ReferenceSample k1 = s->Evaluate(2.5), k2 = s->Evaluate(5.0);
  EXPECT_NEAR(k1.x, 3.0, 1e-14);
  EXPECT_NEAR(k1.y, 4.0, 1e-14);
  EXPECT_NEAR(k2.x, 6.0, 1e-14);
  const ReferenceSample after = s->Evaluate(7.0);
  EXPECT_NEAR(after.x, k2.x + 2.0 * k2.dx, 1e-12);
  EXPECT_EQ(after.ddx, 0.0);
  // Natural spline: zero curvature at the ends, continuous first derivative at the knot.
  EXPECT_NEAR(s->Evaluate(0.0).ddx, 0.0, 1e-14);
  EXPECT_NEAR(s->Evaluate(2.5 - 1e-9).dx, s->Evaluate(2.5 + 1e-9).dx, 1e-7);
}

TEST(Reference, WaypointStopDeceleratesSmoothlyOntoTheLastPoint) {
  // Path (0,0) -> (1.5,0) -> (3,0) at 1 m/s: knots at 0, 1.5, 3 s; the stop warps the spline's
  // time over [2, 4] s (D = min(1, 1.5) = 1, L = 2 D) and rests on (3, 0) from t = 4 s.
  const auto s = SplineReference::ThroughWaypoints({{0, 0}, {1.5, 0}, {3, 0}}, 1.0, true);
  EXPECT_DOUBLE_EQ(s->EndTime(), 4.0);
  const auto b = s->Breakpoints(10.0);
  ASSERT_EQ(b.size(), 3u);  // knot 1.5, warp start 2, rest at 4
  EXPECT_EQ(b[0], 1.5);
  EXPECT_EQ(b[1], 2.0);
  EXPECT_EQ(b[2], 4.0);
  // Never past the goal (the continued spline reaches x = 3.25 at 3.25 s); exact rest after 4 s.
  // Collinear points: the natural spline is the straight line x = t, so sigma itself is x.
  double max_x = 0;
  for (double t = 0; t <= 10.0; t += 0.01) max_x = std::max(max_x, s->Evaluate(t).x);
  EXPECT_LE(max_x, 3.0 + 1e-15);
  for (double t : {4.0, 5.0, 9.0}) {
    const ReferenceSample r = s->Evaluate(t);
    EXPECT_EQ(r.x, 3.0);
    EXPECT_EQ(r.dx, 0.0);
    EXPECT_EQ(r.ddx, 0.0);
    EXPECT_EQ(r.dddx, 0.0);
    EXPECT_EQ(ComputeDesiredMotion(r).theta, 0.0);  // the path's final heading, +x
  }
  // sigma(t) = 2 + 2 (u - H(u)), u = (t - 2) / 2: at the midpoint H(1/2) = 2.5/16 - 3/32 + 1/64.
  const double u = 0.5, big_h = 2.5 * std::pow(u, 4) - 3 * std::pow(u, 5) + std::pow(u, 6);
  EXPECT_NEAR(s->Evaluate(3.0).x, 2.0 + 2.0 * (u - big_h), 1e-14);
  EXPECT_NEAR(s->Evaluate(3.0).dx, 0.5, 1e-14);  // 1 - h(1/2) = 1/2
  // The derivatives inside the warp agree with finite differences (smooth there).
  for (double t : {2.3, 3.0, 3.7}) ExpectDerivativesConsistent(*s, t);
  // Continuous speed and acceleration at both ends of the warp (a smooth stop).
  for (double t : {2.0, 4.0}) {
    EXPECT_NEAR(s->Evaluate(t - 1e-9).dx, s->Evaluate(t + 1e-9).dx, 1e-8);
    EXPECT_NEAR(s->Evaluate(t - 1e-9).ddx, s->Evaluate(t + 1e-9).ddx, 1e-7);
  }
}

TEST(Reference, WaypointStopHoldsTheFinalHeadingOnACurve) {
  // Ends heading along the last segment's end tangent: theta_d at rest equals it.
  const auto s = SplineReference::ThroughWaypoints({{0, 0}, {2, 1}, {3, 3}}, 1.5, true);
  const ReferenceSample before = s->Evaluate(s->EndTime() - 1e-3);
  const double rest = ComputeDesiredMotion(s->Evaluate(s->EndTime() + 1.0)).theta;
  EXPECT_NEAR(rest, std::atan2(before.dy, before.dx), 1e-6);  // the tangent turns O(dt^2)
  EXPECT_EQ(s->Evaluate(s->EndTime() + 1.0).x, 3.0);
  EXPECT_EQ(s->Evaluate(s->EndTime() + 1.0).y, 3.0);
}

}  // namespace
}  // namespace biotrack
