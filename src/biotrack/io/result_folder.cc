#include "biotrack/io/result_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>

#include "biotrack/core/error.h"

namespace biotrack {

namespace fs = std::filesystem;

namespace {

std::string HostName() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "host";
  std::string h(buf);
  for (char& c : h)
    if (c == '/' || c == '-') c = '_';
  return h.empty() ? "host" : h;
}

// Whether process `pid` of this host is gone.
bool Gone(const std::string& digits) {
  long pid = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), pid);
  if (ec != std::errc() || end != digits.data() + digits.size() || pid <= 0) return false;
  if (pid == static_cast<long>(::getpid())) return true;  // an earlier object of this process
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

ResultFolder::ResultFolder(std::string dir, const std::vector<std::string>& own)
    : dir_(std::move(dir)) {
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  const fs::path target(dir_);
  std::error_code ec;
  if (fs::exists(target, ec) && !fs::is_directory(target, ec))
    throw InputError("--out " + dir_ + ": is a file; expected a folder for the results");
  if (fs::is_directory(target, ec)) {
    // Replace only a folder that holds a result and nothing else, and never the working
    // directory or a folder holding it.
    bool foreign = false;
    for (const auto& e : fs::directory_iterator(target, ec)) {
      const std::string f = e.path().filename().string();
      bool mine = f.find(".tmp.") != std::string::npos;  // WriteFileAtomically's temporaries
      for (const std::string& o : own) mine = mine || f == o;
      foreign = foreign || !mine;
    }
    std::error_code ec2;
    const std::string here = fs::weakly_canonical(fs::current_path(ec2), ec2).string() + "/";
    const std::string there = fs::weakly_canonical(target, ec2).string() + "/";
    if (foreign || ec || ec2 || here.rfind(there, 0) == 0) {
      in_place_ = true;
      tmp_ = dir_;
      return;
    }
  }
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw InputError("--out " + dir_ + ": cannot create its folder: " + ec.message());
  const std::string name = target.filename().string();
  // Temporaries of earlier runs into the same folder that were killed (this host only: another
  // host's process may still be writing on a shared file system).
  const std::string mine = "." + name + ".tmp-" + HostName() + "-";
  const std::string old = "." + name + ".old-" + HostName() + "-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string f = e.path().filename().string();
    for (const std::string& prefix : {mine, old})
      if (f.rfind(prefix, 0) == 0 && Gone(f.substr(prefix.size()))) fs::remove_all(e.path(), ec);
  }
  tmp_ = (parent / (mine + std::to_string(::getpid()))).string();
  fs::remove_all(tmp_, ec);
  fs::create_directory(tmp_, ec);
  if (ec) throw InputError("--out " + dir_ + ": cannot create a folder beside it: " + ec.message());
}

ResultFolder::~ResultFolder() {
  if (committed_ || in_place_) return;
  std::error_code ec;
  fs::remove_all(tmp_, ec);
}

void ResultFolder::Commit() {
  std::error_code ec;
  if (in_place_) {
    committed_ = true;
    return;
  }
  if (!fs::exists(dir_, ec)) {
    fs::rename(tmp_, dir_, ec);
    if (ec)
      throw InputError("--out " + dir_ + ": cannot move the results in place: " + ec.message());
    committed_ = true;
    return;
  }
  // Swap the two folders in one step; the temporary name then holds the old run.
  if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) != 0) {
    if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
      throw InputError("--out " + dir_ +
                       ": cannot move the results in place: " + std::strerror(errno));
    // No exchange on this file system: move the old folder aside, then the new one in.
    const fs::path parent = fs::path(dir_).has_parent_path() ? fs::path(dir_).parent_path() : ".";
    const std::string aside = (parent / ("." + fs::path(dir_).filename().string() + ".old-" +
                                         HostName() + "-" + std::to_string(::getpid())))
                                  .string();
    fs::remove_all(aside, ec);
    fs::rename(dir_, aside, ec);
    if (ec) throw InputError("--out " + dir_ + ": cannot replace the old results: " + ec.message());
    fs::rename(tmp_, dir_, ec);
    if (ec) {
      std::error_code back;
      fs::rename(aside, dir_, back);
      throw InputError("--out " + dir_ + ": cannot move the results in place: " + ec.message());
    }
    fs::remove_all(aside, ec);
    committed_ = true;
    return;
  }
  committed_ = true;
  fs::remove_all(tmp_, ec);
}

void RemoveStaleTemporaryFiles(const std::string& folder, const std::string& name) {
  std::error_code ec;
  const std::string prefix = name + ".tmp.";
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(prefix, 0) == 0 && Gone(f.substr(prefix.size()))) fs::remove(e.path(), ec);
  }
}

}  // namespace biotrack
