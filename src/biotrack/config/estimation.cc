#include "biotrack/config/estimation.h"

#include <cmath>
#include <string>

#include "biotrack/config/config.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/estimation/filter_factory.h"
#include "biotrack/estimation/process_model.h"

namespace biotrack {

namespace {

template <int N>
FilterParams<N> ParamsFromConfigT(const FilterConfig& f, const NoiseModelConfig& truth,
                                  const Eigen::Matrix<double, N, 1>& initial) {
  FilterParams<N> p;
  p.process_cov =
      CovScale(f.process_cov_scale) * (f.process_cov.size() ? f.process_cov : truth.process_cov);
  p.meas_cov = CovScale(f.meas_cov_scale) * (f.meas_cov.size() ? f.meas_cov : truth.meas_cov);
  p.initial_state = initial;
  p.initial_cov = f.initial_cov_scale * p.process_cov;
  if (f.fixed_boundary.empty()) {
    p.fixed_boundary = DefaultFixedBoundary<N>(p.process_cov, p.meas_cov, ResolvedSwitchC(f));
  } else {
    BIOTRACK_CHECK(f.fixed_boundary.size() == static_cast<size_t>(N));  // ValidateSimConfig
    for (int i = 0; i < N; ++i) p.fixed_boundary[i] = f.fixed_boundary[i];
  }
  // post_switch_c 0: the switch's boundary (switched_boundary 0 = fixed_boundary's).
  if (const double c_sw = ResolvedPostSwitchC(f); c_sw > 0)
    p.switched_boundary = InnovationSdBoundary<N>(p.process_cov, p.meas_cov, c_sw);
  p.ukf_alpha = f.ukf_alpha;
  p.ukf_beta = f.ukf_beta;
  p.ukf_kappa = f.ukf_kappa;
  p.velocity_input_cov = f.input_uncertainty == FilterConfig::InputUncertainty::kVelocityFilter;
  return p;
}

template <int N>
std::vector<ModelFault<N>> FaultsForT(const std::vector<FaultConfig>& faults,
                                      FaultConfig::Model model) {
  std::vector<ModelFault<N>> out;
  for (const FaultConfig& f : faults) {
    if (f.model != model || f.on_measurement()) continue;
    BIOTRACK_CHECK(f.factors.size() == static_cast<size_t>(N));  // ValidateSimConfig
    ModelFault<N> m;
    m.at = f.at;
    m.until = f.until;
    m.state_scale = f.kind == FaultConfig::Kind::kStateScale;
    for (int i = 0; i < N; ++i) m.factors[i] = f.factors[i];
    out.push_back(m);
  }
  return out;
}

FilterKind KindOf(FilterConfig::Type type) {
  using T = FilterConfig::Type;
  switch (type) {
    case T::kNone:
      return FilterKind::kNone;
    case T::kKf:
    case T::kEkf:
      return FilterKind::kKalman;
    case T::kSif:
    case T::kEsif:
      return FilterKind::kSlidingInnovation;
    case T::kAsif:
    case T::kAesif:
      return FilterKind::kAdaptiveSlidingInnovation;
    case T::kUkf:
      return FilterKind::kUnscented;
  }
  return FilterKind::kNone;
}

}  // namespace

FilterKind FilterKindOf(const FilterConfig& filter) { return KindOf(filter.type); }

FilterParams<2> VelocityFilterParams(const FilterConfig& filter, const NoiseModelConfig& truth,
                                     const Eigen::Vector2d& initial) {
  return ParamsFromConfigT<2>(filter, truth, initial);
}

FilterParams<3> PoseFilterParams(const FilterConfig& filter, const NoiseModelConfig& truth,
                                 const Eigen::Vector3d& initial) {
  return ParamsFromConfigT<3>(filter, truth, initial);
}

std::vector<ModelFault<2>> VelocityFaults(const std::vector<FaultConfig>& faults) {
  return FaultsForT<2>(faults, FaultConfig::Model::kVelocity);
}

std::vector<ModelFault<3>> PoseFaults(const std::vector<FaultConfig>& faults) {
  return FaultsForT<3>(faults, FaultConfig::Model::kPose);
}

std::unique_ptr<Filter<2>> MakeVelocityFilter(const FilterConfig& filter,
                                              const NoiseModelConfig& truth,
                                              const RobotParams& robot, double dt,
                                              const std::vector<FaultConfig>& faults,
                                              const Eigen::Vector2d& initial) {
  return MakeFilter(KindOf(filter.type), VelocityModel(robot, dt, VelocityFaults(faults)),
                    VelocityFilterParams(filter, truth, initial), "estimation.velocity_filter");
}

std::unique_ptr<Filter<3>> MakePoseFilter(const FilterConfig& filter, const NoiseModelConfig& truth,
                                          double dt, const std::vector<FaultConfig>& faults,
                                          const Eigen::Vector3d& initial) {
  return MakeFilter(KindOf(filter.type), PoseModel(dt, PoseFaults(faults)),
                    PoseFilterParams(filter, truth, initial), "estimation.pose_filter");
}

}  // namespace biotrack
