// biotrack._core: the C++ side of `import biotrack` (python/biotrack/__init__.py wraps it).
//
// Each function does what its command does, through the same library calls: it loads the
// config or problem the way the command does (a dict is a config's YAML tree, its relative paths
// resolved against base_dir), releases the GIL while the libraries run, and turns the result
// into the dict of the command's JSON (or YAML) output. Errors: biotrack::InputError ->
// biotrack.InputError (a ValueError), NumericalError and any other C++ exception ->
// biotrack.SolverError (a RuntimeError); a Python exception raised in a progress callback stops
// the run and propagates as itself.

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "biotrack/analysis/verify.h"
#include "biotrack/campaign/campaign.h"
#include "biotrack/campaign/campaign_files.h"
#include "biotrack/config/build.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/core/number.h"
#include "biotrack/core/stop.h"
#include "biotrack/core/threads.h"
#include "biotrack/core/version.h"
#include "biotrack/deploy/load.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/result_folder.h"
#include "biotrack/runtime/controller.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/noise_fit.h"
#include "biotrack/tuning/problem.h"
#include "biotrack/tuning/report.h"
#include "biotrack/tuning/tuner.h"
#include "biotrack/workflows/campaign_shard.h"
#include "biotrack/workflows/filter_log.h"
#include "biotrack/workflows/fit_model.h"
#include "biotrack/workflows/fit_noise.h"
#include "biotrack/workflows/run_files.h"
#include "biotrack/workflows/tune.h"

namespace py = pybind11;
using nlohmann::json;

namespace biotrack::python {

namespace {

constexpr const char* kDictName = "(config dict)";

// ---- conversions --------------------------------------------------------------------------

template <class Json>
py::object FromJson(const Json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return py::none();
    case json::value_t::boolean:
      return py::bool_(j.template get<bool>());
    case json::value_t::number_integer:
      return py::int_(j.template get<std::int64_t>());
    case json::value_t::number_unsigned:
      return py::int_(j.template get<std::uint64_t>());
    case json::value_t::number_float: {  // as the JSON file has it: null for inf and nan
      const double x = j.template get<double>();
      return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none());
    }
    case json::value_t::string:
      return py::str(j.template get<std::string>());
    case json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(FromJson(x));
      return std::move(l);
    }
    case json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = FromJson(it.value());
      return std::move(d);
    }
    default:
      return py::none();
  }
}

// A YAML scalar as Python reads it from YAML 1.2's core schema: null, bool, int, float, or str
// (a quoted scalar stays a string).
py::object FromYamlScalar(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return py::str(s);
  if (s == "~" || s == "null" || s == "Null" || s == "NULL" || s.empty()) return py::none();
  if (s == "true" || s == "True" || s == "TRUE") return py::bool_(true);
  if (s == "false" || s == "False" || s == "FALSE") return py::bool_(false);
  {
    const char* b = s.data() + (s[0] == '+' ? 1 : 0);
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(b, s.data() + s.size(), v);
    if (ec == std::errc() && end == s.data() + s.size()) return py::int_(v);
    // Beyond int64 (half of all 64-bit seeds): an exact unsigned integer, not a float.
    std::uint64_t u = 0;
    const auto [uend, uec] = std::from_chars(b, s.data() + s.size(), u);
    if (uec == std::errc() && uend == s.data() + s.size()) return py::int_(u);
  }
  {
    double v = 0;
    if (ParseNumber(s, &v)) return py::float_(v);
  }
  return py::str(s);
}

py::object FromYaml(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      return FromYamlScalar(n);
    case YAML::NodeType::Sequence: {
      py::list l;
      for (const YAML::Node& x : n) l.append(FromYaml(x));
      return std::move(l);
    }
    case YAML::NodeType::Map: {
      py::dict d;
      for (auto it = n.begin(); it != n.end(); ++it)
        d[py::str(it->first.Scalar())] = FromYaml(it->second);
      return std::move(d);
    }
    default:
      return py::none();
  }
}

std::string TypeName(py::handle h) { return py::str(py::type::handle_of(h).attr("__name__")); }

// A Python value as the YAML tree a config file would give: dicts are maps, lists, tuples and
// numpy arrays sequences, numbers, bools, None and strings scalars. `where` names the value in
// an error ("config dict: robot.mass").
YAML::Node ToYaml(py::handle h, const std::string& where, int depth = 0) {
  if (depth > 64)
    throw InputError(where +
                     ": nested deeper than 64 levels (a dict or list that contains itself?)");
  if (h.is_none()) return YAML::Node(YAML::NodeType::Null);
  if (PyBool_Check(h.ptr())) return YAML::Node(h.ptr() == Py_True ? "true" : "false");
  if (py::isinstance<py::str>(h)) return YAML::Node(h.cast<std::string>());
  // numpy: a 0-d array is its one value; a numpy bool is a bool (not the number 1), and a
  // complex value, Python's or numpy's, is no config value (float() would drop its imaginary
  // part with a warning).
  if (py::isinstance<py::array>(h) && py::reinterpret_borrow<py::array>(h).ndim() == 0)
    return ToYaml(h.attr("item")(), where, depth + 1);
  if (PyComplex_Check(h.ptr()) ||
      (py::hasattr(h, "dtype") && !py::isinstance<py::array>(h) &&
       py::str(h.attr("dtype").attr("kind")).cast<std::string>() == "c"))
    throw InputError((where.empty() ? std::string(kDictName) : where) +
                     ": expected a real number, found the complex value " +
                     py::repr(h).cast<std::string>());
  if (py::hasattr(h, "dtype") && !py::isinstance<py::array>(h) &&
      py::str(h.attr("dtype").attr("kind")).cast<std::string>() == "b")
    return YAML::Node(py::bool_(h.attr("item")()).cast<bool>() ? "true" : "false");
  if (PyFloat_Check(h.ptr())) return YAML::Node(FormatNumber(PyFloat_AsDouble(h.ptr())));
  if (PyLong_Check(h.ptr()) || (PyIndex_Check(h.ptr()) && !py::isinstance<py::array>(h)))
    return YAML::Node(
        py::str(py::reinterpret_steal<py::object>(PyNumber_Index(h.ptr()))).cast<std::string>());
  if (py::isinstance<py::dict>(h) || py::hasattr(h, "keys")) {
    YAML::Node m(YAML::NodeType::Map);
    for (auto item : py::reinterpret_borrow<py::object>(h).attr("items")()) {
      const auto kv = item.cast<py::tuple>();
      if (!py::isinstance<py::str>(kv[0]))
        throw InputError((where.empty() ? std::string(kDictName) : where) +
                         ": expected string keys, found the " + TypeName(kv[0]) + " key " +
                         py::repr(kv[0]).cast<std::string>());
      const std::string key = kv[0].cast<std::string>();
      // Appended, not looked up (m[key] searches the map: quadratic in the keys).
      if (py::isinstance<py::dict>(h))
        m.force_insert(key, ToYaml(kv[1], where.empty() ? key : where + "." + key, depth + 1));
      else
        m[key] = ToYaml(kv[1], where.empty() ? key : where + "." + key, depth + 1);
    }
    return m;
  }
  if (py::isinstance<py::list>(h) || py::isinstance<py::tuple>(h) || py::isinstance<py::array>(h)) {
    YAML::Node s(YAML::NodeType::Sequence);
    size_t i = 0;
    for (auto x : py::reinterpret_borrow<py::iterable>(h))
      s.push_back(ToYaml(x, where + "[" + std::to_string(i++) + "]", depth + 1));
    return s;
  }
  if (PyNumber_Check(h.ptr()) && py::hasattr(h, "__float__")) {  // numpy float32 and the like
    const auto f = py::reinterpret_steal<py::object>(PyNumber_Float(h.ptr()));
    if (!f) throw py::error_already_set();
    return YAML::Node(FormatNumber(PyFloat_AsDouble(f.ptr())));
  }
  if (py::hasattr(h, "__fspath__"))
    return YAML::Node(py::module_::import("os").attr("fspath")(h).cast<std::string>());
  throw InputError((where.empty() ? std::string(kDictName) : where) +
                   ": expected a number, string, bool, None, list or dict, found a " + TypeName(h));
}

// The overrides of a dict {dotted.key: value}, as the command's --set (and --seed) make them.
std::vector<Override> OverridesFrom(const py::object& overrides, std::optional<std::uint64_t> seed,
                                    bool seed_as_override = true) {
  std::vector<Override> out;
  if (!overrides.is_none()) {
    if (!py::isinstance<py::dict>(overrides))
      throw InputError("overrides: expected a dict {\"dotted.key\": value}, found a " +
                       TypeName(overrides));
    for (auto kv : py::reinterpret_borrow<py::dict>(overrides)) {
      if (!py::isinstance<py::str>(kv.first))
        throw InputError("overrides: expected string keys (dotted.key), found " +
                         py::repr(kv.first).cast<std::string>());
      Override o;
      o.key = kv.first.cast<std::string>();
      if (o.key.empty()) throw InputError("overrides: expected dotted.key, found an empty key");
      o.origin = "overrides['" + o.key + "']";
      o.value = ToYaml(kv.second, o.origin);
      out.push_back(o);
    }
  }
  if (seed && seed_as_override) {
    Override o;
    o.key = "seed";
    o.value = YAML::Node(std::to_string(*seed));
    o.origin = "seed=" + std::to_string(*seed);
    out.push_back(o);
  }
  return out;
}

struct LoadedConfig {
  SimConfig config;
  std::string file;  ///< the path, or kDictName
};

// A path loads as the command loads it; a dict parses as that file's YAML tree would, with
// relative paths (a reference CSV) against base_dir.
LoadedConfig LoadConfig(const py::object& config, const std::vector<Override>& overrides,
                        const std::string& base_dir) {
  if (py::isinstance<py::str>(config) || py::hasattr(config, "__fspath__")) {
    const std::string path = py::module_::import("os").attr("fspath")(config).cast<std::string>();
    py::gil_scoped_release nogil;
    return {LoadSimConfig(path, overrides), path};
  }
  if (!py::isinstance<py::dict>(config))
    throw InputError("config: expected a path or a dict in the config schema, found a " +
                     TypeName(config));
  YAML::Node root = ToYaml(config, "");
  py::gil_scoped_release nogil;
  for (const Override& o : overrides) ApplyOverride(root, o);
  return {ParseSimConfig(root, kDictName, base_dir.empty() ? "." : base_dir, overrides), kDictName};
}

// trajectory.csv's columns as numpy arrays: allocated with the GIL, filled without it. The
// columns are views into one block from the output table's allocator (sim/output.h: transparent
// huge pages for large blocks), which the last array alive frees: numpy's own allocation took
// one page fault per 4 KiB, and two threads filling long runs waited on each other's faults.
struct ColumnBlock {
  double* data;
  size_t bytes;
};
py::dict TrajectoryDict(const Trajectory& tr) {
  py::dict d;
  const std::vector<int> cols = tr.Columns();
  const size_t n = tr.rows.size();
  const size_t bytes = std::max<size_t>(1, n * cols.size()) * sizeof(double);
  auto* block = new ColumnBlock{static_cast<double*>(AllocateTable(bytes)), bytes};
  py::capsule owner(block, [](void* p) {
    auto* b = static_cast<ColumnBlock*>(p);
    FreeTable(b->data, b->bytes);
    delete b;
  });
  std::vector<double*> data;
  for (size_t j = 0; j < cols.size(); ++j) {
    double* column = block->data + j * n;
    py::array_t<double> a({static_cast<py::ssize_t>(n)}, {static_cast<py::ssize_t>(sizeof(double))},
                          column, owner);
    data.push_back(column);
    d[py::str(ColumnNames()[static_cast<size_t>(cols[j])])] = std::move(a);
  }
  {
    py::gil_scoped_release nogil;
    for (size_t k = 0; k < n; ++k) {  // one pass over the rows, each column written in order
      const OutputRow& row = tr.rows[k];
      for (size_t j = 0; j < cols.size(); ++j) data[j][k] = row[static_cast<size_t>(cols[j])];
    }
  }
  return d;
}

// A Python exception raised inside a callback that C++ code called: it is kept here and
// re-raised once the C++ call has returned (and the GIL is held again).
struct CallbackError {
  std::optional<py::error_already_set> error;
  void Rethrow() {
    if (error) {
      py::error_already_set e = std::move(*error);
      error.reset();
      throw e;
    }
  }
};
struct CallbackAbort : std::runtime_error {
  CallbackAbort() : std::runtime_error("stopped by the Python callback") {}
};

// Runs `work` on a worker thread while this thread (holding the GIL on entry) waits without
// it and checks Python's signals every 100 ms (Python handles signals only on its main thread):
// Ctrl-C goes into `cb_error` (which the work's own callbacks may share) and sets `stop`, which
// the work polls (answering by returning, or by throwing CallbackAbort). Any other exception of
// the work is rethrown here; `cb_error` is the caller's to rethrow.
template <class Work>
void RunInterruptibly(std::atomic<bool>* stop, CallbackError* cb_error, Work&& work) {
  std::exception_ptr run_error;
  {
    py::gil_scoped_release nogil;
    std::mutex done_mutex;
    std::condition_variable done_cv;
    bool done = false;
    std::thread runner([&] {
      try {
        work();
      } catch (const CallbackAbort&) {
      } catch (const Stopped&) {
      } catch (...) {
        run_error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(done_mutex);
      done = true;
      done_cv.notify_all();
    });
    while (true) {
      {
        std::unique_lock<std::mutex> lock(done_mutex);
        if (done_cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return done; })) break;
      }
      py::gil_scoped_acquire gil;
      if (!cb_error->error && PyErr_CheckSignals() != 0) {
        cb_error->error = py::error_already_set();
        stop->store(true);
      }
    }
    runner.join();
  }
  // Once Ctrl-C stopped it, whatever the work threw on the way out is of the stop: the
  // KeyboardInterrupt in cb_error is what the caller raises.
  if (run_error && !stop->load()) std::rethrow_exception(run_error);
}

// ---- simulate -----------------------------------------------------------------------------

py::dict SimulatePy(const py::object& config, const py::object& overrides,
                    std::optional<std::uint64_t> seed, const std::string& base_dir,
                    std::optional<std::uint64_t> sample, bool trajectory) {
  LoadedConfig c = LoadConfig(config, OverridesFrom(overrides, seed), base_dir);
  SimulationResult r;
  // Ctrl-C stops the run at its next output row (a long run would otherwise hold it to the end).
  std::atomic<bool> stop{false};
  CallbackError cb_error;
  RunInterruptibly(&stop, &cb_error, [&] {
    if (sample)
      c.config = SampleConfig(c.config, CampaignSpecFromConfig(c.config, c.file), *sample);
    RunOptions o;
    o.record_trajectory = trajectory;
    o.on_row = [&](const OutputRow&) {
      if (stop.load(std::memory_order_relaxed)) throw CallbackAbort();
    };
    r = Simulate(c.config, o);
  });
  cb_error.Rethrow();
  py::dict out;
  out["status"] = RunStatusName(r.status);
  out["message"] = r.message;
  out["summary"] = FromJson(SummaryJson(r));
  out["trajectory"] = trajectory ? py::object(TrajectoryDict(r.trajectory)) : py::none();
  out["config"] = FromYaml(SimConfigToNode(c.config));
  out["config_yaml"] = SimConfigToYaml(c.config);
  return out;
}

// ---- evaluate / tune ----------------------------------------------------------------------

// A loaded tuning problem with its evaluator (the integrator memory is kept between calls).
class Problem {
 public:
  Problem(const std::string& path, const py::object& overrides, std::optional<std::uint64_t> seed,
          int threads)
      : threads_((ResolveThreads(threads, "threads"), threads)) {  // 0 stays the Evaluator's
    // As `biotrack evaluate`: --set and --seed into every scenario config, the seed also the
    // optimizer's.
    const std::vector<Override> ov = OverridesFrom(overrides, seed);
    py::gil_scoped_release nogil;
    problem_ = tuning::LoadTuningProblem(path, ov);
    if (seed) problem_.optimizer.seed = *seed;
  }

  // The command's JSON object, plus constraint_gradients with a gradient (the gradients of the
  // smooth constraint values the tuner holds) and, with `smooth`, those values.
  // params: the command's --params text (a str), or (key, value) pairs.
  py::dict Evaluate(const py::object& params, bool gradient, bool smooth) {
    std::optional<std::string> text;
    std::vector<std::pair<std::string, double>> values;
    if (py::isinstance<py::str>(params))
      text = params.cast<std::string>();
    else
      values = params.cast<std::vector<std::pair<std::string, double>>>();
    tuning::Evaluation e;
    json j;
    {
      py::gil_scoped_release nogil;
      std::lock_guard<std::mutex> lock(mutex_);
      const std::vector<double> x = text ? tuning::ParametersFromJson(problem_, *text)
                                         : tuning::ParametersFromValues(problem_, values, "params");
      if (!evaluator_) evaluator_ = std::make_unique<tuning::Evaluator>(problem_, threads_);
      e = evaluator_->Evaluate(x, gradient);
      j = tuning::ToJson(problem_, e);
    }
    if (e.has_gradient) {
      json g = json::object();
      for (const tuning::ConstraintValue& c : e.constraints) {
        json gc = json::object();
        for (size_t k = 0; k < problem_.parameters.size() && k < c.smooth_gradient.size(); ++k)
          gc[problem_.parameters[k].key] = c.smooth_gradient[k];
        g[c.name] = gc;
      }
      j["constraint_gradients"] = g;
    }
    if (smooth) {
      json v = json::object();
      for (const tuning::ConstraintValue& c : e.constraints) v[c.name] = c.smooth;
      j["smooth_constraints"] = v;
    }
    return FromJson(j);
  }

  const tuning::TuningProblem& problem() const { return problem_; }
  std::vector<std::string> Keys() const {
    std::vector<std::string> k;
    for (const auto& p : problem_.parameters) k.push_back(p.key);
    return k;
  }
  std::vector<double> Lower() const {
    std::vector<double> v;
    for (const auto& p : problem_.parameters) v.push_back(p.lower);
    return v;
  }
  std::vector<double> Upper() const {
    std::vector<double> v;
    for (const auto& p : problem_.parameters) v.push_back(p.upper);
    return v;
  }
  std::vector<double> Base() const { return tuning::BaseParameters(problem_); }
  bool Continuous() const { return problem_.continuous(); }

 private:
  tuning::TuningProblem problem_;
  std::unique_ptr<tuning::Evaluator> evaluator_;
  std::mutex mutex_;
  int threads_ = 0;
};

// What a dask task of `tune(client=)` runs: the problem loaded as tune loads it (its overrides,
// no seed: the runs do not read the optimizer's), with fresh_seeds as the re-score's, making
// ranges of an evaluation's runs as records for the client's Evaluator (tuning::RunDispatcher).
class TuneRuns {
 public:
  TuneRuns(const std::string& path, const py::object& overrides, int fresh_seeds, int threads) {
    const std::vector<Override> ov = OverridesFrom(overrides, std::nullopt);
    ResolveThreads(threads, "threads");
    py::gil_scoped_release nogil;
    problem_ = tuning::LoadTuningProblem(path, ov);
    evaluator_ = std::make_unique<tuning::Evaluator>(problem_, threads);
    if (fresh_seeds > 0) evaluator_ = evaluator_->FreshSeeds(fresh_seeds);
  }
  py::bytes Runs(const std::vector<double>& x, bool gradient, size_t first, size_t last) {
    std::string record;
    {
      py::gil_scoped_release nogil;
      std::lock_guard<std::mutex> lock(mutex_);
      record = evaluator_->Runs(x, gradient, first, last);
    }
    return py::bytes(record);
  }
  const std::string& Hash() const { return problem_.hash; }
  size_t NumRuns() const { return evaluator_->num_runs(); }

 private:
  tuning::TuningProblem problem_;
  std::unique_ptr<tuning::Evaluator> evaluator_;
  std::mutex mutex_;
};

py::dict TunePy(const std::string& path, const py::object& overrides,
                std::optional<std::uint64_t> seed, int threads, const std::string& out, bool resume,
                const py::object& progress, const py::object& dispatch) {
  // As `biotrack tune`: --set into every scenario, --seed the optimizer's seed only.
  const std::vector<Override> ov = OverridesFrom(overrides, seed, /*seed_as_override=*/false);
  CallbackError cb_error;
  tuning::TuneResult r;
  std::unique_ptr<tuning::TuningProblem> p;
  {
    py::gil_scoped_release nogil;
    p = std::make_unique<tuning::TuningProblem>(tuning::LoadTuningProblem(path, ov));
    if (seed) p->optimizer.seed = *seed;
    workflows::TuneFolderOptions o;
    o.out = out;
    o.out_name = "out=";
    o.resume_name = "resume=True";
    ResolveThreads(threads, "threads");  // refuses what is out of range; 0 stays the Evaluator's
    o.threads = threads;
    o.tune.resume = resume;
    if (!dispatch.is_none())
      // dispatch(problem_hash, fresh_seeds, x, gradient, num_runs) -> the records (a list of
      // bytes); an exception it raises (Ctrl-C in a gather, a task's error) stops the search.
      o.dispatch = [&](const tuning::RunBatch& b) {
        py::gil_scoped_acquire gil;
        try {
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          const py::object records =
              dispatch(b.problem_hash, b.fresh_seeds, b.x, b.gradient, b.num_runs);
          std::vector<std::string> texts;
          for (const py::handle record : records) texts.push_back(record.cast<std::string>());
          return texts;
        } catch (py::error_already_set& e) {
          cb_error.error = std::move(e);
          throw CallbackAbort();
        } catch (const py::cast_error&) {
          throw InputError("tune: the cluster's tasks returned something other than run records");
        }
      };
    o.tune.on_progress = [&](const tuning::TuneProgress& pr) {
      py::gil_scoped_acquire gil;
      try {
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (!progress.is_none()) {
          py::dict d;
          d["evaluations"] = pr.evaluations;
          d["max_evaluations"] = pr.max_evaluations;
          d["best_cost"] = pr.best_cost;
          d["feasible"] = pr.feasible;
          d["violation"] = pr.violation;
          d["elapsed"] = pr.elapsed;
          d["remaining"] = pr.remaining;
          d["phase"] = pr.phase;
          progress(d);
        }
      } catch (py::error_already_set& e) {
        cb_error.error = std::move(e);
        throw CallbackAbort();
      }
    };
    try {
      r = workflows::TuneToFolder(*p, o);  // as `biotrack tune --out`
    } catch (const CallbackAbort&) {
    }
  }
  cb_error.Rethrow();
  py::dict d = FromJson(tuning::ToJson(*p, r));
  d["tuned_config_yaml"] = tuning::TunedYaml(*p, r);
  return d;
}

// ---- verify -------------------------------------------------------------------------------

py::dict VerifyPy(const py::object& config, double dv, double dw,
                  std::optional<double> tracking_tolerance, const py::object& overrides,
                  std::optional<std::uint64_t> seed, const std::string& base_dir) {
  analysis::VerifyOptions o;
  o.dv = dv;
  o.dw = dw;
  o.tracking_tolerance = tracking_tolerance;
  if (seed) o.lyapunov.seed = *seed;
  const LoadedConfig c = LoadConfig(config, OverridesFrom(overrides, seed), base_dir);
  json j;
  // Ctrl-C stops it within a simulation's output row or a dynamic-loop output step
  // (core/stop.h), where it would otherwise hold on to the end (25 s on a stiff loop).
  std::atomic<bool> stop{false};
  CallbackError cb_error;
  RunInterruptibly(&stop, &cb_error, [&] {
    const StopScope scope(&stop);
    o.Validate();
    j = analysis::ToJson(analysis::Verify(c.config, o));
  });
  cb_error.Rethrow();
  return FromJson(j);
}

// ---- fit-model, export -------------------------------------------------------------------

// model.yaml's mapping, as `biotrack fit-model LOG --config CONFIG [--out OUT]` (the same
// workflow); with `out`, the folder the command writes.
py::dict FitModelPy(const std::string& log_path, const py::object& config,
                    const py::object& overrides, int input_delay, const std::string& out,
                    const std::string& base_dir) {
  const LoadedConfig c = LoadConfig(config, OverridesFrom(overrides, std::nullopt), base_dir);
  std::string yaml;
  {
    py::gil_scoped_release nogil;
    const ModelFitResult r = workflows::RunModelFit(log_path, c.config, input_delay, c.file);
    if (!out.empty()) workflows::WriteModelFitFolder(out, r, log_path);
    yaml = ModelFitToYaml(r, log_path);
  }
  return FromYaml(YAML::Load(yaml));
}

// The deployment file's text, as `biotrack export CONFIG --format F` writes it (the same code,
// refusing a file the runtime would refuse); with `out`, written there.
std::string ExportPy(const py::object& config, const std::string& format, const std::string& node,
                     const std::string& ros_namespace, const py::object& overrides,
                     const std::string& out, const std::string& base_dir) {
  ExportOptions o;
  o.format = ParseExportFormat(format, "format");
  o.node = node;
  o.ros_namespace = ros_namespace;
  const LoadedConfig c = LoadConfig(config, OverridesFrom(overrides, std::nullopt), base_dir);
  o.source = c.file;  // ExportConfig validates the options
  py::gil_scoped_release nogil;
  if (!out.empty() && std::filesystem::is_directory(out))
    throw InputError("out " + out + ": is a folder; expected the deployment file's path");
  const std::string text =
      ExportDeployable(c.config, o, out.empty() ? o.node + ExportExtension(o.format) : out);
  if (!out.empty()) WriteFileAtomically(out, text);
  return text;
}

// ---- fit-noise ----------------------------------------------------------------------------

py::dict FitNoisePy(const std::string& log_path, const std::string& model_name,
                    const py::object& config, const py::object& overrides,
                    const std::string& method, bool full, double false_switch_rate,
                    const std::string& base_dir) {
  if (model_name != "velocity" && model_name != "pose")
    throw InputError("model: expected 'velocity' or 'pose', found '" + model_name + "'");
  if (method != "mle" && method != "als")
    throw InputError("method: expected 'mle' or 'als', found '" + method + "'");
  NoiseFitOptions o;
  o.method = method == "als" ? NoiseFitMethod::kAls : NoiseFitMethod::kMle;
  o.full = full;
  o.false_switch_rate = false_switch_rate;
  const std::vector<Override> ov = OverridesFrom(overrides, std::nullopt);
  // As the command: the robot the log was recorded on (the config's plant), from config= or
  // the config.resolved.yaml beside the log; the velocity model has no default robot.
  if (!config.is_none()) {
    o.robot = workflows::LoggedRobot(LoadConfig(config, ov, base_dir).config);
  } else if (const std::string beside = workflows::ConfigBesideLog(log_path); !beside.empty()) {
    o.robot = workflows::LoggedRobot(LoadConfig(py::str(beside), ov, base_dir).config);
  } else if (model_name == "velocity") {
    throw InputError(workflows::NoRobotForVelocityFit(log_path, "config="));
  }
  std::string yaml;
  {
    py::gil_scoped_release nogil;
    const std::string invalid = o.Validate();
    if (!invalid.empty()) throw InputError(invalid);
    const NoiseModel model = model_name == "pose" ? NoiseModel::kPose : NoiseModel::kVelocity;
    const NoiseLog log = ReadNoiseLog(log_path, model, o.full);
    yaml = NoiseFitToYaml(workflows::RunNoiseFit(log, o));
  }
  return FromYaml(YAML::Load(yaml));
}

// ---- filter -------------------------------------------------------------------------------

using Rows = py::array_t<double, py::array::c_style | py::array::forcecast>;

// An n x d array (a 1-D array of length d is one row); `what` names it in messages.
Eigen::MatrixXd MatrixFrom(const py::object& o, int d, const char* what) {
  const Rows a = Rows::ensure(o);
  if (!a) throw InputError(std::string(what) + ": expected an array of numbers");
  const bool flat = a.ndim() == 1;
  if (!(flat || a.ndim() == 2) || (flat ? a.shape(0) % d != 0 : a.shape(1) != d))
    throw InputError(std::string(what) + ": expected " + std::to_string(d) +
                     " columns, found shape (" +
                     (a.ndim() >= 1 ? std::to_string(a.shape(0)) : std::string()) +
                     (a.ndim() >= 2 ? ", " + std::to_string(a.shape(1)) : std::string()) + ")");
  const py::ssize_t n = flat ? a.shape(0) / d : a.shape(0);
  Eigen::MatrixXd m(n, d);
  const double* p = a.data();
  for (py::ssize_t i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) m(i, j) = p[i * d + j];
  return m;
}

py::array_t<double> ArrayOf(const Eigen::MatrixXd& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return a;
}

py::array_t<double> Array1(const std::vector<double>& x) {
  py::array_t<double> a(static_cast<py::ssize_t>(x.size()));
  for (size_t i = 0; i < x.size(); ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = x[i];
  return a;
}

// biotrack.Filter: the config's velocity or pose filter (workflows/filter_log.h), stepped one
// row at a time or run over arrays; `run` is `biotrack filter`'s code on the arrays.
class FilterPy {
 public:
  FilterPy(const py::object& config, const std::string& kind, const py::object& overrides,
           const std::string& base_dir)
      : config_(LoadConfig(config, OverridesFrom(overrides, std::nullopt), base_dir).config),
        filter_(config_, KindOf(kind)) {}

  py::array_t<double> Step(const py::object& u, const py::object& z, const py::object& u_cov) {
    const Eigen::MatrixXd um = MatrixFrom(u, 2, "u");
    if (um.rows() != 1) throw InputError("u: expected 2 numbers (one row)");
    Eigen::VectorXd zv = Eigen::VectorXd::Constant(filter_.dim(), NAN);
    if (!z.is_none()) {
      const Eigen::MatrixXd zm = MatrixFrom(z, filter_.dim(), "z");
      if (zm.rows() != 1)
        throw InputError("z: expected " + std::to_string(filter_.dim()) + " numbers (one row)");
      zv = zm.row(0).transpose();
    }
    Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
    if (u_cov.is_none() && filter_.takes_input_cov())
      throw InputError(
          "u_cov: this pose filter propagates its input's covariance (input_uncertainty: "
          "velocity_filter); pass u_cov (2 x 2, zeros for an exact input), or configure "
          "input_uncertainty: none");
    if (!u_cov.is_none()) {
      const Eigen::MatrixXd cm = MatrixFrom(u_cov, 2, "u_cov");
      if (cm.rows() != 2) throw InputError("u_cov: expected a 2 x 2 matrix");
      c = cm;
    }
    filter_.Step(static_cast<double>(k_) * filter_.period(), um.row(0).transpose(), zv, &c);
    ++k_;
    return State();
  }

  py::dict Run(const py::object& t, const py::object& inputs, const py::object& measurements,
               const py::object& input_cov) {
    workflows::FilterLog log;
    log.kind = filter_.kind();
    log.source = "(arrays)";
    const Eigen::MatrixXd tm = MatrixFrom(t, 1, "t");
    log.t.assign(tm.data(), tm.data() + tm.rows());
    log.inputs = MatrixFrom(inputs, 2, "inputs");
    log.measurements = MatrixFrom(measurements, filter_.dim(), "measurements");
    if (!input_cov.is_none()) {
      log.input_cov = MatrixFrom(input_cov, 3, "input_cov");
      if (log.input_cov.rows() != tm.rows())
        throw InputError("input_cov: expected one row (var_v, var_omega, cov_v_omega) per time");
    }
    if (log.inputs.rows() != tm.rows() || log.measurements.rows() != tm.rows())
      throw InputError("t, inputs and measurements: expected one row each per time, found " +
                       std::to_string(tm.rows()) + ", " + std::to_string(log.inputs.rows()) +
                       " and " + std::to_string(log.measurements.rows()));
    workflows::FilterEstimates e;
    {
      py::gil_scoped_release nogil;
      e = workflows::RunFilterOnLog(config_, log);
    }
    py::dict d;
    d["t"] = Array1(e.t);
    d["estimates"] = ArrayOf(e.estimates);
    d["variances"] = ArrayOf(e.variances);
    py::array_t<bool> sw(static_cast<py::ssize_t>(e.switched.size()));
    for (size_t i = 0; i < e.switched.size(); ++i) sw.mutable_at(i) = e.switched[i] != 0;
    d["switched"] = sw;
    d["dropouts"] = e.dropouts;
    return d;
  }

  void Reset() {
    filter_.Reset();
    k_ = 0;
  }
  py::array_t<double> State() const {
    const Eigen::VectorXd x = filter_.state();
    return Array1(std::vector<double>(x.data(), x.data() + x.size()));
  }
  py::array_t<double> Covariance() const { return ArrayOf(filter_.covariance()); }
  bool Switched() const { return filter_.switched(); }
  double Period() const { return filter_.period(); }
  std::string Kind() const { return NoiseModelName(filter_.kind()); }
  std::string Type() const { return filter_.type(); }

 private:
  static NoiseModel KindOf(const std::string& kind) {
    if (kind == "velocity") return NoiseModel::kVelocity;
    if (kind == "pose") return NoiseModel::kPose;
    throw InputError("kind: expected 'velocity' or 'pose', found '" + kind + "'");
  }
  SimConfig config_;
  workflows::LogFilter filter_;
  long k_ = 0;
};

// ---- campaign -----------------------------------------------------------------------------

// A warning of the command's, as a Python UserWarning (an exception when warnings are errors).
void Warn(const std::string& message) {
  if (PyErr_WarnEx(PyExc_UserWarning, message.c_str(), 1) != 0) throw py::error_already_set();
}

py::dict CampaignPy(const py::object& config, std::optional<std::uint64_t> samples_opt, int threads,
                    const py::object& overrides, std::optional<std::uint64_t> seed,
                    const std::string& out, const std::string& base_dir, const py::object& progress,
                    std::uint64_t shard_index, std::uint64_t shard_count) {
  const std::vector<Override> ov = OverridesFrom(overrides, seed);
  const LoadedConfig c = LoadConfig(config, ov, base_dir);
  const CampaignSpec spec = CampaignSpecFromConfig(c.config, c.file);
  const std::uint64_t samples = samples_opt ? *samples_opt : spec.samples.value_or(0);
  if (samples == 0)
    throw InputError(samples_opt ? "samples: must be >= 1, found 0"
                                 : "samples: expected the number of samples (or campaign.samples "
                                   "in " +
                                       c.file + "), found none");
  // As `biotrack campaign --shard-index I --shard-count N`.
  if (shard_count < 1) throw InputError("shard: the count must be >= 1, found 0");
  if (shard_index >= shard_count)
    throw InputError("shard: the index must be in 0.." + std::to_string(shard_count - 1) +
                     ", found " + std::to_string(shard_index));
  const Shard shard{shard_index, shard_count};
  CheckCampaignSamples(samples, shard, "samples");
  const std::uint64_t in_shard = ShardSize(samples, shard);
  if (threads < 1 || threads > 256)
    throw InputError("threads: must be in 1..256, found " + std::to_string(threads));
  if (out.empty()) throw InputError("out: expected a folder for the part table");
  // One shard: this process runs every sample, into out's part files (a second call with the same
  // config and folder resumes them), as `biotrack campaign --out` does.
  workflows::ShardOptions so;
  so.out = out;
  so.config_file = c.file;
  for (const Override& o : ov)
    if (o.key != "seed" || !seed) {  // seed=: written as --seed below; {"seed": N}: as --set
      so.arguments.push_back("--set");
      YAML::Emitter e;
      e << YAML::Flow << o.value;
      so.arguments.push_back(o.key + "=" + e.c_str());
    }
  if (seed) {
    so.arguments.push_back("--seed");
    so.arguments.push_back(std::to_string(*seed));
  }
  so.samples = samples;
  so.shard = shard;
  so.threads = threads;
  // The command's warnings (a shard run unlocked on a file system without flock, part files of
  // another build): collected on the worker thread, raised as Python warnings once it is done.
  std::mutex warn_mutex;
  std::vector<std::string> warnings;
  so.warn = [&](const std::string& w) {
    std::lock_guard<std::mutex> lock(warn_mutex);
    warnings.push_back(w);
  };
  CallbackError cb_error;
  workflows::ShardResult result;
  {
    std::atomic<bool> stop{false};
    so.should_stop = [&] { return stop.load(); };
    so.on_done = [&](const SampleOutcome& o, std::uint64_t done, std::uint64_t failures) {
      if (progress.is_none()) return;
      py::gil_scoped_acquire gil;
      if (cb_error.error) return;
      try {
        py::dict d;
        d["done"] = done;
        d["total"] = in_shard;
        d["failed"] = failures;
        d["sample"] = o.draw.sample;
        d["status"] = RunStatusName(o.result.status);
        progress(d);
      } catch (py::error_already_set& e) {
        cb_error.error = std::move(e);
        stop = true;
      }
    };
    // The samples run on a thread of their own while this (the calling) thread looks for
    // Ctrl-C; the shard stops at should_stop.
    RunInterruptibly(&stop, &cb_error,
                     [&] { result = workflows::RunCampaignShard(c.config, spec, so); });
  }
  for (const std::string& w : warnings) Warn(w);
  cb_error.Rethrow();
  if (result.stopped)  // cannot happen without a callback error
    throw NumericalError("the campaign stopped before its last sample; its part files in " + out +
                         " keep the samples done (call again to resume)");
  if (!result.merged) {  // one shard of several: its part files are the result
    py::dict d;
    d["shard"] = shard.Name();
    d["samples"] = result.in_shard;
    d["failures"] = result.failures;
    d["part_table"] = result.table_path;
    d["part_manifest"] = result.manifest_path;
    return d;
  }
  py::dict d = FromJson(result.merged->summary);
  d["campaign_csv"] = result.merged->csv;
  return d;
}

// biotrack merge INPUTS --out OUT.
py::dict MergePy(const std::vector<std::string>& inputs, const std::string& out) {
  if (inputs.empty()) throw InputError("merge: expected at least one folder or part file");
  if (out.empty()) throw InputError("out: expected a folder for campaign.csv and summary.json");
  workflows::MergeResult r;
  std::vector<std::string> warnings;  // raised once the GIL is back
  {
    py::gil_scoped_release nogil;
    r = workflows::MergeCampaignParts(inputs, out,
                                      [&](const std::string& w) { warnings.push_back(w); });
  }
  for (const std::string& w : warnings) Warn(w);
  py::dict d = FromJson(r.merged.summary);
  d["campaign_csv"] = r.merged.csv;
  d["parts"] = r.parts;
  return d;
}

// A call the runtime controller refused: biotrack.StepRefused (an InputError) with its status.
struct StepRefused : InputError {
  StepRefused(runtime::Status s, const std::string& what)
      : InputError(what), status(static_cast<int>(s)), name(runtime::StatusText(s)) {}
  int status;
  std::string name;
};

// biotrack.Controller: the runtime controller that ships (runtime/controller.h, the C ABI's
// class), from a config or from a deployment file, stepped with measurements.
class ControllerPy {
 public:
  explicit ControllerPy(runtime::ControllerParams params) : c_(params) {}

  static std::unique_ptr<ControllerPy> FromConfig(const py::object& config,
                                                  const py::object& overrides,
                                                  const std::string& base_dir) {
    const SimConfig c = LoadConfig(config, OverridesFrom(overrides, std::nullopt), base_dir).config;
    std::shared_ptr<const Reference> ref =
        BuildReference(c.reference, c.base_dir, c.simulation.duration);
    return std::make_unique<ControllerPy>(ControllerParamsFromConfig(c, ref));
  }
  static std::unique_ptr<ControllerPy> FromExport(const std::string& path) {
    return std::make_unique<ControllerPy>(LoadControllerParams(path));
  }

  py::array_t<double> Step(double t, const py::object& z) {
    return Result(c_.Step(t, MeasurementFrom(z), &tau_));
  }
  py::array_t<double> StepDesired(double t, const py::object& z, const py::object& desired) {
    const Eigen::MatrixXd d = MatrixFrom(desired, 7, "desired");
    if (d.rows() != 1)
      throw InputError("desired: expected 7 numbers (x, y, theta, v, omega, v_dot, omega_dot)");
    const DesiredMotion m{d(0, 0), d(0, 1), d(0, 2), d(0, 3), d(0, 4), d(0, 5), d(0, 6)};
    return Result(c_.StepDesired(t, MeasurementFrom(z), m, &tau_));
  }
  void Reset() {
    c_.Reset();
    tau_ = {0.0, 0.0};
  }
  py::array_t<double> Estimate() const {
    const runtime::Measurement e = c_.estimate();
    return Array1({e.pose.x, e.pose.y, e.pose.theta, e.velocity.v, e.velocity.omega});
  }
  py::array_t<double> Torque() const { return Array1({tau_.left, tau_.right}); }
  double Period() const { return c_.period(); }
  bool HasReference() const { return c_.has_reference(); }

 private:
  // [x, y, theta, v, omega]; the pose's three (or the velocity's two) all NaN: no reading.
  static runtime::Measurement MeasurementFrom(const py::object& z) {
    const Eigen::MatrixXd m = MatrixFrom(z, 5, "z");
    if (m.rows() != 1) throw InputError("z: expected 5 numbers (x, y, theta, v, omega)");
    runtime::Measurement out{{m(0, 0), m(0, 1), m(0, 2)}, {m(0, 3), m(0, 4)}};
    out.has_pose = !(std::isnan(m(0, 0)) && std::isnan(m(0, 1)) && std::isnan(m(0, 2)));
    out.has_velocity = !(std::isnan(m(0, 3)) && std::isnan(m(0, 4)));
    if (!out.has_pose) out.pose = {};
    if (!out.has_velocity) out.velocity = {};
    return out;
  }
  py::array_t<double> Result(runtime::Status s) {
    if (s != runtime::Status::kOk)
      throw StepRefused(s, std::string("the controller refused the call (status ") +
                               std::to_string(static_cast<int>(s)) + ", " + runtime::StatusText(s) +
                               "); its state is as before the call and it holds the last torque");
    return Torque();
  }

  runtime::Controller c_;
  WheelTorques<double> tau_{0.0, 0.0};
};

}  // namespace

}  // namespace biotrack::python

PYBIND11_MODULE(_core, m) {
  using namespace biotrack;
  using namespace biotrack::python;
  m.doc() = "biotrack's C++ core; use the `biotrack` package, which wraps it.";
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<NumericalError> solver_error(m, "SolverError", PyExc_RuntimeError);
  static py::exception<StepRefused> step_refused(m, "StepRefused", input_error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::error_already_set&) {
      throw;
    } catch (const py::builtin_exception&) {
      throw;
    } catch (const StepRefused& e) {
      py::object exc = py::handle(step_refused.ptr())(e.what());
      exc.attr("status") = e.status;
      exc.attr("status_name") = e.name;
      PyErr_SetObject(step_refused.ptr(), exc.ptr());
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const NumericalError& e) {
      PyErr_SetString(solver_error.ptr(), e.what());
    } catch (const YAML::Exception& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const json::exception& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const std::bad_alloc&) {
      PyErr_SetString(PyExc_MemoryError, "out of memory");
    } catch (const std::exception& e) {
      PyErr_SetString(solver_error.ptr(), e.what());
    }
  });
  m.attr("__version__") = kVersion;
  m.attr("git_revision") = kGitRevision;

  m.def("simulate", &SimulatePy, py::arg("config"), py::arg("overrides"), py::arg("seed"),
        py::arg("base_dir"), py::arg("sample"), py::arg("trajectory"));
  py::class_<Problem>(m, "Problem")
      .def(py::init<const std::string&, const py::object&, std::optional<std::uint64_t>, int>(),
           py::arg("path"), py::arg("overrides"), py::arg("seed"), py::arg("threads"))
      .def("evaluate", &Problem::Evaluate, py::arg("params"), py::arg("gradient"),
           py::arg("smooth"))
      .def_property_readonly("parameters", &Problem::Keys)
      .def_property_readonly("lower", &Problem::Lower)
      .def_property_readonly("upper", &Problem::Upper)
      .def_property_readonly("base", &Problem::Base)
      .def_property_readonly("continuous", &Problem::Continuous)
      .def_property_readonly("file", [](const Problem& p) { return p.problem().file; });
  m.def("tune", &TunePy, py::arg("path"), py::arg("overrides"), py::arg("seed"), py::arg("threads"),
        py::arg("out"), py::arg("resume"), py::arg("progress"), py::arg("dispatch"));
  py::class_<TuneRuns>(m, "TuneRuns")
      .def(py::init<const std::string&, const py::object&, int, int>(), py::arg("path"),
           py::arg("overrides"), py::arg("fresh_seeds"), py::arg("threads"))
      .def("runs", &TuneRuns::Runs, py::arg("x"), py::arg("gradient"), py::arg("first"),
           py::arg("last"))
      .def_property_readonly("hash", &TuneRuns::Hash)
      .def_property_readonly("num_runs", &TuneRuns::NumRuns);
  m.def("verify", &VerifyPy, py::arg("config"), py::arg("dv"), py::arg("dw"),
        py::arg("tracking_tolerance"), py::arg("overrides"), py::arg("seed"), py::arg("base_dir"));
  m.def("fit_noise", &FitNoisePy, py::arg("log"), py::arg("model"), py::arg("config"),
        py::arg("overrides"), py::arg("method"), py::arg("full"), py::arg("false_switch_rate"),
        py::arg("base_dir"));
  m.attr("MAX_INPUT_DELAY") = kLongestInputDelay;
  m.def("fit_model", &FitModelPy, py::arg("log"), py::arg("config"), py::arg("overrides"),
        py::arg("input_delay"), py::arg("out"), py::arg("base_dir"));
  m.def("export", &ExportPy, py::arg("config"), py::arg("format"), py::arg("node"),
        py::arg("ros_namespace"), py::arg("overrides"), py::arg("out"), py::arg("base_dir"));
  py::class_<ControllerPy, std::unique_ptr<ControllerPy>>(m, "Controller")
      .def_static("from_config", &ControllerPy::FromConfig, py::arg("config"), py::arg("overrides"),
                  py::arg("base_dir"))
      .def_static("from_export", &ControllerPy::FromExport, py::arg("path"))
      .def("step", &ControllerPy::Step, py::arg("t"), py::arg("z"))
      .def("step_desired", &ControllerPy::StepDesired, py::arg("t"), py::arg("z"),
           py::arg("desired"))
      .def("reset", &ControllerPy::Reset)
      .def_property_readonly("estimate", &ControllerPy::Estimate)
      .def_property_readonly("torque", &ControllerPy::Torque)
      .def_property_readonly("period", &ControllerPy::Period)
      .def_property_readonly("has_reference", &ControllerPy::HasReference);
  py::class_<FilterPy>(m, "Filter")
      .def(py::init<const py::object&, const std::string&, const py::object&, const std::string&>(),
           py::arg("config"), py::arg("kind"), py::arg("overrides"), py::arg("base_dir"))
      .def("step", &FilterPy::Step, py::arg("u"), py::arg("z"), py::arg("u_cov"))
      .def("run", &FilterPy::Run, py::arg("t"), py::arg("inputs"), py::arg("measurements"),
           py::arg("input_cov"))
      .def("reset", &FilterPy::Reset)
      .def_property_readonly("state", &FilterPy::State)
      .def_property_readonly("covariance", &FilterPy::Covariance)
      .def_property_readonly("switched", &FilterPy::Switched)
      .def_property_readonly("period", &FilterPy::Period)
      .def_property_readonly("kind", &FilterPy::Kind)
      .def_property_readonly("type", &FilterPy::Type);
  m.def("campaign", &CampaignPy, py::arg("config"), py::arg("samples"), py::arg("threads"),
        py::arg("overrides"), py::arg("seed"), py::arg("out"), py::arg("base_dir"),
        py::arg("progress"), py::arg("shard_index"), py::arg("shard_count"));
  m.def("merge", &MergePy, py::arg("inputs"), py::arg("out"));
}
