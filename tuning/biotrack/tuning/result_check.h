#pragma once
// The final phase of `biotrack tune` (docs/config.md, `verification:`): the tuned result is
// feasible only if it passes what `biotrack verify` checks at the problem's disturbance bound
// (0, 0 without one), with verify's own code (analysis/verify.h), scope loop unless `tracking` is
// skipped:
//   - every scenario's config with the gains: the tracking at the bound (the loop as configured
//     under each corner of the bound), and
//   - the tuned config itself (tuned.yaml): Verify() with the options `biotrack verify
//     tuned.yaml --disturbance-bound dv,dw` uses by default, so the two verdicts are one.
// A reason from a skipped check does not fail tune's verdict (it is listed as ignored).

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "biotrack/analysis/verify.h"
#include "biotrack/tuning/problem.h"

namespace biotrack::tuning {

struct ResultVerification {
  bool run = false;   ///< false: not verified (no result)
  bool pass = false;  ///< every check not skipped holds
  analysis::VerifyScope scope = analysis::VerifyScope::kLoop;
  std::array<double, 2> bound{0, 0};
  std::vector<std::string> skipped;
  /// The reasons that decide (checks not skipped) and those of skipped checks, with their checks.
  std::vector<std::pair<analysis::VerifyCheck, std::string>> reasons, ignored;
  bool config_verified = false;   ///< Verify ran on the tuned config (no scenario failed first)
  analysis::VerifyReport report;  ///< of the tuned config
  std::vector<std::pair<std::string, analysis::TrackingAtBound>> scenarios;
  int candidates = 0;  ///< candidates verified, this one included
  double seconds = 0;  ///< of the whole final phase
};

/// The verification options of the tuned config: verify's defaults at the problem's bound.
analysis::VerifyOptions ResultVerifyOptions(const TuningProblem& p);
/// The verification.skip name of the check a verify reason comes from ("" if it cannot be
/// skipped).
std::string SkipNameOf(analysis::VerifyCheck verify_check);

/// Verifies the parameters x of p (the scenarios' tracking first: it is the cheap part).
ResultVerification VerifyResult(const TuningProblem& p, const std::vector<double>& x);

/// Throws InputError when a check that no gains can change fails: a run's wheels cannot give the
/// bound (torque authority <= delta) or a corner of the bound needs more wheel torque than the
/// limit (unless deployed_margins, resp. corners, is skipped).
void CheckBoundWithinAuthority(const TuningProblem& p);

nlohmann::json ToJson(const ResultVerification& v);
/// The console lines: the verdict, its scope and what decided it.
std::string FormatVerdict(const ResultVerification& v);

}  // namespace biotrack::tuning
