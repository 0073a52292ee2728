#pragma once
// The tuning problem of docs/config.md: a base simulation config, scenarios, the gains and
// filter parameters to search with their bounds, ties, the noise seeds every candidate runs on,
// the objective's weights, hard constraints and the optimizer's budget. LoadTuningProblem checks
// everything before a single run starts; every error is an InputError "FILE:LINE: KEY: expected
// ..., found ..." as for simulation configs.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "biotrack/campaign/campaign.h"
#include "biotrack/config/config.h"
#include "biotrack/config/config_io.h"
#include "biotrack/tuning/conditions.h"

namespace biotrack::tuning {

struct Scenario {
  std::string name;
  SimConfig config;  ///< validated; the parameters are written over it per evaluation
  /// With a `campaign:` block: the K sample configs SampleConfig(config, spec, k), k = 0..K-1
  /// (validated; the parameters are written over them as over `config`). Empty without one.
  std::vector<SimConfig> samples;
  /// Noise realisations per sample (`noise_seeds`, the problem's or the scenario's own): every
  /// candidate runs each sample on the same noise_seeds seeds (common random numbers).
  int noise_seeds = 1;
  /// Every run: each sample (or the config) on each noise seed, sample-major (run k *
  /// noise_seeds + j is sample k on seed j); seed 0 is the config's own (NoiseSeed).
  std::vector<SimConfig> runs;
};

/// The seed of noise realisation j of a config whose seed is `seed`: j = 0 the seed itself (one
/// realisation is the config as `simulate` runs it), j >= 1 a seed derived from it on a stream of
/// its own; FreshSeed the seeds of the re-score after tuning, on another stream, so that no
/// fresh seed is a tuning seed whatever noise_seeds is.
std::uint64_t NoiseSeed(std::uint64_t seed, int j);
std::uint64_t FreshSeed(std::uint64_t seed, int j);

/// What a filter parameter sets (`estimation.velocity_filter.KNOB` / `pose_filter.KNOB`).
enum class FilterKnob { kProcessCovScale, kMeasCovScale, kSwitchC, kPostSwitchC };

struct Parameter {
  std::string key;  ///< dotted config key of a gain or a filter parameter
  int slot = -1;    ///< a gain's slot (tuning/internal/gains.h); -1 for a filter parameter
  int filter = -1;  ///< a filter parameter's filter: 0 velocity_filter, 1 pose_filter
  FilterKnob knob = FilterKnob::kProcessCovScale;
  double lower = 0, upper = 0;
  /// Searched in log(x) (`scale: log`; the default of the covariance scales, whose ranges span
  /// decades): the unit box maps to lower (upper / lower)^u.
  bool log_scale = false;
  double base = 0;              ///< its value in the base config
  std::vector<int> tied_slots;  ///< gains set equal to it (`tie`)
  bool is_gain() const { return slot >= 0; }
};

/// x in the parameter's box to the unit box [0, 1] and back (linear, or in log x), and dx/du.
double ToUnit(const Parameter& q, double x);
double FromUnit(const Parameter& q, double u);
double UnitDerivative(const Parameter& q, double x);

/// Weights of the cost terms (docs/config.md); every term is summed over scenarios.
struct Objective {
  std::array<double, 3> ise{0, 0, 0}, iae{0, 0, 0};
  double torque_total_variation = 0;
  double control_energy = 0;
  /// weight of the share of the run with a wheel at its torque limit (no gradient: the share is
  /// piecewise constant in the gains, so gradient searches see it only through its value)
  double saturation_fraction = 0;
  bool normalize = false;  ///< divide each term by its value at the base gains
};

struct Constraints {
  double max_linear_velocity = std::numeric_limits<double>::infinity();   ///< |v_r|, |v|
  double max_angular_velocity = std::numeric_limits<double>::infinity();  ///< |w_r|, |w|
  /// |tau_l|, |tau_r| as the torque law demands them, before saturation
  double max_torque = std::numeric_limits<double>::infinity();
  /// share of the samples with a wheel's demand at its torque limit, in [0, 1]
  double max_saturation_fraction = std::numeric_limits<double>::infinity();
  bool has_disturbance_bound = false;
  std::array<double, 2> disturbance_bound{0, 0};  ///< delta4, delta5
  std::vector<std::string> conditions;
};

struct OptimizerSettings {
  std::string algorithm = "auto";  ///< auto, or an NLopt name such as LD_SLSQP, GN_ISRES
  long max_evaluations = 3000;
  double max_time = std::numeric_limits<double>::infinity();  ///< [s]
  std::uint64_t seed = 1;
  double global_fraction = 0.4;  ///< auto: share of the evaluations for the global phase
  /// rho = sharpness / limit for the smooth maxima (tuning/internal/smooth_max.h): the safety
  /// margin is at most log(samples) / sharpness of the limit, about 1-2 % in practice.
  double smooth_max_sharpness = 200.0;
};

/// Robust tuning (docs/config.md): the problem's top-level `campaign:` block
///
///   campaign:
///     samples: 8             # K >= 1, required
///     statistic: quantile    # mean (default) or quantile
///     quantile: 0.9          # q in [0, 1]; only (and then required) with statistic: quantile
///     vary: {robot.mass: {uniform: [4.0, 6.0]}}   # as a config's campaign block (campaign.h)
///
/// Each scenario then runs on its K sample configs; its cost is the mean or the q-quantile over
/// the samples of its usual weighted cost, and every hard constraint holds on every sample.
struct RobustSettings {
  enum class Statistic { kMean, kQuantile };
  bool enabled = false;
  CampaignSpec spec;
  int samples = 0;
  Statistic statistic = Statistic::kMean;
  double quantile = 0.5;
  std::string StatisticName() const { return statistic == Statistic::kMean ? "mean" : "quantile"; }
};

/// What the result must pass (docs/config.md, the problem's `verification:` block): the checks
/// of `biotrack verify` at the problem's disturbance bound (0, 0 without one), on by default.
/// Each has a cheap closed form the optimizer holds at every evaluation where one exists, and
/// the final phase verifies the tuned config itself, with verify's own code:
///   deployed_margins  disturbance_margin4/5 as deployed: min over the runs of
///                     min(rho k min(B, D), torque authority) (SMC: rho C) > delta
///   corners           both channels at once share the wheels (refused before the search when
///                     the bound's corners need more torque than the wheels have)
///   control_period    every run: control_period4/5 = max_dynamic / h > period_safety_factor, h
///                     its sample_time (a continuous run deploys sampled at it)
///   tracking          the loop as configured tracks within verification.tracking_tolerance
///                     under each corner of the bound (every scenario); the search holds the
///                     closed-form steady_tracking
///   steady_tracking   only the search's closed form (the final phase still simulates)
///   lyapunov          V1 and V2 decrease (verify's own check)
/// `skip: [name, ...]` turns checks off by name (then neither constrained nor in the verdict).
struct VerificationSettings {
  std::vector<std::string> skip;
  double period_safety_factor = 1.5;
  /// steady_tracking: the search holds the closed-form steady position error under the bound's
  /// corners within this share of each scenario's verification.tracking_tolerance.
  double steady_tracking_share = 0.5;
  bool Skips(const std::string& check) const;
};
/// The names `skip` accepts.
const std::vector<std::string>& VerificationCheckNames();

/// The version of TuningProblem::hash, written into every checkpoint: 2 since the hash starts
/// from FNV-1a's own offset basis (version 1, unmarked, started from a number one digit short).
inline constexpr int kProblemHashVersion = 2;

struct TuningProblem {
  std::string file;
  std::string hash;  ///< FNV-1a of the problem text and the resolved scenario configs
  SimConfig base;
  std::vector<Scenario> scenarios;
  std::vector<Parameter> parameters;
  Objective objective;
  Constraints constraints;
  std::shared_ptr<const ConditionSet> conditions;
  OptimizerSettings optimizer;
  RobustSettings robust;
  VerificationSettings verification;
  /// Fresh noise seeds the result is re-scored on after tuning (`rescore_seeds`; 0: none), when
  /// a scenario is noisy (a sampled loop with estimation).
  int rescore_seeds = 8;
  /// Whether every scenario runs the continuous loop (gradients are available).
  bool continuous() const;
};

/// The runs of one scenario: its samples (1 without a campaign) x its noise seeds.
inline size_t NumRuns(const Scenario& s) { return s.runs.size(); }
inline size_t NumSamples(const Scenario& s) { return s.samples.empty() ? 1 : s.samples.size(); }
inline const SimConfig& RunConfig(const Scenario& s, size_t k) { return s.runs[k]; }
/// "NAME", "NAME sample K", "NAME seed J", "NAME sample K seed J".
std::string RunName(const Scenario& s, size_t k);
/// Whether a config draws noise (a sampled loop with estimation, or a noise disturbance): only
/// then do seeds matter. A scenario is noisy when one of its runs is; a noise-free scenario runs
/// on one seed whatever noise_seeds says.
bool NoisyConfig(const SimConfig& c);
bool Noisy(const Scenario& s);
/// `p` with every noisy scenario's runs on `seeds` fresh seeds (FreshSeed) in place of its
/// tuning seeds.
TuningProblem WithFreshSeeds(const TuningProblem& p, int seeds);

/// `overrides` (the command's --set) apply to every scenario's config after its own `set`.
TuningProblem LoadTuningProblem(const std::string& path,
                                const std::vector<Override>& overrides = {});

/// The parameter values of the base config (clamped into their bounds).
std::vector<double> BaseParameters(const TuningProblem& p);
/// Writes the gain parameters (and their ties) into a controller config.
void ApplyParameters(const TuningProblem& p, const std::vector<double>& x, ControllerConfig* c);
/// Writes every parameter, the gains and the filters', into a config.
void ApplyParameters(const TuningProblem& p, const std::vector<double>& x, SimConfig* c);
/// The config field a filter parameter sets.
double& FilterParameterField(EstimationConfig& e, const Parameter& q);
/// The base config with the parameters applied, validated.
SimConfig TunedConfig(const TuningProblem& p, const std::vector<double>& x);
/// Parameters from (key, value) pairs; unnamed ones keep the base values. InputError, prefixed
/// `what` ("--params", "params"), names an unknown key or a value that is not a finite number > 0
/// (values outside the search bounds are accepted).
std::vector<double> ParametersFromValues(const TuningProblem& p,
                                         const std::vector<std::pair<std::string, double>>& values,
                                         const std::string& what);
/// The same from the command's --params text, a JSON object {key: value} (each key once).
std::vector<double> ParametersFromJson(const TuningProblem& p, const std::string& json_text);

}  // namespace biotrack::tuning
