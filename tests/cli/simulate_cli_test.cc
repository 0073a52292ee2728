// End-to-end: the biotrack command as a user runs it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_util.h"

namespace biotrack {
namespace {

using testing::RunBiotrack;
using testing::SourcePath;
using testing::TempDir;

std::string Slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SimulateCli, WritesTheRunDirectory) {
  const std::string out = TempDir("cli-simulate");
  const auto r =
      RunBiotrack("simulate " + SourcePath("configs/paper/circle_bb_bsmc.yaml") + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = Slurp(out + "/trajectory.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t,x,y,theta,v,omega,xd,yd,thetad,e1,e2,e3,e4,e5,vr,wr,tau_l,tau_r,s1,s2,s4,s5");
  const auto summary = nlohmann::json::parse(Slurp(out + "/summary.json"));
  EXPECT_EQ(summary["status"], "ok");
  for (const char* k : {"ise", "iae", "final_error", "max_abs", "max_step"})
    EXPECT_TRUE(summary["metrics"].contains(k)) << k;
  EXPECT_TRUE(summary["solver"].contains("wall_seconds"));
  // The resolved config reproduces the run.
  const std::string again = TempDir("cli-simulate-again");
  const auto r2 = RunBiotrack("simulate " + out + "/config.resolved.yaml --out " + again);
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_EQ(Slurp(again + "/trajectory.csv"), csv);
}

TEST(SimulateCli, EstimationRunWritesLogs) {
  const std::string out = TempDir("cli-simulate-est");
  const auto r = RunBiotrack("simulate " + SourcePath("configs/paper/noisy_line_bb_bsmc.yaml") +
                             " --set simulation.duration=1 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string vlog = Slurp(out + "/velocity_log.csv");
  const std::string plog = Slurp(out + "/pose_log.csv");
  EXPECT_EQ(vlog.substr(0, vlog.find('\n')), "t,tau_l,tau_r,v_meas,omega_meas");
  EXPECT_EQ(plog.substr(0, plog.find('\n')), "t,v,omega,x_meas,y_meas,theta_meas");
  const auto summary = nlohmann::json::parse(Slurp(out + "/summary.json"));
  EXPECT_TRUE(summary.contains("rmse"));
}

TEST(SimulateCli, ExitCodes) {
  EXPECT_EQ(RunBiotrack("--help").exit_code, 0);
  EXPECT_EQ(RunBiotrack("simulate --help").exit_code, 0);
  EXPECT_EQ(RunBiotrack("no-such-command").exit_code, 1);
  const std::string out = TempDir("cli-exit");
  const auto bad = RunBiotrack("simulate " + SourcePath("configs/paper/circle_bb_bsmc.yaml") +
                               " --set robot.mass=-1 --out " + out);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("robot.mass"), std::string::npos) << bad.output;
  const auto missing = RunBiotrack("simulate /nonexistent.yaml --out " + out);
  EXPECT_EQ(missing.exit_code, 1);
  // A loop driven to blow up: exit 3 and a diverged status in summary.json.
  const auto blow = RunBiotrack("simulate " + SourcePath("configs/paper/circle_bb_bsmc.yaml") +
                                " --set 'disturbance={type: constant, value: [8, 0]}'"
                                " --set simulation.divergence_threshold=20 --out " +
                                out);
  EXPECT_EQ(blow.exit_code, 3) << blow.output;
  EXPECT_EQ(nlohmann::json::parse(Slurp(out + "/summary.json"))["status"], "diverged");
}

}  // namespace
}  // namespace biotrack
