#pragma once
// One filter of estimation/filters.h by kind, on a process model (estimation/process_model.h).
// The kinds are the config's filter types with the velocity and pose names merged: a KF on the
// velocity model is the EKF on the pose model (kf / ekf), likewise sif / esif and asif / aesif.

#include <charconv>
#include <memory>
#include <string>

#include "biotrack/core/error.h"
#include "biotrack/estimation/filters.h"

namespace biotrack {

enum class FilterKind {
  kNone,
  kKalman,
  kSlidingInnovation,
  kAdaptiveSlidingInnovation,
  kUnscented
};

/// Empty when `p` suits a filter of `kind`, else the message (naming `key`) why not: the
/// UKF's sigma points need alpha^2 (n + kappa) > 0.
template <int N>
std::string FilterParamsProblem(FilterKind kind, const FilterParams<N>& p, const std::string& key) {
  if (kind != FilterKind::kUnscented) return "";
  const double spread = p.ukf_alpha * p.ukf_alpha * (N + p.ukf_kappa);
  if (spread > 1e-12) return "";
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof buf, spread).ptr;
  std::string text(buf, end);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // a float look, as elsewhere
  return key + ": alpha^2 (n + kappa) = " + text + " (n = " + std::to_string(N) +
         "): must be > 0 for the sigma points to spread; raise kappa";
}

/// The filter of `kind` (null for kNone). Throws InputError (naming `key`) for parameters
/// FilterParamsProblem refuses.
template <class Model>
std::unique_ptr<Filter<Model::kDim>> MakeFilter(FilterKind kind, Model model,
                                                const FilterParams<Model::kDim>& p,
                                                const std::string& key) {
  const std::string problem = FilterParamsProblem<Model::kDim>(kind, p, key);
  if (!problem.empty()) throw InputError(problem);
  switch (kind) {
    case FilterKind::kNone:
      return nullptr;
    case FilterKind::kKalman:
      return std::make_unique<ExtendedKalmanFilter<Model>>(std::move(model), p);
    case FilterKind::kSlidingInnovation:
      return std::make_unique<SlidingInnovationFilter<Model>>(std::move(model), p);
    case FilterKind::kAdaptiveSlidingInnovation:
      return std::make_unique<AdaptiveSlidingInnovationFilter<Model>>(std::move(model), p);
    case FilterKind::kUnscented:
      return std::make_unique<UnscentedKalmanFilter<Model>>(std::move(model), p);
  }
  return nullptr;
}

}  // namespace biotrack
