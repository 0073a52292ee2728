#pragma once
// The estimation seam of the sampled loop (docs/theory.md 6, steps 1-3): once per sample the loop
// hands the estimator the noisy measurement and the torque held over the last sample, and the
// controller then uses the estimate. The filters of docs/theory.md 5 (estimation/filters.h)
// implement it, combined in the order of docs/theory.md 6:
//
//   1. velocity filter: predict q_k from q_{k-1} with tau_{k-1} (the torque held over
//      [t_{k-1}, t_k]), update with z_q,k;
//   2. pose filter: predict p_k from p_{k-1} with (v_hat, omega_hat) of sample k-1 (the
//      forward-Euler step of docs/theory.md 5.6 uses the velocity over [t_{k-1}, t_k], and these
//      are exactly the inputs pose_log.csv records), update with z_p,k.
//
// Initialisation at k = 0: the filters start at t_{-1} from the initial state with
// P = initial_cov_scale * W, and sample 0 runs the same predict-then-update as every other
// sample, with tau_{-1} = 0 and (v_hat, omega_hat)_{-1} = 0 (zero inputs, as the noise logs
// record them). Without a fault active at t = 0 the prediction keeps the initial state and
// gives P^- = P0 + W.
//
// A filter of type none passes its part of the measurement through.

#include <memory>
#include <vector>

#include "biotrack/estimation/filters.h"
#include "biotrack/model/robot.h"

namespace biotrack {

struct SimConfig;
struct FilterConfig;
struct FaultConfig;
struct NoiseModelConfig;

/// A measured or estimated state: body velocities and pose.
struct StateVector {
  double v = 0, omega = 0, x = 0, y = 0, theta = 0;
};

struct EstimatorStatus {
  bool velocity_switched = false;  ///< ASIF on its fixed boundary this sample
  bool pose_switched = false;      ///< AESIF on its fixed boundary this sample
};

class StateEstimator {
 public:
  virtual ~StateEstimator() = default;
  /// Called at t_k with z_k and the torque applied over [t_{k-1}, t_k] (zero at k = 0).
  virtual StateVector Update(double t, const StateVector& z, const WheelTorques<double>& tau_prev,
                             EstimatorStatus* status) = 0;
};

/// The estimator the config's `estimation` block asks for (filter type none passes the
/// measurement through). `initial` is the initial state the filters start from. Throws
/// InputError for a filter setting the config loader cannot check (the UKF's spread).
std::unique_ptr<StateEstimator> MakeStateEstimator(const SimConfig& config,
                                                   const StateVector& initial);

/// The velocity filter of `filter` (null for type none): W, N from the filter's process_cov /
/// meas_cov or else from `truth`, P0 = initial_cov_scale W, the robot's Gamma, the velocity
/// faults of `faults`.
std::unique_ptr<Filter<2>> MakeVelocityFilter(const FilterConfig& filter,
                                              const NoiseModelConfig& truth,
                                              const RobotParams& robot, double dt,
                                              const std::vector<FaultConfig>& faults,
                                              const Eigen::Vector2d& initial);

/// The pose filter of `filter` (null for type none), likewise with the pose faults.
std::unique_ptr<Filter<3>> MakePoseFilter(const FilterConfig& filter, const NoiseModelConfig& truth,
                                          double dt, const std::vector<FaultConfig>& faults,
                                          const Eigen::Vector3d& initial);

}  // namespace biotrack
