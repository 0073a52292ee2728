#include "biotrack/analysis/verify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "biotrack/analysis/steady_tracking.h"
#include "biotrack/config/config_io.h"
#include "biotrack/control/shunting.h"
#include "biotrack/core/error.h"
#include "biotrack/io/internal/json_fields.h"
#include "biotrack/sim/simulator.h"

namespace biotrack::analysis {

void VerifyOptions::Validate() const {
  auto require = [](bool ok, const std::string& field, double value, const std::string& rule) {
    if (!ok) throw InputError(field + " = " + FormatNumber(value) + ": " + rule);
  };
  require(std::isfinite(dv) && dv >= 0, "--disturbance-bound dv", dv, "must be finite and >= 0");
  require(std::isfinite(dw) && dw >= 0, "--disturbance-bound dw", dw, "must be finite and >= 0");
  if (tracking_tolerance)
    require(std::isfinite(*tracking_tolerance) && *tracking_tolerance > 0, "--tracking-tolerance",
            *tracking_tolerance, "must be finite and > 0");
  require(margin_search.relative_tolerance > 0 && margin_search.relative_tolerance < 1,
          "margin_search.relative_tolerance", margin_search.relative_tolerance,
          "must be in (0, 1)");
  require(lyapunov.samples >= 0, "lyapunov.samples", lyapunov.samples, "must be >= 0");
}

namespace {

// A numerical margin far below the closed form: where the bisection stopped (it counts a run not
// settled within its horizon as failed), not a measured margin.
bool SearchStoppedFarBelow(const LoopMargin& m) {
  return m.analytic > 0 && std::isfinite(m.analytic) && !m.undecided && !m.capped &&
         m.numerical < 0.5 * m.analytic;
}

// The dynamic loop at +bound and -bound; empty string when both settle, else the
// counterexample.
std::string SurvivesBound(const DynamicChannel& c, double bound, const DynamicLoopOptions& o,
                          const char* delta_name, const char* e_name) {
  if (bound <= 0) return "";
  std::string counter;
  for (const int sign : {1, -1}) {
    const DynamicLoopRun r = RunDynamicLoop(c, sign * bound, o);
    if (r.settled) continue;
    if (r.step_limit) {
      if (!counter.empty()) counter += "; ";
      counter += "constant " + std::string(delta_name) + " = " + FormatShort(sign * bound) +
                 ": settling time beyond the horizon (the loop had not settled after " +
                 std::to_string(r.steps) + " integrator steps, at t = " + FormatShort(r.t_end) +
                 " s)";
      continue;
    }
    if (!counter.empty()) counter += "; ";
    counter +=
        "constant " + std::string(delta_name) + " = " + FormatShort(sign * bound) +
        ": the loop does not settle (|" + e_name + "| > " + FormatShort(o.report_level) +
        (r.t_exceed >= 0 ? " from t = " + FormatShort(r.t_exceed) + " s" : std::string(" never")) +
        ", " + e_name + " = " + FormatShort(r.e) + " and " + e_name +
        "' = " + FormatShort(r.e_rate) + " at t = " + FormatShort(r.t_end) + " s)";
  }
  return counter;
}

LoopMargin ComputeMargin(const DynamicChannel& c, const MarginSearch& search) {
  LoopMargin m;
  m.analytic = AnalyticMargin(c, 0);
  m.numerical = kInf;
  m.failed_at = kInf;
  for (const int sign : {1, -1}) {
    const MarginResult r = NumericalMargin(c, sign, search);
    m.runs += r.runs;
    FoldSign(r, &m.numerical, &m.failed_at, &m.capped);
    m.undecided = m.undecided || r.undecided;
  }
  return m;
}

// The config with its disturbance replaced by the constant (delta_v, delta_omega).
SimConfig WithConstantDisturbance(const SimConfig& base, const std::array<double, 2>& delta) {
  SimConfig c = base;
  c.disturbance = DisturbanceParams{};
  c.disturbance.type = DisturbanceParams::Type::kConstant;
  c.disturbance.value = delta;
  return c;
}

// Largest position error over the last quarter of a run; +inf if the run failed.
double SettledPositionError(Simulator* sim, const SimConfig& base, int channel, double delta) {
  return LastQuarterPositionError(
      sim, WithConstantDisturbance(base, {channel == 0 ? delta : 0.0, channel == 1 ? delta : 0.0}));
}

double TrackingBisection(Simulator* sim, const SimConfig& base, int channel, double upper,
                         double tol, double rel, int* runs) {
  double best = kInf;
  for (const int sign : {1, -1}) {
    auto ok = [&](double d) {
      ++*runs;
      return SettledPositionError(sim, base, channel, sign * d) <= tol;
    };
    double lo = 0.0, hi = upper;
    if (!ok(0.0)) return 0.0;
    if (std::isfinite(hi) && ok(hi)) {
      best = std::min(best, hi);
      continue;
    }
    while (hi - lo > rel * std::max(lo, 1e-6 * upper)) {
      const double mid = 0.5 * (lo + hi);
      (ok(mid) ? lo : hi) = mid;
    }
    best = std::min(best, lo);
  }
  return best;
}

nlohmann::json PointJson(const LyapunovPoint& p) {
  if (!p.valid) return nullptr;
  nlohmann::json state = nlohmann::json::object();
  for (const auto& [k, v] : p.state) state[k] = v;
  return {{"t", p.t}, {"state", state}, {"source", p.source}};
}

nlohmann::json OptionalNumber(const std::optional<double>& x) {
  if (!x || !std::isfinite(*x)) return nullptr;
  return *x;
}

}  // namespace

const char* ScopeName(VerifyScope s) { return s == VerifyScope::kLoop ? "loop" : "dynamic"; }

VerifyScope ParseScope(const std::string& name) {
  if (name == "loop") return VerifyScope::kLoop;
  if (name == "dynamic") return VerifyScope::kDynamic;
  throw InputError(
      "--scope: expected loop (the whole deployed loop: the dynamic loops and "
      "tracking at the bound) or dynamic (the dynamic loops alone), found '" +
      name + "'");
}

const char* VerifyCheckName(VerifyCheck c) {
  switch (c) {
    case VerifyCheck::kMarginSearch:
      return "margin_search";
    case VerifyCheck::kDynamicMargins:
      return "dynamic_margins";
    case VerifyCheck::kCorners:
      return "corners";
    case VerifyCheck::kControlPeriod:
      return "control_period";
    case VerifyCheck::kHardConditions:
      return "hard_conditions";
    case VerifyCheck::kLyapunov:
      return "lyapunov";
    case VerifyCheck::kTrackingMargin:
      return "tracking_margin";
    case VerifyCheck::kTrackingPeriod:
      return "tracking_period";
    case VerifyCheck::kTrackingAtBound:
      return "tracking_at_bound";
  }
  return "unknown";
}

std::vector<VerifyCheck> VerifyReport::FailedChecks() const {
  std::vector<VerifyCheck> out;
  for (const VerifyCheck c : reason_checks)
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  return out;
}

double TrackingTolerance(const SimConfig& config, const VerifyOptions& options) {
  return options.tracking_tolerance.value_or(config.verification.tracking_tolerance);
}

TrackingAtBound CheckTrackingAtBound(const SimConfig& config, double dv, double dw,
                                     double tolerance) {
  TrackingAtBound t;
  t.computed = true;
  t.tolerance = tolerance;
  t.duration = config.simulation.duration;
  t.sampled = config.simulation.mode == SimulationConfig::Mode::kSampled;
  t.stochastic = t.sampled && config.estimation.enabled;
  t.seed = config.seed;
  Simulator sim;
  const SteadyTrackingSetup steady = SteadyTrackingSetupOf(config);
  const KinematicGains<double> gains = GainsFromConfig(config.controller).kinematic;
  for (const std::array<double, 2>& d : BoundCorners(dv, dw)) {
    CornerTracking ct;
    ct.delta = d;
    ct.name = CornerName(d);
    for (const DesiredMotion& m : steady.motions)
      ct.steady_error =
          std::max(ct.steady_error, SteadyTrackingAt(steady, gains, m, d).position_error);
    SimulationResult r;
    ct.max_position_error = LastQuarterPositionError(&sim, WithConstantDisturbance(config, d), &r);
    ct.status = r.status;
    ct.saturation_fraction = r.metrics.saturation_fraction;
    ct.holds = r.ok() && ct.max_position_error <= tolerance;
    t.corners.push_back(ct);
  }
  return t;
}

VerifyReport Verify(const SimConfig& config, const VerifyOptions& options) {
  options.Validate();
  VerifyReport rep;
  rep.scope = options.scope;
  rep.dv = options.dv;
  rep.dw = options.dw;
  const DynamicConfig& dc = config.controller.dynamic;
  const DynamicGains<double> g = GainsFromConfig(config.controller).dynamic;
  const bool bio = dc.law == DynamicLawType::kBioinspiredSmc;
  const DynamicChannel cv = ChannelOf(dc.law, g, 0), cw = ChannelOf(dc.law, g, 1);
  const DynamicLoopOptions& lo = options.margin_search.loop;

  rep.notes.push_back(
      "dynamic loop with analytic v_r', omega_r' and unsaturated torque: e4' = -k4 s4 - delta_v "
      "(claim C1)");
  rep.notes.push_back(
      "margins.*.analytic and .numerical and the conditions are the nominal loop's (the plant "
      "equal to robot:, no torque limit); margins.*.deployed and the corners are the loop as "
      "deployed and decide the verdict");

  // Conditions.
  auto add = [&](const std::string& id, const std::string& expr, const std::string& source,
                 double lhs, double rhs, bool hard, const DynamicChannel& c, const char* dname,
                 const char* ename) {
    ConditionResult r;
    r.id = id;
    r.expression = expr;
    r.source = source;
    r.lhs = lhs;
    r.rhs = rhs;
    r.holds = lhs > rhs;
    r.hard = hard;
    if (r.holds) {
      const std::string counter = SurvivesBound(c, rhs, lo, dname, ename);
      r.sufficient = counter.empty();
      r.note = counter.empty() ? "holds; the dynamic loop settles at +/-" + FormatShort(rhs)
                               : "holds but is not sufficient: " + counter;
    } else {
      r.note = "does not hold";
    }
    rep.conditions.push_back(r);
  };
  if (bio) {
    add("paper_velocity", "k4*B4^2 > delta4", "paper", g.k4 * g.neuron4.B * g.neuron4.B, options.dv,
        false, cv, "delta_v", "e4");
    add("paper_angular", "k5*B5^2 > delta5", "paper", g.k5 * g.neuron5.B * g.neuron5.B, options.dw,
        false, cw, "delta_omega", "e5");
    add("derived_velocity", "k4*min(B4,D4) > delta4", "derived", BsmcMargin(g.k4, g.neuron4),
        options.dv, true, cv, "delta_v", "e4");
    add("derived_angular", "k5*min(B5,D5) > delta5", "derived", BsmcMargin(g.k5, g.neuron5),
        options.dw, true, cw, "delta_omega", "e5");
  } else {
    add("derived_velocity", "C4 > delta4", "derived", g.C4, options.dv, true, cv, "delta_v", "e4");
    add("derived_angular", "C5 > delta5", "derived", g.C5, options.dw, true, cw, "delta_omega",
        "e5");
  }

  // Margins of the dynamic loop.
  rep.velocity = ComputeMargin(cv, options.margin_search);
  rep.angular = ComputeMargin(cw, options.margin_search);
  for (const auto& [name, m] : {std::pair{"velocity", &rep.velocity}, {"angular", &rep.angular}})
    if (m->undecided)
      rep.Fail(VerifyCheck::kMarginSearch,
               std::string("the ") + name +
                   "-loop margin search stopped: settling time beyond the horizon at "
                   "delta = " +
                   FormatShort(m->failed_at) +
                   " (the step budget of a run ran "
                   "out); the margin shown is the largest delta seen to settle");
  AnalyseDeployedLoop(config, options, &rep);
  // A numerical margin far below the closed form is where the bisection stopped, not a margin:
  // it counts a run that has not settled within its horizon as failed, so a loop slower than
  // that (k4 = 1e-8: closed form 4e-8, the search ends near 1e-16) reads as failing at any delta.
  for (const auto& [name, m] : {std::pair{"velocity", &rep.velocity}, {"angular", &rep.angular}})
    if (SearchStoppedFarBelow(*m)) {
      rep.warnings.push_back(
          std::string("the ") + name + "-loop numerical margin " + FormatShort(m->numerical) +
          " is far below the closed form " + FormatShort(m->analytic) +
          ": the bisection counts a run that has not settled within its horizon of " +
          FormatShort(options.margin_search.loop.horizon) +
          " s as failed, so a loop that slow (small gains) reads as failing at every delta; the "
          "numerical figure is where the search stopped, not a measured margin");
      rep.notes.push_back(rep.warnings.back());
    }
  // A search that found no failure up to its cap measured a lower bound, not the margin.
  for (const auto& [name, m] : {std::pair{"velocity", &rep.velocity}, {"angular", &rep.angular}})
    if (m->capped || m->deployed_capped) {
      rep.warnings.push_back(
          std::string("the ") + name + "-loop margin search found no failure up to the largest " +
          "delta it tried, " +
          (m->capped ? FormatShort(m->numerical) : FormatShort(m->deployed) + " as deployed") +
          " (its bracket stops doubling past the larger of " +
          FormatShort(options.margin_search.upper_cap) +
          " and 4 times the closed form): that figure is a lower bound on the margin, not the "
          "margin");
      rep.notes.push_back(rep.warnings.back());
    }

  // Ultimate bounds at +bound.
  auto ultimate = [&](const DynamicChannel& c, double bound) {
    UltimateBound u;
    u.delta = bound;
    u.predicted = PredictedSettledError(c, bound);
    const DynamicLoopRun r = RunDynamicLoop(c, bound, lo);
    if (r.settled) u.measured = std::abs(r.e);
    u.settle_time = r.t_end;
    return u;
  };
  rep.ultimate_velocity = ultimate(cv, options.dv);
  rep.ultimate_angular = ultimate(cw, options.dw);
  {
    SimConfig c = WithConstantDisturbance(config, {options.dv, options.dw});
    c.simulation.mode = SimulationConfig::Mode::kContinuous;
    c.estimation = EstimationConfig{};
    c.faults.clear();
    const SimulationResult run = Simulate(c);
    if (run.ok() && !run.trajectory.rows.empty()) {
      rep.ultimate_velocity.closed_loop_final = std::abs(run.trajectory.rows.back()[kColE4]);
      rep.ultimate_angular.closed_loop_final = std::abs(run.trajectory.rows.back()[kColE5]);
    }
  }

  // Tracking margin of the whole loop.
  if (options.compute_tracking_margin) {
    SimConfig clean = config;
    clean.simulation.mode = SimulationConfig::Mode::kContinuous;
    clean.estimation = EstimationConfig{};
    clean.faults.clear();
    Simulator sim;
    TrackingMargin& tm = rep.tracking;
    tm.computed = true;
    tm.in_verdict = options.tracking_tolerance.has_value();
    tm.tolerance = TrackingTolerance(config, options);
    const double rel = options.margin_search.relative_tolerance;
    tm.undisturbed_within_tolerance = SettledPositionError(&sim, clean, 0, 0.0) <= tm.tolerance;
    ++tm.runs;
    tm.velocity =
        TrackingBisection(&sim, clean, 0, rep.velocity.deployed, tm.tolerance, rel, &tm.runs);
    tm.angular =
        TrackingBisection(&sim, clean, 1, rep.angular.deployed, tm.tolerance, rel, &tm.runs);
  }

  // Lyapunov.
  if (options.check_lyapunov) {
    KinematicLoopOptions ko;
    ko.ramp_time_constant = 0.0;
    ko.neuron2_input = config.controller.kinematic.neuron2_input;
    ko.duration = config.simulation.duration;
    ko.sample_time = config.simulation.sample_time;
    rep.lyapunov.push_back(CheckV1(config, ko, options.lyapunov));
    if (options.check_paper_v2)
      rep.lyapunov.push_back(CheckV2(config, DynamicFunction::kV2Paper, options.lyapunov));
    rep.lyapunov.push_back(CheckV2(config, DynamicFunction::kV2, options.lyapunov));
  }

  // Verdict.
  for (int ch = 0; ch < 2; ++ch) {
    const double bound = ch == 0 ? options.dv : options.dw;
    const LoopMargin& m = ch == 0 ? rep.velocity : rep.angular;
    if (bound >= m.deployed)
      rep.Fail(
          VerifyCheck::kDynamicMargins,
          std::string(ch == 0 ? "delta_v" : "delta_omega") + " bound " + FormatShort(bound) +
              " reaches the " + (ch == 0 ? "velocity" : "angular") + "-loop margin " +
              FormatShort(m.deployed) +
              (m.deployed < m.numerical ? " as deployed (nominal " + FormatShort(m.numerical) + ")"
                                        : std::string()) +
              (SearchStoppedFarBelow(m) ? " (where the search stopped, far below the closed form " +
                                              FormatShort(m.analytic) + ": see the notes)"
                                        : std::string()));
  }
  DeployedVerdict(options, &rep);
  for (const ConditionResult& c : rep.conditions)
    if (c.hard && !c.holds)
      rep.Fail(VerifyCheck::kHardConditions, "hard condition " + c.id + " (" + c.expression +
                                                 ") fails: " + FormatShort(c.lhs) +
                                                 " <= " + FormatShort(c.rhs));
  for (const LyapunovCheck& l : rep.lyapunov)
    if (l.id != "V2_paper" && l.applicable && l.increases())
      rep.Fail(VerifyCheck::kLyapunov, l.id + " increases (max V-dot " + FormatShort(l.max_vdot) +
                                           ", " + std::to_string(l.total_violations()) +
                                           " violations)");
  if (rep.tracking.computed && rep.tracking.in_verdict) {
    if (options.dv >= rep.tracking.velocity)
      rep.Fail(VerifyCheck::kTrackingMargin,
               "delta_v bound " + FormatShort(options.dv) + " reaches the tracking margin " +
                   FormatShort(rep.tracking.velocity) + " for tolerance " +
                   FormatShort(rep.tracking.tolerance) + " m");
    if (options.dw >= rep.tracking.angular)
      rep.Fail(VerifyCheck::kTrackingMargin,
               "delta_omega bound " + FormatShort(options.dw) + " reaches the tracking margin " +
                   FormatShort(rep.tracking.angular) + " for tolerance " +
                   FormatShort(rep.tracking.tolerance) + " m");
  }
  // Tracking at the bound: in every scope's report, in the loop scope's verdict.
  if (options.check_tracking_at_bound) {
    TrackingAtBound& tb = rep.tracking_at_bound;
    tb = CheckTrackingAtBound(config, options.dv, options.dw, TrackingTolerance(config, options));
    tb.in_verdict = options.scope == VerifyScope::kLoop;
    for (const CornerTracking& c : tb.corners) {
      if (c.holds) continue;
      const std::string what =
          "the loop as configured under the constant disturbance " + c.name + " = (" +
          FormatShort(c.delta[0]) + ", " + FormatShort(c.delta[1]) + ") " +
          (c.status != RunStatus::kOk
               ? std::string("ends with status ") + RunStatusName(c.status)
               : "keeps a position error of up to " + FormatShort(c.max_position_error) +
                     " m over the last quarter of the run, beyond the tolerance " +
                     FormatShort(tb.tolerance) + " m") +
          " (wheels at their torque limit " + FormatShort(100.0 * c.saturation_fraction) +
          " % of the samples)";
      if (tb.in_verdict) {
        rep.Fail(VerifyCheck::kTrackingAtBound, what);
      } else {
        rep.warnings.push_back("scope dynamic leaves the tracking out of the verdict, and " + what);
        rep.notes.push_back(rep.warnings.back());
      }
    }
    if (tb.stochastic) {
      const std::string s =
          "tracking at the bound ran the noisy loop with its filters once per "
          "corner (seed " +
          std::to_string(tb.seed) + "): evidence for that realisation, not a bound over the noise";
      rep.notes.push_back(s);
    }
  } else if (options.scope == VerifyScope::kLoop) {
    rep.warnings.push_back(
        "the tracking at the bound was not run: the verdict covers the "
        "dynamic loops only");
    rep.notes.push_back(rep.warnings.back());
  }
  rep.pass = rep.reasons.empty();
  return rep;
}

nlohmann::json ToJson(const LyapunovCheck& l) {
  nlohmann::json j = {{"id", l.id},
                      {"function", l.function},
                      {"applicable", l.applicable},
                      {"max_vdot", FiniteOrNull(l.max_vdot)},
                      {"violations", l.total_violations()},
                      {"evaluated", l.evaluated},
                      {"trajectory_violations", l.trajectory_violations},
                      {"sample_violations", l.sample_violations},
                      {"nlopt_max_vdot", FiniteOrNull(l.nlopt_max_vdot)},
                      {"increases", l.applicable && l.increases()},
                      {"worst", PointJson(l.worst)}};
  if (!l.note.empty()) j["note"] = l.note;
  return j;
}

nlohmann::json ToJson(const VerifyReport& r) {
  nlohmann::json j;
  j["verdict"] = r.pass ? "pass" : "fail";
  j["scope"] = ScopeName(r.scope);
  auto names = [](const std::vector<VerifyCheck>& checks) {
    nlohmann::json a = nlohmann::json::array();
    for (const VerifyCheck c : checks) a.push_back(VerifyCheckName(c));
    return a;
  };
  j["failed_checks"] = names(r.FailedChecks());
  j["reasons"] = r.reasons;
  j["reason_checks"] = names(r.reason_checks);
  j["notes"] = r.notes;
  j["disturbance_bound"] = {{"velocity", r.dv}, {"angular", r.dw}};
  j["conditions"] = nlohmann::json::array();
  for (const ConditionResult& c : r.conditions) {
    nlohmann::json cj = {
        {"id", c.id},   {"expression", c.expression}, {"source", c.source}, {"lhs", c.lhs},
        {"rhs", c.rhs}, {"holds", c.holds},           {"hard", c.hard},     {"note", c.note}};
    cj["sufficient"] = c.sufficient ? nlohmann::json(*c.sufficient) : nlohmann::json(nullptr);
    j["conditions"].push_back(cj);
  }
  auto margin = [](const LoopMargin& m) {
    return nlohmann::json{
        {"analytic", FiniteOrNull(m.analytic)},   {"numerical", FiniteOrNull(m.numerical)},
        {"failed_at", FiniteOrNull(m.failed_at)}, {"runs", m.runs},
        {"settling_beyond_horizon", m.undecided}, {"search_capped", m.capped}};
  };
  j["margins"] = {{"velocity", margin(r.velocity)}, {"angular", margin(r.angular)}};
  if (r.tracking.computed)
    j["tracking_margin"] = {
        {"velocity", r.tracking.velocity},
        {"angular", r.tracking.angular},
        {"tolerance", r.tracking.tolerance},
        {"in_verdict", r.tracking.in_verdict},
        {"undisturbed_within_tolerance", r.tracking.undisturbed_within_tolerance},
        {"runs", r.tracking.runs}};
  else
    j["tracking_margin"] = nullptr;
  auto ub = [](const UltimateBound& u) {
    return nlohmann::json{{"delta", u.delta},
                          {"predicted", OptionalNumber(u.predicted)},
                          {"measured", OptionalNumber(u.measured)},
                          {"settle_time", u.settle_time},
                          {"closed_loop_final", OptionalNumber(u.closed_loop_final)}};
  };
  j["ultimate_bound"] = {{"velocity", ub(r.ultimate_velocity)},
                         {"angular", ub(r.ultimate_angular)}};
  j["lyapunov"] = nlohmann::json::array();
  for (const LyapunovCheck& l : r.lyapunov) j["lyapunov"].push_back(ToJson(l));
  DeployedJson(r, &j);
  const TrackingAtBound& tb = r.tracking_at_bound;
  if (tb.computed) {
    nlohmann::json corners = nlohmann::json::array();
    for (const CornerTracking& c : tb.corners)
      corners.push_back({{"corner", c.name},
                         {"delta", {c.delta[0], c.delta[1]}},
                         {"status", RunStatusName(c.status)},
                         {"max_position_error", FiniteOrNull(c.max_position_error)},
                         {"saturation_fraction", c.saturation_fraction},
                         {"steady_position_error", FiniteOrNull(c.steady_error)},
                         {"holds", c.holds}});
    j["tracking_at_bound"] = {{"holds", tb.holds()},
                              {"in_verdict", tb.in_verdict},
                              {"tolerance", tb.tolerance},
                              {"duration", tb.duration},
                              {"error_from", kTrackingFrom * tb.duration},
                              {"sampled", tb.sampled},
                              {"stochastic", tb.stochastic},
                              {"seed", tb.seed},
                              {"corners", corners}};
  } else {
    j["tracking_at_bound"] = nullptr;
  }
  return j;
}

std::string FormatSummary(const VerifyReport& r, bool with_verdict) {
  std::ostringstream o;
  if (with_verdict)
    o << "verdict: " << (r.pass ? "PASS" : "FAIL") << "   (scope " << ScopeName(r.scope)
      << (r.scope == VerifyScope::kLoop ? ": the dynamic loops and tracking at the bound"
                                        : ": the dynamic loops alone, not whether the robot tracks")
      << "; bound delta_v = " << FormatShort(r.dv) << " m/s^2, delta_omega = " << FormatShort(r.dw)
      << " rad/s^2)\n";
  if (!r.pass) {
    o << "  failed checks:";
    for (const VerifyCheck c : r.FailedChecks()) o << " " << VerifyCheckName(c);
    o << "\n";
  }
  for (size_t i = 0; i < r.reasons.size(); ++i)
    o << "  fail (" << VerifyCheckName(r.reason_checks[i]) << "): " << r.reasons[i] << "\n";
  for (const std::string& s : r.warnings) o << "  note: " << s << "\n";
  if (!r.conditions.empty()) o << "conditions:\n";
  for (const ConditionResult& c : r.conditions) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-17s %-24s %-7s %8.4g > %-8.4g holds %-3s sufficient %-3s",
                  c.id.c_str(), c.expression.c_str(), c.source.c_str(), c.lhs, c.rhs,
                  c.holds ? "yes" : "no", c.sufficient ? (*c.sufficient ? "yes" : "no") : "-");
    o << line << "\n";
    if (c.sufficient && !*c.sufficient) o << "      " << c.note << "\n";
  }
  o << "dynamic-loop margins (analytic / numerical):\n"
    << "  velocity " << FormatShort(r.velocity.analytic) << " / "
    << (r.velocity.capped ? ">= " : "") << FormatShort(r.velocity.numerical) << " m/s^2   angular "
    << FormatShort(r.angular.analytic) << " / " << (r.angular.capped ? ">= " : "")
    << FormatShort(r.angular.numerical) << " rad/s^2\n";
  DeployedSummary(r, o);
  if (r.tracking.computed)
    o << "tracking margin (position error <= " << FormatShort(r.tracking.tolerance) << " m"
      << (r.tracking.in_verdict ? "" : ", not in the verdict") << "): velocity "
      << FormatShort(r.tracking.velocity) << " m/s^2, angular " << FormatShort(r.tracking.angular)
      << " rad/s^2"
      << (r.tracking.undisturbed_within_tolerance
              ? ""
              : " (the undisturbed run already misses the tolerance over the last quarter)")
      << "\n";
  if (const TrackingAtBound& tb = r.tracking_at_bound; tb.computed) {
    o << "tracking at the bound (the loop as configured" << (tb.sampled ? ", sampled" : "")
      << (tb.stochastic ? ", noise and filters, seed " + std::to_string(tb.seed) : std::string())
      << "; max position error over t >= " << FormatShort(kTrackingFrom * tb.duration)
      << " s, tolerance " << FormatShort(tb.tolerance) << " m"
      << (tb.in_verdict ? "" : ", not in the verdict") << "):\n";
    for (const CornerTracking& c : tb.corners)
      o << "  " << c.name << ": "
        << (c.status == RunStatus::kOk ? FormatShort(c.max_position_error) + " m"
                                       : std::string("run ") + RunStatusName(c.status))
        << ", wheels saturated " << FormatShort(100.0 * c.saturation_fraction) << " %"
        << ", closed-form steady error "
        << (std::isfinite(c.steady_error) ? FormatShort(c.steady_error) + " m"
                                          : std::string("none (no equilibrium: the robot falls "
                                                        "behind for good)"))
        << (c.holds ? "" : "  -> FAILS") << "\n";
  }
  auto ub = [&](const char* name, const UltimateBound& u) {
    o << "  " << name << " at " << FormatShort(u.delta) << ": predicted "
      << (u.predicted ? FormatShort(*u.predicted) : std::string("unbounded")) << ", measured "
      << (u.measured ? FormatShort(*u.measured) : std::string("does not settle"))
      << "; full loop at t_end "
      << (u.closed_loop_final ? FormatShort(*u.closed_loop_final) : std::string("failed")) << "\n";
  };
  o << "ultimate bound of the settled |e| (A delta / (k B - delta)):\n";
  ub("|e4|", r.ultimate_velocity);
  ub("|e5|", r.ultimate_angular);
  if (!r.lyapunov.empty())
    o << "Lyapunov (V-dot from the state; trajectories, box samples, NLopt):\n";
  for (const LyapunovCheck& l : r.lyapunov) {
    if (!l.applicable) {
      o << "  " << l.id << ": not applicable (" << l.note << ")\n";
      continue;
    }
    o << "  " << l.id << ": max V-dot " << FormatShort(l.max_vdot) << ", " << l.total_violations()
      << " violations of " << l.evaluated << " points"
      << (l.increases() ? "  -> INCREASES" : "  -> decreases");
    if (l.id == "V2_paper") o << " (reported only)";
    o << "\n";
    if (l.increases() && l.worst.valid) {
      o << "      worst (" << l.worst.source << ", t = " << FormatShort(l.worst.t) << "):";
      for (const auto& [k, v] : l.worst.state) o << " " << k << " = " << FormatShort(v);
      o << "\n";
    }
  }
  return o.str();
}

}  // namespace biotrack::analysis
