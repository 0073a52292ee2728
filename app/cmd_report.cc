// biotrack report DIR: figures and a self-contained HTML page for a run directory (interfaces
// section 1). The drawing is done by scripts/biotrack_report.py with matplotlib; this command
// finds the script and a python3 that has matplotlib, and runs it.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "biotrack/core/error.h"
#include "common.h"

namespace biotrack::app {

namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::string dir;
  CommonOptions common;
};

// Runs argv with stdout/stderr inherited (or silenced); returns the exit status, or -1 when
// the program could not be started.
int Run(const std::vector<std::string>& argv, bool silent) {
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (silent) {
      std::FILE* null = std::fopen("/dev/null", "w");
      if (null) {
        dup2(fileno(null), 1);
        dup2(fileno(null), 2);
      }
    }
    execvp(cargv[0], cargv.data());
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string FindScript() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("BIOTRACK_REPORT_SCRIPT"); env && *env)
    candidates.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path() / "biotrack_report.py");
    candidates.push_back(exe.parent_path() / ".." / "share" / "biotrack" / "biotrack_report.py");
  }
  std::string tried;
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c, ec)) return c.string();
    tried += "\n  " + c.string();
  }
  throw InputError("report: cannot find biotrack_report.py; looked in:" + tried +
                   "\nset BIOTRACK_REPORT_SCRIPT to its path");
}

// The first python3 that imports matplotlib: $BIOTRACK_PYTHON, python3 on PATH, Debian's.
std::string FindPython() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("BIOTRACK_PYTHON"); env && *env) candidates.emplace_back(env);
  candidates.emplace_back("python3");
  candidates.emplace_back("/usr/bin/python3");
  bool any_python = false;
  for (const auto& py : candidates) {
    const int rc = Run({py, "-c", "import matplotlib, numpy"}, true);
    if (rc == 0) return py;
    if (rc != 127 && rc != -1) any_python = true;
  }
  if (!any_python)
    throw InputError(
        "report: python3 not found; install it (apt-get install python3 "
        "python3-matplotlib) or set BIOTRACK_PYTHON");
  throw InputError(
      "report: no python3 with matplotlib and numpy found (tried $BIOTRACK_PYTHON, "
      "python3, /usr/bin/python3); install them: apt-get install python3-matplotlib");
}

}  // namespace

void RegisterReport(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* sub = root.add_subcommand(
      "report",
      "Draw PNG figures and one self-contained HTML page (report.html) for a run directory of "
      "simulate (trajectory.csv, summary.json), tune (history.csv, tuning.json), verify "
      "(verify.json) or campaign/merge (campaign.csv); what is absent is skipped.");
  sub->add_option("dir", args->dir, "Run directory")->required();
  AddCommonOptions(sub, &args->common, kOptOut);
  sub->footer(
      "Example:\n  biotrack simulate configs/paper/circle_bb_bsmc.yaml --out runs/circle\n"
      "  biotrack report runs/circle            # writes runs/circle/report/{report.html,*.png}\n"
      "--out defaults to DIR/report. Needs python3 with matplotlib (Debian: python3-matplotlib);\n"
      "BIOTRACK_PYTHON and BIOTRACK_REPORT_SCRIPT override where they are found.\n"
      "Exit codes: 0 ok, 1 bad input (no run files, unreadable file, no matplotlib).");
  commands->push_back({sub, [args]() {
                         std::error_code ec;
                         if (!fs::is_directory(args->dir, ec))
                           throw InputError(args->dir +
                                            ": no such folder (expected a run directory)");
                         const std::string out = args->common.out.empty()
                                                     ? (fs::path(args->dir) / "report").string()
                                                     : args->common.out;
                         const std::string script = FindScript();
                         const std::string python = FindPython();
                         std::vector<std::string> argv = {python, script, args->dir, "--out", out};
                         if (args->common.quiet()) argv.push_back("--quiet");
                         // The tune page simulates each scenario at the base and tuned gains.
                         const fs::path self = fs::read_symlink("/proc/self/exe", ec);
                         if (!ec) {
                           argv.push_back("--biotrack");
                           argv.push_back(self.string());
                         }
                         const int rc = Run(argv, false);
                         if (rc == 0) return kExitOk;
                         if (rc < 0 || rc == 127)
                           throw InputError("report: could not run " + python + " " + script);
                         return rc == 1 ? kExitBadInput : kExitNumericalFailure;
                       }});
}

}  // namespace biotrack::app
