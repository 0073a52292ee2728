#pragma once
// Reading, validating and writing simulation configs (docs/config.md).
//
// Every error is an InputError whose message reads "FILE:LINE: KEY.PATH: expected ..., found ..."
// (or "--set KEY.PATH: ..." for a value that came from an override). Unknown keys are errors
// with a "did you mean" where a known key is close.

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "biotrack/config/config.h"

namespace biotrack {

/// A "dotted.key=value" override; value is parsed as YAML.
struct Override {
  std::string key;
  YAML::Node value;
  std::string origin;  ///< how to name it in messages, e.g. "--set controller.dynamic.k4=2"
};

/// Parses "dotted.key=value" as given on the command line.
Override ParseOverride(const std::string& text);

/// Sets `key` (dotted) in the YAML tree, creating maps on the way; a map value replaces the
/// whole subtree.
void ApplyOverride(YAML::Node& root, const Override& o);

/// Reads a YAML file; InputError if it is missing, unreadable, not YAML or not a map.
YAML::Node LoadYamlFile(const std::string& path);

/// Turns a YAML tree into a validated SimConfig. `file` names the source in messages; relative
/// paths inside resolve against base_dir. Overrides already applied to `root` are named by
/// `overrides` so their errors say so.
SimConfig ParseSimConfig(const YAML::Node& root, const std::string& file,
                         const std::string& base_dir, const std::vector<Override>& overrides);

/// LoadYamlFile + ApplyOverride for each + ParseSimConfig.
SimConfig LoadSimConfig(const std::string& path, const std::vector<Override>& overrides = {});

/// Cross-field checks and resolution of law-dependent defaults; throws InputError naming the
/// key. ParseSimConfig calls it; call it again after changing a config in code.
void ValidateSimConfig(SimConfig* config, const std::string& file = "config");

/// The config as YAML that ParseSimConfig reads back to the same struct (numbers round-trip).
std::string SimConfigToYaml(const SimConfig& config);
YAML::Node SimConfigToNode(const SimConfig& config);

/// Shortest decimal text that reads back to the same double ("1e-08", "0.1", ".inf").
std::string FormatNumber(double x);
/// Four significant digits ("0.04019", "1.2e+06", "inf"): a number in a sentence, not a record.
std::string FormatShort(double x);

/// How an error message names a YAML value: 'text', "a list of 3", "a map", "nothing".
std::string DescribeYamlNode(const YAML::Node& node);

/// Levenshtein distance, for "did you mean": exact when the lengths differ by at most
/// kEditDistanceExactUpTo, else the length difference (a lower bound, above every distance a
/// hint takes).
inline constexpr size_t kEditDistanceExactUpTo = 32;
int EditDistance(const std::string& a, const std::string& b);

/// `text` as an error message quotes it: whole up to `max` characters, else its first max / 2
/// and "... (N characters)" (a key of megabytes must not make a message of megabytes).
std::string ShortForMessage(const std::string& text, size_t max = 120);

}  // namespace biotrack
