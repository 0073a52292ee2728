// The deployed-loop part of `biotrack verify` (analysis/deployed.h): margins with the plant, the
// torque limit and the control period; the corners of the bound; the mismatch's equivalent
// disturbance; the control periods at which the gains stop working.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "biotrack/analysis/verify.h"
#include "biotrack/config/config_io.h"
#include "biotrack/io/internal/json_fields.h"

namespace biotrack::analysis {

namespace {

const char* kChannel[2] = {"velocity", "angular"};
const char* kUnit[2] = {"m/s^2", "rad/s^2"};

// The tracking margin is "far below" the dynamic loops' when under half of it.
constexpr double kFarBelow = 0.5;

}  // namespace

void AnalyseDeployedLoop(const SimConfig& config, const VerifyOptions& options, VerifyReport* rep) {
  const DeployedLoop d = DeployedLoopOf(config);
  rep->plant_differs = PlantDiffers(config);
  rep->sampled = config.simulation.mode == SimulationConfig::Mode::kSampled;
  const double limit = AppliedLimit(d);
  const bool saturating = std::isfinite(limit);
  const std::array<double, 2> rho = GainRatios(d), authority = TorqueAuthority(d);
  const double h = config.simulation.sample_time;

  for (int ch = 0; ch < 2; ++ch) {
    LoopMargin& m = ch == 0 ? rep->velocity : rep->angular;
    const size_t c = static_cast<size_t>(ch);
    m.gain_ratio = rho[c];
    m.torque_authority = authority[c];
    m.deployed_analytic = DeployedAnalyticMargin(d, ch, 0);
    if (!rep->plant_differs && !saturating) {  // the nominal loop: nothing to add
      m.deployed = m.numerical;
      m.deployed_failed_at = m.failed_at;
      m.deployed_capped = m.capped;
      continue;
    }
    m.deployed = kInf;
    m.deployed_failed_at = kInf;
    for (const int sign : {1, -1}) {
      const MarginResult r = DeployedNumericalMargin(d, ch, sign, options.margin_search);
      m.deployed_runs += r.runs;
      FoldSign(r, &m.deployed, &m.deployed_failed_at, &m.deployed_capped);
      if (r.undecided && !m.undecided) {
        m.undecided = true;
        rep->Fail(VerifyCheck::kMarginSearch,
                  std::string("the ") + kChannel[ch] +
                      "-loop margin search as deployed stopped: settling time beyond "
                      "the horizon at delta = " +
                      FormatShort(r.failed_at) +
                      " (the step budget of a run ran out); the margin shown is the "
                      "largest delta seen to settle");
      }
    }
  }

  ControlPeriod& cp = rep->control_period;
  if (options.compute_control_period || rep->sampled) {
    cp.computed = true;
    for (int ch = 0; ch < 2; ++ch) cp.dynamic[ch] = MaxDynamicPeriod(d, ch, h);
  }
  if (rep->sampled)
    for (int ch = 0; ch < 2; ++ch) {
      LoopMargin& m = ch == 0 ? rep->velocity : rep->angular;
      if (h >= cp.dynamic[ch].linear) {
        m.deployed = 0.0;
        m.deployed_failed_at = 0.0;
        m.deployed_capped = false;
      }
    }

  if (options.dv > 0 && options.dw > 0)
    rep->corners = CheckCorners(d, options.dv, options.dw, options.margin_search.loop);

  if (rep->plant_differs) rep->mismatch = EquivalentDisturbance(config);

  if (cp.computed && options.compute_tracking_margin) {
    cp.tracking_computed = true;
    cp.tolerance = TrackingTolerance(config, options);
    const double hint = std::min(cp.dynamic[0].linear, cp.dynamic[1].linear);
    cp.tracking =
        MaxTrackingPeriod(config, cp.tolerance, options.margin_search.relative_tolerance, hint);
  }

  // Notes that change what a PASS means.
  auto warn = [&](const std::string& s) {
    rep->warnings.push_back(s);
    rep->notes.push_back(s);
  };
  if (saturating) {
    std::string binds;
    for (int ch = 0; ch < 2; ++ch) {
      const LoopMargin& m = ch == 0 ? rep->velocity : rep->angular;
      if (authority[static_cast<size_t>(ch)] < rho[static_cast<size_t>(ch)] * m.analytic)
        binds += std::string(binds.empty() ? "" : " and ") + "the " + kChannel[ch] + " margin";
    }
    warn("torque limit " + FormatShort(limit) +
         " N m per wheel: the saturated wheels give at most " + FormatShort(authority[0]) +
         " m/s^2 and " + FormatShort(authority[1]) +
         " rad/s^2 (each channel alone; both at once share them)" +
         (binds.empty() ? "" : "; the limit, not the gains, sets " + binds) +
         ". margins.*.deployed include it");
  }
  if (rep->plant_differs) {
    const PlantParams p = ResolvedPlant(config);
    const std::array<double, 2> rb = ResidualFriction(d), rd = ResidualBias(d);
    const auto& pb = p.body.viscous_friction;
    const auto& mb = config.robot.viscous_friction;
    std::string text =
        "the plant differs from the controller's model (acceleration ratios rho_v = " +
        FormatShort(rho[0]) + ", rho_omega = " + FormatShort(rho[1]);
    if (pb[0] != 0 || pb[1] != 0 || mb[0] != 0 || mb[1] != 0)
      text += ", viscous friction " + FormatShort(pb[0]) + ", " + FormatShort(pb[1]) +
              " 1/s against the model's " + FormatShort(mb[0]) + ", " + FormatShort(mb[1]) +
              ": uncompensated " + FormatShort(rb[0]) + ", " + FormatShort(rb[1]);
    if (rd[0] != 0 || rd[1] != 0)
      text += ", uncompensated acceleration bias " + FormatShort(rd[0]) + ", " + FormatShort(rd[1]);
    text += "): margins.*.deployed include it";
    if (rep->mismatch.ok)
      text +=
          "; along the nominal run the mismatch and the friction act as a further disturbance "
          "of up to " +
          FormatShort(rep->mismatch.total[0]) + " m/s^2 and " +
          FormatShort(rep->mismatch.total[1]) +
          " rad/s^2 (reference-dependent, on top of the bound; (1 - rho) x_r' up to " +
          FormatShort(rep->mismatch.reference[0]) + ", " + FormatShort(rep->mismatch.reference[1]) +
          ", friction up to " + FormatShort(rep->mismatch.friction[0]) + ", " +
          FormatShort(rep->mismatch.friction[1]) + ")";
    warn(text);
    if (rb[0] < 0 || rb[1] < 0)
      warn(
          "the compensation of the model's friction, as the plant receives it (rho b^), "
          "exceeds the plant's friction (uncompensated friction b - rho b^ = " +
          FormatShort(rb[0]) + ", " + FormatShort(rb[1]) +
          " 1/s): the compensation pushes the robot instead of damping it; the margins leave "
          "friction out, so they do not cover this push, which grows with the speed (the "
          "simulation sees it)");
  }
  if (config.estimation.enabled)
    warn(std::string("the controller runs on its filters' estimates: the margins as deployed") +
         (options.dv > 0 && options.dw > 0 ? ", the corners" : "") +
         " and the control periods are of the loop on the true state, so the filters' lag, noise "
         "and switching are left out of them" +
         (options.dv > 0 && options.dw > 0
              ? " (tracking at the bound runs the loop with its filters)"
              : ""));
  if (rep->sampled && cp.computed)
    warn("sampled config (control period " + FormatShort(h) +
         " s): the dynamic loops with the torque held over a period are stable up to " +
         FormatShort(cp.dynamic[0].linear) + " s (velocity) and " +
         FormatShort(cp.dynamic[1].linear) +
         " s (angular); below that they keep the continuous margins, beyond it they have none. "
         "Lyapunov checks and the tracking margin use the continuous loop without filters");
}

void DeployedVerdict(const VerifyOptions& options, VerifyReport* rep) {
  // A corner is a reason of its own where each channel alone holds (else that channel's margin
  // already fails the verdict; the corners stay in the report).
  const bool channels_hold =
      options.dv < rep->velocity.deployed && options.dw < rep->angular.deployed;
  for (const CornerCheck& c : rep->corners)
    if (!c.holds && channels_hold)
      rep->Fail(
          VerifyCheck::kCorners,
          "corner " + c.name +
              " of the bound does not hold in the saturated dynamic loops although each channel "
              "alone does (both channels at once: the equilibrium needs " +
              FormatShort(100.0 * c.torque_share) + " % of the wheel torque limit)");
  const ControlPeriod& cp = rep->control_period;
  if (rep->sampled && cp.computed) {
    for (int ch = 0; ch < 2; ++ch)
      if (cp.dynamic[ch].period >= cp.dynamic[ch].linear)
        rep->Fail(VerifyCheck::kControlPeriod,
                  "control period " + FormatShort(cp.dynamic[ch].period) + " s reaches the " +
                      kChannel[ch] + " loop's largest stable period " +
                      FormatShort(cp.dynamic[ch].linear) + " s (held torque)");
    if (cp.tracking_computed && options.tracking_tolerance &&
        cp.dynamic[0].period > cp.tracking.max_period)
      rep->Fail(VerifyCheck::kTrackingPeriod,
                "control period " + FormatShort(cp.dynamic[0].period) +
                    " s is beyond the largest period " + FormatShort(cp.tracking.max_period) +
                    " s that keeps the position error within " + FormatShort(cp.tolerance) + " m");
  }
  const TrackingMargin& tm = rep->tracking;
  if (tm.computed && !tm.undisturbed_within_tolerance) {
    const std::string s = "the undisturbed loop already misses the tracking tolerance " +
                          FormatShort(tm.tolerance) +
                          " m over the last quarter of the run: a PASS of the dynamic loops does "
                          "not mean the robot tracks";
    rep->warnings.push_back(s);
    rep->notes.push_back(s);
  } else if (tm.computed) {
    for (int ch = 0; ch < 2; ++ch) {
      const LoopMargin& m = ch == 0 ? rep->velocity : rep->angular;
      const double t = ch == 0 ? tm.velocity : tm.angular;
      if (std::isfinite(m.deployed) && t < kFarBelow * m.deployed) {
        const std::string s =
            std::string("the ") + kChannel[ch] + " tracking margin " + FormatShort(t) + " " +
            kUnit[ch] + " is far below the dynamic loop's " + FormatShort(m.deployed) +
            ": the loop is lost well before the dynamic loop fails (the torque the kinematic "
            "loop's reaction needs comes on top of the disturbance's)";
        rep->warnings.push_back(s);
        rep->notes.push_back(s);
      }
    }
  }
}

void DeployedJson(const VerifyReport& r, nlohmann::json* j) {
  for (int ch = 0; ch < 2; ++ch) {
    const LoopMargin& m = ch == 0 ? r.velocity : r.angular;
    nlohmann::json& mj = (*j)["margins"][kChannel[ch]];
    mj["deployed"] = FiniteOrNull(m.deployed);
    mj["deployed_analytic"] = FiniteOrNull(m.deployed_analytic);
    mj["deployed_failed_at"] = FiniteOrNull(m.deployed_failed_at);
    mj["deployed_runs"] = m.deployed_runs;
    mj["deployed_search_capped"] = m.deployed_capped;
    mj["torque_authority"] = FiniteOrNull(m.torque_authority);
    mj["gain_ratio"] = m.gain_ratio;
  }
  (*j)["corners"] = nlohmann::json::array();
  for (const CornerCheck& c : r.corners)
    (*j)["corners"].push_back({{"corner", c.name},
                               {"delta", {c.delta[0], c.delta[1]}},
                               {"torque_share", c.torque_share},
                               {"predicted", c.predicted},
                               {"holds", c.holds}});
  const ControlPeriod& cp = r.control_period;
  if (cp.computed) {
    nlohmann::json dyn, detail;
    for (int ch = 0; ch < 2; ++ch) {
      const PeriodLimit& p = cp.dynamic[ch];
      dyn[kChannel[ch]] = FiniteOrNull(p.linear);
      detail[kChannel[ch]] = {{"spectral_radius_at_period", p.radius_at},
                              {"period", p.period},
                              {"confirmed_nonlinear", p.confirmed},
                              {"nonlinear_ratio_at_0.9", FiniteOrNull(p.ratio_below)},
                              {"nonlinear_ratio_at_1.1", FiniteOrNull(p.ratio_above)}};
    }
    nlohmann::json cj = {{"max_dynamic", dyn}, {"dynamic_detail", detail}};
    if (cp.tracking_computed) {
      cj["max_tracking"] = FiniteOrNull(cp.tracking.max_period);
      cj["tracking_detail"] = {{"failed_at", FiniteOrNull(cp.tracking.failed_at)},
                               {"bounded", cp.tracking.bounded},
                               {"tolerance", cp.tolerance},
                               {"runs", cp.tracking.runs}};
    } else {
      cj["max_tracking"] = nullptr;
    }
    (*j)["control_period"] = cj;
  } else {
    (*j)["control_period"] = nullptr;
  }
  if (r.plant_differs)
    (*j)["mismatch_equivalent_disturbance"] = {{"velocity", r.mismatch.total[0]},
                                               {"angular", r.mismatch.total[1]},
                                               {"reference_velocity", r.mismatch.reference[0]},
                                               {"reference_angular", r.mismatch.reference[1]},
                                               {"friction_velocity", r.mismatch.friction[0]},
                                               {"friction_angular", r.mismatch.friction[1]},
                                               {"nominal_run_ok", r.mismatch.ok}};
  else
    (*j)["mismatch_equivalent_disturbance"] = nullptr;
  (*j)["warnings"] = r.warnings;
}

void DeployedSummary(const VerifyReport& r, std::ostream& o) {
  o << "deployed dynamic-loop margins (plant, torque limit" << (r.sampled ? ", period" : "")
    << "; closed form / numerical; torque authority):\n";
  for (int ch = 0; ch < 2; ++ch) {
    const LoopMargin& m = ch == 0 ? r.velocity : r.angular;
    o << "  " << kChannel[ch] << " " << FormatShort(m.deployed_analytic) << " / "
      << (m.deployed_capped ? ">= " : "") << FormatShort(m.deployed) << " " << kUnit[ch]
      << "   authority " << FormatShort(m.torque_authority) << "   rho "
      << FormatShort(m.gain_ratio) << "\n";
  }
  if (!r.corners.empty()) {
    o << "corners of the bound (both channels at once, saturated dynamic loops):\n";
    for (const CornerCheck& c : r.corners)
      o << "  " << c.name << ": "
        << (std::isfinite(r.velocity.torque_authority)
                ? "wheel torque " + FormatShort(100.0 * c.torque_share) + " % of the limit, "
                : std::string("no torque limit, "))
        << (c.holds ? "holds" : "DOES NOT HOLD") << "\n";
  }
  const ControlPeriod& cp = r.control_period;
  if (cp.computed) {
    o << "control period: dynamic loops stable up to " << FormatShort(cp.dynamic[0].linear)
      << " s (velocity), " << FormatShort(cp.dynamic[1].linear) << " s (angular)";
    if (!cp.dynamic[0].confirmed || !cp.dynamic[1].confirmed)
      o << " (not confirmed on the nonlinear map)";
    if (cp.tracking_computed && cp.tracking.max_period > 0)
      o << "; tracking within " << FormatShort(cp.tolerance) << " m up to "
        << FormatShort(cp.tracking.max_period) << " s"
        << (cp.tracking.bounded ? "" : " (search cap)");
    else if (cp.tracking_computed)
      o << "; no period down to " << FormatShort(cp.tracking.failed_at) << " s tracks within "
        << FormatShort(cp.tolerance) << " m";
    o << "\n";
  }
}

}  // namespace biotrack::analysis
