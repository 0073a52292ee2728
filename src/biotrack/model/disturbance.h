#pragma once
// Matched disturbances added to the plant's accelerations (spec project decisions, 6.3):
//   v' += delta_v(t),  omega' += delta_omega(t)
// Forms: none; constant; sinusoid a sin(f t + phase); a step to `value` at time `at` (back to
// 0 at `until`); seeded
// band-limited noise (a sum of sinusoids with random frequencies in [0, bandwidth] and random
// phases, scaled to the requested standard deviation: smooth, so the integrator keeps its
// accuracy). Level `wheel_torque` takes the values as wheel torques (left, right) [N m] and
// converts them through Mbar^-1 Bbar.

#include <array>
#include <complex>
#include <cstdint>
#include <vector>

#include "biotrack/model/robot.h"

namespace biotrack {

struct DisturbanceParams {
  enum class Type { kNone, kConstant, kSinusoid, kStep, kNoise };
  enum class Level { kAcceleration, kWheelTorque };
  Type type = Type::kNone;
  Level level = Level::kAcceleration;
  std::array<double, 2> value{0.0, 0.0};      ///< constant and step
  std::array<double, 2> amplitude{0.0, 0.0};  ///< sinusoid
  std::array<double, 2> frequency{1.0, 1.0};  ///< sinusoid [rad/s]
  std::array<double, 2> phase{0.0, 0.0};      ///< sinusoid [rad]
  double at = 0.0;                            ///< step time [s]
  double until = kInf;                        ///< step end [s]: 0 again from then
  std::array<double, 2> std_dev{0.0, 0.0};    ///< noise
  double bandwidth = 5.0;                     ///< noise [rad/s]
};

/// For lambda <= 0 and the forcing exp(i f u) over [0, s]:
///   once  = int_0^s exp(lambda (s - u)) exp(i f u) du     (= s e[lambda s, i f s])
///   twice = int_0^s once(u) du                            (= s^2 e[0, lambda s, i f s])
/// with e[...] the divided differences of exp, computed without cancellation (f = 0:
/// s phi1(lambda s) and s^2 phi2(lambda s)).
struct LagIntegrals {
  std::complex<double> once, twice;
};
LagIntegrals LagOfExponential(double lambda, double f, double s);

class Disturbance {
 public:
  static constexpr int kNoiseComponents = 32;
  Disturbance() = default;
  Disturbance(const DisturbanceParams& p, const RobotParams& robot, std::uint64_t seed);
  /// (delta_v [m/s^2], delta_omega [rad/s^2]) at time t.
  std::array<double, 2> Evaluate(double t) const {
    switch (type_) {
      case DisturbanceParams::Type::kNone:
        return {0.0, 0.0};
      case DisturbanceParams::Type::kConstant:
        return value_;
      case DisturbanceParams::Type::kStep:
        return t >= at_ && t < until_ ? value_ : std::array<double, 2>{0.0, 0.0};
      default:
        return EvaluateSmooth(t);
    }
  }
  std::vector<double> Breakpoints(double t_end) const;

  /// First and second integrals from t0 over a span s, per channel c:
  ///   first[c] = int_0^s delta_c(t0 + u) du,  second[c] = int_0^s int_0^u delta_c(t0 + r) dr du.
  /// Closed forms for every type (sums of sinusoids included), so the sampled plant with the
  /// torque held integrates without an ODE solver (sim/internal/plant_hold.h).
  struct Integrals {
    std::array<double, 2> first{0.0, 0.0}, second{0.0, 0.0};
  };
  Integrals Integrate(double t0, double s) const;
  /// The same through a first-order lag with viscous friction b[c] >= 0 [1/s]:
  ///   first[c]  = int_0^s exp(-b (s - u)) delta_c(t0 + u) du   (what delta adds to v or omega)
  ///   second[c] = int_0^s first[c](u) du                      (what it adds to theta)
  /// Closed forms for every type (divided differences of exp, sim/internal/plant_hold.h); b = 0
  /// gives Integrate().
  Integrals IntegrateDamped(double t0, double s, const std::array<double, 2>& b) const;
  /// The largest angular frequency [rad/s] in the disturbance (0 for non-oscillating types).
  double MaxFrequency() const;
  bool active() const { return type_ != DisturbanceParams::Type::kNone; }

 private:
  std::array<double, 2> EvaluateSmooth(double t) const;
  DisturbanceParams::Type type_ = DisturbanceParams::Type::kNone;
  std::array<double, 2> value_{0.0, 0.0};
  double at_ = 0.0, until_ = kInf;
  // Sum of sinusoids per channel: amp_[c][j] sin(freq_[c][j] t + phase_[c][j]).
  std::array<std::vector<double>, 2> amp_, freq_, phase_;
};

}  // namespace biotrack
