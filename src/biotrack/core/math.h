#pragma once
// Scalar helpers shared by every law. Each is a template on the scalar type T so the same code
// runs on double in the simulator and on forward-mode dual numbers (ceres::Jet) where the tuner
// and the noise fitter differentiate through it. Value(x) is the plain number behind either.

#include <cmath>
#include <limits>

namespace biotrack {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline double Value(double x) { return x; }
template <typename JetT>
auto Value(const JetT& x) -> decltype(x.a) {
  return x.a;
}

/// wrap(a) in (-pi, pi] (docs/theory.md 2.2). The shift is a constant, so derivatives pass through.
template <typename T>
T WrapAngle(const T& a) {
  const double shift = 2.0 * kPi * std::ceil((Value(a) - kPi) / (2.0 * kPi));
  return a - T(shift);
}

/// sinc(x) = sin(x)/x with sinc(0) = 1 (docs/theory.md 3.2). Below |x| = 1e-2 a Taylor series: its
/// first omitted term x^8/9! is below 3e-22 there, and it avoids the 0/0 of the direct form.
template <typename T>
T Sinc(const T& x) {
  using std::abs;
  using std::sin;
  if (abs(Value(x)) < 1e-2) {
    const T x2 = x * x;
    return T(1.0) - x2 / 6.0 + x2 * x2 / 120.0 - x2 * x2 * x2 / 5040.0;
  }
  return sin(x) / x;
}

/// d sinc/dx = (x cos x - sin x)/x^2 (docs/theory.md 3.7). The direct form cancels catastrophically
/// near 0 (it loses about 2 log10(1/x) digits), so below |x| = 1e-2 the series -x/3 + x^3/30 -
/// x^5/840
/// + x^7/45360 is used; its first omitted term is below 3e-21 there.
template <typename T>
T SincPrime(const T& x) {
  using std::abs;
  using std::cos;
  using std::sin;
  if (abs(Value(x)) < 1e-2) {
    const T x2 = x * x;
    return x * (-1.0 / 3.0 + x2 * (1.0 / 30.0 + x2 * (-1.0 / 840.0 + x2 / 45360.0)));
  }
  return (x * cos(x) - sin(x)) / (x * x);
}

/// sat(s) = s for |s| <= 1, sign(s) otherwise (docs/theory.md 3.5).
template <typename T>
T Sat(const T& s) {
  if (Value(s) > 1.0) return T(1.0);
  if (Value(s) < -1.0) return T(-1.0);
  return s;
}

/// Clamp to [-limit, limit]; limit may be +inf.
template <typename T>
T ClampSymmetric(const T& x, double limit) {
  if (Value(x) > limit) return T(limit);
  if (Value(x) < -limit) return T(-limit);
  return x;
}

/// phi(z) = (1 - exp(-z)) / z with phi(0) = 1, smooth through 0 (double or ceres::Jet).
/// Below |z| = 1e-2 the Taylor series to z^6 (truncation below 3e-19, and its derivative
/// below 2e-16); above it -expm1(-z) / z, whose derivative loses at most eps / z^2 = 2e-12.
template <typename T>
T HoldFactor(const T& z) {
  using std::abs;
  using std::expm1;
  if (abs(Value(z)) < 1e-2)
    return T(1.0) - z * (T(1.0 / 2) -
                         z * (T(1.0 / 6) -
                              z * (T(1.0 / 24) -
                                   z * (T(1.0 / 120) - z * (T(1.0 / 720) - z * T(1.0 / 5040))))));
  return -expm1(-z) / z;
}

/// The held-torque step of x' = g u - b x + d over dt: x_k = a x_{k-1} + c (g u + d) with
/// a = exp(-b dt), c = (1 - a) / b = dt phi(b dt) (c = dt at b = 0).
template <typename T>
void HoldCoefficients(const T& b, double dt, T* a, T* c) {
  using std::exp;
  const T z = b * dt;
  *a = exp(-z);
  *c = dt * HoldFactor(z);
}

}  // namespace biotrack
