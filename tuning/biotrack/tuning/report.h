#pragma once
// The files `biotrack tune --out DIR` writes (docs/config.md) and its final table.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "biotrack/tuning/tuner.h"

namespace biotrack::tuning {

/// Versions of the numerical libraries, e.g. {"nlopt": "2.7.1", "sundials": "6.4.1", ...}.
std::map<std::string, std::string> LibraryVersions();

/// tuned.yaml: the base config with the tuned gains and a `provenance:` block.
std::string TunedYaml(const TuningProblem& p, const TuneResult& r);
/// The tuned config of scenario s (its own config and `set`, the tuned gains), which
/// `biotrack simulate` runs to that scenario's tuned metrics.
std::string ScenarioYaml(const TuningProblem& p, const TuneResult& r, size_t s);
/// tuning.json's object: "initial_cost", "final_cost", "evaluations", "constraints",
/// parameters, ... (what Python's tune returns); TuningJson is its text as the file holds it.
nlohmann::json ToJson(const TuningProblem& p, const TuneResult& r);
std::string TuningJson(const TuningProblem& p, const TuneResult& r);
/// history.csv: one row per evaluation.
std::string HistoryCsv(const TuningProblem& p, const TuneResult& r);
/// Base gains against tuned gains: cost, maxima, margins, verdict.
std::string SummaryTable(const TuningProblem& p, const TuneResult& r);
/// Writes DIR/tuned.yaml, DIR/tuning.json, DIR/history.csv and DIR/scenarios/NAME.yaml.
void WriteTuneFiles(const std::string& dir, const TuningProblem& p, const TuneResult& r);
/// A parameter of the tuned point on a face of the search box.
struct BoundHit {
  size_t index;  ///< into p.parameters
  bool upper;    ///< on the upper bound (else the lower)
};
/// Relative closeness (of the box width) that counts as "on the bound": an optimizer stops
/// within its own tolerance of an active bound, far closer than 1e-4 of the width.
inline constexpr double kOnBoundTolerance = 1e-4;
/// The parameters of x on their bounds.
std::vector<BoundHit> ParametersOnBounds(const TuningProblem& p, const std::vector<double>& x);
/// One line per parameter on a bound, suggesting a wider box ("" if none).
std::string BoundReport(const TuningProblem& p, const std::vector<double>& x);
/// The JSON object of `biotrack evaluate` (what Python's evaluate returns); EvaluationJson is
/// the line the command prints.
nlohmann::json ToJson(const TuningProblem& p, const Evaluation& e);
std::string EvaluationJson(const TuningProblem& p, const Evaluation& e);

}  // namespace biotrack::tuning
