#pragma once
// The Grossberg shunting neuron (docs/theory.md 3.1; paper eqs. 41-42, 47, 59-60):
//
//   dv_s/dt = -A v_s + (B - v_s) f(e) - (D + v_s) g(e),   f(e) = max(e, 0), g(e) = max(-e, 0)
//
// Starting inside [-D, B] the state stays there. For constant e the state relaxes with rate
// A + |e| to v_inf = (B f(e) - D g(e)) / (A + |e|), which for B = D is B e / (A + |e|).

#include <cmath>
#include <limits>

#include "biotrack/core/math.h"

namespace biotrack {

/// The three constants of one neuron: passive decay A, upper bound B, lower bound D (all > 0).
template <typename T>
struct NeuronGains {
  T A{};
  T B{};
  T D{};
};

/// The right-hand side dv_s/dt of the shunting equation.
template <typename T>
T ShuntingRate(const NeuronGains<T>& n, const T& s, const T& e) {
  if (Value(e) >= 0.0) return -n.A * s + (n.B - s) * e;
  return -n.A * s + (n.D + s) * e;  // (D + s) g(e) with g(e) = -e
}

/// Steady state for a constant input: (B f(e) - D g(e)) / (A + |e|).
template <typename T>
T ShuntingSteadyState(const NeuronGains<T>& n, const T& e) {
  using std::abs;
  const T bound = Value(e) >= 0.0 ? n.B : n.D;
  return bound * e / (n.A + abs(e));
}

/// The input that holds a steady state s, the inverse of ShuntingSteadyState: e = A s / (c - |s|)
/// (c = B for s >= 0, D below); NaN where |s| reaches c (no input gives it).
inline double ShuntingSteadyInput(const NeuronGains<double>& n, double s) {
  const double c = s >= 0 ? n.B : n.D;
  if (!(std::abs(s) < c)) return std::numeric_limits<double>::quiet_NaN();
  return n.A * s / (c - std::abs(s));
}

/// The BSMC margin of a channel (docs/theory.md 4.3): the largest constant disturbance its neuron
/// absorbs, k min(B, D); for one sign only, k D (delta > 0 drives e and s towards -D) or k B.
inline double BsmcMargin(double k, const NeuronGains<double>& n, int sign = 0) {
  if (sign > 0) return k * n.D;
  if (sign < 0) return k * n.B;
  return k * (n.B < n.D ? n.B : n.D);
}

/// Exact update over a hold of length dt with e held constant (docs/theory.md 3.1): the ODE is then
/// linear in v_s, so v_s(dt) = v_inf + (v_s - v_inf) exp(-(A + |e|) dt). It keeps [-D, B]
/// invariant for every dt, where explicit Euler leaves it once dt (A + |e|) > 1.
template <typename T>
T ShuntingHoldUpdate(const NeuronGains<T>& n, const T& s, const T& e, double dt) {
  using std::abs;
  using std::exp;
  const T rate = n.A + abs(e);
  const T s_inf = ShuntingSteadyState(n, e);
  return s_inf + (s - s_inf) * exp(-rate * dt);
}

}  // namespace biotrack
