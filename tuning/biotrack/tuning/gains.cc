#include "biotrack/tuning/internal/gains.h"

#include "biotrack/core/error.h"

namespace biotrack::tuning {

const char* GainKey(int slot) { return runtime::GainParameter(slot).key; }
const char* GainSymbol(int slot) { return runtime::GainParameter(slot).symbol; }

int GainSlotOfKey(const std::string& key) {
  const runtime::ParameterInfo* p = runtime::FindParameter(key);
  return p ? p->gain_slot : -1;
}

double& GainField(ControllerConfig& c, int slot) {
  BIOTRACK_CHECK(slot >= 0 && slot < kNumGainSlots);
  return runtime::GainOf(c, slot);
}

double GainField(const ControllerConfig& c, int slot) {
  BIOTRACK_CHECK(slot >= 0 && slot < kNumGainSlots);
  return runtime::GainOf(c, slot);
}

}  // namespace biotrack::tuning
