// The loop a control engineer writes by hand, without biotrack, for the paper's circle with the
// bioinspired backstepping + bioinspired sliding-mode controller
// (configs/paper/circle_bb_bsmc.yaml): one inlined right-hand side in nine states, Boost.Odeint's
// controlled Dormand-Prince 5(4) stepper, integrate_adaptive from 0 to 20 s, no output rows, no
// metrics. It is the baseline of the throughput figures (bench/throughput.sh); nothing here
// includes or links biotrack.
//
//   paper_circle_odeint [--tol T] [--repeat N] [--reference]
//
// prints one JSON line: the final state, the integration's own wall time in seconds (`seconds`,
// the first integration in this process, and `seconds_min` over N repetitions), and the
// right-hand-side calls of one integration. --reference integrates once with odeint's
// Runge-Kutta-Fehlberg 7(8) at 1e-14 instead: the independent reference the accuracy figures use
// (a different method on this separately written right-hand side).
//
// The equations are those of the paper as biotrack's docs/theory.md states them: reference
// derivatives from the circle, v_d = |p_d'|, theta_d = atan2, omega_d = (x' y'' - y' x'') / v_d^2;
// the ramped desired speed v_c = v_d (1 - e^{-t/0.5}); errors in the body frame; shunting neurons
// s' = -A s + (B - s) max(e, 0) - (D + s) max(-e, 0); v_r = k1 s1 + v_c cos e3, omega_r = omega_d +
// k2 s2 + k3 v_c e2 sinc e3 and their analytic rates; a = v_r' + k4 s4, alpha = omega_r' + k5 s5;
// no torque limit, so the body accelerates as commanded.

#include <array>
#include <boost/numeric/odeint.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "paper_circle_rhs.h"

int main(int argc, char** argv) {
  using handwritten::Rhs;
  using handwritten::State;
  namespace odeint = boost::numeric::odeint;
  double tol = 3e-10;  // final-state error about 1e-10 against --reference
  long repeat = 1;
  bool reference = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--tol") && i + 1 < argc) {
      tol = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) {
      repeat = std::atol(argv[++i]);
    } else if (!std::strcmp(argv[i], "--reference")) {
      reference = true;
    } else {
      std::fprintf(stderr, "usage: %s [--tol T] [--repeat N] [--reference]\n", argv[0]);
      return 2;
    }
  }
  long calls = 0;
  State q{};
  double first = 0, best = 1e300;
  for (long r = 0; r < (reference ? 1 : repeat); ++r) {
    calls = 0;
    q = State{};
    const auto start = std::chrono::steady_clock::now();
    if (reference)
      odeint::integrate_adaptive(
          odeint::make_controlled(1e-14, 1e-14, odeint::runge_kutta_fehlberg78<State>()),
          Rhs{&calls}, q, 0.0, 20.0, 1e-4);
    else
      odeint::integrate_adaptive(
          odeint::make_controlled(tol, tol, odeint::runge_kutta_dopri5<State>()), Rhs{&calls}, q,
          0.0, 20.0, 1e-3);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r == 0) first = s;
    if (s < best) best = s;
  }
  std::printf(
      "{\"method\": \"%s\", \"tol\": %g, \"seconds\": %.9g, \"seconds_min\": %.9g, "
      "\"repeat\": %ld, \"rhs\": %ld, \"state\": [",
      reference ? "rkf78" : "dopri5", reference ? 1e-14 : tol, first, best, repeat, calls);
  for (int i = 0; i < 9; ++i) std::printf("%s%.17g", i ? ", " : "", q[i]);
  std::printf("]}\n");
  return 0;
}
