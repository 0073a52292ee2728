// biotrack evaluate --params-file end to end: one result line per non-blank input line, in input
// order, equal byte for byte to separate `evaluate --params` runs (the independent reference:
// a fresh process per point) whatever --threads is; a refused line leaves an error object in its
// place with the message --params gives; stdin works, also driven one line at a time through a
// pipe that stays open.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace biotrack {
namespace {

using testing::SourcePath;
using testing::TempDir;

const std::string kProblem = SourcePath("configs/tune/paper.yaml");

using testing::Slurp;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

// `biotrack ARGS` with stdout and stderr kept apart (the results are stdout alone).
CliRun RunSplit(const std::string& args, const std::string& dir) {
  const std::string cmd = "timeout -s KILL 120 " + std::string(BIOTRACK_BINARY) + " " + args +
                          " > " + dir + "/stdout 2> " + dir + "/stderr";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  r.out = Slurp(dir + "/stdout");
  r.err = Slurp(dir + "/stderr");
  return r;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

std::string WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Four points that move several gains (distinct costs, so an order swap would show).
const std::vector<std::string> kPoints = {
    R"({"controller.dynamic.k4": 1.2})",
    R"({"controller.kinematic.k1": 2.0, "controller.dynamic.k5": 3.5})",
    R"({"controller.dynamic.neuron4.B": 6.0, "controller.kinematic.k3": 0.8})",
    R"({"controller.dynamic.k4": 1.2})",  // line 1 again: no memory of the lines between
};

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

// The single-mode output of each point, each in its own process.
std::string SingleRuns(const std::vector<std::string>& points, const std::string& flags,
                       const std::string& dir, const std::string& problem = kProblem) {
  std::string all;
  for (const std::string& p : points) {
    const CliRun r = RunSplit("evaluate " + problem + " --params '" + p + "' " + flags, dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    all += r.out;
  }
  return all;
}

TEST(EvaluateBatch, ResultsInOrderEqualToSeparateRunsForAnyThreadCount) {
  const std::string dir = TempDir("evaluate-batch-equal");
  const std::string file = WriteFile(dir + "/points.jsonl", Joined(kPoints));
  // Also with `normalize: true`, where each Evaluator first scores the base gains.
  std::ifstream in(kProblem);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"normalize: false", "normalize: true"},
           {"base: ../paper/", "base: " + SourcePath("configs/paper/")},
           {"config: ../paper/", "config: " + SourcePath("configs/paper/")}}) {
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
  }
  const std::string normalized = WriteFile(dir + "/normalized.yaml", text);
  {
    // At the base gains each of the 3 x 3 ISE terms is divided by itself: the cost is 9 exactly
    // (v/v is 1 in floating point; the line runs the base as the Evaluator's own base run did).
    const std::string base = WriteFile(dir + "/base.jsonl", "{}\n");
    const CliRun r = RunSplit("evaluate " + normalized + " --params-file " + base, dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["cost"].get<double>(), 9.0) << r.out;
  }
  for (const auto& [problem, flags] : std::vector<std::pair<std::string, std::string>>{
           {kProblem, ""}, {kProblem, "--gradient"}, {normalized, ""}}) {
    const std::string single = SingleRuns(kPoints, flags, dir, problem);
    ASSERT_EQ(Lines(single).size(), kPoints.size());
    // Distinct points give distinct costs (else the order check below could not fail).
    const auto cost = [&](size_t k) { return nlohmann::json::parse(Lines(single)[k])["cost"]; };
    EXPECT_NE(cost(0), cost(1));
    EXPECT_NE(cost(1), cost(2));
    EXPECT_EQ(Lines(single)[0], Lines(single)[3]);
    EXPECT_EQ(nlohmann::json::parse(Lines(single)[0]).contains("gradient"), !flags.empty());
    for (const char* threads : {"1", "2", "3"}) {
      const CliRun r = RunSplit(
          "evaluate " + problem + " --params-file " + file + " --threads " + threads + " " + flags,
          dir);
      EXPECT_EQ(r.exit_code, 0) << r.err;
      EXPECT_EQ(r.out, single) << problem << " --threads " << threads << " " << flags;
    }
  }
}

// The message single mode prints for `params` (its stderr without "error: " and the newline).
std::string SingleModeMessage(const std::string& params, const std::string& dir) {
  const CliRun r = RunSplit("evaluate " + kProblem + " --params '" + params + "'", dir);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  std::string m = r.err;
  if (m.rfind("error: ", 0) == 0) m = m.substr(7);
  while (!m.empty() && m.back() == '\n') m.pop_back();
  return m;
}

TEST(EvaluateBatch, RefusedLinesLeaveAnErrorInPlaceAndExitOne) {
  const std::string dir = TempDir("evaluate-batch-errors");
  // Bad JSON, an unknown key, a non-finite value (1e999 overflows to inf), a gain <= 0, an array;
  // blank lines (skipped, but counted in the line numbers).
  const std::vector<std::string> bad = {
      R"({"controller.dynamic.k4": 1.2)", R"({"controller.dynamic.k9": 1})",
      R"({"controller.dynamic.k4": 1e999})", R"({"controller.dynamic.k4": -1})", "[1, 2]"};
  std::string text = kPoints[0] + "\n\n   \n";                            // lines 1-3
  for (const std::string& b : bad) text += b + "\n" + kPoints[1] + "\n";  // lines 4, 6, ...
  const std::string file = WriteFile(dir + "/points.jsonl", text);
  for (const char* threads : {"1", "2"}) {
    const CliRun r =
        RunSplit("evaluate " + kProblem + " --params-file " + file + " --threads " + threads, dir);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("5 of 11 lines refused (line 4, 6, 8, 10, 12)"), std::string::npos)
        << r.err;
    const std::vector<std::string> out = Lines(r.out);
    ASSERT_EQ(out.size(), 1 + 2 * bad.size()) << r.out;
    const std::string good0 = SingleRuns({kPoints[0]}, "", dir);
    const std::string good1 = SingleRuns({kPoints[1]}, "", dir);
    EXPECT_EQ(out[0] + "\n", good0);
    for (size_t b = 0; b < bad.size(); ++b) {
      const nlohmann::json e = nlohmann::json::parse(out[1 + 2 * b]);
      EXPECT_EQ(e["line"], 4 + 2 * b);
      EXPECT_EQ(e["error"], SingleModeMessage(bad[b], dir)) << bad[b];
      EXPECT_EQ(out[2 + 2 * b] + "\n", good1) << "the line after a refused one";
    }
  }
}

TEST(EvaluateBatch, StdinEmptyFilesAndUsage) {
  const std::string dir = TempDir("evaluate-batch-stdin");
  const std::string file = WriteFile(dir + "/points.jsonl", Joined(kPoints));
  const CliRun from_file = RunSplit("evaluate " + kProblem + " --params-file " + file, dir);
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  for (const char* threads : {"1", "2"}) {
    const CliRun r = RunSplit("evaluate " + kProblem + " --params-file - --threads " +
                                  std::string(threads) + " < " + file,
                              dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, from_file.out);
  }
  // No line, or only blank ones (and no end of line): no result, exit 0.
  for (const std::string text : {"", "\n\n  \n", "\t"}) {
    WriteFile(dir + "/empty.jsonl", text);
    const CliRun r =
        RunSplit("evaluate " + kProblem + " --params-file " + dir + "/empty.jsonl", dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");
  }
  // A last line without its end of line still counts; Windows line ends are read too.
  WriteFile(dir + "/crlf.jsonl", kPoints[0] + "\r\n" + kPoints[1]);
  const CliRun crlf =
      RunSplit("evaluate " + kProblem + " --params-file " + dir + "/crlf.jsonl", dir);
  EXPECT_EQ(crlf.exit_code, 0) << crlf.err;
  const std::vector<std::string> all = Lines(from_file.out);
  EXPECT_EQ(Lines(crlf.out), std::vector<std::string>(all.begin(), all.begin() + 2));
  // --params and --params-file together.
  const CliRun both =
      RunSplit("evaluate " + kProblem + " --params '{}' --params-file " + file, dir);
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_NE(both.err.find("--params and --params-file are mutually exclusive"), std::string::npos)
      << both.err;
  EXPECT_EQ(both.out, "");
  // A problem the gradient cannot serve is refused before any line, as --params refuses it.
  const std::string sampled = " --set simulation.mode=sampled --gradient";
  const CliRun one = RunSplit("evaluate " + kProblem + " --params '{}'" + sampled, dir);
  const CliRun batch = RunSplit("evaluate " + kProblem + " --params-file " + file + sampled, dir);
  EXPECT_EQ(one.exit_code, 1);
  EXPECT_EQ(batch.exit_code, 1);
  EXPECT_NE(batch.err.find("gradients need every scenario in simulation.mode: continuous"),
            std::string::npos)
      << batch.err;
  EXPECT_EQ(batch.err, one.err);
  EXPECT_EQ(batch.out, "");
}

// Reads one line from fd within `seconds` ("" on timeout or end of file).
std::string ReadLineWithin(int fd, int seconds) {
  std::string line;
  char c;
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, seconds * 1000) <= 0) return "";
    if (read(fd, &c, 1) != 1) return "";
    if (c == '\n') return line;
    line.push_back(c);
  }
}

// An outside optimizer: writes one point, waits for its result, then writes the next, the pipe
// open all along. The result must come before the next line is written (else this hangs and
// the poll times out).
TEST(EvaluateBatch, DrivenLineByLineThroughAnOpenPipe) {
  const std::string dir = TempDir("evaluate-batch-pipe");
  signal(SIGPIPE, SIG_IGN);  // a command that died must fail the test, not kill it
  const std::string expected = SingleRuns(kPoints, "", dir);
  for (const char* threads : {"1", "2"}) {
    int to_child[2], from_child[2];
    ASSERT_EQ(pipe(to_child), 0);
    ASSERT_EQ(pipe(from_child), 0);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      dup2(to_child[0], 0);
      dup2(from_child[1], 1);
      close(to_child[1]);
      close(from_child[0]);
      execl(BIOTRACK_BINARY, BIOTRACK_BINARY, "evaluate", kProblem.c_str(), "--params-file", "-",
            "--threads", threads, static_cast<char*>(nullptr));
      _exit(127);
    }
    close(to_child[0]);
    close(from_child[1]);
    std::string got;
    for (const std::string& p : kPoints) {
      const std::string line = p + "\n";
      ASSERT_EQ(write(to_child[1], line.data(), line.size()), static_cast<ssize_t>(line.size()));
      const std::string result = ReadLineWithin(from_child[0], 60);
      EXPECT_FALSE(result.empty()) << "no result for " << p << " with --threads " << threads;
      if (result.empty()) {
        kill(pid, SIGKILL);
        break;
      }
      got += result + "\n";
    }
    close(to_child[1]);  // end of input: the command ends
    int status = 0;
    waitpid(pid, &status, 0);
    close(from_child[0]);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    EXPECT_EQ(got, expected) << "--threads " << threads;
  }
}

}  // namespace
}  // namespace biotrack
