#pragma once
// The estimation seam of the sampled loop (spec 6, steps 1-3): once per sample the loop hands
// the estimator the noisy measurement and the torque held over the last sample, and the
// controller then uses the estimate. The filters of spec section 5 implement it.

#include <memory>

#include "biotrack/model/robot.h"

namespace biotrack {

struct SimConfig;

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
/// measurement through). `initial` is the initial state the filters start from.
std::unique_ptr<StateEstimator> MakeStateEstimator(const SimConfig& config,
                                                   const StateVector& initial);

}  // namespace biotrack
