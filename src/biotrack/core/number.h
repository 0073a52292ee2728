#pragma once
// The one reader of numbers in text (configs, tuning problems, campaigns, deployment files, the
// Python module): YAML 1.2's core schema floats, as every YAML file a user writes means them.
//   [-+]? decimal (from_chars' general format: 12, 1.5, 1e-3, .5)
//   [-+]? (.inf | .Inf | .INF), and the bare inf / infinity std::from_chars also reads
//   .nan | .NaN | .NAN (and the bare nan)
// A decimal beyond the double range reads as +-inf, one below it as +-0 (as strtod does).

#include <string_view>

namespace biotrack {

/// true and *out set when s is a number as above; false (*out untouched) otherwise.
bool ParseNumber(std::string_view s, double* out);

}  // namespace biotrack
