#pragma once
// Building the immutable model objects of a run from its config.

#include <memory>
#include <string>
#include <vector>

#include "biotrack/config/config.h"
#include "biotrack/model/disturbance.h"
#include "biotrack/reference/reference.h"
#include "biotrack/runtime/controller.h"

namespace biotrack {

/// The reference a config describes; a CSV reference is read here (InputError if bad). With
/// horizon > 0 a CSV reference must cover the run's times [0, horizon]: it is not extrapolated
/// (a spline continued past its last row runs off wherever its last slope points).
std::unique_ptr<Reference> BuildReference(const ReferenceConfig& config,
                                          const std::string& base_dir, double horizon = 0);

/// The files a config reads (a CSV reference), resolved against its base folder.
std::vector<std::string> InputFiles(const SimConfig& config);
/// One line "input_file_fnv1a HASH" (of the content) per file the config reads: what a run's
/// identity (a campaign's or a tuning problem's hash) adds to the config text, so that two configs
/// of the same text reading different data never pass for one. InputError for an unreadable file.
std::string InputFilesDigest(const SimConfig& config);

/// A warning when the run lasts longer than a waypoint path ("" otherwise): with `end: stop`
/// the reference rests on the last point from then on; with `end: continue` it drives on.
std::string PathEndWarning(const SimConfig& config);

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
