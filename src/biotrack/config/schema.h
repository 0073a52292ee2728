#pragma once
// The config reference: every key a simulation config accepts, collected by a visitor over the
// same Visit functions (config/internal/visit.h) the YAML reader uses, so the list cannot drift
// from the reader. `biotrack schema` prints it; docs/config.md is that output.

#include <string>
#include <vector>

namespace biotrack {

struct SchemaEntry {
  std::string key;            ///< dotted path; list items as `faults[].at`
  std::string type;           ///< number, whole number, [a, b], one of ..., ...
  std::string default_value;  ///< as YAML, or a sentence when it depends on other keys
  std::string range;          ///< the rule the reader checks
  std::string when;           ///< "" or the `type` values of the block the key belongs to
  std::string unit;
  std::string meaning;
  std::string symbol;  ///< what the paper calls it, "" when the paper has no name for it
};

/// Every key of a simulation config, in file order, with its documentation.
std::vector<SchemaEntry> SimConfigSchema();
/// The keys of a config's `campaign:` block (Monte Carlo spread).
std::vector<SchemaEntry> CampaignBlockSchema();

/// The documentation of a key of SimConfigSchema (unit, meaning, symbol); false if none.
bool DocumentSimConfigKey(SchemaEntry* e);

/// A Markdown section: a heading, an introduction and one table row per entry.
std::string SchemaMarkdown(const std::string& heading, const std::string& intro,
                           const std::vector<SchemaEntry>& entries);

}  // namespace biotrack
