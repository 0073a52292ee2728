// Speed of the tuner's inner loop (issue 4):
//  - evaluations per second of the paper problem (configs/tune/paper.yaml, three 20 s
//    scenarios), plain and with gradients, on one thread and on the default thread count;
//  - the cost of a gradient (CVODES forward sensitivities, 13 gains) relative to one plain
//    simulation, on the paper circle. Finite differences would cost 27 simulations (central)
//    or 14 (forward);
//  - the ratio the gradient goal is stated in: 40 points of the paper problem, uniform in its
//    box (fixed seed), each scored plain and with gradients on one thread, the two timed in
//    the same iteration in process CPU time, so that other jobs on the shared machine hit
//    neither (counters plain_ms and gradient_ms per point, ratio).
//  - a candidate of the joint controller + filter problem on K noise seeds (BM_JointEvaluation).
// Run: build/bench/tuning_bench --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>

#include <time.h>

#include <random>

#include "biotrack/config/config_io.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/internal/sensitivity.h"
#include "biotrack/tuning/problem.h"

namespace {

using namespace biotrack;
using namespace biotrack::tuning;

const TuningProblem& Paper() {
  static const TuningProblem p =
      LoadTuningProblem(std::string(BIOTRACK_SOURCE_DIR) + "/configs/tune/paper.yaml");
  return p;
}

void BM_PaperEvaluation(benchmark::State& state) {
  const bool gradient = state.range(0) != 0;
  const int threads = static_cast<int>(state.range(1));
  Evaluator ev(Paper(), threads);
  const std::vector<double> x = BaseParameters(Paper());
  for (auto _ : state) benchmark::DoNotOptimize(ev.Evaluate(x, gradient).cost);
  state.counters["evals_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperEvaluation)
    ->ArgNames({"gradient", "threads"})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_PaperGradientRatio(benchmark::State& state) {
  const TuningProblem& p = Paper();
  std::mt19937 rng(1);
  std::vector<std::vector<double>> points(40);
  for (std::vector<double>& x : points)
    for (const Parameter& q : p.parameters)
      x.push_back(std::uniform_real_distribution<double>(q.lower, q.upper)(rng));
  Evaluator ev(p, 1);
  auto cpu = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  double plain = 0, gradient = 0;
  for (auto _ : state) {
    const double t0 = cpu();
    for (const std::vector<double>& x : points)
      benchmark::DoNotOptimize(ev.Evaluate(x, false).cost);
    const double t1 = cpu();
    for (const std::vector<double>& x : points) benchmark::DoNotOptimize(ev.Evaluate(x, true).cost);
    const double t2 = cpu();
    plain += t1 - t0;
    gradient += t2 - t1;
  }
  const double n = static_cast<double>(state.iterations()) * static_cast<double>(points.size());
  state.counters["plain_ms"] = 1e3 * plain / n;
  state.counters["gradient_ms"] = 1e3 * gradient / n;
  state.counters["ratio"] = gradient / plain;
}
BENCHMARK(BM_PaperGradientRatio)->Unit(benchmark::kMillisecond)->UseRealTime();

SimConfig Circle() {
  return LoadSimConfig(std::string(BIOTRACK_SOURCE_DIR) + "/configs/paper/circle_bb_bsmc.yaml");
}

void BM_CircleSimulation(benchmark::State& state) {
  const SimConfig c = Circle();
  Simulator sim;
  RunOptions ro;
  ro.record_trajectory = false;
  for (auto _ : state) benchmark::DoNotOptimize(sim.Run(c, ro).metrics.ise.e1);
}
BENCHMARK(BM_CircleSimulation)->Unit(benchmark::kMillisecond);

void BM_CircleSensitivities(benchmark::State& state) {
  const SimConfig c = Circle();
  std::vector<std::vector<int>> slots;
  for (const Parameter& q : Paper().parameters) {
    std::vector<int> s{q.slot};
    s.insert(s.end(), q.tied_slots.begin(), q.tied_slots.end());
    slots.push_back(s);
  }
  slots.resize(static_cast<size_t>(state.range(0)));
  SensitivitySimulator sim;
  SensitivityOptions o;
  o.linear_rho = o.angular_rho = o.torque_rho = 50;
  long steps = 0;
  for (auto _ : state) {
    const SensitivityResult r = sim.Run(c, slots, o);
    steps = r.solver.steps;
    benchmark::DoNotOptimize(r.d_ise[0].data());
  }
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_CircleSensitivities)
    ->ArgName("gains")
    ->Arg(1)
    ->Arg(4)
    ->Arg(13)
    ->Unit(benchmark::kMillisecond);

}  // namespace

// A tuner evaluation of the joint problem (configs/tune/warehouse_joint.yaml: 9 parameters, two
// 40 s sampled scenarios with KF + EKF in the loop) on K noise seeds (WithFreshSeeds: K per
// scenario) and 1 or 2 threads: what one candidate of `biotrack tune` costs.
void BM_JointEvaluation(benchmark::State& state) {
  static const TuningProblem joint =
      LoadTuningProblem(std::string(BIOTRACK_SOURCE_DIR) + "/configs/tune/warehouse_joint.yaml");
  const TuningProblem p = WithFreshSeeds(joint, static_cast<int>(state.range(0)));
  Evaluator ev(p, static_cast<int>(state.range(1)));
  const std::vector<double> x = BaseParameters(p);
  for (auto _ : state) benchmark::DoNotOptimize(ev.Evaluate(x, false).cost);
  state.counters["runs_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 2.0 * static_cast<double>(state.range(0)),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_JointEvaluation)
    ->ArgNames({"seeds", "threads"})
    ->Args({1, 1})
    ->Args({4, 1})
    ->Args({4, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
