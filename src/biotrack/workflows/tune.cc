#include "biotrack/workflows/tune.h"

#include <filesystem>

#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/result_folder.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/report.h"

namespace biotrack::workflows {

const std::vector<std::string>& TuneFolderFiles() {
  // With what `biotrack report` adds to a tune folder.
  static const std::vector<std::string> files = {"tuned.yaml",      "tuning.json", "history.csv",
                                                 "checkpoint.json", "verify.json", "scenarios",
                                                 "report"};
  return files;
}

tuning::TuneResult TuneToFolder(const tuning::TuningProblem& p, TuneFolderOptions o) {
  const std::string& dir = o.out;
  const std::string checkpoint = dir.empty() ? std::string() : dir + "/checkpoint.json";
  if (o.tune.resume && dir.empty())
    throw InputError(o.resume_name + " needs the folder of the checkpoint (" + o.out_name + ")");
  if (o.tune.resume && !std::filesystem::exists(checkpoint))
    throw InputError(checkpoint + ": no checkpoint to resume from (run without " + o.resume_name +
                     ")");
  if (!dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
      throw InputError(o.out_name + " " + dir + ": cannot create the folder: " + ec.message());
    RemoveStaleTemporaryFiles(dir, "checkpoint.json");  // of a run killed mid-write
  }
  tuning::Evaluator evaluator(p, o.threads, o.dispatch);
  o.tune.checkpoint_path = checkpoint;
  tuning::TuneResult r = tuning::Tune(evaluator, o.tune);
  if (r.interrupted) return r;
  if (r.x_best.empty()) throw NumericalError("the search ended without a single evaluation");
  if (!dir.empty()) {
    // The result files replace the old ones as a whole (the checkpoint, which the search kept up
    // to date in the folder, goes with them).
    ResultFolder folder(dir, TuneFolderFiles());
    tuning::WriteTuneFiles(folder.path(), p, r);
    WriteFileAtomically(folder.path() + "/checkpoint.json", ReadFile(checkpoint));
    folder.Commit();
  }
  return r;
}

}  // namespace biotrack::workflows
