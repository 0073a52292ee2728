#include "biotrack/tuning/gains.h"

#include "biotrack/core/error.h"

namespace biotrack::tuning {

namespace {
struct SlotName {
  const char* key;
  const char* symbol;
};
// Same order as the table in GainRef.
constexpr SlotName kSlots[kNumGainSlots] = {
    {"controller.kinematic.k1", "k1"},        {"controller.kinematic.k2", "k2"},
    {"controller.kinematic.k3", "k3"},        {"controller.kinematic.neuron1.A", "A1"},
    {"controller.kinematic.neuron1.B", "B1"}, {"controller.kinematic.neuron1.D", "D1"},
    {"controller.kinematic.neuron2.A", "A2"}, {"controller.kinematic.neuron2.B", "B2"},
    {"controller.kinematic.neuron2.D", "D2"}, {"controller.dynamic.k4", "k4"},
    {"controller.dynamic.k5", "k5"},          {"controller.dynamic.neuron4.A", "A4"},
    {"controller.dynamic.neuron4.B", "B4"},   {"controller.dynamic.neuron4.D", "D4"},
    {"controller.dynamic.neuron5.A", "A5"},   {"controller.dynamic.neuron5.B", "B5"},
    {"controller.dynamic.neuron5.D", "D5"},   {"controller.dynamic.C4", "C4"},
    {"controller.dynamic.C5", "C5"},          {"controller.dynamic.phi4", "phi4"},
    {"controller.dynamic.phi5", "phi5"}};
}  // namespace

const char* GainKey(int slot) { return kSlots[slot].key; }
const char* GainSymbol(int slot) { return kSlots[slot].symbol; }

int GainSlotOfKey(const std::string& key) {
  for (int i = 0; i < kNumGainSlots; ++i)
    if (key == kSlots[i].key) return i;
  return -1;
}

double& GainField(ControllerConfig& c, int slot) {
  KinematicConfig& k = c.kinematic;
  DynamicConfig& d = c.dynamic;
  double* const table[kNumGainSlots] = {
      &k.k1,        &k.k2,        &k.k3,        &k.neuron1.A, &k.neuron1.B, &k.neuron1.D,
      &k.neuron2.A, &k.neuron2.B, &k.neuron2.D, &d.k4,        &d.k5,        &d.neuron4.A,
      &d.neuron4.B, &d.neuron4.D, &d.neuron5.A, &d.neuron5.B, &d.neuron5.D, &d.C4,
      &d.C5,        &d.phi4,      &d.phi5};
  BIOTRACK_CHECK(slot >= 0 && slot < kNumGainSlots);
  return *table[slot];
}

double GainField(const ControllerConfig& c, int slot) {
  return GainField(const_cast<ControllerConfig&>(c), slot);
}

}  // namespace biotrack::tuning
