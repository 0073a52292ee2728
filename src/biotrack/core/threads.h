#pragma once
// How many worker threads a request means, for every front end (the command's --threads, the
// Python module's threads=): 0 is one per core, 1..kMaxThreads that many, anything else an
// InputError naming the option.

#include <algorithm>
#include <string>
#include <thread>

#include "biotrack/core/error.h"

namespace biotrack {

inline constexpr int kMaxThreads = 256;

inline int ResolveThreads(int requested, const std::string& name = "--threads") {
  if (requested < 0 || requested > kMaxThreads)
    throw InputError(name + ": must be in 0.." + std::to_string(kMaxThreads) +
                     " (0 = one per core), found " + std::to_string(requested));
  if (requested > 0) return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace biotrack
