#pragma once
// The deployed parameters, defined once: every number of a ControllerParams by its deployment
// name, with the paper's symbol, its unit, what it means and the range it must lie in. The
// controller's validation, the C ABI's parameter table (what a ROS 2 node iterates to declare
// and check each parameter), the exporters' comments, the config reference (`biotrack schema`)
// and the tuner's gain parameters all read this one table.

#include <limits>
#include <string>
#include <vector>

#include "biotrack/runtime/controller.h"

namespace biotrack::runtime {

/// Which controllers use a parameter.
enum class ParameterUse { kAlways, kBioinspiredKinematic, kBioinspiredSmc, kSmc };

/// What the table says about one parameter.
struct ParameterInfo {
  const char* key;      ///< e.g. "controller.dynamic.k4"
  const char* symbol;   ///< the paper's, e.g. "k4"
  const char* unit;     ///< e.g. "1/s"
  const char* meaning;  ///< one line
  double min;           ///< lower bound, open unless min_inclusive
  bool min_inclusive;
  bool inf_allowed;  ///< +inf is a value (robot.torque_limit: none); otherwise finite
  ParameterUse use;
  int gain_slot;  ///< 0..kNumGainSlots-1 for the 21 gains (the tuner's order), else -1
  /// 2 for a list parameter (robot.viscous_friction: [b_v, b_w]), whose entries the C ABI's
  /// table lists as NAME[0] and NAME[1]; else 1.
  int size = 1;
};

inline constexpr int kNumGainSlots = 21;

/// Every deployed parameter, in the order the C ABI lists them.
const std::vector<ParameterInfo>& DeployedParameters();
/// The entry of `key` (nullptr when it is none of them).
const ParameterInfo* FindParameter(const std::string& key);
/// The entry of gain slot `slot` (0 <= slot < kNumGainSlots).
const ParameterInfo& GainParameter(int slot);
/// "meaning [unit]" (or the meaning alone without a unit).
std::string Describe(const ParameterInfo& p);

/// The field of gain slot `slot` in anything shaped like the gains (ControllerGains<T>, the
/// config's ControllerConfig): .kinematic.{k1, k2, k3, neuron1, neuron2},
/// .dynamic.{k4, k5, neuron4, neuron5, C4, C5, phi4, phi5}, neurons {A, B, D}.
template <class G>
auto& GainOf(G& g, int slot) {
  auto& k = g.kinematic;
  auto& d = g.dynamic;
  switch (slot) {
    case 1:
      return k.k2;
    case 2:
      return k.k3;
    case 3:
      return k.neuron1.A;
    case 4:
      return k.neuron1.B;
    case 5:
      return k.neuron1.D;
    case 6:
      return k.neuron2.A;
    case 7:
      return k.neuron2.B;
    case 8:
      return k.neuron2.D;
    case 9:
      return d.k4;
    case 10:
      return d.k5;
    case 11:
      return d.neuron4.A;
    case 12:
      return d.neuron4.B;
    case 13:
      return d.neuron4.D;
    case 14:
      return d.neuron5.A;
    case 15:
      return d.neuron5.B;
    case 16:
      return d.neuron5.D;
    case 17:
      return d.C4;
    case 18:
      return d.C5;
    case 19:
      return d.phi4;
    case 20:
      return d.phi5;
    default:
      return k.k1;  // slot 0
  }
}

/// One parameter of a ControllerParams: its table entry and the field itself.
struct ParameterEntry {
  std::string name;  ///< the table's key (NAME[i] for entry i of a list parameter)
  const double* value = nullptr;
  std::string unit;
  double min = 0;  ///< lower bound, open unless min_inclusive
  bool min_inclusive = false;
  double max = std::numeric_limits<double>::infinity();  ///< upper bound (inclusive)
  const ParameterInfo* info = nullptr;
};

/// The entries `params` uses (its laws decide which), pointing into `params`.
std::vector<ParameterEntry> ParameterTable(const ControllerParams& params);

/// Empty when every entry lies in its range (and is finite unless +inf is allowed), else the
/// first violation as "NAME = VALUE: must be ...".
std::string CheckParameterTable(const std::vector<ParameterEntry>& table);

}  // namespace biotrack::runtime
