#include "biotrack/tuning/evaluator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <functional>
#include <thread>
#include <type_traits>

#include "biotrack/analysis/deployed.h"
#include "biotrack/analysis/steady_tracking.h"
#include "biotrack/campaign/campaign_files.h"
#include "biotrack/config/provenance.h"
#include "biotrack/core/error.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/internal/gains.h"
#include "biotrack/tuning/internal/sensitivity.h"
#include "biotrack/tuning/internal/smooth_max.h"

namespace biotrack::tuning {

namespace {

using Clock = std::chrono::steady_clock;

// The cost terms, in the order of Objective: ise e1..e3, iae e1..e3, torque TV, control energy,
// saturation fraction.
inline constexpr int kNumTerms = 9;

std::array<double, kNumTerms> Weights(const Objective& o) {
  return {o.ise[0],
          o.ise[1],
          o.ise[2],
          o.iae[0],
          o.iae[1],
          o.iae[2],
          o.torque_total_variation,
          o.control_energy,
          o.saturation_fraction};
}
std::array<double, kNumTerms> Terms(const Metrics& m) {
  return {m.ise.e1,
          m.ise.e2,
          m.ise.e3,
          m.iae.e1,
          m.iae.e2,
          m.iae.e3,
          m.torque_total_variation,
          m.control_energy,
          m.saturation_fraction};
}

struct ScenarioRun {
  ScenarioOutcome outcome;
  double duration = 1;
  double end_time = 0;
  std::array<double, kNumTerms> terms{};
  std::array<std::vector<double>, kNumTerms> d_terms;
  SmoothMax linear, angular, torque;
};

struct Worker {
  Simulator simulator;
  SensitivitySimulator sensitivity;
};

// ---- run records (Evaluator::Runs, RunDispatcher) ------------------------------------------
// Binary and exact: a header naming what the runs are of, then each run's outcome, terms,
// their gradients and its three smooth maxima's states, in run order.

constexpr char kRecordMagic[] = "biotrack runs 1";
constexpr std::uint32_t kByteOrderMark = 0x01020304;  // reads 0x04030201 on the other order
static_assert(std::is_trivially_copyable_v<Metrics>);

class RecordWriter {
 public:
  template <class T>
  void Pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    text_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void Text(const std::string& t) {
    Pod<std::uint64_t>(t.size());
    text_ += t;
  }
  void Doubles(const std::vector<double>& v) {
    Pod<std::uint64_t>(v.size());
    text_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  void Max(const SmoothMax& m) {
    const SmoothMax::State s = m.state();
    Pod(s.rho);
    Pod(s.peak);
    Pod(s.sum);
    Pod<std::int64_t>(s.count);
    Doubles(s.grad);
  }
  std::string& text() { return text_; }

 private:
  std::string text_;
};

class RecordReader {
 public:
  explicit RecordReader(const std::string& text) : text_(text) {}
  template <class T>
  T Pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    Need(sizeof(T));
    T v;
    std::memcpy(&v, text_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string Text() {
    const auto n = Pod<std::uint64_t>();
    Need(n);
    std::string t = text_.substr(at_, static_cast<size_t>(n));
    at_ += static_cast<size_t>(n);
    return t;
  }
  std::vector<double> Doubles() {
    const auto n = Pod<std::uint64_t>();
    if (n > (text_.size() - at_) / sizeof(double)) Short();
    std::vector<double> v(static_cast<size_t>(n));
    if (n > 0) std::memcpy(v.data(), text_.data() + at_, v.size() * sizeof(double));
    at_ += v.size() * sizeof(double);
    return v;
  }
  SmoothMax Max() {
    SmoothMax::State s;
    s.rho = Pod<double>();
    s.peak = Pod<double>();
    s.sum = Pod<double>();
    s.count = static_cast<long>(Pod<std::int64_t>());
    s.grad = Doubles();
    return SmoothMax::FromState(std::move(s));
  }
  bool done() const { return at_ == text_.size(); }

 private:
  void Need(std::uint64_t n) const {
    if (n > text_.size() - at_) Short();
  }
  [[noreturn]] static void Short() {
    throw InputError("a dispatched run record is cut short (not a whole record of this build)");
  }
  const std::string& text_;
  size_t at_ = 0;
};

std::string EncodeRuns(const RunBatch& b, size_t first, const std::vector<ScenarioRun>& runs) {
  RecordWriter w;
  w.Text(kRecordMagic);
  w.Text(ToolVersion());
  w.Pod<std::uint32_t>(sizeof(Metrics));
  w.Pod<std::uint32_t>(kByteOrderMark);
  w.Text(b.problem_hash);
  w.Pod<std::int32_t>(b.fresh_seeds);
  w.Pod<std::uint8_t>(b.gradient ? 1 : 0);
  w.Doubles(b.x);
  w.Pod<std::uint64_t>(b.num_runs);
  w.Pod<std::uint64_t>(first);
  w.Pod<std::uint64_t>(runs.size());
  for (const ScenarioRun& r : runs) {
    w.Pod<std::int32_t>(static_cast<std::int32_t>(r.outcome.status));
    w.Text(r.outcome.message);
    w.Pod(r.outcome.metrics);
    w.Pod(r.duration);
    w.Pod(r.end_time);
    w.Pod(r.terms);
    for (const std::vector<double>& d : r.d_terms) w.Doubles(d);
    w.Max(r.linear);
    w.Max(r.angular);
    w.Max(r.torque);
  }
  return std::move(w.text());
}

// Places the runs of `record` into *runs (marking *seen), after checking that they are runs of
// `b`: this build, problem, point, gradient, fresh seeds and run count.
void DecodeRuns(const std::string& record, const RunBatch& b, std::vector<ScenarioRun>* runs,
                std::vector<char>* seen) {
  RecordReader r(record);
  auto refuse = [](const std::string& why) {
    throw InputError("a dispatched run record is " + why);
  };
  if (r.Text() != kRecordMagic) refuse("not a run record");
  const std::string version = r.Text();
  if (version != ToolVersion())
    refuse("of another build (" + version + "; this one is " + ToolVersion() + ")");
  if (r.Pod<std::uint32_t>() != sizeof(Metrics)) refuse("of another build (its layout differs)");
  if (r.Pod<std::uint32_t>() != kByteOrderMark)
    refuse("of a machine of another byte order (the records are binary)");
  const std::string hash = r.Text();
  if (hash != b.problem_hash)
    refuse("of another problem (problem hash " + hash + ", this one's is " + b.problem_hash +
           "): every side must read the same problem file and scenario configs");
  const int fresh = r.Pod<std::int32_t>();
  if (fresh != b.fresh_seeds)
    refuse(
        "of " + (fresh > 0 ? std::to_string(fresh) + " fresh seeds" : "the tuning seeds") +
        ", not of " +
        (b.fresh_seeds > 0 ? std::to_string(b.fresh_seeds) + " fresh seeds" : "the tuning seeds"));
  const bool gradient = r.Pod<std::uint8_t>() != 0;
  const std::vector<double> x = r.Doubles();
  if (gradient != b.gradient || x.size() != b.x.size() ||
      (!x.empty() && std::memcmp(x.data(), b.x.data(), x.size() * sizeof(double)) != 0))
    refuse("of another point or another kind of evaluation");
  if (r.Pod<std::uint64_t>() != b.num_runs) refuse("of another number of runs");
  const auto first = r.Pod<std::uint64_t>();
  const auto count = r.Pod<std::uint64_t>();
  if (first > b.num_runs || count > b.num_runs - first) refuse("of runs the evaluation has not");
  for (std::uint64_t i = 0; i < count; ++i) {
    const size_t u = static_cast<size_t>(first + i);
    if ((*seen)[u]) refuse("of run " + std::to_string(u) + ", which another record gave too");
    (*seen)[u] = 1;
    ScenarioRun& s = (*runs)[u];
    const auto status = r.Pod<std::int32_t>();
    if (status < 0 || status > static_cast<std::int32_t>(RunStatus::kCostOverflow))
      refuse("of an unknown run status");
    s.outcome.status = static_cast<RunStatus>(status);
    s.outcome.message = r.Text();
    s.outcome.metrics = r.Pod<Metrics>();
    s.duration = r.Pod<double>();
    s.end_time = r.Pod<double>();
    s.terms = r.Pod<std::array<double, kNumTerms>>();
    // What Evaluate reads of a run: with a gradient, n entries of each term's (when it ran) and
    // of each smooth maximum's.
    const size_t n = b.gradient ? b.x.size() : 0;
    for (std::vector<double>& d : s.d_terms) {
      d = r.Doubles();
      if (b.gradient && s.outcome.status == RunStatus::kOk && d.size() != n)
        refuse("of a gradient of another size");
    }
    for (SmoothMax* m : {&s.linear, &s.angular, &s.torque}) {
      *m = r.Max();
      if (m->state().grad.size() != n) refuse("of a gradient of another size");
    }
  }
  if (!r.done()) refuse("longer than its runs (not a whole record of this build)");
}

}  // namespace

bool HasPeriodConstraints(const TuningProblem& p) {
  // Every run: a continuous scenario's controller is deployed sampled at its sample_time too
  // (what `biotrack export` writes, and `export --check` verifies).
  return !p.verification.Skips("control_period") && !p.scenarios.empty();
}

bool HasSteadyTracking(const TuningProblem& p) {
  return p.constraints.has_disturbance_bound && !p.verification.Skips("tracking") &&
         !p.verification.Skips("steady_tracking");
}

std::vector<std::string> ConstraintNames(const TuningProblem& p) {
  // As Evaluate adds them: the finite maxima, the margins, the conditions.
  std::vector<std::string> names;
  const Constraints& cs = p.constraints;
  if (std::isfinite(cs.max_linear_velocity)) names.push_back("max_linear_velocity");
  if (std::isfinite(cs.max_angular_velocity)) names.push_back("max_angular_velocity");
  if (std::isfinite(cs.max_torque)) names.push_back("max_torque");
  if (std::isfinite(cs.max_saturation_fraction)) names.push_back("max_saturation_fraction");
  if (cs.has_disturbance_bound) {
    // provenance.constraints keeps their limits: the bound, for `export --check`.
    names.push_back(provenance::kBoundConstraints[0]);
    names.push_back(provenance::kBoundConstraints[1]);
  }
  if (HasPeriodConstraints(p)) {
    names.push_back("control_period4");
    names.push_back("control_period5");
  }
  if (HasSteadyTracking(p)) names.push_back("steady_tracking");
  for (const std::string& c : cs.conditions) names.push_back(c);
  return names;
}

double ConstraintValue::violation() const {
  if (upper) return std::max(0.0, value - limit);
  return value > limit ? 0.0 : limit - value;
}
double ConstraintValue::ScaleFactor() const {
  return upper ? 1.0 / limit : -1.0 / std::max(std::abs(limit), 1.0);
}
double ConstraintValue::Scaled() const {
  // Margins and conditions are strict (>): keep a slack of 1e-6 of their scale.
  return upper ? (smooth - limit) / limit
               : (limit - smooth) / std::max(std::abs(limit), 1.0) + 1e-6;
}

struct Evaluator::Impl {
  const TuningProblem* problem = nullptr;
  std::vector<std::unique_ptr<Worker>> workers;
  std::vector<std::vector<int>> slots;  // per parameter: its slot and the tied ones
  // normalize: the terms at the base gains, per scenario (1 where a term is 0 there).
  std::vector<std::array<double, kNumTerms>> norm;
  double rho_linear = 1, rho_angular = 1, rho_torque = 1;
  // Per run u: its config and its loop as deployed (plant, torque limit), whose channels take
  // each candidate's gains, for the closed-form margins and periods.
  std::vector<const SimConfig*> run_configs;
  std::vector<analysis::DeployedLoop> loops;
  // steady_tracking: per run, its reference over the last quarter, plant and tolerance.
  std::vector<analysis::SteadyTrackingSetup> steady;
  // ConstraintNames(problem): every evaluation checks its constraints against it, so that the
  // names a checkpoint is read with cannot drift from the order Evaluate adds them in.
  std::vector<std::string> names;

  void RunScenario(Worker& w, const SimConfig& config, const std::vector<double>& x, bool gradient,
                   ScenarioRun* out) const {
    const TuningProblem& p = *problem;
    const int n = static_cast<int>(x.size());
    SimConfig c = config;
    ApplyParameters(p, x, &c);
    out->duration = c.simulation.duration;
    out->linear.Reset(rho_linear, gradient ? n : 0);
    out->angular.Reset(rho_angular, gradient ? n : 0);
    out->torque.Reset(rho_torque, gradient ? n : 0);
    if (gradient) {
      SensitivityOptions so;
      so.linear_rho = rho_linear;
      so.angular_rho = rho_angular;
      so.torque_rho = rho_torque;
      const SensitivityResult r = w.sensitivity.Run(c, slots, so);
      out->outcome.status = r.status;
      out->outcome.message = r.message;
      out->outcome.metrics = r.metrics;
      out->end_time = r.end_time;
      out->linear = r.linear;
      out->angular = r.angular;
      out->torque = r.torque;
      for (int i = 0; i < 3; ++i) {
        out->d_terms[static_cast<size_t>(i)] = r.d_ise[static_cast<size_t>(i)];
        out->d_terms[static_cast<size_t>(3 + i)] = r.d_iae[static_cast<size_t>(i)];
      }
      out->d_terms[6] = r.d_torque_total_variation;
      out->d_terms[7] = r.d_control_energy;
      out->d_terms[8].assign(static_cast<size_t>(n), 0.0);  // piecewise constant in the gains
    } else {
      // The smooth maxima read every output row as the run makes it; no table is kept.
      RunOptions ro;
      ro.record_trajectory = false;
      ro.on_row = [out](const OutputRow& row) {
        out->linear.Add(std::abs(row[kColVr]), nullptr);
        out->linear.Add(std::abs(row[kColV]), nullptr);
        out->angular.Add(std::abs(row[kColWr]), nullptr);
        out->angular.Add(std::abs(row[kColOmega]), nullptr);
        out->torque.Add(std::abs(row[kColTauLCmd]), nullptr);
        out->torque.Add(std::abs(row[kColTauRCmd]), nullptr);
      };
      const SimulationResult r = w.simulator.Run(c, ro);
      out->outcome.status = r.status;
      out->outcome.message = r.message;
      out->outcome.metrics = r.metrics;
      out->end_time = r.end_time;
    }
    out->terms = Terms(out->outcome.metrics);
  }

  // Every (scenario, sample, seed) run, scenario-major: run u = offset[s] + k nj + j.
  std::vector<size_t> offset;
  size_t num_runs = 0;
  RunDispatcher dispatch;
  int fresh_seeds = 0;      // of the batches: what the other side must build (RunBatch)
  bool normalized = false;  // norm holds the base gains' terms (objective.normalize)

  // Runs [first, last) here.
  std::vector<ScenarioRun> RunRange(const std::vector<double>& x, bool gradient, size_t first,
                                    size_t last) {
    const size_t nu = last - first;
    std::vector<ScenarioRun> runs(nu);
    std::vector<std::exception_ptr> errors(nu);
    const size_t nt = std::min(workers.size(), nu);
    std::vector<const SimConfig*> configs;
    for (size_t s = 0; s < problem->scenarios.size(); ++s)
      for (size_t k = 0; k < NumRuns(problem->scenarios[s]); ++k)
        configs.push_back(&RunConfig(problem->scenarios[s], k));
    // A fixed run -> worker map, so every run always uses the same solver memory.
    auto work = [&](size_t wi) {
      for (size_t i = wi; i < nu; i += nt) {
        try {
          RunScenario(*workers[wi], *configs[first + i], x, gradient, &runs[i]);
        } catch (const InputError&) {
          errors[i] = std::current_exception();  // a user error (an unreadable CSV): report it
        } catch (const std::exception& e) {
          runs[i].outcome.status = RunStatus::kIntegratorFailed;
          runs[i].outcome.message = e.what();
        }
      }
    };
    std::vector<std::thread> threads;
    for (size_t t = 1; t < nt; ++t) threads.emplace_back(work, t);
    if (nt > 0) work(0);
    for (auto& t : threads) t.join();
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
    return runs;
  }

  std::vector<ScenarioRun> RunAll(const std::vector<double>& x, bool gradient) {
    if (!dispatch) return RunRange(x, gradient, 0, num_runs);
    RunBatch batch;
    batch.x = x;
    batch.gradient = gradient;
    batch.num_runs = num_runs;
    batch.fresh_seeds = fresh_seeds;
    batch.problem_hash = problem->hash;
    std::vector<ScenarioRun> runs(num_runs);
    std::vector<char> seen(num_runs, 0);
    for (const std::string& record : dispatch(batch)) DecodeRuns(record, batch, &runs, &seen);
    for (size_t u = 0; u < num_runs; ++u)
      if (!seen[u])
        throw InputError("the dispatched runs of an evaluation left out run " + std::to_string(u) +
                         " of " + std::to_string(num_runs));
    return runs;
  }

  // objective.normalize: each sample's terms at the base gains, the mean over its seeds of
  // those that ran and are > 0 (one seed: its own), divide every run of the sample. Made at
  // the first evaluation (an evaluator that only makes Runs for another never needs them).
  void Normalize() {
    if (!problem->objective.normalize) {
      normalized = true;
      return;
    }
    // Into a copy, kept only once every run has come back (a run or a dispatcher that throws
    // leaves the evaluator to try again at its next evaluation).
    std::vector<std::array<double, kNumTerms>> next = norm;
    const std::vector<ScenarioRun> base = RunAll(BaseParameters(*problem), false);
    size_t u0 = 0;
    for (const Scenario& s : problem->scenarios)
      for (size_t sample = 0; sample < NumSamples(s);
           ++sample, u0 += static_cast<size_t>(s.noise_seeds))
        for (size_t t = 0; t < static_cast<size_t>(kNumTerms); ++t) {
          double sum = 0;
          int count = 0;
          for (size_t u = u0; u < u0 + static_cast<size_t>(s.noise_seeds); ++u) {
            const double v = base[u].terms[t];
            if (base[u].outcome.status == RunStatus::kOk && v > 0 && std::isfinite(v)) {
              sum += v;
              ++count;
            }
          }
          if (count > 0)
            for (size_t u = u0; u < u0 + static_cast<size_t>(s.noise_seeds); ++u)
              next[u][t] = sum / count;
        }
    norm = std::move(next);
    normalized = true;
  }
};

Evaluator::Evaluator(const TuningProblem& problem, int threads, RunDispatcher dispatch)
    : problem_(problem), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.problem = &problem_;
  m.dispatch = std::move(dispatch);
  int nt = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  for (const Scenario& s : problem_.scenarios) {
    m.offset.push_back(m.num_runs);
    m.num_runs += NumRuns(s);
  }
  nt = std::max(1, std::min(nt, static_cast<int>(m.num_runs)));
  if (m.dispatch) nt = 1;  // the runs are made elsewhere: one worker, for Runs only
  // The closed forms per sample: its seeds share everything the closed forms read.
  for (const Scenario& s : problem_.scenarios)
    for (size_t k = 0; k < NumRuns(s); k += static_cast<size_t>(s.noise_seeds)) {
      m.run_configs.push_back(&RunConfig(s, k));
      m.loops.push_back(analysis::DeployedLoopOf(RunConfig(s, k)));
      if (HasSteadyTracking(problem_))
        m.steady.push_back(analysis::SteadyTrackingSetupOf(RunConfig(s, k)));
    }
  m.names = ConstraintNames(problem_);
  for (int i = 0; i < nt; ++i) m.workers.push_back(std::make_unique<Worker>());
  for (const Parameter& q : problem_.parameters) {
    if (!q.is_gain()) {  // a filter's: its problem is sampled, so never run with gradients
      m.slots.emplace_back();
      continue;
    }
    std::vector<int> s{q.slot};
    s.insert(s.end(), q.tied_slots.begin(), q.tied_slots.end());
    m.slots.push_back(s);
  }
  const double k = problem_.optimizer.smooth_max_sharpness;
  const Constraints& c = problem_.constraints;
  if (std::isfinite(c.max_linear_velocity)) m.rho_linear = k / c.max_linear_velocity;
  if (std::isfinite(c.max_angular_velocity)) m.rho_angular = k / c.max_angular_velocity;
  if (std::isfinite(c.max_torque)) m.rho_torque = k / c.max_torque;
  m.norm.assign(m.num_runs, {1, 1, 1, 1, 1, 1, 1, 1, 1});
}

Evaluator::~Evaluator() = default;

int Evaluator::threads() const { return static_cast<int>(impl_->workers.size()); }

size_t Evaluator::num_runs() const { return impl_->num_runs; }

void Evaluator::ScoreBaseGains() {
  if (!impl_->normalized) impl_->Normalize();
}

std::string Evaluator::Runs(const std::vector<double>& x, bool gradient, size_t first,
                            size_t last) {
  Impl& m = *impl_;
  if (x.size() != problem_.parameters.size())
    throw InputError("runs: " + std::to_string(x.size()) + " parameters, the problem has " +
                     std::to_string(problem_.parameters.size()));
  if (first > last || last > m.num_runs)
    throw InputError("runs: the range [" + std::to_string(first) + ", " + std::to_string(last) +
                     ") is not within the evaluation's " + std::to_string(m.num_runs) + " runs");
  RunBatch batch;
  batch.x = x;
  batch.gradient = gradient;
  batch.num_runs = m.num_runs;
  batch.fresh_seeds = m.fresh_seeds;
  batch.problem_hash = problem_.hash;
  return EncodeRuns(batch, first, m.RunRange(x, gradient, first, last));
}

std::unique_ptr<Evaluator> Evaluator::FreshSeeds(int seeds) const {
  auto e = std::make_unique<Evaluator>(WithFreshSeeds(problem_, seeds), threads(), impl_->dispatch);
  e->impl_->fresh_seeds = seeds;
  return e;
}

Evaluation Evaluator::Evaluate(const std::vector<double>& x, bool gradient) {
  const TuningProblem& p = problem_;
  Impl& m = *impl_;
  BIOTRACK_CHECK(x.size() == p.parameters.size());
  if (gradient && !p.continuous())
    throw InputError(p.file +
                     ": gradients need every scenario in simulation.mode: continuous (the "
                     "sensitivities are of the continuous loop)");
  const auto start = Clock::now();
  if (!m.normalized) m.Normalize();
  const size_t n = x.size();
  Evaluation ev;
  ev.x = x;
  ev.has_gradient = gradient;
  if (gradient) ev.gradient.assign(n, 0.0);
  const std::vector<ScenarioRun> runs = m.RunAll(x, gradient);
  const std::array<double, kNumTerms> weights = Weights(p.objective);

  double worst_saturation = 0;  // the largest saturation_fraction of any run
  SmoothMax linear, angular, torque;
  linear.Reset(m.rho_linear, gradient ? static_cast<int>(n) : 0);
  angular.Reset(m.rho_angular, gradient ? static_cast<int>(n) : 0);
  torque.Reset(m.rho_torque, gradient ? static_cast<int>(n) : 0);
  const bool robust = p.robust.enabled;
  for (size_t s = 0; s < p.scenarios.size(); ++s) {
    const Scenario& scenario = p.scenarios[s];
    const size_t nk = NumSamples(scenario);
    const size_t nj = static_cast<size_t>(scenario.noise_seeds);
    // Each run's usual weighted cost and its gradient; a sample's are their means over its seeds.
    std::vector<ScenarioOutcome> outs(nk);
    std::vector<std::vector<double>> grads(nk, std::vector<double>(gradient ? n : 0, 0.0));
    std::vector<std::vector<double>> run_costs(nk, std::vector<double>(nj, 0.0));
    for (size_t k = 0; k < nk; ++k) {
      for (size_t j = 0; j < nj; ++j) {
        const size_t u = m.offset[s] + k * nj + j;
        const ScenarioRun& r = runs[u];
        ScenarioOutcome o = r.outcome;
        if (o.status != RunStatus::kOk) {
          ev.all_ok = false;
          const double reached = std::max(0.0, std::min(1.0, r.end_time / r.duration));
          o.cost = kFailurePenalty * (2.0 - reached);
        } else {
          for (int t = 0; t < kNumTerms; ++t) {
            const size_t tt = static_cast<size_t>(t);
            if (weights[tt] == 0) continue;
            const double f = weights[tt] / m.norm[u][tt];
            o.cost += f * r.terms[tt];
            if (gradient)
              for (size_t i = 0; i < n; ++i)
                grads[k][i] += f * r.d_terms[tt][i] / static_cast<double>(nj);
          }
          if (!std::isfinite(o.cost)) {
            // The run ended well but its weighted cost overflowed: say so, rather than pass it
            // for a failed run with status ok.
            ev.all_ok = false;
            o.status = RunStatus::kCostOverflow;
            o.message =
                "the weighted cost (weights x metrics) is not a finite number; lower the "
                "objective's weights";
            o.cost = kFailurePenalty * 2.0;
          }
        }
        run_costs[k][j] = o.cost;
        // The sample's outcome: seed 0's metrics (the config as `simulate` runs it), the first
        // failure's status and message.
        ScenarioOutcome& so = outs[k];
        if (j == 0) {
          so = o;
          so.cost = 0;
        }
        if (o.status != RunStatus::kOk && (j == 0 || so.status == RunStatus::kOk)) {
          so.status = o.status;
          so.message = nj > 1 ? "seed " + std::to_string(j) + ": " + o.message : o.message;
        }
        so.cost += o.cost / static_cast<double>(nj);
        linear.Merge(r.linear);
        angular.Merge(r.angular);
        torque.Merge(r.torque);
        worst_saturation = std::max(worst_saturation, r.outcome.metrics.saturation_fraction);
      }
    }
    // Each seed's cost of the scenario: the statistic below over the samples on that seed alone.
    auto statistic = [&](const std::vector<double>& costs) {
      if (!robust || p.robust.statistic == RobustSettings::Statistic::kMean) {
        double v = 0;
        for (double c : costs) v += c;
        return v / static_cast<double>(costs.size());
      }
      std::vector<double> sorted = costs;
      std::sort(sorted.begin(), sorted.end());
      return Quantile(sorted, p.robust.quantile);
    };
    std::vector<double> seed_costs;
    if (nj > 1)
      for (size_t j = 0; j < nj; ++j) {
        std::vector<double> on_j(nk);
        for (size_t k = 0; k < nk; ++k) on_j[k] = run_costs[k][j];
        seed_costs.push_back(statistic(on_j));
      }
    if (!robust) {
      outs[0].seed_costs = seed_costs;
      ev.cost += outs[0].cost;
      if (gradient)
        for (size_t j = 0; j < n; ++j) ev.gradient[j] += grads[0][j];
      ev.scenarios.push_back(outs[0]);
      continue;
    }
    // The statistic over the samples and its weights on the samples' gradients.
    std::vector<double> costs(nk), weight(nk, 0.0);
    for (size_t k = 0; k < nk; ++k) costs[k] = outs[k].cost;
    double value = 0;
    if (p.robust.statistic == RobustSettings::Statistic::kMean) {
      for (size_t k = 0; k < nk; ++k) value += costs[k];
      value /= static_cast<double>(nk);
      weight.assign(nk, 1.0 / static_cast<double>(nk));
    } else {
      std::vector<size_t> order(nk);
      for (size_t k = 0; k < nk; ++k) order[k] = k;
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t i, size_t j) { return costs[i] < costs[j]; });
      std::vector<double> sorted;
      for (size_t k : order) sorted.push_back(costs[k]);
      value = Quantile(sorted, p.robust.quantile);
      const double h = p.robust.quantile * static_cast<double>(nk - 1);
      const size_t lo = std::min(nk - 1, static_cast<size_t>(std::floor(h)));
      const size_t hi = std::min(nk - 1, lo + 1);
      const double f = h - static_cast<double>(lo);
      weight[order[lo]] += 1.0 - f;
      weight[order[hi]] += f;
    }
    ScenarioOutcome o;
    size_t worst = 0;
    for (size_t k = 0; k < nk; ++k) {
      if (costs[k] > costs[worst]) worst = k;
      if (o.status == RunStatus::kOk && outs[k].status != RunStatus::kOk) {
        o.status = outs[k].status;
        o.message = "sample " + std::to_string(k) + ": " + outs[k].message;
      }
      if (!std::isfinite(outs[k].cost) || outs[k].status != RunStatus::kOk) continue;
      if (gradient)
        for (size_t j = 0; j < n; ++j) ev.gradient[j] += weight[k] * grads[k][j];
    }
    o.metrics = outs[worst].metrics;
    o.cost = value;
    o.sample_costs = costs;
    o.seed_costs = seed_costs;
    ev.cost += o.cost;
    ev.scenarios.push_back(o);
  }
  if (gradient)
    for (double& g : ev.gradient)
      if (!std::isfinite(g) || !ev.all_ok) g = 0.0;

  const Constraints& cs = p.constraints;
  auto add_max = [&](const char* name, double limit, const SmoothMax& sm) {
    if (!std::isfinite(limit)) return;
    ConstraintValue c;
    c.name = name;
    c.limit = limit;
    c.upper = true;
    c.value = sm.empty() ? 0.0 : sm.peak();
    c.smooth = sm.empty() ? 0.0 : sm.Value();
    if (!ev.all_ok) c.smooth = std::max(c.smooth, 2.0 * limit);  // a failed run is infeasible
    if (!std::isfinite(c.value)) c.value = kFailurePenalty;
    if (!std::isfinite(c.smooth)) c.smooth = kFailurePenalty;
    if (gradient) {
      c.smooth_gradient = sm.Gradient();
      for (double& g : c.smooth_gradient)
        if (!std::isfinite(g) || !ev.all_ok) g = 0.0;
    }
    ev.constraints.push_back(c);
  };
  add_max("max_linear_velocity", cs.max_linear_velocity, linear);
  add_max("max_angular_velocity", cs.max_angular_velocity, angular);
  add_max("max_torque", cs.max_torque, torque);
  if (std::isfinite(cs.max_saturation_fraction)) {
    ConstraintValue c;
    c.name = "max_saturation_fraction";
    c.limit = cs.max_saturation_fraction;  // in (0, 1], checked by the problem reader
    c.upper = true;
    c.value = worst_saturation;
    c.smooth = ev.all_ok ? worst_saturation : 1.0;
    if (gradient) c.smooth_gradient.assign(n, 0.0);
    ev.constraints.push_back(c);
  }

  // Algebraic constraints of the gains: margins (docs/theory.md 4.3) and the user's conditions.
  // Their gradients are central differences of these closed forms (step 1e-6 relative; they are
  // products and minima of the gains, so the truncation error is zero or ~1e-12; steady_tracking's
  // roots are found to 1e-13 of their bracket, ~1e-7 of its gradient).
  std::vector<std::function<double(const std::vector<double>&)>> fns;
  struct Meta {
    std::string name;
    double limit;
    bool upper;
  };
  std::vector<Meta> meta;
  auto controller = [&p](const std::vector<double>& xx) {
    ControllerConfig c = p.base.controller;
    ApplyParameters(p, xx, &c);
    return c;
  };
  // The loop of run u with the candidate's gains (each run's own law and `set`).
  auto loop = [&p, &m](size_t u, const std::vector<double>& xx) {
    ControllerConfig c = m.run_configs[u]->controller;
    ApplyParameters(p, xx, &c);
    analysis::DeployedLoop d = m.loops[u];
    const DynamicGains<double> g = GainsFromConfig(c).dynamic;
    for (int ch = 0; ch < 2; ++ch) d.channel[ch] = analysis::ChannelOf(c.dynamic.law, g, ch);
    return d;
  };
  if (cs.has_disturbance_bound) {
    // As deployed (analysis/deployed.h): min over the runs of min(rho k min(B, D), authority);
    // with deployed_margins skipped, the nominal k min(B, D) (SMC: C).
    const bool deployed = !p.verification.Skips("deployed_margins");
    for (int ch = 0; ch < 2; ++ch) {
      fns.push_back([&, ch, deployed](const std::vector<double>& xx) {
        double margin = kInf;
        for (size_t u = 0; u < m.loops.size(); ++u) {
          const analysis::DeployedLoop d = loop(u, xx);
          margin = std::min(margin, deployed ? analysis::DeployedAnalyticMargin(d, ch, 0)
                                             : analysis::AnalyticMargin(d.channel[ch], 0));
        }
        return margin;
      });
      // verify fails a bound that reaches its numerical margin, the lower end of a bisection to
      // MarginSearch::relative_tolerance, which can lie that much below the closed form: the
      // closed form must clear the bound by the same factor for verify to pass the result.
      meta.push_back({provenance::kBoundConstraints[ch],
                      cs.disturbance_bound[static_cast<size_t>(ch)] *
                          (1.0 + analysis::MarginSearch{}.relative_tolerance),
                      false});
    }
  }
  if (HasPeriodConstraints(p)) {
    // max_dynamic / h over the runs > the safety factor (analysis/deployed.h), h the run's
    // control period (a continuous run's sample_time: the period its controller deploys at).
    for (int ch = 0; ch < 2; ++ch) {
      fns.push_back([&, ch](const std::vector<double>& xx) {
        double ratio = kInf;
        for (size_t u = 0; u < m.loops.size(); ++u) {
          const SimulationConfig& sc = m.run_configs[u]->simulation;
          ratio = std::min(ratio,
                           analysis::MaxDynamicPeriodClosedForm(loop(u, xx), ch) / sc.sample_time);
        }
        return ratio;
      });
      meta.push_back({ch == 0 ? "control_period4" : "control_period5",
                      p.verification.period_safety_factor, false});
    }
  }
  // steady_tracking: the exact value is r = error / tolerance (the worst run, corner and time),
  // feasible within the tolerance (r <= 1); the optimizer holds r <= share. Its smooth form is
  // r compressed to phi(r) = r / (1 + r / R) < R and, where no equilibrium exists (r = inf),
  // R (1 + excess), which rises continuously through the point where the equilibrium runs off to
  // infinity; divided by phi(share), so that smooth <= 1 exactly where r <= share.
  std::function<double(const std::vector<double>&)> steady_smooth;
  if (HasSteadyTracking(p)) {
    auto worst = [&](const std::vector<double>& xx, double* excess) {
      double ratio = 0;
      *excess = 0;
      for (size_t u = 0; u < m.steady.size(); ++u) {
        analysis::SteadyTrackingSetup st = m.steady[u];
        st.loop = loop(u, xx);
        ControllerConfig c = m.run_configs[u]->controller;
        ApplyParameters(p, xx, &c);
        const analysis::SteadyTracking w = analysis::WorstSteadyTracking(
            st, GainsFromConfig(c).kinematic, cs.disturbance_bound[0], cs.disturbance_bound[1]);
        ratio = std::max(ratio, w.position_error / st.tolerance);
        *excess = std::max(*excess, w.excess);
      }
      return ratio;
    };
    fns.push_back([worst](const std::vector<double>& xx) {
      double excess = 0;
      return worst(xx, &excess);
    });
    const double share = p.verification.steady_tracking_share;
    steady_smooth = [worst, share](const std::vector<double>& xx) {
      constexpr double kR = 10;
      auto phi = [](double r) { return r / (1 + r / kR); };
      double excess = 0;
      const double r = worst(xx, &excess);
      return (std::isfinite(r) ? phi(r) : kR * (1 + excess)) / phi(share);
    };
    meta.push_back({"steady_tracking", 1.0, true});
  }
  for (int i = 0; i < p.conditions->size(); ++i) {
    fns.push_back([&, i](const std::vector<double>& xx) {
      const ControllerConfig c = controller(xx);
      std::vector<double> vars;
      for (int s = 0; s < kNumGainSlots; ++s) vars.push_back(GainField(c, s));
      vars.push_back(cs.disturbance_bound[0]);
      vars.push_back(cs.disturbance_bound[1]);
      return p.conditions->Slack(i, vars);
    });
    meta.push_back({p.constraints.conditions[static_cast<size_t>(i)], 0.0, false});
  }
  for (size_t k = 0; k < fns.size(); ++k) {
    ConstraintValue c;
    c.name = meta[k].name;
    c.limit = meta[k].limit;
    c.upper = meta[k].upper;
    c.value = fns[k](x);
    if (!std::isfinite(c.value)) c.value = c.upper ? kFailurePenalty : -kFailurePenalty;
    const auto& smooth = c.name == "steady_tracking" ? steady_smooth : fns[k];
    c.smooth = c.name == "steady_tracking" ? smooth(x) : c.value;
    if (gradient) {
      c.smooth_gradient.assign(n, 0.0);
      for (size_t j = 0; j < n; ++j) {
        std::vector<double> xp = x, xm = x;
        const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
        xp[j] += h;
        xm[j] -= h;
        const double g = (smooth(xp) - smooth(xm)) / (2 * h);
        c.smooth_gradient[j] = std::isfinite(g) ? g : 0.0;
      }
    }
    ev.constraints.push_back(c);
  }

  BIOTRACK_CHECK(ev.constraints.size() == m.names.size());
  for (size_t k = 0; k < m.names.size(); ++k) BIOTRACK_CHECK(ev.constraints[k].name == m.names[k]);
  ev.feasible = ev.all_ok;
  ev.smooth_feasible = ev.all_ok;
  for (const ConstraintValue& c : ev.constraints) {
    ev.feasible = ev.feasible && c.satisfied();
    ev.smooth_feasible = ev.smooth_feasible && c.Scaled() <= kConstraintTolerance;
    ev.max_violation = std::max(ev.max_violation, c.Scaled());
  }
  if (!ev.all_ok) ev.max_violation = std::max(ev.max_violation, 1.0);
  ev.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return ev;
}

}  // namespace biotrack::tuning
