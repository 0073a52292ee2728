// Fit time of biotrack fit-noise (MLE, diagonal) on 20 000-sample logs of both models
// (targets: velocity under 0.2 s, pose under 2 s). The logs come from the tests' generator.

#include <benchmark/benchmark.h>

#include "../tests/tuning/noise_log_generator.h"

namespace {

using biotrack::FitNoise;
using biotrack::NoiseFitMethod;
using biotrack::NoiseFitOptions;
using biotrack::NoiseLog;
using biotrack::testing::Diag;

void Fit(benchmark::State& state, const NoiseLog& log, NoiseFitMethod method, bool full) {
  NoiseFitOptions o;
  o.method = method;
  o.full = full;
  int iterations = 0;
  for (auto _ : state) {
    const biotrack::NoiseFitResult r = FitNoise(log, o);
    if (!r.converged) state.SkipWithError(r.message.c_str());
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.log_likelihood);
  }
  state.counters["solver_iterations"] = iterations;
  state.counters["samples"] = log.samples();
}

const NoiseLog& VelocityLog() {
  static const NoiseLog log = biotrack::testing::GenerateVelocityLog(
      biotrack::RobotParams{}, Diag({1.5e-4, 1e-4}), Diag({3e-5, 1e-3}), 20000, 1);
  return log;
}
const NoiseLog& PoseLog() {
  static const NoiseLog log = biotrack::testing::GeneratePoseLog(
      Diag({2e-8, 2e-8, 1e-8}), Diag({2e-7, 1e-7, 1e-7}), 20000, 2);
  return log;
}

void BM_FitVelocityMle(benchmark::State& s) { Fit(s, VelocityLog(), NoiseFitMethod::kMle, false); }
void BM_FitVelocityMleFull(benchmark::State& s) {
  Fit(s, VelocityLog(), NoiseFitMethod::kMle, true);
}
void BM_FitVelocityAls(benchmark::State& s) { Fit(s, VelocityLog(), NoiseFitMethod::kAls, false); }
void BM_FitPoseMle(benchmark::State& s) { Fit(s, PoseLog(), NoiseFitMethod::kMle, false); }
void BM_FitPoseMleFull(benchmark::State& s) { Fit(s, PoseLog(), NoiseFitMethod::kMle, true); }
void BM_FitPoseAls(benchmark::State& s) { Fit(s, PoseLog(), NoiseFitMethod::kAls, false); }

// The MLE fits take their gradients on two threads (SplitJetGradient): timed in wall time.
BENCHMARK(BM_FitVelocityMle)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FitVelocityMleFull)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FitVelocityAls)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitPoseMle)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FitPoseMleFull)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FitPoseAls)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
