// The campaign library (docs/config.md): the campaign block's parser, the per-sample draws
// and configs, the thread pool, the part-table rows and their statistics.
#include "biotrack/campaign/campaign.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "biotrack/campaign/campaign_files.h"
#include "biotrack/core/error.h"
#include "biotrack/workflows/campaign_shard.h"
#include "biotrack/workflows/run_files.h"
#include "test_util.h"

namespace biotrack {
namespace {

using testing::SourcePath;

CampaignSpec Spec(const std::string& yaml) {
  return ParseCampaignSpec(YAML::Load(yaml), "test: campaign");
}

// The shipped example, cut to 2 s so a run costs about a millisecond.
SimConfig ExampleConfig(const std::vector<std::string>& sets = {}) {
  std::vector<Override> o{ParseOverride("simulation.duration=2")};
  for (const auto& s : sets) o.push_back(ParseOverride(s));
  return LoadSimConfig(SourcePath("configs/campaign/circle_spread.yaml"), o);
}

std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

double Cell(const std::string& s) { return std::stod(s); }

TEST(CampaignSpec, ReadsEachDistributionAndShape) {
  const CampaignSpec s = Spec(
      "{samples: 12, vary: {robot.mass: {uniform: [4, 6]}, disturbance.value: {normal: [[0, 1], "
      "[0.2, 0.1]]}, controller.dynamic.law: {choice: [smc, bioinspired_smc]}, reference.center: "
      "{choice: [[1, 2], [3, 4]]}}}");
  ASSERT_EQ(s.vary.size(), 4u);
  EXPECT_EQ(*s.samples, 12u);
  EXPECT_EQ(s.vary[0].kind, VariedKey::Kind::kUniform);
  EXPECT_EQ(s.vary[0].dim, 0);
  EXPECT_EQ(s.vary[1].kind, VariedKey::Kind::kNormal);
  EXPECT_EQ(s.vary[1].dim, 2);
  EXPECT_EQ(s.vary[1].b, (std::vector<double>{0.2, 0.1}));
  EXPECT_EQ(s.vary[2].words, (std::vector<std::string>{"smc", "bioinspired_smc"}));
  EXPECT_EQ(s.vary[3].dim, 2);
  // Columns in the order written; a list key gets one column per element.
  EXPECT_EQ(VariedColumns(s),
            (std::vector<std::string>{"robot.mass", "disturbance.value[0]", "disturbance.value[1]",
                                      "controller.dynamic.law", "reference.center[0]",
                                      "reference.center[1]"}));
}

TEST(CampaignSpec, NestedKeysAreDottedKeys) {
  // --set campaign.vary.robot.mass={uniform: [4, 6]} builds nested maps; they mean robot.mass.
  const CampaignSpec s = Spec(
      "{vary: {robot: {mass: {uniform: [4, 6]}, inertia: {normal: [1, 0.1]}}, seed2: {choice: "
      "[1]}}}");
  ASSERT_EQ(s.vary.size(), 3u);
  EXPECT_EQ(s.vary[0].key, "robot.mass");
  EXPECT_EQ(s.vary[1].key, "robot.inertia");
  YAML::Node root = YAML::Load("{campaign: {vary: {robot.mass: {uniform: [4, 6]}}}}");
  ApplyOverride(root, ParseOverride("campaign.vary.robot.inertia={normal: [0.1, 0.01]}"));
  EXPECT_EQ(VariedColumns(ParseCampaignSpec(root["campaign"], "x")),
            (std::vector<std::string>{"robot.mass", "robot.inertia"}));
}

TEST(CampaignSpec, RefusesBadBlocksNamingTheKey) {
  struct Case {
    const char* yaml;
    const char* expect;
  };
  for (const Case& c : std::vector<Case>{
           {"{vary: {robot.mass: {unifrom: [4, 6]}}}", "did you mean 'uniform'"},
           {"{vary: {robot.mass: {uniform: [6, 4]}}}", "campaign.vary.robot.mass.uniform"},
           {"{vary: {robot.mass: {normal: [5, -1]}}}", "std must be >= 0"},
           {"{vary: {robot.mass: {normal: [[5, 1], 0.1]}}}", "same shape"},
           {"{vary: {robot.mass: {uniform: [4, x]}}}", "found 'x'"},
           {"{vary: {robot.mass: {choice: [1, smc]}}}", "all numbers or all words"},
           {"{vary: {robot.mass: {choice: []}}}", "non-empty list"},
           {"{vary: {robot.mass: {uniform: [4, 6], normal: [5, 1]}}}", "one distribution"},
           {"{vary: {seed: {uniform: [1, 2]}}}", "not seed"},
           {"{vary: {}}", "campaign.vary"},
           {"{vary: {robot: {mass: {unifrom: [4, 6]}}}}",
            "campaign.vary.robot.mass (line 1): unknown distribution 'unifrom'"},
           {"{vary: {robot.mass: {uniform: [4, 6]}, robot: {mass: {normal: [5, 1]}}}}",
            "appears twice"},
           {"{vary: {robot.mass: {uniform: [4, 6]}}, sample: 3}", "did you mean 'samples'"},
           {"{vary: {robot.mass: {uniform: [4, 6]}}, samples: 0}", "whole number >= 1"},
       }) {
    const std::string msg = ErrorOf([&] { Spec(c.yaml); });
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.yaml << " -> " << msg;
  }
}

TEST(CampaignSpec, ChecksKeysAndRangesAgainstTheConfig) {
  const SimConfig base = ExampleConfig();
  auto check = [&](const std::string& yaml) {
    return ErrorOf([&] { ValidateCampaignSpec(Spec(yaml), base, "cfg.yaml"); });
  };
  // A misspelt key is caught by the config reader, with its "did you mean".
  EXPECT_NE(check("{vary: {robot.mas: {uniform: [4, 6]}}}").find("did you mean 'mass'"),
            std::string::npos);
  // A scalar distribution on a list key, and the reverse.
  EXPECT_NE(check("{vary: {disturbance.value: {uniform: [0, 1]}}}").find("list of 2"),
            std::string::npos);
  EXPECT_NE(check("{vary: {robot.mass: {uniform: [[4, 4], [6, 6]]}}}").find("single value"),
            std::string::npos);
  // A range the key cannot take: the lower bound is tried and refused with the key's rule.
  const std::string range = check("{vary: {robot.mass: {uniform: [-1, 6]}}}");
  EXPECT_NE(range.find("campaign.vary.robot.mass"), std::string::npos) << range;
  EXPECT_NE(range.find("> 0"), std::string::npos) << range;
  EXPECT_NE(check("{vary: {controller.dynamic.law: {choice: [smc, bsmc]}}}").find("bsmc"),
            std::string::npos);
  EXPECT_EQ(check("{vary: {controller.dynamic.law: {choice: [smc, bioinspired_smc]}}}"),
            "(no error)");
  // The shipped block passes.
  EXPECT_EQ(ErrorOf([&] { CampaignSpecFromConfig(base, "cfg.yaml"); }), "(no error)");
  SimConfig plain = base;
  plain.campaign_yaml.clear();
  EXPECT_NE(
      ErrorOf([&] { CampaignSpecFromConfig(plain, "cfg.yaml"); }).find("expected a campaign block"),
      std::string::npos);
}

TEST(CampaignDraws, DependOnlyOnSeedSampleAndKey) {
  const CampaignSpec both =
      Spec("{vary: {robot.mass: {uniform: [4, 6]}, robot.inertia: {normal: [0.1, 0.01]}}}");
  const CampaignSpec mass = Spec("{vary: {robot.mass: {uniform: [4, 6]}}}");
  for (std::uint64_t k : {0u, 1u, 17u, 1000u}) {
    const SampleDraw a = DrawSample(both, 7, k);
    EXPECT_EQ(a.cells, DrawSample(both, 7, k).cells);
    EXPECT_EQ(a.seed, SampleSeed(7, k));
    // A key's values do not depend on which other keys vary.
    EXPECT_EQ(a.cells[0], DrawSample(mass, 7, k).cells[0]);
    EXPECT_NE(a.cells[0], DrawSample(mass, 8, k).cells[0]);
  }
  EXPECT_NE(DrawSample(mass, 7, 0).cells, DrawSample(mass, 7, 1).cells);
}

// Sanity of the distributions over many samples k (each k draws from its own stream). Bounds are
// 4 standard errors: a correct sampler fails one with probability about 6e-5 for a random seed,
// and the seed here is fixed, so the test is deterministic.
TEST(CampaignDraws, DistributionsHaveTheirMoments) {
  const CampaignSpec s = Spec(
      "{vary: {robot.mass: {uniform: [4, 6]}, disturbance.value: {normal: [[1, -2], [0.5, 3]]}, "
      "controller.dynamic.law: {choice: [smc, bioinspired_smc, x3]}}}");
  const int n = 4000;
  double sum_u = 0, min_u = 1e9, max_u = -1e9;
  double sum[2] = {0, 0}, sq[2] = {0, 0};
  std::map<std::string, int> counts;
  for (int k = 0; k < n; ++k) {
    const SampleDraw d = DrawSample(s, 1, k);
    const double u = Cell(d.cells[0]);
    sum_u += u;
    min_u = std::min(min_u, u);
    max_u = std::max(max_u, u);
    for (int i = 0; i < 2; ++i) {
      const double x = Cell(d.cells[1 + i]);
      sum[i] += x;
      sq[i] += x * x;
    }
    ++counts[d.cells[3]];
  }
  EXPECT_GE(min_u, 4.0);
  EXPECT_LT(max_u, 6.0);
  // Uniform on [4, 6): mean 5, std 2 / sqrt(12); n = 4000 samples reach within 2 % of both ends.
  EXPECT_NEAR(sum_u / n, 5.0, 4 * (2 / std::sqrt(12.0)) / std::sqrt(n));
  EXPECT_LT(min_u, 4.04);
  EXPECT_GT(max_u, 5.96);
  const double mean[2] = {1, -2}, sd[2] = {0.5, 3};
  for (int i = 0; i < 2; ++i) {
    const double m = sum[i] / n;
    const double var = (sq[i] - n * m * m) / (n - 1);
    EXPECT_NEAR(m, mean[i], 4 * sd[i] / std::sqrt(n));
    // The sample variance of a normal has standard error sigma^2 sqrt(2 / (n - 1)).
    EXPECT_NEAR(var, sd[i] * sd[i], 4 * sd[i] * sd[i] * std::sqrt(2.0 / (n - 1)));
  }
  ASSERT_EQ(counts.size(), 3u);
  for (const auto& [word, c] : counts)  // binomial(n, 1/3): std sqrt(n p (1 - p))
    EXPECT_NEAR(c, n / 3.0, 4 * std::sqrt(n * (1.0 / 3) * (2.0 / 3))) << word;
}

TEST(CampaignSampleConfig, AppliesTheDrawAndTheSeed) {
  const SimConfig base = ExampleConfig();
  const CampaignSpec spec = CampaignSpecFromConfig(base, "cfg");
  const SampleDraw d = DrawSample(spec, base.seed, 5);
  const SimConfig c = SampleConfig(base, spec, 5);
  // The example varies the plant; the controller's model stays the config's robot.
  EXPECT_EQ(c.plant.mass, Cell(d.cells[0]));  // shortest round-trip text: exact
  EXPECT_EQ(c.plant.inertia, Cell(d.cells[1]));
  EXPECT_EQ(c.plant.wheel_radius, Cell(d.cells[2]));
  EXPECT_EQ(c.robot.mass, base.robot.mass);
  EXPECT_EQ(c.robot.inertia, base.robot.inertia);
  EXPECT_EQ(c.disturbance.value[0], Cell(d.cells[3]));
  EXPECT_EQ(c.disturbance.value[1], Cell(d.cells[4]));
  EXPECT_EQ(c.seed, SampleSeed(base.seed, 5));
  EXPECT_TRUE(c.campaign_yaml.empty());
  EXPECT_EQ(c.controller.dynamic.k4, base.controller.dynamic.k4);
  EXPECT_EQ(c.simulation.duration, 2.0);
}

TEST(CampaignSampleConfig, AValueTheKeyRefusesNamesKeyAndSample) {
  SimConfig base = ExampleConfig();
  base.campaign_yaml = "{vary: {robot.mass: {normal: [1, 10]}}}";
  const CampaignSpec spec = CampaignSpecFromConfig(base, "cfg");
  std::uint64_t k = 0;
  while (Cell(DrawSample(spec, base.seed, k).cells[0]) > 0) ++k;
  const std::string msg = ErrorOf([&] { SampleConfig(base, spec, k); });
  EXPECT_NE(msg.find("campaign.vary.robot.mass"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(sample " + std::to_string(k) + ")"), std::string::npos) << msg;
  // In a run such a sample is a row with status invalid_sample, not an abort.
  const auto out = RunSamples(base, spec, {k, k + 1000}, {});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].result.status, RunStatus::kInvalidSample);
  EXPECT_NE(CampaignRow(out[0], false).find(",nan,"), std::string::npos);
}

TEST(CampaignRun, SerialThreadedAndAnyOrderGiveTheSameRows) {
  const SimConfig base = ExampleConfig();
  const CampaignSpec spec = CampaignSpecFromConfig(base, "cfg");
  std::vector<std::uint64_t> ks;
  for (std::uint64_t k = 0; k < 24; ++k) ks.push_back(k);
  RunSamplesOptions serial;
  const auto a = RunSamples(base, spec, ks, serial);
  RunSamplesOptions threaded;
  threaded.threads = 3;
  int calls = 0;
  threaded.on_done = [&](const SampleOutcome&) { ++calls; };
  std::vector<std::uint64_t> reversed(ks.rbegin(), ks.rend());
  const auto b = RunSamples(base, spec, reversed, threaded);
  EXPECT_EQ(calls, 24);
  ASSERT_EQ(a.size(), 24u);
  ASSERT_EQ(b.size(), 24u);
  std::set<std::string> distinct;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].draw.sample, i);
    EXPECT_EQ(CampaignRow(a[i], false), CampaignRow(b[i], false)) << "sample " << i;
    EXPECT_EQ(a[i].result.status, RunStatus::kOk);
    distinct.insert(CampaignRow(a[i], false).substr(CampaignRow(a[i], false).find(',')));
  }
  EXPECT_EQ(distinct.size(), 24u);  // the samples really differ
  // Each metric cell is the value of the same name in summary.json (no swapped accessors).
  const nlohmann::json summary = SummaryJson(a[3].result);
  const std::vector<std::string> header = CampaignColumns(spec, false);
  std::vector<std::string> cells;
  std::stringstream row(CampaignRow(a[3], false));
  for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
  ASSERT_EQ(cells.size(), header.size());
  for (const std::string& name : MetricColumns(false)) {
    const size_t j = std::find(header.begin(), header.end(), name) - header.begin();
    const size_t dot = name.find('.');
    const double expected =
        dot == std::string::npos
            ? summary["metrics"][name].get<double>()
            : summary["metrics"][name.substr(0, dot)][name.substr(dot + 1)].get<double>();
    EXPECT_EQ(Cell(cells[j]), expected) << name;
  }
  // A fresh single run of the sample's config gives the same row (what simulate --sample does).
  SampleOutcome fresh;
  fresh.draw = DrawSample(spec, base.seed, 9);
  fresh.result = Simulate(SampleConfig(base, spec, 9), NoTrajectory());
  EXPECT_EQ(CampaignRow(fresh, false), CampaignRow(a[9], false));
}

TEST(CampaignRun, StopsWhenAsked) {
  const SimConfig base = ExampleConfig();
  const CampaignSpec spec = CampaignSpecFromConfig(base, "cfg");
  int done = 0;
  RunSamplesOptions o;
  o.on_done = [&](const SampleOutcome&) { ++done; };
  o.should_stop = [&] { return done >= 3; };
  EXPECT_EQ(RunSamples(base, spec, {0, 1, 2, 3, 4, 5}, o).size(), 3u);
}

TEST(CampaignShards, TwoShardCountsStartingAtOnceCannotBothRun) {
  // Run A (shard 0 of 2) starts while the folder's claim is held (as by a run B of 1 shard that
  // is between its check and its manifest); B's manifest appears; when the claim is let go, A
  // sees it and refuses. Without the claim, A would have checked the empty folder at once and
  // run beside B's parts.
  const SimConfig base = ExampleConfig();
  const CampaignSpec spec = CampaignSpecFromConfig(base, "cfg");
  workflows::ShardOptions one;
  one.out = testing::TempDir("claim_one");
  one.samples = 4;
  one.shard = Shard{0, 1};
  workflows::RunCampaignShard(base, spec, one);  // B's manifest, made elsewhere
  const std::string dir = testing::TempDir("claim_race");
  const int fd = ::open((dir + "/" + workflows::kClaimLockName).c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  workflows::ShardOptions two = one;
  two.out = dir;
  two.shard = Shard{0, 2};
  std::string refused;
  std::thread a([&] {
    try {
      workflows::RunCampaignShard(base, spec, two);
    } catch (const InputError& e) {
      refused = e.what();
    }
  });
  // A waits at the claim: a run that did not wait would have written its manifest within a few
  // milliseconds (its two samples cost about one each), far inside 0.3 s.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(std::filesystem::exists(dir + "/part-0-of-2.json"));
  std::filesystem::copy_file(one.out + "/part-0-of-1.json", dir + "/part-0-of-1.json");
  ::close(fd);  // lets A go
  a.join();
  EXPECT_NE(refused.find("run in 1 shards; this run is part-0-of-2"), std::string::npos) << refused;
  EXPECT_FALSE(std::filesystem::exists(dir + "/part-0-of-2.csv"));
}

TEST(CampaignFiles, MetricColumnsAreSummaryJsonsMetricsFlattened) {
  // The row's metric columns must be exactly summary.json's metrics (without the sample count)
  // and rmse: a metric added to one and not the other fails here.
  SimulationResult r;
  r.trajectory.estimation = true;
  const nlohmann::json j = SummaryJson(r);
  std::set<std::string> expected;
  for (const auto& [group, value] : j["metrics"].items()) {
    if (group == "samples") continue;
    if (value.is_object())
      for (const auto& [leaf, x] : value.items()) expected.insert(group + "." + leaf);
    else
      expected.insert(group);
  }
  for (const auto& [leaf, x] : j["rmse"].items()) expected.insert("rmse." + leaf);
  const auto cols = MetricColumns(true);
  EXPECT_EQ(std::set<std::string>(cols.begin(), cols.end()), expected);
  EXPECT_EQ(MetricColumns(false).size(), cols.size() - 5);
  // Each column reads its own field: set distinct values and read them back by name.
  r.metrics.ise.e2 = 2.5;
  r.metrics.max_step.tau_r = 7.25;
  r.rmse.theta = 0.125;
  EXPECT_EQ(*MetricByName(r, "ise.e2"), 2.5);
  EXPECT_EQ(*MetricByName(r, "max_step.tau_r"), 7.25);
  EXPECT_EQ(*MetricByName(r, "rmse.theta"), 0.125);
  EXPECT_EQ(*MetricByName(r, "ise.e1"), 0.0);
  EXPECT_FALSE(MetricByName(r, "ise.e4").has_value());
}

TEST(CampaignFiles, QuantileInterpolatesOrderStatistics) {
  // Type 7: position q (n - 1) between order statistics; for 1..5, q = 0.05 -> 1 + 0.2.
  const std::vector<double> x = {1, 2, 3, 4, 5};
  EXPECT_DOUBLE_EQ(Quantile(x, 0.0), 1);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.05), 1.2);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.5), 3);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.95), 4.8);
  EXPECT_DOUBLE_EQ(Quantile(x, 1.0), 5);
  EXPECT_DOUBLE_EQ(Quantile({7}, 0.95), 7);
}

TEST(CampaignFiles, ConfigHashIdentifiesConfigAndSampleCount) {
  const SimConfig a = ExampleConfig();
  EXPECT_EQ(ConfigHash(a, 48), ConfigHash(ExampleConfig(), 48));
  EXPECT_NE(ConfigHash(a, 48), ConfigHash(a, 49));
  EXPECT_NE(ConfigHash(a, 48), ConfigHash(ExampleConfig({"controller.dynamic.k4=2"}), 48));
  EXPECT_NE(ConfigHash(a, 48), ConfigHash(ExampleConfig({"seed=2"}), 48));
  EXPECT_EQ(ConfigHash(a, 48).size(), 16u);
}

TEST(CampaignFiles, ShardsPartitionTheSamples) {
  std::vector<int> seen(50, 0);
  for (std::uint64_t i = 0; i < 7; ++i)
    for (std::uint64_t k : ShardSamples(50, {i, 7})) {
      EXPECT_EQ(k % 7, i);
      ++seen[k];
    }
  for (int c : seen) EXPECT_EQ(c, 1);
  EXPECT_EQ((Shard{2, 3}).Name(), "part-2-of-3");
}

TEST(CampaignFiles, ShardComesFromFlagsThenSchedulers) {
  auto env = [](std::map<std::string, std::string> vars) {
    return [vars](const char* n) -> const char* {
      const auto it = vars.find(n);
      return it == vars.end() ? nullptr : it->second.c_str();
    };
  };
  auto is = [](Shard s, std::uint64_t i, std::uint64_t n) { return s.index == i && s.count == n; };
  EXPECT_TRUE(is(ResolveShard({}, {}, env({})), 0, 1));
  EXPECT_TRUE(is(ResolveShard(2, 5, env({{"SLURM_ARRAY_TASK_ID", "1"}})), 2, 5));
  EXPECT_TRUE(
      is(ResolveShard({}, {}, env({{"SLURM_ARRAY_TASK_ID", "3"}, {"SLURM_ARRAY_TASK_COUNT", "4"}})),
         3, 4));
  // --array=1-4: the index counts from SLURM_ARRAY_TASK_MIN.
  EXPECT_TRUE(is(ResolveShard({}, {},
                              env({{"SLURM_ARRAY_TASK_ID", "4"},
                                   {"SLURM_ARRAY_TASK_MIN", "1"},
                                   {"SLURM_ARRAY_TASK_COUNT", "4"}})),
                 3, 4));
  EXPECT_TRUE(
      is(ResolveShard({}, {}, env({{"JOB_COMPLETION_INDEX", "2"}, {"BIOTRACK_SHARD_COUNT", "3"}})),
         2, 3));
  EXPECT_TRUE(is(ResolveShard({}, 6, env({{"JOB_COMPLETION_INDEX", "5"}})), 5, 6));
  EXPECT_TRUE(is(ResolveShard({}, {},
                              env({{"SLURM_ARRAY_TASK_ID", "3"},
                                   {"SLURM_ARRAY_TASK_COUNT", "4"},
                                   {"SLURM_ARRAY_TASK_STEP", "1"}})),
                 3, 4));
  for (const auto& [fn, expect] : std::vector<std::pair<std::function<void()>, std::string>>{
           {[&] { ResolveShard(1, {}, env({})); }, "needs --shard-count"},
           {[&] { ResolveShard(3, 3, env({})); }, "must be < the shard count 3"},
           {[&] {
              ResolveShard({}, {}, env({{"JOB_COMPLETION_INDEX", "0"}}));
            },
            "BIOTRACK_SHARD_COUNT"},
           {[&] {
              ResolveShard({}, {},
                           env({{"SLURM_ARRAY_TASK_ID", "x1"}, {"SLURM_ARRAY_TASK_COUNT", "2"}}));
            },
            "SLURM_ARRAY_TASK_ID: expected a whole number"},
           {[&] { ResolveShard({}, 2, env({})); }, "needs --shard-index"},
           // --array=0-30:2 would run every other shard only.
           {[&] {
              ResolveShard({}, {},
                           env({{"SLURM_ARRAY_TASK_ID", "2"},
                                {"SLURM_ARRAY_TASK_COUNT", "16"},
                                {"SLURM_ARRAY_TASK_STEP", "2"}}));
            },
            "SLURM_ARRAY_TASK_STEP is 2"},
       }) {
    const std::string msg = ErrorOf(fn);
    EXPECT_NE(msg.find(expect), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace biotrack
