#pragma once
// Monte Carlo campaigns over a simulation config (docs/config.md).
//
// A config's `campaign:` block says what varies from run to run:
//
//   campaign:
//     samples: 240                                  # optional default for --samples
//     vary:
//       robot.mass: {uniform: [4.0, 6.0]}           # a scalar, uniform on [lo, hi)
//       robot.inertia: {normal: [0.1, 0.01]}        # a scalar, normal (mean, std)
//       disturbance.value: {normal: [[0, 0], [0.2, 0.1]]}   # a list: per-element mean, std
//       reference.radius: {choice: [2.0, 3.0, 4.0]} # one of the options, equally likely
//
// Uniform takes [lo, hi] or, for a list key, [[lo_1, ..., lo_d], [hi_1, ..., hi_d]]; normal takes
// [mean, std] or [[mean_1, ...], [std_1, ...]]; choice takes a list of scalars (numbers or words)
// or a list of equally long number lists. Sample k's values and its seed depend only on the
// config's `seed` and k (and each key's values only on its own name, not on the other keys), so a
// serial, a threaded and a sharded run compute the same numbers for the same k.
//
// Sample k's config is the base config with the drawn values applied through ApplyOverride on its
// YAML tree, `seed` set to the sample's seed and the campaign block removed, read back through
// ParseSimConfig: a bad key or value is reported with its key, like a --set.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "biotrack/config/config.h"
#include "biotrack/config/config_io.h"
#include "biotrack/sim/simulator.h"

namespace biotrack {

/// One varied key of a campaign block.
struct VariedKey {
  enum class Kind { kUniform, kNormal, kChoice };
  std::string key;  ///< dotted config key, e.g. "disturbance.value"
  Kind kind = Kind::kUniform;
  /// 0: a scalar; d > 0: a list of d numbers (columns key[0] .. key[d-1]).
  int dim = 0;
  /// uniform: lo, hi; normal: mean, std (one entry per element; one entry for a scalar).
  std::vector<double> a, b;
  /// choice: the options as cell texts (scalar) or number lists (dim > 0).
  std::vector<std::string> words;
  std::vector<std::vector<double>> lists;
  bool choice_numeric = false;  ///< scalar choice options that are all numbers
  size_t options() const { return dim == 0 ? words.size() : lists.size(); }
};

struct CampaignSpec {
  std::vector<VariedKey> vary;
  std::optional<std::uint64_t> samples;  ///< the block's `samples`, a default for --samples
};

/// Reads a `campaign:` block (a YAML map). `where` names it in messages (e.g. "cfg.yaml:
/// campaign"). Throws InputError naming the key, what was expected and what was found.
CampaignSpec ParseCampaignSpec(const YAML::Node& block, const std::string& where);

/// The campaign block of a config (SimConfig::campaign_yaml), parsed and checked against the
/// config: every key and every value range is tried on the base config (uniform bounds, normal
/// means, every choice), so a misspelt key fails before the first run. `file` names the config.
/// InputError when the config has no campaign block.
CampaignSpec CampaignSpecFromConfig(const SimConfig& base, const std::string& file);

/// Checks a spec against a base config as CampaignSpecFromConfig does.
void ValidateCampaignSpec(const CampaignSpec& spec, const SimConfig& base, const std::string& file);

/// The seed of sample k: DeriveSeed(base_seed, k).
std::uint64_t SampleSeed(std::uint64_t base_seed, std::uint64_t k);

/// What sample k draws: its seed, the override of each varied key and the cell text of each
/// varied column (VariedColumns order), numbers in shortest round-trip form.
struct SampleDraw {
  std::uint64_t sample = 0;
  std::uint64_t seed = 0;
  std::vector<Override> overrides;
  std::vector<std::string> cells;
};
SampleDraw DrawSample(const CampaignSpec& spec, std::uint64_t base_seed, std::uint64_t k);

/// The varied columns: each key, or key[0] .. key[d-1] for a list key.
std::vector<std::string> VariedColumns(const CampaignSpec& spec);

/// Sample k's config (see the top of this file). Throws InputError naming the key when a drawn
/// value is not valid for it (e.g. a normal mass below zero).
SimConfig SampleConfig(const SimConfig& base, const CampaignSpec& spec, std::uint64_t k);

/// The outcome of one sample. `result` holds metrics and status, no trajectory. A drawn value the
/// config refuses gives status RunStatus::kInvalidSample with the loader's message in
/// `result.message`, and metrics that mean nothing (the row writes nan).
struct SampleOutcome {
  SampleDraw draw;
  SimulationResult result;
};

struct RunSamplesOptions {
  int threads = 1;  ///< worker threads, each with its own Simulator; >= 1
  RunOptions run = NoTrajectory();
  /// Called after each sample finishes, one call at a time (under a lock), in completion order.
  /// May throw; the run then stops after the samples in flight and rethrows.
  std::function<void(const SampleOutcome&)> on_done;
  /// Checked before each new sample; true stops handing out samples (those in flight finish).
  std::function<bool()> should_stop;
};

/// Runs the given samples of a campaign on a pool of threads. Returns the outcomes of the samples
/// that ran, sorted by sample. An InputError from a run (e.g. an unreadable reference CSV) stops
/// the pool and is rethrown after every thread has joined.
std::vector<SampleOutcome> RunSamples(const SimConfig& base, const CampaignSpec& spec,
                                      const std::vector<std::uint64_t>& samples,
                                      const RunSamplesOptions& options);

}  // namespace biotrack
