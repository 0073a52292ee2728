#pragma once
// A forward-mode dual number with N derivative components, for the sensitivity right-hand side
// (tuning/sensitivity.cc): ceres::Jet's derivative rules in plain arrays with fixed-length
// loops that the compiler inlines and vectorizes, where ceres::Jet's Eigen expressions ran as
// out-of-line loops (measured: the paper problem's 13-gain gradient 32 -> 17 ms, bench/
// gradient_options.md). Only the operations the closed loop's templates use. The value part is
// computed by the same double operations as the plain loop (ceres::Jet divides by multiplying
// with the reciprocal), so a value is the plain run's to the bit.

#include <cmath>

namespace biotrack::tuning {

template <int N>
struct Dual {
  double a = 0;
  double v[N] = {};

  Dual() = default;
  explicit Dual(double value) : a(value) {}

  Dual& operator+=(const Dual& g) { return *this = *this + g; }
  Dual& operator-=(const Dual& g) { return *this = *this - g; }
  Dual& operator*=(const Dual& g) { return *this = *this * g; }
  Dual& operator/=(const Dual& g) { return *this = *this / g; }
  Dual& operator+=(double s) {
    a += s;
    return *this;
  }
  Dual& operator-=(double s) {
    a -= s;
    return *this;
  }
  Dual& operator*=(double s) { return *this = *this * s; }
  Dual& operator/=(double s) { return *this = *this / s; }

  friend Dual operator+(const Dual& f) { return f; }
  friend Dual operator-(const Dual& f) {
    Dual r;
    r.a = -f.a;
    for (int i = 0; i < N; ++i) r.v[i] = -f.v[i];
    return r;
  }
  friend Dual operator+(const Dual& f, const Dual& g) {
    Dual r;
    r.a = f.a + g.a;
    for (int i = 0; i < N; ++i) r.v[i] = f.v[i] + g.v[i];
    return r;
  }
  friend Dual operator-(const Dual& f, const Dual& g) {
    Dual r;
    r.a = f.a - g.a;
    for (int i = 0; i < N; ++i) r.v[i] = f.v[i] - g.v[i];
    return r;
  }
  friend Dual operator*(const Dual& f, const Dual& g) {
    Dual r;
    r.a = f.a * g.a;
    for (int i = 0; i < N; ++i) r.v[i] = f.a * g.v[i] + f.v[i] * g.a;
    return r;
  }
  friend Dual operator/(const Dual& f, const Dual& g) {
    const double inv = 1.0 / g.a, q = f.a * inv;
    Dual r;
    r.a = f.a / g.a;
    for (int i = 0; i < N; ++i) r.v[i] = (f.v[i] - q * g.v[i]) * inv;
    return r;
  }
  friend Dual operator+(const Dual& f, double s) {
    Dual r = f;
    r.a = f.a + s;
    return r;
  }
  friend Dual operator+(double s, const Dual& f) {
    Dual r = f;
    r.a = s + f.a;
    return r;
  }
  friend Dual operator-(const Dual& f, double s) {
    Dual r = f;
    r.a = f.a - s;
    return r;
  }
  friend Dual operator-(double s, const Dual& f) {
    Dual r;
    r.a = s - f.a;
    for (int i = 0; i < N; ++i) r.v[i] = -f.v[i];
    return r;
  }
  friend Dual operator*(const Dual& f, double s) {
    Dual r;
    r.a = f.a * s;
    for (int i = 0; i < N; ++i) r.v[i] = f.v[i] * s;
    return r;
  }
  friend Dual operator*(double s, const Dual& f) {
    Dual r;
    r.a = s * f.a;
    for (int i = 0; i < N; ++i) r.v[i] = s * f.v[i];
    return r;
  }
  friend Dual operator/(const Dual& f, double s) {
    const double inv = 1.0 / s;
    Dual r;
    r.a = f.a / s;
    for (int i = 0; i < N; ++i) r.v[i] = f.v[i] * inv;
    return r;
  }
  friend Dual operator/(double s, const Dual& g) {
    const double inv = 1.0 / g.a, q = s * inv;
    Dual r;
    r.a = s / g.a;
    for (int i = 0; i < N; ++i) r.v[i] = -q * inv * g.v[i];
    return r;
  }

  friend bool operator<(const Dual& f, const Dual& g) { return f.a < g.a; }
  friend bool operator>(const Dual& f, const Dual& g) { return f.a > g.a; }
  friend bool operator<=(const Dual& f, const Dual& g) { return f.a <= g.a; }
  friend bool operator>=(const Dual& f, const Dual& g) { return f.a >= g.a; }
  friend bool operator<(const Dual& f, double s) { return f.a < s; }
  friend bool operator>(const Dual& f, double s) { return f.a > s; }
  friend bool operator<(double s, const Dual& f) { return s < f.a; }
  friend bool operator>(double s, const Dual& f) { return s > f.a; }

  // d/dx of each function times the derivative part (chain rule).
  friend Dual Scaled(double value, double slope, const Dual& f) {
    Dual r;
    r.a = value;
    for (int i = 0; i < N; ++i) r.v[i] = slope * f.v[i];
    return r;
  }
  friend Dual sin(const Dual& f) { return Scaled(std::sin(f.a), std::cos(f.a), f); }
  friend Dual cos(const Dual& f) { return Scaled(std::cos(f.a), -std::sin(f.a), f); }
  friend Dual exp(const Dual& f) {
    const double e = std::exp(f.a);
    return Scaled(e, e, f);
  }
  friend Dual abs(const Dual& f) { return Scaled(std::abs(f.a), std::copysign(1.0, f.a), f); }
};

}  // namespace biotrack::tuning
