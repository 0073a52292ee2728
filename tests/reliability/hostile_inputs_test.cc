// Hostile inputs and faults, end to end through the built command: tampered checkpoints and
// manifests, YAML alias bombs, inputs whose cost would be unbounded, killed re-runs into a
// folder that holds a result, and inputs that used to give a wrong answer that looked right.
// Each case must exit with the code named (1: bad input, never a signal or 3) and a message
// naming the file and the field, well inside the hang bound.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "biotrack/tuning/problem.h"
#include "reliability/reliability_util.h"

namespace biotrack {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::SourcePath;
using testing::TempDir;

// As in malformed_inputs_test.cc: a hang is killed after kHangSeconds (exit 137). Every case
// here is decided while reading its input or within a bounded amount of work, in well under a
// second on this machine except where a comment says otherwise.
constexpr int kHangSeconds = 30;
CommandResult RunCmd(const std::string& args) { return testing::RunBounded(args, kHangSeconds); }
using testing::kCircle;
using testing::Slurp;
using testing::Write;

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  // A source file edited under the test would otherwise leave it checking the unmodified file.
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the file";
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

void ExpectRefused(const CommandResult& r, const std::vector<std::string>& words,
                   const std::string& what) {
  EXPECT_EQ(r.exit_code, 1) << what << "\n" << r.output;
  for (const auto& w : words)
    EXPECT_NE(r.output.find(w), std::string::npos) << what << ": the message lacks '" << w << "':\n"
                                                   << r.output;
  EXPECT_EQ(r.output.find("json.exception"), std::string::npos) << what << ": raw library text";
  EXPECT_EQ(r.output.find("yaml-cpp"), std::string::npos) << what << ": raw library text";
}

// A tuning problem of cheap evaluations (one 20 s circle each, a few ms).
std::string Problem(const std::string& extra = "",
                    const std::string& objective = "{ise: {e1: 1.0, e2: 1.0, e3: 1.0}}") {
  return "base: " + kCircle +
         "\nscenarios: [{name: circle}]\n"
         "parameters:\n"
         "  controller.kinematic.k1: [0.2, 5.0]\n"
         "  controller.dynamic.k4: [0.2, 10.0]\n"
         "objective: " +
         objective + "\n" + extra +
         "optimizer: {algorithm: LN_COBYLA, max_evaluations: 6, seed: 3}\n";
}

// ---------------------------------------------------------------------------------------------
// Tampered checkpoints: every field is checked against the problem before the replay.

TEST(HostileInputs, TamperedCheckpointsAreRefusedNamingTheField) {
  const std::string dir = TempDir("hostile-checkpoint");
  Write(dir + "/p.yaml", Problem("constraints: {max_torque: 1000.0}\n"));
  const std::string out = dir + "/out";
  const CommandResult first = RunCmd("tune " + dir + "/p.yaml -q --stop-after 3 --out " + out);
  ASSERT_EQ(first.exit_code, 3) << first.output;  // stopped as if killed
  const nlohmann::json ck = nlohmann::json::parse(Slurp(out + "/checkpoint.json"));
  ASSERT_FALSE(ck.at("evaluations").empty());

  struct Tamper {
    std::string name;
    std::function<void(nlohmann::json&)> edit;
    std::vector<std::string> words;
  };
  const std::vector<Tamper> cases = {
      // The crash: more constraint values than the problem has (the hash and seed still match).
      {"extra_constraint",
       [](nlohmann::json& e) { e["constraints"].push_back(e["constraints"][0]); },
       {"evaluations[0].constraints", "expected a list of 3, found a list of 4"}},
      {"extra_parameter",
       [](nlohmann::json& e) { e["x"].push_back(1.0); },
       {"evaluations[0].x", "expected a list of 2"}},
      {"extra_gradient",
       [](nlohmann::json& e) {
         e["gradient"] = true;
         e["cost_gradient"] = {1.0, 2.0, 3.0};
       },
       {"evaluations[0].cost_gradient", "list of 2"}},
      {"wrong_type",
       [](nlohmann::json& e) { e["cost"] = "cheap"; },
       {"evaluations[0].cost", "expected a number", "'cheap'"}},
      {"renamed_constraint",
       [](nlohmann::json& e) { e["constraints"][0]["name"] = "max_speed"; },
       {"evaluations[0].constraints[0].name", "max_torque"}},
      {"missing_field",
       [](nlohmann::json& e) { e.erase("scenarios"); },
       {"evaluations[0].scenarios", "missing"}},
  };
  for (const Tamper& t : cases) {
    nlohmann::json edited = ck;
    t.edit(edited["evaluations"][0]);
    Write(out + "/checkpoint.json", edited.dump());
    const CommandResult r = RunCmd("tune " + dir + "/p.yaml -q --resume --out " + out);
    ExpectRefused(r, t.words, t.name);
    EXPECT_NE(r.output.find("checkpoint.json"), std::string::npos) << t.name;
  }
  // A checkpoint of a version whose problem hash is another function (none marked: version 1).
  nlohmann::json old = ck;
  ASSERT_EQ(old.at("problem_hash_version"), tuning::kProblemHashVersion);
  old.erase("problem_hash_version");
  Write(out + "/checkpoint.json", old.dump());
  ExpectRefused(RunCmd("tune " + dir + "/p.yaml -q --resume --out " + out),
                {"checkpoint.json", "problem hash version 1", "without --resume"}, "old_hash");
}

// ---------------------------------------------------------------------------------------------
// Campaign parts: manifests are validated field by field (a count beyond campaign's limits is
// refused, never looped over); a NaN metric with status ok is refused; the hash covers the data
// of every file a config reads.

TEST(HostileInputs, TamperedPartsAndDataChangesAreRefusedByMerge) {
  const std::string dir = TempDir("hostile-merge");
  // A 3-row reference CSV covering the run (2 s), read by a campaign config.
  const std::string config =
      "robot: {mass: 5.0}\n"
      "reference: {type: csv, file: ref.csv}\n"
      "simulation: {mode: continuous, duration: 2.0, sample_time: 0.01}\n"
      "campaign: {samples: 2, vary: {robot.mass: {uniform: [4.0, 6.0]}}}\n";
  for (const char* c : {"a", "b"}) {
    Write(dir + "/" + c + "/c.yaml", config);
    Write(dir + "/" + c + "/ref.csv",
          std::string("t,x,y\n0,0,0\n1,1,0\n2,") + (c[0] == 'a' ? "2" : "3") + ",0\n");
    const CommandResult r =
        RunCmd("campaign " + dir + "/" + c + "/c.yaml -q --out " + dir + "/" + c + "/out");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  // The same config text with different ref.csv data: two campaigns, not one.
  {
    const CommandResult r =
        RunCmd("merge " + dir + "/a/out " + dir + "/b/out -q --out " + dir + "/m");
    ExpectRefused(r, {"different campaigns"}, "different data");
  }
  const std::string part = dir + "/a/out/part-0-of-1";
  const std::string manifest = Slurp(part + ".json");
  const std::string table = Slurp(part + ".csv");
  auto merge = [&] { return RunCmd("merge " + dir + "/a/out -q --out " + dir + "/merged"); };
  ASSERT_EQ(merge().exit_code, 0);

  const std::vector<std::pair<std::string, std::vector<std::string>>> fields = {
      {"samples", {"1e+15", "1000000000000000.0", "1000000000000000"}},
      {"samples_in_shard", {"-3"}},
      {"failures", {"\"none\""}},
  };
  for (const auto& [field, values] : fields)
    for (const auto& v : values) {
      nlohmann::json j = nlohmann::json::parse(manifest);
      j[field] = nlohmann::json::parse(v);
      Write(part + ".json", j.dump());
      ExpectRefused(merge(), {"part-0-of-1.json", field}, field + " = " + v);
    }
  Write(part + ".json", manifest);

  // Sample 0 with NaN metrics and status ok.
  std::string nan_row = table;
  const auto row0 = nan_row.find("\n0,") + 1;
  const auto comma = nan_row.find(',', nan_row.find(',', nan_row.find(',', row0) + 1) + 1);
  nan_row.replace(comma + 1, nan_row.find(',', comma + 1) - comma - 1, "nan");
  Write(part + ".csv", nan_row);
  ExpectRefused(merge(), {"part-0-of-1.csv", "sample 0", "finite"}, "nan metric");
  Write(part + ".csv", table);
}

// ---------------------------------------------------------------------------------------------
// Bounded cost: each input is refused up front, quickly.

TEST(HostileInputs, InputsOfUnboundedCostAreRefusedUpFront) {
  const std::string dir = TempDir("hostile-bounded");
  // A billion laughs in the provenance block: 9 levels of 10 aliases, 1e9 nodes expanded.
  std::string bomb = "provenance:\n  l0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int i = 1; i < 9; ++i) {
    bomb += "  l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int j = 0; j < 10; ++j) bomb += std::string(j ? ", " : "") + "*l" + std::to_string(i - 1);
    bomb += "]\n";
  }
  Write(dir + "/bomb.yaml", Slurp(kCircle) + bomb);
  ExpectRefused(RunCmd("export " + dir + "/bomb.yaml --format json --out " + dir + "/x.json"),
                {"bomb.yaml", "expands to more than"}, "alias bomb (export)");
  // The same bomb in a deployment file given to --check.
  {
    std::string ros = "node:\n  ros__parameters:\n    provenance:\n";
    std::istringstream in(bomb);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) ros += "    " + line + "\n";
    Write(dir + "/bomb_ros.yaml", ros);
  }
  ExpectRefused(RunCmd("export --check " + dir + "/bomb_ros.yaml --disturbance-bound 0,0"),
                {"bomb_ros.yaml", "expands to more than"}, "alias bomb (--check)");

  // A sinusoid far above the output grid's Nyquist rate (pi / 0.01 s = 314 rad/s).
  ExpectRefused(RunCmd("simulate " + kCircle + " -q --out " + dir +
                       "/s --set 'disturbance={type: sinusoid, amplitude: [0.1, "
                       "0.1], frequency: [3.0e6, 1.0]}'"),
                {"disturbance.frequency[0]", "pi / simulation.sample_time", "3e+06"},
                "sinusoid 3e6 rad/s");
  ExpectRefused(
      RunCmd("simulate " + kCircle + " -q --out " + dir +
             "/s --set 'disturbance={type: noise, std_dev: [0.1, 0.1], bandwidth: 1.0e5}'"),
      {"disturbance.bandwidth"}, "noise bandwidth 1e5 rad/s");

  // A reference CSV whose header has 300 000 columns: refused at the header, not compared
  // pairwise.
  {
    std::string header = "t,x,y";
    for (int i = 0; i < 300000; ++i) header += ",c" + std::to_string(i);
    Write(dir + "/wide.csv", header + "\n");
    Write(dir + "/wide.yaml", "reference: {type: csv, file: wide.csv}\n");
    ExpectRefused(RunCmd("simulate " + dir + "/wide.yaml -q --out " + dir + "/w"),
                  {"wide.csv:1", "300003 columns", "limit"}, "wide CSV");
    // Below the cap a duplicate is still found (by a hash set).
    Write(dir + "/dup.csv", "t,x,y,q,r,q\n0,0,0,0,0,0\n");
    Write(dir + "/dup.yaml", "reference: {type: csv, file: dup.csv}\n");
    ExpectRefused(RunCmd("simulate " + dir + "/dup.yaml -q --out " + dir + "/w"),
                  {"dup.csv:1", "'q' appears twice", "columns 4 and 6"}, "duplicate column");
  }

  // Counts beyond campaign's limits, and negative counts, refused with the text typed.
  ExpectRefused(RunCmd("paper-tables --seeds 2000000000 -q --out " + dir + "/pt"),
                {"--seeds", "2000000000"}, "paper-tables --seeds");
  const std::string campaign = SourcePath("configs/campaign/circle_spread.yaml");
  ExpectRefused(RunCmd("campaign " + campaign + " --batch -1 -q --out " + dir + "/c"),
                {"--batch", "'-1'"}, "--batch -1");
  ExpectRefused(RunCmd("simulate " + campaign + " --sample -1 -q --out " + dir + "/c"),
                {"--sample", "'-1'"}, "--sample -1");
  ExpectRefused(RunCmd("campaign " + campaign + " --threads -1 -q --out " + dir + "/c"),
                {"--threads", "found -1"}, "--threads -1");
  ExpectRefused(RunCmd("tune " + SourcePath("configs/tune/paper.yaml") + " --threads -1 -q --out " +
                       dir + "/t"),
                {"--threads", "found -1"}, "tune --threads -1");
}

// verify with neuron gains that make the margin search's runs settle beyond any horizon (A =
// 1e-9) or the loop very stiff (k4 = 1e6): the work of every run is bounded, the search stops
// and says so. (A few seconds of bounded work, not a hang: the hang bound is 30 s.)
TEST(HostileInputs, VerifyMarginSearchIsBounded) {
  const std::string dir = TempDir("hostile-verify");
  for (const std::string set :
       {"controller.dynamic.neuron4.A=1.0e-9", "controller.dynamic.neuron4.A=1.0e-5"}) {
    const CommandResult r = RunCmd("verify " + kCircle + " --set " + set +
                                   " --disturbance-bound 0.5,0.5 --out " + dir + "/v");
    EXPECT_NE(r.exit_code, 137) << set << ": hung\n" << r.output;
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 2) << set << "\n" << r.output;
    EXPECT_NE(r.output.find("settling time beyond the horizon"), std::string::npos) << set << "\n"
                                                                                    << r.output;
  }
}

// ---------------------------------------------------------------------------------------------
// A result folder is always the old run or the new one.

TEST(HostileInputs, AKilledReRunLeavesTheOldResultWhole) {
  const std::string dir = TempDir("hostile-rerun");
  const std::string out = dir + "/out";
  ASSERT_EQ(RunCmd("simulate " + kCircle + " -q --out " + out).exit_code, 0);
  const std::string old_summary = Slurp(out + "/summary.json");
  const std::string old_config = Slurp(out + "/config.resolved.yaml");
  // A stale temporary folder of a run that no longer exists (pid 999999 on this host) is
  // removed by the next run into the same folder.
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  std::string h = host;
  for (char& c : h)
    if (c == '/' || c == '-') c = '_';
  const std::string stale = dir + "/.out.tmp-" + h + "-999999";
  Write(stale + "/trajectory.csv", "t\n");

  // A longer re-run (5e4 output rows of 5000 s, about a second here), killed while it runs.
  const std::string pid_file = dir + "/pid";
  ASSERT_EQ(
      std::system(("(" + std::string(BIOTRACK_BINARY) + " simulate " + kCircle +
                   " -q --set simulation.duration=5000 --set simulation.sample_time=0.1 --out " +
                   out + " > " + dir + "/log 2>&1 & echo $! > " + pid_file + ")")
                      .c_str()),
      0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const pid_t pid = static_cast<pid_t>(std::stol(Slurp(pid_file)));
  kill(pid, SIGKILL);
  for (int i = 0; i < 200 && kill(pid, 0) == 0; ++i) {
    waitpid(pid, nullptr, WNOHANG);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Either the old run (killed in time) or the new one (it finished first), never a mix.
  const std::string summary = Slurp(out + "/summary.json");
  const std::string config = Slurp(out + "/config.resolved.yaml");
  const bool old = summary == old_summary && config == old_config;
  const bool fresh = summary != old_summary && config != old_config;
  EXPECT_TRUE(old || fresh) << "a mix of two runs in " << out;

  // The next run replaces the folder as a whole and leaves no temporaries beside it.
  ASSERT_EQ(
      RunCmd("simulate " + kCircle + " -q --set simulation.duration=10 --out " + out).exit_code, 0);
  EXPECT_NE(Slurp(out + "/config.resolved.yaml").find("duration: 10"), std::string::npos);
  EXPECT_FALSE(fs::exists(stale)) << "the stale temporary folder stayed";
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".out.tmp-"), std::string::npos)
        << e.path() << " stayed";
  // A folder that also holds a file of the user's is never replaced: written into file by file,
  // the user's file stays.
  Write(dir + "/mixed/notes.txt", "mine");
  ASSERT_EQ(RunCmd("simulate " + kCircle + " -q --out " + dir + "/mixed").exit_code, 0);
  ASSERT_EQ(RunCmd("simulate " + kCircle + " -q --out " + dir + "/mixed").exit_code, 0);
  EXPECT_EQ(Slurp(dir + "/mixed/notes.txt"), "mine");
  EXPECT_TRUE(fs::exists(dir + "/mixed/summary.json"));
  // --out naming a file is refused, the file untouched.
  Write(dir + "/file", "keep");
  ExpectRefused(RunCmd("simulate " + kCircle + " -q --out " + dir + "/file"), {"is a file"},
                "--out file");
  EXPECT_EQ(Slurp(dir + "/file"), "keep");
}

// ---------------------------------------------------------------------------------------------
// Wrong answers that looked right.

TEST(HostileInputs, InputsThatGaveWrongAnswersAreRefused) {
  const std::string dir = TempDir("hostile-wrong");
  // A reference CSV that covers 0-1 s (or 100-102 s) of a 20 s run.
  Write(dir + "/short.csv", "t,x,y\n0,0,0\n0.5,0.5,0\n1,1,0\n");
  Write(dir + "/late.csv", "t,x,y\n100,0,0\n101,1,0\n102,2,0\n");
  for (const char* f : {"short", "late"}) {
    Write(dir + "/" + f + ".yaml", std::string("reference: {type: csv, file: ") + f + ".csv}\n");
    ExpectRefused(RunCmd("simulate " + dir + "/" + f + ".yaml -q --out " + dir + "/o"),
                  {std::string(f) + ".csv", "covers t =", "not extrapolated"}, f);
  }

  // Conditions: a chained comparison, and conditions that are not numbers at the base gains.
  const std::vector<std::pair<std::string, std::string>> conditions = {
      {"1 < k4 < 1.8", "chains comparisons"},
      {"(k4 > 1) < 2", "chains comparisons"},
      {"k4 > 1/0", "at the base gains"},
      {"sqrt(-1) < k4", "at the base gains"},
  };
  for (const auto& [cond, word] : conditions) {
    Write(dir + "/c.yaml",
          Problem("constraints: {conditions: [\"k4 > 0.1\", \"" + cond + "\"]}\n"));
    ExpectRefused(RunCmd("tune " + dir + "/c.yaml -q --out " + dir + "/t"),
                  {"c.yaml:", "constraints.conditions[1]", word}, cond);
  }
  // Chains inside && are fine: each side holds one comparison.
  Write(
      dir + "/ok.yaml",
      Problem(
          "constraints: {conditions: [\"k4 > 0.1 && k4 < 20\", \"(k4 > 0.1) && (k1 > 0.1)\"]}\n"));
  {
    const CommandResult r = RunCmd("evaluate " + dir + "/ok.yaml -q");
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 2) << r.output;  // read, then run
  }

  // ISE weights whose cost cannot be finite.
  Write(dir + "/w.yaml", Problem("", "{ise: {e1: 1.0e308, e2: 1.0, e3: 1.0}}"));
  ExpectRefused(RunCmd("tune " + dir + "/w.yaml -q --out " + dir + "/t"),
                {"objective.ise.e1", "[0, 1e100]"}, "ISE weight 1e308");

  // Deployment files: quoted numbers, !!str, JSON strings; a second biotrack node.
  const CommandResult ex = RunCmd("export " + kCircle + " --format ros2 --out " + dir + "/d.yaml");
  ASSERT_EQ(ex.exit_code, 0) << ex.output;
  const std::string ros = Slurp(dir + "/d.yaml");
  ASSERT_NE(ros.find("k4: 1.0"), std::string::npos) << ros;
  const std::string check = " --disturbance-bound 0.5,0.5 --scope dynamic";
  ASSERT_EQ(RunCmd("export --check " + dir + "/d.yaml" + check).exit_code, 0);
  for (const std::string q : {"k4: \"1.0\"", "k4: '1.0'", "k4: !!str 1.0"}) {
    Write(dir + "/q.yaml", Replace(ros, "k4: 1.0", q));
    ExpectRefused(RunCmd("export --check " + dir + "/q.yaml" + check),
                  {"q.yaml", "controller.dynamic.k4", "\"1.0\"", "unquoted"}, q);
  }
  ASSERT_EQ(RunCmd("export " + kCircle + " --format json --out " + dir + "/d.json").exit_code, 0);
  {
    nlohmann::json j = nlohmann::json::parse(Slurp(dir + "/d.json"));
    j["parameters"]["controller"]["dynamic"]["k4"] = "1.0";
    Write(dir + "/q.json", j.dump(2));
    ExpectRefused(RunCmd("export --check " + dir + "/q.json" + check),
                  {"q.json", "controller.dynamic.k4", "\"1.0\""}, "JSON string");
  }
  {
    // Two nodes with biotrack parameters: the second (k4 = 0.01) must not pass unchecked.
    ASSERT_EQ(RunCmd("export " + kCircle + " --format ros2 --node second --out " + dir + "/b.yaml")
                  .exit_code,
              0);
    Write(dir + "/two.yaml", ros + Replace(Slurp(dir + "/b.yaml"), "k4: 1.0", "k4: 0.01"));
    ExpectRefused(RunCmd("export --check " + dir + "/two.yaml" + check),
                  {"two.yaml", "biotrack_controller and second", "both carry biotrack parameters"},
                  "two nodes");
  }
  // A key that is a list (valid YAML, no parameter name): a message, not a library error.
  Write(dir + "/key.yaml", "? [a, b]\n: {ros__parameters: {controller: {}}}\n");
  {
    const CommandResult r = RunCmd("export --check " + dir + "/key.yaml" + check);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output.find("bad conversion"), std::string::npos) << r.output;
  }
}

// ---------------------------------------------------------------------------------------------
// Messages.

TEST(HostileInputs, MessagesNameWhatIsWrong) {
  const std::string dir = TempDir("hostile-messages");
  // A second YAML document.
  Write(dir + "/two.yaml", "robot: {mass: 5}\n---\nrobot: {mass: 6}\n");
  ExpectRefused(RunCmd("simulate " + dir + "/two.yaml -q --out " + dir + "/o"),
                {"two.yaml:3", "second YAML document"}, "second document");
  // An unknown subcommand is named.
  ExpectRefused(RunCmd("frobnicate"), {"unknown subcommand 'frobnicate'", "simulate"},
                "frobnicate");
  ExpectRefused(RunCmd("simulat " + kCircle), {"did you mean 'simulate'"}, "simulat");
  // verify --claims with a folder that does not exist.
  ExpectRefused(
      RunCmd("verify --claims --paper-configs " + dir + "/nonexistent -q --out " + dir + "/cl"),
      {"--paper-configs", "no such folder"}, "paper-configs");
  // verify --claims with a --set it would ignore.
  ExpectRefused(RunCmd("verify --claims --set robot.mass=-1 -q --out " + dir + "/cl2"),
                {"takes no --set"}, "claims --set");
  // simulate -q on a diverging run still prints its status line.
  {
    const CommandResult r =
        RunCmd("simulate " + kCircle + " -q --out " + dir +
               "/div --set 'disturbance={type: constant, value: [4000.0, 4000.0]}' --set "
               "simulation.divergence_threshold=50");
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find("status diverged"), std::string::npos) << r.output;
  }
  // A campaign block error names the line of the key in the file.
  {
    std::string config = Slurp(SourcePath("configs/campaign/circle_spread.yaml"));
    const std::string key = "plant.inertia: {normal: [0.1, 0.01]}";
    const size_t at = config.find(key);
    ASSERT_NE(at, std::string::npos);
    const long line = 1 + std::count(config.begin(), config.begin() + static_cast<long>(at), '\n');
    config = Replace(config, key, "plant.inertia: {normal: [0.1, -0.01]}");
    Write(dir + "/camp.yaml", config);
    const CommandResult r =
        RunCmd("campaign " + dir + "/camp.yaml --samples 2 -q --out " + dir + "/camp");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("line " + std::to_string(line) + ")"), std::string::npos) << r.output;
  }
  // A 100 Hz noise log stamped with Unix time is uniform (steps judged against 0.01 s plus the
  // 2e-7 s the stamps resolve); one scaled by 1e90 (the outside test flooded the terminal with
  // Ceres warnings at 1e300) is refused naming the scale.
  {
    const CommandResult sim =
        RunCmd("simulate " + SourcePath("configs/paper/estimation_normal_kf_ukf.yaml") +
               " -q --out " + dir + "/line");
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
    std::istringstream in(Slurp(dir + "/line/velocity_log.csv"));
    std::string line, unix_log, scaled;
    std::getline(in, line);
    unix_log = scaled = line + "\n";
    long k = 0;
    while (std::getline(in, line)) {
      const auto comma = line.find(',');
      char t[64];
      std::snprintf(t, sizeof t, "%.2f", 1.7e9 + 0.01 * static_cast<double>(k));
      unix_log += t + line.substr(comma) + "\n";
      const auto last = line.rfind(',');
      char big[64];
      std::snprintf(big, sizeof big, "%.17g", 1e90 * std::stod(line.substr(last + 1)));
      scaled += line.substr(0, last) + "," + big + "\n";
      ++k;
    }
    Write(dir + "/unix.csv", unix_log);
    Write(dir + "/scaled.csv", scaled);
    const CommandResult u = RunCmd(
        "fit-noise " + dir + "/unix.csv --model velocity" + " --config " +
        SourcePath("configs/paper/estimation_normal_kf_ukf.yaml") + " -q --out " + dir + "/fit");
    EXPECT_EQ(u.exit_code, 0) << u.output;
    ExpectRefused(RunCmd("fit-noise " + dir + "/scaled.csv --model velocity" + " --config " +
                         SourcePath("configs/paper/estimation_normal_kf_ukf.yaml") + " -q --out " +
                         dir + "/f2"),
                  {"scaled.csv:", "omega_meas", "scaled"}, "1e90 log");
  }
  // What export writes, --check reads: a provenance 400 maps deep.
  {
    std::string prov = "provenance:\n  deep: ";
    for (int i = 0; i < 400; ++i) prov += "{a: ";
    prov += "1";
    for (int i = 0; i < 400; ++i) prov += "}";
    Write(dir + "/deep.yaml", Slurp(kCircle) + prov + "\n");
    for (const char* format : {"json", "ros2", "header"}) {
      const std::string file = dir + "/deep." + format;
      const CommandResult w =
          RunCmd("export " + dir + "/deep.yaml --format " + format + " --out " + file);
      ASSERT_EQ(w.exit_code, 0) << format << ": " << w.output;
      const CommandResult c =
          RunCmd("export --check " + file + " --disturbance-bound 0.5,0.5 --scope dynamic");
      EXPECT_EQ(c.exit_code, 0) << format << ": " << c.output;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// evaluate --params-file: what is not a file of JSON lines is refused with a message, a line that
// is not a parameter set leaves an error object in its place; never a crash or raw library text.

TEST(HostileInputs, EvaluateParamsFileRefusesWhatIsNotJsonLines) {
  const std::string dir = TempDir("hostile-params-file");
  const std::string eval = "evaluate " + SourcePath("configs/tune/paper.yaml") + " --params-file ";
  ExpectRefused(RunCmd(eval + dir + "/missing.jsonl"),
                {"--params-file", "missing.jsonl", "cannot read", "No such file"}, "missing file");
  ExpectRefused(RunCmd(eval + dir), {"--params-file", dir, "is a directory"}, "a directory");
  // Every stdout line of these must be a JSON object: a result or {"line", "error"}.
  const auto objects = [](const std::string& out) {
    std::vector<nlohmann::json> v;
    std::istringstream in(out);
    for (std::string l; std::getline(in, l);)
      if (!l.empty() && l[0] == '{') v.push_back(nlohmann::json::parse(l));
    return v;
  };
  {
    // Binary: 64 KiB of fixed pseudo-random bytes (NULs, invalid UTF-8, some newlines).
    std::string bytes;
    uint32_t s = 12345;
    for (int i = 0; i < 65536; ++i) {
      s = s * 1664525u + 1013904223u;
      bytes.push_back(static_cast<char>(s >> 24));
    }
    Write(dir + "/binary.dat", bytes);
    for (const char* threads : {" --threads 1", " --threads 2"}) {
      const CommandResult r = RunCmd(eval + dir + "/binary.dat" + threads);
      ExpectRefused(r, {"--params-file", "binary.dat", "lines refused"}, "binary file");
      const std::vector<nlohmann::json> v = objects(r.output);
      EXPECT_GT(v.size(), 100u);  // about 65536/256 lines, minus the blank ones
      for (const nlohmann::json& j : v) EXPECT_TRUE(j.contains("error")) << j.dump();
    }
  }
  {
    // A 4 MiB line (refused without being kept), then a good one that still runs.
    const std::string good = R"({"controller.dynamic.k4": 1.2})";
    Write(dir + "/huge.jsonl",
          "{\"controller.dynamic.k4\": " + std::string(4 << 20, '1') + "}\n" + good + "\n");
    const CommandResult r = RunCmd(eval + dir + "/huge.jsonl");
    ExpectRefused(r, {"1 of 2 lines refused (line 1)"}, "huge line");
    const std::vector<nlohmann::json> v = objects(r.output);
    ASSERT_EQ(v.size(), 2u) << r.output;
    EXPECT_EQ(v[0]["line"], 1);
    EXPECT_NE(v[0]["error"].get<std::string>().find("line longer than"), std::string::npos);
    EXPECT_TRUE(v[1].contains("cost")) << v[1].dump();
  }
  // An empty input is no work, not an error.
  EXPECT_EQ(RunCmd(eval + "/dev/null").exit_code, 0);
}

}  // namespace
}  // namespace biotrack
