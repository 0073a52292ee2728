#pragma once
// The simulation config of docs/config.md: plain structs with the paper's defaults.
// config/config_io.h reads and writes them as YAML through the Visit functions in
// config/internal/visit.h, so the file format and these structs cannot drift apart.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "biotrack/control/laws.h"
#include "biotrack/model/disturbance.h"
#include "biotrack/model/robot.h"

namespace biotrack {

struct ReferenceConfig {
  enum class Type { kLine, kCircle, kStepPath, kFigureEight, kWaypoints, kCsv };
  enum class StepVariant { kA, kB, kC };
  enum class End { kStop, kContinue };
  Type type = Type::kCircle;
  std::array<double, 2> start{0.0, 0.0};      // line
  std::array<double, 2> velocity{1.0, 0.0};   // line
  std::array<double, 2> center{3.0, 3.0};     // circle, figure_eight
  double radius = 3.0;                        // circle
  double angular_rate = 1.0;                  // circle, figure_eight [rad/s]
  double phase = -kPi / 2;                    // circle, figure_eight [rad]
  std::array<double, 2> size{3.0, 2.0};       // figure_eight
  StepVariant variant = StepVariant::kC;      // step_path
  std::vector<std::array<double, 2>> points;  // waypoints
  double speed = 1.0;                         // waypoints [m/s]
  End end = End::kStop;                       // waypoints: after the last point
  std::string file;                           // csv: t,x,y
};

struct InitialStateConfig {
  double x = 0.0, y = 0.0, theta = 0.0, v = 0.0, omega = 0.0;
};

struct NeuronConfig {
  double A = 4.0, B = 2.0, D = 2.0;
};

struct KinematicConfig {
  KinematicLawType law = KinematicLawType::kBioinspired;
  double k1 = 1.0, k2 = 1.0, k3 = 2.0;
  NeuronConfig neuron1{4.0, 2.0, 2.0};
  NeuronConfig neuron2{4.0, 2.0, 2.0};
  Neuron2Input neuron2_input = Neuron2Input::kE3;
  /// [s]; 0 = no ramp. NaN until resolved: then 0.5 for BB and 0 for CB (spec decisions).
  double ramp_time_constant = std::numeric_limits<double>::quiet_NaN();
};

struct DynamicConfig {
  DynamicLawType law = DynamicLawType::kBioinspiredSmc;
  double k4 = 1.0, k5 = 1.0;
  NeuronConfig neuron4{8.0, 4.0, 4.0};
  NeuronConfig neuron5{8.0, 4.0, 4.0};
  double C4 = 2.0, C5 = 2.0, phi4 = 1.0, phi5 = 1.0;
};

struct ControllerConfig {
  KinematicConfig kinematic;
  DynamicConfig dynamic;
  MeasurementRange measurement_range;  ///< what the deployed controller takes for a reading
};

struct SimulationConfig {
  enum class Mode { kContinuous, kSampled };
  enum class ReferenceDerivative { kAnalytic, kBackwardDifference };
  enum class Method { kAdams, kBdf };
  enum class PlantIntegrator { kExact, kCvodes };
  Mode mode = Mode::kContinuous;
  double duration = 20.0;     ///< [s]
  double sample_time = 0.01;  ///< [s] control period (sampled) and output grid (both)
  double rtol = 1e-8;
  double atol = 1e-10;
  ReferenceDerivative reference_derivative = ReferenceDerivative::kAnalytic;
  Method method = Method::kAdams;
  /// Sampled mode: the plant over a held sample in closed form + Gauss-Legendre quadrature
  /// (sim/internal/plant_hold.h), or by CVODES restarted at every sample.
  PlantIntegrator plant_integrator = PlantIntegrator::kExact;
  /// A run whose |state| exceeds this in any component has diverged.
  double divergence_threshold = 1e6;
  /// A continuous run that has taken more than this many integrator steps per simulated second
  /// (over at least one second; each restart at a breakpoint adds kStepsPerRestart) ends with
  /// status integrator_failed: its loop is stiff far beyond a robot's time scales. The shipped
  /// continuous configs need at most 153; .inf never stops a run. NaN (absent, and then not
  /// written, so that a config's text and its campaign and problem hashes stay what they were):
  /// kDefaultMaxStepsPerSecond, MaxStepsPerSecond.
  double max_steps_per_second = std::numeric_limits<double>::quiet_NaN();
};

inline constexpr double kDefaultMaxStepsPerSecond = 1e4;
/// The step budget's allowance for each restart at a breakpoint (a reference knot, a
/// disturbance step): CVODES starts again from small steps there.
inline constexpr double kStepsPerRestart = 100;
inline double MaxStepsPerSecond(const SimulationConfig& s) {
  return std::isnan(s.max_steps_per_second) ? kDefaultMaxStepsPerSecond : s.max_steps_per_second;
}

/// A covariance: written as the list of its diagonal or as a list of rows.
using Covariance = Eigen::MatrixXd;

struct NoiseModelConfig {
  Covariance process_cov;
  Covariance meas_cov;
};

struct NoiseConfig {
  NoiseModelConfig velocity;
  NoiseModelConfig pose;
  NoiseConfig();
};

struct FilterConfig {
  enum class Type { kNone, kKf, kSif, kAsif, kEkf, kUkf, kEsif, kAesif };
  Type type = Type::kNone;
  Covariance process_cov;  ///< empty = the truth in `noise`
  Covariance meas_cov;     ///< empty = the truth in `noise`
  /// Multipliers of the covariances above (or of the truth they default to): the filter assumes
  /// Q = process_cov_scale * process_cov and R = meas_cov_scale * meas_cov. A tuning problem may
  /// search them (a filter that assumes the datasheet often tracks better trusting its model less).
  /// NaN (absent, and then not written): 1, CovScale.
  double process_cov_scale = std::numeric_limits<double>::quiet_NaN();
  double meas_cov_scale = std::numeric_limits<double>::quiet_NaN();
  double initial_cov_scale = 10.0;  ///< P0 = scale * Q (paper: P0 = 10 R)
  /// ASIF/AESIF switch: an innovation beyond switch_c of its standard deviations; fixed
  /// boundary c sqrt(S_ii) / K_ss (estimation/filters.h; docs/theory.md's 5 sqrt(N) at W = N is
  /// c = 3.09). NaN (absent): ResolvedSwitchC's default, which validation fills in.
  double switch_c = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> fixed_boundary;  ///< delta_fix per channel; empty = from switch_c
  /// ASIF/AESIF: the SIF boundary after a switch is post_switch_c sqrt(S_ii) (estimation/
  /// filters.h); 0 = the switch's boundary (the paper's filter); NaN (absent): kDefaultPostSwitchC,
  /// which validation fills in.
  double post_switch_c = std::numeric_limits<double>::quiet_NaN();
  double ukf_alpha = 1.0, ukf_beta = 2.0, ukf_kappa = 0.0;
  /// Pose filter: what its input (v_hat, omega_hat) is taken to be: uncertain by the velocity
  /// filter's covariance (velocity_filter, the default), which the prediction propagates
  /// (estimation/filters.h SetInputCovariance), or exact (none, the paper's EKF).
  enum class InputUncertainty { kNone, kVelocityFilter };
  InputUncertainty input_uncertainty = InputUncertainty::kVelocityFilter;
};

/// A covariance scale as given, 1 when absent.
inline double CovScale(double scale) { return std::isnan(scale) ? 1.0 : scale; }

/// post_switch_c's default for the ASIF/AESIF (docs/theory.md 5.3).
inline constexpr double kDefaultPostSwitchC = 4.0;
/// switch_c as given, else its default: 4 for the ASIF/AESIF (measured in the loop at W/N = 1,
/// 1/10, 1/100 under model faults and disturbance steps, docs/theory.md 5.3), 3.09 for the
/// SIF/ESIF boundary (the paper's 5 sqrt(N) at W = N; 4 costs the SIF 12-23 % RMSE).
double ResolvedSwitchC(const FilterConfig& f);
/// post_switch_c as given, else kDefaultPostSwitchC for the ASIF/AESIF and 0 (no boundary of its
/// own) for the others.
double ResolvedPostSwitchC(const FilterConfig& f);

struct EstimationConfig {
  bool enabled = false;  ///< true when the config has an `estimation` block
  FilterConfig velocity_filter;
  FilterConfig pose_filter;
};

/// One entry of `faults:`. Model faults (state_scale, increment_scale) change what a filter's
/// process model assumes; measurement faults change what a sensor reports (sampled loop with
/// estimation). Active for samples t with at <= t < until.
struct FaultConfig {
  enum class Model { kPose, kVelocity };
  enum class Kind {
    kStateScale,
    kIncrementScale,
    kMeasurementBias,  ///< the sensor adds `bias`
    kDropout,          ///< no measurement: the filters predict only
    kStuck,            ///< the sensor repeats its last reading before `at`
    kOutliers,         ///< with probability `rate` per sample a spike of +-size
  };
  double at = 0.0;
  double until = kInf;  ///< [s] end (exclusive); .inf = never ends
  Model model = Model::kPose;
  Kind kind = Kind::kStateScale;
  std::vector<double> factors;  ///< state_scale, increment_scale: one per state
  std::vector<double> bias;     ///< measurement_bias: one per measured component
  std::vector<double> size;     ///< outliers: spike magnitude per component
  double rate = 0.1;            ///< outliers: probability of a spike per sample
  bool on_measurement() const { return kind != Kind::kStateScale && kind != Kind::kIncrementScale; }
};

/// The `plant:` block: the real robot, which `robot:` (the controller's model) only
/// approximates. A key left out (NaN here) takes the value of `robot:`.
struct PlantConfig {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double mass = kUnset, inertia = kUnset, half_track = kUnset, wheel_radius = kUnset,
         torque_limit = kUnset;
  std::array<double, 2> viscous_friction{kUnset, kUnset};  ///< (b_v, b_w) [1/s]
  std::array<double, 2> accel_bias{kUnset, kUnset};        ///< (d_v, d_w) [m/s^2, rad/s^2]
};

/// The `verification:` block: what `biotrack verify` (and `tune`'s final check) holds the run to.
struct VerificationConfig {
  /// Largest position error |(x_d - x, y_d - y)| [m] over the last quarter of the run that counts
  /// as tracking: the loop-scope verdict's tracking at the bound.
  double tracking_tolerance = 0.1;
};

/// A whole simulation config (docs/config.md).
struct SimConfig {
  RobotParams robot;
  PlantConfig plant;
  ReferenceConfig reference;
  InitialStateConfig initial_state;
  ControllerConfig controller;
  DisturbanceParams disturbance;
  SimulationConfig simulation;
  NoiseConfig noise;
  EstimationConfig estimation;
  std::vector<FaultConfig> faults;
  VerificationConfig verification;
  std::uint64_t seed = 1;
  /// Free-form blocks carried through unchanged: `provenance` (tuned configs) and `campaign`,
  /// as YAML text. Text, not a yaml-cpp node: a node keeps its whole document alive (a 60-byte
  /// campaign block held 140 MB of a 100 000-point reference), and a YAML::Clone, which does not,
  /// drops the file's line numbers; CampaignSpecFromConfig finds them in the file instead.
  std::string provenance_yaml;
  std::string campaign_yaml;
  /// The folder relative paths in the config (reference.file) resolve against.
  std::string base_dir = ".";
};

/// The plant: every key of `plant:` that is set, `robot:` for the others.
PlantParams ResolvedPlant(const SimConfig& c);
/// True when the plant differs from the controller's model (any key, friction included).
bool PlantDiffers(const SimConfig& c);

/// The ramp time constant after the law's default is applied.
double ResolvedRampTimeConstant(const KinematicConfig& k);

/// Controller gains and structure as the laws take them.
ControllerGains<double> GainsFromConfig(const ControllerConfig& c);
ControllerStructure StructureFromConfig(const ControllerConfig& c);

/// Largest number of output samples a run may ask for (duration / sample_time); a larger run is
/// refused before it starts rather than left to exhaust memory.
inline constexpr double kMaxOutputSamples = 2.0e7;
/// Longest simulated time a run may ask for [s]: the continuous loop's integrator work grows
/// with it even on a coarse output grid.
inline constexpr double kMaxDuration = 1.0e6;

}  // namespace biotrack
