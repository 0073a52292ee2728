// The warm paths users take, against the loop a user writes by hand (bench/handwritten/: the
// paper circle, BB + BSMC, 20 s, Boost.Odeint dopri5 at 3e-10 on an inlined right-hand side, no
// output rows, no metrics), in one process so that the ratios share the machine's state:
//   BM_HandWritten       the hand-written loop;
//   BM_PaperCircle       biotrack's run of configs/paper/circle_bb_bsmc.yaml keeping only the
//                        metrics (what a search or campaign pays per run);
//   BM_CampaignSample    one sample of configs/campaign/circle_spread.yaml through RunSamples
//                        (the config built from the base text and the draw, then the run);
//   BM_TunerEvaluation   one evaluation of configs/tune/paper.yaml at its start point (the
//                        config, the run, the smooth maxima and the constraints);
//   BM_WarehouseTunerEvaluation, BM_LagOfExponential: the sampled plant with friction.
// Counters: `rhs` right-hand-side calls per run, `steps` integrator steps.
//   build/bench/throughput_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// bench/throughput.sh measures the same paths as whole commands.
#include <benchmark/benchmark.h>

#include <boost/numeric/odeint.hpp>

#include "biotrack/campaign/campaign.h"
#include "biotrack/config/config_io.h"
#include "biotrack/model/disturbance.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/problem.h"
#include "handwritten/paper_circle_rhs.h"

namespace biotrack {
namespace {

const std::string kSource = BIOTRACK_SOURCE_DIR;

void BM_HandWritten(benchmark::State& state) {
  namespace odeint = boost::numeric::odeint;
  long calls = 0;
  for (auto _ : state) {
    calls = 0;
    handwritten::State q{};
    odeint::integrate_adaptive(
        odeint::make_controlled(3e-10, 3e-10, odeint::runge_kutta_dopri5<handwritten::State>()),
        handwritten::Rhs{&calls}, q, 0.0, 20.0, 1e-3);
    benchmark::DoNotOptimize(q.data());
  }
  state.counters["rhs"] = static_cast<double>(calls);
}
BENCHMARK(BM_HandWritten)->Unit(benchmark::kMicrosecond);

void BM_PaperCircle(benchmark::State& state) {
  const SimConfig c = LoadSimConfig(kSource + "/configs/paper/circle_bb_bsmc.yaml");
  Simulator sim;
  SimulationResult r;
  for (auto _ : state) {
    r = sim.Run(c, NoTrajectory());
    benchmark::DoNotOptimize(r.metrics.ise.e1);
  }
  state.counters["rhs"] = static_cast<double>(r.solver.rhs_evaluations);
  state.counters["steps"] = static_cast<double>(r.solver.steps);
}
BENCHMARK(BM_PaperCircle)->Unit(benchmark::kMicrosecond);

void BM_CampaignSample(benchmark::State& state) {
  const SimConfig base = LoadSimConfig(kSource + "/configs/campaign/circle_spread.yaml");
  const CampaignSpec spec = CampaignSpecFromConfig(base, "circle_spread.yaml");
  RunSamplesOptions options;
  std::uint64_t k = 0;
  double rhs = 0, runs = 0;
  for (auto _ : state) {
    const auto out = RunSamples(base, spec, {k++ % 400}, options);
    rhs += static_cast<double>(out[0].result.solver.rhs_evaluations);
    runs += 1;
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["rhs"] = rhs / runs;
}
BENCHMARK(BM_CampaignSample)->Unit(benchmark::kMicrosecond);

void BM_TunerEvaluation(benchmark::State& state) {
  const tuning::TuningProblem p = tuning::LoadTuningProblem(kSource + "/configs/tune/paper.yaml");
  const std::vector<double> x = tuning::ParametersFromJson(p, "{}");
  tuning::Evaluator ev(p, 1);
  for (auto _ : state) {
    const tuning::Evaluation e = ev.Evaluate(x, false);
    benchmark::DoNotOptimize(e.cost);
  }
}
BENCHMARK(BM_TunerEvaluation)->Unit(benchmark::kMicrosecond);

// One evaluation of configs/tune/warehouse_gains.yaml at its start point: 2 scenarios x 4 noise
// seeds of a 40 s sampled run with KF + EKF on a plant with viscous friction, whose exact hold
// takes the friction lag integrals every sample (model/disturbance.cc, LagOfExponential).
void BM_WarehouseTunerEvaluation(benchmark::State& state) {
  const tuning::TuningProblem p =
      tuning::LoadTuningProblem(kSource + "/configs/tune/warehouse_gains.yaml");
  const std::vector<double> x = tuning::ParametersFromJson(p, "{}");
  tuning::Evaluator ev(p, 1);
  for (auto _ : state) {
    const tuning::Evaluation e = ev.Evaluate(x, false);
    benchmark::DoNotOptimize(e.cost);
  }
}
BENCHMARK(BM_WarehouseTunerEvaluation)->Unit(benchmark::kMillisecond);

// The friction lag integrals of one held sample (f = 0, the plant's case), and with a forcing
// frequency (a sinusoidal disturbance's), each for both branches of the divided differences.
void BM_LagOfExponential(benchmark::State& state) {
  const double f = static_cast<double>(state.range(0));
  double lambda = -0.4, acc = 0;
  for (auto _ : state) {
    const LagIntegrals l = LagOfExponential(lambda, f, 0.01);
    acc += l.once.real() + l.twice.real();
    lambda = lambda < -300 ? -0.4 : lambda * 1.7;  // |lambda s| below and above 1
  }
  benchmark::DoNotOptimize(acc);
}
BENCHMARK(BM_LagOfExponential)->Arg(0)->Arg(2);

}  // namespace
}  // namespace biotrack

BENCHMARK_MAIN();
