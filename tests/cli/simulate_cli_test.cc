// End-to-end: the biotrack command as a user runs it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace biotrack {
namespace {

using testing::RunBiotrack;
using testing::SourcePath;
using testing::TempDir;

using testing::Slurp;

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
  EXPECT_EQ(plog.substr(0, plog.find('\n')),
            "t,v,omega,x_meas,y_meas,theta_meas,var_v,var_omega,cov_v_omega");
  const auto summary = nlohmann::json::parse(Slurp(out + "/summary.json"));
  EXPECT_TRUE(summary.contains("rmse"));
}

// trajectory.csv as columns by name.
std::map<std::string, std::vector<double>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> names;
  std::getline(in, line);
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    for (size_t j = 0; j < names.size() && std::getline(row, cell, ','); ++j)
      cols[names[j]].push_back(std::stod(cell));
  }
  return cols;
}

TEST(SimulateCli, EstimationRunReportsTrueAndPerceivedErrors) {
  // The shipped noisy line (ASIF + AESIF in the loop) through the command: trajectory.csv's
  // e1..e5 are the errors of the true columns, e1_hat..e5_hat those of the estimates, and
  // summary.json's metrics / metrics_perceived their trapezoid integrals and final values.
  // Both files hold shortest round-trip decimals, so what is parsed back are the simulator's
  // doubles, and the recomputation differs only by rounding: 1e-12 per error (positions up to
  // 20 m, see tests/estimation/true_errors_test.cc), 1e-9 (1 + |value|) per integral. Far
  // tighter than 1 %: true and perceived differ by ~1e-5 of the ISE here, which 1 % would miss.
  const std::string out = TempDir("cli-simulate-true-errors");
  const auto r = RunBiotrack("simulate " + SourcePath("configs/paper/noisy_line_bb_bsmc.yaml") +
                             " --set simulation.duration=5 --out " + out + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto cols = ReadCsv(out + "/trajectory.csv");
  for (const char* c :
       {"t",  "x",  "y",     "theta",  "v",         "omega",  "xd",        "yd",    "thetad",
        "vr", "wr", "x_hat", "y_hat",  "theta_hat", "v_hat",  "omega_hat", "e1",    "e2",
        "e3", "e4", "e5",    "e1_hat", "e2_hat",    "e3_hat", "e4_hat",    "e5_hat"})
    ASSERT_EQ(cols[c].size(), 501u) << c;
  const double two_pi = 6.283185307179586;
  struct Set {
    const char *x, *y, *theta, *v, *omega, *suffix, *metrics;
  };
  const auto summary = nlohmann::json::parse(Slurp(out + "/summary.json"));
  double ise_e1[2] = {0, 0};
  int s = 0;
  for (const Set& set :
       {Set{"x", "y", "theta", "v", "omega", "", "metrics"},
        Set{"x_hat", "y_hat", "theta_hat", "v_hat", "omega_hat", "_hat", "metrics_perceived"}}) {
    const std::string suf = set.suffix;
    double ise[3] = {0, 0, 0}, iae[3] = {0, 0, 0}, prev[3] = {0, 0, 0};
    const size_t n = cols["t"].size();
    for (size_t k = 0; k < n; ++k) {
      const double ex = cols["xd"][k] - cols[set.x][k], ey = cols["yd"][k] - cols[set.y][k];
      const double th = cols[set.theta][k];
      const double e[3] = {std::cos(th) * ex + std::sin(th) * ey,
                           -std::sin(th) * ex + std::cos(th) * ey,
                           std::remainder(cols["thetad"][k] - th, two_pi)};
      ASSERT_NEAR(cols["e1" + suf][k], e[0], 1e-12) << suf << k;
      ASSERT_NEAR(cols["e2" + suf][k], e[1], 1e-12) << suf << k;
      ASSERT_NEAR(std::remainder(cols["e3" + suf][k] - e[2], two_pi), 0.0, 1e-12) << suf << k;
      ASSERT_EQ(cols["e4" + suf][k], cols["vr"][k] - cols[set.v][k]) << suf << k;
      ASSERT_EQ(cols["e5" + suf][k], cols["wr"][k] - cols[set.omega][k]) << suf << k;
      if (k > 0) {
        const double h = cols["t"][k] - cols["t"][k - 1];
        for (int i = 0; i < 3; ++i) {
          ise[i] += 0.5 * h * (prev[i] * prev[i] + e[i] * e[i]);
          iae[i] += 0.5 * h * (std::abs(prev[i]) + std::abs(e[i]));
        }
      }
      for (int i = 0; i < 3; ++i) prev[i] = e[i];
    }
    ASSERT_TRUE(summary.contains(set.metrics)) << set.metrics;
    const nlohmann::json& m = summary[set.metrics];
    const char* names[3] = {"e1", "e2", "e3"};
    for (int i = 0; i < 3; ++i) {
      const double ise_got = m["ise"][names[i]], iae_got = m["iae"][names[i]];
      const double fin = m["final_error"][names[i]];
      EXPECT_NEAR(ise_got, ise[i], 1e-9 * (1 + ise[i])) << set.metrics << names[i];
      EXPECT_NEAR(iae_got, iae[i], 1e-9 * (1 + iae[i])) << set.metrics << names[i];
      EXPECT_NEAR(fin, prev[i], 1e-12) << set.metrics << names[i];
    }
    ise_e1[s++] = ise[0];
  }
  // True and perceived differ (measured: by 6.5e-5 m^2 s in ISE e1 over these 5 s), by far more
  // than the tolerance above.
  EXPECT_GT(std::abs(ise_e1[0] - ise_e1[1]), 1e-7);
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
