// `export --check` holds a deployment to the disturbance bound its provenance records (what
// `biotrack tune` tuned the margins against) unless --disturbance-bound is given, and runs the
// deployed-loop analysis (torque limit, control period) on the file's sampled loop.
#include <gtest/gtest.h>

#include <fstream>

#include "test_util.h"

namespace biotrack {
namespace {

using testing::RunBiotrack;
using testing::SourcePath;
using testing::TempDir;

std::string Export(const std::string& dir, const std::string& extra) {
  const std::string cfg = dir + "/tuned.yaml";
  std::ofstream(cfg) << "controller: {kinematic: {law: bioinspired}, dynamic: {law: "
                        "bioinspired_smc}}\n"
                     << extra;
  const std::string out = dir + "/node.yaml";
  const auto r = RunBiotrack("export " + cfg + " --format ros2 --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return out;
}

TEST(ExportCheck, DefaultsToTheBoundInTheProvenance) {
  const std::string dir = TempDir("export_check_bound");
  // The paper's dynamic gains: nominal margins k D = 4 (3.97 by bisection). A recorded bound of
  // 5 fails, one of 0.5 passes; an explicit --disturbance-bound wins over the record.
  const std::string five = Export(dir, "provenance: {disturbance_bound: [5.0, 5.0]}\n");
  const auto a = RunBiotrack("export --check " + five + " --scope dynamic");
  EXPECT_EQ(a.exit_code, 2) << a.output;
  EXPECT_NE(a.output.find("delta4 = 5.0"), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("recorded in the file's provenance"), std::string::npos) << a.output;
  const auto b =
      RunBiotrack("export --check " + five + " --disturbance-bound 0.5,0.5 --scope dynamic");
  EXPECT_EQ(b.exit_code, 0) << b.output;
  EXPECT_NE(b.output.find("delta4 = 0.5"), std::string::npos) << b.output;
}

TEST(ExportCheck, RunsTheDeployedLoopAnalysis) {
  const std::string dir = TempDir("export_check_deployed");
  // 2 N m on the paper robot: the wheels give 2*2/(5*0.5) = 1.6 m/s^2 < the gains' 4.
  const std::string file =
      Export(dir, "robot: {torque_limit: 2.0}\nprovenance: {disturbance_bound: [2.0, 0.5]}\n");
  const auto r = RunBiotrack("export --check " + file + " --scope dynamic");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("as deployed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("note: torque limit 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("control period"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace biotrack
