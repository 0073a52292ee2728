#include "biotrack/workflows/fit_noise.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "biotrack/core/error.h"
#include "biotrack/tuning/model_fit.h"

namespace biotrack::workflows {

std::string ConfigBesideLog(const std::string& log_path) {
  const std::filesystem::path beside =
      std::filesystem::path(log_path).parent_path() / "config.resolved.yaml";
  std::error_code ec;
  return std::filesystem::is_regular_file(beside, ec) ? beside.string() : "";
}

RobotParams LoggedRobot(const SimConfig& config) {
  RobotParams r = ResolvedPlant(config).body;
  if (config.disturbance.type == DisturbanceParams::Type::kConstant &&
      config.disturbance.level == DisturbanceParams::Level::kAcceleration)
    for (int i = 0; i < 2; ++i) r.accel_bias[i] += config.disturbance.value[i];
  return r;
}

std::string LoggedRobotLine(const RobotParams& r, const std::string& source) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "robot (velocity model) from %s: mass %g kg, inertia %g kg m^2, half_track %g m, "
                "wheel_radius %g m, viscous_friction [%g, %g] 1/s, accel_bias [%g, %g]",
                source.c_str(), r.mass, r.inertia, r.half_track, r.wheel_radius,
                r.viscous_friction[0], r.viscous_friction[1], r.accel_bias[0], r.accel_bias[1]);
  return buf;
}

std::string NoRobotForVelocityFit(const std::string& log_path, const std::string& where) {
  return where +
         ": the velocity model needs the robot the log was recorded on (mass, inertia, "
         "half_track and wheel_radius give its input matrix; viscous_friction and accel_bias "
         "its drift), and " +
         log_path +
         " has no config.resolved.yaml beside it (a `simulate` run directory has one); expected " +
         where + " (a simulation config, or a file holding just its robot: block), found none";
}

std::string VelocityModelMisses(const NoiseLog& log, const NoiseFitOptions& options,
                                const NoiseFitResult& r) {
  if (log.model != NoiseModel::kVelocity || r.full || !std::isfinite(r.log_likelihood)) return "";
  ModelFitOptions mo;
  mo.robot = options.robot;
  for (int i = 0; i < 2; ++i) {
    mo.process_cov[i] = r.process_cov(i, i);
    mo.meas_cov[i] = r.meas_cov(i, i);
  }
  mo.source = "the log";
  mo.input_delay = 0;  // the noise fit's pairing: compare like for like
  ModelFitResult m;
  try {
    m = FitModel(log, mo);
  } catch (const std::exception&) {
    return "";  // the log does not identify the plant: nothing to compare with
  }
  if (!m.converged || !m.channel_identified[0] || !m.channel_identified[1] ||
      !(m.log_likelihood - r.log_likelihood > kModelMissLogLikelihood))
    return "";
  char buf[2048];
  std::snprintf(
      buf, sizeof buf,
      "fit-noise: the velocity model misses dynamics the log has: with the robot's mass, "
      "inertia, friction and bias also free (what `biotrack fit-model` fits) the log's "
      "log-likelihood is %.1f higher (%.1f against %.1f; a correct model gains about 3, and "
      "more than %g happens by chance with probability below 5e-7), at mass %.4g kg, inertia "
      "%.4g kg m^2, viscous_friction [%.3g, %.3g] 1/s, accel_bias [%.3g, %.3g] against the "
      "config's %.4g, %.4g, [%.3g, %.3g], [%.3g, %.3g]. The noise this model would fit "
      "absorbs the missing dynamics; run `biotrack fit-model` on the log and make its robot: "
      "block the robot of --config (fit-noise reads plant: where it is set, else robot:). "
      "Nothing was written",
      m.log_likelihood - r.log_likelihood, m.log_likelihood, r.log_likelihood,
      kModelMissLogLikelihood, m.robot.mass, m.robot.inertia, m.friction[0], m.friction[1],
      m.bias[0], m.bias[1], options.robot.mass, options.robot.inertia,
      options.robot.viscous_friction[0], options.robot.viscous_friction[1],
      options.robot.accel_bias[0], options.robot.accel_bias[1]);
  return buf;
}

NoiseFitResult RunNoiseFit(const NoiseLog& log, const NoiseFitOptions& options) {
  NoiseFitResult r = FitNoise(log, options);
  if (!r.converged)
    throw NumericalError("fit-noise: the " + std::string(NoiseFitMethodName(options.method)) +
                         " fit did not converge: " + r.message);
  const std::string unidentified = NoiseFitUnidentified(r);
  if (!unidentified.empty()) throw InputError(unidentified);
  const std::string misses = VelocityModelMisses(log, options, r);
  if (!misses.empty()) throw InputError(misses);
  return r;
}

}  // namespace biotrack::workflows
