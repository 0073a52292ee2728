#include "biotrack/analysis/lyapunov.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <nlopt.hpp>

#include "biotrack/config/build.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/core/random.h"
#include "biotrack/sim/internal/ode_solver.h"
#include "biotrack/sim/simulator.h"

namespace biotrack::analysis {

double VdotValue::tolerance() const {
  return kRoundoffFactor * std::numeric_limits<double>::epsilon() * scale;
}

namespace {

double NeuronScale(const NeuronGains<double>& n, double s, double u) {
  // |elementary products| of s * ShuntingRate(n, s, u): A s^2, bound s u, s^2 u.
  return std::abs(s) * (n.A * std::abs(s) + (std::max(n.B, n.D) + std::abs(s)) * std::abs(u));
}

// Everything V1-dot needs, built once per check (the reference is immutable).
struct KinematicContext {
  std::unique_ptr<Reference> reference;
  ControllerStructure structure;
  ControllerGains<double> gains;
  KinematicLoopOptions options;
  std::vector<double> breakpoints;

  KinematicContext(const SimConfig& config, const KinematicLoopOptions& o)
      : reference(BuildReference(config.reference, config.base_dir, config.simulation.duration)),
        structure(StructureFromConfig(config.controller)),
        gains(GainsFromConfig(config.controller)),
        options(o) {
    structure.ramp_time_constant = o.ramp_time_constant;
    structure.neuron2_input = o.neuron2_input;
    breakpoints = reference->Breakpoints(o.duration);
  }

  struct Law {
    DesiredMotion d;
    ControllerSpeed speed;
    KinematicOutput<double> out;
  };
  Law Evaluate(double t, const TrackingErrors<double>& e, double s1, double s2) const {
    Law l;
    l.d = ComputeDesiredMotion(reference->Evaluate(t));
    l.speed = RampedSpeed(l.d, t, structure.ramp_time_constant);
    KinematicInput<double> ki;
    ki.e = e;  // e_dot stays zero: it enters only v_r', omega_r', which V1 does not use
    ki.speed = l.speed;
    ki.omega_d = l.d.omega;
    ki.omega_d_dot = l.d.omega_dot;
    ki.s1 = s1;
    ki.s2 = s2;
    l.out = EvaluateKinematicLaw(structure, gains.kinematic, ki);
    return l;
  }

  VdotValue Vdot(double t, const std::array<double, 3>& ea, double s1, double s2, double* V) const {
    const TrackingErrors<double> e{ea[0], ea[1], ea[2]};
    const Law l = Evaluate(t, e, s1, s2);
    const KinematicGains<double>& g = gains.kinematic;
    const bool bio = structure.kinematic == KinematicLawType::kBioinspired;
    // The true error rates (docs/theory.md 2.3) with v = v_r, omega = omega_r and the true v_d.
    const TrackingErrors<double> ed = TrackingErrorRates(l.d, e, l.out.v_r, l.out.omega_r);
    const double along = bio ? s1 : e.e1, heading = bio ? s2 : e.e3;
    const double vr_scale = std::abs(g.k1 * along) + std::abs(l.speed.v);
    const double wr_scale =
        std::abs(l.d.omega) + std::abs(g.k2 * heading) + std::abs(g.k3 * l.speed.v * e.e2);
    VdotValue r;
    r.vdot = e.e1 * ed.e1 + e.e2 * ed.e2 + e.e3 * ed.e3 / g.k3;
    r.scale = std::abs(e.e1) * (wr_scale * std::abs(e.e2) + vr_scale + std::abs(l.d.v)) +
              std::abs(e.e2) * (wr_scale * std::abs(e.e1) + std::abs(l.d.v)) +
              std::abs(e.e3) * (std::abs(l.d.omega) + wr_scale) / g.k3;
    double v = 0.5 * e.e1 * e.e1 + 0.5 * e.e2 * e.e2 + 0.5 * e.e3 * e.e3 / g.k3;
    if (bio) {
      const double w1 = g.k1 / g.neuron1.B, w2 = g.k2 / (g.k3 * g.neuron2.B);
      const double u2 = structure.neuron2_input == Neuron2Input::kE3 ? e.e3 : e.e2;
      r.vdot += w1 * s1 * l.out.s1_dot + w2 * s2 * l.out.s2_dot;
      r.scale += w1 * NeuronScale(g.neuron1, s1, e.e1) + w2 * NeuronScale(g.neuron2, s2, u2);
      v += 0.5 * w1 * s1 * s1 + 0.5 * w2 * s2 * s2;
    }
    if (V) *V = v;
    return r;
  }

  static int Rhs(double t, const double* y, double* ydot, void* user) {
    const auto* c = static_cast<const KinematicContext*>(user);
    const DesiredMotion d = ComputeDesiredMotion(c->reference->Evaluate(t));
    const TrackingErrors<double> e = ComputeTrackingErrors(d, y[0], y[1], y[2]);
    const Law l = c->Evaluate(t, e, y[3], y[4]);
    ydot[0] = l.out.v_r * std::cos(y[2]);
    ydot[1] = l.out.v_r * std::sin(y[2]);
    ydot[2] = l.out.omega_r;
    ydot[3] = l.out.s1_dot;
    ydot[4] = l.out.s2_dot;
    return 0;
  }
};

struct DynamicContext {
  DynamicLawType law;
  DynamicGains<double> g;
  DynamicFunction f;

  VdotValue Vdot(const std::array<double, 4>& x, double* V) const {
    // x = (e4, e5, s4, s5)
    VdotValue r;
    double v = 0;
    for (int c = 0; c < 2; ++c) {
      const double e = x[c], s = x[2 + c];
      const double k = c == 0 ? g.k4 : g.k5;
      const NeuronGains<double>& n = c == 0 ? g.neuron4 : g.neuron5;
      if (law == DynamicLawType::kSmc) {
        const double C = c == 0 ? g.C4 : g.C5, phi = c == 0 ? g.phi4 : g.phi5;
        const double term = -e * C * Sat(e / phi);
        r.vdot += term;
        r.scale += std::abs(term);
        v += 0.5 * e * e;
        continue;
      }
      if (f == DynamicFunction::kV2 && n.B != n.D) {
        // B != D: V2 = P(e) + Q(s) with P' = e/D (e >= 0), e/B (e < 0) and
        // Q' = k s / ((B - s)(D + s)); see lyapunov.h.
        const double pe = e / (e >= 0 ? n.D : n.B);
        const double qs = k * s / ((n.B - s) * (n.D + s));
        r.vdot += pe * (-k * s) + qs * ShuntingRate(n, s, e);
        r.scale += std::abs(pe * k * s) + k / ((n.B - s) * (n.D + s)) * NeuronScale(n, s, e);
        v += 0.5 * pe * e -
             k * (n.B * std::log1p(-s / n.B) + n.D * std::log1p(s / n.D)) / (n.B + n.D);
        continue;
      }
      const double we = f == DynamicFunction::kV2Paper ? 1.0 / n.B : 1.0;
      const double ws = k / n.B;
      r.vdot += we * e * (-k * s) + ws * s * ShuntingRate(n, s, e);
      r.scale += we * std::abs(k * e * s) + ws * NeuronScale(n, s, e);
      v += 0.5 * we * e * e + 0.5 * ws * s * s;
    }
    if (V) *V = v;
    return r;
  }

  static int Rhs(double, const double* y, double* ydot, void* user) {
    // y = (e4, e5, s4, s5), undisturbed: e' = -k s (BSMC) or -C sat(e/phi) (SMC).
    const auto* c = static_cast<const DynamicContext*>(user);
    for (int i = 0; i < 2; ++i) {
      const double k = i == 0 ? c->g.k4 : c->g.k5;
      const NeuronGains<double>& n = i == 0 ? c->g.neuron4 : c->g.neuron5;
      if (c->law == DynamicLawType::kSmc) {
        const double C = i == 0 ? c->g.C4 : c->g.C5, phi = i == 0 ? c->g.phi4 : c->g.phi5;
        ydot[i] = -C * Sat(y[i] / phi);
        ydot[2 + i] = 0.0;
      } else {
        ydot[i] = -k * y[2 + i];
        ydot[2 + i] = ShuntingRate(n, y[2 + i], y[i]);
      }
    }
    return 0;
  }
};

// Keeps the worst point and the counts while points stream in.
struct Tally {
  LyapunovCheck* check;
  double worst_excess = -kInf;  // vdot - tolerance of the worst point
  void Add(const VdotValue& v, long* bucket, const std::function<LyapunovPoint()>& point) {
    ++check->evaluated;
    if (v.violates()) {
      ++check->violations;
      ++*bucket;
    }
    check->max_vdot = std::max(check->max_vdot, v.vdot);
    const double excess = v.vdot - v.tolerance();
    if (excess > worst_excess) {
      worst_excess = excess;
      check->worst = point();
    }
  }
};

// Maximises objective(x) - tolerance over a box with BOBYQA from each start; returns the best
// point and its value. The objective never throws (plain arithmetic on doubles).
struct NloptBest {
  std::vector<double> x;
  VdotValue value;
  bool found = false;
};
NloptBest MaximiseVdot(const std::function<VdotValue(const std::vector<double>&)>& vdot,
                       const std::vector<double>& lower, const std::vector<double>& upper,
                       const std::vector<std::vector<double>>& starts, int evaluations) {
  NloptBest best;
  double best_excess = -kInf;
  using Fn = std::function<VdotValue(const std::vector<double>&)>;
  auto objective = [](unsigned n, const double* x, double*, void* data) -> double {
    try {
      const std::vector<double> xv(x, x + n);
      const VdotValue v = (*static_cast<const Fn*>(data))(xv);
      const double excess = v.vdot - v.tolerance();
      return std::isfinite(excess) ? excess : -1e300;
    } catch (...) {
      return -1e300;
    }
  };
  for (const auto& start : starts) {
    nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(lower.size()));
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_max_objective(objective, const_cast<Fn*>(&vdot));
    opt.set_maxeval(evaluations);
    opt.set_xtol_rel(1e-12);
    std::vector<double> x = start;
    for (size_t i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], lower[i], upper[i]);
    double value = -kInf;
    try {
      opt.optimize(x, value);
    } catch (const std::exception&) {
      // roundoff_limited / forced_stop leave x at the best point found.
    }
    const VdotValue v = vdot(x);
    const double excess = v.vdot - v.tolerance();
    if (!best.found || excess > best_excess) {
      best.found = true;
      best_excess = excess;
      best.x = x;
      best.value = v;
    }
  }
  return best;
}

// The worst `n` of a candidate list (by vdot - tolerance).
template <typename P>
std::vector<std::vector<double>> WorstStarts(std::vector<std::pair<double, P>> c, int n) {
  std::sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::vector<double>> out;
  for (int i = 0; i < n && i < static_cast<int>(c.size()); ++i) out.push_back(c[i].second);
  return out;
}

LyapunovPoint KinematicPoint(double t, const std::array<double, 3>& e, double s1, double s2,
                             bool bio, const std::string& source) {
  LyapunovPoint p;
  p.valid = true;
  p.t = t;
  p.state = {{"e1", e[0]}, {"e2", e[1]}, {"e3", e[2]}};
  if (bio) {
    p.state.push_back({"s1", s1});
    p.state.push_back({"s2", s2});
  }
  p.source = source;
  return p;
}

LyapunovPoint DynamicPoint(double t, const std::array<double, 4>& x, bool bio,
                           const std::string& source) {
  LyapunovPoint p;
  p.valid = true;
  p.t = t;
  p.state = {{"e4", x[0]}, {"e5", x[1]}};
  if (bio) {
    p.state.push_back({"s4", x[2]});
    p.state.push_back({"s5", x[3]});
  }
  p.source = source;
  return p;
}

}  // namespace

VdotValue KinematicVdot(const SimConfig& config, const KinematicLoopOptions& o, double t,
                        const std::array<double, 3>& e, double s1, double s2, double* V) {
  const KinematicContext c(config, o);
  return c.Vdot(t, e, s1, s2, V);
}

VdotValue DynamicVdot(const SimConfig& config, DynamicFunction f,
                      const std::array<double, 4>& state, double* V) {
  const DynamicContext c{config.controller.dynamic.law, GainsFromConfig(config.controller).dynamic,
                         f};
  return c.Vdot(state, V);
}

std::vector<KinematicSample> SimulateKinematicLoop(const SimConfig& config,
                                                   const KinematicLoopOptions& o) {
  const KinematicContext c(config, o);
  OdeSolver::Options so;
  so.rtol = 1e-10;
  so.atol = 1e-12;
  OdeSolver solver(5, &KinematicContext::Rhs, const_cast<KinematicContext*>(&c), so);
  std::array<double, 5> y{config.initial_state.x, config.initial_state.y,
                          config.initial_state.theta, 0.0, 0.0};
  std::vector<KinematicSample> out;
  const long n = static_cast<long>(std::floor(o.duration / o.sample_time + 1e-9));
  out.reserve(static_cast<size_t>(n + 1));
  // Every segment gets its own stop time (the next breakpoint, or the end): CVodeReInit in
  // SUNDIALS 6.4 keeps an earlier stop time, so it is always set anew after Start.
  size_t next_bp = 0;
  auto stop_after = [&](double t) {
    while (next_bp < c.breakpoints.size() && c.breakpoints[next_bp] <= t) ++next_bp;
    return next_bp < c.breakpoints.size() ? c.breakpoints[next_bp] : o.duration + o.sample_time;
  };
  solver.Start(0.0, y.data());
  double stop = stop_after(0.0);
  solver.SetStopTime(stop);
  auto record = [&](double t) {
    KinematicSample s;
    s.t = t;
    s.state = y;
    const DesiredMotion d = ComputeDesiredMotion(c.reference->Evaluate(t));
    const TrackingErrors<double> e = ComputeTrackingErrors(d, y[0], y[1], y[2]);
    s.e = {e.e1, e.e2, e.e3};
    s.vdot = c.Vdot(t, s.e, y[3], y[4], &s.V);
    out.push_back(s);
  };
  record(0.0);
  double t_y = 0.0;  // the time y belongs to
  for (long k = 1; k <= n; ++k) {
    const double t_out = k * o.sample_time;
    while (stop <= t_out && stop <= o.duration) {
      if (solver.Advance(stop, y.data()) != OdeSolver::Status::kOk)
        throw NumericalError("kinematic loop: CVODES failed: " + solver.last_error());
      t_y = stop;
      solver.Start(stop, y.data());
      stop = stop_after(stop);
      solver.SetStopTime(stop);
    }
    if (t_out > t_y) {
      t_y = t_out;
      if (solver.Advance(t_out, y.data()) != OdeSolver::Status::kOk)
        throw NumericalError("kinematic loop: CVODES failed: " + solver.last_error());
    }
    record(t_out);
  }
  return out;
}

LyapunovCheck CheckV1(const SimConfig& config, const KinematicLoopOptions& o,
                      const LyapunovOptions& lo) {
  LyapunovCheck check;
  check.id = "V1";
  const KinematicContext c(config, o);
  const bool bio = c.structure.kinematic == KinematicLawType::kBioinspired;
  const KinematicGains<double>& g = c.gains.kinematic;
  check.function = bio ? "e1^2/2 + e2^2/2 + e3^2/(2 k3) + k1 s1^2/(2 B1) + k2 s2^2/(2 k3 B2)"
                       : "e1^2/2 + e2^2/2 + e3^2/(2 k3) (CB, docs/theory.md 4.1)";
  check.note = "v = v_r, omega = omega_r; ramp time constant " +
               FormatNumber(o.ramp_time_constant) + " s; neuron 2 input " +
               (o.neuron2_input == Neuron2Input::kE3 ? "e3" : "e2");
  // With B != D no quadratic weighting of s1 cancels the -k1 s1 e1 cross term for both signs of
  // e1 (the neuron's gain is B - s for e > 0 and D + s for e < 0), so V1 is not a Lyapunov
  // function there: it is evaluated and reported, but it cannot fail a verdict.
  const bool unequal_bounds = bio && (g.neuron1.B != g.neuron1.D || g.neuron2.B != g.neuron2.D);
  if (unequal_bounds)
    check.note +=
        "; B1 != D1 or B2 != D2: outside the assumptions of docs/theory.md 4.2, where V1 is not a "
        "Lyapunov function (evaluated, not in the verdict)";
  Tally tally{&check};
  std::vector<std::pair<double, std::vector<double>>> candidates;
  for (const KinematicSample& s : SimulateKinematicLoop(config, o)) {
    tally.Add(s.vdot, &check.trajectory_violations,
              [&] { return KinematicPoint(s.t, s.e, s.state[3], s.state[4], bio, "trajectory"); });
    candidates.push_back(
        {s.vdot.vdot - s.vdot.tolerance(), {s.t, s.e[0], s.e[1], s.e[2], s.state[3], s.state[4]}});
  }
  const std::vector<double> lower{
      0.0, -lo.error_box, -lo.error_box, -kPi, bio ? -g.neuron1.D : 0.0, bio ? -g.neuron2.D : 0.0};
  const std::vector<double> upper{o.duration,
                                  lo.error_box,
                                  lo.error_box,
                                  kPi,
                                  bio ? g.neuron1.B : 0.0,
                                  bio ? g.neuron2.B : 0.0};
  SplitMix64 rng(DeriveSeed(lo.seed, 101));
  for (int i = 0; i < lo.samples; ++i) {
    std::vector<double> x(6);
    for (int j = 0; j < 6; ++j) x[j] = lower[j] + (upper[j] - lower[j]) * rng.Uniform();
    const std::array<double, 3> e{x[1], x[2], x[3]};
    const VdotValue v = c.Vdot(x[0], e, x[4], x[5], nullptr);
    tally.Add(v, &check.sample_violations,
              [&] { return KinematicPoint(x[0], e, x[4], x[5], bio, "sample"); });
    candidates.push_back({v.vdot - v.tolerance(), x});
  }
  // BOBYQA needs a non-empty interval per variable: pin CB's unused neuron states.
  std::vector<double> ub = upper;
  if (!bio) ub[4] = ub[5] = 1e-300;
  const NloptBest best = MaximiseVdot(
      [&](const std::vector<double>& x) {
        return c.Vdot(x[0], {x[1], x[2], x[3]}, bio ? x[4] : 0.0, bio ? x[5] : 0.0, nullptr);
      },
      lower, ub, WorstStarts(candidates, lo.nlopt_starts), lo.nlopt_evaluations);
  if (best.found) {
    check.nlopt_max_vdot = best.value.vdot;
    check.nlopt_violation = best.value.violates();
    const std::array<double, 3> e{best.x[1], best.x[2], best.x[3]};
    if (best.value.vdot - best.value.tolerance() > tally.worst_excess)
      check.worst =
          KinematicPoint(best.x[0], e, bio ? best.x[4] : 0.0, bio ? best.x[5] : 0.0, bio, "nlopt");
    check.max_vdot = std::max(check.max_vdot, best.value.vdot);
  }
  if (unequal_bounds) check.applicable = false;
  return check;
}

LyapunovCheck CheckV2(const SimConfig& config, DynamicFunction f, const LyapunovOptions& lo) {
  LyapunovCheck check;
  check.id = f == DynamicFunction::kV2Paper ? "V2_paper" : "V2";
  const DynamicContext c{config.controller.dynamic.law, GainsFromConfig(config.controller).dynamic,
                         f};
  const bool bio = c.law == DynamicLawType::kBioinspiredSmc;
  if (!bio) {
    if (f == DynamicFunction::kV2Paper) {
      check.applicable = false;
      check.note = "the SMC has no neurons: the paper's V2 does not apply";
      check.max_vdot = 0;
      return check;
    }
    check.function = "e4^2/2 + e5^2/2 (SMC)";
  } else {
    check.function = f == DynamicFunction::kV2Paper
                         ? "e4^2/(2 B4) + e5^2/(2 B5) + k4 s4^2/(2 B4) + k5 s5^2/(2 B5) (eq. 62)"
                         : "e4^2/2 + e5^2/2 + k4 s4^2/(2 B4) + k5 s5^2/(2 B5) (docs/theory.md 4.3)";
    if (c.g.neuron4.B != c.g.neuron4.D || c.g.neuron5.B != c.g.neuron5.D) {
      if (f == DynamicFunction::kV2) {
        check.function =
            "per channel with B != D: P(e) + Q(s), P = e^2/(2D) (e >= 0), e^2/(2B) (e < 0), "
            "Q = -k (B ln(1 - s/B) + D ln(1 + s/D))/(B + D) (docs/theory.md 4.3's V2 needs B = D)";
        check.note = "B4 != D4 or B5 != D5: the channel with B != D uses the shunting-weighted V2";
      } else {
        check.note = "B4 != D4 or B5 != D5: outside the assumptions of docs/theory.md 4.3";
      }
    }
  }
  Tally tally{&check};
  std::vector<std::pair<double, std::vector<double>>> candidates;
  auto visit = [&](double t, const std::array<double, 4>& x, const std::string& source) {
    const VdotValue v = c.Vdot(x, nullptr);
    tally.Add(v, source == "sample" ? &check.sample_violations : &check.trajectory_violations,
              [&] { return DynamicPoint(t, x, bio, source); });
    candidates.push_back({v.vdot - v.tolerance(), {x[0], x[1], x[2], x[3]}});
  };
  // Undisturbed dynamic-loop runs from a few initial velocity errors (s = 0).
  OdeSolver::Options so;
  so.rtol = 1e-10;
  so.atol = 1e-12;
  so.bdf = true;
  OdeSolver solver(4, &DynamicContext::Rhs, const_cast<DynamicContext*>(&c), so);
  for (const std::array<double, 2>& e0 :
       {std::array<double, 2>{3.0, 3.0}, {-3.0, 0.5}, {0.5, -3.0}}) {
    std::array<double, 4> y{e0[0], e0[1], 0.0, 0.0};
    solver.Start(0.0, y.data());
    visit(0.0, y, "trajectory:dynamic_loop");
    for (int k = 1; k <= 2000; ++k) {
      if (solver.Advance(0.01 * k, y.data()) != OdeSolver::Status::kOk)
        throw NumericalError("dynamic loop: CVODES failed: " + solver.last_error());
      visit(0.01 * k, y, "trajectory:dynamic_loop");
    }
  }
  // The config's own closed loop, continuous, without disturbance, filters or torque limit.
  SimConfig clean = config;
  clean.simulation.mode = SimulationConfig::Mode::kContinuous;
  clean.disturbance = DisturbanceParams{};
  clean.estimation = EstimationConfig{};
  clean.faults.clear();
  clean.robot.torque_limit = kInf;
  const SimulationResult run = Simulate(clean);
  for (const OutputRow& r : run.trajectory.rows)
    visit(r[kColT], {r[kColE4], r[kColE5], bio ? r[kColS4] : 0.0, bio ? r[kColS5] : 0.0},
          "trajectory:closed_loop");
  // The box: |e| <= velocity_box, s in [-D, B].
  const NeuronGains<double>& n4 = c.g.neuron4;
  const NeuronGains<double>& n5 = c.g.neuron5;
  const std::vector<double> lower{-lo.velocity_box, -lo.velocity_box, bio ? -n4.D : 0.0,
                                  bio ? -n5.D : 0.0};
  std::vector<double> upper{lo.velocity_box, lo.velocity_box, bio ? n4.B : 1e-300,
                            bio ? n5.B : 1e-300};
  SplitMix64 rng(DeriveSeed(lo.seed, 202));
  for (int i = 0; i < lo.samples; ++i) {
    std::array<double, 4> x{};
    for (int j = 0; j < 4; ++j)
      x[j] = bio || j < 2 ? lower[j] + (upper[j] - lower[j]) * rng.Uniform() : 0.0;
    visit(0.0, x, "sample");
  }
  const NloptBest best = MaximiseVdot(
      [&](const std::vector<double>& x) {
        return c.Vdot({x[0], x[1], bio ? x[2] : 0.0, bio ? x[3] : 0.0}, nullptr);
      },
      lower, upper, WorstStarts(candidates, lo.nlopt_starts), lo.nlopt_evaluations);
  if (best.found) {
    check.nlopt_max_vdot = best.value.vdot;
    check.nlopt_violation = best.value.violates();
    if (best.value.vdot - best.value.tolerance() > tally.worst_excess)
      check.worst = DynamicPoint(0.0, {best.x[0], best.x[1], best.x[2], best.x[3]}, bio, "nlopt");
    check.max_vdot = std::max(check.max_vdot, best.value.vdot);
  }
  return check;
}

}  // namespace biotrack::analysis
