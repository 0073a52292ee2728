#pragma once
// The controller gains a tuning problem may search, by dotted config key (docs/config.md): the
// gain slots of the one parameter table (runtime/parameter_table.h), so the same slot reaches a
// config field, a deployed parameter and a dual-number gain.

#include <string>

#include "biotrack/config/config.h"
#include "biotrack/runtime/parameter_table.h"

namespace biotrack::tuning {

using runtime::kNumGainSlots;

/// The dotted key of a gain slot, e.g. "controller.dynamic.neuron4.B".
const char* GainKey(int slot);
/// The short name the condition expressions use: k1..k5, A1, B1, D1, ..., C4, C5, phi4, phi5.
const char* GainSymbol(int slot);
/// The slot of a dotted key, or -1 when the key is not a tunable gain.
int GainSlotOfKey(const std::string& key);

/// The config field of a slot.
double& GainField(ControllerConfig& c, int slot);
double GainField(const ControllerConfig& c, int slot);

/// The same field in the laws' gain struct.
template <typename T>
T& GainRef(ControllerGains<T>& g, int slot) {
  return runtime::GainOf(g, slot);
}
template <typename T>
const T& GainRef(const ControllerGains<T>& g, int slot) {
  return runtime::GainOf(g, slot);
}

}  // namespace biotrack::tuning
