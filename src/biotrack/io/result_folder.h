#pragma once
// A result folder written as a whole, so that it always holds either the previous run or the new
// one, never a mix (a run killed or stopped by a full disk midway leaves the old result intact).
//
// The files go into a temporary folder beside the result, ".NAME.tmp-HOST-PID"; Commit() puts it
// in NAME's place: an atomic exchange of the two folders where the file system offers one
// (Linux renameat2 RENAME_EXCHANGE), else two renames in a row (the old folder moved aside
// first). The previous content is then removed. A run that ends without Commit() removes its
// temporary folder; one killed leaves it, and the next run into NAME on the same host removes
// every such folder whose process is gone. Only a folder that holds nothing but a result is
// replaced (see the constructor).

#include <string>
#include <vector>

namespace biotrack {

class ResultFolder {
 public:
  /// `own`: the names (files and folders) a result of this command holds in `dir`, with what
  /// other commands add to it (a report folder). A folder that holds anything else, or holds
  /// the working directory, is never replaced: it is written into file by file as before (each
  /// file still atomically), so that no file of the user's is ever removed.
  /// InputError naming `dir` when it is a file or its parent cannot be written.
  ResultFolder(std::string dir, const std::vector<std::string>& own);
  ~ResultFolder();
  ResultFolder(const ResultFolder&) = delete;
  ResultFolder& operator=(const ResultFolder&) = delete;

  /// Where to write the files (the temporary folder).
  const std::string& path() const { return tmp_; }
  /// Puts the written folder in place of the old one. InputError naming the folder on failure.
  void Commit();

 private:
  std::string dir_, tmp_;
  bool committed_ = false;
  bool in_place_ = false;
};

/// Removes, in `folder`, the temporary files that WriteFileAtomically left behind for
/// `name` ("NAME.tmp.PID") when the process PID is gone (killed mid-write).
void RemoveStaleTemporaryFiles(const std::string& folder, const std::string& name);

}  // namespace biotrack
