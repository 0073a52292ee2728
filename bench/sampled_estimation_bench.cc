// Speed of the sampled loop with estimation (issue target: a 20 s run with both filters well
// under 5 ms). The paper's S5 configs (line x = t, y = 2, BB + BSMC, 2001 samples) with
// ASIF + AESIF and KF + UKF, the same run without estimation (what the filters add), and the
// estimator alone on 2001 synthetic samples (the filters' own cost, without the plant).
// Counters: `vsw`/`psw` the filter switches per run, a check that the runs are the real ones.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "biotrack/config/config_io.h"
#include "biotrack/core/random.h"
#include "biotrack/estimation/estimator.h"
#include "biotrack/sim/simulator.h"

namespace {

using namespace biotrack;

SimConfig PaperConfig(const std::string& name) {
  return LoadSimConfig(std::string(BIOTRACK_SOURCE_DIR) + "/configs/paper/" + name + ".yaml");
}

void RunConfig(benchmark::State& state, const SimConfig& c) {
  Simulator sim;
  SimulationResult r;
  for (auto _ : state) {
    r = sim.Run(c, RunOptions{false});
    benchmark::DoNotOptimize(r.rmse.v);
  }
  if (!r.ok()) state.SkipWithError(r.message.c_str());
  state.counters["vsw"] = static_cast<double>(r.velocity_switches);
  state.counters["psw"] = static_cast<double>(r.pose_switches);
}

void BM_SampledRun20s_AsifAesif(benchmark::State& state) {
  RunConfig(state, PaperConfig("estimation_normal_asif_aesif"));
}
BENCHMARK(BM_SampledRun20s_AsifAesif)->Unit(benchmark::kMillisecond);

void BM_SampledRun20s_KfUkf(benchmark::State& state) {
  RunConfig(state, PaperConfig("estimation_normal_kf_ukf"));
}
BENCHMARK(BM_SampledRun20s_KfUkf)->Unit(benchmark::kMillisecond);

void BM_SampledRun20s_FaultyAsifAesif(benchmark::State& state) {
  RunConfig(state, PaperConfig("estimation_faulty_asif_aesif"));
}
BENCHMARK(BM_SampledRun20s_FaultyAsifAesif)->Unit(benchmark::kMillisecond);

void BM_SampledRun20s_NoEstimation(benchmark::State& state) {
  SimConfig c = PaperConfig("estimation_normal_asif_aesif");
  c.estimation.enabled = false;
  RunConfig(state, c);
}
BENCHMARK(BM_SampledRun20s_NoEstimation)->Unit(benchmark::kMillisecond);

/// The estimator alone: 2001 samples of a noisy straight drive at 1 m/s, drawn beforehand.
void RunEstimatorOnly(benchmark::State& state, const SimConfig& c) {
  const long n = 2001;
  std::vector<StateVector> zs;
  SplitMix64 rng(3);
  for (long k = 0; k < n; ++k) {
    const double t = 0.01 * static_cast<double>(k);
    zs.push_back({1.0 + 0.012 * rng.Normal(), 0.01 * rng.Normal(), t + 1.4e-4 * rng.Normal(),
                  2.0 + 1.4e-4 * rng.Normal(), 1e-4 * rng.Normal()});
  }
  for (auto _ : state) {
    state.PauseTiming();
    const auto est = MakeStateEstimator(c, StateVector{});
    state.ResumeTiming();
    StateVector out;
    for (long k = 0; k < n; ++k)
      out = est->Update(0.01 * static_cast<double>(k), zs[static_cast<size_t>(k)],
                        WheelTorques<double>{0.1, 0.1}, nullptr);
    benchmark::DoNotOptimize(out.x);
  }
  state.counters["sec_per_sample"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate |
                                                     benchmark::Counter::kInvert);
}

void BM_EstimatorOnly2001_AsifAesif(benchmark::State& state) {
  RunEstimatorOnly(state, PaperConfig("estimation_normal_asif_aesif"));
}
BENCHMARK(BM_EstimatorOnly2001_AsifAesif)->Unit(benchmark::kMicrosecond);

void BM_EstimatorOnly2001_KfUkf(benchmark::State& state) {
  RunEstimatorOnly(state, PaperConfig("estimation_normal_kf_ukf"));
}
BENCHMARK(BM_EstimatorOnly2001_KfUkf)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
