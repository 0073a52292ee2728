#pragma once
// Parsing YAML text from users (configs, tuning problems, --set values, deployment files) with a
// bounded cost and one document per file.

#include <cstddef>
#include <string>

#include <yaml-cpp/yaml.h>

namespace biotrack {

/// The bound on the nodes a YAML text may expand to, beyond one per byte of its text.
inline constexpr size_t kMaxYamlNodes = 100000;

/// Parses one YAML document; `file` names it in messages. InputError "FILE:LINE: ..." for text
/// that is not YAML, a second document, or aliases that expand the tree past kMaxYamlNodes plus
/// the text's length (anchors and aliases share nodes, so a few hundred bytes can stand for
/// billions of nodes once a reader walks the tree). An empty text gives a null node.
YAML::Node LoadYamlText(const std::string& text, const std::string& file);

}  // namespace biotrack
