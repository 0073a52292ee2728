#pragma once
// Lyapunov-decrease checks of docs/theory.md 4.1-4.3 (the README `lyapunov`).
//
// Functions (ids as in docs/theory.md 4):
//   V1 (BB, eq. 48):  V1 = e1^2/2 + e2^2/2 + e3^2/(2 k3) + k1 s1^2/(2 B1) + k2 s2^2/(2 k3 B2)
//      (CB, 4.1):     V1 = e1^2/2 + e2^2/2 + e3^2/(2 k3)
//      under the assumptions of 4.2: v = v_r, omega = omega_r (perfect velocity tracking).
//      The controller may still use the ramped v_d or drive neuron 2 by e2 (claims C3, C4):
//      then the cancellation fails and the check is expected to find increases.
//   V2_paper (eq. 62 as printed): e4^2/(2 B4) + e5^2/(2 B5) + k4 s4^2/(2 B4) + k5 s5^2/(2 B5)
//   V2 (corrected, 4.3):          e4^2/2 + e5^2/2 + k4 s4^2/(2 B4) + k5 s5^2/(2 B5)
//      (SMC: V2 = e4^2/2 + e5^2/2; V2_paper does not apply), with e4' = -k4 s4 (no
//      disturbance, unsaturated torque: the dynamic loop is decoupled, see dynamic_loop.h).
//      That V2 needs B = D (for B != D its cross term k s e (D/B - 1) has no sign). A channel
//      with B != D uses instead V = P(e) + Q(s) with
//        P'(e) = e/D (e >= 0), e/B (e < 0),   Q'(s) = k s / ((B - s)(D + s)),
//        Q(s) = -k (B ln(1 - s/B) + D ln(1 + s/D)) / (B + D)   (positive on (-D, B)),
//      whose derivative is -k A s^2/((B - s)(D + s)) - k s^2 |e| / (D (D + s)) for e >= 0 and
//      -k A s^2/((B - s)(D + s)) - k s^2 |e| / (B (B - s)) for e < 0: never positive.
//
// V-dot is evaluated analytically from the state by the chain rule (never by differencing V),
// at three sets of points: states along simulated trajectories, states sampled uniformly in a
// box around the equilibrium, and the maximiser of V-dot found by NLopt (BOBYQA started from
// the worst points of the first two sets). Because V-dot is evaluated pointwise from the state,
// integration error moves the visited points but cannot make an exact decrease look like an
// increase.
//
// Violation tolerance: V-dot is a sum of products whose exact cancellation leaves <= 0. In
// floating point each product of the chain rule carries a relative error of a few ulps, so a
// computed V-dot can exceed its exact value by about eps * (sum of |elementary products|) times
// the number of operations along the longest chain (about 10 here: a rate is a sum of up to
// three products, then multiplied by the state and a gain). A point violates the decrease when
//   V-dot > kRoundoffFactor * eps * scale,   scale = sum of |elementary products|,
// with kRoundoffFactor = 32 (a factor 3 of margin above the ~10 operations).

#include <array>
#include <string>
#include <vector>

#include "biotrack/config/config.h"

namespace biotrack::analysis {

inline constexpr double kRoundoffFactor = 32.0;

/// V-dot with the scale of its round-off (see above).
struct VdotValue {
  double vdot = 0;
  double scale = 0;
  double tolerance() const;
  bool violates() const { return vdot > tolerance(); }
};

/// The kinematic loop of docs/theory.md 4.2 as a 5-state system (x, y, theta, s1, s2) with v = v_r
/// and omega = omega_r; the reference and gains come from a SimConfig.
struct KinematicLoopOptions {
  double ramp_time_constant = 0.0;  ///< the controller's ramp (0 = the assumption of 4.2)
  Neuron2Input neuron2_input = Neuron2Input::kE3;
  double duration = 20.0;
  double sample_time = 0.01;  ///< output grid [s]
};

struct KinematicSample {
  double t = 0;
  std::array<double, 5> state{};  ///< x, y, theta, s1, s2
  std::array<double, 3> e{};      ///< e1, e2, e3
  double V = 0;
  VdotValue vdot;
};

/// Simulates the kinematic loop (CVODES Adams, rtol 1e-10) and returns V1 and V1-dot at every
/// output time. Throws NumericalError if the integrator fails.
std::vector<KinematicSample> SimulateKinematicLoop(const SimConfig& config,
                                                   const KinematicLoopOptions& o);

/// V1-dot at errors e, neuron states s1, s2 and time t (the reference gives v_d, omega_d).
VdotValue KinematicVdot(const SimConfig& config, const KinematicLoopOptions& o, double t,
                        const std::array<double, 3>& e, double s1, double s2, double* V = nullptr);

enum class DynamicFunction { kV2Paper, kV2 };

/// V2-dot (or V2_paper-dot) at (e4, e5, s4, s5), without disturbance.
VdotValue DynamicVdot(const SimConfig& config, DynamicFunction f,
                      const std::array<double, 4>& state, double* V = nullptr);

struct LyapunovPoint {
  bool valid = false;
  double t = 0;  ///< meaningful for V1 (time-varying reference); 0 for V2
  std::vector<std::pair<std::string, double>> state;
  std::string source;  ///< "trajectory:<name>", "sample" or "nlopt"
};

struct LyapunovOptions {
  int samples = 20000;        ///< states sampled in the box
  double error_box = 2.0;     ///< |e1|, |e2| <= error_box [m] (V1)
  double velocity_box = 5.0;  ///< |e4|, |e5| <= velocity_box (V2)
  int nlopt_starts = 4;
  int nlopt_evaluations = 1500;  ///< per start
  std::uint64_t seed = 1;
};

struct LyapunovCheck {
  std::string id;        ///< V1, V2_paper, V2
  std::string function;  ///< the formula checked
  bool applicable = true;
  std::string note;
  double max_vdot = -kInf;
  long violations = 0;
  long evaluated = 0;  ///< trajectory and sampled points (the NLopt point not included)
  long trajectory_violations = 0, sample_violations = 0;
  double nlopt_max_vdot = -kInf;
  bool nlopt_violation = false;
  LyapunovPoint worst;
  /// Violating points, the NLopt maximiser included.
  long total_violations() const { return violations + (nlopt_violation ? 1 : 0); }
  bool increases() const { return total_violations() > 0; }
};

/// V1 along kinematic-loop runs (the config's reference, and options `o`) and over the box.
LyapunovCheck CheckV1(const SimConfig& config, const KinematicLoopOptions& o,
                      const LyapunovOptions& lo = {});

/// V2_paper or V2 along undisturbed dynamic-loop runs from e4(0), e5(0) in {3, -3, 0.5} and
/// along the config's own undisturbed closed loop (continuous), and over the box.
LyapunovCheck CheckV2(const SimConfig& config, DynamicFunction f, const LyapunovOptions& lo = {});

}  // namespace biotrack::analysis
