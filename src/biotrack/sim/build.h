#pragma once
// Building the immutable model objects of a run from its config.

#include <memory>

#include "biotrack/config/config.h"
#include "biotrack/reference/reference.h"
#include "biotrack/sim/disturbance.h"

namespace biotrack {

/// The reference a config describes; a CSV reference is read here (InputError if bad).
std::unique_ptr<Reference> BuildReference(const ReferenceConfig& config,
                                          const std::string& base_dir);

/// The disturbance a config describes (noise seeded from the config seed).
Disturbance BuildDisturbance(const SimConfig& config);

}  // namespace biotrack
