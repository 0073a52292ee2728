#pragma once
// The keys of a tuning problem file: the table LoadTuningProblem checks every map against
// (problem.cc asks ProblemKeysUnder for the keys it accepts) and `biotrack schema` prints.

#include <string>
#include <vector>

#include "biotrack/config/schema.h"

namespace biotrack::tuning {

/// Every key of a tuning problem, with type, default, range and meaning.
const std::vector<SchemaEntry>& TuningProblemSchema();

/// The keys accepted directly under `path` ("" = the top level, "scenarios[]", "objective.ise",
/// ...), in table order.
std::vector<std::string> ProblemKeysUnder(const std::string& path);

}  // namespace biotrack::tuning
