#include "biotrack/sim/internal/plant_hold.h"

#include <algorithm>
#include <cmath>

namespace biotrack {

namespace {

// 6-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 6> kNodes = {-0.932469514203152,   -0.6612093864662645,
                                          -0.23861918608319693, 0.23861918608319693,
                                          0.6612093864662645,   0.932469514203152};
constexpr std::array<double, 6> kWeights = {0.17132449237916975, 0.36076157304813894,
                                            0.46791393457269137, 0.46791393457269137,
                                            0.36076157304813894, 0.17132449237916975};

// One smooth span [t0, t0 + h] (no breakpoint inside).
int AdvanceSmooth(const Disturbance& d, const BodyAccel<double>& a, double t0, double h,
                  PlantState* st) {
  const PlantState s0 = *st;
  // Bound on the heading rate and the disturbance's oscillation over the span.
  const Disturbance::Integrals whole = d.Integrate(t0, h);
  const double rate =
      std::max(std::abs(s0.omega), std::abs(s0.omega + a.omega * h + whole.first[1])) +
      std::abs(a.omega) * h + std::abs(whole.first[1]);
  const double turn = (rate + d.MaxFrequency()) * h;
  const int m = std::max(1, static_cast<int>(std::ceil(turn / 0.5)));
  const double hs = h / m;
  double ix = 0.0, iy = 0.0;
  for (int j = 0; j < m; ++j) {
    const double base = j * hs;
    for (size_t i = 0; i < kNodes.size(); ++i) {
      const double u = base + 0.5 * hs * (kNodes[i] + 1.0);
      const Disturbance::Integrals in = d.Integrate(t0, u);
      const double v = s0.v + a.v * u + in.first[0];
      const double th = s0.theta + s0.omega * u + 0.5 * a.omega * u * u + in.second[1];
      const double w = 0.5 * hs * kWeights[i];
      ix += w * v * std::cos(th);
      iy += w * v * std::sin(th);
    }
  }
  st->x = s0.x + ix;
  st->y = s0.y + iy;
  st->v = s0.v + a.v * h + whole.first[0];
  st->omega = s0.omega + a.omega * h + whole.first[1];
  st->theta = s0.theta + s0.omega * h + 0.5 * a.omega * h * h + whole.second[1];
  return m;
}

// One smooth span with friction b = (b_v, b_w), not both zero.
int AdvanceSmoothDamped(const Disturbance& d, const BodyAccel<double>& a,
                        const std::array<double, 2>& b, double t0, double h, PlantState* st) {
  const PlantState s0 = *st;
  // The undamped bound on the heading rate bounds the damped one too (friction only slows).
  const Disturbance::Integrals whole_free = d.Integrate(t0, h);
  const double rate =
      std::max(std::abs(s0.omega), std::abs(s0.omega + a.omega * h + whole_free.first[1])) +
      std::abs(a.omega) * h + std::abs(whole_free.first[1]);
  const double turn = (rate + d.MaxFrequency()) * h;
  const int m = std::max(1, static_cast<int>(std::ceil(turn / 0.5)));
  const double hs = h / m;
  // Held acceleration and initial velocity through the lag: u phi1(-b u), u^2 phi2(-b u).
  auto lag = [&](int c, double u) { return LagOfExponential(-b[c], 0.0, u); };
  auto velocity = [&](int c, double u, double x0, double acc, double dist_once) {
    const LagIntegrals li = lag(c, u);
    return x0 * std::exp(-b[c] * u) + acc * li.once.real() + dist_once;
  };
  auto heading = [&](double u, double dist_twice) {
    const LagIntegrals li = lag(1, u);
    return s0.theta + s0.omega * li.once.real() + a.omega * li.twice.real() + dist_twice;
  };
  double ix = 0.0, iy = 0.0;
  for (int j = 0; j < m; ++j) {
    const double base = j * hs;
    for (size_t i = 0; i < kNodes.size(); ++i) {
      const double u = base + 0.5 * hs * (kNodes[i] + 1.0);
      const Disturbance::Integrals in = d.IntegrateDamped(t0, u, b);
      const double v = velocity(0, u, s0.v, a.v, in.first[0]);
      const double th = heading(u, in.second[1]);
      const double w = 0.5 * hs * kWeights[i];
      ix += w * v * std::cos(th);
      iy += w * v * std::sin(th);
    }
  }
  const Disturbance::Integrals whole = d.IntegrateDamped(t0, h, b);
  st->x = s0.x + ix;
  st->y = s0.y + iy;
  st->v = velocity(0, h, s0.v, a.v, whole.first[0]);
  st->omega = velocity(1, h, s0.omega, a.omega, whole.first[1]);
  st->theta = heading(h, whole.second[1]);
  return m;
}

}  // namespace

int AdvancePlantHeld(const Disturbance& d, const BodyAccel<double>& held, double t0, double h,
                     PlantState* state) {
  return AdvancePlantHeld(d, held, {0.0, 0.0}, t0, h, state);
}

int AdvancePlantHeld(const Disturbance& d, const BodyAccel<double>& held,
                     const std::array<double, 2>& friction, double t0, double h,
                     PlantState* state) {
  const bool damped = friction[0] != 0.0 || friction[1] != 0.0;
  auto smooth = [&](double from, double span) {
    return damped ? AdvanceSmoothDamped(d, held, friction, from, span, state)
                  : AdvanceSmooth(d, held, from, span, state);
  };
  int pieces = 0;
  double t = t0;
  const double t_end = t0 + h;
  for (double b : d.Breakpoints(kInf)) {
    if (b <= t || b >= t_end) continue;
    pieces += smooth(t, b - t);
    t = b;
  }
  pieces += smooth(t, t_end - t);
  return pieces;
}

}  // namespace biotrack
