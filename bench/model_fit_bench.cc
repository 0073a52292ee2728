// Fit time of biotrack fit-model on a 20 000-sample known-truth log (goal: under 1 s), with the
// recovered quantities' relative errors and z-scores as counters. The log comes from the tests'
// generator (RK4 of the continuous plant with friction and bias, random torque steps).

#include <benchmark/benchmark.h>

#include <cmath>

#include "../tests/tuning/model_log_generator.h"
#include "biotrack/tuning/model_fit.h"

namespace {

using biotrack::FitModel;
using biotrack::ModelFitOptions;
using biotrack::ModelFitResult;
using biotrack::NoiseLog;
using biotrack::testing::ModelTruth;

// range(0): the input delay, -1 = found from the data (four fits, delays 0..3), 0 = pinned to
// the documented pairing (one fit).
void BM_FitModel20000(benchmark::State& state) {
  const ModelTruth t = biotrack::testing::DefaultTruth();
  static const NoiseLog log = biotrack::testing::GenerateModelLog(t, 20000, 1);
  ModelFitOptions o;
  o.input_delay = static_cast<int>(state.range(0));
  o.robot = t.robot;
  o.robot.mass *= 1.3;  // the user's belief: 30 % off, no friction, no bias
  o.robot.inertia *= 0.7;
  ModelFitResult r;
  for (auto _ : state) {
    r = FitModel(log, o);
    if (!r.converged) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.log_likelihood);
  }
  auto rel = [](double est, double truth) { return std::abs(est - truth) / std::abs(truth); };
  state.counters["samples"] = log.samples();
  state.counters["solver_iterations"] = r.iterations;
  state.counters["mass_rel_err"] = rel(r.robot.mass, t.robot.mass);
  state.counters["inertia_rel_err"] = rel(r.robot.inertia, t.robot.inertia);
  state.counters["friction_v_rel_err"] = rel(r.friction[0], t.friction[0]);
  state.counters["friction_w_rel_err"] = rel(r.friction[1], t.friction[1]);
  state.counters["process_cov_v_rel_err"] = rel(r.process_cov[0], t.process_var[0]);
  state.counters["process_cov_w_rel_err"] = rel(r.process_cov[1], t.process_var[1]);
  state.counters["meas_cov_v_rel_err"] = rel(r.meas_cov[0], t.meas_var[0]);
  state.counters["meas_cov_w_rel_err"] = rel(r.meas_cov[1], t.meas_var[1]);
  double zmax = 0.0;
  auto z = [&](double est, double se, double truth) {
    zmax = std::max(zmax, std::abs(est - truth) / se);
  };
  z(r.robot.mass, r.mass_stderr, t.robot.mass);
  z(r.robot.inertia, r.inertia_stderr, t.robot.inertia);
  for (int c = 0; c < 2; ++c) {
    z(r.friction[c], r.friction_stderr[c], t.friction[c]);
    z(r.bias[c], r.bias_stderr[c], t.bias[c]);
    z(r.process_cov[c], r.process_cov_stderr[c], t.process_var[c]);
    z(r.meas_cov[c], r.meas_cov_stderr[c], t.meas_var[c]);
  }
  state.counters["max_abs_z"] = zmax;
}

BENCHMARK(BM_FitModel20000)->Arg(-1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
