#pragma once
// The filters of the sampled loop built from a config (docs/theory.md 6, steps 1-3). The runtime
// controller (runtime/controller.h) runs them once per sample, in the order of docs/theory.md 6:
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

#include "biotrack/estimation/filter_factory.h"
#include "biotrack/estimation/filters.h"
#include "biotrack/estimation/process_model.h"
#include "biotrack/model/robot.h"

namespace biotrack {

struct SimConfig;
struct FilterConfig;
struct FaultConfig;
struct NoiseModelConfig;

/// The pieces the filter factories below combine, for callers that build the filters
/// themselves (the runtime controller): the kind of a configured filter, its parameters (W, N
/// from the filter's process_cov / meas_cov or else from `truth`, P0 = initial_cov_scale W,
/// delta_fix from switch_c unless given) and the faults of each model.
FilterKind FilterKindOf(const FilterConfig& filter);
FilterParams<2> VelocityFilterParams(const FilterConfig& filter, const NoiseModelConfig& truth,
                                     const Eigen::Vector2d& initial);
FilterParams<3> PoseFilterParams(const FilterConfig& filter, const NoiseModelConfig& truth,
                                 const Eigen::Vector3d& initial);
std::vector<ModelFault<2>> VelocityFaults(const std::vector<FaultConfig>& faults);
std::vector<ModelFault<3>> PoseFaults(const std::vector<FaultConfig>& faults);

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
