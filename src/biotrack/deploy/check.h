#pragma once
// The stability conditions `biotrack export --check` re-runs on a deployment file (interfaces
// section 7, docs/theory.md 4.3).
//
// This is the analytic core of the verifier, kept small on purpose:
//   every gain > 0 (k1..k3, the neurons' A, B, D, and k4, k5 or C, phi of the dynamic law);
//   BSMC: k4 min(B4, D4) > delta4 and k5 min(B5, D5) > delta5 (the reachability condition of
//         the corrected V2, also necessary for a constant disturbance: at the equilibrium
//         k4 s4 = -Delta_v with |s4| < min(B4, D4));
//   SMC:  C4 > delta4 and C5 > delta5 (the boundary-layer equilibrium e4 = phi4 Delta_v / C4
//         exists only for |Delta_v| < C4).
// Seam: `biotrack export --check` calls CheckDeployment only; when the analysis library's
// Verify(config, options) is available, the command can call it instead on the same SimConfig
// (see app/cmd_export.cc, RunCheck).

#include <array>
#include <string>
#include <vector>

#include "biotrack/config/config.h"

namespace biotrack {

struct DeploymentCondition {
  std::string id;          ///< e.g. "bsmc_margin_velocity", "gain_positive.k1"
  std::string expression;  ///< e.g. "k4*min(B4,D4) > delta4"
  double lhs = 0.0;
  double rhs = 0.0;
  bool holds = false;
};

struct DeploymentCheck {
  std::vector<DeploymentCondition> conditions;
  /// The analytic margins of the dynamic loop [m/s^2, rad/s^2]: k*min(B, D) or C.
  double velocity_margin = 0.0;
  double angular_margin = 0.0;
  bool pass() const {
    for (const auto& c : conditions)
      if (!c.holds) return false;
    return true;
  }
};

/// `disturbance_bound` = (delta4, delta5) >= 0, the bound on |Delta_v| [m/s^2], |Delta_w|
/// [rad/s^2]. Throws InputError for a negative or non-finite bound.
DeploymentCheck CheckDeployment(const SimConfig& config,
                                const std::array<double, 2>& disturbance_bound);

}  // namespace biotrack
