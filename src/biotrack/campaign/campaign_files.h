#pragma once
// The files of a campaign (docs/config.md): shard part tables and manifests, and their merge.
//
//   DIR/part-<i>-of-<n>.csv   header `sample,seed,<varied columns>,<metric columns>,status`, one
//   row
//                             per finished sample of shard i, sorted by sample; numbers in shortest
//                             round-trip form and no timing column, so the same sample gives the
//                             same bytes whatever ran it.
//   DIR/part-<i>-of-<n>.json  {config_hash, tool_version, samples, shard_index, shard_count,
//                             samples_in_shard, samples_done, failures, columns, config, arguments}
//   M/campaign.csv            every part's rows, sorted by sample
//   M/summary.json            per metric: count, mean, p05, p50, p95, min, max, worst (value and
//                             sample); failures; the worst samples with their replay commands.
//
// Every file is written through WriteFileAtomically (a temporary file and a rename).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "biotrack/campaign/campaign.h"

namespace biotrack {

/// The largest sample count a campaign takes (sample indices stay readable), and the largest
/// count one shard runs (a part table stays a few GB at most). Every count read from a command
/// line or a file is held to them.
inline constexpr std::uint64_t kMaxCampaignSamples = 1000000000;
inline constexpr std::uint64_t kMaxSamplesPerShard = 10000000;

/// The metric columns of a row: ise.e1 .. e3, iae.*, final_error.*, max_abs.{vr,wr,v,omega,tau_l,
/// tau_r}, max_step.{vr,wr,tau_l,tau_r}, torque_total_variation, control_energy, and
/// rmse.{v,omega,x,y,theta} when `estimation` (summary.json's metrics, flattened).
std::vector<std::string> MetricColumns(bool estimation);

/// A metric of a result by its column name ("ise.e1", "rmse.theta", ...); nullopt for an unknown
/// name. For objectives over samples (robust tuning): e.g. the 95 % quantile of "ise.e1".
std::optional<double> MetricByName(const SimulationResult& result, const std::string& column);

/// sample, seed, the varied columns, the metric columns, status.
std::vector<std::string> CampaignColumns(const CampaignSpec& spec, bool estimation);

/// One row of a part table, without the newline.
std::string CampaignRow(const SampleOutcome& outcome, bool estimation);

/// Identifies a campaign: a hash (16 hex digits, FNV-1a 64) of the resolved base config's YAML
/// (its own seed, not the samples' seeds) and the sample count.
std::string ConfigHash(const SimConfig& base, std::uint64_t samples);

struct Shard {
  std::uint64_t index = 0;
  std::uint64_t count = 1;
  /// "part-<i>-of-<n>"
  std::string Name() const;
};

/// The samples k < samples with k mod count = index, ascending.
std::vector<std::uint64_t> ShardSamples(std::uint64_t samples, const Shard& shard);
/// How many those are, without listing them.
std::uint64_t ShardSize(std::uint64_t samples, const Shard& shard);
/// A campaign's size as `biotrack campaign` and Python's campaign() accept it: at most
/// kMaxCampaignSamples samples and kMaxSamplesPerShard per shard. InputError naming `name` (the
/// option or argument that gave `samples`) otherwise.
void CheckCampaignSamples(std::uint64_t samples, const Shard& shard, const std::string& name);

struct PartManifest {
  std::string config_hash;
  std::string tool_version;
  std::uint64_t samples = 0;
  Shard shard;
  std::uint64_t samples_in_shard = 0;
  std::uint64_t samples_done = 0;
  std::uint64_t failures = 0;
  std::vector<std::string> columns;
  std::string config;                  ///< the CONFIG path as given to `campaign`
  std::vector<std::string> arguments;  ///< --set/--seed arguments, for the replay command
  /// The folder the shard ran in, where a relative `config` resolves ("" in manifests written
  /// before biotrack recorded it).
  std::string working_directory;
};
nlohmann::ordered_json ManifestJson(const PartManifest& m);
/// Reads a part manifest; InputError naming the file and the field.
PartManifest ReadManifest(const std::string& path);

/// A part table: the header and each row's text by sample.
struct PartTable {
  std::vector<std::string> header;
  std::map<std::uint64_t, std::string> rows;
};
/// Reads a part table strictly: the header, then rows of header.size() cells whose first cell is
/// a sample index; InputError naming the file and line otherwise (a repeated sample too).
PartTable ReadPartTable(const std::string& path);
std::string PartTableText(const std::vector<std::string>& header,
                          const std::map<std::uint64_t, std::string>& rows);

/// The time stamp-free tool version that manifests record: "biotrack <version> (<revision>)".
std::string ToolVersion();

/// The shell command that replays sample k.
std::string ReplayCommand(const PartManifest& m, std::uint64_t k);

struct MergedCampaign {
  std::string csv;                 ///< campaign.csv
  nlohmann::ordered_json summary;  ///< summary.json
  std::uint64_t samples = 0;
  std::uint64_t failures = 0;
};

/// The part tables (*.csv) of `inputs`: folders (every part-*-of-*.csv inside) or part files.
std::vector<std::string> FindPartTables(const std::vector<std::string>& inputs);

/// Merges part tables (each with its manifest beside it). InputError when the manifests disagree
/// on the config hash (naming the files of each hash), the headers differ, or the parts do not
/// cover every sample exactly once (naming the missing and the duplicated samples and where the
/// duplicates are). `worst_listed` bounds how many failed samples get a replay command.
MergedCampaign MergeParts(const std::vector<std::string>& part_tables, size_t worst_listed = 20);

/// Quantile q in [0, 1] of sorted values by linear interpolation between order statistics
/// (Hyndman-Fan type 7, as numpy's default).
double Quantile(const std::vector<double>& sorted, double q);

/// Which shard this process runs. From the flags when given (--shard-index needs --shard-count);
/// otherwise from the scheduler's environment, read through `getenv`:
///  - Slurm job array: index SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN (MIN taken as 0 when
///    unset), count SLURM_ARRAY_TASK_COUNT;
///  - Kubernetes Indexed Job: index JOB_COMPLETION_INDEX, count --shard-count or
///    BIOTRACK_SHARD_COUNT (Kubernetes does not export the completion count);
///  - neither: shard 0 of 1.
/// InputError naming the flag or variable for a missing count, a non-number or index >= count.
Shard ResolveShard(std::optional<std::uint64_t> index, std::optional<std::uint64_t> count,
                   const std::function<const char*(const char*)>& getenv);

}  // namespace biotrack
