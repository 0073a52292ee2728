#pragma once
// How a run ended: the one list of outcomes a simulation, a tuner evaluation or a campaign sample
// can have, and the word each is written as in summary.json, campaign.csv, tuning.json, verify
// and the console. A run that blows up ends with one of these, never an exception.

#include <string_view>

namespace biotrack {

enum class RunStatus : int {
  kOk = 0,
  kDiverged,  ///< a state left divergence_threshold (or the measurement range) or became non-finite
  kIntegratorFailed,   ///< CVODES gave up (the run's message says why)
  kControllerRefused,  ///< the deployed controller refused a sample (the message names why)
  kInvalidSample,      ///< a campaign sample whose drawn values the config refused (not run)
  kCostOverflow,       ///< a tuner evaluation whose cost overflowed although the run ended ok
};

/// The word written for a status: "ok", "diverged", "integrator_failed", "controller_refused",
/// "invalid_sample", "cost_overflow".
constexpr const char* RunStatusName(RunStatus s) {
  switch (s) {
    case RunStatus::kOk:
      return "ok";
    case RunStatus::kDiverged:
      return "diverged";
    case RunStatus::kIntegratorFailed:
      return "integrator_failed";
    case RunStatus::kControllerRefused:
      return "controller_refused";
    case RunStatus::kInvalidSample:
      return "invalid_sample";
    case RunStatus::kCostOverflow:
      return "cost_overflow";
  }
  return "unknown";
}

/// The status a word names (RunStatusName's inverse); false for any other word.
constexpr bool ParseRunStatus(std::string_view word, RunStatus* status) {
  for (const RunStatus s :
       {RunStatus::kOk, RunStatus::kDiverged, RunStatus::kIntegratorFailed,
        RunStatus::kControllerRefused, RunStatus::kInvalidSample, RunStatus::kCostOverflow})
    if (word == RunStatusName(s)) {
      *status = s;
      return true;
    }
  return false;
}

}  // namespace biotrack
