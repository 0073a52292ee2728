// libFuzzer target: any bytes as a simulation config. Must end in a config or an InputError,
// never a crash, a hang, another exception or a sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string>

#include "biotrack/config/config_io.h"
#include "biotrack/config/internal/yaml_text.h"
#include "biotrack/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    if (text.find('\0') != std::string::npos) return 0;  // LoadYamlFile rejects these first
    YAML::Node root = biotrack::LoadYamlText(text, "fuzz.yaml");  // as LoadYamlFile reads
    if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap()) return 0;
    biotrack::SimConfig c = biotrack::ParseSimConfig(root, "fuzz.yaml", ".", {});
    (void)biotrack::SimConfigToYaml(c);
  } catch (const biotrack::InputError&) {
  } catch (const YAML::Exception&) {  // YAML::Load's own parse errors (LoadYamlFile wraps them)
  }
  return 0;
}
