#include "biotrack/analysis/deployed.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Eigenvalues>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/model/robot.h"
#include "biotrack/sim/internal/ode_solver.h"
#include "biotrack/sim/simulator.h"

namespace biotrack::analysis {

DeployedLoop DeployedLoopOf(const SimConfig& config) {
  DeployedLoop d;
  const DynamicGains<double> g = GainsFromConfig(config.controller).dynamic;
  for (int c = 0; c < 2; ++c) d.channel[c] = ChannelOf(config.controller.dynamic.law, g, c);
  d.controller = config.robot;
  d.plant = ResolvedPlant(config).body;
  return d;
}

std::array<double, 2> GainRatios(const DeployedLoop& d) {
  const RobotParams& r = d.controller;
  const RobotParams& p = d.plant;
  return {
      (r.mass * r.wheel_radius) / (p.mass * p.wheel_radius),
      (p.half_track * r.inertia * r.wheel_radius) / (r.half_track * p.inertia * p.wheel_radius)};
}

std::array<double, 2> ResidualFriction(const DeployedLoop& d) {
  const std::array<double, 2> rho = GainRatios(d);
  return {d.plant.viscous_friction[0] - rho[0] * d.controller.viscous_friction[0],
          d.plant.viscous_friction[1] - rho[1] * d.controller.viscous_friction[1]};
}

std::array<double, 2> ResidualBias(const DeployedLoop& d) {
  const std::array<double, 2> rho = GainRatios(d);
  return {d.plant.accel_bias[0] - rho[0] * d.controller.accel_bias[0],
          d.plant.accel_bias[1] - rho[1] * d.controller.accel_bias[1]};
}

double AppliedLimit(const DeployedLoop& d) {
  return std::min(d.controller.torque_limit, d.plant.torque_limit);
}

std::array<double, 2> TorqueAuthority(const DeployedLoop& d) {
  const double tau = AppliedLimit(d);
  if (!std::isfinite(tau)) return {kInf, kInf};
  const RobotParams& p = d.plant;
  return {2.0 * tau / (p.mass * p.wheel_radius),
          2.0 * p.half_track * tau / (p.wheel_radius * p.inertia)};
}

double DeployedAnalyticMargin(const DeployedLoop& d, int channel, int sign) {
  return std::min(
      GainRatios(d)[static_cast<size_t>(channel)] * AnalyticMargin(d.channel[channel], sign),
      TorqueAuthority(d)[static_cast<size_t>(channel)]);
}

namespace {

// The plant's accelerations for the law's demand in state (e4, s4, e5, s5).
BodyAccel<double> PlantResponse(const DeployedLoop& d, const double* y) {
  double a[2];
  for (int c = 0; c < 2; ++c) {
    const DynamicChannel& ch = d.channel[c];
    const double e = y[2 * c], s = y[2 * c + 1];
    a[c] = ch.law == DynamicLawType::kBioinspiredSmc ? ch.k * s : ch.C * Sat(e / ch.phi);
  }
  const WheelTorques<double> tau =
      SaturateTorques(d.controller, AllocateTorques(d.controller, a[0], a[1]));
  return TorqueToAccel(d.plant, SaturateTorques(d.plant, tau));
}

struct CoupledData {
  const DeployedLoop* d;
  std::array<double, 2> delta;
};

void CoupledRates(const CoupledData& cd, const double* y, double* ydot) {
  const BodyAccel<double> a = PlantResponse(*cd.d, y);
  ydot[0] = -a.v - cd.delta[0];
  ydot[2] = -a.omega - cd.delta[1];
  for (int c = 0; c < 2; ++c) {
    const DynamicChannel& ch = cd.d->channel[c];
    ydot[2 * c + 1] = ch.law == DynamicLawType::kBioinspiredSmc
                          ? ShuntingRate(ch.neuron, y[2 * c + 1], y[2 * c])
                          : 0.0;
  }
}

int CoupledRhs(double, const double* y, double* ydot, void* user) {
  CoupledRates(*static_cast<const CoupledData*>(user), y, ydot);
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(ydot[i])) return 1;
  return 0;
}

}  // namespace

std::vector<std::array<double, 2>> BoundCorners(double dv, double dw) {
  std::vector<std::array<double, 2>> corners;
  for (const double sv : {1.0, -1.0})
    for (const double sw : {1.0, -1.0}) {
      const std::array<double, 2> c{dv > 0 ? sv * dv : 0.0, dw > 0 ? sw * dw : 0.0};
      if (std::find(corners.begin(), corners.end(), c) == corners.end()) corners.push_back(c);
    }
  return corners;
}

std::string CornerName(const std::array<double, 2>& delta) {
  auto sign = [](double x, const char* name) {
    return x == 0 ? std::string("0") : std::string(x > 0 ? "+" : "-") + name;
  };
  return "(" + sign(delta[0], "delta_v") + ", " + sign(delta[1], "delta_omega") + ")";
}

DynamicLoopRun RunDeployedLoop(const DeployedLoop& d, const std::array<double, 2>& delta,
                               const DynamicLoopOptions& o) {
  CoupledData data{&d, delta};
  OdeSolver::Options so;
  so.rtol = 1e-10;
  so.atol = 1e-12;
  so.bdf = true;
  so.max_steps = std::max(1L, o.max_steps);  // the run's step budget (DynamicLoopOptions)
  OdeSolver solver(4, &CoupledRhs, &data, so);
  double y[4] = {0, 0, 0, 0};
  solver.Start(0.0, y);
  DynamicLoopRun run;
  const double rate_limit = o.eta * std::max({std::abs(delta[0]), std::abs(delta[1]), 1e-12});
  int passed = 0;
  double t = 0.01;
  // The geometric grid reaches the horizon in log(horizon / 0.01) / log(1.05) outputs (~430 for
  // 1e7 s): the work of a run is bounded whatever the gains.
  while (true) {
    const double t_out = std::min(t, o.horizon);
    const OdeSolver::Status st = solver.Advance(t_out, y);
    double ydot[4];
    CoupledRates(data, y, ydot);
    const int main = std::abs(delta[1]) > std::abs(delta[0]) ? 2 : 0;
    run.t_end = t_out;
    run.e = y[main];
    run.s = y[main + 1];
    run.e_rate = ydot[main];
    run.steps = solver.total_steps();
    const double emax = std::max(std::abs(y[0]), std::abs(y[2]));
    if (run.t_exceed < 0 && emax > o.report_level) run.t_exceed = t_out;
    if (run.steps >= o.max_steps) {
      run.diverged = true;
      run.step_limit = true;
      return run;
    }
    bool finite = true;
    for (double v : y) finite = finite && std::isfinite(v);
    if (st != OdeSolver::Status::kOk || !finite || emax > o.divergence_bound) {
      run.diverged = true;
      return run;
    }
    bool slow = true;
    for (int c = 0; c < 2; ++c)
      slow = slow && std::abs(ydot[2 * c]) <= rate_limit &&
             d.channel[c].k * std::abs(ydot[2 * c + 1]) <= rate_limit;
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

MarginResult DeployedNumericalMargin(const DeployedLoop& d, int channel, int sign,
                                     const MarginSearch& o) {
  BIOTRACK_CHECK(sign == 1 || sign == -1);
  // Start the bracket at the closed form's scale so that the search needs few runs; at most
  // log2(upper_cap / start) doublings and log2(1 / relative_tolerance) halvings (~60 runs).
  const double guess = DeployedAnalyticMargin(d, channel, sign);
  double start = std::isfinite(guess) && guess > 0 ? 1.25 * guess : o.upper_start;
  const MarginSearch search = ScaledToClosedForm(o, guess);
  start = std::min(std::max(start, 1e-9), search.upper_cap);
  return BisectMargin(
      [&](double delta) {
        std::array<double, 2> dl{0.0, 0.0};
        dl[static_cast<size_t>(channel)] = sign * delta;
        return RunDeployedLoop(d, dl, o.loop);
      },
      start, search);
}

double CornerTorqueShare(const DeployedLoop& d, const std::array<double, 2>& delta) {
  // Equilibrium: the plant's accelerations cancel the disturbance, a = -delta.
  const double limit = AppliedLimit(d);
  if (!std::isfinite(limit)) return 0.0;
  const RobotParams& p = d.plant;
  const double cv = 0.5 * p.mass * p.wheel_radius;
  const double cw = 0.5 * p.inertia * p.wheel_radius / p.half_track;
  const double tl = -cv * delta[0] + cw * delta[1];
  const double tr = -cv * delta[0] - cw * delta[1];
  return std::max(std::abs(tl), std::abs(tr)) / limit;
}

std::vector<CornerCheck> CheckCorners(const DeployedLoop& d, double dv, double dw,
                                      const DynamicLoopOptions& o) {
  std::vector<CornerCheck> out;
  const std::array<double, 2> rho = GainRatios(d);
  for (const std::array<double, 2>& corner : BoundCorners(dv, dw)) {
    CornerCheck c;
    c.name = CornerName(corner);
    c.delta = corner;
    c.torque_share = CornerTorqueShare(d, c.delta);
    bool channels = true;
    for (int ch = 0; ch < 2; ++ch) {
      const double x = c.delta[static_cast<size_t>(ch)];
      if (x == 0.0) continue;
      channels = channels && std::abs(x) < rho[static_cast<size_t>(ch)] *
                                               AnalyticMargin(d.channel[ch], x > 0 ? 1 : -1);
    }
    c.predicted = channels && c.torque_share < 1.0;
    c.run = RunDeployedLoop(d, c.delta, o);
    c.holds = c.run.settled;
    out.push_back(c);
  }
  return out;
}

namespace {

// The linearised held-torque map of one channel at e = s = 0 (the worse slope c = max(B, D)).
Eigen::Matrix2d HeldLoopMap(const DeployedLoop& d, int channel, double h) {
  const DynamicChannel& ch = d.channel[channel];
  const double rho = GainRatios(d)[static_cast<size_t>(channel)];
  Eigen::Matrix2d m;
  if (ch.law == DynamicLawType::kBioinspiredSmc) {
    const double A = ch.neuron.A, c = std::max(ch.neuron.B, ch.neuron.D);
    const double alpha = std::exp(-A * h);
    m << 1.0, -h * rho * ch.k, (c / A) * (1.0 - alpha), alpha;
  } else {
    m << 1.0 - h * rho * ch.C / ch.phi, 0.0, 0.0, 0.0;
  }
  return m;
}

}  // namespace

double HeldLoopSpectralRadius(const DeployedLoop& d, int channel, double h) {
  const Eigen::Matrix2d m = HeldLoopMap(d, channel, h);
  const Eigen::Vector2cd ev = m.eigenvalues();
  return std::max(std::abs(ev[0]), std::abs(ev[1]));
}

void SampledDeployedStep(const DeployedLoop& d, const std::array<double, 2>& delta, double h,
                         double y[4]) {
  const BodyAccel<double> a = PlantResponse(d, y);
  const double e4 = y[0], e5 = y[2];
  y[0] = e4 - h * (a.v + delta[0]);
  y[2] = e5 - h * (a.omega + delta[1]);
  for (int c = 0; c < 2; ++c) {
    const DynamicChannel& ch = d.channel[c];
    if (ch.law == DynamicLawType::kBioinspiredSmc)
      y[2 * c + 1] = ShuntingHoldUpdate(ch.neuron, y[2 * c + 1], c == 0 ? e4 : e5, h);
  }
}

double MaxDynamicPeriodClosedForm(const DeployedLoop& d, int channel) {
  const DynamicChannel& ch = d.channel[channel];
  const double rho = GainRatios(d)[static_cast<size_t>(channel)];
  return ch.law == DynamicLawType::kBioinspiredSmc
             ? ch.neuron.A / (rho * ch.k * std::max(ch.neuron.B, ch.neuron.D))
             : 2.0 * ch.phi / (rho * ch.C);
}

PeriodLimit MaxDynamicPeriod(const DeployedLoop& d, int channel, double period) {
  PeriodLimit p;
  p.linear = MaxDynamicPeriodClosedForm(d, channel);
  p.period = period;
  p.radius_at = HeldLoopSpectralRadius(d, channel, period);
  // Confirmation on the nonlinear map (saturation included) from a small error, so that it
  // starts in the linear regime: it must shrink at 0.9x and grow at 1.1x. Enough steps for the
  // linear map to change the error by e^8 either way, at most 2e6 (bounded work).
  const double r_lo = HeldLoopSpectralRadius(d, channel, 0.9 * p.linear);
  const double r_hi = HeldLoopSpectralRadius(d, channel, 1.1 * p.linear);
  const double rate = std::min(std::abs(std::log(std::max(r_lo, 1e-300))),
                               std::abs(std::log(std::max(r_hi, 1e-300))));
  const long steps =
      static_cast<long>(std::min(2e6, std::max(100.0, std::ceil(8.0 / std::max(rate, 1e-12)))));
  const double e0 = 1e-6;
  auto ratio = [&](double h) {
    double y[4] = {0, 0, 0, 0};
    y[2 * channel] = e0;
    double tail = 0.0;
    for (long k = 0; k < steps; ++k) {
      SampledDeployedStep(d, {0.0, 0.0}, h, y);
      if (!std::isfinite(y[2 * channel])) return kInf;
      if (k >= steps - steps / 10 - 1) tail = std::max(tail, std::abs(y[2 * channel]));
    }
    return tail / e0;
  };
  p.ratio_below = ratio(0.9 * p.linear);
  p.ratio_above = ratio(1.1 * p.linear);
  p.confirmed = p.ratio_below < 1e-2 && p.ratio_above > 10.0;
  return p;
}

namespace {

// Worst position error over the last quarter of a sampled run at period h; +inf on a failure.
double SampledTrackingError(Simulator* sim, const SimConfig& base, double h) {
  SimConfig c = base;
  const double periods = std::ceil(base.simulation.duration / h - 1e-9);
  c.simulation.sample_time = h;
  c.simulation.duration = periods * h;
  return LastQuarterPositionError(sim, c);
}

}  // namespace

double LastQuarterPositionError(Simulator* sim, const SimConfig& config, SimulationResult* result) {
  const double t_from = kTrackingFrom * config.simulation.duration;
  double worst = 0;
  bool rows = false;
  RunOptions ro = NoTrajectory();
  ro.on_row = [&](const OutputRow& row) {
    rows = true;
    if (row[kColT] >= t_from)
      worst = std::max(worst, std::hypot(row[kColXd] - row[kColX], row[kColYd] - row[kColY]));
  };
  SimulationResult r = sim->Run(config, ro);
  const bool ok = r.ok() && rows && std::isfinite(worst);
  if (result) *result = std::move(r);
  return ok ? worst : kInf;
}

TrackingPeriod MaxTrackingPeriod(const SimConfig& config, double tolerance, double rel,
                                 double upper_hint) {
  SimConfig clean = config;
  clean.simulation.mode = SimulationConfig::Mode::kSampled;
  clean.estimation = EstimationConfig{};
  clean.faults.clear();
  clean.disturbance = DisturbanceParams{};
  Simulator sim;
  TrackingPeriod tp;
  auto ok = [&](double h) {
    ++tp.runs;
    return SampledTrackingError(&sim, clean, h) <= tolerance;
  };
  // At least 8 periods in the last quarter of the run (32 in all) so that the criterion means
  // something; the dynamic loops' limit caps the search too (beyond it nothing settles).
  const double cap =
      std::min(config.simulation.duration / 32.0,
               std::isfinite(upper_hint) && upper_hint > 0 ? 2.0 * upper_hint : kInf);
  // No trial below 1/64 of the config's period (a run's work and rows grow as 1/h): gains whose
  // dynamic limit is far below it (A = 1e-9) must not make the first trial 1e10 periods long.
  const double h_min = config.simulation.sample_time / 64.0;
  double h0 = std::max(std::min(config.simulation.sample_time, cap), h_min);
  double lo = 0.0, hi = h0;
  if (ok(h0)) {
    lo = h0;
    hi = std::min(2.0 * h0, cap);
    while (lo < cap && ok(hi)) {
      lo = hi;
      if (hi >= cap) break;
      hi = std::min(2.0 * hi, cap);
    }
    if (lo >= cap) {
      tp.bounded = false;
      tp.max_period = lo;
      tp.failed_at = kInf;
      return tp;
    }
  } else {
    // Halve down to 1/64 of the config's period (runs grow as 1/h: bounded).
    for (int i = 0; i < 6; ++i) {
      const double probe = 0.5 * hi;
      if (probe < h_min) break;
      if (ok(probe)) {
        lo = probe;
        break;
      }
      hi = probe;
    }
    if (lo == 0.0) {
      tp.max_period = 0.0;
      tp.failed_at = hi;
      return tp;
    }
  }
  for (int i = 0; i < 40 && hi - lo > rel * lo; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  tp.max_period = lo;
  tp.failed_at = hi;
  return tp;
}

MismatchDisturbance EquivalentDisturbance(const SimConfig& config) {
  MismatchDisturbance md;
  SimConfig c = config;
  c.simulation.mode = SimulationConfig::Mode::kContinuous;
  c.estimation = EstimationConfig{};
  c.faults.clear();
  c.disturbance = DisturbanceParams{};
  const SimulationResult r = Simulate(c);
  md.ok = r.ok();
  const DeployedLoop d = DeployedLoopOf(config);
  const std::array<double, 2> rho = GainRatios(d);
  const std::array<double, 2> b = ResidualFriction(d), bias = ResidualBias(d);
  const auto& rows = r.trajectory.rows;
  // x_r' by central differences of the output grid (second order; the ends one-sided).
  for (size_t k = 0; k < rows.size(); ++k) {
    const size_t a = k == 0 ? 0 : k - 1, z = k + 1 < rows.size() ? k + 1 : k;
    if (a == z) break;
    const double dt = rows[z][kColT] - rows[a][kColT];
    for (int ch = 0; ch < 2; ++ch) {
      const int col = ch == 0 ? kColVr : kColWr;
      const double rate = (rows[z][col] - rows[a][col]) / dt;
      const double ref = (1.0 - rho[static_cast<size_t>(ch)]) * rate;
      const size_t i = static_cast<size_t>(ch);
      const double fr = b[i] * rows[k][ch == 0 ? kColV : kColOmega] - bias[i];
      md.reference[i] = std::max(md.reference[i], std::abs(ref));
      md.friction[i] = std::max(md.friction[i], std::abs(fr));
      md.total[i] = std::max(md.total[i], std::abs(ref + fr));
    }
  }
  return md;
}

}  // namespace biotrack::analysis
