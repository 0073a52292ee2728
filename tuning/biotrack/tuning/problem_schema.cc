#include "biotrack/tuning/problem_schema.h"

namespace biotrack::tuning {

namespace {
SchemaEntry E(const char* key, const char* type, const char* def, const char* range,
              const char* unit, const char* meaning, const char* symbol = "") {
  SchemaEntry e;
  e.key = key;
  e.type = type;
  e.default_value = def;
  e.range = range;
  e.unit = unit;
  e.meaning = meaning;
  e.symbol = symbol;
  return e;
}
}  // namespace

const std::vector<SchemaEntry>& TuningProblemSchema() {
  static const std::vector<SchemaEntry> table = {
      E("base", "path", "(required)", "a simulation config", "",
        "the config whose gains are searched (relative to the problem file)"),
      E("scenarios", "list of maps", "[{name: base}]", "", "",
        "the runs every candidate is scored on; empty = the base config alone"),
      E("scenarios[].name", "string", "(required)", "letters, digits, _ - .; unique", "",
        "names the scenario and its file scenarios/NAME.yaml"),
      E("scenarios[].config", "path", "base", "a simulation config", "",
        "the scenario's config (relative to the problem file) instead of base"),
      E("scenarios[].set", "map {dotted.key: value}", "{}", "config keys", "",
        "overrides on the scenario's config; a key may name a whole subtree"),
      E("scenarios[].noise_seeds", "whole number", "the problem's", "1 .. 1000", "",
        "noise realisations of this scenario (its own noise_seeds)"),
      E("parameters", "map {key: [lower, upper] or {range: [lower, upper], scale}}", "(required)",
        "1 to 29 parameters; 0 < lower < upper", "",
        "the gains and filter parameters searched and their box; gain keys: "
        "controller.kinematic.k1..k3, neuron1/2 A B D, controller.dynamic.k4, k5, neuron4/5 A B "
        "D, C4, C5, phi4, phi5; filter keys (sampled loop with estimation): "
        "estimation.velocity_filter / pose_filter .process_cov_scale, .meas_cov_scale, "
        ".switch_c, .post_switch_c",
        "k_i, A_i, B_i, D_i"),
      E("parameters.KEY.range", "[number, number]", "(required in the map form)",
        "0 < lower < upper", "", "the search range"),
      E("parameters.KEY.scale", "linear | log", "log for *_cov_scale, else linear", "", "",
        "search in x or in log x (for a range that spans decades)"),
      E("noise_seeds", "whole number", "1", "1 .. 1000", "",
        "K: every candidate runs each scenario (and sample) on K noise realisations, the same "
        "for every candidate (common random numbers): seed 0 is the config's own, the others "
        "derived from it; the scenario's cost is their mean and every constraint holds on each"),
      E("rescore_seeds", "whole number", "8", "0 .. 1000", "",
        "fresh seeds (none of them a tuning seed) the result is re-scored on after tuning, "
        "reported beside the tuning seeds' score (noisy problems; 0: no re-score)"),
      E("tie", "map {gain key: parameter key}", "{}", "", "",
        "gains set equal to a parameter (e.g. keep D = B)"),
      E("objective", "map", "(required)", "at least one weight > 0", "",
        "the cost: sum over scenarios of weight x value"),
      E("objective.ise", "map {e1, e2, e3}", "{}", "", "", "ISE weights"),
      E("objective.ise.e1", "number", "0", "0 .. 1e100", "1/(m^2 s)",
        "weight of the integral of e1^2 (trapezoid rule on the output grid)", "e1"),
      E("objective.ise.e2", "number", "0", "0 .. 1e100", "1/(m^2 s)", "weight of the ISE of e2",
        "e2"),
      E("objective.ise.e3", "number", "0", "0 .. 1e100", "1/(rad^2 s)", "weight of the ISE of e3",
        "e3"),
      E("objective.iae", "map {e1, e2, e3}", "{}", "", "", "IAE weights"),
      E("objective.iae.e1", "number", "0", "0 .. 1e100", "1/(m s)",
        "weight of the integral of |e1|", "e1"),
      E("objective.iae.e2", "number", "0", "0 .. 1e100", "1/(m s)", "weight of the IAE of e2",
        "e2"),
      E("objective.iae.e3", "number", "0", "0 .. 1e100", "1/(rad s)", "weight of the IAE of e3",
        "e3"),
      E("objective.torque_total_variation", "number", "0", "0 .. 1e100", "1/(N m)",
        "weight of the summed |tau(t_k+1) - tau(t_k)| of both wheels"),
      E("objective.control_energy", "number", "0", "0 .. 1e100", "1/(N^2 m^2 s)",
        "weight of the integral of tau_l^2 + tau_r^2"),
      E("objective.saturation_fraction", "number", "0", "0 .. 1e100", "",
        "weight of the share of the run with a wheel at its torque limit"),
      E("objective.normalize", "true | false", "false", "", "",
        "divide each term by its value at the base gains"),
      E("constraints", "map", "{}", "", "", "hard constraints, on every scenario (and sample)"),
      E("constraints.max_linear_velocity", "number", ".inf", "> 0 or .inf", "m/s",
        "bound on |v_r| and |v|"),
      E("constraints.max_angular_velocity", "number", ".inf", "> 0 or .inf", "rad/s",
        "bound on |w_r| and |w|"),
      E("constraints.max_torque", "number", ".inf", "> 0 or .inf", "N m",
        "bound on the commanded |tau_l| and |tau_r| (the torque law's demand, before saturation)"),
      E("constraints.max_saturation_fraction", "number", "(none)", "0 .. 1", "",
        "bound on the share of the run with a wheel at its torque limit"),
      E("constraints.disturbance_bound", "[number, number]", "(none)", "each >= 0",
        "m/s^2, rad/s^2",
        "the disturbance bound the dynamic-loop margins k4 min(B4, D4) > delta4 and k5 min(B5, "
        "D5) > delta5 must exceed",
        "delta4, delta5"),
      E("constraints.conditions", "list of expressions", "[]", "muparser expressions", "",
        "extra conditions over the gains (k1, A1, B4, ...) and delta4, delta5, e.g. \"k5*B5 > "
        "1.2*delta5\""),
      E("optimizer", "map", "{}", "", "", "the search"),
      E("optimizer.algorithm", "auto or an NLopt name", "auto", "e.g. LD_SLSQP, GN_ISRES", "",
        "auto: GN_ISRES on global_fraction of the budget, then LD_SLSQP from the best and the "
        "base, then a polish"),
      E("optimizer.max_evaluations", "whole number", "3000", "1 .. 1e6", "", "evaluation budget"),
      E("optimizer.max_time", "number", ".inf", "> 0 or .inf", "s", "wall-time budget"),
      E("optimizer.seed", "whole number", "1", "0 .. 9e15", "", "seed of the global phase"),
      E("optimizer.global_fraction", "number", "0.4", "0 .. 1", "",
        "auto: share of the budget for the global phase"),
      E("optimizer.smooth_max_sharpness", "number", "200", ">= 10", "",
        "sharpness of the log-sum-exp maxima in the constraints"),
      E("verification", "map", "{}", "", "",
        "what the tuned result must pass: verify's checks at the disturbance bound (0, 0 without "
        "one), on by default; tune ends by verifying its result"),
      E("verification.skip", "list of names", "[]",
        "deployed_margins, corners, control_period, tracking, steady_tracking, lyapunov", "",
        "checks turned off: neither constrained nor in tune's verdict (verify still runs them)"),
      E("verification.period_safety_factor", "number", "1.5", ">= 1", "",
        "every scenario's control period h (sample_time; a continuous scenario deploys sampled "
        "at it) must satisfy factor * h < max_dynamic, the "
        "dynamic loops' largest stable period A / (rho k max(B, D)) (SMC: 2 phi / (rho C))"),
      E("verification.steady_tracking_share", "number", "0.5", "0 .. 1", "",
        "with a disturbance bound: the search holds the closed-form steady position error under "
        "each corner of the bound within this share of each scenario's "
        "verification.tracking_tolerance (constraint steady_tracking, feasible within the whole "
        "tolerance); the simulation of the final phase decides"),
      E("campaign", "map", "(none)", "", "",
        "robust tuning: score every scenario on K sampled configs"),
      E("campaign.samples", "whole number", "(required)", "1 .. 10000", "", "K"),
      E("campaign.statistic", "mean | quantile", "mean", "", "",
        "the statistic of the K costs that is minimized"),
      E("campaign.quantile", "number", "(required with quantile)", "0 .. 1", "",
        "the level q of statistic: quantile (1 = the worst sample)"),
      E("campaign.vary", "map {dotted.key: distribution}", "(required)", "", "",
        "as a config's campaign block (uniform, normal, choice)"),
  };
  return table;
}

std::vector<std::string> ProblemKeysUnder(const std::string& path) {
  std::vector<std::string> keys;
  const std::string prefix = path.empty() ? "" : path + ".";
  for (const SchemaEntry& e : TuningProblemSchema()) {
    if (e.key.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = e.key.substr(prefix.size());
    if (!rest.empty() && rest.find('.') == std::string::npos &&
        (rest.find("[]") == std::string::npos))
      keys.push_back(rest);
  }
  return keys;
}

}  // namespace biotrack::tuning
