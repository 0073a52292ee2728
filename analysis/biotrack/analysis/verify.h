#pragma once
// `biotrack verify`: stability conditions, disturbance margins, ultimate bounds and Lyapunov
// decrease of one controller config (docs/theory.md 4; the README). Self-contained: tuning and
// `export --check` call Verify() and read the report, or ToJson() for verify.json.
//
// What is checked, for a disturbance bound |Delta_v| <= dv, |Delta_omega| <= dw:
//  - conditions: the paper's as printed, k4 B4^2 > dv and k5 B5^2 > dw (source "paper", not
//    hard), and the derived ones of docs/theory.md 4.3, k4 min(B4, D4) > dv and k5 min(B5, D5) > dw
//    (source "derived", hard: B = D gives k B; for B != D the equilibrium k s = -delta needs
//    s inside (-D, B)); for the SMC C4 > dv and C5 > dw (derived, hard; phi-independent).
//    Every condition that holds is tested by simulating the dynamic loop (dynamic_loop.h) at
//    +bound and -bound: if either run fails to settle the condition is "sufficient": false and
//    `note` gives the counterexample.
//  - margins: analytic (dynamic_loop.h AnalyticMargin) and numerical (bisection to 1 % on the
//    dynamic loop, both signs, the smaller reported).
//  - tracking margin: the largest constant disturbance, one channel at a time and both signs,
//    after which the position error |(x_d - x, y_d - y)| stays inside the tolerance over the
//    last quarter of the run (full Simulate runs of the config, continuous, disturbance.type
//    constant, filters off), by bisection to 1 % in [0, numerical velocity-loop margin].
//    Assumes the tolerance is met monotonically in |delta| (bisection).
//  - ultimate bound: predicted A delta/(k B - delta) (SMC: phi delta / C) against the settled
//    |e| of the dynamic loop at delta = +bound.
//  - Lyapunov: V1, V2_paper, V2 (lyapunov.h).
//
// Verdict (the README): "fail" when the bound reaches either numerical margin of the
// dynamic loop (dv >= velocity margin or dw >= angular margin), when a hard condition fails, or
// when V1 or V2 increases; with a tracking tolerance given, also when the bound reaches either
// tracking margin. V2_paper never fails the verdict.
//
// Assumptions, stated in the report's notes: analytic v_r', omega_r' and unsaturated torques
// (then e4' = -k4 s4 - Delta_v exactly, claim C1); a finite robot.torque_limit is noted.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "biotrack/analysis/dynamic_loop.h"
#include "biotrack/analysis/lyapunov.h"
#include "biotrack/config/config.h"

namespace biotrack::analysis {

struct VerifyOptions {
  double dv = 0.0;  ///< disturbance bound on Delta_v [m/s^2], >= 0
  double dw = 0.0;  ///< disturbance bound on Delta_omega [rad/s^2], >= 0
  /// Position tolerance [m] of the tracking margin; when set it enters the verdict.
  std::optional<double> tracking_tolerance;
  /// The tolerance used to report the tracking margin when none is given (not in the verdict).
  double default_tracking_tolerance = 0.1;
  bool compute_tracking_margin = true;  ///< false skips the (slowest) full-loop bisections
  bool check_lyapunov = true;
  MarginSearch margin_search;
  LyapunovOptions lyapunov;
  /// Throws InputError naming the field, value and rule.
  void Validate() const;
};

struct ConditionResult {
  std::string id;          ///< e.g. "paper_velocity", "derived_angular"
  std::string expression;  ///< e.g. "k4*B4^2 > delta4"
  std::string source;      ///< "paper" | "derived"
  double lhs = 0, rhs = 0;
  bool holds = false;
  bool hard = false;               ///< a failing hard condition fails the verdict
  std::optional<bool> sufficient;  ///< tested only where the condition holds
  std::string note;
};

struct LoopMargin {
  double analytic = 0;
  double numerical = 0;  ///< min over both signs of the bisection's lower end
  double failed_at = 0;  ///< the smallest disturbance seen to diverge
  int runs = 0;
};

struct TrackingMargin {
  bool computed = false;
  double velocity = 0, angular = 0, tolerance = 0;
  bool in_verdict = false;
  bool undisturbed_within_tolerance = true;  ///< false: even delta = 0 misses the tolerance
  int runs = 0;
};

struct UltimateBound {
  double delta = 0;
  std::optional<double> predicted;  ///< nullopt: the bound reaches the margin
  std::optional<double> measured;   ///< nullopt: the loop did not settle
  double settle_time = 0;
  /// |e| at the end of the config's own continuous run under constant (dv, dw) (the full loop;
  /// equal to the dynamic loop's e(t) there when torques do not saturate); nullopt if it failed.
  std::optional<double> closed_loop_final;
};

struct VerifyReport {
  bool pass = true;
  std::vector<std::string> reasons;  ///< why the verdict failed
  std::vector<std::string> notes;    ///< assumptions
  double dv = 0, dw = 0;
  std::vector<ConditionResult> conditions;
  LoopMargin velocity, angular;
  TrackingMargin tracking;
  UltimateBound ultimate_velocity, ultimate_angular;
  std::vector<LyapunovCheck> lyapunov;
};

/// Runs every check on `config` (validated by the loader). Numerical failures of a run are
/// treated as divergence; NumericalError only if a library fails outright.
VerifyReport Verify(const SimConfig& config, const VerifyOptions& options);

/// verify.json of the README (plus extra fields; the named ones keep their names).
nlohmann::json ToJson(const VerifyReport& report);
nlohmann::json ToJson(const LyapunovCheck& check);

/// A readable multi-line summary for stdout.
std::string FormatSummary(const VerifyReport& report);

}  // namespace biotrack::analysis
