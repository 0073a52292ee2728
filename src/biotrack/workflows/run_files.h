#pragma once
// The files of a run directory (the README): trajectory.csv, summary.json,
// config.resolved.yaml, and the noise logs of a sampled run with estimation.

#include <string>

#include <nlohmann/json.hpp>

#include "biotrack/config/config.h"
#include "biotrack/sim/simulator.h"

namespace biotrack {

std::string TrajectoryCsv(const Trajectory& trajectory);
nlohmann::json MetricsJson(const Metrics& m);
/// {ise, iae, final_error}: summary.json's metrics_perceived (with estimation).
nlohmann::json ErrorMetricsJson(const ErrorMetrics& m);
/// summary.json: status, end_time, metrics (the true errors), solver, message when not ok; with
/// estimation also rmse, filter_switches and metrics_perceived (the controller's errors).
nlohmann::json SummaryJson(const SimulationResult& result);
/// velocity_log.csv (t,tau_l,tau_r,v_meas,omega_meas) and pose_log.csv
/// (t,v,omega,x_meas,y_meas,theta_meas) in the format of the README. The pose log's
/// v, omega are the velocity estimates the pose model takes as inputs.
std::string VelocityLogCsv(const Trajectory& trajectory);
std::string PoseLogCsv(const Trajectory& trajectory);

/// Writes all of a simulate run's files into `dir`.
void WriteRunDirectory(const std::string& dir, const SimConfig& config,
                       const SimulationResult& result);

}  // namespace biotrack
