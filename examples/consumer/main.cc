// Loads a simulation config through biotrack's C++ API, simulates it and prints its metrics.
//   biotrack_consumer CONFIG.yaml

#include <cstdio>
#include <exception>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/core/version.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/workflows/run_files.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CONFIG.yaml\n", argv[0]);
    return 1;
  }
  try {
    const biotrack::SimConfig config = biotrack::LoadSimConfig(argv[1]);
    const biotrack::SimulationResult result = biotrack::Simulate(config);
    nlohmann::json out = biotrack::SummaryJson(result);
    out["biotrack_version"] = biotrack::kVersion;
    out.erase("solver");  // timing varies run to run; the rest is deterministic
    std::printf("%s\n", out.dump(2).c_str());
    return result.ok() ? 0 : 3;
  } catch (const biotrack::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;
  }
}
