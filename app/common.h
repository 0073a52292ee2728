#pragma once
// What every subcommand shares: --out, --set, --seed, -q/-v, and the exit codes of
// the README.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "biotrack/config/config_io.h"
#include "biotrack/core/threads.h"

namespace biotrack::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitVerificationFailed = 2;
inline constexpr int kExitNumericalFailure = 3;
/// A broken invariant of biotrack itself (a std::logic_error escaped): a bug to report, not a
/// property of the user's input or of the numerics.
inline constexpr int kExitInternalError = 4;
/// A campaign shard stopped before its last sample (--stop-after: a wall-time budget); what is
/// done is kept and the same command finishes it. Distinct from 0 so that a scheduler's
/// `afterok` dependency does not start the merge early.
inline constexpr int kExitIncomplete = 5;

struct CommonOptions {
  std::string out;
  std::vector<std::string> sets;
  std::optional<std::uint64_t> seed;
  int verbosity = 0;  ///< -1 quiet, 0 normal, 1 verbose
  std::vector<Override> Overrides() const;
  /// --out, or runs/<name>-<timestamp> when absent.
  std::string OutDir(const std::string& name) const;
  bool quiet() const { return verbosity < 0; }
};

/// Which of the shared options a subcommand takes; one it does not take is refused by the
/// parser ("The following argument was not expected"), never silently ignored.
enum CommonOption : unsigned { kOptOut = 1, kOptSet = 2, kOptSeed = 4, kOptAll = 7 };

/// Adds -q, -v and the chosen ones of --out, --set, --seed to a subcommand.
void AddCommonOptions(CLI::App* sub, CommonOptions* o, unsigned which = kOptAll);

/// --threads N, the same for every subcommand that runs work in parallel: N worker threads,
/// 0 (the default) one per core.
void AddThreadsOption(CLI::App* sub, int* threads);
// The thread count --threads asks for: ResolveThreads (core/threads.h).

/// Loads a simulation config with the --set overrides and --seed applied.
SimConfig LoadConfigWithOptions(const std::string& path, const CommonOptions& o);

struct Command {
  CLI::App* app;
  std::function<int()> run;
};

void RegisterSimulate(CLI::App& root, std::vector<Command>* commands);
void RegisterPaperTables(CLI::App& root, std::vector<Command>* commands);
void RegisterVerify(CLI::App& root, std::vector<Command>* commands);
void RegisterExport(CLI::App& root, std::vector<Command>* commands);
void RegisterReport(CLI::App& root, std::vector<Command>* commands);
void RegisterFitNoise(CLI::App& root, std::vector<Command>* commands);
void RegisterFilter(CLI::App& root, std::vector<Command>* commands);
void RegisterFitModel(CLI::App& root, std::vector<Command>* commands);
void RegisterTune(CLI::App& root, std::vector<Command>* commands);
void RegisterEvaluate(CLI::App& root, std::vector<Command>* commands);
void RegisterCampaign(CLI::App& root, std::vector<Command>* commands);
void RegisterMerge(CLI::App& root, std::vector<Command>* commands);
void RegisterSchema(CLI::App& root, std::vector<Command>* commands);
/// The text of docs/config.md.
std::string ConfigReference();

}  // namespace biotrack::app
