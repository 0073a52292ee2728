// biotrack evaluate PROBLEM --params JSON [--gradient]: one evaluation of a tuning problem as a
// JSON object on stdout, for outside optimizers (docs/config.md).
// biotrack evaluate PROBLEM --params-file FILE|-: one evaluation per line of JSON objects, each
// result on its own line in input order, written and flushed as soon as it and every earlier one
// is done, so that a program on the other end of a pipe can drive it one line at a time.

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "biotrack/core/error.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/problem.h"
#include "biotrack/tuning/report.h"
#include "common.h"

namespace biotrack::app {

namespace {
struct EvaluateArgs {
  std::string problem;
  std::string params = "{}";
  std::string params_file;
  bool gradient = false;
  int threads = 0;
  CommonOptions common;
};

// A parameter set is a few hundred bytes (13 gains: 400); a longer line is refused (and skipped
// to its end without being kept), so that a file without newlines cannot exhaust the memory.
constexpr size_t kMaxLineBytes = size_t{64} << 10;
// With several workers: at most this many lines per worker are read but not yet printed (so at
// most 4 x 64 KiB of input per worker is held).
constexpr size_t kReadAheadPerWorker = 4;

struct Line {
  size_t number = 0;  ///< 1-based, counting blank lines
  std::string text;
  bool too_long = false;
};

// The input of --params-file: a file, or stdin for "-". Reads one line at a time and never
// waits for more input than the line it returns (stdio hands over what the pipe holds).
class LineReader {
 public:
  explicit LineReader(const std::string& path) {
    if (path == "-") {
      f_ = stdin;
      name_ = "stdin";
      return;
    }
    name_ = path;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
      throw InputError("--params-file: " + path + ": cannot read (" + std::strerror(errno) +
                       "); expected a file of JSON objects, one per line, or - for stdin");
    if (S_ISDIR(st.st_mode))
      throw InputError("--params-file: " + path +
                       ": is a directory; expected a file of JSON objects, one per line");
    f_ = std::fopen(path.c_str(), "rb");
    if (!f_)
      throw InputError("--params-file: " + path + ": cannot open (" + std::strerror(errno) + ")");
    owned_ = true;
  }
  ~LineReader() {
    if (owned_) std::fclose(f_);
  }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// The next line that holds more than white space (without its end of line); false at the end.
  bool Next(Line* line) {
    for (;;) {
      if (eof_) return false;
      line->text.clear();
      line->too_long = false;
      line->number = ++number_;
      bool any = false;  // read anything at all on this line
      for (;;) {
        const int c = std::getc(f_);
        if (c == EOF) {
          if (std::ferror(f_))
            throw InputError("--params-file: " + name_ + ": read error at line " +
                             std::to_string(number_) + " (" + std::strerror(errno) + ")");
          eof_ = true;
          break;
        }
        any = true;
        if (c == '\n') break;
        if (line->too_long) continue;
        if (line->text.size() < kMaxLineBytes) {
          line->text.push_back(static_cast<char>(c));
        } else {
          line->too_long = true;
          std::string().swap(line->text);
        }
      }
      if (!any && eof_) return false;
      if (line->too_long || line->text.find_first_not_of(" \t\r\f\v") != std::string::npos)
        return true;
    }
  }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  FILE* f_ = nullptr;
  bool owned_ = false;
  bool eof_ = false;
  size_t number_ = 0;
};

struct LineResult {
  std::string json;  ///< the evaluation, or {"line": k, "error": message}
  int code = kExitOk;
};

// `ev` is made on the first line it serves (a worker of the pool that gets no line costs
// nothing; with `normalize` each Evaluator scores the base gains once, at its first evaluation).
LineResult EvaluateLine(const tuning::TuningProblem& p, std::unique_ptr<tuning::Evaluator>& ev,
                        const Line& line, bool gradient) {
  LineResult r;
  std::string message;
  try {
    if (line.too_long)
      throw InputError("--params-file: line longer than " + std::to_string(kMaxLineBytes) +
                       " bytes; expected one JSON object per line");
    if (line.text.find('\0') != std::string::npos)
      throw InputError(
          "--params-file: line holds a NUL byte (not a text file?); expected one "
          "JSON object per line");
    const std::vector<double> x = tuning::ParametersFromJson(p, line.text);
    if (!ev) ev = std::make_unique<tuning::Evaluator>(p, 1);
    r.json = tuning::EvaluationJson(p, ev->Evaluate(x, gradient));
    return r;
  } catch (const InputError& e) {
    r.code = kExitBadInput;
    message = e.what();
  } catch (const NumericalError& e) {
    r.code = kExitNumericalFailure;
    message = std::string("numerical failure: ") + e.what();
  } catch (const std::exception& e) {
    r.code = kExitNumericalFailure;
    message = e.what();
  }
  const nlohmann::ordered_json j = {{"line", line.number}, {"error", message}};
  // The message may quote bytes of a binary line: replace what is not UTF-8.
  r.json = j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  return r;
}

void Print(const std::string& json) {
  std::fputs(json.c_str(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

// Counts the refused lines and says so on stderr at the end; returns the exit code.
struct Tally {
  int code = kExitOk;
  size_t lines = 0, refused = 0;
  std::vector<size_t> first;  // the first 10 refused lines
  void Add(const Line& l, const LineResult& r) {
    ++lines;
    if (r.code == kExitOk) return;
    if (++refused <= 10) first.push_back(l.number);
    code = std::max(code, r.code);
  }
  int Finish(const std::string& name) const {
    if (refused == 0) return kExitOk;
    std::string list;
    for (size_t i = 0; i < first.size(); ++i) list += (i ? ", " : "") + std::to_string(first[i]);
    if (refused > first.size()) list += ", ...";
    std::fprintf(stderr,
                 "error: --params-file %s: %zu of %zu lines refused (line %s); each has an "
                 "{\"line\", \"error\"} object in its place on stdout\n",
                 name.c_str(), refused, lines, list.c_str());
    return code;
  }
};

int RunSequential(const tuning::TuningProblem& p, LineReader& in, bool gradient) {
  // Made (and the base gains scored, with normalize) before the first line: what is wrong with
  // the problem itself stops the command here.
  auto ev = std::make_unique<tuning::Evaluator>(p, 1);
  ev->ScoreBaseGains();
  Tally tally;
  Line line;
  while (in.Next(&line)) {
    const LineResult r = EvaluateLine(p, ev, line, gradient);
    Print(r.json);
    tally.Add(line, r);
  }
  return tally.Finish(in.name());
}

// One reader thread, `workers` evaluating threads (each with its own single-threaded
// Evaluator), and this thread printing the results in input order as they become ready.
int RunParallel(const tuning::TuningProblem& p, LineReader& in, bool gradient, int workers) {
  std::vector<std::unique_ptr<tuning::Evaluator>> evaluators(static_cast<size_t>(workers));
  // The first before any line, as in RunSequential; the others on their first line.
  evaluators[0] = std::make_unique<tuning::Evaluator>(p, 1);
  evaluators[0]->ScoreBaseGains();

  std::mutex mu;
  std::condition_variable changed;
  std::map<size_t, Line> queue;  // read, not yet taken, by index
  std::map<size_t, std::pair<Line, LineResult>> done;
  size_t read = 0, printed = 0;
  bool reader_done = false;
  std::exception_ptr read_error;
  const size_t ahead = kReadAheadPerWorker * static_cast<size_t>(workers);

  std::thread reader([&] {
    try {
      Line line;
      for (;;) {
        {
          std::unique_lock<std::mutex> lock(mu);
          changed.wait(lock, [&] { return read - printed < ahead; });
        }
        if (!in.Next(&line)) break;
        std::lock_guard<std::mutex> lock(mu);
        queue.emplace(read++, line);
        changed.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      read_error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mu);
    reader_done = true;
    changed.notify_all();
  });
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w)
    pool.emplace_back([&, w] {
      for (;;) {
        std::unique_lock<std::mutex> lock(mu);
        changed.wait(lock, [&] { return !queue.empty() || reader_done; });
        if (queue.empty()) return;
        const size_t index = queue.begin()->first;
        Line line = std::move(queue.begin()->second);
        queue.erase(queue.begin());
        lock.unlock();
        LineResult r = EvaluateLine(p, evaluators[static_cast<size_t>(w)], line, gradient);
        lock.lock();
        done.emplace(index, std::make_pair(std::move(line), std::move(r)));
        changed.notify_all();
      }
    });

  Tally tally;
  for (;;) {
    std::unique_lock<std::mutex> lock(mu);
    changed.wait(lock, [&] { return done.count(printed) || (reader_done && printed == read); });
    if (!done.count(printed)) break;
    auto node = done.extract(printed);
    lock.unlock();
    Print(node.mapped().second.json);
    tally.Add(node.mapped().first, node.mapped().second);
    lock.lock();
    ++printed;
    changed.notify_all();
  }
  reader.join();
  for (auto& t : pool) t.join();
  if (read_error) std::rethrow_exception(read_error);
  return tally.Finish(in.name());
}
}  // namespace

void RegisterEvaluate(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* sub = root.add_subcommand(
      "evaluate",
      "Score one parameter set of a tuning problem: prints {\"cost\", \"constraints\", "
      "\"feasible\", \"gradient\"} as one JSON object on stdout; with --params-file, one such "
      "line per input line.");
  sub->add_option("problem", args->problem, "Tuning problem (YAML); see configs/tune/")->required();
  CLI::Option* params =
      sub->add_option("--params", args->params,
                      "JSON object {\"dotted.key\": value} of the problem's parameters; unnamed "
                      "ones keep the base config's values");
  CLI::Option* params_file = sub->add_option(
      "--params-file", args->params_file,
      "Batch: a file (- for stdin) of such JSON objects, one per line; prints one result line "
      "per non-blank input line, in input order, each flushed as soon as it and every earlier "
      "one is done. Blank lines are skipped; a refused line prints {\"line\": k, \"error\": "
      "message} in its place (k counts every line from 1, the message is --params's) and the "
      "others go on. With --threads N > 1, N lines run at once (each on one thread) and up to "
      "4N lines are read ahead; with N = 1 no line is read before the previous result is out");
  params_file->type_name("FILE");
  sub->add_flag("--gradient", args->gradient,
                "Add dJ/dparameter from CVODES forward sensitivities (continuous mode)");
  AddThreadsOption(sub, &args->threads);
  AddCommonOptions(sub, &args->common, kOptSet | kOptSeed);  // prints JSON, writes nothing
  sub->footer(
      "Examples:\n  biotrack evaluate configs/tune/paper.yaml --params "
      "'{\"controller.dynamic.k4\": 1.2}' --gradient\n"
      "  printf '{\"controller.dynamic.k4\": 1.2}\\n{\"controller.dynamic.k4\": 2.5}\\n' |\n"
      "    biotrack evaluate configs/tune/paper.yaml --params-file - --threads 1\n"
      "The results are the same bit for bit whatever --threads is, and the same as separate "
      "--params runs.\n"
      "Exit codes: 0 ok (even when infeasible: see \"feasible\"), 1 bad problem or params (with "
      "--params-file: any line refused, after every line is printed), 3 a numerical failure "
      "outside the scenarios' runs (a failed run is its scenario's \"status\", exit 0).");
  commands->push_back({sub, [args, params, params_file]() {
                         if (params->count() > 0 && params_file->count() > 0)
                           throw InputError(
                               "--params and --params-file are mutually exclusive: give one "
                               "parameter set with --params, or a file of them, one JSON object "
                               "per line, with --params-file");
                         std::vector<Override> ov = args->common.Overrides();
                         if (params_file->count() > 0) {
                           const int workers = ResolveThreads(args->threads);
                           LineReader in(args->params_file);
                           tuning::TuningProblem p = tuning::LoadTuningProblem(args->problem, ov);
                           if (args->common.seed) p.optimizer.seed = *args->common.seed;
                           if (args->gradient && !p.continuous())
                             throw InputError(p.file +
                                              ": gradients need every scenario in "
                                              "simulation.mode: continuous (the sensitivities "
                                              "are of the continuous loop)");
                           return workers == 1 ? RunSequential(p, in, args->gradient)
                                               : RunParallel(p, in, args->gradient, workers);
                         }
                         tuning::TuningProblem p = tuning::LoadTuningProblem(args->problem, ov);
                         if (args->common.seed) p.optimizer.seed = *args->common.seed;
                         const std::vector<double> x = tuning::ParametersFromJson(p, args->params);
                         tuning::Evaluator ev(p, ResolveThreads(args->threads));
                         const tuning::Evaluation e = ev.Evaluate(x, args->gradient);
                         std::printf("%s\n", tuning::EvaluationJson(p, e).c_str());
                         return kExitOk;
                       }});
}

}  // namespace biotrack::app
