#include "biotrack/workflows/campaign_shard.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <regex>
#include <thread>

#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/result_folder.h"

namespace biotrack::workflows {

namespace {

// The status of a row a previous run wrote (read back as text) is its last cell.
bool RowFailed(const std::string& row) {
  RunStatus s = RunStatus::kOk;
  return !ParseRunStatus(std::string_view(row).substr(row.rfind(',') + 1), &s) ||
         s != RunStatus::kOk;
}

// Writes a shard's part table and manifest on a thread of its own, so that the workers never
// wait for the disk (WriteFileAtomically syncs each file). Requests coalesce: rows that finish
// while a write is under way go into the next one. Only one write runs at a time.
class PartWriter {
 public:
  PartWriter(std::string table_path, std::string manifest_path, std::vector<std::string> header,
             PartManifest manifest, std::map<std::uint64_t, std::string> rows)
      : table_path_(std::move(table_path)),
        manifest_path_(std::move(manifest_path)),
        header_(std::move(header)),
        manifest_(std::move(manifest)),
        rows_(std::move(rows)) {
    for (const auto& [k, row] : rows_) failures_ += RowFailed(row);
    std::unique_lock<std::mutex> lock(mutex_);
    WriteLocked(lock);  // the manifest exists from the start, so a resume can check it
    if (error_) std::rethrow_exception(error_);
    thread_ = std::thread([this] { Loop(); });
  }
  ~PartWriter() { StopThread(); }

  /// Adds a finished row; returns (rows done, failures).
  std::pair<std::uint64_t, std::uint64_t> Add(std::uint64_t k, std::string row, bool failed) {
    std::lock_guard<std::mutex> lock(mutex_);
    failures_ += failed;
    rows_[k] = std::move(row);
    return {rows_.size(), failures_};
  }
  void RequestWrite() {
    std::lock_guard<std::mutex> lock(mutex_);
    dirty_ = true;
    wake_.notify_one();
  }
  bool failed() const { return failed_.load(); }
  /// (rows done, failures)
  std::pair<std::uint64_t, std::uint64_t> Counts() {
    std::lock_guard<std::mutex> lock(mutex_);
    return {rows_.size(), failures_};
  }
  /// Stops the thread, writes the final state and rethrows a write error.
  void Finish() {
    StopThread();
    std::unique_lock<std::mutex> lock(mutex_);
    if (!error_) WriteLocked(lock);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void StopThread() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      wake_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
  }
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return dirty_ || stop_; });
      if (stop_ || error_) return;
      dirty_ = false;
      WriteLocked(lock);
    }
  }
  // Builds the texts under the lock, writes them without it.
  void WriteLocked(std::unique_lock<std::mutex>& lock) {
    manifest_.samples_done = rows_.size();
    manifest_.failures = failures_;
    const std::string table = PartTableText(header_, rows_);
    const std::string manifest = ManifestJson(manifest_).dump(2) + "\n";
    lock.unlock();
    std::exception_ptr error;
    try {
      WriteFileAtomically(table_path_, table);
      WriteFileAtomically(manifest_path_, manifest);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !error_) {
      error_ = error;
      failed_ = true;
    }
  }

  const std::string table_path_, manifest_path_;
  const std::vector<std::string> header_;
  PartManifest manifest_;
  std::map<std::uint64_t, std::string> rows_;
  std::uint64_t failures_ = 0;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool dirty_ = false, stop_ = false;
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
  std::thread thread_;
};

// An exclusive lock on DIR/NAME.lock for the life of the object (flock: released when the
// process dies, so a killed run leaves no stale lock). A second run of the same shard into the
// same folder refuses instead of computing everything twice.
class ShardLock {
 public:
  ShardLock(const std::string& path, const std::string& shard, const std::string& dir,
            const std::function<void(const std::string&)>& warn) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw InputError(path + ": cannot create the shard's lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      ::close(fd_);
      fd_ = -1;
      if (e == EWOULDBLOCK)
        throw InputError(dir + ": another run of " + shard +
                         " is writing into this folder (it holds " + path +
                         "); wait for it to end, or give this run another --out");
      // A file system without flock (Lustre mounted noflock, some NFS): run unlocked, and say so.
      if (e == ENOSYS || e == EOPNOTSUPP || e == ENOLCK || e == EINVAL) {
        if (warn)
          warn(path + ": the file system does not lock files (" + std::strerror(e) +
               "): nothing stops a second run of " + shard + " into this folder");
        return;
      }
      throw InputError(path + ": cannot lock: " + std::strerror(e));
    }
  }
  ~ShardLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  ShardLock(const ShardLock&) = delete;
  ShardLock& operator=(const ShardLock&) = delete;

 private:
  int fd_ = -1;
};

// Held from the shard-count check until this run's manifest exists (PartWriter writes it at
// once), so two runs of one campaign with different shard counts that start at once cannot both
// pass the check: the second waits, then sees the first's manifest. Blocking, and held for
// milliseconds; on a file system without flock it holds nothing (ShardLock has said so).
class ClaimLock {
 public:
  explicit ClaimLock(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw InputError(path + ": cannot create the folder's lock file: " + std::strerror(errno));
    while (::flock(fd_, LOCK_EX) != 0)
      if (errno != EINTR) {
        Release();
        return;
      }
  }
  ~ClaimLock() { Release(); }
  ClaimLock(const ClaimLock&) = delete;
  ClaimLock& operator=(const ClaimLock&) = delete;
  void Release() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
};

// Refuses a shard count other than the one the folder's parts of this campaign were run with
// (re-running one lost Slurm task as `sbatch --array=1` makes it shard 0 of 1, which would run
// every sample again beside the other parts).
void CheckShardCount(const std::string& dir, const std::string& hash, const Shard& shard) {
  static const std::regex part(R"(part-(\d+)-of-(\d+)\.json)");
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    std::smatch m;
    if (!std::regex_match(name, m, part)) continue;
    std::uint64_t count = 0;
    try {
      count = std::stoull(m[2].str());
    } catch (const std::exception&) {
      continue;
    }
    if (count == shard.count) continue;
    PartManifest other;
    try {
      other = ReadManifest(entry.path().string());
    } catch (const InputError&) {
      continue;  // not a manifest of ours: merge will say so
    }
    if (other.config_hash != hash) continue;
    throw InputError(dir + " holds " + name + " of this campaign, run in " + std::to_string(count) +
                     " shards; this run is " + shard.Name() +
                     ". Re-run a lost shard with its own index and count: --shard-index I "
                     "--shard-count " +
                     std::to_string(count) +
                     " (a Slurm array of one task, --array=I, gives index 0 of 1); or give "
                     "another --out to start the campaign over in " +
                     std::to_string(shard.count) + " shards");
  }
}

}  // namespace

ShardResult RunCampaignShard(const SimConfig& base, const CampaignSpec& spec,
                             const ShardOptions& o) {
  const std::uint64_t samples = o.samples;
  const Shard& shard = o.shard;
  const std::string& dir = o.out;
  ShardResult res;
  res.table_path = dir + "/" + shard.Name() + ".csv";
  res.manifest_path = dir + "/" + shard.Name() + ".json";
  const std::string& table_path = res.table_path;
  const std::string& manifest_path = res.manifest_path;
  const bool estimation = base.estimation.enabled;
  const std::vector<std::string> header = CampaignColumns(spec, estimation);
  const std::vector<std::uint64_t> mine = ShardSamples(samples, shard);
  res.in_shard = mine.size();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the folder: " + ec.message());
  const ShardLock lock(dir + "/" + shard.Name() + ".lock", shard.Name(), dir, o.warn);
  ClaimLock claim(dir + "/" + kClaimLockName);
  CheckShardCount(dir, ConfigHash(base, samples), shard);
  // A run of this shard killed mid-write left its temporary files: only this shard writes them.
  RemoveStaleTemporaryFiles(dir, shard.Name() + ".csv");
  RemoveStaleTemporaryFiles(dir, shard.Name() + ".json");

  PartManifest manifest;
  manifest.config_hash = ConfigHash(base, samples);
  manifest.tool_version = ToolVersion();
  manifest.samples = samples;
  manifest.shard = shard;
  manifest.samples_in_shard = mine.size();
  manifest.columns = header;
  manifest.config = o.config_file;
  manifest.arguments = o.arguments;
  {
    std::error_code cwd_ec;
    manifest.working_directory = std::filesystem::current_path(cwd_ec).string();
  }

  // Resume: keep the rows a previous run of this shard finished.
  std::map<std::uint64_t, std::string> rows;
  if (std::filesystem::exists(table_path, ec)) {
    if (!std::filesystem::exists(manifest_path, ec))
      throw InputError(table_path + ": exists without its manifest " + manifest_path +
                       ", so it cannot be matched to this campaign; delete it to start over");
    const PartManifest old = ReadManifest(manifest_path);
    if (old.config_hash != manifest.config_hash)
      throw InputError(manifest_path + ": belongs to another campaign (config hash " +
                       old.config_hash + ", this one is " + manifest.config_hash +
                       "); use another --out, or delete " + shard.Name() +
                       ".csv/.json to start over");
    if (old.tool_version != manifest.tool_version && o.warn)
      o.warn(manifest_path + " was written by " + old.tool_version + ", this is " +
             manifest.tool_version +
             ": the rows kept and the rows run now may differ in the last digits if the "
             "simulator changed");
    PartTable t = ReadPartTable(table_path);
    if (t.header != header)
      throw InputError(table_path + ":1: the header differs from this campaign's columns");
    for (const auto& [k, row] : t.rows)
      if (k >= samples || k % shard.count != shard.index)
        throw InputError(table_path + ": sample " + std::to_string(k) + " does not belong to " +
                         shard.Name() + " of " + std::to_string(samples) + " samples");
    rows = std::move(t.rows);
  }
  std::vector<std::uint64_t> todo;
  for (std::uint64_t k : mine)
    if (!rows.count(k)) todo.push_back(k);
  const size_t already = rows.size();
  PartWriter writer(table_path, manifest_path, header, manifest, std::move(rows));
  claim.Release();  // the manifest is there: a run with another count now sees it
  if (o.on_start) o.on_start(todo.size(), mine.size(), already);

  std::uint64_t fresh = 0, since_write = 0;
  std::atomic<bool> asked{false};
  RunSamplesOptions opt;
  opt.threads = o.threads;
  opt.should_stop = [&]() {
    if ((o.should_stop && o.should_stop()) || (o.stop_after && fresh >= *o.stop_after))
      asked = true;
    return asked.load() || writer.failed();
  };
  opt.on_done = [&](const SampleOutcome& s) {
    const auto [done, failures] =
        writer.Add(s.draw.sample, CampaignRow(s, estimation), s.result.status != RunStatus::kOk);
    ++fresh;
    if (++since_write >= o.batch) {
      writer.RequestWrite();
      since_write = 0;
    }
    if (o.on_done) o.on_done(s, done, failures);
  };
  try {
    RunSamples(base, spec, todo, opt);
  } catch (...) {
    try {
      writer.Finish();  // keep what finished before the error
    } catch (...) {
    }
    throw;
  }
  writer.Finish();
  std::tie(res.done, res.failures) = writer.Counts();
  res.stopped = asked.load() && res.done < mine.size();
  // One shard that holds every sample is the whole campaign: write what `merge` would.
  if (shard.count == 1 && res.done == mine.size() && !res.stopped) {
    res.merged = MergeParts({table_path});
    WriteFileAtomically(dir + "/campaign.csv", res.merged->csv);
    WriteFileAtomically(dir + "/summary.json", res.merged->summary.dump(2) + "\n");
  }
  return res;
}

MergeResult MergeCampaignParts(const std::vector<std::string>& inputs, const std::string& out,
                               const std::function<void(const std::string&)>& warn) {
  MergeResult r;
  const std::vector<std::string> tables = FindPartTables(inputs);
  r.merged = MergeParts(tables);
  r.parts = tables.size();
  if (r.merged.summary["tool_versions"].size() > 1)
    warn("the parts were run by different builds: " + r.merged.summary["tool_versions"].dump());
  ResultFolder folder(out, {"campaign.csv", "summary.json", "report"});
  WriteFileAtomically(folder.path() + "/campaign.csv", r.merged.csv);
  WriteFileAtomically(folder.path() + "/summary.json", r.merged.summary.dump(2) + "\n");
  folder.Commit();
  return r;
}

}  // namespace biotrack::workflows
