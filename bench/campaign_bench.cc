// The campaign thread pool's speedup: the 240-sample campaign of
// configs/campaign/circle_spread.yaml (20 s circle runs) on 1 and on 2 threads, wall-clock time.
// The acceptance target is 2 threads >= 1.6x faster than 1 (goal 1.9x) on a 2-core machine; the
// ratio of the two real times is the speedup. Other jobs on the machine lower it: report the load.
//
//   build/bench/campaign_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "biotrack/campaign/campaign.h"

namespace biotrack {
namespace {

void BM_Campaign240(benchmark::State& state) {
  const SimConfig base =
      LoadSimConfig(std::string(BIOTRACK_SOURCE_DIR) + "/configs/campaign/circle_spread.yaml");
  const CampaignSpec spec = CampaignSpecFromConfig(base, "circle_spread.yaml");
  std::vector<std::uint64_t> samples;
  for (std::uint64_t k = 0; k < 240; ++k) samples.push_back(k);
  RunSamplesOptions options;
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const auto out = RunSamples(base, spec, samples, options);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(240.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Campaign240)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

// One sample's config (YAML emit, override, parse): the per-sample overhead beside the run.
void BM_SampleConfig(benchmark::State& state) {
  const SimConfig base =
      LoadSimConfig(std::string(BIOTRACK_SOURCE_DIR) + "/configs/campaign/circle_spread.yaml");
  const CampaignSpec spec = CampaignSpecFromConfig(base, "circle_spread.yaml");
  std::uint64_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(SampleConfig(base, spec, k++));
}
BENCHMARK(BM_SampleConfig)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace biotrack
BENCHMARK_MAIN();
