#pragma once
// Writing tuning problems for the tests: a problem file whose base is the paper circle.

#include <fstream>
#include <string>

#include "test_util.h"

namespace biotrack::testing {

/// Writes DIR/problem.yaml: `base:` the paper circle config, then `body`. Returns its path.
inline std::string WriteProblemInDir(const std::string& dir, const std::string& body) {
  const std::string path = dir + "/problem.yaml";
  std::ofstream(path) << "base: " << SourcePath("configs/paper/circle_bb_bsmc.yaml") << "\n"
                      << body;
  return path;
}

/// The same in a fresh temp folder named after `name`.
inline std::string WriteProblem(const std::string& name, const std::string& body) {
  return WriteProblemInDir(TempDir(name), body);
}

}  // namespace biotrack::testing
