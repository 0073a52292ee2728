#pragma once
// Deployment export (the README): the parts of a simulation config a robot needs
// (robot, controller gains and switches, the control period, the estimation block) written as
// a ROS 2 parameter file, a JSON document or a C++17 header of constexpr structs, and read
// back from any of the three.
//
// All three formats carry one parameter tree:
//   robot.{mass, inertia, half_track, wheel_radius, torque_limit}
//   controller.kinematic.{law, k1, k2, k3, neuron1.{A,B,D}, neuron2.{A,B,D}, neuron2_input,
//                         ramp_time_constant}
//   controller.dynamic.{law, k4, k5, neuron4.{A,B,D}, neuron5.{A,B,D}, C4, C5, phi4, phi5}
//   controller.measurement_range.{position, heading, speed, turn_rate, acceleration,
//                                 angular_acceleration}  (optional, each key: its default)
//   sample_time
//   reference_derivative                      (analytic | backward_difference)
//   reference.{type, ...}                     (the config's reference: what the runtime's Step
//                                              follows; waypoints as a flat x0, y0, x1, ... list,
//                                              a CSV file by its absolute path)
//   initial_state.{x, y, theta, v, omega}     (where the filters start)
//   estimation.{velocity_filter, pose_filter}.{type, process_cov, meas_cov, ...}  (if present)
//   provenance.{export.{tool_version, git_revision, source}, <a tuned config's provenance>}
// Values are only bool, 64-bit int, double, string or a list of one of those (what rcl's
// parameter parser accepts); a full covariance matrix is a row-major list of dim*dim numbers,
// a diagonal one the list of its dim diagonal entries. Doubles are always written with a float
// look ("5.0", "1.0e-08") and round-trip exactly.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "biotrack/config/config.h"

namespace biotrack {

/// One node of the parameter tree.
struct ParamValue {
  enum class Type {
    kBool,
    kInteger,
    kDouble,
    kString,
    kBoolList,
    kIntegerList,
    kDoubleList,
    kStringList,
    kGroup
  };
  Type type = Type::kGroup;
  bool b = false;
  std::int64_t i = 0;
  double d = 0.0;
  std::string s;
  std::vector<bool> bools;
  std::vector<std::int64_t> integers;
  std::vector<double> doubles;
  std::vector<std::string> strings;
  struct Entry;
  std::vector<Entry> children;  ///< kGroup, in writing order

  /// The child named `key`, or nullptr.
  const ParamValue* Find(const std::string& key) const;
};
struct ParamValue::Entry {
  std::string key;
  ParamValue value;
};

enum class ExportFormat { kRos2, kJson, kHeader };

struct ExportOptions {
  ExportFormat format = ExportFormat::kRos2;
  std::string node = "biotrack_controller";  ///< ROS node name; the header's namespace
  std::string ros_namespace;                 ///< optional level above the node (ros2)
  /// Refused by Validate: biotrack ships no Nav2 plugin class, so it writes no plugin block.
  bool nav2 = false;
  std::string nav2_plugin = "FollowPath";
  std::string source;  ///< the config's path, for provenance
  /// Empty when valid; otherwise a message naming the field, the value and the rule.
  std::string Validate() const;
};

/// The plugin type files written by biotrack 0.1's `--template nav2` named (no such class
/// exists); kept only so that the reader still finds the gains in such a file.
inline constexpr const char* kNav2PluginType = "biotrack_nav2::BioinspiredController";

/// The parameter tree of a config (see the file comment).
ParamValue DeploymentParameters(const SimConfig& config, const ExportOptions& options);

/// The deployment file's text.
std::string ExportConfig(const SimConfig& config, const ExportOptions& options);

/// ".yaml", ".json" or ".h".
std::string ExportExtension(ExportFormat format);
/// "ros2", "json" or "header".
const char* ExportFormatName(ExportFormat format);
/// The format of ExportFormatName's word; InputError naming `what` (the option) otherwise.
ExportFormat ParseExportFormat(const std::string& name, const std::string& what);

/// What a deployment file holds, and which format it was in.
struct DeploymentFile {
  ExportFormat format = ExportFormat::kRos2;
  std::string node;
  std::string ros_namespace;
  bool nav2 = false;
  ParamValue parameters;  ///< the tree of the file comment
  std::string file;       ///< the path (or name) it was read from, for messages
};

/// Reads a deployment file of any of the three formats (detected from its content).
/// InputError naming the file, the key and what was expected on anything else.
DeploymentFile ReadDeploymentFile(const std::string& path);
DeploymentFile ParseDeployment(const std::string& text, const std::string& file);

/// `base` with the deployment's robot, controller, sample_time, estimation and provenance put
/// in place, validated like a config file. The parts a deployment does not carry (reference,
/// initial state, duration, noise, faults) come from `base`. The values go through the config
/// reader (the deployment's tree as a YAML tree in base's, no text in between), so a deployment
/// is checked by the code and messages that check a config, not by a second reader.
SimConfig ApplyDeployment(const SimConfig& base, const DeploymentFile& deployment);

/// What a deployment file's provenance records for `export --check` (its layout:
/// config/provenance.h). Each part is nullopt when absent or not a usable value (a bound not two
/// finite numbers >= 0, a tolerance or duration not a finite number > 0, a scale not one > 0).
struct RecordedProvenance {
  /// provenance.disturbance_bound, else the limits of the disturbance_margin4/5 constraints.
  std::optional<std::array<double, 2>> disturbance_bound;
  /// provenance.verification: the final phase's tracking tolerance [m] and run length [s].
  std::optional<double> tracking_tolerance, duration;
  /// provenance.biotrack_export.filter_cov_scales: the scales export multiplied into a tuned
  /// filter's covariances (an absent one is 1).
  struct CovScales {
    double process = 1, meas = 1;
  };
  std::optional<CovScales> velocity_filter_scales, pose_filter_scales;
};
RecordedProvenance ReadRecordedProvenance(const DeploymentFile& deployment);

}  // namespace biotrack
