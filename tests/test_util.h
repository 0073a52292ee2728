#pragma once
// Helpers shared by the tests: paths of the source tree and the built command, and running
// the command as a user would.

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

namespace biotrack::testing {

inline std::string SourcePath(const std::string& rel) {
  return std::string(BIOTRACK_SOURCE_DIR) + "/" + rel;
}

/// A fresh empty folder under the system temp dir, unique per test name and process (so two test
/// runs at once, e.g. the plain and the sanitizer suites, never share one).
inline std::string TempDir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("biotrack-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

/// Writes `text` to DIR/NAME and returns the path.
inline std::string WriteText(const std::string& dir, const std::string& name,
                             const std::string& text) {
  const std::string p = dir + "/" + name;
  std::ofstream(p) << text;
  return p;
}

/// The whole file at `path` (empty if it cannot be read).
inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Posterior steady state of the scalar random-walk KF with process variance w and measurement
/// variance n, written from the Riccati equation (not from the filter code it checks):
/// P- = (w + sqrt(w^2 + 4 w n)) / 2, P = P- n / (P- + n).
inline double SteadyPosterior(double w, double n) {
  const double prior = 0.5 * (w + std::sqrt(w * w + 4.0 * w * n));
  return prior * n / (prior + n);
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs `biotrack ARGS` through the shell; returns its exit code and output.
inline CommandResult RunBiotrack(const std::string& args) {
  CommandResult r;
  const std::string cmd = std::string(BIOTRACK_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

}  // namespace biotrack::testing
