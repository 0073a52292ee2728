#include "biotrack/deploy/check.h"

#include <cmath>

#include "biotrack/config/build.h"
#include "biotrack/config/config_io.h"
#include "biotrack/control/shunting.h"
#include "biotrack/core/error.h"
#include "biotrack/runtime/parameter_table.h"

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
  // Every gain the configured laws use, from the one parameter table (runtime/parameter_table.h).
  const runtime::ControllerParams params = ControllerParamsFromConfig(config, nullptr);
  for (const runtime::ParameterEntry& e : runtime::ParameterTable(params))
    if (e.info->gain_slot >= 0) positive(e.info->symbol, *e.value);
  const DynamicConfig& d = config.controller.dynamic;
  if (d.law == DynamicLawType::kBioinspiredSmc) {
    r.velocity_margin = BsmcMargin(params.gains.dynamic.k4, params.gains.dynamic.neuron4);
    r.angular_margin = BsmcMargin(params.gains.dynamic.k5, params.gains.dynamic.neuron5);
    add("bsmc_margin_velocity", "k4*min(B4,D4) > delta4", r.velocity_margin, bound[0]);
    add("bsmc_margin_angular", "k5*min(B5,D5) > delta5", r.angular_margin, bound[1]);
  } else {
    r.velocity_margin = d.C4;
    r.angular_margin = d.C5;
    add("smc_margin_velocity", "C4 > delta4", d.C4, bound[0]);
    add("smc_margin_angular", "C5 > delta5", d.C5, bound[1]);
  }
  positive("sample_time", config.simulation.sample_time);
  return r;
}

}  // namespace biotrack
