// `export --check` holds a deployment to the disturbance bound its provenance records (what
// `biotrack tune` tuned the margins against) unless --disturbance-bound is given, and runs the
// deployed-loop analysis (torque limit, control period) on the file's sampled loop.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "biotrack/config/config_io.h"
#include "biotrack/deploy/export.h"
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

TEST(ExportCheck, TheRecordedProvenanceReadsBackWhatTuneAndExportWrote) {
  // A tuned config's provenance as `biotrack tune` writes it (config/provenance.h's keys), and a
  // tuned filter's covariance scales: export carries the one and adds the other; the reader gives
  // back exactly the numbers written (each is a decimal literal: exact in both formats).
  const std::string dir = TempDir("export_check_provenance");
  const std::string cfg = dir + "/tuned.yaml";
  std::ofstream(cfg) << "controller: {kinematic: {law: bioinspired}, dynamic: {law: "
                        "bioinspired_smc}}\nsimulation: {mode: sampled}\n"
                        "estimation: {velocity_filter: {type: kf, "
                        "process_cov_scale: 4.0}}\n"
                        "provenance: {verification: {verdict: pass, tracking_tolerance: 0.05, "
                        "duration: 12}, constraints: {disturbance_margin4: {value: 2.0, limit: "
                        "0.3}, disturbance_margin5: {value: 1.0, limit: 0.2}}}\n";
  const SimConfig tuned = LoadSimConfig(cfg);
  for (const ExportFormat f : {ExportFormat::kRos2, ExportFormat::kJson, ExportFormat::kHeader}) {
    ExportOptions o;
    o.format = f;
    o.node = "rt";
    const RecordedProvenance r =
        ReadRecordedProvenance(ParseDeployment(ExportConfig(tuned, o), "p"));
    // No disturbance_bound: the margin constraints' limits are the bound.
    ASSERT_TRUE(r.disturbance_bound.has_value());
    EXPECT_EQ(*r.disturbance_bound, (std::array<double, 2>{0.3, 0.2}));
    ASSERT_TRUE(r.tracking_tolerance && r.duration);
    EXPECT_EQ(*r.tracking_tolerance, 0.05);
    EXPECT_EQ(*r.duration, 12.0);  // written as an integer
    ASSERT_TRUE(r.velocity_filter_scales.has_value());
    EXPECT_EQ(r.velocity_filter_scales->process, 4.0);
    EXPECT_EQ(r.velocity_filter_scales->meas, 1.0);  // not scaled: not recorded, 1
    EXPECT_FALSE(r.pose_filter_scales.has_value());
  }
  // disturbance_bound, where given and usable, wins over the constraints; an unusable one (a
  // negative entry) and an unusable tolerance are as if absent.
  nlohmann::json j = nlohmann::json::parse(ExportConfig(tuned, [] {
    ExportOptions o;
    o.format = ExportFormat::kJson;
    return o;
  }()));
  nlohmann::json& prov = j["parameters"]["provenance"];
  prov["disturbance_bound"] = {1.5, 0.25};
  EXPECT_EQ(ReadRecordedProvenance(ParseDeployment(j.dump(), "b")).disturbance_bound,
            (std::array<double, 2>{1.5, 0.25}));
  prov["disturbance_bound"] = {-1.0, 0.25};
  prov["verification"]["tracking_tolerance"] = -0.05;
  const RecordedProvenance bad = ReadRecordedProvenance(ParseDeployment(j.dump(), "c"));
  EXPECT_EQ(bad.disturbance_bound, (std::array<double, 2>{0.3, 0.2}));
  EXPECT_FALSE(bad.tracking_tolerance.has_value());
  prov.erase("constraints");
  EXPECT_FALSE(ReadRecordedProvenance(ParseDeployment(j.dump(), "d")).disturbance_bound);
}

}  // namespace
}  // namespace biotrack
