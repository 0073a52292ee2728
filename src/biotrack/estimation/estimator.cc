#include "biotrack/estimation/estimator.h"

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
  p.process_cov = f.process_cov.size() ? f.process_cov : truth.process_cov;
  p.meas_cov = f.meas_cov.size() ? f.meas_cov : truth.meas_cov;
  p.initial_state = initial;
  p.initial_cov = f.initial_cov_scale * p.process_cov;
  if (f.fixed_boundary.empty()) {
    p.fixed_boundary = DefaultFixedBoundary<N>(p.process_cov, p.meas_cov, f.switch_c);
  } else {
    BIOTRACK_CHECK(f.fixed_boundary.size() == static_cast<size_t>(N));  // ValidateSimConfig
    for (int i = 0; i < N; ++i) p.fixed_boundary[i] = f.fixed_boundary[i];
  }
  p.ukf_alpha = f.ukf_alpha;
  p.ukf_beta = f.ukf_beta;
  p.ukf_kappa = f.ukf_kappa;
  return p;
}

template <int N>
std::vector<ModelFault<N>> FaultsForT(const std::vector<FaultConfig>& faults,
                                      FaultConfig::Model model) {
  std::vector<ModelFault<N>> out;
  for (const FaultConfig& f : faults) {
    if (f.model != model) continue;
    BIOTRACK_CHECK(f.factors.size() == static_cast<size_t>(N));  // ValidateSimConfig
    ModelFault<N> m;
    m.at = f.at;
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

class FilterEstimator final : public StateEstimator {
 public:
  FilterEstimator(std::unique_ptr<Filter<2>> velocity, std::unique_ptr<Filter<3>> pose)
      : velocity_(std::move(velocity)), pose_(std::move(pose)) {}

  StateVector Update(double t, const StateVector& z, const WheelTorques<double>& tau_prev,
                     EstimatorStatus* status) override {
    Eigen::Vector2d q(z.v, z.omega);
    if (velocity_) {
      velocity_->Predict(Eigen::Vector2d(tau_prev.left, tau_prev.right), t);
      velocity_->Update(q);
      q = velocity_->state();
      if (status) status->velocity_switched = velocity_->switched();
    }
    Eigen::Vector3d p(z.x, z.y, z.theta);
    if (pose_) {
      pose_->Predict(q_prev_, t);
      pose_->Update(p);
      p = pose_->state();
      if (status) status->pose_switched = pose_->switched();
    }
    q_prev_ = q;
    return {q[0], q[1], p[0], p[1], p[2]};
  }

 private:
  std::unique_ptr<Filter<2>> velocity_;
  std::unique_ptr<Filter<3>> pose_;
  Eigen::Vector2d q_prev_ = Eigen::Vector2d::Zero();  ///< (v_hat, omega_hat) of sample k-1
};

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

std::unique_ptr<StateEstimator> MakeStateEstimator(const SimConfig& config,
                                                   const StateVector& initial) {
  const double dt = config.simulation.sample_time;
  return std::make_unique<FilterEstimator>(
      MakeVelocityFilter(config.estimation.velocity_filter, config.noise.velocity, config.robot, dt,
                         config.faults, Eigen::Vector2d(initial.v, initial.omega)),
      MakePoseFilter(config.estimation.pose_filter, config.noise.pose, dt, config.faults,
                     Eigen::Vector3d(initial.x, initial.y, initial.theta)));
}

}  // namespace biotrack
