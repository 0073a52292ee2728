// One control step of the deployed controller (runtime/controller.h), the work a robot does per
// sample: BB + BSMC with ASIF + AESIF (the paper's S5 config), and the same without filters.
// Goal: under 1 us per step. The measurements are a precomputed noisy trajectory, replayed in
// a loop with time always advancing, so every step is a real one (status counted).
// BM_LoadDeployment: reading a deployment file whose provenance holds N keys (a long tuning
// history), parsing to validated parameters; the fitted complexity is N log N (the parsers'
// duplicate-key sets), where reading the maps key by key was quadratic.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "biotrack/config/build.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/random.h"
#include "biotrack/deploy/export.h"
#include "biotrack/deploy/load.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/runtime/controller.h"

namespace {

using namespace biotrack;

void RunSteps(benchmark::State& state, bool filters) {
  SimConfig c = LoadSimConfig(std::string(BIOTRACK_SOURCE_DIR) +
                              "/configs/paper/estimation_normal_asif_aesif.yaml");
  if (!filters) c.estimation.enabled = false;
  runtime::Controller controller(
      ControllerParamsFromConfig(c, BuildReference(c.reference, c.base_dir)));
  const double dt = controller.period();
  SplitMix64 rng(7);
  std::vector<runtime::Measurement> z(4096);
  for (size_t k = 0; k < z.size(); ++k) {
    const double t = static_cast<double>(k) * dt;
    z[k] = {{t + 1e-4 * rng.Normal(), 2.0 + 1e-4 * rng.Normal(), 1e-4 * rng.Normal()},
            {1.0 + 0.01 * rng.Normal(), 0.01 * rng.Normal()}};
  }
  WheelTorques<double> tau;
  long k = 0, refused = 0;
  for (auto _ : state) {
    const runtime::Status s =
        controller.Step(static_cast<double>(k) * dt, z[static_cast<size_t>(k) & 4095], &tau);
    refused += s != runtime::Status::kOk;
    benchmark::DoNotOptimize(tau);
    ++k;
  }
  state.counters["refused"] = static_cast<double>(refused);
}

void BM_RuntimeStep_BbBsmc_AsifAesif(benchmark::State& state) { RunSteps(state, true); }
void BM_RuntimeStep_BbBsmc_NoFilters(benchmark::State& state) { RunSteps(state, false); }
BENCHMARK(BM_RuntimeStep_BbBsmc_AsifAesif);
BENCHMARK(BM_RuntimeStep_BbBsmc_NoFilters);

void BM_LoadDeployment(benchmark::State& state) {
  const SimConfig c =
      LoadSimConfig(std::string(BIOTRACK_SOURCE_DIR) + "/configs/paper/circle_bb_bsmc.yaml");
  ExportOptions o;
  o.format = ExportFormat::kJson;
  std::string text = ExportConfig(c, o);
  // The keys go first in the provenance object: "history": {"k0": 0, ...}.
  std::string keys = "\"history\": {";
  for (long i = 0; i < state.range(0); ++i)
    keys += (i ? ", \"k" : "\"k") + std::to_string(i) + "\": " + std::to_string(i);
  keys += "}, ";
  const std::string anchor = "\"provenance\": {";
  text.insert(text.find(anchor) + anchor.size(), keys);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("biotrack-bench-" + std::to_string(state.range(0)) + ".json"))
                               .string();
  WriteFileAtomically(path, text);
  for (auto _ : state) benchmark::DoNotOptimize(LoadControllerParams(path));
  std::remove(path.c_str());
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_LoadDeployment)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

}  // namespace

BENCHMARK_MAIN();
