#pragma once
// `biotrack tune` into a folder, one definition for the command and the Python module: prepare
// the folder (create it, remove what a killed write left, find the checkpoint a resume needs),
// search with the checkpoint kept in the folder as it goes, and on a result replace the folder's
// result files as a whole (tuned.yaml, tuning.json, history.csv, checkpoint.json, verify.json,
// scenarios/; docs of each in tuning/report.h).

#include <string>
#include <vector>

#include "biotrack/tuning/problem.h"
#include "biotrack/tuning/tuner.h"

namespace biotrack::workflows {

struct TuneFolderOptions {
  std::string out;  ///< the folder; empty: no files (Python's tune without out=)
  /// How the caller names the folder and the resume switch in messages ("--out", "--resume";
  /// Python: "out=", "resume=True").
  std::string out_name = "--out", resume_name = "--resume";
  int threads = 1;  ///< evaluation threads (0: one per core, as the Evaluator)
  /// Where the evaluations' runs are made (tuning::RunDispatcher); empty: here, on `threads`.
  tuning::RunDispatcher dispatch;
  tuning::TuneOptions tune;  ///< its checkpoint_path is set here: OUT/checkpoint.json
};

/// What a tune result folder holds (what replacing it may remove).
const std::vector<std::string>& TuneFolderFiles();

/// Runs the search of `problem` as above. InputError for a folder that cannot be made, or a
/// resume without a checkpoint; NumericalError when the search ended without an evaluation. An
/// interrupted search (stop_after) writes no result: its checkpoint holds the evaluations. An
/// exception from tune.on_progress propagates, and no result is written.
tuning::TuneResult TuneToFolder(const tuning::TuningProblem& problem, TuneFolderOptions options);

}  // namespace biotrack::workflows
