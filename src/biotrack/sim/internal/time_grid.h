#pragma once
// The output grid and the restart points of a run, shared by the simulator and the tuner's
// sensitivity solver so both integrate over exactly the same segments and report on exactly the
// same times (the tuner's gradients are exact only for the simulator's grid).

#include <algorithm>
#include <cmath>
#include <vector>

#include "biotrack/config/config.h"
#include "biotrack/model/disturbance.h"
#include "biotrack/reference/reference.h"

namespace biotrack {

/// Output samples after t = 0: duration / sample_time (a whole number, checked by the loader).
inline long OutputCount(const SimulationConfig& s) {
  return static_cast<long>(std::llround(s.duration / s.sample_time));
}

/// The k-th output time of n; the last is exactly the duration.
inline double OutputTime(const SimulationConfig& s, long k, long n) {
  return k == n ? s.duration : static_cast<double>(k) * s.sample_time;
}

/// Sorted breakpoints of the reference and the disturbance inside (0, t_end), merged where
/// closer than 1e-12 t_end.
inline std::vector<double> MergedBreakpoints(const Reference& ref, const Disturbance& dist,
                                             double t_end) {
  std::vector<double> b = ref.Breakpoints(t_end);
  const std::vector<double> d = dist.Breakpoints(t_end);
  b.insert(b.end(), d.begin(), d.end());
  std::sort(b.begin(), b.end());
  std::vector<double> out;
  for (double x : b)
    if (x > 0.0 && x < t_end && (out.empty() || x - out.back() > 1e-12 * t_end)) out.push_back(x);
  return out;
}

}  // namespace biotrack
