#include "biotrack/analysis/steady_tracking.h"

#include <algorithm>
#include <cmath>

#include "biotrack/config/build.h"
#include "biotrack/core/math.h"

namespace biotrack::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Where the bracketing of e1 (and of e2 for a neuron on e2) gives up [m]: far beyond any
// tolerance, so "no equilibrium within it" and "drifts off" are the same verdict.
constexpr double kFarError = 1e3;
constexpr int kMaxIterations = 100;  // Illinois converges in ~10; this only bounds a pathology

// The root of f nearest 0 in [-limit, limit]: steps outwards (e = +-1e-4 4^j) to the first sign
// change, then the Illinois variant of regula falsi on that bracket down to a width of 1e-13 of
// its end (superlinear, and never leaves the bracket); NaN when there is none or f is NaN first.
template <typename F>
double RootNearZero(const F& f, double limit) {
  const double f0 = f(0.0);
  if (f0 == 0.0) return 0.0;
  if (!std::isfinite(f0)) return kNaN;
  // The last point stepped to on each side (+, -) with a finite value of f's sign at 0.
  double last[2] = {0.0, 0.0}, flast[2] = {f0, f0};
  for (double step = 1e-4;; step *= 4) {
    const double x = std::min(step, limit);
    for (const int side_index : {0, 1}) {
      const double sign = side_index == 0 ? 1.0 : -1.0;
      const double fx = f(sign * x);
      if (!std::isfinite(fx)) continue;
      if ((fx > 0) == (f0 > 0)) {
        last[side_index] = sign * x;
        flast[side_index] = fx;
        continue;
      }
      double a = last[side_index], fa = flast[side_index], b = sign * x, fb = fx;
      int side = 0;
      for (int i = 0; i < kMaxIterations && std::abs(b - a) > 1e-13 * std::max(1.0, std::abs(b));
           ++i) {
        const double c = (a * fb - b * fa) / (fb - fa);
        const double fc = f(c);
        if (!std::isfinite(fc)) return kNaN;
        if (fc == 0.0) return c;
        if ((fc > 0) == (fb > 0)) {
          b = c;
          fb = fc;
          if (side == -1) fa *= 0.5;  // Illinois: the end kept twice has its value halved
          side = -1;
        } else {
          a = c;
          fa = fc;
          if (side == 1) fb *= 0.5;
          side = 1;
        }
      }
      return std::abs(fa) < std::abs(fb) ? a : b;
    }
    if (x >= limit) return kNaN;
  }
}

}  // namespace

SteadyTrackingSetup SteadyTrackingSetupOf(const SimConfig& config, int samples) {
  SteadyTrackingSetup s;
  s.law = StructureFromConfig(config.controller);
  s.loop = DeployedLoopOf(config);
  s.friction = ResidualFriction(s.loop);
  s.bias = ResidualBias(s.loop);
  s.tolerance = config.verification.tracking_tolerance;
  const double t_end = config.simulation.duration;
  const std::unique_ptr<Reference> ref =
      BuildReference(config.reference, config.base_dir, config.simulation.duration);
  const int n = std::max(1, samples);
  for (int i = 0; i < n; ++i) {
    const double t =
        t_end * (kTrackingFrom + (1.0 - kTrackingFrom) * (n == 1 ? 1.0 : double(i) / (n - 1)));
    const DesiredMotion m = ComputeDesiredMotion(ref->Evaluate(t));
    // A motion already sampled (a line, a circle: all of them) gives the same equilibrium.
    const bool seen = std::any_of(s.motions.begin(), s.motions.end(), [&](const DesiredMotion& o) {
      auto same = [](double a, double b) {
        return std::abs(a - b) <= 1e-12 * std::max({1.0, std::abs(a), std::abs(b)});
      };
      return same(o.v, m.v) && same(o.omega, m.omega) && same(o.v_dot, m.v_dot) &&
             same(o.omega_dot, m.omega_dot);
    });
    if (seen) continue;
    s.times.push_back(t);
    s.motions.push_back(m);
  }
  return s;
}

SteadyTrackingState SteadyTrackingAt(const SteadyTrackingSetup& s, const KinematicGains<double>& k,
                                     const DesiredMotion& m, const std::array<double, 2>& delta) {
  SteadyTrackingState st;
  const std::array<double, 2> rho = GainRatios(s.loop);
  const double demand4 = (1.0 - rho[0]) * m.v_dot - delta[0] + s.friction[0] * m.v - s.bias[0];
  const double demand5 =
      (1.0 - rho[1]) * m.omega_dot - delta[1] + s.friction[1] * m.omega - s.bias[1];
  st.e4 = ChannelSteadyError(s.loop.channel[0], rho[0], demand4);
  st.e5 = ChannelSteadyError(s.loop.channel[1], rho[1], demand5);
  if (!std::isfinite(st.e4) || !std::isfinite(st.e5)) {
    st.excess = std::max({0.0, ChannelDemandRatio(s.loop.channel[0], rho[0], demand4) - 1.0,
                          ChannelDemandRatio(s.loop.channel[1], rho[1], demand5) - 1.0});
    return st;
  }
  const bool bb = s.law.kinematic == KinematicLawType::kBioinspired;
  const bool on_e2 = bb && s.law.neuron2_input == Neuron2Input::kE2;
  // P(e1) and H: the steady neuron outputs the gains k1, k2 multiply (CB: the errors).
  auto along = [&](double e1) { return bb ? ShuntingSteadyState(k.neuron1, e1) : e1; };
  const double v = m.v, w = m.omega;
  // e2 from the turn-rate equation k2 H + k3 v e2 sinc e3 = e5, at a given e3.
  auto lateral = [&](double e3) {
    const double g = k.k3 * v * Sinc(e3);
    if (!on_e2) {
      const double h = bb ? ShuntingSteadyState(k.neuron2, e3) : e3;
      return g != 0.0 ? (st.e5 - k.k2 * h) / g : kNaN;
    }
    return RootNearZero(
        [&](double e2) { return k.k2 * ShuntingSteadyState(k.neuron2, e2) + g * e2 - st.e5; },
        kFarError);
  };
  if (std::abs(v) < kMinReferenceSpeed) {
    // A reference at rest: no lateral error is corrected (nor made); the along-track one is.
    st.e1 = bb ? ShuntingSteadyInput(k.neuron1, st.e4 / k.k1) : st.e4 / k.k1;
    st.e2 = 0.0;
    st.e3 = 0.0;
  } else {
    const double kappa = w / v;  // v_d sin e3 = omega_d e1
    const double limit =
        kappa != 0.0 ? std::min(kFarError, (1.0 - 1e-12) / std::abs(kappa)) : kFarError;
    auto heading = [&](double e1) { return std::asin(std::max(-1.0, std::min(1.0, kappa * e1))); };
    st.e1 = RootNearZero(
        [&](double e1) { return k.k1 * along(e1) - w * lateral(heading(e1)) - st.e4; }, limit);
    if (std::isfinite(st.e1)) {
      st.e3 = heading(st.e1);
      st.e2 = lateral(st.e3);
    }
  }
  st.exists = std::isfinite(st.e1) && std::isfinite(st.e2);
  st.position_error = st.exists ? std::hypot(st.e1, st.e2) : kInf;
  if (!st.exists && bb)  // the along-track neuron cannot give e4 / k1 (exact on a line)
    st.excess =
        std::max(0.0, std::abs(st.e4) / (k.k1 * (st.e4 >= 0 ? k.neuron1.B : k.neuron1.D)) - 1.0);
  return st;
}

SteadyTracking WorstSteadyTracking(const SteadyTrackingSetup& s, const KinematicGains<double>& k,
                                   double dv, double dw) {
  SteadyTracking w;
  bool first = true;
  for (const std::array<double, 2>& corner : BoundCorners(dv, dw))
    for (size_t i = 0; i < s.motions.size(); ++i) {
      const SteadyTrackingState st = SteadyTrackingAt(s, k, s.motions[i], corner);
      if (first || st.position_error > w.position_error ||
          (!st.exists && st.excess > w.state.excess)) {
        w.position_error = st.position_error;
        w.corner = corner;
        w.time = s.times[i];
        w.state = st;
        first = false;
      }
      w.excess = std::max(w.excess, st.excess);
    }
  return w;
}

SteadyTracking WorstSteadyTracking(const SimConfig& config, double dv, double dw) {
  return WorstSteadyTracking(SteadyTrackingSetupOf(config),
                             GainsFromConfig(config.controller).kinematic, dv, dw);
}

}  // namespace biotrack::analysis
