#include "biotrack/model/disturbance.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "biotrack/core/random.h"

namespace biotrack {

namespace {

// Divided differences of exp, for the lag integrals below (x real <= 0, y imaginary):
//   e[x, y]    = int_0^1 exp((1 - t) x + t y) dt           = sum_n h_n(x, y) / (n + 1)!
//   e[0, x, y] = (Hermite-Genocchi over the 2-simplex)      = sum_n h_n(x, y) / (n + 2)!
// with h_n(x, y) = sum_k x^k y^(n-k). The series for max(|x|, |y|) <= 1, where 25 terms leave
// an error below (n + 1) / (n + 2)! ~ 1e-25; otherwise the recursions
//   e[x, y] = (e^x - e^y) / (x - y),   e[0, x, y] = (e[x, y] - e[0, x]) / y  (or x for y)
// dividing by the larger of |x|, |y| (> 1), so that no cancellation is amplified beyond 1.
// The series of both, for a scalar T: std::complex<double> in general, double for y = 0 (no
// forcing frequency: the plant's friction lag over a held sample). With y = 0 every imaginary
// part of the complex path is zero and each complex operation reduces to the real one, so the
// real instantiation gives the same bits without libgcc's complex division (__divdc3), which
// took 60 % of a warehouse tuning's time; the factorials are real in both (complex / real is
// inlined).
template <typename T>
struct DividedDifferences {
  T d1, d2;  // e[x, y], e[0, x, y]
};
template <typename T>
DividedDifferences<T> ExpDividedDifferencesSeries(T x, T y) {
  T h = 1.0, ypow = 1.0;
  double fact1 = 1.0, fact2 = 2.0;  // h_0 = 1; (n + 1)!, (n + 2)! at n = 0
  T d1 = 0.0, d2 = 0.0;
  for (int n = 0; n < 25; ++n) {
    if (n > 0) {
      ypow *= y;
      h = x * h + ypow;
      fact1 *= static_cast<double>(n + 1);
      fact2 *= static_cast<double>(n + 2);
    }
    d1 += h / fact1;
    d2 += h / fact2;
  }
  return {d1, d2};
}

DividedDifferences<std::complex<double>> ExpDividedDifferences(std::complex<double> x,
                                                               std::complex<double> y) {
  using C = std::complex<double>;
  if (std::max(std::abs(x), std::abs(y)) <= 1.0) return ExpDividedDifferencesSeries(x, y);
  // phi1(z) = e[0, z] = (e^z - 1) / z, by its series where |z| <= 1.
  auto phi1 = [](C z) {
    if (std::abs(z) > 1.0) return (std::exp(z) - 1.0) / z;
    C term = 1.0, sum = 1.0;
    for (int n = 1; n < 25; ++n) {
      term *= z / static_cast<double>(n + 1);
      sum += term;
    }
    return sum;
  };
  const C d1 = (std::exp(x) - std::exp(y)) / (x - y);
  const C d2 = std::abs(y) >= std::abs(x) ? (d1 - phi1(x)) / y : (d1 - phi1(y)) / x;
  return {d1, d2};
}

// y = 0: phi1(x), phi2(x), the same operations in real arithmetic (the recursion's phi1(0) = 1).
DividedDifferences<double> ExpDividedDifferencesReal(double x) {
  if (std::abs(x) <= 1.0) return ExpDividedDifferencesSeries(x, 0.0);
  const double d1 = (std::exp(x) - 1.0) / x;
  return {d1, (d1 - 1.0) / x};
}

}  // namespace

LagIntegrals LagOfExponential(double lambda, double f, double s) {
  if (f == 0.0) {
    const DividedDifferences<double> dd = ExpDividedDifferencesReal(lambda * s);
    return {std::complex<double>(s * dd.d1, 0.0), std::complex<double>(s * s * dd.d2, 0.0)};
  }
  const DividedDifferences<std::complex<double>> dd = ExpDividedDifferences(
      std::complex<double>(lambda * s, 0.0), std::complex<double>(0.0, f * s));
  return {s * dd.d1, s * s * dd.d2};
}

Disturbance::Disturbance(const DisturbanceParams& p, const RobotParams& robot, std::uint64_t seed)
    : type_(p.type), at_(p.at), until_(p.until) {
  // Acceleration per unit of the given quantity, channel by channel.
  auto to_accel = [&](std::array<double, 2> q) -> std::array<double, 2> {
    if (p.level == DisturbanceParams::Level::kAcceleration) return q;
    const BodyAccel<double> a = TorqueToAccel(robot, WheelTorques<double>{q[0], q[1]});
    return {a.v, a.omega};
  };
  value_ = to_accel(p.value);
  if (type_ == DisturbanceParams::Type::kSinusoid) {
    // A wheel-torque sinusoid maps to a sum of the two wheels' sinusoids in each channel.
    if (p.level == DisturbanceParams::Level::kAcceleration) {
      for (int c = 0; c < 2; ++c) {
        amp_[c] = {p.amplitude[c]};
        freq_[c] = {p.frequency[c]};
        phase_[c] = {p.phase[c]};
      }
    } else {
      const std::array<double, 2> left = to_accel({p.amplitude[0], 0.0});
      const std::array<double, 2> right = to_accel({0.0, p.amplitude[1]});
      for (int c = 0; c < 2; ++c) {
        amp_[c] = {left[c], right[c]};
        freq_[c] = {p.frequency[0], p.frequency[1]};
        phase_[c] = {p.phase[0], p.phase[1]};
      }
    }
  } else if (type_ == DisturbanceParams::Type::kNoise) {
    SplitMix64 rng(seed ^ 0x6a09e667f3bcc909ULL);
    std::array<std::vector<double>, 2> wheel_amp;
    for (int c = 0; c < 2; ++c) {
      // Each component has power a^2/2; K of them sum to the requested variance.
      const double a = p.std_dev[c] * std::sqrt(2.0 / kNoiseComponents);
      for (int j = 0; j < kNoiseComponents; ++j) {
        amp_[c].push_back(a);
        freq_[c].push_back(p.bandwidth * rng.Uniform());
        phase_[c].push_back(2.0 * kPi * rng.Uniform());
      }
    }
    if (p.level == DisturbanceParams::Level::kWheelTorque) {
      // Channel c of the torque noise feeds both acceleration channels; keep all components.
      std::array<std::vector<double>, 2> amp, freq, phase;
      for (int wheel = 0; wheel < 2; ++wheel) {
        std::array<double, 2> unit{0.0, 0.0};
        unit[wheel] = 1.0;
        const std::array<double, 2> gain = to_accel(unit);
        for (int c = 0; c < 2; ++c)
          for (int j = 0; j < kNoiseComponents; ++j) {
            amp[c].push_back(gain[c] * amp_[wheel][j]);
            freq[c].push_back(freq_[wheel][j]);
            phase[c].push_back(phase_[wheel][j]);
          }
      }
      amp_ = amp;
      freq_ = freq;
      phase_ = phase;
    }
  }
}

std::array<double, 2> Disturbance::EvaluateSmooth(double t) const {
  std::array<double, 2> out{0.0, 0.0};
  for (int c = 0; c < 2; ++c)
    for (size_t j = 0; j < amp_[c].size(); ++j)
      out[c] += amp_[c][j] * std::sin(freq_[c][j] * t + phase_[c][j]);
  return out;
}

Disturbance::Integrals Disturbance::Integrate(double t0, double s) const {
  Integrals out;
  switch (type_) {
    case DisturbanceParams::Type::kNone:
      return out;
    case DisturbanceParams::Type::kConstant:
      for (int c = 0; c < 2; ++c) {
        out.first[c] = value_[c] * s;
        out.second[c] = 0.5 * value_[c] * s * s;
      }
      return out;
    case DisturbanceParams::Type::kStep: {
      // The pulse on [at, until) is a step up at `at` less a step up at `until`; a step up at
      // time a acts over the last r = s - max(0, a - t0) of the span (r >= 0).
      const double r_on = std::max(0.0, s - std::max(0.0, at_ - t0));
      const double r_off = std::max(0.0, s - std::max(0.0, until_ - t0));
      for (int c = 0; c < 2; ++c) {
        out.first[c] = value_[c] * (r_on - r_off);
        out.second[c] = 0.5 * value_[c] * (r_on * r_on - r_off * r_off);
      }
      return out;
    }
    default:
      break;
  }
  for (int c = 0; c < 2; ++c)
    for (size_t j = 0; j < amp_[c].size(); ++j) {
      const double a = amp_[c][j], f = freq_[c][j];
      const double psi = f * t0 + phase_[c][j];
      const double sp = std::sin(psi), cp = std::cos(psi);
      const double fs = f * s;
      if (std::abs(fs) < 1e-3) {
        // Taylor series in f s: the direct forms cancel; the first omitted terms are
        // (f s)^4 / 120 relative, below 1e-14.
        const double s2 = s * s, s3 = s2 * s, s4 = s3 * s;
        out.first[c] +=
            a * (s * sp + f * s2 / 2 * cp - f * f * s3 / 6 * sp - f * f * f * s4 / 24 * cp);
        out.second[c] += a * (s2 / 2 * sp + f * s3 / 6 * cp - f * f * s4 / 24 * sp -
                              f * f * f * s4 * s / 120 * cp);
      } else {
        const double se = std::sin(psi + fs), ce = std::cos(psi + fs);
        out.first[c] += a / f * (cp - ce);
        out.second[c] += a / f * (s * cp - (se - sp) / f);
      }
    }
  return out;
}

Disturbance::Integrals Disturbance::IntegrateDamped(double t0, double s,
                                                    const std::array<double, 2>& b) const {
  if (b[0] == 0.0 && b[1] == 0.0) return Integrate(t0, s);
  Integrals out;
  switch (type_) {
    case DisturbanceParams::Type::kNone:
      return out;
    case DisturbanceParams::Type::kConstant:
    case DisturbanceParams::Type::kStep: {
      // A step up acting over the last r of the span gives first = value r phi1(-b r),
      // second = value r^2 phi2(-b r); the step's pulse on [at, until) is the one at `at` less
      // the one at `until` (a constant: a step at the span's start that never ends).
      const bool step = type_ == DisturbanceParams::Type::kStep;
      const double r_on = std::max(0.0, s - (step ? std::max(0.0, at_ - t0) : 0.0));
      const double r_off = step ? std::max(0.0, s - std::max(0.0, until_ - t0)) : 0.0;
      for (int c = 0; c < 2; ++c) {
        const LagIntegrals on = LagOfExponential(-b[c], 0.0, r_on);
        const LagIntegrals off = LagOfExponential(-b[c], 0.0, r_off);
        out.first[c] = value_[c] * (on.once.real() - off.once.real());
        out.second[c] = value_[c] * (on.twice.real() - off.twice.real());
      }
      return out;
    }
    default:
      break;
  }
  // a sin(f (t0 + u) + phase) = a Im(exp(i psi) exp(i f u)), psi = f t0 + phase.
  for (int c = 0; c < 2; ++c)
    for (size_t j = 0; j < amp_[c].size(); ++j) {
      const double a = amp_[c][j], f = freq_[c][j];
      const std::complex<double> rot = std::polar(1.0, f * t0 + phase_[c][j]);
      const LagIntegrals li = LagOfExponential(-b[c], f, s);
      out.first[c] += a * (rot * li.once).imag();
      out.second[c] += a * (rot * li.twice).imag();
    }
  return out;
}

double Disturbance::MaxFrequency() const {
  double m = 0.0;
  for (int c = 0; c < 2; ++c)
    for (double f : freq_[c]) m = std::max(m, std::abs(f));
  return m;
}

std::vector<double> Disturbance::Breakpoints(double t_end) const {
  std::vector<double> out;
  if (type_ != DisturbanceParams::Type::kStep) return out;
  for (const double t : {at_, until_})
    if (t > 0.0 && t < t_end) out.push_back(t);
  return out;
}

}  // namespace biotrack
