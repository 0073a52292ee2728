#pragma once
// Reference trajectories (docs/theory.md 2.1, 6.1-6.4; docs/config.md `reference`).
//
// A reference gives the desired position and its time derivatives up to third order; the
// desired velocities follow (paper eqs. 10-11):
//   v_d = sqrt(x'^2 + y'^2),  omega_d = (x' y'' - y' x'') / v_d^2,  theta_d = atan2(y', x')
//   v_d' = (x' x'' + y' y'') / v_d,
//   omega_d' = (x' y''' - y' x''') / v_d^2 - 2 omega_d v_d' / v_d
// A reference declares its breakpoints: times where it (or one of its first three derivatives)
// jumps, such as the 8 s switch of the paper's step path. For t >= a breakpoint the new branch
// holds; the integrator stops there and restarts.

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace biotrack {

/// Desired position and its first three time derivatives at one time.
struct ReferenceSample {
  double x = 0, y = 0;
  double dx = 0, dy = 0;
  double ddx = 0, ddy = 0;
  double dddx = 0, dddy = 0;
  /// The desired heading where the reference stands still (NaN: undefined, reported as 0).
  double heading = std::numeric_limits<double>::quiet_NaN();
};

/// What the controllers use: desired pose, speeds and their derivatives.
struct DesiredMotion {
  double x = 0, y = 0, theta = 0;
  double v = 0, omega = 0;
  double v_dot = 0, omega_dot = 0;
};

/// Below this desired speed [m/s] the heading of the reference is undefined; DesiredMotion then
/// reports v = omega = 0 and theta = 0 (references are validated to move).
inline constexpr double kMinReferenceSpeed = 1e-9;

DesiredMotion ComputeDesiredMotion(const ReferenceSample& s);

/// A desired trajectory. Immutable; Evaluate is called from the ODE right-hand side.
class Reference {
 public:
  virtual ~Reference() = default;
  virtual ReferenceSample Evaluate(double t) const = 0;
  /// Times in (0, t_end) where the reference or its derivatives jump, sorted.
  virtual std::vector<double> Breakpoints(double t_end) const;
};

/// x = start + velocity t.
class LineReference final : public Reference {
 public:
  LineReference(double x0, double y0, double vx, double vy);
  ReferenceSample Evaluate(double t) const override;

 private:
  double x0_, y0_, vx_, vy_;
};

/// x = cx + R cos(w t + phi), y = cy + R sin(w t + phi).
class CircleReference final : public Reference {
 public:
  CircleReference(double cx, double cy, double radius, double rate, double phase);
  ReferenceSample Evaluate(double t) const override;

 private:
  double cx_, cy_, r_, w_, phi_;
};

/// The paper's discrete straight path (docs/theory.md 6.1): x = 2 + t, y = 2 for t < 8, then
/// variant A: x = 11 + t, B: x = 11 + (t - 8), C: x = 2 + t; y = 3.
class StepPathReference final : public Reference {
 public:
  enum class Variant { kA, kB, kC };
  explicit StepPathReference(Variant v);
  ReferenceSample Evaluate(double t) const override;
  std::vector<double> Breakpoints(double t_end) const override;
  static constexpr double kSwitchTime = 8.0;

 private:
  Variant variant_;
};

/// x = cx + ax sin(w t + phi), y = cy + ay sin(2 (w t + phi)).
class FigureEightReference final : public Reference {
 public:
  FigureEightReference(double cx, double cy, double ax, double ay, double rate, double phase);
  ReferenceSample Evaluate(double t) const override;

 private:
  double cx_, cy_, ax_, ay_, w_, phi_;
};

/// A natural cubic spline x(t), y(t) through timed points, continued linearly (with the end
/// tangent) outside them. Its third derivative jumps at the knots, which are breakpoints.
/// With a stop (waypoints `end: stop`) the spline's own time is warped near its end instead:
/// sigma(t) = t until t1 = T - D, then sigma' = 1 - h((t - t1) / L) with the quintic smoothstep
/// h(u) = 10u^3 - 15u^4 + 6u^5 and L = 2 D, so that sigma reaches the last knot T at t1 + L with
/// sigma' = sigma'' = 0: the reference decelerates smoothly to rest on the last point and stays
/// there, holding the path's final heading. D = min(1 s, the last segment's time).
class SplineReference final : public Reference {
 public:
  /// times strictly increasing, at least two points.
  SplineReference(std::vector<double> times, std::vector<double> xs, std::vector<double> ys);
  /// Points visited at constant chord speed: knot times from chord lengths / speed.
  static std::unique_ptr<SplineReference> ThroughWaypoints(
      const std::vector<std::array<double, 2>>& points, double speed, bool stop = false);
  ReferenceSample Evaluate(double t) const override;
  std::vector<double> Breakpoints(double t_end) const override;
  /// Decelerate to rest on the last point (see above).
  void StopAtEnd();
  /// The time the path ends: the last knot, or with a stop the time it comes to rest.
  double EndTime() const { return stop_ ? warp_start_ + warp_length_ : t_.back(); }

 private:
  struct Axis {
    std::vector<double> value, second;  // values and second derivatives at the knots
  };
  static Axis Fit(const std::vector<double>& t, const std::vector<double>& v);
  void EvalAxis(const Axis& a, double t, double* p, double* d1, double* d2, double* d3) const;
  ReferenceSample EvaluateSpline(double t) const;
  std::vector<double> t_;
  Axis x_, y_;
  bool stop_ = false;
  double warp_start_ = 0, warp_length_ = 0;
};

}  // namespace biotrack
