#pragma once
// One shard of a Monte Carlo campaign into a folder, one definition for `biotrack campaign` and
// Python's campaign(): the shard's part table and manifest (campaign/campaign_files.h) written
// as samples finish, on a thread of their own so workers never wait for the disk; a re-run of
// the same shard into the same folder resumes, keeping the rows it finished (after checking
// that they belong to this campaign); a stop request ends it cleanly with every finished row
// kept; and a shard that holds every sample writes what `merge` would (campaign.csv,
// summary.json).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "biotrack/campaign/campaign.h"
#include "biotrack/campaign/campaign_files.h"

namespace biotrack::workflows {

/// The lock file a shard run holds, in its folder, from checking the folder's shard count until
/// its manifest exists (a run with another count that starts at the same time waits for it).
inline constexpr char kClaimLockName[] = "campaign.lock";

struct ShardOptions {
  std::string out;                     ///< the folder
  std::string config_file;             ///< the manifest's config
  std::vector<std::string> arguments;  ///< the manifest's arguments (--set K=V, --seed N)
  std::uint64_t samples = 0;           ///< of the whole campaign
  Shard shard;
  int threads = 1;
  std::uint64_t batch = 16;                 ///< rows between writes of the part files
  std::optional<std::uint64_t> stop_after;  ///< testing aid: stop after this many fresh samples
  std::function<bool()> should_stop;        ///< polled between samples (a signal, Ctrl-C)
  /// Called once before the samples run: how many are left, of how many, already done.
  std::function<void(size_t todo, size_t in_shard, size_t already)> on_start;
  /// Called with every finished sample (one call at a time): rows done, failures so far.
  std::function<void(const SampleOutcome&, std::uint64_t done, std::uint64_t failures)> on_done;
  std::function<void(const std::string&)> warn;  ///< a warning for the user
};

struct ShardResult {
  std::string table_path, manifest_path;
  std::uint64_t in_shard = 0, done = 0, failures = 0;
  bool stopped = false;                  ///< should_stop or stop_after ended it early
  std::optional<MergedCampaign> merged;  ///< when the shard holds every sample and finished
};

/// `biotrack merge INPUTS --out OUT`, for the command and Python alike: the part tables found
/// under `inputs` (folders or part files) merged (MergeParts: InputError naming every missing or
/// incomplete part), and campaign.csv and summary.json written into `out` as one result (a folder
/// that also holds other files, such as the parts themselves, keeps them). `warn` hears of parts
/// run by different builds, before anything is written.
struct MergeResult {
  MergedCampaign merged;
  size_t parts = 0;
};
MergeResult MergeCampaignParts(const std::vector<std::string>& inputs, const std::string& out,
                               const std::function<void(const std::string&)>& warn);

/// Runs the shard of `base` as above. InputError for part files of another campaign; a write
/// error or a sample's exception propagates after the rows finished so far are written.
ShardResult RunCampaignShard(const SimConfig& base, const CampaignSpec& spec,
                             const ShardOptions& options);

}  // namespace biotrack::workflows
