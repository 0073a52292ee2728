#include "biotrack/deploy/check.h"

#include <algorithm>
#include <cmath>

#include "biotrack/config/config_io.h"
#include "biotrack/control/shunting.h"
#include "biotrack/core/error.h"

namespace biotrack {

DeploymentCheck CheckDeployment(const SimConfig& config, const std::array<double, 2>& bound) {
  for (int i = 0; i < 2; ++i)
    if (!std::isfinite(bound[i]) || bound[i] < 0)
      throw InputError("--disturbance-bound: delta" + std::to_string(i + 4) +
                       " must be a finite number >= 0, found " + FormatNumber(bound[i]));
  DeploymentCheck r;
  auto add = [&](std::string id, std::string expr, double lhs, double rhs) {
    r.conditions.push_back({std::move(id), std::move(expr), lhs, rhs, lhs > rhs});
  };
  auto positive = [&](const std::string& name, double x) {
    add("gain_positive." + name, name + " > 0", x, 0.0);
  };
  const KinematicConfig& k = config.controller.kinematic;
  const DynamicConfig& d = config.controller.dynamic;
  positive("k1", k.k1);
  positive("k2", k.k2);
  positive("k3", k.k3);
  if (k.law == KinematicLawType::kBioinspired) {
    for (const auto& [n, cfg] : {std::pair{"1", &k.neuron1}, std::pair{"2", &k.neuron2}}) {
      positive(std::string("A") + n, cfg->A);
      positive(std::string("B") + n, cfg->B);
      positive(std::string("D") + n, cfg->D);
    }
  }
  if (d.law == DynamicLawType::kBioinspiredSmc) {
    positive("k4", d.k4);
    positive("k5", d.k5);
    for (const auto& [n, cfg] : {std::pair{"4", &d.neuron4}, std::pair{"5", &d.neuron5}}) {
      positive(std::string("A") + n, cfg->A);
      positive(std::string("B") + n, cfg->B);
      positive(std::string("D") + n, cfg->D);
    }
    r.velocity_margin = BsmcMargin(d.k4, {d.neuron4.A, d.neuron4.B, d.neuron4.D});
    r.angular_margin = BsmcMargin(d.k5, {d.neuron5.A, d.neuron5.B, d.neuron5.D});
    add("bsmc_margin_velocity", "k4*min(B4,D4) > delta4", r.velocity_margin, bound[0]);
    add("bsmc_margin_angular", "k5*min(B5,D5) > delta5", r.angular_margin, bound[1]);
  } else {
    positive("C4", d.C4);
    positive("C5", d.C5);
    positive("phi4", d.phi4);
    positive("phi5", d.phi5);
    r.velocity_margin = d.C4;
    r.angular_margin = d.C5;
    add("smc_margin_velocity", "C4 > delta4", d.C4, bound[0]);
    add("smc_margin_angular", "C5 > delta5", d.C5, bound[1]);
  }
  positive("sample_time", config.simulation.sample_time);
  return r;
}

}  // namespace biotrack
