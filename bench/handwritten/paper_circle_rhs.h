#pragma once
// The hand-written right-hand side of bench/handwritten/paper_circle_odeint.cc (the paper circle,
// BB + BSMC, nine states, written out inline without biotrack), shared with
// bench/throughput_bench.cc so both time the same loop.

#include <array>
#include <cmath>

namespace handwritten {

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

}  // namespace handwritten
