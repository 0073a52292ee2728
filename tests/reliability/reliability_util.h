#pragma once
// What the reliability tests share: `biotrack ARGS` run under coreutils `timeout`, so that a
// hang is killed after `hang_seconds` (exit 137) instead of stalling the suite, and whole-file
// reads and writes.

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_util.h"

namespace biotrack::testing {

inline CommandResult RunBounded(const std::string& args, int hang_seconds) {
  CommandResult r;
  const std::string cmd = "timeout -s KILL " + std::to_string(hang_seconds) + " " +
                          std::string(BIOTRACK_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

/// The paper's circle, the config most reliability cases start from.
inline const std::string kCircle = SourcePath("configs/paper/circle_bb_bsmc.yaml");

/// Writes `text` to `path`, creating its folder.
inline void Write(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace biotrack::testing
