#pragma once
// The controller gains a tuning problem may search, by dotted config key (docs/config.md),
// and their place in ControllerGains<T> (control/laws.h), so the same slot reaches a config
// field and a dual-number gain.

#include <string>

#include "biotrack/config/config.h"

namespace biotrack::tuning {

inline constexpr int kNumGainSlots = 21;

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
  KinematicGains<T>& k = g.kinematic;
  DynamicGains<T>& d = g.dynamic;
  T* const table[kNumGainSlots] = {
      &k.k1,        &k.k2,        &k.k3,        &k.neuron1.A, &k.neuron1.B, &k.neuron1.D,
      &k.neuron2.A, &k.neuron2.B, &k.neuron2.D, &d.k4,        &d.k5,        &d.neuron4.A,
      &d.neuron4.B, &d.neuron4.D, &d.neuron5.A, &d.neuron5.B, &d.neuron5.D, &d.C4,
      &d.C5,        &d.phi4,      &d.phi5};
  return *table[slot];
}
template <typename T>
const T& GainRef(const ControllerGains<T>& g, int slot) {
  return GainRef(const_cast<ControllerGains<T>&>(g), slot);
}

}  // namespace biotrack::tuning
