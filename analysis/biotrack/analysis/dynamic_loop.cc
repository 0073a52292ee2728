#include "biotrack/analysis/dynamic_loop.h"
#include "biotrack/control/shunting.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "biotrack/core/error.h"
#include "biotrack/core/stop.h"
#include "biotrack/sim/internal/ode_solver.h"

namespace biotrack::analysis {

DynamicChannel ChannelOf(DynamicLawType law, const DynamicGains<double>& g, int channel) {
  DynamicChannel c;
  c.law = law;
  c.k = channel == 0 ? g.k4 : g.k5;
  c.neuron = channel == 0 ? g.neuron4 : g.neuron5;
  c.C = channel == 0 ? g.C4 : g.C5;
  c.phi = channel == 0 ? g.phi4 : g.phi5;
  return c;
}

namespace {

struct LoopData {
  DynamicChannel c;
  double delta = 0;
};

void Rates(const LoopData& d, const double* y, double* ydot) {
  if (d.c.law == DynamicLawType::kBioinspiredSmc) {
    ydot[0] = -d.c.k * y[1] - d.delta;
    ydot[1] = ShuntingRate(d.c.neuron, y[1], y[0]);
  } else {
    ydot[0] = -d.c.C * Sat(y[0] / d.c.phi) - d.delta;
    ydot[1] = 0.0;
  }
}

int Rhs(double, const double* y, double* ydot, void* user) {
  Rates(*static_cast<const LoopData*>(user), y, ydot);
  return 0;
}

}  // namespace

DynamicLoopRun RunDynamicLoop(const DynamicChannel& c, double delta, const DynamicLoopOptions& o) {
  LoopData data{c, delta};
  OdeSolver::Options so;
  so.rtol = 1e-10;
  so.atol = 1e-12;
  so.bdf = true;
  so.max_steps = std::max(1L, o.max_steps);
  OdeSolver solver(2, &Rhs, &data, so);
  double y[2] = {o.e0, c.law == DynamicLawType::kBioinspiredSmc ? o.s0 : 0.0};
  solver.Start(0.0, y);
  DynamicLoopRun run;
  const double rate_limit = o.eta * std::max(std::abs(delta), 1e-12);
  int passed = 0;
  double t = 0.01;
  while (true) {
    ThrowIfStopRequested();  // Python's Ctrl-C during verify (core/stop.h)
    const double t_out = std::min(t, o.horizon);
    const OdeSolver::Status st = solver.Advance(t_out, y);
    double ydot[2];
    Rates(data, y, ydot);
    run.t_end = t_out;
    run.e = y[0];
    run.s = y[1];
    run.e_rate = ydot[0];
    run.steps = solver.total_steps();
    if (run.t_exceed < 0 && std::abs(y[0]) > o.report_level) run.t_exceed = t_out;
    if (run.steps >= o.max_steps) {
      run.diverged = true;
      run.step_limit = true;
      return run;
    }
    if (st != OdeSolver::Status::kOk || !std::isfinite(y[0]) || !std::isfinite(y[1]) ||
        std::abs(y[0]) > o.divergence_bound) {
      run.diverged = true;
      return run;
    }
    const bool slow = std::abs(ydot[0]) <= rate_limit && c.k * std::abs(ydot[1]) <= rate_limit;
    passed = slow ? passed + 1 : 0;
    if (passed >= o.window) {
      run.settled = true;
      return run;
    }
    if (t_out >= o.horizon) {
      run.diverged = true;
      return run;
    }
    t *= 1.05;
  }
}

double AnalyticMargin(const DynamicChannel& c, int sign) {
  if (c.law == DynamicLawType::kSmc) return c.C;
  return BsmcMargin(c.k, c.neuron, sign);
}

double ChannelSteadyError(const DynamicChannel& c, double rho, double demand) {
  if (c.law == DynamicLawType::kSmc) {
    const double u = demand / (rho * c.C);
    return std::abs(u) < 1.0 ? c.phi * u : std::numeric_limits<double>::quiet_NaN();
  }
  return ShuntingSteadyInput(c.neuron, demand / (rho * c.k));
}

double ChannelDemandRatio(const DynamicChannel& c, double rho, double demand) {
  if (c.law == DynamicLawType::kSmc) return std::abs(demand) / (rho * c.C);
  return std::abs(demand) / (rho * c.k * (demand >= 0 ? c.neuron.B : c.neuron.D));
}

std::optional<double> PredictedSettledError(const DynamicChannel& c, double delta) {
  const double e = ChannelSteadyError(c, 1.0, -delta);
  if (!std::isfinite(e)) return std::nullopt;
  return std::abs(e);
}

MarginResult NumericalMargin(const DynamicChannel& c, int sign, const MarginSearch& o) {
  BIOTRACK_CHECK(sign == 1 || sign == -1);
  return BisectMargin([&](double delta) { return RunDynamicLoop(c, sign * delta, o.loop); },
                      o.upper_start, ScaledToClosedForm(o, AnalyticMargin(c, sign)));
}

}  // namespace biotrack::analysis
