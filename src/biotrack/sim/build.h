#pragma once
// Building the immutable model objects of a run from its config.

#include <memory>
#include <string>

#include "biotrack/config/config.h"
#include "biotrack/reference/reference.h"
#include "biotrack/sim/disturbance.h"

namespace biotrack {

/// The reference a config describes; a CSV reference is read here (InputError if bad).
std::unique_ptr<Reference> BuildReference(const ReferenceConfig& config,
                                          const std::string& base_dir);

/// A warning when the run lasts longer than a waypoint path ("" otherwise): with `end: stop`
/// the reference rests on the last point from then on; with `end: continue` it drives on.
std::string PathEndWarning(const SimConfig& config);

/// The disturbance a config describes (noise seeded from the config seed).
Disturbance BuildDisturbance(const SimConfig& config);

}  // namespace biotrack
