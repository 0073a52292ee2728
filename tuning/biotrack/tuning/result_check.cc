#include "biotrack/tuning/result_check.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "biotrack/analysis/deployed.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"

namespace biotrack::tuning {

namespace {

std::array<double, 2> Bound(const TuningProblem& p) {
  return p.constraints.has_disturbance_bound ? p.constraints.disturbance_bound
                                             : std::array<double, 2>{0.0, 0.0};
}

}  // namespace

analysis::VerifyOptions ResultVerifyOptions(const TuningProblem& p) {
  analysis::VerifyOptions o;
  const std::array<double, 2> b = Bound(p);
  o.dv = b[0];
  o.dw = b[1];
  o.scope = p.verification.Skips("tracking") ? analysis::VerifyScope::kDynamic
                                             : analysis::VerifyScope::kLoop;
  // verify's defaults otherwise. The tracking margin's bisections and the tracking period enter
  // verify's verdict only with --tracking-tolerance, so they are left out here.
  o.compute_tracking_margin = false;
  o.check_lyapunov = !p.verification.Skips("lyapunov");
  o.check_paper_v2 = false;  // the paper's V2 as printed is reported by verify, never in a verdict
  return o;
}

std::string SkipNameOf(analysis::VerifyCheck c) {
  using analysis::VerifyCheck;
  switch (c) {  // no default: a new check must say whether, and by which name, it is skipped
    case VerifyCheck::kDynamicMargins:
    case VerifyCheck::kMarginSearch:
      return "deployed_margins";
    case VerifyCheck::kCorners:
    case VerifyCheck::kControlPeriod:
    case VerifyCheck::kLyapunov:
      return analysis::VerifyCheckName(c);
    case VerifyCheck::kTrackingAtBound:
    case VerifyCheck::kTrackingMargin:
    case VerifyCheck::kTrackingPeriod:
      return "tracking";
    case VerifyCheck::kHardConditions:  // the paper's corrected conditions always count
      return "";
  }
  return "";
}

ResultVerification VerifyResult(const TuningProblem& p, const std::vector<double>& x) {
  const auto start = std::chrono::steady_clock::now();
  ResultVerification v;
  v.run = true;
  v.bound = Bound(p);
  v.skipped = p.verification.skip;
  const analysis::VerifyOptions o = ResultVerifyOptions(p);
  v.scope = o.scope;
  auto add = [&](analysis::VerifyCheck check, const std::string& text) {
    const std::string skip = SkipNameOf(check);
    (!skip.empty() && p.verification.Skips(skip) ? v.ignored : v.reasons).emplace_back(check, text);
  };
  if (!p.verification.Skips("tracking")) {
    // Every run: a robust problem's samples too (each sample's plant; the corner replaces its
    // disturbance).
    for (const Scenario& s : p.scenarios)
      for (size_t run = 0; run < NumRuns(s); ++run) {
        SimConfig c = RunConfig(s, run);
        ApplyParameters(p, x, &c);
        const std::string name = RunName(s, run);
        const analysis::TrackingAtBound t = analysis::CheckTrackingAtBound(
            c, v.bound[0], v.bound[1], c.verification.tracking_tolerance);
        for (const analysis::CornerTracking& k : t.corners)
          if (!k.holds)
            add(analysis::VerifyCheck::kTrackingAtBound,
                "scenario " + name + ", corner " + k.name + ": " +
                    (k.status != RunStatus::kOk
                         ? std::string("the run ends with status ") + RunStatusName(k.status)
                         : "position error up to " + FormatShort(k.max_position_error) +
                               " m over the last quarter, tolerance " + FormatNumber(t.tolerance) +
                               " m"));
        v.scenarios.emplace_back(name, t);
      }
  }
  // The tuned config itself, unless a scenario already failed (the verdict is known). Where it is
  // one of the runs just checked (its text is), that run's tracking at the bound is its own.
  if (v.reasons.empty()) {
    const SimConfig tuned = TunedConfig(p, x);
    const analysis::TrackingAtBound* same = nullptr;
    if (o.scope == analysis::VerifyScope::kLoop) {
      const std::string text = SimConfigToYaml(tuned);
      size_t i = 0;
      for (const Scenario& s : p.scenarios)
        for (size_t run = 0; run < NumRuns(s); ++run, ++i) {
          if (same) continue;
          SimConfig c = RunConfig(s, run);
          ApplyParameters(p, x, &c);
          if (SimConfigToYaml(c) == text) same = &v.scenarios[i].second;
        }
    }
    analysis::VerifyOptions to = o;
    to.check_tracking_at_bound = same == nullptr;
    v.report = analysis::Verify(tuned, to);
    if (same) {
      v.report.tracking_at_bound = *same;
      v.report.tracking_at_bound.in_verdict = true;
    }
    v.config_verified = true;
    for (size_t i = 0; i < v.report.reasons.size(); ++i)
      add(v.report.reason_checks[i], "tuned.yaml: " + v.report.reasons[i]);
  }
  v.pass = v.reasons.empty();
  v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return v;
}

void CheckBoundWithinAuthority(const TuningProblem& p) {
  const std::array<double, 2> b = Bound(p);
  if (b[0] <= 0 && b[1] <= 0) return;
  const char* unit[2] = {"m/s^2", "rad/s^2"};
  const char* channel[2] = {"velocity", "angular"};
  for (const Scenario& s : p.scenarios)
    for (size_t k = 0; k < NumRuns(s); ++k) {
      const analysis::DeployedLoop d = analysis::DeployedLoopOf(RunConfig(s, k));
      const std::string where = p.file + ": scenario " + RunName(s, k);
      const std::array<double, 2> authority = analysis::TorqueAuthority(d);
      if (!p.verification.Skips("deployed_margins"))
        for (int ch = 0; ch < 2; ++ch)
          if (b[static_cast<size_t>(ch)] >= authority[static_cast<size_t>(ch)])
            throw InputError(
                where + ": constraints.disturbance_bound " + FormatNumber(b[0]) + ", " +
                FormatNumber(b[1]) + ": the " + channel[ch] +
                " bound reaches what the wheels can " + "give at their torque limit (" +
                FormatNumber(authority[static_cast<size_t>(ch)]) + " " + unit[ch] + " = " +
                (ch == 0 ? "2 tau_max / (m r)" : "2 l tau_max / (r I)") +
                "), so no gains can hold it; lower the bound, or add verification.skip: "
                "[deployed_margins] to tune anyway");
      const double limit = analysis::AppliedLimit(d);
      if (p.verification.Skips("corners") || !std::isfinite(limit) || b[0] <= 0 || b[1] <= 0)
        continue;
      const double share = analysis::CornerTorqueShare(d, b);  // the worst corner's
      if (share >= 1.0)
        throw InputError(where + ": constraints.disturbance_bound " + FormatNumber(b[0]) + ", " +
                         FormatNumber(b[1]) + ": both channels at once need a wheel torque of " +
                         FormatNumber(100.0 * share) + " % of the limit " + FormatNumber(limit) +
                         " N m at the bound's worst corner, so no gains can hold it; lower the "
                         "bound, or add verification.skip: [corners] to tune anyway");
    }
}

nlohmann::json ToJson(const ResultVerification& v) {
  if (!v.run) return nullptr;
  nlohmann::json j;
  j["verdict"] = v.pass ? "pass" : "fail";
  j["scope"] = analysis::ScopeName(v.scope);
  j["disturbance_bound"] = {v.bound[0], v.bound[1]};
  j["skipped"] = v.skipped;
  auto list = [](const std::vector<std::pair<analysis::VerifyCheck, std::string>>& r) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& [check, text] : r)
      a.push_back({{"check", analysis::VerifyCheckName(check)}, {"reason", text}});
    return a;
  };
  j["reasons"] = list(v.reasons);
  j["ignored_reasons"] = list(v.ignored);
  j["candidates_verified"] = v.candidates;
  j["seconds"] = v.seconds;
  nlohmann::json sc = nlohmann::json::object();
  for (const auto& [name, t] : v.scenarios) {
    nlohmann::json corners = nlohmann::json::array();
    for (const analysis::CornerTracking& c : t.corners)
      corners.push_back({{"corner", c.name},
                         {"delta", {c.delta[0], c.delta[1]}},
                         {"status", RunStatusName(c.status)},
                         {"max_position_error", std::isfinite(c.max_position_error)
                                                    ? nlohmann::json(c.max_position_error)
                                                    : nlohmann::json(nullptr)},
                         {"holds", c.holds}});
    sc[name] = {{"tolerance", t.tolerance}, {"holds", t.holds()}, {"corners", corners}};
  }
  j["scenarios_tracking"] = sc;
  j["tuned_config"] = v.config_verified ? analysis::ToJson(v.report) : nlohmann::json(nullptr);
  return j;
}

std::string FormatVerdict(const ResultVerification& v) {
  if (!v.run) return "";
  std::ostringstream o;
  o << "verification of the result: " << (v.pass ? "PASS" : "FAIL") << "   (scope "
    << analysis::ScopeName(v.scope)
    << (v.scope == analysis::VerifyScope::kLoop ? ": the dynamic loops and tracking at the bound"
                                                : ": the dynamic loops alone")
    << ", bound " << FormatNumber(v.bound[0]) << ", " << FormatNumber(v.bound[1]) << "; "
    << v.candidates << (v.candidates == 1 ? " candidate" : " candidates") << " verified in "
    << FormatNumber(std::round(v.seconds * 100) / 100) << " s)\n";
  for (const auto& [check, text] : v.reasons)
    o << "  fail (" << analysis::VerifyCheckName(check) << "): " << text << "\n";
  for (const auto& [check, text] : v.ignored)
    o << "  skipped (" << analysis::VerifyCheckName(check) << ", verification.skip): " << text
      << "\n";
  if (!v.skipped.empty()) {
    o << "  not in this verdict (verification.skip):";
    for (const std::string& s : v.skipped) o << " " << s;
    o << "\n";
  }
  if (!v.scenarios.empty()) {
    o << "  tracking at the bound, worst position error over the last quarter (tolerance):";
    for (const auto& [name, t] : v.scenarios) {
      double worst = 0;
      for (const analysis::CornerTracking& c : t.corners)
        worst = std::max(worst, c.max_position_error);
      char buf[96];
      std::snprintf(buf, sizeof buf, " %s %.3g m (%.3g)", name.c_str(), worst, t.tolerance);
      o << buf;
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace biotrack::tuning
