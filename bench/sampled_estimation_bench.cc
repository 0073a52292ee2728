// Speed of the sampled loop with estimation (issue target: a 20 s run with both filters well
// under 5 ms). The paper's S5 configs (line x = t, y = 2, BB + BSMC, 2001 samples) with
// ASIF + AESIF and KF + UKF, and the same run without estimation (what the filters add). The
// controller's own cost per step, filters included, is bench/runtime_step_bench.cc.
// Counters: `vsw`/`psw` the filter switches per run, a check that the runs are the real ones.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "biotrack/config/config_io.h"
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
    r = sim.Run(c, NoTrajectory());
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

}  // namespace

BENCHMARK_MAIN();
