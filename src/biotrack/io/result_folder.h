#pragma once
// A result folder written as a whole, so that it always holds either the previous run or the new
// one, never a mix (a run killed or stopped by a full disk midway leaves the old result intact).
//
// The files go into a temporary folder beside the result, ".NAME.tmp-HOST-PID"; Commit() puts it
// in NAME's place: an atomic exchange of the two folders where the file system offers one
// (Linux renameat2 RENAME_EXCHANGE), else two renames in a row (the old folder moved aside
// first). The previous content is then removed. A run that ends without Commit() removes its
// temporary folder; one killed leaves it, and the next run into NAME on the same host removes
// every such folder whose process is gone.

#include <string>

namespace biotrack {

class ResultFolder {
 public:
  /// InputError naming `dir` when it is a file or its parent cannot be written.
  explicit ResultFolder(std::string dir);
  ~ResultFolder();
  ResultFolder(const ResultFolder&) = delete;
  ResultFolder& operator=(const ResultFolder&) = delete;

  /// Where to write the files (the temporary folder).
  const std::string& path() const { return tmp_; }
  /// The result folder's name as the user gave it.
  const std::string& target() const { return dir_; }
  /// Puts the written folder in place of the old one. InputError naming the folder on failure.
  void Commit();

 private:
  std::string dir_, tmp_;
  bool committed_ = false;
};

/// Removes, in `folder`, the temporary files that WriteFileAtomically left behind for
/// `name` ("NAME.tmp.PID") when the process PID is gone (killed mid-write).
void RemoveStaleTemporaryFiles(const std::string& folder, const std::string& name);

}  // namespace biotrack
