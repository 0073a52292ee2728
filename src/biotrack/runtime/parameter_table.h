#pragma once
// Every number of a ControllerParams by its deployment name, with its unit and range: what a
// ROS 2 node iterates to declare each parameter (all doubles) and check it before it
// constructs the controller (which validates them again). Entries point into the params they
// were made from (a controller's own: Controller::params()); only the entries the configured laws
// and filters use are listed.

#include <limits>
#include <string>
#include <vector>

#include "biotrack/runtime/controller.h"

namespace biotrack::runtime {

struct ParameterEntry {
  std::string name;  ///< e.g. "controller.dynamic.k4"
  const double* value = nullptr;
  std::string unit;
  double min = 0;  ///< lower bound, open unless min_inclusive
  bool min_inclusive = false;
  double max = std::numeric_limits<double>::infinity();  ///< upper bound (inclusive)
};

std::vector<ParameterEntry> ParameterTable(const ControllerParams& params);

/// Empty when every entry lies in its range, else the first violation as "NAME = VALUE: must
/// be ...".
std::string CheckParameterTable(const std::vector<ParameterEntry>& table);

}  // namespace biotrack::runtime
