// biotrack campaign CONFIG / biotrack merge DIR...: Monte Carlo runs over a config's campaign
// block, shardable across a scheduler's tasks, and their merge (docs/config.md).

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include "biotrack/campaign/campaign.h"
#include "biotrack/campaign/campaign_files.h"
#include "biotrack/core/error.h"
#include "biotrack/workflows/campaign_shard.h"
#include "common.h"
#include "count_option.h"

namespace biotrack::app {

namespace {

std::atomic<int> g_signal{0};
// The first SIGINT/SIGTERM asks for a clean stop; a second one kills as usual.
extern "C" void OnSignal(int sig) {
  g_signal.store(sig);
  std::signal(sig, SIG_DFL);
}

struct CampaignArgs {
  std::string config;
  CommonOptions common;
  std::optional<std::uint64_t> samples;
  int threads = 0;
  std::optional<std::uint64_t> shard_index;
  std::optional<std::uint64_t> shard_count;
  std::uint64_t batch = 16;
  std::optional<std::uint64_t> stop_after;
};

struct MergeArgs {
  std::vector<std::string> inputs;
  CommonOptions common;
};

// Progress on stderr: one refreshed line on a terminal, JSON lines otherwise (for log files).
class Progress {
 public:
  Progress(std::string part, std::uint64_t total, std::uint64_t done, bool quiet)
      : part_(std::move(part)),
        total_(total),
        start_done_(done),
        quiet_(quiet),
        tty_(isatty(fileno(stderr)) != 0),
        start_(Clock::now()),
        last_(start_) {}

  void Update(std::uint64_t done, std::uint64_t failed, bool final) {
    if (quiet_) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (!final && since < (tty_ ? 0.2 : 2.0)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const std::uint64_t fresh = done - start_done_;
    const double left = fresh > 0 ? elapsed / fresh * static_cast<double>(total_ - done) : -1;
    if (tty_) {
      std::fprintf(stderr, "\r%s: %llu/%llu samples (%.0f%%), %llu failed, %.1f s", part_.c_str(),
                   static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_),
                   total_ ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0,
                   static_cast<unsigned long long>(failed), elapsed);
      if (left >= 0 && !final) std::fprintf(stderr, ", ~%.0f s left   ", left);
      if (final) std::fprintf(stderr, "              \n");
    } else {
      std::fprintf(stderr,
                   "{\"event\":\"progress\",\"part\":\"%s\",\"done\":%llu,\"total\":%llu,"
                   "\"failed\":%llu,\"elapsed_s\":%.3f,\"remaining_s\":%.3f}\n",
                   part_.c_str(), static_cast<unsigned long long>(done),
                   static_cast<unsigned long long>(total_), static_cast<unsigned long long>(failed),
                   elapsed, left >= 0 ? left : 0.0);
    }
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string part_;
  std::uint64_t total_, start_done_;
  bool quiet_, tty_;
  Clock::time_point start_, last_;
};

int RunCampaign(const CampaignArgs& a) {
  const SimConfig base = LoadConfigWithOptions(a.config, a.common);
  const CampaignSpec spec = CampaignSpecFromConfig(base, a.config);
  const std::uint64_t samples = a.samples ? *a.samples : spec.samples.value_or(0);
  if (samples == 0)
    throw InputError(a.samples
                         ? "--samples: must be >= 1, found 0"
                         : "--samples: expected the number of samples (or campaign.samples in " +
                               a.config + "), found none");
  const int threads = ResolveThreads(a.threads);
  if (a.batch < 1) throw InputError("--batch: must be >= 1, found 0");
  const Shard shard =
      ResolveShard(a.shard_index, a.shard_count, [](const char* n) { return std::getenv(n); });
  CheckCampaignSamples(samples, shard, "--samples");
  const std::string dir = a.common.OutDir("campaign");
  workflows::ShardOptions o;
  o.out = dir;
  o.config_file = a.config;
  for (const auto& s : a.common.sets) {
    o.arguments.push_back("--set");
    o.arguments.push_back(s);
  }
  if (a.common.seed) {
    o.arguments.push_back("--seed");
    o.arguments.push_back(std::to_string(*a.common.seed));
  }
  o.samples = samples;
  o.shard = shard;
  o.threads = threads;
  o.batch = a.batch;
  o.stop_after = a.stop_after;
  o.warn = [](const std::string& w) { std::fprintf(stderr, "warning: %s\n", w.c_str()); };
  std::unique_ptr<Progress> progress;
  o.on_start = [&](size_t todo, size_t in_shard, size_t already) {
    if (!a.common.quiet())
      std::fprintf(stderr, "%s: %zu of %zu samples to run (%zu already done), %d thread%s\n",
                   shard.Name().c_str(), todo, in_shard, already, threads, threads == 1 ? "" : "s");
    progress = std::make_unique<Progress>(shard.Name(), in_shard, already, a.common.quiet());
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
  };
  o.should_stop = [] { return g_signal.load() != 0; };
  o.on_done = [&](const SampleOutcome&, std::uint64_t done, std::uint64_t failures) {
    progress->Update(done, failures, false);
  };
  const workflows::ShardResult r = workflows::RunCampaignShard(base, spec, o);
  progress->Update(r.done, r.failures, true);
  if (!a.common.quiet())
    std::printf("%s: %zu/%zu samples done (%llu failed); wrote %s/%s.{csv,json}\n",
                shard.Name().c_str(), static_cast<size_t>(r.done), static_cast<size_t>(r.in_shard),
                static_cast<unsigned long long>(r.failures), dir.c_str(), shard.Name().c_str());
  if (r.merged && !a.common.quiet())
    std::printf("the shard covers all %zu samples: wrote %s/{campaign.csv,summary.json}\n",
                static_cast<size_t>(r.in_shard), dir.c_str());
  if (const int sig = g_signal.load()) {
    std::fprintf(stderr, "stopped by signal %d; re-run the same command to finish the shard\n",
                 sig);
    return 128 + sig;
  }
  if (r.stopped) {
    std::fprintf(stderr,
                 "%s stopped before its end (--stop-after): %zu of %zu samples done; re-run the "
                 "same command to finish it (exit %d)\n",
                 shard.Name().c_str(), static_cast<size_t>(r.done), static_cast<size_t>(r.in_shard),
                 kExitIncomplete);
    return kExitIncomplete;
  }
  return kExitOk;
}

int RunMerge(const MergeArgs& a) {
  const std::string dir = a.common.OutDir("merge");
  const workflows::MergeResult r = workflows::MergeCampaignParts(
      a.inputs, dir,
      [](const std::string& w) { std::fprintf(stderr, "warning: %s\n", w.c_str()); });
  const MergedCampaign& m = r.merged;
  if (!a.common.quiet()) {
    std::printf(
        "merged %llu samples from %zu part%s (%llu failed); wrote %s/{campaign.csv,summary.json}\n",
        static_cast<unsigned long long>(m.samples), r.parts, r.parts == 1 ? "" : "s",
        static_cast<unsigned long long>(m.failures), dir.c_str());
    for (const auto& w : m.summary["worst_samples"])
      if (w.contains("status"))
        std::printf("  sample %llu %s: %s\n",
                    static_cast<unsigned long long>(w["sample"].get<std::uint64_t>()),
                    w["status"].get<std::string>().c_str(), w["replay"].get<std::string>().c_str());
  }
  return kExitOk;
}

}  // namespace

void RegisterCampaign(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<CampaignArgs>();
  CLI::App* sub = root.add_subcommand(
      "campaign",
      "Run N sampled variations of CONFIG (its `campaign: {vary: ...}` block) and write one row "
      "per "
      "sample to --out/part-<i>-of-<n>.csv with its manifest part-<i>-of-<n>.json. A re-run skips "
      "the samples already done.");
  sub->add_option("config", args->config, "Simulation config (YAML) with a campaign block")
      ->required();
  sub->add_option("--samples", args->samples,
                  "Number of samples N (default: the block's `samples`)")
      ->check(CountValidator(kMaxCampaignSamples));
  AddThreadsOption(sub, &args->threads);
  sub->add_option("--shard-index", args->shard_index,
                  "This shard i: runs the samples k with k mod n = i (needs --shard-count)")
      ->check(CountValidator());
  sub->add_option("--shard-count", args->shard_count,
                  "Number of shards n (default: SLURM_ARRAY_TASK_COUNT, or BIOTRACK_SHARD_COUNT "
                  "with JOB_COMPLETION_INDEX)")
      ->check(CountValidator());
  sub->add_option("--batch", args->batch,
                  "Write the part file after every this many finished samples (default 16)")
      ->check(CountValidator());
  sub->add_option("--stop-after", args->stop_after,
                  "Stop after this many newly finished samples (at least; the samples in flight "
                  "finish too); a re-run continues. For jobs with a wall-time limit")
      ->check(CountValidator());
  AddCommonOptions(sub, &args->common);
  sub->footer(
      "Without --shard-index the shard comes from SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN and "
      "SLURM_ARRAY_TASK_COUNT (Slurm job arrays) or JOB_COMPLETION_INDEX with --shard-count or "
      "BIOTRACK_SHARD_COUNT (Kubernetes Indexed Jobs); else it is shard 0 of 1. SIGINT/SIGTERM "
      "stop after the samples in flight and keep what is done. See docs/scale-out.md.\n"
      "Without sharding (one shard of all samples) it also writes --out/campaign.csv and "
      "--out/summary.json, as `merge` does.\n"
      "Example:\n  biotrack campaign configs/campaign/circle_spread.yaml --samples 240 "
      "--threads 2 --out runs/mc\n"
      "  biotrack merge runs/mc --out runs/mc-merged\n"
      "Exit codes: 0 ok (failed samples are data, counted in the table), 1 bad input, 5 the "
      "shard stopped before its end (--stop-after; re-run to finish), 128+N stopped by signal "
      "N.");
  commands->push_back({sub, [args]() { return RunCampaign(*args); }});
}

void RegisterMerge(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<MergeArgs>();
  CLI::App* sub = root.add_subcommand(
      "merge",
      "Merge the part tables of a campaign (folders of part-<i>-of-<n>.csv, or the files): checks "
      "one config hash and that every sample is there exactly once, writes --out/campaign.csv "
      "(sorted by sample) and --out/summary.json (quantiles, worst cases, failures, replay "
      "commands).");
  sub->add_option("inputs", args->inputs, "Campaign output folders or part tables")->required();
  AddCommonOptions(sub, &args->common, kOptOut);  // the parts carry their campaign's config
  sub->footer(
      "Example:\n  biotrack merge runs/mc-0 runs/mc-1 runs/mc-2 --out runs/mc\n"
      "Exit codes: 0 ok, 1 mixed campaigns, missing or duplicated samples, bad files.");
  commands->push_back({sub, [args]() { return RunMerge(*args); }});
}

}  // namespace biotrack::app
