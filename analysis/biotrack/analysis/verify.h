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
//  - tracking at the bound: the loop as configured (mode, plant, saturation, control period;
//    with noise and filters, with them and the config's seed) under each corner (+-dv, +-dw) of
//    the bound, both channels at once, as a constant disturbance: the largest position error
//    over the last quarter of the run against verification.tracking_tolerance (or
//    --tracking-tolerance). One simulation per corner: evidence for that run, not a bound.
//
// Verdict (the README), by scope:
//  - kDynamic (`--scope dynamic`), the paper's conditions on the dynamic loops alone: "fail"
//    when the bound reaches either margin of the dynamic loop as deployed, when a corner or the
//    control period fails, when a hard condition fails, or when V1 or V2 increases; with
//    --tracking-tolerance given, also when the bound reaches either tracking margin. V2_paper
//    never fails the verdict.
//  - kLoop (the default), the whole deployed loop: all of kDynamic AND the tracking at the
//    bound.
// Every reason carries the check it comes from (VerifyReport::reason_checks), so the verdict
// line names what decided it.
//
// Assumptions, stated in the report's notes: analytic v_r', omega_r' and unsaturated torques
// (then e4' = -k4 s4 - Delta_v exactly, claim C1); a finite robot.torque_limit is noted.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "biotrack/analysis/deployed.h"
#include "biotrack/analysis/dynamic_loop.h"
#include "biotrack/analysis/lyapunov.h"
#include "biotrack/config/config.h"

namespace biotrack::analysis {

/// What a verdict covers (docs/theory.md 4.6).
enum class VerifyScope {
  kLoop,     ///< the whole deployed loop: the dynamic loops AND tracking at the bound
  kDynamic,  ///< the dynamic loops alone (the paper's conditions, as deployed)
};
const char* ScopeName(VerifyScope s);
/// "loop" or "dynamic"; InputError otherwise.
VerifyScope ParseScope(const std::string& name);

/// The check a verdict's reason comes from (verify.json's reason_checks and failed_checks, the
/// "fail (<check>)" lines), in the order the verdict adds them.
enum class VerifyCheck {
  kMarginSearch,     ///< the numerical margin search did not finish
  kDynamicMargins,   ///< the bound reaches a dynamic loop's margin as deployed
  kCorners,          ///< a corner of the bound fails in the saturated dynamic loops
  kControlPeriod,    ///< the control period exceeds a dynamic loop's largest
  kHardConditions,   ///< a corrected condition of the paper fails
  kLyapunov,         ///< V1 or V2 increases
  kTrackingMargin,   ///< the bound reaches a tracking margin (--tracking-tolerance)
  kTrackingPeriod,   ///< the control period exceeds the tracking's (--tracking-tolerance)
  kTrackingAtBound,  ///< the loop at a corner of the bound does not track within tolerance
};
/// The word a check is written as ("margin_search", "dynamic_margins", ...).
const char* VerifyCheckName(VerifyCheck c);

struct VerifyOptions {
  double dv = 0.0;  ///< disturbance bound on Delta_v [m/s^2], >= 0
  double dw = 0.0;  ///< disturbance bound on Delta_omega [rad/s^2], >= 0
  VerifyScope scope = VerifyScope::kLoop;
  /// Position tolerance [m] (--tracking-tolerance): overrides verification.tracking_tolerance
  /// for the tracking at the bound, and puts the tracking margin and the tracking period into
  /// the verdict.
  std::optional<double> tracking_tolerance;
  bool compute_tracking_margin = true;  ///< false skips the (slowest) full-loop bisections
  /// The control-period limits (linearised map, nonlinear confirmation, tracking bisection).
  bool compute_control_period = true;
  bool check_lyapunov = true;
  /// With check_lyapunov: also V2 as the paper prints it (reported, never in the verdict).
  bool check_paper_v2 = true;
  /// The runs of the loop under the bound's corners (always in the report; in the verdict with
  /// scope kLoop).
  bool check_tracking_at_bound = true;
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
  /// The search stopped at a run whose settling time is beyond the horizon its step budget
  /// reaches (MarginResult::undecided): `numerical` is the largest delta seen to settle.
  bool undecided = false;
  /// The sign that gives `numerical` found no failure up to the search's cap
  /// (MarginResult::bounded false): `numerical` is a lower bound. deployed_capped the same for
  /// `deployed`.
  bool capped = false, deployed_capped = false;
  /// As deployed (analysis/deployed.h): plant mismatch, torque limit and, sampled, the period.
  double deployed = 0;            ///< numerical, min over both signs; 0 beyond the max period
  double deployed_analytic = 0;   ///< min(rho * analytic, torque_authority)
  double deployed_failed_at = 0;  ///< the smallest disturbance seen to diverge, as deployed
  double torque_authority = 0;    ///< acceleration the saturated wheels give (+inf: no limit)
  double gain_ratio = 1;          ///< rho: plant acceleration per acceleration asked for
  int deployed_runs = 0;
};

/// The control periods at which the gains stop working.
struct ControlPeriod {
  bool computed = false;
  PeriodLimit dynamic[2];  ///< velocity, angular
  bool tracking_computed = false;
  TrackingPeriod tracking;
  double tolerance = 0;
};

struct TrackingMargin {
  bool computed = false;
  double velocity = 0, angular = 0, tolerance = 0;
  bool in_verdict = false;
  bool undisturbed_within_tolerance = true;  ///< false: even delta = 0 misses the tolerance
  int runs = 0;
};

/// One corner of the bound run through the loop as configured.
struct CornerTracking {
  std::string name;                   ///< e.g. "(+delta_v, -delta_omega)"
  std::array<double, 2> delta{};      ///< the constant disturbance
  RunStatus status = RunStatus::kOk;  ///< how the run ended
  /// max |(x_d - x, y_d - y)| over the last quarter of the run [m] (+inf: the run failed)
  double max_position_error = 0;
  double saturation_fraction = 0;  ///< share of the samples with a wheel at its torque limit
  bool holds = false;              ///< ran to the end within the tolerance
  /// The closed-form steady position error at this corner, the worst over the last quarter
  /// (analysis/steady_tracking.h; +inf: no equilibrium): why the run tracks or not.
  double steady_error = 0;
};

struct TrackingAtBound {
  bool computed = false;
  bool in_verdict = false;
  double tolerance = 0;
  double duration = 0;      ///< [s] of each run; the error is taken from 0.75 duration on
  bool sampled = false;     ///< the runs are the sampled loop
  bool stochastic = false;  ///< with noise and filters: one realisation (the config's seed)
  std::uint64_t seed = 0;
  std::vector<CornerTracking> corners;  ///< the distinct corners (one run when the bound is 0)
  bool holds() const {
    for (const CornerTracking& c : corners)
      if (!c.holds) return false;
    return true;
  }
};

/// The tracking at the bound of `config` (validated): one run of the loop as configured per
/// distinct corner (+-dv, +-dw), the config's disturbance replaced by that constant.
TrackingAtBound CheckTrackingAtBound(const SimConfig& config, double dv, double dw,
                                     double tolerance);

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
  VerifyScope scope = VerifyScope::kLoop;
  std::vector<std::string> reasons;  ///< why the verdict failed
  /// The check each reason comes from, in the same order.
  std::vector<VerifyCheck> reason_checks;
  /// The distinct checks among reason_checks, in order of first appearance.
  std::vector<VerifyCheck> FailedChecks() const;
  void Fail(VerifyCheck check, const std::string& reason) {
    reason_checks.push_back(check);
    reasons.push_back(reason);
  }
  std::vector<std::string> notes;  ///< assumptions
  double dv = 0, dw = 0;
  std::vector<ConditionResult> conditions;
  LoopMargin velocity, angular;
  TrackingMargin tracking;
  UltimateBound ultimate_velocity, ultimate_angular;
  std::vector<LyapunovCheck> lyapunov;
  std::vector<CornerCheck> corners;  ///< both channels at +-bound at once (empty: one is 0)
  ControlPeriod control_period;
  MismatchDisturbance mismatch;  ///< reference-dependent equivalent disturbance
  bool plant_differs = false;
  bool sampled = false;
  TrackingAtBound tracking_at_bound;
  /// Notes that change the meaning of a PASS (printed on the console, not only in JSON).
  std::vector<std::string> warnings;
};

/// The deployed-loop part of Verify (analysis/verify_deployed.cc): deployed margins, corners,
/// the mismatch's equivalent disturbance and the control periods, with their reasons and notes.
void AnalyseDeployedLoop(const SimConfig& config, const VerifyOptions& options,
                         VerifyReport* report);
/// The verdict's reasons from the deployed analysis (after the tracking margin is known).
void DeployedVerdict(const VerifyOptions& options, VerifyReport* report);
void DeployedJson(const VerifyReport& report, nlohmann::json* j);
void DeployedSummary(const VerifyReport& report, std::ostream& o);

/// The tolerance in force: --tracking-tolerance, else the config's verification.tracking_tolerance.
double TrackingTolerance(const SimConfig& config, const VerifyOptions& options);

/// Runs every check on `config` (validated by the loader). Numerical failures of a run are
/// treated as divergence; NumericalError only if a library fails outright.
VerifyReport Verify(const SimConfig& config, const VerifyOptions& options);

/// verify.json of the README (plus extra fields; the named ones keep their names).
nlohmann::json ToJson(const VerifyReport& report);
nlohmann::json ToJson(const LyapunovCheck& check);

/// A readable multi-line summary for stdout: the verdict line (unless `with_verdict` is false:
/// `export --check` prints its own), the reasons and notes, then each section that has something
/// to show.
std::string FormatSummary(const VerifyReport& report, bool with_verdict = true);

}  // namespace biotrack::analysis
