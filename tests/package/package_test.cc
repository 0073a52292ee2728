// The install is a usable CMake package (the README): `cmake --install` into a fresh
// prefix, then examples/consumer configures against it with find_package(biotrack CONFIG),
// builds, and simulates a paper config through the C++ API with the same numbers as the
// library in this build. One case on purpose: it configures and compiles a project (~1 min).

#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "biotrack/config/config_io.h"
#include "biotrack/sim/simulator.h"
#include "test_util.h"

namespace biotrack {
namespace {

int Shell(const std::string& cmd, std::string* output = nullptr) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(Package, InstalledPackageBuildsAndRunsTheConsumerExample) {
  namespace fs = std::filesystem;
  const std::string dir = testing::TempDir("package");
  const std::string prefix = dir + "/prefix";
  const std::string cmake = BIOTRACK_CMAKE_COMMAND;
  std::string log;
  ASSERT_EQ(Shell(cmake + " --install " BIOTRACK_BUILD_DIR " --prefix " + prefix, &log), 0) << log;
  for (const char* f :
       {"bin/biotrack", "bin/biotrack_report.py", "include/biotrack/core/version.h",
        "include/biotrack/sim/simulator.h", "lib/cmake/biotrack/biotrackConfig.cmake"})
    EXPECT_TRUE(fs::exists(prefix + "/" + f)) << f << " is not installed";
  ASSERT_EQ(Shell(prefix + "/bin/biotrack --version", &log), 0) << log;

  const std::string build = dir + "/consumer-build";
  ASSERT_EQ(Shell(cmake + " -S " + testing::SourcePath("examples/consumer") + " -B " + build +
                      " -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + prefix,
                  &log),
            0)
      << log;
  ASSERT_EQ(Shell(cmake + " --build " + build + " -j2", &log), 0) << log;

  const std::string config = testing::SourcePath("configs/paper/circle_bb_bsmc.yaml");
  std::string out;
  ASSERT_EQ(Shell(build + "/biotrack_consumer " + config, &out), 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  const SimulationResult here = Simulate(LoadSimConfig(config), NoTrajectory());
  EXPECT_EQ(j["status"], "ok");
  // The consumer runs the same archive's code on the same config: identical numbers.
  EXPECT_EQ(j["metrics"]["ise"]["e1"].get<double>(), here.metrics.ise.e1);
  EXPECT_EQ(j["metrics"]["ise"]["e3"].get<double>(), here.metrics.ise.e3);
  EXPECT_EQ(j["metrics"]["max_abs"]["tau_r"].get<double>(), here.metrics.max_abs.tau_r);
}

}  // namespace
}  // namespace biotrack
