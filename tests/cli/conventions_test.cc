// One convention across the subcommands: options a subcommand does not use are refused,
// --threads and --seed read the same everywhere, help examples name files that exist, machine
// progress never shares stdout with the summary, and a waypoint run that outlasts its path warns.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "test_util.h"

namespace biotrack {
namespace {

using testing::RunBiotrack;
using testing::SourcePath;
using testing::TempDir;

const char* kSubcommands[] = {"simulate",     "tune",   "evaluate", "verify",
                              "fit-noise",    "export", "report",   "campaign",
                              "paper-tables", "merge",  "schema"};

using testing::Slurp;

TEST(CliConventions, OptionsASubcommandDoesNotUseAreRefused) {
  const std::string dir = TempDir("cli-refuse");
  const std::string circle = SourcePath("configs/paper/circle_bb_bsmc.yaml");
  const std::string problem = SourcePath("configs/tune/paper.yaml");
  const struct {
    std::string args, option;
  } cases[] = {
      {"report " + dir + " --set robot.mass=2", "--set"},
      {"report " + dir + " --seed 3", "--seed"},
      {"evaluate " + problem + " --out " + dir + "/e", "--out"},
      {"merge " + dir + " --set robot.mass=2", "--set"},
      {"merge " + dir + " --seed 3", "--seed"},
      {"fit-noise " + dir + "/log.csv --model pose --seed 3", "--seed"},
      {"schema --out " + dir + "/s", "--out"},
      {"simulate " + circle + " --threads 2", "--threads"},
  };
  for (const auto& c : cases) {
    const auto r = RunBiotrack(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.option), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find("not expected"), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/e"));
}

TEST(CliConventions, ThreadsAndSeedReadTheSameInEveryHelp) {
  for (const char* sub : {"tune", "campaign", "paper-tables", "evaluate"}) {
    const auto r = RunBiotrack(std::string(sub) + " --help");
    ASSERT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.output.find("--threads INT"), std::string::npos) << sub << "\n" << r.output;
    EXPECT_NE(r.output.find("default 0: one per core"), std::string::npos) << sub;
  }
  for (const char* sub : kSubcommands) {
    const auto r = RunBiotrack(std::string(sub) + " --help");
    EXPECT_EQ(r.output.find("UINT:UINT"), std::string::npos) << sub;
    if (r.output.find("--seed") != std::string::npos) {
      EXPECT_NE(r.output.find("--seed INT"), std::string::npos) << sub << "\n" << r.output;
    }
  }
  const auto bad = RunBiotrack("campaign " + SourcePath("configs/campaign/circle_spread.yaml") +
                               " --threads 300 --samples 1 --out " + TempDir("cli-threads"));
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("--threads: must be in 0..256"), std::string::npos) << bad.output;
}

TEST(CliConventions, EveryFileAHelpTextNamesExists) {
  const std::regex path(R"((configs|docs|scripts)/[A-Za-z0-9_./-]*[A-Za-z0-9_])");
  int named = 0;
  for (const char* sub : kSubcommands) {
    const auto r = RunBiotrack(std::string(sub) + " --help");
    for (std::sregex_iterator it(r.output.begin(), r.output.end(), path), end; it != end; ++it) {
      const std::string p = it->str();
      const size_t after = static_cast<size_t>(it->position() + it->length());
      if (after < r.output.size() &&
          std::string("*<{").find(r.output[after]) != std::string::npos) {
        // A pattern such as configs/paper/estimation_*: some file must match its prefix.
        const std::filesystem::path prefix(SourcePath(p));
        bool any = false;
        for (const auto& e : std::filesystem::directory_iterator(prefix.parent_path()))
          any = any || e.path().filename().string().rfind(prefix.filename().string(), 0) == 0;
        EXPECT_TRUE(any) << sub << ": " << p << "*";
      } else if (p.find('.') == std::string::npos) {
        EXPECT_TRUE(std::filesystem::is_directory(SourcePath(p))) << sub << ": " << p;
      } else {
        EXPECT_TRUE(std::filesystem::exists(SourcePath(p))) << sub << ": " << p;
      }
      ++named;
    }
  }
  EXPECT_GT(named, 5);
}

TEST(CliConventions, TuneProgressGoesToStderrAndStdoutKeepsTheTable) {
  const std::string dir = TempDir("cli-progress");
  std::ofstream(dir + "/p.yaml") << "base: " << SourcePath("configs/paper/circle_bb_bsmc.yaml")
                                 << R"(
scenarios: [{name: c, set: {simulation.duration: 2.0}}]
parameters: {controller.dynamic.k4: [0.5, 2.0]}
objective: {ise: {e1: 1.0}}
optimizer: {algorithm: LN_COBYLA, max_evaluations: 8}
verification: {skip: [tracking]}
)";
  const std::string cmd = std::string(BIOTRACK_BINARY) + " tune " + dir + "/p.yaml --out " + dir +
                          "/out > " + dir + "/stdout.txt 2> " + dir + "/stderr.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << Slurp(dir + "/stderr.txt");
  const std::string out = Slurp(dir + "/stdout.txt"), err = Slurp(dir + "/stderr.txt");
  EXPECT_EQ(out.find("{\""), std::string::npos) << out;
  EXPECT_NE(out.find("verdict"), std::string::npos) << out;
  EXPECT_NE(err.find("\"evaluations\":"), std::string::npos) << err;
}

TEST(CliConventions, AWaypointRunThatOutlastsItsPathWarns) {
  const std::string dir = TempDir("cli-waypoints");
  const std::string base = "simulate " + SourcePath("configs/paper/circle_bb_bsmc.yaml") +
                           " --set 'reference={type: waypoints, points: [[0, 0], [3, 0]], "
                           "speed: 1.0}' --set simulation.duration=6 ";
  const auto stop = RunBiotrack(base + "--out " + dir + "/stop");
  ASSERT_EQ(stop.exit_code, 0) << stop.output;
  // One segment of 3 s: the stop warps the last min(1, 3) = 1 s over 2 s, rest at 4 s.
  EXPECT_NE(stop.output.find("warning: the run (6 s) outlasts the waypoint path: the reference "
                             "comes to rest on the last point at t = 4 s"),
            std::string::npos)
      << stop.output;
  const auto cont = RunBiotrack(base + "--set reference.end=continue --out " + dir + "/cont");
  ASSERT_EQ(cont.exit_code, 0) << cont.output;
  EXPECT_NE(cont.output.find("passes the last point at t = 3 s and continues"), std::string::npos)
      << cont.output;
  const auto fits = RunBiotrack(base + "--set simulation.duration=3 --out " + dir + "/fits");
  EXPECT_EQ(fits.output.find("warning"), std::string::npos) << fits.output;
}

}  // namespace
}  // namespace biotrack
