// libFuzzer target: any bytes as a deployment file for `biotrack export --check` (ROS 2 YAML,
// JSON or C++ header, detected from the content). Must end in a config or an InputError, never
// a crash, a hang, another exception or a sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string>

#include "biotrack/config/config.h"
#include "biotrack/core/error.h"
#include "biotrack/deploy/export.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    if (text.find('\0') != std::string::npos) return 0;  // ReadDeploymentFile rejects these first
    const biotrack::DeploymentFile d = biotrack::ParseDeployment(text, "fuzz.yaml");
    const biotrack::SimConfig defaults;
    (void)biotrack::ApplyDeployment(defaults, d);
  } catch (const biotrack::InputError&) {
  }
  return 0;
}
