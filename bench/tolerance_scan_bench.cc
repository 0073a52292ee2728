// Steps, RHS calls and accuracy of the continuous paper circle across CVODES tolerances, to
// choose the defaults by measurement. `err`: largest relative deviation of the output-grid
// states (x, y, theta, v, omega) from a reference run at rtol 1e-12, atol 1e-14.
#include <benchmark/benchmark.h>

#include <cmath>

#include "biotrack/config/config_io.h"
#include "biotrack/sim/simulator.h"

namespace {
using namespace biotrack;

SimConfig Circle(double rtol, double atol) {
  SimConfig c =
      LoadSimConfig(std::string(BIOTRACK_SOURCE_DIR) + "/configs/paper/circle_bb_bsmc.yaml");
  c.simulation.rtol = rtol;
  c.simulation.atol = atol;
  return c;
}

void BM_Tolerance(benchmark::State& state) {
  static const OutputRows ref = Simulate(Circle(1e-12, 1e-14)).trajectory.rows;
  const double rtol = std::pow(10.0, -state.range(0) / 2.0);
  const double atol = rtol * std::pow(10.0, -state.range(1));
  const SimConfig c = Circle(rtol, atol);
  Simulator sim;
  SimulationResult r;
  for (auto _ : state) r = sim.Run(c);
  double err = 0;
  for (size_t k = 0; k < r.trajectory.rows.size(); ++k)
    for (int col = kColX; col <= kColOmega; ++col)
      err = std::max(
          err, std::abs(r.trajectory.rows[k][col] - ref[k][col]) / (1 + std::abs(ref[k][col])));
  state.counters["rtol"] = rtol;
  state.counters["atol"] = atol;
  state.counters["steps"] = r.solver.steps;
  state.counters["rhs"] = r.solver.rhs_evaluations;
  state.counters["err"] = err;
}
BENCHMARK(BM_Tolerance)
    ->ArgsProduct({{12, 13, 14, 15, 16, 17, 18}, {0, 2}})
    ->Unit(benchmark::kMicrosecond);
}  // namespace
BENCHMARK_MAIN();
