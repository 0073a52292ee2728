// Speed of the 20 s paper circle (BB + BSMC) in continuous mode: biotrack's CVODES loop against
// the same right-hand side on Boost.Odeint's controlled Dormand-Prince stepper with dense
// output (benchmark only; Boost is not a dependency of the library). Both produce the same
// outputs: the state and every signal on the 10 ms grid, fed to the same metrics.
// biotrack's vectors use the tight operations of sim/ode_solver.cc. Counters: `err` is the largest
// relative deviation of the output-grid states from a tight-tolerance reference run (CVODES rtol
// 1e-12), `rhs` the right-hand-side calls per run.

#include <benchmark/benchmark.h>

#include <boost/numeric/odeint.hpp>
#include <cmath>

#include "biotrack/config/build.h"
#include "biotrack/config/config_io.h"
#include "biotrack/sim/closed_loop.h"
#include "biotrack/sim/simulator.h"

namespace {

using namespace biotrack;
using State = std::array<double, kLoopStates>;

SimConfig PaperCircle(double rtol, double atol) {
  SimConfig c =
      LoadSimConfig(std::string(BIOTRACK_SOURCE_DIR) + "/configs/paper/circle_bb_bsmc.yaml");
  c.simulation.rtol = rtol;
  c.simulation.atol = atol;
  return c;
}

const OutputRows& Reference() {
  static const OutputRows rows = Simulate(PaperCircle(1e-12, 1e-14)).trajectory.rows;
  return rows;
}

double MaxRelativeError(const OutputRows& rows) {
  const auto& ref = Reference();
  double worst = 0;
  for (size_t k = 0; k < rows.size() && k < ref.size(); ++k)
    for (int c = kColX; c <= kColOmega; ++c)
      worst = std::max(worst, std::abs(rows[k][c] - ref[k][c]) / (1.0 + std::abs(ref[k][c])));
  return worst;
}

// Arg: -log10(rtol) * 2; second arg: atol = rtol * 10^-arg1.
void BM_BiotrackCvodes(benchmark::State& state) {
  const double rtol = std::pow(10.0, -static_cast<double>(state.range(0)) / 2.0);
  const SimConfig c =
      PaperCircle(rtol, rtol * std::pow(10.0, -static_cast<double>(state.range(1))));
  Simulator sim;
  SimulationResult r;
  for (auto _ : state) {
    r = sim.Run(c);
    benchmark::DoNotOptimize(r.metrics.ise.e1);
  }
  state.counters["rhs"] = static_cast<double>(r.solver.rhs_evaluations);
  state.counters["steps"] = static_cast<double>(r.solver.steps);
  state.counters["err"] = MaxRelativeError(r.trajectory.rows);
}
BENCHMARK(BM_BiotrackCvodes)
    ->ArgsProduct({{12, 14, 16, 17, 18, 20}, {0}})
    ->Args({16, 2})  // the config defaults: rtol 1e-8, atol 1e-10
    ->Unit(benchmark::kMicrosecond);

// The plain loop: the same templated RHS, odeint's dopri5 with dense output, integrate_times
// over the output grid, the same signal evaluation and metrics per output.
void BM_OdeintDopri5(benchmark::State& state) {
  namespace odeint = boost::numeric::odeint;
  const double rtol = std::pow(10.0, -static_cast<double>(state.range(0)));
  const SimConfig c = PaperCircle(rtol, rtol * 1e-2);
  const auto reference = BuildReference(c.reference, c.base_dir);
  const Disturbance disturbance = BuildDisturbance(c);
  const LoopModel model{c.robot, StructureFromConfig(c.controller), reference.get(), &disturbance};
  const ControllerGains<double> gains = GainsFromConfig(c.controller);
  std::vector<double> times;
  const long n = std::lround(c.simulation.duration / c.simulation.sample_time);
  for (long k = 0; k <= n; ++k) times.push_back(k * c.simulation.sample_time);
  long rhs_calls = 0;
  OutputRows rows;
  for (auto _ : state) {
    rhs_calls = 0;
    rows.clear();
    LoopSignals<double> sig;
    auto rhs = [&](const State& x, State& dx, double t) {
      ++rhs_calls;
      ContinuousLoopRhs(model, gains, t, x.data(), dx.data(), &sig);
    };
    MetricsAccumulator metrics;
    auto observe = [&](const State& x, double t) {
      State dx;
      ContinuousLoopRhs(model, gains, t, x.data(), dx.data(), &sig);
      OutputRow row{};
      row[kColT] = t;
      for (int i = 0; i < 5; ++i) row[kColX + i] = x[i];
      row[kColE1] = sig.e.e1;
      row[kColE2] = sig.e.e2;
      row[kColE3] = sig.e.e3;
      row[kColE4] = sig.e4;
      row[kColE5] = sig.e5;
      row[kColVr] = sig.kin.v_r;
      row[kColWr] = sig.kin.omega_r;
      row[kColTauL] = sig.tau.left;
      row[kColTauR] = sig.tau.right;
      metrics.Add(row);
      rows.push_back(row);
    };
    State x{};
    auto stepper =
        odeint::make_dense_output(rtol * 1e-2, rtol, odeint::runge_kutta_dopri5<State>());
    odeint::integrate_times(stepper, rhs, x, times.begin(), times.end(), 1e-3, observe);
    benchmark::DoNotOptimize(metrics.metrics().ise.e1);
  }
  state.counters["rhs"] = static_cast<double>(rhs_calls);
  state.counters["err"] = MaxRelativeError(rows);
}
BENCHMARK(BM_OdeintDopri5)->Arg(5)->Arg(6)->Arg(7)->Arg(8)->Arg(10)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
