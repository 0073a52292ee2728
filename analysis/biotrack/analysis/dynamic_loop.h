#pragma once
// The dynamic (velocity-error) loop alone, its disturbance margin and its settled error
// (docs/theory.md 4.3; the README `margins`, `ultimate_bound`).
//
// With analytic v_r' and unsaturated torques the torque law cancels v_r' exactly
// (docs/theory.md 1.3, claim C1), so each channel of the velocity-error loop is decoupled from the
// kinematics:
//   BSMC:  e' = -k s - delta,  s' = -A s + (B - s) f(e) - (D + s) g(e)   (2 states)
//   SMC:   e' = -C sat(e / phi) - delta                                   (1 state)
// (e = e4 with k4, neuron4, C4, phi4 for the velocity channel; e5 with the 5-gains for the
// angular one). Closed forms (docs/theory.md 4.3), for a constant delta > 0 (e settles negative):
//   BSMC: |e*| = A delta / (k D - delta), margin k D   (delta < 0: A |delta| / (k B - |delta|), k
//   B) SMC:  |e*| = phi delta / C,           margin C
// so the margin of the bound |delta| <= delta_max is k min(B, D) (C for the SMC).
//
// Divergence criterion (what "the loop survives delta" means numerically). A run starts at
// e = s = 0 and is integrated by CVODES (BDF, rtol 1e-10) on a geometric output grid
// t_j = 0.01 * 1.05^j up to `horizon` seconds:
//   - settled:  at `window` consecutive output times (a window of 1.05^window - 1 ~ 63 % of the
//     time reached, for window = 10) both rates are small: |e'| <= eta |delta| and
//     k |s'| <= eta |delta| (C |d sat/dt| is not needed for the SMC: e' alone), with eta = 1e-4,
//     and |e| <= divergence_bound. The settled error is e at the last of those times.
//   - diverged: |e| > divergence_bound, a non-finite state, or no settling before `horizon`.
// Why this separates the two cases: s stays in (-D, B), so above the margin |e'| >= |delta| - k D
// > 0 for ever, and for |delta| more than eta above the margin the rate test can never pass.
// Below the margin the quasi-static rate is (k D - delta)(|e*| - |e|)/(A + |e|), monotone in |e|,
// so the rate test passes only close to e*. Near the margin settling is slow: the time constant
// is (A + |e*|)/(k D - delta) ~ A k D/(k D - delta)^2, e.g. 2e4 s at delta = 0.99 k D with
// A = 8, k D = 4 (spec: > 200 s already at delta = 3.5). Hence the long default horizon (1e7 s):
// the solution is smooth there, BDF takes large steps and a run costs a few hundred steps.
// With 1 % bisection the closest tested delta is ~0.5 % from the margin, whose settling time
// (~1e6 s for the paper gains) is inside the horizon.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "biotrack/control/laws.h"

namespace biotrack::analysis {

/// One channel of the dynamic loop.
struct DynamicChannel {
  DynamicLawType law = DynamicLawType::kBioinspiredSmc;
  double k = 1.0;                       ///< k4 or k5 (BSMC)
  NeuronGains<double> neuron{8, 4, 4};  ///< neuron4 or neuron5 (BSMC)
  double C = 2.0, phi = 1.0;            ///< C4/phi4 or C5/phi5 (SMC)
};

/// Channel 0 = velocity (e4), 1 = angular (e5) of a controller's dynamic gains.
DynamicChannel ChannelOf(DynamicLawType law, const DynamicGains<double>& g, int channel);

struct DynamicLoopOptions {
  double horizon = 1e7;           ///< [s] longest simulated time
  double eta = 1e-4;              ///< rate threshold relative to |delta|
  int window = 10;                ///< consecutive output times that must pass the rate test
  double divergence_bound = 1e8;  ///< |e| above this has diverged
  double e0 = 0.0, s0 = 0.0;      ///< initial state
  double report_level = 100.0;    ///< records when |e| first exceeds this (for messages)
  /// Integrator steps one run may take (a settling run takes a few hundred): gains that make
  /// the loop stiff or slow (A = 1e-9, k = 1e6) end the run undecided instead of running on.
  long max_steps = 20000;
};

struct DynamicLoopRun {
  bool settled = false;
  bool diverged = false;  ///< !settled: exceeded the bound / non-finite / horizon reached
  double t_end = 0;       ///< time of the decision
  double e = 0, s = 0;    ///< state at t_end
  double e_rate = 0;      ///< e' at t_end
  double t_exceed = -1;   ///< first output time with |e| > report_level; -1 if never
  long steps = 0;
  /// Ended by max_steps before settling or the horizon (counted as not settled): the settling
  /// time is beyond what the step budget reaches.
  bool step_limit = false;
};

/// Simulates one channel under the constant disturbance delta and applies the criterion above.
DynamicLoopRun RunDynamicLoop(const DynamicChannel& c, double delta,
                              const DynamicLoopOptions& o = {});

/// Closed-form margin (docs/theory.md 4.3): k min(B, D) for BSMC, C for SMC; for one sign of delta
/// (`sign` = +1 or -1) k D resp. k B; sign 0 = both (the minimum).
double AnalyticMargin(const DynamicChannel& c, int sign = 0);

/// The steady error of one channel where rho law(e) = demand (the plant's acceleration ratio rho;
/// demand = -delta for a constant disturbance alone): BSMC the neuron's steady input at
/// s = demand / (rho k), SMC phi demand / (rho C); NaN when no e gives it.
double ChannelSteadyError(const DynamicChannel& c, double rho, double demand);
/// |demand| / what the channel can give on its side (rho k B or rho k D; SMC rho C): < 1 where
/// ChannelSteadyError exists.
double ChannelDemandRatio(const DynamicChannel& c, double rho, double demand);

/// Closed-form settled |e*| for a constant delta (docs/theory.md 4.3), |ChannelSteadyError| at
/// rho = 1; nullopt at or above the margin.
std::optional<double> PredictedSettledError(const DynamicChannel& c, double delta);

struct MarginSearch {
  double relative_tolerance = 0.01;  ///< bracket width / lower end when the bisection stops
  double upper_start = 1.0;          ///< first trial upper end; doubled until the loop fails
  double upper_cap = 1e6;            ///< give up growing the bracket beyond this
  DynamicLoopOptions loop;
};

/// The search for a loop whose closed-form margin is `closed_form`: its cap raised to 4 times
/// that, so that huge gains (k B = 1e12) are measured rather than cut at upper_cap; a search
/// whose cap is still reached (MarginResult::bounded false) found no failure below it.
inline MarginSearch ScaledToClosedForm(MarginSearch o, double closed_form) {
  if (std::isfinite(closed_form) && closed_form > 0)
    o.upper_cap = std::max(o.upper_cap, 4.0 * closed_form);
  return o;
}

struct MarginResult {
  double margin = 0;     ///< the largest delta found to settle (lower end of the final bracket)
  double failed_at = 0;  ///< the smallest delta found to diverge (upper end)
  int runs = 0;
  bool bounded = true;  ///< false: no failure found up to upper_cap
  /// The search stopped at a run that hit DynamicLoopOptions::max_steps (at failed_at): the
  /// margin is the largest delta seen to settle, the settling time at failed_at is beyond the
  /// horizon the step budget reaches.
  bool undecided = false;
};

/// Folds one sign's search into the margin over both signs (`*margin` and `*failed_at` start at
/// +inf): the smaller margin and failure, and whether the sign that gives the margin found no
/// failure up to its cap (then the margin is a lower bound; at a tie, a sign that measured it
/// makes it a margin).
inline void FoldSign(const MarginResult& r, double* margin, double* failed_at, bool* capped) {
  if (r.margin < *margin) *capped = !r.bounded;
  if (r.margin == *margin) *capped = *capped && !r.bounded;
  *margin = std::min(*margin, r.margin);
  *failed_at = std::min(*failed_at, r.failed_at);
}

/// The search both numerical margins share (this file's and the deployed loop's): double from
/// `start` while a run settles (giving up, unbounded, past upper_cap), then halve the bracket
/// to relative_tolerance (at most 60 halvings). A run that used up its step budget decides
/// nothing and stops the search, undecided. `run(delta)` is the DynamicLoopRun at |delta|.
template <typename Run>
MarginResult BisectMargin(Run&& run, double start, const MarginSearch& o) {
  MarginResult r;
  bool undecided = false;
  auto survives = [&](double delta) {
    ++r.runs;
    const DynamicLoopRun result = run(delta);
    undecided = result.step_limit;
    return result.settled;
  };
  auto stop_undecided = [&](double lo, double hi) {
    r.margin = lo;
    r.failed_at = hi;
    r.undecided = true;
    return r;
  };
  double lo = 0.0, hi = start;
  while (survives(hi)) {
    lo = hi;
    hi *= 2.0;
    if (hi > o.upper_cap) {
      r.bounded = false;
      r.margin = lo;
      r.failed_at = std::numeric_limits<double>::infinity();
      return r;
    }
  }
  if (undecided) return stop_undecided(lo, hi);
  for (int i = 0; i < 60 && hi - lo > o.relative_tolerance * std::max(lo, 1e-9 * hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    if (survives(mid))
      lo = mid;
    else if (undecided)
      return stop_undecided(lo, mid);
    else
      hi = mid;
  }
  r.margin = lo;
  r.failed_at = hi;
  return r;
}

/// Numerical margin of one channel for disturbances of one sign (+1 / -1) by bisection on
/// RunDynamicLoop; assumes survival is monotone in |delta| (true for these scalar loops).
MarginResult NumericalMargin(const DynamicChannel& c, int sign, const MarginSearch& o = {});

}  // namespace biotrack::analysis
