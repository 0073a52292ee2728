// `biotrack campaign` and `biotrack merge` end to end (docs/config.md): the same samples give
// the same bytes however they ran (serial, threads, shards in separate processes, resumed), and
// merge refuses what is not exactly one campaign.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "biotrack/campaign/campaign_files.h"
#include "test_util.h"

namespace biotrack {
namespace {

using testing::RunBiotrack;
using testing::SourcePath;
using testing::TempDir;

// The shipped example cut to 2 s per run (about a millisecond each).
const std::string kConfig = SourcePath("configs/campaign/circle_spread.yaml");
const std::string kShort = " --set simulation.duration=2 ";

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string l; std::getline(s, l);) lines.push_back(l);
  return lines;
}

// Runs biotrack with extra environment variables (through the shell, like RunBiotrack).
testing::CommandResult RunWithEnv(const std::string& env, const std::string& args) {
  testing::CommandResult r;
  const std::string cmd = "env " + env + " " + std::string(BIOTRACK_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string Campaign(const std::string& out, const std::string& extra) {
  const auto r =
      RunBiotrack("campaign " + kConfig + kShort + "--samples 48 --out " + out + " " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.output;
}

TEST(CampaignCli, SerialThreadedAndShardedAndMergedAgreeRowForRow) {
  const std::string dir = TempDir("campaign-agree");
  Campaign(dir + "/serial", "--threads 1");
  Campaign(dir + "/threaded", "--threads 2");
  // Three shards as three processes at once, as a scheduler would run them.
  const std::string shards =
      "( for i in 0 1 2; do " + std::string(BIOTRACK_BINARY) + " campaign " + kConfig + kShort +
      "--samples 48 --shard-index $i --shard-count 3 --out " + dir + "/parts -q & done; wait )";
  ASSERT_EQ(std::system(shards.c_str()), 0);
  const auto m = RunBiotrack("merge " + dir + "/parts --out " + dir + "/merged");
  ASSERT_EQ(m.exit_code, 0) << m.output;

  const std::string serial = Read(dir + "/serial/part-0-of-1.csv");
  EXPECT_EQ(Lines(serial).size(), 49u);
  EXPECT_EQ(Read(dir + "/threaded/part-0-of-1.csv"), serial);
  EXPECT_EQ(Read(dir + "/merged/campaign.csv"), serial);
  // A one-shard campaign covering every sample writes the merged files itself, the same as
  // `merge` of the three shards; a shard of three does not.
  EXPECT_EQ(Read(dir + "/serial/campaign.csv"), serial);
  EXPECT_EQ(nlohmann::json::parse(Read(dir + "/serial/summary.json"))["metrics"],
            nlohmann::json::parse(Read(dir + "/merged/summary.json"))["metrics"]);
  EXPECT_FALSE(std::filesystem::exists(dir + "/parts/summary.json"));
  // Each shard holds exactly its k mod 3 rows.
  for (int i = 0; i < 3; ++i) {
    const auto t = ReadPartTable(dir + "/parts/part-" + std::to_string(i) + "-of-3.csv");
    EXPECT_EQ(t.rows.size(), 16u);
    for (const auto& [k, row] : t.rows) EXPECT_EQ(k % 3, static_cast<std::uint64_t>(i));
  }
  const auto manifest = nlohmann::json::parse(Read(dir + "/parts/part-1-of-3.json"));
  EXPECT_EQ(manifest["samples_done"], 16);
  EXPECT_EQ(manifest["complete"], true);
  EXPECT_EQ(manifest["config_hash"],
            nlohmann::json::parse(Read(dir + "/serial/part-0-of-1.json"))["config_hash"]);

  // summary.json: statistics of the merged table; recompute one from the CSV.
  const auto s = nlohmann::json::parse(Read(dir + "/merged/summary.json"));
  EXPECT_EQ(s["samples"], 48);
  EXPECT_EQ(s["failures"], 0);
  const auto t = ReadPartTable(dir + "/merged/campaign.csv");
  const size_t col = std::find(t.header.begin(), t.header.end(), "ise.e1") - t.header.begin();
  double sum = 0, worst = 0;
  std::uint64_t worst_k = 0;
  for (const auto& [k, row] : t.rows) {
    std::vector<std::string> cells;
    std::stringstream ss(row);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    const double x = std::stod(cells[col]);
    sum += x;
    if (x > worst) worst = x, worst_k = k;
  }
  EXPECT_NEAR(s["metrics"]["ise.e1"]["mean"].get<double>(), sum / 48, 1e-12 * sum);
  EXPECT_EQ(s["metrics"]["ise.e1"]["worst"].get<double>(), worst);
  EXPECT_EQ(s["metrics"]["ise.e1"]["worst_sample"], worst_k);
  EXPECT_LE(s["metrics"]["ise.e1"]["p05"].get<double>(),
            s["metrics"]["ise.e1"]["p50"].get<double>());
  EXPECT_LE(s["metrics"]["ise.e1"]["p50"].get<double>(),
            s["metrics"]["ise.e1"]["p95"].get<double>());

  // The replay command of the worst sample reproduces its row's metrics exactly.
  std::string replay;
  for (const auto& w : s["worst_samples"])
    if (w["sample"] == worst_k) replay = w["replay"];
  ASSERT_NE(replay.find("--sample " + std::to_string(worst_k)), std::string::npos) << replay;
  ASSERT_NE(replay.find("--set simulation.duration=2"), std::string::npos) << replay;
  const auto sim =
      RunBiotrack(replay.substr(std::string("biotrack ").size()) + " -q --out " + dir + "/replay");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto summary = nlohmann::json::parse(Read(dir + "/replay/summary.json"));
  EXPECT_EQ(summary["metrics"]["ise"]["e1"].get<double>(), worst);
}

TEST(CampaignCli, AStoppedShardResumesToTheSameTable) {
  const std::string dir = TempDir("campaign-resume");
  Campaign(dir + "/full", "-q");
  const std::string full = Read(dir + "/full/part-0-of-1.csv");
  // Stopped after a batch: the part file holds what finished and the manifest says so.
  // One thread: --stop-after stops exactly there (more threads finish the samples in flight).
  // It exits 5, not 0: a scheduler's afterok dependency must not start the merge yet.
  const auto stopped = RunBiotrack("campaign " + kConfig + kShort + "--samples 48 --out " + dir +
                                   "/r --batch 4 --stop-after 8 --threads 1 -q");
  EXPECT_EQ(stopped.exit_code, 5) << stopped.output;
  EXPECT_NE(stopped.output.find("stopped before its end"), std::string::npos) << stopped.output;
  EXPECT_EQ(ReadPartTable(dir + "/r/part-0-of-1.csv").rows.size(), 8u);
  auto manifest = nlohmann::json::parse(Read(dir + "/r/part-0-of-1.json"));
  EXPECT_EQ(manifest["samples_done"], 8);
  EXPECT_EQ(manifest["complete"], false);
  const auto again = Campaign(dir + "/r", "--threads 2");
  EXPECT_NE(again.find("40 of 48 samples to run (8 already done)"), std::string::npos) << again;
  EXPECT_EQ(Read(dir + "/r/part-0-of-1.csv"), full);

  // Rows lost (a shard killed before its last batch): only those are run again. A kept row is
  // marked so that recomputing it would show.
  std::vector<std::string> lines = Lines(full);
  std::string cut;
  const std::string marked = std::regex_replace(lines[1], std::regex(",ok$"), ",marked");
  for (size_t i = 0; i < lines.size(); ++i)
    if (i != 4 && i != 30) cut += (i == 1 ? marked : lines[i]) + "\n";
  Write(dir + "/r/part-0-of-1.csv", cut);
  const auto third = Campaign(dir + "/r", "");
  EXPECT_NE(third.find("2 of 48 samples to run"), std::string::npos) << third;
  const std::vector<std::string> resumed = Lines(Read(dir + "/r/part-0-of-1.csv"));
  ASSERT_EQ(resumed.size(), lines.size());
  EXPECT_EQ(resumed[1], marked);
  for (size_t i = 2; i < lines.size(); ++i) EXPECT_EQ(resumed[i], lines[i]) << "line " << i;

  // The same folder with another campaign's config is refused, not mixed.
  const auto other =
      RunBiotrack("campaign " + kConfig + kShort +
                  "--set controller.dynamic.k4=2 --samples 48 -q --out " + dir + "/r");
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_NE(other.output.find("belongs to another campaign"), std::string::npos) << other.output;
}

TEST(CampaignCli, AShardKilledWithSigkillResumes) {
  // A real kill -9 once the part file holds two rows (--batch 1 writes it after every sample),
  // then a re-run with another thread count: the table equals an uninterrupted run's. Full 20 s
  // runs, so 120 samples take far longer than the 10 ms polling step: the kill lands mid-run.
  const std::string dir = TempDir("campaign-sigkill");
  const std::string cmd =
      std::string(BIOTRACK_BINARY) + " campaign " + kConfig + " --samples 120 -q ";
  const std::string killed = "( " + cmd + "--batch 1 --out " + dir +
                             "/k & p=$!; for i in $(seq 1000); do " + "[ \"$(wc -l < " + dir +
                             "/k/part-0-of-1.csv 2>/dev/null || echo 0)\" -ge 3 ] && break; " +
                             "sleep 0.01; done; kill -9 $p; wait $p; echo $? > " + dir + "/rc )";
  ASSERT_EQ(std::system(killed.c_str()), 0);
  EXPECT_EQ(Read(dir + "/rc"), "137\n");
  const size_t kept = ReadPartTable(dir + "/k/part-0-of-1.csv").rows.size();
  EXPECT_GE(kept, 2u);
  EXPECT_LT(kept, 120u);
  ASSERT_EQ(std::system((cmd + "--threads 2 --out " + dir + "/k").c_str()), 0);
  ASSERT_EQ(std::system((cmd + "--threads 2 --out " + dir + "/full").c_str()), 0);
  EXPECT_EQ(Read(dir + "/k/part-0-of-1.csv"), Read(dir + "/full/part-0-of-1.csv"));
}

TEST(CampaignCli, MergeRefusesMixedCampaignsAndMissingOrDuplicatedSamples) {
  const std::string dir = TempDir("campaign-merge-errors");
  const std::string base = "campaign " + kConfig + kShort + "--samples 12 -q --shard-count 3 ";
  ASSERT_EQ(RunBiotrack(base + "--shard-index 0 --out " + dir + "/a").exit_code, 0);
  ASSERT_EQ(RunBiotrack(base + "--shard-index 1 --out " + dir + "/a").exit_code, 0);
  ASSERT_EQ(RunBiotrack(base + "--shard-index 2 --out " + dir + "/b --set controller.dynamic.k4=2")
                .exit_code,
            0);

  const auto mixed = RunBiotrack("merge " + dir + "/a " + dir + "/b --out " + dir + "/m");
  EXPECT_EQ(mixed.exit_code, 1);
  EXPECT_NE(mixed.output.find("config hashes differ"), std::string::npos) << mixed.output;
  EXPECT_NE(mixed.output.find(dir + "/b/part-2-of-3.csv"), std::string::npos) << mixed.output;

  const auto missing = RunBiotrack("merge " + dir + "/a --out " + dir + "/m");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("missing 4 samples: 2, 5, 8, 11"), std::string::npos)
      << missing.output;

  const auto twice =
      RunBiotrack("merge " + dir + "/a " + dir + "/a/part-1-of-3.csv --out " + dir + "/m");
  EXPECT_EQ(twice.exit_code, 1);
  EXPECT_NE(twice.output.find("duplicated 4 samples: 1, 4, 7, 10"), std::string::npos)
      << twice.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/m/campaign.csv"));

  // A truncated part table is named with its line.
  std::string text = Read(dir + "/a/part-0-of-3.csv");
  Write(dir + "/a/part-0-of-3.csv", text.substr(0, text.size() - 10));
  const auto truncated = RunBiotrack("merge " + dir + "/a --out " + dir + "/m");
  EXPECT_EQ(truncated.exit_code, 1);
  EXPECT_NE(truncated.output.find("part-0-of-3.csv:5: the last line has no newline"),
            std::string::npos)
      << truncated.output;
}

TEST(CampaignCli, ShardFromSchedulerEnvironment) {
  const std::string dir = TempDir("campaign-env");
  const std::string args = "campaign " + kConfig + kShort + "--samples 12 -q --out " + dir;
  auto slurm =
      RunWithEnv("SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_COUNT=3", args);
  ASSERT_EQ(slurm.exit_code, 0) << slurm.output;
  EXPECT_EQ(ReadPartTable(dir + "/part-1-of-3.csv").rows.size(), 4u);
  // Another shard count needs another folder (the parts of one campaign share one count).
  auto k8s = RunWithEnv("JOB_COMPLETION_INDEX=0 BIOTRACK_SHARD_COUNT=2", args + "/k8s");
  ASSERT_EQ(k8s.exit_code, 0) << k8s.output;
  EXPECT_EQ(ReadPartTable(dir + "/k8s/part-0-of-2.csv").rows.size(), 6u);
  auto bad = RunWithEnv("JOB_COMPLETION_INDEX=0", args);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("BIOTRACK_SHARD_COUNT"), std::string::npos) << bad.output;
}

TEST(CampaignCli, EstimationCampaignFromSetAddsRmseAndReportsProgress) {
  // A campaign block given with --set on a sampled config with filters: rmse columns follow the
  // metrics; progress is JSON lines when stderr is not a terminal.
  const std::string dir = TempDir("campaign-estimation");
  const auto r =
      RunBiotrack("campaign " + SourcePath("configs/paper/noisy_line_bb_bsmc.yaml") +
                  " --set simulation.duration=1 --set 'campaign={vary: {noise.velocity.meas_cov: "
                  "{uniform: [[1e-4, 1e-4], [3e-4, 2e-4]]}}}' --samples 4 --threads 2 --out " +
                  dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(
      r.output.find("{\"event\":\"progress\",\"part\":\"part-0-of-1\",\"done\":4,\"total\":4"),
      std::string::npos)
      << r.output;
  const auto t = ReadPartTable(dir + "/part-0-of-1.csv");
  EXPECT_EQ(t.header[2], "noise.velocity.meas_cov[0]");
  EXPECT_EQ(t.header[t.header.size() - 2], "rmse.theta");
  for (const auto& [k, row] : t.rows) EXPECT_EQ(row.substr(row.rfind(',') + 1), "ok");
}

TEST(CampaignCli, TheGnuParallelExampleOfTheDocsRuns) {
  // Runs the block marked `test: gnu-parallel` in docs/scale-out.md as written, with a short
  // config and few samples, then checks it against one serial process.
  const std::string doc = Read(SourcePath("docs/scale-out.md"));
  const auto marker = doc.find("<!-- test: gnu-parallel -->");
  ASSERT_NE(marker, std::string::npos);
  const auto begin = doc.find("```bash\n", marker) + 8;
  const std::string block = doc.substr(begin, doc.find("```", begin) - begin);
  const std::string dir = TempDir("campaign-parallel");
  std::string config = Read(kConfig);
  config = std::regex_replace(config, std::regex("duration: 20.0"), "duration: 2.0");
  Write(dir + "/short.yaml", config);
  Write(dir + "/example.sh", block);
  const std::string bin = std::filesystem::path(BIOTRACK_BINARY).parent_path().string();
  const std::string cmd = "cd " + dir + " && PATH=" + bin +
                          ":$PATH CONFIG=short.yaml SAMPLES=30 SHARDS=3 " +
                          "OUT=runs/mc bash -eu example.sh > log.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << Read(dir + "/log.txt");
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(
        std::filesystem::exists(dir + "/runs/mc-parts/part-" + std::to_string(i) + "-of-3.json"));
  const auto serial =
      RunBiotrack("campaign " + dir + "/short.yaml --samples 30 -q --out " + dir + "/serial");
  ASSERT_EQ(serial.exit_code, 0) << serial.output;
  EXPECT_EQ(Read(dir + "/runs/mc/campaign.csv"), Read(dir + "/serial/part-0-of-1.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/runs/mc/summary.json"));
}

TEST(CampaignCli, RecoveryNamesEveryLostShardAndRefusesTheTraps) {
  const std::string dir = TempDir("campaign-recovery");
  const std::string out = dir + "/parts";
  // A --set whose value has spaces: the commands merge prints must quote it to run.
  const std::string spaced = " --set 'disturbance={type: constant, value: [0.0, 0.0]}' ";
  auto shard = [&](int i, const std::string& extra) {
    return RunBiotrack("campaign " + kConfig + kShort + spaced + "--samples 48 --shard-index " +
                       std::to_string(i) + " --shard-count 4 --out " + out + " -q " + extra);
  };
  ASSERT_EQ(shard(1, "").exit_code, 0);
  ASSERT_EQ(shard(3, "").exit_code, 0);
  ASSERT_EQ(shard(0, "--stop-after 4 --batch 1 --threads 1").exit_code, 5);
  // Parts {0 incomplete, 1, 3}: merge names shard 0 and shard 2, each with its command.
  const auto m = RunBiotrack("merge " + out + " --out " + dir + "/merged");
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_NE(m.output.find("shard 0 of 4 " + out + "/part-0-of-4.csv is incomplete (4 of 12 done)"),
            std::string::npos)
      << m.output;
  EXPECT_NE(m.output.find("shard 2 of 4 has no part files"), std::string::npos) << m.output;
  // Re-running one lost task as a one-task Slurm array would make it shard 0 of 1 (every sample
  // again beside the other parts): refused, naming the count to use.
  const auto trap =
      RunWithEnv("SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_MIN=2 SLURM_ARRAY_TASK_COUNT=1",
                 "campaign " + kConfig + kShort + "--samples 48 -q --out " + out);
  EXPECT_EQ(trap.exit_code, 1) << trap.output;
  EXPECT_NE(trap.output.find("run in 4 shards; this run is part-0-of-1"), std::string::npos)
      << trap.output;
  EXPECT_NE(trap.output.find("--shard-count 4"), std::string::npos) << trap.output;
  // A second run of a shard while one holds its lock refuses instead of computing it twice.
  {
    const int fd = ::open((out + "/part-2-of-4.lock").c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    const auto busy = shard(2, "");
    EXPECT_EQ(busy.exit_code, 1) << busy.output;
    EXPECT_NE(busy.output.find("another run of part-2-of-4 is writing into this folder"),
              std::string::npos)
        << busy.output;
    ::close(fd);
  }
  // The commands merge printed finish the campaign.
  for (const std::string& line : Lines(m.output)) {
    const auto at = line.find(": biotrack campaign ");
    if (at == std::string::npos) continue;
    const auto r = RunBiotrack(line.substr(at + std::string(": biotrack ").size()) + " -q");
    EXPECT_EQ(r.exit_code, 0) << line << "\n" << r.output;
  }
  const auto again = RunBiotrack("merge " + out + " --out " + dir + "/merged -q");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  Campaign(dir + "/one", spaced + "-q");
  EXPECT_EQ(Read(dir + "/merged/campaign.csv"), Read(dir + "/one/campaign.csv"));
}

TEST(CampaignCli, MergeSendsARelativeConfigBackToTheFolderTheShardsRanIn) {
  // A shard run from the config's own folder with a relative path (as a Slurm script in the
  // project folder would); merge, run from elsewhere, prints commands that go there first, and
  // they finish the campaign.
  const std::string dir = TempDir("campaign-relative");
  std::filesystem::copy_file(kConfig, dir + "/spread.yaml");
  const std::string bin = BIOTRACK_BINARY;
  const std::string one = "cd " + dir + " && " + bin + " campaign spread.yaml" + kShort +
                          "--samples 12 --shard-index 1 --shard-count 3 --out parts -q";
  ASSERT_EQ(std::system(one.c_str()), 0);
  const auto m = RunBiotrack("merge " + dir + "/parts --out " + dir + "/merged");
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_NE(m.output.find("cd " + dir + " && biotrack campaign spread.yaml"), std::string::npos)
      << m.output;
  EXPECT_EQ(m.output.find("run the commands from the folder they ran in"), std::string::npos)
      << m.output;
  int replayed = 0;
  for (const std::string& line : Lines(m.output)) {
    const auto at = line.find(": cd ");
    if (at == std::string::npos) continue;
    std::string cmd = line.substr(at + 2);
    cmd.replace(cmd.find("&& biotrack "), std::string("&& biotrack ").size(), "&& " + bin + " ");
    EXPECT_EQ(std::system(("cd / && " + cmd + " -q").c_str()), 0) << cmd;
    ++replayed;
  }
  EXPECT_EQ(replayed, 2);  // shards 0 and 2
  const auto again = RunBiotrack("merge " + dir + "/parts --out " + dir + "/merged -q");
  EXPECT_EQ(again.exit_code, 0) << again.output;
}

}  // namespace
}  // namespace biotrack
