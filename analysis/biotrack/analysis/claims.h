#pragma once
// `biotrack verify --claims`: the numerical checks behind the paper's claims C1-C18 of
// docs/theory.md 4.5. Each claim gets what the paper says, what the numbers show and the evidence
// (the runs and their numbers); claims a number cannot decide, or that need the filters of
// docs/theory.md 5, are marked so rather than guessed.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace biotrack::analysis {

/// What the numbers say about a claim.
enum class ClaimVerdict {
  kConfirmed,  ///< the claim holds
  kRefuted,    ///< the numbers contradict it
  kPartly,     ///< it holds in part (the finding says where)
  /// A reading the paper does not assert (a typo taken literally, an ambiguous sentence) fails
  /// its test: not the paper's claim refuted, the reading rejected.
  kReadingRejected,
  kNotDecidable,     ///< no number decides it
  kNeedsEstimation,  ///< it depends on the filters of docs/theory.md 5
  kNotRun,           ///< its configs are missing
};
/// The word claims.json and the summary write: "confirmed", "refuted", "partly",
/// "reading_rejected", "not_decidable", "needs_estimation", "not_run".
const char* ClaimVerdictName(ClaimVerdict v);

struct ClaimResult {
  std::string id;        ///< C1..C18
  std::string claim;     ///< the paper's claim
  std::string expected;  ///< the analysis of docs/theory.md 4 (what it predicts)
  std::string finding;   ///< what the numbers show
  std::string evidence;  ///< the runs behind the finding, with their numbers
  ClaimVerdict status = ClaimVerdict::kNotRun;
  nlohmann::json numbers = nlohmann::json::object();
};

struct ClaimsReport {
  std::vector<ClaimResult> claims;
};

/// Runs every check. `paper_config_dir` holds the configs of configs/paper/ (C8 reads the
/// noisy line configs from it; if they are missing C8 says so). Other claims build their
/// configs in code from the paper's values.
ClaimsReport RunClaims(const std::string& paper_config_dir);

nlohmann::json ToJson(const ClaimsReport& report);
std::string FormatSummary(const ClaimsReport& report);

}  // namespace biotrack::analysis
