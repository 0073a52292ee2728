// `biotrack filter` on a 20 000-row log (200 s at 10 ms): the filter pass alone per filter type
// (workflows::LogFilter, what the command and Python's biotrack.Filter run per row), and the
// whole workflow from the CSV text (parse, validate, filter, write estimates.csv). The logs come
// from the tests' generator of the noise models, written as the CSV a run writes.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "../tests/tuning/noise_log_generator.h"
#include "biotrack/config/config_io.h"
#include "biotrack/workflows/filter_log.h"

namespace {

using biotrack::FilterConfig;
using biotrack::NoiseModel;
using biotrack::SimConfig;
using biotrack::testing::Diag;
using biotrack::workflows::FilterLog;

constexpr int kRows = 20000;

SimConfig ConfigWith(FilterConfig::Type velocity, FilterConfig::Type pose) {
  SimConfig c;
  c.simulation.mode = biotrack::SimulationConfig::Mode::kSampled;
  c.simulation.duration = 200.0;
  c.simulation.sample_time = 0.01;
  c.estimation.enabled = true;
  c.estimation.velocity_filter.type = velocity;
  c.estimation.pose_filter.type = pose;
  c.noise.velocity.process_cov = Diag({1.5e-4, 1e-4});
  c.noise.velocity.meas_cov = Diag({1.5e-4, 1e-4});
  c.noise.pose.process_cov = Diag({2e-8, 2e-8, 1e-8});
  c.noise.pose.meas_cov = Diag({2e-8, 2e-8, 1e-8});
  biotrack::ValidateSimConfig(&c);
  return c;
}

FilterLog AsFilterLog(const biotrack::NoiseLog& n, NoiseModel kind) {
  FilterLog log;
  log.kind = kind;
  log.source = "(bench)";
  for (int k = 0; k < n.samples(); ++k) log.t.push_back(k * n.sample_time);
  log.inputs = n.inputs;
  log.measurements = n.measurements;
  if (kind == NoiseModel::kPose) {
    log.input_cov = Eigen::MatrixXd::Zero(n.samples(), 3);
    log.input_cov.col(0).setConstant(1e-4);
    log.input_cov.col(1).setConstant(1e-4);
  }
  return log;
}

const biotrack::NoiseLog& VelocityNoiseLog() {
  static const biotrack::NoiseLog log = biotrack::testing::GenerateVelocityLog(
      biotrack::RobotParams{}, Diag({1.5e-4, 1e-4}), Diag({1.5e-4, 1e-4}), kRows, 1);
  return log;
}
const biotrack::NoiseLog& PoseNoiseLog() {
  static const biotrack::NoiseLog log = biotrack::testing::GeneratePoseLog(
      Diag({2e-8, 2e-8, 1e-8}), Diag({2e-8, 2e-8, 1e-8}), kRows, 2);
  return log;
}

void Pass(benchmark::State& state, const SimConfig& c, const FilterLog& log) {
  for (auto _ : state) {
    const biotrack::workflows::FilterEstimates e = biotrack::workflows::RunFilterOnLog(c, log);
    benchmark::DoNotOptimize(e.estimates.data());
  }
  state.counters["rows"] = static_cast<double>(log.t.size());
  state.counters["ns_per_row"] = benchmark::Counter(
      static_cast<double>(log.t.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

using T = FilterConfig::Type;
void BM_VelocityKf(benchmark::State& s) {
  Pass(s, ConfigWith(T::kKf, T::kNone), AsFilterLog(VelocityNoiseLog(), NoiseModel::kVelocity));
}
void BM_VelocityAsif(benchmark::State& s) {
  Pass(s, ConfigWith(T::kAsif, T::kNone), AsFilterLog(VelocityNoiseLog(), NoiseModel::kVelocity));
}
void BM_PoseEkf(benchmark::State& s) {
  Pass(s, ConfigWith(T::kNone, T::kEkf), AsFilterLog(PoseNoiseLog(), NoiseModel::kPose));
}
void BM_PoseUkf(benchmark::State& s) {
  Pass(s, ConfigWith(T::kNone, T::kUkf), AsFilterLog(PoseNoiseLog(), NoiseModel::kPose));
}
void BM_PoseAesif(benchmark::State& s) {
  Pass(s, ConfigWith(T::kNone, T::kAesif), AsFilterLog(PoseNoiseLog(), NoiseModel::kPose));
}

// The whole workflow on the velocity log's file: read and validate the CSV, filter, format
// estimates.csv (what `biotrack filter` does between its start and its write).
void BM_VelocityAsifFromCsv(benchmark::State& state) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "biotrack-filter-bench-velocity.csv").string();
  std::ofstream(path) << biotrack::testing::NoiseLogToCsv(VelocityNoiseLog());
  const SimConfig c = ConfigWith(T::kAsif, T::kNone);
  for (auto _ : state) {
    const FilterLog log = biotrack::workflows::ReadFilterLog(path);
    const std::string csv =
        biotrack::workflows::EstimatesCsv(biotrack::workflows::RunFilterOnLog(c, log));
    benchmark::DoNotOptimize(csv.data());
  }
  std::remove(path.c_str());
}

BENCHMARK(BM_VelocityKf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VelocityAsif)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseEkf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseUkf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoseAesif)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VelocityAsifFromCsv)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
