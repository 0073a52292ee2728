#include "biotrack/campaign/campaign_files.h"
#include "biotrack/core/internal/hash.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <regex>
#include <set>

#include "biotrack/config/build.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/core/version.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/csv.h"
#include "biotrack/io/internal/json_fields.h"

namespace biotrack {

namespace {

struct MetricColumn {
  const char* name;
  double (*get)(const SimulationResult&);
};

// summary.json's metrics in the order a reader expects them (not the JSON's sorted key order).
const std::vector<MetricColumn>& MetricTable() {
  static const std::vector<MetricColumn> table = {
      {"ise.e1", [](const SimulationResult& r) { return r.metrics.ise.e1; }},
      {"ise.e2", [](const SimulationResult& r) { return r.metrics.ise.e2; }},
      {"ise.e3", [](const SimulationResult& r) { return r.metrics.ise.e3; }},
      {"iae.e1", [](const SimulationResult& r) { return r.metrics.iae.e1; }},
      {"iae.e2", [](const SimulationResult& r) { return r.metrics.iae.e2; }},
      {"iae.e3", [](const SimulationResult& r) { return r.metrics.iae.e3; }},
      {"final_error.e1", [](const SimulationResult& r) { return r.metrics.final_error.e1; }},
      {"final_error.e2", [](const SimulationResult& r) { return r.metrics.final_error.e2; }},
      {"final_error.e3", [](const SimulationResult& r) { return r.metrics.final_error.e3; }},
      {"max_abs.vr", [](const SimulationResult& r) { return r.metrics.max_abs.vr; }},
      {"max_abs.wr", [](const SimulationResult& r) { return r.metrics.max_abs.wr; }},
      {"max_abs.v", [](const SimulationResult& r) { return r.metrics.max_abs.v; }},
      {"max_abs.omega", [](const SimulationResult& r) { return r.metrics.max_abs.omega; }},
      {"max_abs.tau_l", [](const SimulationResult& r) { return r.metrics.max_abs.tau_l; }},
      {"max_abs.tau_r", [](const SimulationResult& r) { return r.metrics.max_abs.tau_r; }},
      {"max_step.vr", [](const SimulationResult& r) { return r.metrics.max_step.vr; }},
      {"max_step.wr", [](const SimulationResult& r) { return r.metrics.max_step.wr; }},
      {"max_step.tau_l", [](const SimulationResult& r) { return r.metrics.max_step.tau_l; }},
      {"max_step.tau_r", [](const SimulationResult& r) { return r.metrics.max_step.tau_r; }},
      {"torque_total_variation",
       [](const SimulationResult& r) { return r.metrics.torque_total_variation; }},
      {"control_energy", [](const SimulationResult& r) { return r.metrics.control_energy; }},
      {"max_torque_demand", [](const SimulationResult& r) { return r.metrics.max_torque_demand; }},
      {"saturation_fraction",
       [](const SimulationResult& r) { return r.metrics.saturation_fraction; }},
      {"rmse.v", [](const SimulationResult& r) { return r.rmse.v; }},
      {"rmse.omega", [](const SimulationResult& r) { return r.rmse.omega; }},
      {"rmse.x", [](const SimulationResult& r) { return r.rmse.x; }},
      {"rmse.y", [](const SimulationResult& r) { return r.rmse.y; }},
      {"rmse.theta", [](const SimulationResult& r) { return r.rmse.theta; }},
  };
  return table;
}
constexpr size_t kRmseColumns = 5;

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string::npos ? comma : comma - start));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

bool ParseIndex(const std::string& s, std::uint64_t* out) {
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return !s.empty() && ec == std::errc() && ptr == s.data() + s.size();
}

bool ParseCell(const std::string& s, double* out) {
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return !s.empty() && ec == std::errc() && ptr == s.data() + s.size();
}

// "3, 7-12, 40" (at most `limit` ranges, then how many more samples).
std::string Ranges(const std::vector<std::uint64_t>& ks, size_t limit = 12) {
  std::string out;
  size_t shown = 0, i = 0;
  while (i < ks.size()) {
    size_t j = i;
    while (j + 1 < ks.size() && ks[j + 1] == ks[j] + 1) ++j;
    if (shown == limit) {
      out += ", ... (" + std::to_string(ks.size() - i) + " more)";
      break;
    }
    out += (out.empty() ? "" : ", ") + std::to_string(ks[i]);
    if (j > i) out += "-" + std::to_string(ks[j]);
    ++shown;
    i = j + 1;
  }
  return out;
}

std::string ShellQuote(const std::string& s) {
  static const std::regex plain("[A-Za-z0-9_./=:,+@%-]+");
  if (std::regex_match(s, plain)) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string ManifestPathOf(const std::string& table) {
  return std::filesystem::path(table).replace_extension(".json").string();
}

}  // namespace

std::vector<std::string> MetricColumns(bool estimation) {
  std::vector<std::string> cols;
  const auto& t = MetricTable();
  for (size_t i = 0; i < t.size() - (estimation ? 0 : kRmseColumns); ++i) cols.push_back(t[i].name);
  return cols;
}

std::optional<double> MetricByName(const SimulationResult& result, const std::string& column) {
  for (const auto& m : MetricTable())
    if (column == m.name) return m.get(result);
  return std::nullopt;
}

std::vector<std::string> CampaignColumns(const CampaignSpec& spec, bool estimation) {
  std::vector<std::string> cols = {"sample", "seed"};
  for (const auto& c : VariedColumns(spec)) cols.push_back(c);
  for (const auto& c : MetricColumns(estimation)) cols.push_back(c);
  cols.push_back("status");
  return cols;
}

std::string CampaignRow(const SampleOutcome& o, bool estimation) {
  std::string row = std::to_string(o.draw.sample) + "," + std::to_string(o.draw.seed);
  for (const auto& c : o.draw.cells) row += "," + c;
  const auto& t = MetricTable();
  // A sample whose config was refused never ran: its metrics are not numbers.
  const bool ran = o.result.status != RunStatus::kInvalidSample;
  for (size_t i = 0; i < t.size() - (estimation ? 0 : kRmseColumns); ++i) {
    row += ',';
    if (ran)
      AppendCsvNumber(&row, t[i].get(o.result));
    else
      row += "nan";
  }
  return row + "," + RunStatusName(o.result.status);  // a word: CSV-safe
}

std::string ConfigHash(const SimConfig& base, std::uint64_t samples) {
  // The config's text and the content of every file it reads (the same text can name a
  // reference CSV whose data changed).
  const std::string text = SimConfigToYaml(base) + InputFilesDigest(base) +
                           "campaign_samples: " + std::to_string(samples) + "\n";
  return Hex16(Fnv1a(text));
}

std::string Shard::Name() const {
  return "part-" + std::to_string(index) + "-of-" + std::to_string(count);
}

std::vector<std::uint64_t> ShardSamples(std::uint64_t samples, const Shard& shard) {
  BIOTRACK_CHECK(shard.count >= 1 && shard.index < shard.count);
  std::vector<std::uint64_t> ks;
  for (std::uint64_t k = shard.index; k < samples; k += shard.count) ks.push_back(k);
  return ks;
}

std::uint64_t ShardSize(std::uint64_t samples, const Shard& shard) {
  BIOTRACK_CHECK(shard.count >= 1 && shard.index < shard.count);
  return samples / shard.count + (shard.index < samples % shard.count ? 1 : 0);
}

void CheckCampaignSamples(std::uint64_t samples, const Shard& shard, const std::string& name) {
  if (samples > kMaxCampaignSamples)
    throw InputError(name + ": must be <= " + std::to_string(kMaxCampaignSamples) + ", found " +
                     std::to_string(samples));
  if (samples / shard.count > kMaxSamplesPerShard)
    throw InputError(name + " " + std::to_string(samples) + " in " + std::to_string(shard.count) +
                     " shard(s) is more than " + std::to_string(kMaxSamplesPerShard) +
                     " samples per shard: use more shards");
}

std::string ToolVersion() {
  return std::string("biotrack ") + kVersion + " (" + kGitRevision + ")";
}

nlohmann::ordered_json ManifestJson(const PartManifest& m) {
  nlohmann::ordered_json j;
  j["config_hash"] = m.config_hash;
  j["tool_version"] = m.tool_version;
  j["samples"] = m.samples;
  j["shard_index"] = m.shard.index;
  j["shard_count"] = m.shard.count;
  j["samples_in_shard"] = m.samples_in_shard;
  j["samples_done"] = m.samples_done;
  j["failures"] = m.failures;
  j["complete"] = m.samples_done == m.samples_in_shard;
  j["columns"] = m.columns;
  j["config"] = m.config;
  j["arguments"] = m.arguments;
  if (!m.working_directory.empty()) j["working_directory"] = m.working_directory;
  return j;
}

PartManifest ReadManifest(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": no such file; every part table needs its manifest beside it");
  const nlohmann::json j = ParseJsonFile(ReadFile(path), path);
  const JsonFields f(j, path);
  if (!j.is_object()) f.Fail("expected a part manifest (a JSON object), found " + DescribeJson(j));
  PartManifest m;
  m.config_hash = f.Get("config_hash").String();
  m.tool_version = f.Get("tool_version").String();
  m.samples = f.Get("samples").Count(kMaxCampaignSamples);
  m.shard.count = f.Get("shard_count").Count(kMaxCampaignSamples);
  m.shard.index = f.Get("shard_index").Count(kMaxCampaignSamples);
  if (m.shard.count == 0 || m.shard.index >= m.shard.count)
    throw InputError(path + ": shard_index " + std::to_string(m.shard.index) +
                     " must be < shard_count " + std::to_string(m.shard.count));
  const std::uint64_t in_shard =
      m.samples > m.shard.index ? (m.samples - m.shard.index + m.shard.count - 1) / m.shard.count
                                : 0;
  m.samples_in_shard = f.Get("samples_in_shard").Count(kMaxCampaignSamples);
  if (m.samples_in_shard != in_shard)
    f.Get("samples_in_shard")
        .Fail("expected " + std::to_string(in_shard) + " (the samples of shard " +
              std::to_string(m.shard.index) + " of " + std::to_string(m.shard.count) + " in " +
              std::to_string(m.samples) + "), found " + std::to_string(m.samples_in_shard));
  m.samples_done = f.Get("samples_done").Count(m.samples_in_shard);
  m.failures = f.Get("failures").Count(m.samples_in_shard);
  m.columns = f.Get("columns").Strings();
  m.config = f.Get("config").String();
  m.arguments = f.Get("arguments").Strings();
  if (j.contains("working_directory")) m.working_directory = f.Get("working_directory").String();
  return m;
}

PartTable ReadPartTable(const std::string& path) {
  const std::string text = ReadFile(path);
  PartTable t;
  size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    if (nl == std::string::npos)
      throw InputError(where + ": the last line has no newline (a truncated file?)");
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (line_no == 1) {
      t.header = SplitCells(line);
      if (t.header.size() < 3 || t.header[0] != "sample" || t.header[1] != "seed" ||
          t.header.back() != "status")
        throw InputError(where + ": expected a header sample,seed,...,status, found '" + line +
                         "'");
      continue;
    }
    const std::vector<std::string> cells = SplitCells(line);
    if (cells.size() != t.header.size())
      throw InputError(where + ": expected " + std::to_string(t.header.size()) + " cells, found " +
                       std::to_string(cells.size()));
    std::uint64_t k;
    if (!ParseIndex(cells[0], &k))
      throw InputError(where + ": column sample: expected a sample index, found '" + cells[0] +
                       "'");
    if (!t.rows.emplace(k, line).second)
      throw InputError(where + ": sample " + std::to_string(k) + " appears twice");
  }
  if (t.header.empty()) throw InputError(path + ": empty; expected a header row");
  return t;
}

std::string PartTableText(const std::vector<std::string>& header,
                          const std::map<std::uint64_t, std::string>& rows) {
  std::string out;
  for (size_t i = 0; i < header.size(); ++i) out += (i ? "," : "") + header[i];
  out += '\n';
  for (const auto& [k, row] : rows) out += row + "\n";
  return out;
}

std::string ReplayCommand(const PartManifest& m, std::uint64_t k) {
  std::string cmd = "biotrack simulate " + ShellQuote(m.config);
  for (const auto& a : m.arguments) cmd += " " + ShellQuote(a);
  return cmd + " --sample " + std::to_string(k);
}

double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = q * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

std::vector<std::string> FindPartTables(const std::vector<std::string>& inputs) {
  static const std::regex name("part-[0-9]+-of-[0-9]+\\.csv");
  std::vector<std::string> tables;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (std::filesystem::is_directory(in, ec)) {
      std::vector<std::string> found;
      for (const auto& e : std::filesystem::directory_iterator(in, ec))
        if (e.is_regular_file() && std::regex_match(e.path().filename().string(), name))
          found.push_back(e.path().string());
      if (found.empty())
        throw InputError(in + ": no part tables (part-<i>-of-<n>.csv) in this folder");
      std::sort(found.begin(), found.end());
      tables.insert(tables.end(), found.begin(), found.end());
    } else if (std::filesystem::is_regular_file(in, ec)) {
      tables.push_back(in);
    } else {
      throw InputError(in + ": no such folder or part table");
    }
  }
  return tables;
}

MergedCampaign MergeParts(const std::vector<std::string>& part_tables, size_t worst_listed) {
  if (part_tables.empty()) throw InputError("merge: no part tables given");
  std::vector<PartManifest> manifests;
  std::vector<PartTable> tables;
  for (const auto& p : part_tables) {
    manifests.push_back(ReadManifest(ManifestPathOf(p)));
    tables.push_back(ReadPartTable(p));
  }
  // One campaign only.
  std::map<std::string, std::vector<std::string>> by_hash;
  for (size_t i = 0; i < manifests.size(); ++i)
    by_hash[manifests[i].config_hash].push_back(part_tables[i]);
  if (by_hash.size() > 1) {
    std::string msg = "merge: the parts come from different campaigns (config hashes differ):";
    for (const auto& [h, files] : by_hash) {
      msg += "\n  config hash " + h + ":";
      for (const auto& f : files) msg += " " + f;
    }
    msg += "\nmerge only the parts of one campaign (the same config, --set, --seed and --samples)";
    throw InputError(msg);
  }
  const PartManifest& first = manifests.front();
  for (size_t i = 0; i < tables.size(); ++i) {
    if (tables[i].header != tables.front().header)
      throw InputError(part_tables[i] + ":1: the header differs from " + part_tables.front() +
                       "'s");
    if (tables[i].header != manifests[i].columns)
      throw InputError(part_tables[i] + ":1: the header differs from the columns in " +
                       ManifestPathOf(part_tables[i]));
  }
  const std::uint64_t n = first.samples;
  std::map<std::uint64_t, std::vector<size_t>> where;
  for (size_t i = 0; i < tables.size(); ++i)
    for (const auto& [k, row] : tables[i].rows) {
      if (k >= n)
        throw InputError(part_tables[i] + ": sample " + std::to_string(k) +
                         " is out of range: the campaign has " + std::to_string(n) + " samples");
      where[k].push_back(i);
    }
  std::vector<std::uint64_t> missing, duplicated;
  for (std::uint64_t k = 0; k < n; ++k) {
    const auto it = where.find(k);
    if (it == where.end())
      missing.push_back(k);
    else if (it->second.size() > 1)
      duplicated.push_back(k);
  }
  if (!missing.empty() || !duplicated.empty()) {
    std::string msg =
        "merge: the parts must cover samples 0-" + std::to_string(n - 1) + " exactly once";
    if (!missing.empty()) {
      msg += "\n  missing " + std::to_string(missing.size()) + " samples: " + Ranges(missing);
      // Every shard that should hold them, by index: the parts given whose tables hold fewer
      // rows than their shard, and the shards of the campaign's count with no part at all, each
      // with the command that runs it (a re-run finishes what is missing).
      const std::uint64_t count = first.shard.count;
      bool one_count = true;
      for (const auto& m : manifests) one_count = one_count && m.shard.count == count;
      if (!one_count) {
        msg += "\n    the parts were run with different shard counts:";
        for (size_t i = 0; i < manifests.size(); ++i) msg += " " + part_tables[i];
        msg += "; re-run the campaign with one --shard-count";
      } else {
        auto folder = [](const std::string& table) {
          const std::string d = std::filesystem::path(table).parent_path().string();
          return d.empty() ? std::string(".") : d;
        };
        std::set<std::string> folders;
        for (const std::string& t : part_tables) folders.insert(folder(t));
        // A relative config resolves in the folder the shards ran in: the command goes there
        // first (its --out then absolute), where the manifests record it.
        const bool relative = std::filesystem::path(first.config).is_relative();
        std::error_code there_ec;
        const bool go_there =
            relative && !first.working_directory.empty() &&
            std::filesystem::is_regular_file(
                std::filesystem::path(first.working_directory) / first.config, there_ec);
        auto command = [&](std::uint64_t index, const std::string& out) {
          std::string cmd = go_there ? "cd " + ShellQuote(first.working_directory) + " && " : "";
          cmd += "biotrack campaign " + ShellQuote(first.config);
          for (const std::string& a : first.arguments) cmd += " " + ShellQuote(a);
          std::error_code ec;
          std::string dest = out;
          if (go_there && out != "DIR") {
            const std::string absolute = std::filesystem::absolute(out, ec).string();
            if (!ec && !absolute.empty()) dest = absolute;
          }
          return cmd + " --samples " + std::to_string(n) + " --shard-index " +
                 std::to_string(index) + " --shard-count " + std::to_string(count) + " --out " +
                 ShellQuote(dest);
        };
        std::map<std::uint64_t, std::string> lines;  // by shard index
        std::set<std::uint64_t> present;
        for (size_t i = 0; i < manifests.size(); ++i) {
          const PartManifest& m = manifests[i];
          present.insert(m.shard.index);
          if (tables[i].rows.size() >= m.samples_in_shard) continue;
          // An incomplete part resumes in its own folder.
          lines[m.shard.index] = part_tables[i] + " is incomplete (" +
                                 std::to_string(tables[i].rows.size()) + " of " +
                                 std::to_string(m.samples_in_shard) +
                                 " done): " + command(m.shard.index, folder(part_tables[i]));
        }
        for (std::uint64_t index = 0; index < count && index < n; ++index)
          if (!present.count(index))
            lines[index] = "has no part files: " +
                           (folders.size() == 1
                                ? command(index, *folders.begin())
                                : command(index, "DIR") + " (DIR: the folder that should hold it)");
        for (const auto& [index, line] : lines)
          msg +=
              "\n    shard " + std::to_string(index) + " of " + std::to_string(count) + " " + line;
        if (relative && !go_there)
          msg +=
              "\n    (the config path is as the shards were given it: run the commands from the "
              "folder they ran in)";
      }
    }
    if (!duplicated.empty()) {
      msg +=
          "\n  duplicated " + std::to_string(duplicated.size()) + " samples: " + Ranges(duplicated);
      const auto& files = where[duplicated.front()];
      msg += "\n    e.g. sample " + std::to_string(duplicated.front()) + " is in";
      for (size_t i : files) msg += " " + part_tables[i];
    }
    throw InputError(msg);
  }

  MergedCampaign out;
  out.samples = n;
  const std::vector<std::string>& header = tables.front().header;
  std::map<std::uint64_t, std::string> rows;
  for (const auto& [k, files] : where) rows.emplace(k, tables[files.front()].rows.at(k));
  out.csv = PartTableText(header, rows);

  // Statistics over the samples that ran to the end ("ok"); the others are failures.
  const std::vector<std::string> all_metrics = MetricColumns(true);
  std::vector<size_t> metric_idx;
  std::vector<std::string> metric_names;
  for (size_t j = 0; j < header.size(); ++j)
    if (std::find(all_metrics.begin(), all_metrics.end(), header[j]) != all_metrics.end()) {
      metric_idx.push_back(j);
      metric_names.push_back(header[j]);
    }
  std::vector<std::vector<std::pair<double, std::uint64_t>>> values(metric_idx.size());
  std::map<std::string, std::uint64_t> status_counts;
  std::vector<std::uint64_t> failed;
  for (const auto& [k, row] : rows) {
    const std::vector<std::string> cells = SplitCells(row);
    const std::string& status = cells.back();
    ++status_counts[status];
    if (status != "ok") {
      failed.push_back(k);
      continue;
    }
    for (size_t m = 0; m < metric_idx.size(); ++m) {
      double x;
      // A sample that ran to the end has finite metrics; anything else is a damaged row (a
      // NaN would turn every statistic of its column into null).
      if (!ParseCell(cells[metric_idx[m]], &x) || !std::isfinite(x))
        throw InputError(part_tables[where.at(k).front()] + ": sample " + std::to_string(k) +
                         ": column " + metric_names[m] + ": expected a finite number (status " +
                         "ok), found '" + cells[metric_idx[m]] + "'");
      values[m].push_back({x, k});
    }
  }
  out.failures = failed.size();

  nlohmann::ordered_json s;
  s["config_hash"] = first.config_hash;
  s["tool_version"] = first.tool_version;
  std::set<std::string> versions;
  for (const auto& m : manifests) versions.insert(m.tool_version);
  s["tool_versions"] = versions;  // more than one: the parts were run by different builds
  s["samples"] = n;
  s["ok"] = n - failed.size();
  s["failures"] = failed.size();
  s["status_counts"] = status_counts;
  s["failed_samples"] = failed;
  s["quantile_method"] = "linear interpolation between order statistics (type 7)";
  nlohmann::ordered_json metrics = nlohmann::ordered_json::object();
  // sample -> the metrics it is worst in.
  std::map<std::uint64_t, std::vector<std::string>> worst_in;
  for (size_t m = 0; m < metric_idx.size(); ++m) {
    nlohmann::ordered_json j;
    std::vector<double> sorted;
    for (const auto& [x, k] : values[m]) sorted.push_back(x);
    std::sort(sorted.begin(), sorted.end());
    j["count"] = sorted.size();
    if (sorted.empty()) {
      metrics[metric_names[m]] = j;
      continue;
    }
    double sum = 0;
    for (double x : sorted) sum += x;
    // The worst case is the largest magnitude (final errors are signed; the rest are >= 0).
    std::pair<double, std::uint64_t> worst = values[m].front();
    for (const auto& v : values[m])
      if (std::abs(v.first) > std::abs(worst.first)) worst = v;
    j["mean"] = sum / static_cast<double>(sorted.size());
    j["p05"] = Quantile(sorted, 0.05);
    j["p50"] = Quantile(sorted, 0.50);
    j["p95"] = Quantile(sorted, 0.95);
    j["min"] = sorted.front();
    j["max"] = sorted.back();
    j["worst"] = worst.first;
    j["worst_sample"] = worst.second;
    worst_in[worst.second].push_back(metric_names[m]);
    metrics[metric_names[m]] = j;
  }
  s["metrics"] = metrics;
  nlohmann::ordered_json worst = nlohmann::ordered_json::array();
  for (size_t i = 0; i < failed.size() && i < worst_listed; ++i) {
    const std::string row = rows.at(failed[i]);
    nlohmann::ordered_json w;
    w["sample"] = failed[i];
    w["status"] = SplitCells(row).back();
    w["replay"] = ReplayCommand(first, failed[i]);
    worst.push_back(w);
  }
  for (const auto& [k, names] : worst_in) {
    nlohmann::ordered_json w;
    w["sample"] = k;
    w["worst_in"] = names;
    w["replay"] = ReplayCommand(first, k);
    worst.push_back(w);
  }
  s["worst_samples"] = worst;
  s["replay"] = ReplayCommand(first, 0).substr(0, ReplayCommand(first, 0).rfind(' ')) + " K";
  out.summary = s;
  return out;
}

}  // namespace biotrack

namespace biotrack {

Shard ResolveShard(std::optional<std::uint64_t> index, std::optional<std::uint64_t> count,
                   const std::function<const char*(const char*)>& getenv) {
  auto env_number = [&](const char* name, std::uint64_t* out) {
    const char* v = getenv(name);
    if (!v) return false;
    if (!ParseIndex(v, out))
      throw InputError(std::string("environment variable ") + name +
                       ": expected a whole number >= 0, found '" + v + "'");
    return true;
  };
  Shard s;
  std::string source;
  if (count && *count == 0) throw InputError("--shard-count: must be >= 1, found 0");
  if (index) {
    if (!count) throw InputError("--shard-index: needs --shard-count (how many shards there are)");
    s = {*index, *count};
    source = "--shard-index";
  } else {
    std::uint64_t id = 0, n = 0, min = 0, step = 1;
    if (env_number("SLURM_ARRAY_TASK_ID", &id)) {
      // --array=0-30:2 runs every other shard: the shards between would never run.
      if (env_number("SLURM_ARRAY_TASK_STEP", &step) && step != 1)
        throw InputError("SLURM_ARRAY_TASK_STEP is " + std::to_string(step) +
                         ": the array skips indices, so the shards between would never run; "
                         "submit a contiguous array (--array=A-B without :step) or give "
                         "--shard-index and --shard-count per task");
      if (!count && !env_number("SLURM_ARRAY_TASK_COUNT", &n))
        throw InputError(
            "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: give --shard-count");
      env_number("SLURM_ARRAY_TASK_MIN", &min);
      if (id < min)
        throw InputError("SLURM_ARRAY_TASK_ID " + std::to_string(id) +
                         " is below SLURM_ARRAY_TASK_MIN " + std::to_string(min));
      s = {id - min, count ? *count : n};
      source = "SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN";
    } else if (env_number("JOB_COMPLETION_INDEX", &id)) {
      if (!count && !env_number("BIOTRACK_SHARD_COUNT", &n))
        throw InputError(
            "JOB_COMPLETION_INDEX is set: give the number of shards with --shard-count or "
            "BIOTRACK_SHARD_COUNT (the Job's completions)");
      s = {id, count ? *count : n};
      source = "JOB_COMPLETION_INDEX";
    } else if (count) {
      throw InputError(
          "--shard-count: needs --shard-index (or a scheduler's index: "
          "SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX)");
    }
  }
  if (s.count == 0) throw InputError("the shard count must be >= 1, found 0");
  if (s.index >= s.count)
    throw InputError(source + ": the shard index " + std::to_string(s.index) +
                     " must be < the shard count " + std::to_string(s.count) +
                     " (Slurm arrays must be contiguous, e.g. --array=0-" +
                     std::to_string(s.count - 1) + " or 1-" + std::to_string(s.count) + ")");
  return s;
}

}  // namespace biotrack
