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

namespace {

using State = std::array<double, 9>;

constexpr double kPi = 3.14159265358979323846;
// Paper circle: centre (3, 3), radius 3, 1 rad/s, phase -pi/2 (starts at the origin heading +x).
constexpr double kCx = 3.0, kCy = 3.0, kR = 3.0, kW = 1.0, kPhase = -kPi / 2;
constexpr double kK1 = 1.0, kK2 = 1.0, kK3 = 2.0, kK4 = 1.0, kK5 = 1.0;
constexpr double kA12 = 4.0, kB12 = 2.0, kD12 = 2.0;  // neurons 1, 2
constexpr double kA45 = 8.0, kB45 = 4.0, kD45 = 4.0;  // neurons 4, 5
constexpr double kRamp = 0.5;                         // [s]

inline double Shunt(double a, double b, double d, double s, double e) {
  return e >= 0 ? -a * s + (b - s) * e : -a * s + (d + s) * e;
}

struct Rhs {
  long* calls;
  void operator()(const State& q, State& dq, double t) const {
    ++*calls;
    const double x = q[0], y = q[1], th = q[2], v = q[3], w = q[4];
    const double s1 = q[5], s2 = q[6], s4 = q[7], s5 = q[8];
    // Reference and its derivatives.
    const double ph = kW * t + kPhase, c = std::cos(ph), sn = std::sin(ph);
    const double xd = kCx + kR * c, yd = kCy + kR * sn;
    const double dx = -kR * kW * sn, dy = kR * kW * c;
    const double ddx = -kR * kW * kW * c, ddy = -kR * kW * kW * sn;
    const double dddx = kR * kW * kW * kW * sn, dddy = -kR * kW * kW * kW * c;
    const double v2 = dx * dx + dy * dy, vd = std::sqrt(v2);
    const double thd = std::atan2(dy, dx);
    const double wd = (dx * ddy - dy * ddx) / v2;
    const double vd_dot = (dx * ddx + dy * ddy) / vd;
    const double wd_dot = (dx * dddy - dy * dddx) / v2 - 2 * wd * vd_dot / vd;
    // Ramped desired speed.
    const double decay = std::exp(-t / kRamp);
    const double vc = vd * (1 - decay), vc_dot = vd_dot * (1 - decay) + vd * decay / kRamp;
    // Tracking errors and their rates.
    const double ct = std::cos(th), st = std::sin(th);
    const double ex = xd - x, ey = yd - y;
    const double e1 = ct * ex + st * ey, e2 = -st * ex + ct * ey;
    const double e3 = std::remainder(thd - th, 2 * kPi);
    const double c3 = std::cos(e3), s3 = std::sin(e3);
    const double e2d = -w * e1 + vd * s3, e3d = wd - w;  // e1' is not needed: BB uses s1'
    double sinc, dsinc;
    if (std::abs(e3) < 1e-4) {
      sinc = 1 - e3 * e3 / 6;
      dsinc = -e3 / 3;
    } else {
      sinc = s3 / e3;
      dsinc = (e3 * c3 - s3) / (e3 * e3);
    }
    // Kinematic law (bioinspired backstepping).
    const double s1d = Shunt(kA12, kB12, kD12, s1, e1), s2d = Shunt(kA12, kB12, kD12, s2, e3);
    const double vr = kK1 * s1 + vc * c3;
    const double wr = wd + kK2 * s2 + kK3 * vc * e2 * sinc;
    const double vr_dot = kK1 * s1d + vc_dot * c3 - vc * s3 * e3d;
    const double wr_dot =
        wd_dot + kK2 * s2d + kK3 * (e2d * vc * sinc + e2 * vc_dot * sinc + e2 * vc * dsinc * e3d);
    // Dynamic law (bioinspired sliding mode) and the body.
    const double e4 = vr - v, e5 = wr - w;
    dq[0] = v * ct;
    dq[1] = v * st;
    dq[2] = w;
    dq[3] = vr_dot + kK4 * s4;
    dq[4] = wr_dot + kK5 * s5;
    dq[5] = s1d;
    dq[6] = s2d;
    dq[7] = Shunt(kA45, kB45, kD45, s4, e4);
    dq[8] = Shunt(kA45, kB45, kD45, s5, e5);
  }
};

}  // namespace

int main(int argc, char** argv) {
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
