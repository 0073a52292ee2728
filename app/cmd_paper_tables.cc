// biotrack paper-tables: the paper's Tables 1 and 2 (docs/theory.md 5.10, scenario S5 of
// docs/theory.md 6.5).
//
// Runs configs/paper/estimation_{normal,faulty}_{kf_ukf,asif_aesif}.yaml over N seeds (seed
// s, s+1, ..., s+N-1 with s the configs' seed or --seed; the same seeds for all four, so
// `biotrack simulate CONFIG --seed K` replays any one run), and prints the RMSE per state
// (mean, standard deviation, range over the seeds) beside the paper's values, with the reason
// docs/theory.md 5.8-5.9 gives where a row cannot match. Nothing here is tuned to the paper's
// numbers.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "biotrack/campaign/campaign_files.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/result_folder.h"
#include "biotrack/sim/simulator.h"
#include "common.h"
#include "count_option.h"

namespace biotrack::app {

namespace {

struct PaperTablesArgs {
  int seeds = 20;
  int threads = 0;
  std::string configs = "configs/paper";
  CommonOptions common;
};

constexpr const char* kStates[5] = {"v", "omega", "x", "y", "theta"};

struct Column {
  const char* key;  ///< kf_ukf | asif_aesif
  const char* label;
  double paper[5];       ///< docs/theory.md 5.10, in kStates order
  const char* notes[5];  ///< why a row can or cannot match (docs/theory.md 5.8-5.9)
};

struct Table {
  const char* key;  ///< table1_normal | table2_faulty | table2_faulty_increment_scale
  const char* title;
  const char* file_case;  ///< normal | faulty
  Column columns[2];
  /// The faulty configs with their 4 s pose fault read as a scaling of the per-sample increment
  /// (kind increment_scale) instead of the state (eq. 79 as printed, the configs' own).
  bool pose_increment_reading = false;
};

// The paper's values (docs/theory.md 5.10) and what docs/theory.md 5.8-5.9 says about each row.
constexpr int kTableCount = 3;
const Table kTables[kTableCount] = {
    {"table1_normal",
     "Table 1 (normal case)",
     "normal",
     {{"kf_ukf",
       "KF + UKF",
       {9.7e-3, 2.5e-3, 1.3e-4, 1.3e-4, 8.5e-4},
       {"N_v = 1.5e-4 gives sqrt(P) = 9.6e-3 (5.8)", "needs N_w ~ 1e-5; OCR reads 1e-4 (5.8)",
        "N = 2e-8 gives sqrt(P) = 1.1e-4 (5.8)", "N = 2e-8 gives sqrt(P) = 1.1e-4 (5.8)",
        "needs N_theta ~ 1e-6; OCR reads 1e-8 (5.8)"}},
      {"asif_aesif",
       "ASIF + AESIF",
       {9.7e-3, 2.5e-3, 1.3e-4, 1.3e-4, 8.5e-4},
       {"= KF when unswitched (5.3)", "needs N_w ~ 1e-5; OCR reads 1e-4 (5.8)",
        "= KF when unswitched (5.3)", "= KF when unswitched (5.3)",
        "needs N_theta ~ 1e-6; OCR reads 1e-8 (5.8)"}}}},
    {"table2_faulty",
     "Table 2 (faults: pose model at 4 s, velocity model at 12 s)",
     "faulty",
     {{"kf_ukf",
       "KF + UKF",
       {1.1e-1, 1.6e-2, 1.1e-2, 6.0e-3, 2.1e-4},
       {"F = 1.5 reading reproduces it (5.9, C13)",
        "bias 0.5 w_hat: depends on the turning the pose fault causes (5.9)",
        "neither fault reading fits (5.9)", "neither fault reading fits (5.9)",
        "fits no theta variance (5.8)"}},
      {"asif_aesif",
       "ASIF + AESIF",
       {1.1e-2, 1.1e-2, 1.4e-4, 1.2e-4, 2.0e-4},
       {"~ measurement sigma 1.2e-2 (5.10)", "~ measurement sigma 1e-2 (5.10)",
        "~ measurement sigma 1.4e-4 (5.10)", "~ measurement sigma 1.4e-4 (5.10)",
        "fits no theta variance (5.8)"}}}},
    {"table2_faulty_increment_scale",
     "Table 2 with the 4 s pose fault read as a scaling of the increment (increment_scale)",
     "faulty",
     {{"kf_ukf",
       "KF + UKF",
       {1.1e-1, 1.6e-2, 1.1e-2, 6.0e-3, 2.1e-4},
       {"F = 1.5 reading reproduces it (5.9, C13)", "", "", "", ""}},
      {"asif_aesif",
       "ASIF + AESIF",
       {1.1e-2, 1.1e-2, 1.4e-4, 1.2e-4, 2.0e-4},
       {"", "", "", "", ""}}},
     true},
};

// What the paper's tables hold: Table 1's two columns are equal (5 cells) and Table 2 has 10.
constexpr int kPaperCells = 15;

struct RunOutcome {
  bool ok = false;
  RunStatus status = RunStatus::kOk;
  std::string message;
  double rmse[5] = {0, 0, 0, 0, 0};
  long velocity_switches = 0, pose_switches = 0;
  double max_torque = 0;  ///< [N m] largest wheel torque from the first fault on (Remark 6)
};

struct Stats {
  double mean = 0, sd = 0, min = 0, max = 0;
  long n = 0;
};

Stats Summarize(const std::vector<double>& x) {
  Stats s;
  s.n = static_cast<long>(x.size());
  if (x.empty()) return s;
  s.min = *std::min_element(x.begin(), x.end());
  s.max = *std::max_element(x.begin(), x.end());
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(x.size());
  if (x.size() > 1) {
    double ss = 0;
    for (double v : x) ss += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(x.size() - 1));
  }
  return s;
}

int Run(const PaperTablesArgs& args) {
  if (args.seeds < 1) throw InputError("--seeds " + std::to_string(args.seeds) + ": must be >= 1");
  // The four configs, loaded with the --set overrides and --seed.
  std::vector<std::string> paths;
  std::vector<SimConfig> configs;
  for (const Table& t : kTables)
    for (const Column& c : t.columns) {
      const std::string path = args.configs + "/estimation_" + t.file_case + "_" + c.key + ".yaml";
      if (!std::filesystem::exists(path))
        throw InputError(path +
                         ": not found (expected the paper's estimation configs in --configs " +
                         args.configs + "; run from the source tree or pass --configs)");
      paths.push_back(path);
      configs.push_back(LoadConfigWithOptions(path, args.common));
      if (t.pose_increment_reading) {
        int reread = 0;
        for (FaultConfig& f : configs.back().faults)
          if (f.model == FaultConfig::Model::kPose && f.kind == FaultConfig::Kind::kStateScale) {
            f.kind = FaultConfig::Kind::kIncrementScale;
            ++reread;
          }
        if (reread == 0)
          throw InputError(path +
                           ": no pose fault of kind state_scale to read as increment_scale (the "
                           "paper's 4 s fault)");
      }
    }
  const std::uint64_t base_seed = configs.front().seed;
  std::vector<std::uint64_t> seeds;
  for (int i = 0; i < args.seeds; ++i) seeds.push_back(base_seed + static_cast<std::uint64_t>(i));

  // Jobs (config, seed) on a few threads, one Simulator each.
  const size_t jobs = configs.size() * seeds.size();
  std::vector<RunOutcome> outcomes(jobs);
  std::atomic<size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  const unsigned threads = static_cast<unsigned>(
      std::min<size_t>(static_cast<size_t>(ResolveThreads(args.threads)), jobs));
  auto worker = [&] {
    Simulator sim;
    for (size_t j = next++; j < jobs; j = next++) {
      try {
        SimConfig c = configs[j / seeds.size()];
        c.seed = seeds[j % seeds.size()];
        // Remark 6's torque surge "at the time point of 4 seconds": the largest wheel torque from
        // the first fault on (the whole run's is the start's, the same for every filter).
        double first_fault = kInf, surge = 0;
        for (const FaultConfig& f : c.faults) first_fault = std::min(first_fault, f.at);
        RunOptions options = NoTrajectory();
        options.on_row = [&](const OutputRow& row) {
          if (row[kColT] >= first_fault - 1e-9)
            surge = std::max(surge, std::max(std::abs(row[kColTauL]), std::abs(row[kColTauR])));
        };
        const SimulationResult r = sim.Run(c, options);
        RunOutcome& o = outcomes[j];
        o.ok = r.ok();
        o.status = r.status;
        o.message = r.message;
        const double v[5] = {r.rmse.v, r.rmse.omega, r.rmse.x, r.rmse.y, r.rmse.theta};
        std::copy(v, v + 5, o.rmse);
        o.velocity_switches = r.velocity_switches;
        o.pose_switches = r.pose_switches;
        o.max_torque = surge;
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = jobs;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < threads; ++i) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);

  using nlohmann::json;
  json out;
  out["seeds"] = seeds;
  out["spread"] = "sd is the sample standard deviation over the seeds; min and max their range";
  long failed_total = 0;
  size_t config_index = 0;
  // Per table: cells within a factor 1.43 of the paper's (0.7 < ours / paper < 1.43, as claim
  // C14 counts), within 2 sd of it, and the KF+UKF column's mean largest torque.
  int within_factor[kTableCount] = {0, 0, 0}, within_2sd[kTableCount] = {0, 0, 0};
  double kf_torque[kTableCount] = {0, 0, 0}, asif_torque[kTableCount] = {0, 0, 0};
  for (int ti = 0; ti < kTableCount; ++ti) {
    const Table& t = kTables[ti];
    const bool quiet = args.common.quiet();
    if (!quiet) {
      std::printf("\n%s: RMSE (eq. 78) over %d seeds, mean +- sd [min, max]\n", t.title,
                  args.seeds);
      std::printf("%-6s | %-40s %-8s %-6s | %-40s %-8s %-6s\n", "state", t.columns[0].label,
                  "paper", "ratio", t.columns[1].label, "paper", "ratio");
    }
    Stats stats[2][5];
    for (int ci = 0; ci < 2; ++ci, ++config_index) {
      const Column& col = t.columns[ci];
      json& jc = out[t.key][col.key];
      jc["config"] = paths[config_index];
      std::vector<double> values[5];
      std::vector<double> vs, ps, torques;
      long failed = 0;
      for (size_t s = 0; s < seeds.size(); ++s) {
        const RunOutcome& o = outcomes[config_index * seeds.size() + s];
        if (!o.ok) {
          ++failed;
          jc["failures"].push_back(
              {{"seed", seeds[s]}, {"status", RunStatusName(o.status)}, {"message", o.message}});
          continue;
        }
        for (int i = 0; i < 5; ++i) values[i].push_back(o.rmse[i]);
        vs.push_back(static_cast<double>(o.velocity_switches));
        ps.push_back(static_cast<double>(o.pose_switches));
        torques.push_back(o.max_torque);
      }
      failed_total += failed;
      jc["failed"] = failed;
      for (int i = 0; i < 5; ++i) {
        stats[ci][i] = Summarize(values[i]);
        const Stats& st = stats[ci][i];
        jc["rmse"][kStates[i]] = {
            {"mean", st.mean},       {"sd", st.sd},
            {"min", st.min},         {"max", st.max},
            {"paper", col.paper[i]}, {"ratio_to_paper", st.mean / col.paper[i]},
            {"note", col.notes[i]},  {"values", values[i]}};
        // Table 1's columns are one column of the paper's: count it once.
        if (ti == 0 && ci == 1) continue;
        const double q = st.mean / col.paper[i];
        within_factor[ti] += q > 0.7 && q < 1.43;
        within_2sd[ti] += std::abs(st.mean - col.paper[i]) <= 2 * st.sd;
      }
      const Stats torque = Summarize(torques);
      // From the first fault on: a table without faults (Table 1) has none to report.
      const bool faulted = !configs[config_index].faults.empty();
      jc["max_torque_from_first_fault"] =
          faulted ? json{{"mean", torque.mean}, {"sd", torque.sd}, {"max", torque.max}}
                  : json(nullptr);
      (ci == 0 ? kf_torque : asif_torque)[ti] = torque.mean;
      const Stats sv = Summarize(vs), sp = Summarize(ps);
      jc["switches_per_run"] = {{"velocity", {{"mean", sv.mean}, {"sd", sv.sd}}},
                                {"pose", {{"mean", sp.mean}, {"sd", sp.sd}}}};
    }
    if (quiet) continue;
    for (int i = 0; i < 5; ++i) {
      char cell[2][64];
      for (int ci = 0; ci < 2; ++ci) {
        const Stats& st = stats[ci][i];
        std::snprintf(cell[ci], sizeof cell[ci], "%.3g +- %.2g [%.3g, %.3g]", st.mean, st.sd,
                      st.min, st.max);
      }
      std::printf("%-6s | %-40s %-8.2g %-6.2f | %-40s %-8.2g %-6.2f\n", kStates[i], cell[0],
                  t.columns[0].paper[i], stats[0][i].mean / t.columns[0].paper[i], cell[1],
                  t.columns[1].paper[i], stats[1][i].mean / t.columns[1].paper[i]);
    }
    std::printf("notes (spec section):\n");
    for (int ci = 0; ci < 2; ++ci)
      for (int i = 0; i < 5; ++i)
        if (*t.columns[ci].notes[i])
          std::printf("  %-12s %-6s %s\n", t.columns[ci].label, kStates[i], t.columns[ci].notes[i]);
  }
  // The two readings of the 4 s pose fault side by side: Table 1's 5 cells and one Table 2's 10.
  {
    json& jr = out["fault_readings"];
    const char* names[2] = {"state_scale", "increment_scale"};
    int score[2][2];
    for (int k = 0; k < 2; ++k) {
      const int ti = k + 1;
      score[k][0] = within_factor[0] + within_factor[ti];
      score[k][1] = within_2sd[0] + within_2sd[ti];
      jr[names[k]] = {{"cells", kPaperCells},
                      {"within_factor_1_43", score[k][0]},
                      {"within_2_sd", args.seeds > 1 ? json(score[k][1]) : json(nullptr)},
                      {"kf_ukf_mean_max_torque", kf_torque[ti]},
                      {"asif_aesif_mean_max_torque", asif_torque[ti]}};
    }
    // A reading is favoured where it fits at least as many cells by both counts and more by one;
    // with one seed there is no sd, and the factor alone decides.
    const bool have_sd = args.seeds > 1;
    auto beats = [&](int a, int b) {
      const bool sd_ok = !have_sd || score[a][1] >= score[b][1];
      return score[a][0] >= score[b][0] && sd_ok &&
             (score[a][0] > score[b][0] || (have_sd && score[a][1] > score[b][1]));
    };
    const int favoured = beats(1, 0) ? 1 : beats(0, 1) ? 0 : -1;
    const std::string verdict =
        favoured < 0
            ? "neither reading fits more cells by both counts"
            : std::string("the cells favour ") + names[favoured] + " (" +
                  std::to_string(score[favoured][0]) + " within a factor 1.43" +
                  (have_sd ? " and " + std::to_string(score[favoured][1]) + " within 2 sd"
                           : std::string()) +
                  ", of " + std::to_string(kPaperCells) + ", against " +
                  std::to_string(score[1 - favoured][0]) +
                  (have_sd ? " and " + std::to_string(score[1 - favoured][1]) : std::string()) +
                  ")";
    // Remark 6: the KF's torque surge at the 4 s fault, "impossible for the robot to reach".
    const std::string remark6 =
        std::string(
            "Remark 6's torque surge: KF+UKF's mean largest wheel torque from the 4 s "
            "fault on is ") +
        FormatShort(kf_torque[1]) + " N m under " + names[0] + " and " + FormatShort(kf_torque[2]) +
        " under " + names[1] + " (ASIF+AESIF " + FormatShort(asif_torque[1]) + " and " +
        FormatShort(asif_torque[2]) + ")";
    jr["verdict"] = verdict;
    jr["remark6"] = remark6;
    jr["favoured"] = favoured < 0 ? json(nullptr) : json(names[favoured]);
    if (!args.common.quiet()) {
      std::printf("\nthe 4 s pose fault's two readings (Table 1's 5 cells and Table 2's 10):\n");
      std::printf("  %-16s %-22s %-12s %-21s %s\n", "reading", "within a factor 1.43",
                  "within 2 sd", "KF+UKF |tau| >= 4 s", "ASIF+AESIF |tau| >= 4 s");
      for (int k = 0; k < 2; ++k)
        std::printf("  %-16s %-22s %-12s %-21s %s\n", names[k],
                    (std::to_string(score[k][0]) + " of " + std::to_string(kPaperCells)).c_str(),
                    args.seeds > 1 ? std::to_string(score[k][1]).c_str() : "- (1 seed)",
                    (FormatShort(kf_torque[k + 1]) + " N m").c_str(),
                    (FormatShort(asif_torque[k + 1]) + " N m").c_str());
      std::printf("  %s; %s\n", verdict.c_str(), remark6.c_str());
    }
  }
  const std::string dir = args.common.OutDir("paper-tables");
  {
    ResultFolder folder(dir, {"tables.json"});
    WriteFileAtomically(folder.path() + "/tables.json", out.dump(2) + "\n");
    folder.Commit();
  }
  if (!args.common.quiet()) {
    if (failed_total)
      std::printf("%ld runs failed (see tables.json \"failures\"); they are left out\n",
                  failed_total);
    std::printf("wrote %s/tables.json\n", dir.c_str());
  }
  return failed_total ? kExitNumericalFailure : kExitOk;
}

}  // namespace

void RegisterPaperTables(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<PaperTablesArgs>();
  CLI::App* sub = root.add_subcommand(
      "paper-tables",
      "Reproduce the paper's Tables 1 and 2 (estimation RMSE, normal and faulty, KF+UKF vs "
      "ASIF+AESIF): runs the four configs/paper/estimation_*.yaml over --seeds seeds and prints "
      "mean and spread beside the paper's values; writes tables.json into --out.");
  // As many runs per config as a campaign shard takes (every result is kept in memory).
  sub->add_option("--seeds", args->seeds, "Number of Monte Carlo seeds per config (default 20)")
      ->check(CountValidator(kMaxSamplesPerShard));
  AddThreadsOption(sub, &args->threads);
  sub->add_option("--configs", args->configs,
                  "Folder holding estimation_{normal,faulty}_{kf_ukf,asif_aesif}.yaml "
                  "(default configs/paper)");
  AddCommonOptions(sub, &args->common);
  sub->footer(
      "Example:\n  biotrack paper-tables --seeds 20 --out runs/tables\n"
      "  biotrack paper-tables --seeds 100 --set simulation.duration=40\n"
      "--set and --seed apply to all four configs; run k uses seed (config seed or --seed) + k.\n"
      "Exit codes: 0 ok, 1 bad input, 3 a run diverged or its integrator failed.");
  commands->push_back({sub, [args]() { return Run(*args); }});
}

}  // namespace biotrack::app
