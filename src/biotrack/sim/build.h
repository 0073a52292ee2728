#pragma once
// Building the immutable model objects of a run from its config.

#include <memory>

#include "biotrack/config/config.h"
#include "biotrack/reference/reference.h"
#include "biotrack/runtime/controller.h"
#include "biotrack/sim/disturbance.h"

namespace biotrack {

/// The reference a config describes; a CSV reference is read here (InputError if bad).
std::unique_ptr<Reference> BuildReference(const ReferenceConfig& config,
                                          const std::string& base_dir);

/// The disturbance a config describes (noise seeded from the config seed).
Disturbance BuildDisturbance(const SimConfig& config);

/// The per-sample controller a config describes: the controller's model of the robot
/// (`robot`), laws and gains, the control period, the reference derivative, and with an
/// `estimation` block its two filters, starting from the initial state.
runtime::ControllerParams ControllerParamsFromConfig(const SimConfig& config,
                                                     std::shared_ptr<const Reference> reference);

/// The config's model faults, which only a simulation applies to the filters.
runtime::FilterFaults FilterFaultsFromConfig(const SimConfig& config);

}  // namespace biotrack
