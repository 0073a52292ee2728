#pragma once
// `biotrack fit-noise`, one definition for the command and the Python module: which robot the
// velocity model is (the config's plant, with its friction and bias: the robot the log was
// recorded on; the config beside the log when none is given), and the fit with its refusals: a
// solver that fails (NumericalError), a log that does not determine a variance (InputError,
// tuning/noise_fit.h NoiseFitUnidentified) and a velocity model that misses the log's dynamics
// (InputError, VelocityModelMisses), so that no fit with a missing standard error, or whose
// noise absorbs unmodelled friction, is ever written as converged.

#include <string>

#include "biotrack/config/config.h"
#include "biotrack/tuning/noise_fit.h"

namespace biotrack::workflows {

/// DIR/config.resolved.yaml for a log in DIR (what `simulate` writes beside velocity_log.csv),
/// or "" when there is none.
std::string ConfigBesideLog(const std::string& log_path);

/// The robot a log of `config` was recorded on: its plant (`plant:` where set, else `robot:`),
/// friction and bias included, plus a constant acceleration-level `disturbance:` (a drift the log
/// has too).
RobotParams LoggedRobot(const SimConfig& config);

/// One line naming the robot of the velocity model and where it came from.
std::string LoggedRobotLine(const RobotParams& robot, const std::string& source);

/// The message when a velocity fit has no config: `where` names the option (--config, config=).
std::string NoRobotForVelocityFit(const std::string& log_path, const std::string& where);

/// The log-likelihood gain beyond which the velocity model is refused as missing the log's
/// dynamics: freeing mass, inertia, friction and bias adds 6 parameters (3 per channel), so a
/// correct model gains chi-square(6) / 2, mean 3; P(chi-square(6) > 2 x 20 = 40) = 4.6e-7.
inline constexpr double kModelMissLogLikelihood = 20.0;

/// For a diagonal velocity fit: empty when the model (the config's robot) explains the log as
/// well as fit-model's (mass, inertia, friction, bias free) to within kModelMissLogLikelihood,
/// else a message with both likelihoods and fit-model's numbers. Empty too when the log does not
/// identify fit-model's model.
std::string VelocityModelMisses(const NoiseLog& log, const NoiseFitOptions& options,
                                const NoiseFitResult& result);

/// FitNoise, refusing a fit that did not converge (NumericalError), that leaves a variance
/// undetermined, or whose velocity model misses the log's dynamics (InputError).
NoiseFitResult RunNoiseFit(const NoiseLog& log, const NoiseFitOptions& options);

}  // namespace biotrack::workflows
