#include "biotrack/tuning/report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <ceres/version.h>
#include <muParserDef.h>
#include <sundials/sundials_config.h>
#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>

#include "biotrack/config/config_io.h"
#include "biotrack/config/provenance.h"
#include "biotrack/core/version.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/tuning/internal/gains.h"

namespace biotrack::tuning {

namespace {
using nlohmann::json;

// Non-finite numbers (a failed run's penalty is finite, but be safe) as null in JSON.
json Num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json ConstraintsJson(const Evaluation& e) {
  json j = json::object();
  for (const ConstraintValue& c : e.constraints) j[c.name] = Num(c.value);
  return j;
}

std::string Fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}
}  // namespace

std::map<std::string, std::string> LibraryVersions() {
  int a = 0, b = 0, c = 0;
  nlopt::version(a, b, c);
  std::string mu = mu::ParserVersion;
  mu = mu.substr(0, mu.find(' '));
  return {
      {"nlopt", std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c)},
      {"sundials", SUNDIALS_VERSION},
      {"ceres", CERES_VERSION_STRING},
      {"muparser", mu},
      {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                    "." + std::to_string(EIGEN_MINOR_VERSION)}};
}

std::string TunedYaml(const TuningProblem& p, const TuneResult& r) {
  SimConfig c = TunedConfig(p, r.x_best);
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "tool" << YAML::Value << "biotrack tune";
  out << YAML::Key << "version" << YAML::Value << kVersion;
  out << YAML::Key << "git_revision" << YAML::Value << kGitRevision;
  out << YAML::Key << "problem" << YAML::Value << p.file;
  out << YAML::Key << "problem_hash" << YAML::Value << p.hash;
  out << YAML::Key << "seed" << YAML::Value << p.optimizer.seed;
  out << YAML::Key << "algorithm" << YAML::Value << p.optimizer.algorithm;
  out << YAML::Key << "libraries" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : LibraryVersions()) out << YAML::Key << k << YAML::Value << v;
  out << YAML::EndMap;
  out << YAML::Key << "initial_cost" << YAML::Value << FormatNumber(r.initial.cost);
  out << YAML::Key << "final_cost" << YAML::Value << FormatNumber(r.final.cost);
  out << YAML::Key << "evaluations" << YAML::Value << r.evaluations;
  if (r.rescored) {
    // The cost's spread over the tuning seeds and its re-score on fresh ones (tuning.json has
    // the per-seed costs).
    const SeedSpread a = SpreadOf(r.final), b = SpreadOf(r.rescore);
    out << YAML::Key << "noise_seeds" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "tuning_cost" << YAML::Value << FormatNumber(a.cost);
    out << YAML::Key << "tuning_standard_error" << YAML::Value
        << FormatNumber(TuningStandardError(a, b));
    out << YAML::Key << "fresh_seeds" << YAML::Value << p.rescore_seeds;
    out << YAML::Key << "fresh_cost" << YAML::Value << FormatNumber(b.cost);
    out << YAML::Key << "fresh_standard_error" << YAML::Value << FormatNumber(b.standard_error);
    out << YAML::Key << "agree" << YAML::Value << SeedsAgree(a, b);
    out << YAML::EndMap;
  }
  out << YAML::Key << "feasible" << YAML::Value << r.Feasible();
  // What the final phase verified it against: `export --check` repeats it with these numbers.
  if (r.verification.run) {
    out << YAML::Key << provenance::kVerification << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "verdict" << YAML::Value << (r.verification.pass ? "pass" : "fail");
    out << YAML::Key << "scope" << YAML::Value << analysis::ScopeName(r.verification.scope);
    out << YAML::Key << provenance::kTrackingTolerance << YAML::Value
        << FormatNumber(c.verification.tracking_tolerance);
    out << YAML::Key << provenance::kDuration << YAML::Value << FormatNumber(c.simulation.duration);
    if (!r.verification.skipped.empty()) {
      out << YAML::Key << "skipped" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (const std::string& k : r.verification.skipped) out << k;
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  // The bound the margins were tuned against: `export --check` holds a deployment to it.
  if (p.constraints.has_disturbance_bound)
    out << YAML::Key << provenance::kDisturbanceBound << YAML::Value << YAML::Flow << YAML::BeginSeq
        << FormatNumber(p.constraints.disturbance_bound[0])
        << FormatNumber(p.constraints.disturbance_bound[1]) << YAML::EndSeq;
  out << YAML::Key << provenance::kConstraints << YAML::Value << YAML::BeginMap;
  for (const ConstraintValue& cv : r.final.constraints) {
    out << YAML::Key << cv.name << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "value" << YAML::Value << FormatNumber(cv.value);
    out << YAML::Key << provenance::kConstraintLimit << YAML::Value << FormatNumber(cv.limit);
    out << YAML::Key << "rule" << YAML::Value << (cv.upper ? "value <= limit" : "value > limit");
    out << YAML::Key << "satisfied" << YAML::Value << cv.satisfied();
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "scenarios" << YAML::Value << YAML::BeginSeq;
  for (size_t s = 0; s < p.scenarios.size() && s < r.final.scenarios.size(); ++s) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << p.scenarios[s].name;
    out << YAML::Key << "status" << YAML::Value << RunStatusName(r.final.scenarios[s].status);
    out << YAML::Key << "cost" << YAML::Value << FormatNumber(r.final.scenarios[s].cost);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  c.provenance_yaml = out.c_str();
  return "# Tuned by `biotrack tune " + p.file + "`; `biotrack simulate` runs it.\n" +
         SimConfigToYaml(c);
}

std::string ScenarioYaml(const TuningProblem& p, const TuneResult& r, size_t s) {
  SimConfig c = p.scenarios[s].config;
  ApplyParameters(p, r.x_best, &c);
  ValidateSimConfig(&c, p.file);
  return "# Scenario '" + p.scenarios[s].name + "' of " + p.file + " with the tuned gains.\n" +
         SimConfigToYaml(c);
}

std::string TuningJson(const TuningProblem& p, const TuneResult& r) {
  return ToJson(p, r).dump(2) + "\n";
}

json ToJson(const TuningProblem& p, const TuneResult& r) {
  json j;
  j["problem"] = p.file;
  j["problem_hash"] = p.hash;
  j["seed"] = p.optimizer.seed;
  j["algorithm"] = p.optimizer.algorithm;
  j["initial_cost"] = Num(r.initial.cost);
  j["final_cost"] = Num(r.final.cost);
  j["evaluations"] = r.evaluations;
  j["gradient_evaluations"] = r.gradient_evaluations;
  j["cached_evaluations"] = r.cached_evaluations;
  j["elapsed_seconds"] = r.seconds;
  j["stop_reason"] = TuningStopName(r.stop);
  j["phases"] = r.phases;
  if (p.robust.enabled) {
    // Robust tuning: the statistic over the K samples of each scenario (docs/config.md).
    json c = {{"samples", p.robust.samples}, {"statistic", p.robust.StatisticName()}};
    if (p.robust.statistic == RobustSettings::Statistic::kQuantile)
      c["quantile"] = p.robust.quantile;
    c["vary"] = VariedColumns(p.robust.spec);
    j["campaign"] = c;
  }
  bool noisy = false;
  for (const Scenario& sc : p.scenarios) noisy = noisy || Noisy(sc);
  if (noisy) {
    // The noise seeds: the result's spread over the tuning seeds and, re-scored, fresh ones.
    auto spread = [&](const Evaluation& e, double standard_error) {
      const SeedSpread sp = SpreadOf(e);
      json sc = json::array();
      for (size_t s = 0; s < sp.scenarios.size() && s < p.scenarios.size(); ++s) {
        const SeedSpread::Scenario& x = sp.scenarios[s];
        json costs = json::array();
        for (double c : x.costs) costs.push_back(Num(c));
        sc.push_back({{"name", p.scenarios[s].name},
                      {"seeds", x.costs.size()},
                      {"costs", costs},
                      {"mean", Num(x.mean)},
                      {"sd", Num(x.sd)},
                      {"standard_error", Num(x.standard_error)}});
      }
      return json{{"cost", Num(sp.cost)},
                  {"sd", Num(sp.sd)},
                  {"standard_error", Num(standard_error)},
                  {"scenarios", sc}};
    };
    // With one tuning seed its standard error is the fresh seeds' estimate (TuningStandardError).
    const SeedSpread tuning = SpreadOf(r.final);
    json ns = {
        {"tuning", spread(r.final, r.rescored ? TuningStandardError(tuning, SpreadOf(r.rescore))
                                              : tuning.standard_error)}};
    if (r.rescored) {
      ns["fresh"] = spread(r.rescore, SpreadOf(r.rescore).standard_error);
      const bool agree = SeedsAgree(SpreadOf(r.final), SpreadOf(r.rescore));
      ns["agree"] = agree;
      ns["agreement_rule"] = "|tuning cost - fresh cost| <= " + FormatNumber(kSeedAgreement) +
                             " sqrt(se_tuning^2 + se_fresh^2)";
      if (!agree)
        ns["note"] =
            "the result scores differently on fresh seeds than on its tuning seeds: the search "
            "may have fit the tuning seeds' noise; raise noise_seeds";
    }
    j["noise_seeds"] = ns;
  }
  j["feasible"] = r.Feasible();
  j["constraints_feasible"] = r.final.feasible;
  j["initial_feasible"] = r.initial.feasible;
  j["verification"] = ToJson(r.verification);
  json cs = json::object();
  for (size_t i = 0; i < r.final.constraints.size(); ++i) {
    const ConstraintValue& c = r.final.constraints[i];
    json e = {{"value", Num(c.value)},
              {"limit", Num(c.limit)},
              {"rule", c.upper ? "value <= limit" : "value > limit"},
              {"satisfied", c.satisfied()},
              {"smooth_value", Num(c.smooth)}};
    if (i < r.initial.constraints.size()) e["initial"] = Num(r.initial.constraints[i].value);
    cs[c.name] = e;
  }
  j["constraints"] = cs;
  json ps = json::object();
  for (size_t k = 0; k < p.parameters.size(); ++k) {
    const Parameter& q = p.parameters[k];
    json tied = json::array();
    for (int t : q.tied_slots) tied.push_back(GainKey(t));
    ps[q.key] = {{"initial", r.x_initial[k]},
                 {"final", r.x_best.empty() ? json(nullptr) : json(r.x_best[k])},
                 {"lower", q.lower},
                 {"upper", q.upper},
                 {"tied", tied},
                 {"on_bound", nullptr}};
  }
  if (!r.x_best.empty())
    for (const BoundHit& h : ParametersOnBounds(p, r.x_best))
      ps[p.parameters[h.index].key]["on_bound"] = h.upper ? "upper" : "lower";
  j["parameters"] = ps;
  json sc = json::array();
  for (size_t s = 0; s < p.scenarios.size(); ++s) {
    json e = {{"name", p.scenarios[s].name}};
    if (s < r.initial.scenarios.size())
      e["initial"] = {{"status", RunStatusName(r.initial.scenarios[s].status)},
                      {"cost", Num(r.initial.scenarios[s].cost)}};
    if (s < r.final.scenarios.size()) {
      e["final"] = {{"status", RunStatusName(r.final.scenarios[s].status)},
                    {"cost", Num(r.final.scenarios[s].cost)},
                    {"message", r.final.scenarios[s].message}};
      if (!r.final.scenarios[s].sample_costs.empty()) {
        json sc_k = json::array();
        for (double v : r.final.scenarios[s].sample_costs) sc_k.push_back(Num(v));
        e["final"]["sample_costs"] = sc_k;
      }
    }
    sc.push_back(e);
  }
  j["scenarios"] = sc;
  j["libraries"] = LibraryVersions();
  return j;
}

std::string HistoryCsv(const TuningProblem& p, const TuneResult& r) {
  std::ostringstream o;
  o << "evaluation,phase,gradient,cached,cost,feasible,smooth_feasible,max_violation";
  for (const Parameter& q : p.parameters) o << "," << q.key;
  if (!r.history.empty())
    for (const ConstraintValue& c : r.history.front().evaluation.constraints)
      o << ",\"" << c.name << "\"";
  o << "\n";
  long i = 0;
  for (const HistoryEntry& h : r.history) {
    const Evaluation& e = h.evaluation;
    o << i++ << "," << h.phase << "," << (e.has_gradient ? 1 : 0) << "," << (h.cached ? 1 : 0)
      << "," << FormatNumber(e.cost) << "," << (e.feasible ? 1 : 0) << ","
      << (e.smooth_feasible ? 1 : 0) << "," << FormatNumber(e.max_violation);
    for (double x : e.x) o << "," << FormatNumber(x);
    for (const ConstraintValue& c : e.constraints) o << "," << FormatNumber(c.value);
    o << "\n";
  }
  return o.str();
}

std::string SummaryTable(const TuningProblem& p, const TuneResult& r) {
  std::ostringstream o;
  char line[256];
  auto row = [&](const std::string& name, const std::string& a, const std::string& b) {
    std::snprintf(line, sizeof line, "  %-44s %14s %14s\n", name.c_str(), a.c_str(), b.c_str());
    o << line;
  };
  row("", "base", "tuned");
  for (size_t k = 0; k < p.parameters.size(); ++k) {
    std::string name = p.parameters[k].key;
    if (!p.parameters[k].tied_slots.empty()) name += " (=D)";
    row(name, Fmt(r.x_initial[k]), r.x_best.empty() ? "-" : Fmt(r.x_best[k]));
  }
  row("cost", Fmt(r.initial.cost), Fmt(r.final.cost));
  for (size_t i = 0; i < r.final.constraints.size(); ++i) {
    const ConstraintValue& c = r.final.constraints[i];
    std::string name = c.name + (c.upper ? " <= " : " > ") + Fmt(c.limit);
    if (name.size() > 44) name = name.substr(0, 41) + "...";
    const ConstraintValue* ci =
        i < r.initial.constraints.size() ? &r.initial.constraints[i] : nullptr;
    auto cell = [](const ConstraintValue& v) {
      return Fmt(v.value) + (v.satisfied() ? "  " : " !");
    };
    row(name, ci ? cell(*ci) : "-", cell(c));
  }
  row("verdict", r.initial.feasible ? "feasible" : "infeasible",
      r.Feasible() ? "feasible" : (r.final.feasible ? "unverified" : "infeasible"));
  o << "  (disturbance_margin4/5 are the margins as deployed: plant, torque authority"
    << (HasPeriodConstraints(p) ? "; control_period4/5 = max stable period / control period" : "")
    << ")\n";
  o << FormatVerdict(r.verification);
  return o.str();
}

void WriteTuneFiles(const std::string& dir, const TuningProblem& p, const TuneResult& r) {
  WriteFileAtomically(dir + "/tuned.yaml", TunedYaml(p, r));
  WriteFileAtomically(dir + "/tuning.json", TuningJson(p, r));
  WriteFileAtomically(dir + "/history.csv", HistoryCsv(p, r));
  if (r.verification.config_verified)
    WriteFileAtomically(dir + "/verify.json",
                        analysis::ToJson(r.verification.report).dump(2) + "\n");
  for (size_t s = 0; s < p.scenarios.size(); ++s)
    WriteFileAtomically(dir + "/scenarios/" + p.scenarios[s].name + ".yaml", ScenarioYaml(p, r, s));
}

std::vector<BoundHit> ParametersOnBounds(const TuningProblem& p, const std::vector<double>& x) {
  std::vector<BoundHit> hits;
  for (size_t k = 0; k < p.parameters.size() && k < x.size(); ++k) {
    // Within the tolerance of a bound in the unit box (in log x for a log-scale parameter).
    const double u = ToUnit(p.parameters[k], x[k]);
    if (u >= 1 - kOnBoundTolerance)
      hits.push_back({k, true});
    else if (u <= kOnBoundTolerance)
      hits.push_back({k, false});
  }
  return hits;
}

std::string BoundReport(const TuningProblem& p, const std::vector<double>& x) {
  const std::vector<BoundHit> hits = ParametersOnBounds(p, x);
  if (hits.empty()) return "";
  std::ostringstream o;
  o << hits.size() << " of " << p.parameters.size()
    << " parameters ended on a bound of the search box: the optimum may lie outside it.\n";
  for (const BoundHit& h : hits) {
    const Parameter& q = p.parameters[h.index];
    const double width = q.upper - q.lower;
    // A log-scale range widens by a decade, a linear one by its width (half below: it stays > 0).
    const double lo =
        h.upper ? q.lower
                : (q.log_scale ? q.lower / 10 : std::max(q.lower / 2, q.lower - width / 2));
    const double hi = h.upper ? (q.log_scale ? q.upper * 10 : q.upper + width) : q.upper;
    o << "  " << q.key << " = " << Fmt(x[h.index]) << " is on its " << (h.upper ? "upper" : "lower")
      << " bound " << Fmt(h.upper ? q.upper : q.lower) << ": widen parameters." << q.key
      << " (e.g. to [" << Fmt(lo) << ", " << Fmt(hi) << "]) and tune again\n";
  }
  return o.str();
}

std::string EvaluationJson(const TuningProblem& p, const Evaluation& e) {
  return ToJson(p, e).dump();
}

json ToJson(const TuningProblem& p, const Evaluation& e) {
  json j;
  j["cost"] = Num(e.cost);
  j["constraints"] = ConstraintsJson(e);
  j["feasible"] = e.feasible;
  json lim = json::object();
  for (const ConstraintValue& c : e.constraints) lim[c.name] = Num(c.limit);
  j["limits"] = lim;
  if (e.has_gradient) {
    json g = json::object();
    for (size_t k = 0; k < p.parameters.size(); ++k) g[p.parameters[k].key] = Num(e.gradient[k]);
    j["gradient"] = g;
  }
  json sc = json::array();
  for (size_t s = 0; s < p.scenarios.size() && s < e.scenarios.size(); ++s) {
    json o = {{"name", p.scenarios[s].name},
              {"status", RunStatusName(e.scenarios[s].status)},
              {"cost", Num(e.scenarios[s].cost)}};
    if (!e.scenarios[s].sample_costs.empty()) {  // robust tuning: each sample's cost
      json k = json::array();
      for (double v : e.scenarios[s].sample_costs) k.push_back(Num(v));
      o["sample_costs"] = k;
    }
    sc.push_back(o);
  }
  j["scenarios"] = sc;
  if (p.robust.enabled)
    j["campaign"] = {{"samples", p.robust.samples}, {"statistic", p.robust.StatisticName()}};
  return j;
}

}  // namespace biotrack::tuning
