#include "biotrack/tuning/tuner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>
#include <nlopt.hpp>

#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/internal/json_fields.h"

namespace biotrack::tuning {

const char* TuningStopName(TuningStop s) {
  switch (s) {
    case TuningStop::kConverged:
      return "converged";
    case TuningStop::kMaxEvaluations:
      return "max_evaluations";
    case TuningStop::kMaxTime:
      return "max_time";
    case TuningStop::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

std::string Key(const std::vector<double>& x, bool gradient) {
  std::string k(1, gradient ? 'g' : 'f');
  k.append(reinterpret_cast<const char*>(x.data()), x.size() * sizeof(double));
  return k;
}

json EvaluationToJson(const Evaluation& e) {
  json j;
  j["x"] = e.x;
  j["gradient"] = e.has_gradient;
  j["cost"] = e.cost;
  if (e.has_gradient) j["cost_gradient"] = e.gradient;
  j["all_ok"] = e.all_ok;
  j["feasible"] = e.feasible;
  j["smooth_feasible"] = e.smooth_feasible;
  j["max_violation"] = e.max_violation;
  j["seconds"] = e.seconds;
  json cs = json::array();
  for (const ConstraintValue& c : e.constraints) {
    json jc = {{"name", c.name},
               {"value", c.value},
               {"limit", c.limit},
               {"upper", c.upper},
               {"smooth", c.smooth}};
    if (e.has_gradient) jc["smooth_gradient"] = c.smooth_gradient;
    cs.push_back(jc);
  }
  j["constraints"] = cs;
  json ss = json::array();
  for (const ScenarioOutcome& s : e.scenarios)
    ss.push_back({{"status", RunStatusName(s.status)}, {"message", s.message}, {"cost", s.cost}});
  j["scenarios"] = ss;
  return j;
}

// One record of the checkpoint, every field checked against the problem it must belong to
// (the hash and seed can match while the record was edited or damaged): its sizes index the
// optimizer's arrays.
Evaluation EvaluationFromJson(const JsonFields& j, const TuningProblem& p,
                              const std::vector<std::string>& constraint_names) {
  const long n = static_cast<long>(p.parameters.size());
  Evaluation e;
  e.x = j.Get("x").Numbers(n);
  e.has_gradient = j.Get("gradient").Bool();
  e.cost = j.Get("cost").Number();
  if (e.has_gradient) e.gradient = j.Get("cost_gradient").Numbers(n);
  e.all_ok = j.Get("all_ok").Bool();
  e.feasible = j.Get("feasible").Bool();
  e.smooth_feasible = j.Get("smooth_feasible").Bool();
  e.max_violation = j.Get("max_violation").Number();
  e.seconds = j.Get("seconds").Number();
  const JsonFields jcs = j.Get("constraints");
  jcs.ArraySize(static_cast<long>(constraint_names.size()));
  for (size_t i = 0; i < constraint_names.size(); ++i) {
    const JsonFields jc = jcs.At(i);
    ConstraintValue c;
    c.name = jc.Get("name").String();
    if (c.name != constraint_names[i])
      jc.Get("name").Fail("expected the constraint '" + constraint_names[i] +
                          "' of this problem, found '" + c.name + "'");
    c.value = jc.Get("value").Number();
    c.limit = jc.Get("limit").Number();
    c.upper = jc.Get("upper").Bool();
    c.smooth = jc.Get("smooth").Number();
    if (e.has_gradient) c.smooth_gradient = jc.Get("smooth_gradient").Numbers(n);
    e.constraints.push_back(c);
  }
  const JsonFields jss = j.Get("scenarios");
  jss.ArraySize(static_cast<long>(p.scenarios.size()));
  for (size_t i = 0; i < p.scenarios.size(); ++i) {
    const JsonFields js = jss.At(i);
    ScenarioOutcome s;
    const JsonFields status = js.Get("status");
    if (!ParseRunStatus(status.String(), &s.status))
      status.Fail("expected a run status (ok, diverged, integrator_failed, ...), found '" +
                  status.String() + "'");
    s.message = js.Get("message").String();
    s.cost = js.Get("cost").Number();
    e.scenarios.push_back(s);
  }
  return e;
}

// a better than b: feasible (with the optimizer's margin) first, then lower cost; among
// infeasible points the smaller violation.
bool Better(const Evaluation& a, const Evaluation& b) {
  if (a.smooth_feasible != b.smooth_feasible) return a.smooth_feasible;
  if (!a.smooth_feasible && a.max_violation != b.max_violation)
    return a.max_violation < b.max_violation;
  return a.cost < b.cost;
}

struct StopSearch {};

bool UsesGradient(const std::string& name) {
  return name.rfind("LD_", 0) == 0 || name.rfind("GD_", 0) == 0;
}  // thrown only outside NLopt callbacks

class Search {
 public:
  Search(Evaluator& ev, const TuneOptions& o) : ev_(ev), p_(ev.problem()), o_(o) {
    start_ = Clock::now();
  }

  void LoadRecord() {
    const std::string& file = o_.checkpoint_path;
    const json j = json::parse(ReadFile(file), nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("evaluations"))
      throw InputError(file + ": not a tuning checkpoint (expected JSON with \"evaluations\")");
    const JsonFields top(j, file);
    const std::string hash = top.Get("problem_hash").String();
    const int version =
        j.contains("problem_hash_version") && j["problem_hash_version"].is_number_integer()
            ? j["problem_hash_version"].get<int>()
            : 1;
    if (version != kProblemHashVersion)
      throw InputError(file + ": written by another version of biotrack (problem hash version " +
                       std::to_string(version) + ", this one's is " +
                       std::to_string(kProblemHashVersion) +
                       "), whose problem hash cannot be compared; start afresh without --resume");
    if (hash != p_.hash)
      throw InputError(file + ": written for another problem (problem_hash " + hash +
                       ", this problem's is " + p_.hash + "); start afresh without --resume");
    const std::uint64_t seed = top.Get("seed").Count(std::numeric_limits<std::uint64_t>::max());
    if (seed != p_.optimizer.seed)
      throw InputError(file + ": written with seed " + std::to_string(seed) + ", this run has " +
                       std::to_string(p_.optimizer.seed) + "; resume with the same --seed");
    const JsonFields evs = top.Get("evaluations");
    const size_t count = evs.ArraySize(-1, 1000000);  // optimizer.max_evaluations' limit
    const std::vector<std::string> names = ConstraintNames(p_);
    for (size_t i = 0; i < count; ++i) {
      Evaluation ev = EvaluationFromJson(evs.At(i), p_, names);
      record_[Key(ev.x, ev.has_gradient)] = ev;
    }
  }

  // One evaluation (or a recorded answer). Throws StopSearch when the budget is spent; the
  // NLopt callbacks below catch it.
  const Evaluation& Eval(const std::vector<double>& x, bool gradient) {
    if (Exhausted()) throw StopSearch{};
    HistoryEntry h;
    h.phase = phase_;
    auto it = record_.find(Key(x, gradient));
    if (it != record_.end()) {
      h.evaluation = it->second;
      h.cached = true;
      ++cached_;
    } else {
      if (o_.stop_after >= 0 && fresh_ >= o_.stop_after) {
        interrupted_ = true;
        throw StopSearch{};
      }
      h.evaluation = ev_.Evaluate(x, gradient);
      ++fresh_;
    }
    if (gradient) ++gradient_evals_;
    history_.push_back(std::move(h));
    const Evaluation& e = history_.back().evaluation;
    if (best_ < 0 || Better(e, history_[static_cast<size_t>(best_)].evaluation))
      best_ = static_cast<long>(history_.size()) - 1;
    Report(false);
    return e;
  }

  bool Exhausted() {
    if (static_cast<long>(history_.size()) >= p_.optimizer.max_evaluations) {
      budget_stop_ = TuningStop::kMaxEvaluations;
      return true;
    }
    if (Elapsed() >= p_.optimizer.max_time) {
      budget_stop_ = TuningStop::kMaxTime;
      return true;
    }
    return false;
  }

  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  // Writes the checkpoint now, unless nothing new was evaluated (a resume's replay holds a
  // prefix of the record the file has whole); never throws (it runs while another exception
  // leaves the search).
  void SaveCheckpoint() noexcept {
    if (o_.checkpoint_path.empty() || fresh_ == 0) return;
    try {
      WriteFileAtomically(o_.checkpoint_path, CheckpointJson(p_, history_));
    } catch (...) {
    }
  }

  void Report(bool force) {
    const double t = Elapsed();
    // Not during a resume's replay (nothing new yet): the file holds the whole record, of which
    // the history is only a prefix until the first fresh evaluation.
    if (!o_.checkpoint_path.empty() && fresh_ > 0 &&
        (force || t - last_checkpoint_ >= o_.checkpoint_interval)) {
      WriteFileAtomically(o_.checkpoint_path, CheckpointJson(p_, history_));
      last_checkpoint_ = t;
    }
    if (o_.on_progress && (force || t - last_progress_ >= o_.progress_interval)) {
      last_progress_ = t;
      TuneProgress pr;
      pr.evaluations = static_cast<long>(history_.size());
      pr.max_evaluations = p_.optimizer.max_evaluations;
      if (best_ >= 0) {
        const Evaluation& b = history_[static_cast<size_t>(best_)].evaluation;
        pr.best_cost = b.cost;
        pr.violation = b.max_violation;
        pr.feasible = b.smooth_feasible;
      }
      pr.elapsed = t;
      const double per = pr.evaluations > 0 ? t / static_cast<double>(pr.evaluations) : 0.0;
      pr.remaining = std::min(per * static_cast<double>(pr.max_evaluations - pr.evaluations),
                              std::max(0.0, p_.optimizer.max_time - t));
      pr.phase = phase_;
      o_.on_progress(pr);
    }
  }

  // The unit box of the search and the parameters' boxes (linear, or in log x: problem.h).
  std::vector<double> ToX(const double* u) const {
    std::vector<double> x(p_.parameters.size());
    for (size_t j = 0; j < x.size(); ++j) x[j] = FromUnit(p_.parameters[j], u[j]);
    return x;
  }
  std::vector<double> ToU(const std::vector<double>& x) const {
    std::vector<double> u(x.size());
    for (size_t j = 0; j < x.size(); ++j) u[j] = ToUnit(p_.parameters[j], x[j]);
    return u;
  }
  double Dxdu(size_t j, const std::vector<double>& x) const {
    return UnitDerivative(p_.parameters[j], x[j]);
  }

  // NLopt callbacks: no exception leaves them (NLopt's C frames cannot unwind one).
  struct Callback {
    Search* self;
    nlopt::opt* opt;
  };
  static double Objective(unsigned n, const double* u, double* grad, void* data) {
    auto* cb = static_cast<Callback*>(data);
    try {
      const Evaluation& e = cb->self->EvalAt(u, grad != nullptr);
      if (grad)
        for (unsigned j = 0; j < n; ++j) grad[j] = e.gradient[j] * cb->self->Dxdu(j, e.x);
      return e.cost;
    } catch (const StopSearch&) {
    } catch (...) {
      cb->self->pending_ = std::current_exception();
    }
    cb->opt->force_stop();
    if (grad)
      for (unsigned j = 0; j < n; ++j) grad[j] = 0.0;
    return kFailurePenalty * 10;
  }
  static void Constraints(unsigned m, double* result, unsigned n, const double* u, double* grad,
                          void* data) {
    auto* cb = static_cast<Callback*>(data);
    try {
      const Evaluation& e = cb->self->EvalAt(u, grad != nullptr);
      for (unsigned i = 0; i < m; ++i) {
        const ConstraintValue& c = e.constraints[i];
        result[i] = c.Scaled();
        if (grad)
          for (unsigned j = 0; j < n; ++j)
            grad[i * n + j] = c.ScaleFactor() * c.smooth_gradient[j] * cb->self->Dxdu(j, e.x);
      }
      return;
    } catch (const StopSearch&) {
    } catch (...) {
      cb->self->pending_ = std::current_exception();
    }
    cb->opt->force_stop();
    for (unsigned i = 0; i < m; ++i) result[i] = 1.0;
    if (grad)
      for (unsigned k = 0; k < m * n; ++k) grad[k] = 0.0;
  }
  // NLopt asks for the objective and the constraints at the same point: evaluate once.
  const Evaluation& EvalAt(const double* u, bool gradient) {
    const std::vector<double> x = ToX(u);
    if (!history_.empty()) {
      const Evaluation& last = history_.back().evaluation;
      if (last.x == x && (last.has_gradient || !gradient)) return last;
    }
    return Eval(x, gradient);
  }

  // One NLopt run from x0 (physical units); returns NLopt's stop reason.
  std::string RunOpt(nlopt::opt& opt, const std::string& name, const std::vector<double>& x0,
                     long budget) {
    phase_ = name;
    const unsigned n = static_cast<unsigned>(p_.parameters.size());
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    Callback cb{this, &opt};
    opt.set_min_objective(&Search::Objective, &cb);
    if (num_constraints_ > 0) {
      try {
        opt.add_inequality_mconstraint(&Search::Constraints, &cb,
                                       std::vector<double>(num_constraints_, kConstraintTolerance));
      } catch (const std::invalid_argument&) {
        // The algorithm takes no constraints: wrap it in an augmented Lagrangian.
        const bool grad = UsesGradient(
            nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(opt.get_algorithm())));
        nlopt::opt outer(grad ? nlopt::LD_AUGLAG : nlopt::LN_AUGLAG, n);
        nlopt::opt inner = opt;
        inner.set_xtol_rel(1e-6);
        inner.set_ftol_rel(1e-8);
        outer.set_local_optimizer(inner);
        return RunOpt(outer, name + " (in AUGLAG)", x0, budget);
      }
    }
    const long remaining = p_.optimizer.max_evaluations - static_cast<long>(history_.size());
    opt.set_maxeval(static_cast<int>(std::max<long>(1, std::min(budget, remaining))));
    if (std::isfinite(p_.optimizer.max_time))
      opt.set_maxtime(std::max(1e-3, p_.optimizer.max_time - Elapsed()));
    opt.set_xtol_rel(1e-6);
    opt.set_ftol_rel(1e-9);
    nlopt::srand(static_cast<unsigned long>(p_.optimizer.seed));
    std::vector<double> u = ToU(x0);
    for (double& v : u) v = std::min(1.0, std::max(0.0, v));
    double f = 0;
    const long before = static_cast<long>(history_.size());
    std::string why;
    try {
      const nlopt::result r = opt.optimize(u, f);
      switch (r) {
        case nlopt::MAXEVAL_REACHED:
          why = "maxeval";
          break;
        case nlopt::MAXTIME_REACHED:
          why = "maxtime";
          break;
        case nlopt::FTOL_REACHED:
          why = "ftol";
          break;
        case nlopt::XTOL_REACHED:
          why = "xtol";
          break;
        case nlopt::STOPVAL_REACHED:
          why = "stopval";
          break;
        default:
          why = "converged";
          break;
      }
    } catch (const nlopt::roundoff_limited&) {
      why = "roundoff_limited";
    } catch (const nlopt::forced_stop&) {
      why = interrupted_   ? "interrupted"
            : budget_stop_ ? TuningStopName(*budget_stop_)
                           : "forced_stop";
    } catch (const std::exception& e) {
      if (pending_) std::rethrow_exception(pending_);
      why = std::string("failure: ") + e.what();
    }
    if (pending_) std::rethrow_exception(pending_);
    phases_.push_back(name + ": " + std::to_string(static_cast<long>(history_.size()) - before) +
                      " evaluations, stop: " + why);
    return why;
  }

  Evaluator& ev_;
  const TuningProblem& p_;
  const TuneOptions& o_;
  Clock::time_point start_;
  std::map<std::string, Evaluation> record_;
  std::vector<HistoryEntry> history_;
  long best_ = -1;
  long fresh_ = 0, cached_ = 0, gradient_evals_ = 0;
  bool interrupted_ = false;
  std::optional<TuningStop> budget_stop_;  ///< the budget that ended the search
  std::string phase_ = "initial";
  std::vector<std::string> phases_;
  std::exception_ptr pending_;
  size_t num_constraints_ = 0;
  double last_checkpoint_ = 0, last_progress_ = -1e9;
};

}  // namespace

std::string CheckpointJson(const TuningProblem& p, const std::vector<HistoryEntry>& history) {
  json j;
  j["problem"] = p.file;
  j["problem_hash"] = p.hash;
  j["problem_hash_version"] = kProblemHashVersion;
  j["seed"] = p.optimizer.seed;
  j["algorithm"] = p.optimizer.algorithm;
  json ev = json::array();
  for (const HistoryEntry& h : history) {
    json e = EvaluationToJson(h.evaluation);
    e["phase"] = h.phase;
    ev.push_back(e);
  }
  j["evaluations"] = ev;
  return j.dump() + "\n";
}

TuneResult Tune(Evaluator& evaluator, const TuneOptions& options) {
  const TuningProblem& p = evaluator.problem();
  CheckBoundWithinAuthority(p);
  Search s(evaluator, options);
  if (options.resume) s.LoadRecord();
  TuneResult res;
  res.x_initial = BaseParameters(p);
  const bool continuous = p.continuous();
  try {
    const Evaluation& init = s.Eval(res.x_initial, false);
    res.initial = init;
    s.num_constraints_ = init.constraints.size();
    const long budget = p.optimizer.max_evaluations;
    if (p.optimizer.algorithm == "auto") {
      const long global = static_cast<long>(
          std::llround(p.optimizer.global_fraction * static_cast<double>(budget)));
      if (global > 0) {
        const unsigned n = static_cast<unsigned>(p.parameters.size());
        nlopt::opt g(nlopt::GN_ISRES, n);
        // A population that leaves the budget ~10 generations (NLopt's default, 20 (n + 1), is
        // meant for budgets of tens of thousands).
        g.set_population(
            static_cast<unsigned>(std::max<long>(10, std::min<long>(20 * (n + 1), global / 10))));
        s.RunOpt(g, "global GN_ISRES", res.x_initial, global);
      }
      // Local phases from the global phase's best point and from the base gains (a
      // hand-tuned design often sits in a good basin), each on an equal share of what remains,
      // then a polish of the best point on the rest. Measured on configs/tune/paper.yaml
      // (bench/tuning_strategy.md): either start alone wins on some seeds and budgets.
      std::vector<std::vector<double>> starts;
      if (s.best_ >= 0) starts.push_back(s.history_[static_cast<size_t>(s.best_)].evaluation.x);
      if (starts.empty() || starts[0] != res.x_initial) starts.push_back(res.x_initial);
      const nlopt::algorithm local = continuous ? nlopt::LD_SLSQP : nlopt::LN_COBYLA;
      for (size_t k = 0; k < starts.size() && !s.Exhausted(); ++k) {
        const long left = budget - static_cast<long>(s.history_.size());
        const long share = std::max<long>(1, left / static_cast<long>(starts.size() - k));
        nlopt::opt l(local, static_cast<unsigned>(p.parameters.size()));
        s.RunOpt(l,
                 std::string("local ") + (continuous ? "LD_SLSQP" : "LN_COBYLA") + " from " +
                     (k == 0 && starts.size() == 2 ? "the global best" : "the base gains"),
                 starts[k], share);
        if (s.interrupted_) break;
      }
      // Polish the best point found if evaluations remain.
      if (!s.Exhausted() && !s.interrupted_ && s.best_ >= 0) {
        nlopt::opt l(local, static_cast<unsigned>(p.parameters.size()));
        s.RunOpt(l, "local polish", s.history_[static_cast<size_t>(s.best_)].evaluation.x, budget);
      }
    } else {
      if (UsesGradient(p.optimizer.algorithm) && !continuous)
        throw InputError(p.file + ": optimizer.algorithm " + p.optimizer.algorithm +
                         " needs gradients, which need every scenario in continuous mode");
      const nlopt_algorithm a = nlopt_algorithm_from_string(p.optimizer.algorithm.c_str());
      nlopt::opt o(static_cast<nlopt::algorithm>(a), static_cast<unsigned>(p.parameters.size()));
      if (p.optimizer.algorithm.find("MLSL") != std::string::npos ||
          p.optimizer.algorithm.find("AUGLAG") != std::string::npos) {
        nlopt::opt inner(UsesGradient(p.optimizer.algorithm) ? nlopt::LD_SLSQP : nlopt::LN_COBYLA,
                         static_cast<unsigned>(p.parameters.size()));
        inner.set_xtol_rel(1e-6);
        o.set_local_optimizer(inner);
      }
      s.RunOpt(o, p.optimizer.algorithm, res.x_initial, budget);
    }
  } catch (const StopSearch&) {
  } catch (...) {
    // Stopped by an exception (a progress callback's, Ctrl-C in Python, a run's user error, a
    // cluster's): what was evaluated is kept, so a resume continues from it.
    s.SaveCheckpoint();
    throw;
  }
  res.interrupted = s.interrupted_;
  res.stop = s.interrupted_   ? TuningStop::kInterrupted
             : s.budget_stop_ ? *s.budget_stop_
                              : TuningStop::kConverged;
  s.Report(true);
  res.history = std::move(s.history_);
  res.phases = s.phases_;
  res.cached_evaluations = s.cached_;
  res.gradient_evaluations = s.gradient_evals_;
  res.evaluations = static_cast<long>(res.history.size());
  if (s.best_ >= 0) {
    res.x_best = res.history[static_cast<size_t>(s.best_)].evaluation.x;
    // The reported result is the plain simulator's, as `biotrack simulate` would compute it.
    if (!res.interrupted) res.final = evaluator.Evaluate(res.x_best, false);
  }
  if (!res.interrupted && s.best_ >= 0) {
    // Final phase: the cheapest feasible evaluations, distinct in the unit box, verified in turn.
    std::vector<size_t> order;
    for (size_t i = 0; i < res.history.size(); ++i)
      if (res.history[i].evaluation.feasible) order.push_back(i);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return res.history[a].evaluation.cost < res.history[b].evaluation.cost;
    });
    if (order.empty()) order.push_back(static_cast<size_t>(s.best_));  // verified for the report
    const auto start = Clock::now();
    ResultVerification first;                // of the best candidate: the reasons when none passes
    std::vector<std::vector<double>> tried;  // in the unit box
    for (size_t i : order) {
      if (static_cast<int>(tried.size()) >= kMaxVerifiedCandidates) break;
      const std::vector<double>& x = res.history[i].evaluation.x;
      const std::vector<double> u = s.ToU(x);
      bool near = false;
      for (const std::vector<double>& t : tried) {
        double d2 = 0;
        for (size_t k = 0; k < u.size(); ++k) d2 += (u[k] - t[k]) * (u[k] - t[k]);
        near = near || std::sqrt(d2) < kCandidateSpacing;
      }
      if (near) continue;
      tried.push_back(u);
      if (options.on_progress) {
        TuneProgress pr;
        pr.evaluations = res.evaluations;
        pr.max_evaluations = p.optimizer.max_evaluations;
        pr.elapsed = s.Elapsed();
        pr.phase = "verify candidate " + std::to_string(tried.size());
        options.on_progress(pr);
      }
      ResultVerification v = VerifyResult(p, x);
      v.candidates = static_cast<int>(tried.size());
      if (tried.size() == 1) first = v;
      if (v.pass) {
        if (x != res.x_best) {
          res.x_best = x;
          res.final = evaluator.Evaluate(x, false);
        }
        res.verification = v;
        break;
      }
    }
    if (!res.verification.pass) {  // none passed: the best point, with its reasons
      res.verification = first;
      res.verification.candidates = static_cast<int>(tried.size());
    }
    const int verified = static_cast<int>(tried.size());
    res.verification.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    res.phases.push_back("final verification: " + std::to_string(verified) +
                         (verified == 1 ? " candidate, " : " candidates, ") +
                         (res.verification.pass ? "pass" : "none passed"));
  }
  // Against overfitting the tuning seeds: the result on fresh ones (a noise-free problem's runs
  // are the same on every seed).
  bool noisy = false;
  for (const Scenario& sc : p.scenarios) noisy = noisy || Noisy(sc);
  if (!res.interrupted && s.best_ >= 0 && noisy && p.rescore_seeds > 0) {
    if (options.on_progress) {
      TuneProgress pr;
      pr.evaluations = res.evaluations;
      pr.max_evaluations = p.optimizer.max_evaluations;
      pr.elapsed = s.Elapsed();
      pr.phase = "re-score on " + std::to_string(p.rescore_seeds) + " fresh seeds";
      options.on_progress(pr);
    }
    res.rescore = evaluator.FreshSeeds(p.rescore_seeds)->Evaluate(res.x_best, false);
    res.rescored = true;
    const SeedSpread a = SpreadOf(res.final), b = SpreadOf(res.rescore);
    char line[256];
    std::snprintf(line, sizeof line,
                  "re-score on %d fresh seeds: cost %.6g +- %.2g (tuning seeds %.6g +- %.2g)%s",
                  p.rescore_seeds, b.cost, b.standard_error, a.cost, TuningStandardError(a, b),
                  SeedsAgree(a, b) ? "" : ", disagree");
    res.phases.push_back(line);
  }
  res.seconds = s.Elapsed();
  return res;
}

SeedSpread SpreadOf(const Evaluation& e) {
  SeedSpread out;
  auto stats = [](const std::vector<double>& v, double* mean, double* sd) {
    const double k = static_cast<double>(v.size());
    *mean = 0;
    for (double c : v) *mean += c / k;
    *sd = 0;
    if (v.size() > 1) {
      double ss = 0;
      for (double c : v) ss += (c - *mean) * (c - *mean);
      *sd = std::sqrt(ss / (k - 1));
    }
  };
  double var_sd = 0, var_se = 0;
  bool same_k = true;
  for (const ScenarioOutcome& o : e.scenarios) {
    SeedSpread::Scenario s;
    s.costs = o.seed_costs.empty() ? std::vector<double>{o.cost} : o.seed_costs;
    stats(s.costs, &s.mean, &s.sd);
    s.standard_error = s.sd / std::sqrt(static_cast<double>(s.costs.size()));
    out.cost += o.cost;
    var_sd += s.sd * s.sd;
    var_se += s.standard_error * s.standard_error;
    same_k =
        same_k && s.costs.size() == e.scenarios.front().seed_costs.size() && s.costs.size() > 1;
    out.scenarios.push_back(std::move(s));
  }
  out.sd = std::sqrt(var_sd);
  out.standard_error = std::sqrt(var_se);
  if (same_k && !out.scenarios.empty()) {
    const size_t k = out.scenarios.front().costs.size();
    std::vector<double> totals(k, 0.0);
    for (const SeedSpread::Scenario& s : out.scenarios)
      for (size_t j = 0; j < k; ++j) totals[j] += s.costs[j];
    double mean = 0;
    stats(totals, &mean, &out.sd);
    out.standard_error = out.sd / std::sqrt(static_cast<double>(k));
  }
  return out;
}

double TuningStandardError(const SeedSpread& tuning, const SeedSpread& fresh) {
  bool all_single = true, any_single = false;
  for (const SeedSpread::Scenario& s : tuning.scenarios) {
    all_single = all_single && s.costs.size() == 1;
    any_single = any_single || s.costs.size() == 1;
  }
  if (all_single) return fresh.sd;
  if (!any_single || fresh.scenarios.size() != tuning.scenarios.size())
    return tuning.standard_error;
  double var = 0;
  for (size_t i = 0; i < tuning.scenarios.size(); ++i) {
    const SeedSpread::Scenario& s = tuning.scenarios[i];
    const double sd = s.costs.size() == 1 ? fresh.scenarios[i].sd : s.sd;
    var += sd * sd / static_cast<double>(s.costs.size());
  }
  return std::sqrt(var);
}

bool SeedsAgree(const SeedSpread& tuning, const SeedSpread& fresh) {
  const double se = std::hypot(TuningStandardError(tuning, fresh), fresh.standard_error);
  return std::abs(tuning.cost - fresh.cost) <= kSeedAgreement * se;
}

}  // namespace biotrack::tuning
