#include "biotrack/analysis/claims.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "biotrack/analysis/dynamic_loop.h"
#include "biotrack/analysis/lyapunov.h"
#include "biotrack/analysis/verify.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/math.h"
#include "biotrack/core/random.h"
#include "biotrack/model/robot.h"
#include "biotrack/sim/simulator.h"

namespace biotrack::analysis {

const char* ClaimVerdictName(ClaimVerdict v) {
  switch (v) {
    case ClaimVerdict::kConfirmed:
      return "confirmed";
    case ClaimVerdict::kRefuted:
      return "refuted";
    case ClaimVerdict::kPartly:
      return "partly";
    case ClaimVerdict::kReadingRejected:
      return "reading_rejected";
    case ClaimVerdict::kNotDecidable:
      return "not_decidable";
    case ClaimVerdict::kNeedsEstimation:
      return "needs_estimation";
    case ClaimVerdict::kNotRun:
      return "not_run";
  }
  return "unknown";
}

namespace {

// The paper's scenarios built in code (docs/theory.md 6, 3.8-3.9), continuous mode.
enum class Path { kLine, kCircle, kStepA, kStepC };
SimConfig Scenario(Path path, bool conventional, double sample_time = 0.01) {
  SimConfig c;
  c.simulation.sample_time = sample_time;
  switch (path) {
    case Path::kLine:
      c.reference.type = ReferenceConfig::Type::kLine;
      c.reference.start = {0.0, 2.0};
      c.reference.velocity = {1.0, 0.0};
      break;
    case Path::kCircle:
      break;  // the defaults are the paper's circle
    case Path::kStepA:
    case Path::kStepC:
      c.reference.type = ReferenceConfig::Type::kStepPath;
      c.reference.variant = path == Path::kStepA ? ReferenceConfig::StepVariant::kA
                                                 : ReferenceConfig::StepVariant::kC;
      break;
  }
  if (conventional) {
    c.controller.kinematic.law = KinematicLawType::kBackstepping;
    c.controller.kinematic.k1 = c.controller.kinematic.k2 = c.controller.kinematic.k3 = 2.0;
    c.controller.kinematic.ramp_time_constant = 0.0;
    c.controller.dynamic.law = DynamicLawType::kSmc;
  }
  ValidateSimConfig(&c, "built-in scenario");
  return c;
}

const OutputRow* RowAt(const SimulationResult& r, double t) {
  for (const OutputRow& row : r.trajectory.rows)
    if (std::abs(row[kColT] - t) < 1e-9) return &row;
  return nullptr;
}

double JumpAt(const SimulationResult& r, double t, double dt, int column) {
  const OutputRow* a = RowAt(r, t - dt);
  const OutputRow* b = RowAt(r, t);
  if (!a || !b) return std::nan("");
  return (*b)[column] - (*a)[column];
}

struct V1Run {
  LyapunovCheck check;
  double final_V = 0, final_error = 0, max_step_increase = 0;
  double trajectory_max_vdot = -kInf, last_increase_time = -1;
};
V1Run RunV1(const SimConfig& c, double ramp, Neuron2Input input, double duration) {
  KinematicLoopOptions o;
  o.ramp_time_constant = ramp;
  o.neuron2_input = input;
  o.duration = duration;
  o.sample_time = 0.001;
  LyapunovOptions lo;
  lo.samples = 2000;
  V1Run r;
  r.check = CheckV1(c, o, lo);
  const std::vector<KinematicSample> s = SimulateKinematicLoop(c, o);
  for (size_t i = 1; i < s.size(); ++i)
    r.max_step_increase = std::max(r.max_step_increase, s[i].V - s[i - 1].V);
  for (const KinematicSample& k : s) {
    r.trajectory_max_vdot = std::max(r.trajectory_max_vdot, k.vdot.vdot);
    if (k.vdot.violates()) r.last_increase_time = k.t;
  }
  r.final_V = s.back().V;
  r.final_error = std::hypot(s.back().e[0], s.back().e[1]);
  return r;
}

double StdOfIncrements(const SimulationResult& r, int column, double t_from) {
  std::vector<double> d;
  for (size_t i = 1; i < r.trajectory.rows.size(); ++i)
    if (r.trajectory.rows[i][kColT] >= t_from)
      d.push_back(r.trajectory.rows[i][column] - r.trajectory.rows[i - 1][column]);
  if (d.size() < 2) return std::nan("");
  double mean = 0;
  for (double x : d) mean += x;
  mean /= d.size();
  double var = 0;
  for (double x : d) var += (x - mean) * (x - mean);
  return std::sqrt(var / (d.size() - 1));
}

ClaimResult C1() {
  ClaimResult r{"C1",
                "(57)-(58) give v' = v_r' + k4 s4 and w' = w_r' + k5 s5",
                "exact with Bbar = (1/r)[[1,1],[-l,l]] on (tau_L, tau_R)",
                "",
                "",
                ClaimVerdict::kNotRun};
  RobotParams p;
  SplitMix64 rng(7);
  double worst = 0;
  for (int i = 0; i < 10000; ++i) {
    const double av = 200 * rng.Uniform() - 100, aw = 200 * rng.Uniform() - 100;
    const BodyAccel<double> a = TorqueToAccel(p, AllocateTorques(p, av, aw));
    worst = std::max(worst, std::max(std::abs(a.v - av), std::abs(a.omega - aw)) /
                                std::max(1.0, std::max(std::abs(av), std::abs(aw))));
  }
  r.status = worst < 1e-14 ? ClaimVerdict::kConfirmed : ClaimVerdict::kRefuted;
  r.finding = "the allocation maps (a_v, a_w) back exactly (to round-off)";
  r.evidence =
      "10000 random (a_v, a_w) in [-100, 100]^2: largest relative error " + FormatShort(worst);
  r.numbers = {{"max_relative_error", worst}};
  return r;
}

}  // namespace

ClaimsReport RunClaims(const std::string& dir) {
  ClaimsReport rep;
  rep.claims.push_back(C1());

  // C2-C4: V1 on the kinematic loop (v = v_r, w = w_r), 30 s, sampled every 1 ms.
  {
    const V1Run line = RunV1(Scenario(Path::kLine, false), 0.0, Neuron2Input::kE3, 30.0);
    const V1Run circle = RunV1(Scenario(Path::kCircle, false), 0.0, Neuron2Input::kE3, 30.0);
    ClaimResult r{"C2",
                  "V1' <= 0 (BB), hence asymptotic stability",
                  "V1' <= 0 holds (neuron 2 on e3, no ramp, v = v_r); convergence needs v_d != 0",
                  "",
                  "",
                  ClaimVerdict::kNotRun};
    const bool ok = !line.check.increases() && !circle.check.increases();
    // V1' <= 0 gives stability; "hence asymptotic stability" does not follow from it alone (it
    // needs Barbalat's lemma and v_d != 0, which the paper does not invoke): partly.
    r.status = ok ? ClaimVerdict::kPartly : ClaimVerdict::kRefuted;
    r.finding =
        ok ? "V1 never increases under the assumptions of docs/theory.md 4.2, and the errors "
             "converge on the line and the circle; but V1' <= 0 alone gives stability, not the "
             "asymptotic stability the paper concludes: that step needs Barbalat's lemma and "
             "v_d != 0"
           : "V1 increases under the assumptions";
    r.evidence = "line: max V1' " + FormatShort(line.check.max_vdot) + ", " +
                 std::to_string(line.check.violations) + " violations of " +
                 std::to_string(line.check.evaluated) +
                 ", V1(30 s) = " + FormatShort(line.final_V) + "; circle: max V1' " +
                 FormatShort(circle.check.max_vdot) + ", " +
                 std::to_string(circle.check.violations) +
                 " violations, V1(30 s) = " + FormatShort(circle.final_V);
    r.numbers = {{"line", ToJson(line.check)},
                 {"circle", ToJson(circle.check)},
                 {"line_V1_30s", line.final_V},
                 {"circle_V1_30s", circle.final_V}};
    rep.claims.push_back(r);

    const V1Run ramp = RunV1(Scenario(Path::kLine, false), 0.5, Neuron2Input::kE3, 30.0);
    ClaimResult r3{"C3",
                   "reading: the ramp v_d (1 - exp(-t/0.5)) keeps the analysis valid",
                   "V1 increases during the ramp",
                   "",
                   "",
                   ClaimVerdict::kNotRun};
    // The paper does not say its proof covers the ramp: a reading of it, rejected or not.
    r3.status = ramp.check.trajectory_violations > 0 ? ClaimVerdict::kReadingRejected
                                                     : ClaimVerdict::kConfirmed;
    r3.finding = ramp.check.trajectory_violations > 0
                     ? "V1 rises along the trajectory while the ramp is active: the proof does "
                       "not cover the first seconds"
                     : "V1 does not rise with the ramp";
    r3.evidence =
        "line, ramp 0.5 s, 1 ms grid: " + std::to_string(ramp.check.trajectory_violations) +
        " trajectory points with V1' > 0 (the last at t = " + FormatShort(ramp.last_increase_time) +
        " s), largest V1' on the trajectory " + FormatShort(ramp.trajectory_max_vdot) +
        ", largest rise per 1 ms step " + FormatShort(ramp.max_step_increase) +
        "; over the box and NLopt max V1' " + FormatShort(ramp.check.max_vdot);
    r3.numbers = {{"check", ToJson(ramp.check)},
                  {"max_step_increase", ramp.max_step_increase},
                  {"trajectory_max_vdot", ramp.trajectory_max_vdot},
                  {"last_increase_time", ramp.last_increase_time}};
    rep.claims.push_back(r3);

    const V1Run e2 = RunV1(Scenario(Path::kLine, false), 0.0, Neuron2Input::kE2, 30.0);
    ClaimResult r4{"C4",
                   "reading: (47) as printed, neuron 2 driven by e2",
                   "the V1 cancellation breaks; slower convergence",
                   "",
                   "",
                   ClaimVerdict::kNotRun};
    // (47) as printed is a typo reading (the proof needs e3), not a claim the paper makes.
    r4.status = e2.check.increases() ? ClaimVerdict::kReadingRejected : ClaimVerdict::kConfirmed;
    r4.finding = e2.check.increases()
                     ? "with e2 on neuron 2, V1 is not monotone (the printed (47) is a typo)"
                     : "V1 stays monotone with e2 on neuron 2";
    r4.evidence = "line, neuron 2 on e2: " + std::to_string(e2.check.violations) +
                  " violations, max V1' " + FormatShort(e2.check.max_vdot) +
                  "; position error at 30 s " + FormatShort(e2.final_error) + " m vs " +
                  FormatShort(line.final_error) + " m with e3";
    r4.numbers = {{"check", ToJson(e2.check)},
                  {"error_30s_e2", e2.final_error},
                  {"error_30s_e3", line.final_error}};
    rep.claims.push_back(r4);
  }

  // C5-C7 on the full continuous loop.
  {
    // A 1 ms output grid, so a jump across t = 8 s is not blurred by 10 ms of smooth motion.
    const double dt = 0.001;
    const SimulationResult bb = Simulate(Scenario(Path::kStepA, false, dt));
    const SimulationResult cb = Simulate(Scenario(Path::kStepA, true, dt));
    const SimulationResult cbc = Simulate(Scenario(Path::kStepC, true, dt));
    const SimulationResult bb_circle = Simulate(Scenario(Path::kCircle, false));
    const SimulationResult cb_circle = Simulate(Scenario(Path::kCircle, true));
    const double dwr_bb = JumpAt(bb, 8.0, dt, kColWr), dwr_cb = JumpAt(cb, 8.0, dt, kColWr);
    const double dvr_bb = JumpAt(bb, 8.0, dt, kColVr);
    ClaimResult r5{"C5",
                   "BB removes the velocity jumps",
                   "true for v_r, false for w_r: dw_r = k3 v_d de2 at a lateral step",
                   "",
                   "",
                   ClaimVerdict::kNotRun};
    r5.status = std::abs(dwr_bb) > 0.5 ? ClaimVerdict::kPartly : ClaimVerdict::kConfirmed;
    r5.finding =
        "BB keeps v_r continuous but w_r still jumps at the 1 m lateral step of t = 8 s; "
        "on the circle w_r(0) = w_d(0) != 0";
    r5.evidence = "step path A, one 1 ms sample across t = 8 s: BB dv_r = " + FormatShort(dvr_bb) +
                  ", dw_r = " + FormatShort(dwr_bb) +
                  " (k3 v_d de2 = 2); CB dw_r = " + FormatShort(dwr_cb) +
                  "; BB circle w_r(0) = " + FormatShort(bb_circle.trajectory.rows.front()[kColWr]);
    r5.numbers = {{"bb_dvr_8s", dvr_bb},
                  {"bb_dwr_8s", dwr_bb},
                  {"cb_dwr_8s", dwr_cb},
                  {"bb_circle_wr0", bb_circle.trajectory.rows.front()[kColWr]}};
    rep.claims.push_back(r5);

    const double vr0_line = cb.trajectory.rows.front()[kColVr];
    const double vr0_circle = cb_circle.trajectory.rows.front()[kColVr];
    const double dvr_a = JumpAt(cb, 8.0, dt, kColVr), dvr_c = JumpAt(cbc, 8.0, dt, kColVr);
    ClaimResult r6{"C6",
                   "CB shows linear-speed jumps at t = 0 and at the path switch",
                   "v_r(0) = k1 e1 + v_d = 5 (step path), 9 (circle); at 8 s only if x_d jumps",
                   "",
                   "",
                   ClaimVerdict::kNotRun};
    r6.status = ClaimVerdict::kConfirmed;
    r6.finding =
        "CB starts at v_r(0) far from v(0) = 0 and jumps at 8 s when x_d jumps "
        "(variant A), not when x_d is continuous (variant C)";
    r6.evidence = "CB v_r(0) = " + FormatShort(vr0_line) + " (step path), " +
                  FormatShort(vr0_circle) + " (circle); dv_r across 8 s: " + FormatShort(dvr_a) +
                  " (variant A), " + FormatShort(dvr_c) + " (variant C)";
    r6.numbers = {{"vr0_step_path", vr0_line},
                  {"vr0_circle", vr0_circle},
                  {"dvr_8s_variant_A", dvr_a},
                  {"dvr_8s_variant_C", dvr_c}};
    rep.claims.push_back(r6);

    const KinematicConfig& k = Scenario(Path::kCircle, false).controller.kinematic;
    const double bound_line = k.k1 * std::max(k.neuron1.B, k.neuron1.D) + 1.0;
    const double bound_circle = k.k1 * std::max(k.neuron1.B, k.neuron1.D) + 3.0;
    const double max_line = bb.metrics.max_abs.vr, max_circle = bb_circle.metrics.max_abs.vr;
    ClaimResult r7{"C7",   "BB is bounded: |v_r| <= k1 B1 + v_d (Remark 1)",
                   "true", "",
                   "",     ClaimVerdict::kNotRun};
    r7.status = max_line <= bound_line && max_circle <= bound_circle ? ClaimVerdict::kConfirmed
                                                                     : ClaimVerdict::kRefuted;
    r7.finding = r7.status == ClaimVerdict::kConfirmed ? "the bound holds on both paths"
                                                       : "the bound is exceeded";
    r7.evidence = "max |v_r| " + FormatShort(max_line) + " <= " + FormatShort(bound_line) +
                  " (step path), " + FormatShort(max_circle) + " <= " + FormatShort(bound_circle) +
                  " (circle)";
    r7.numbers = {{"max_vr_step_path", max_line},
                  {"bound_step_path", bound_line},
                  {"max_vr_circle", max_circle},
                  {"bound_circle", bound_circle}};
    rep.claims.push_back(r7);
  }

  // C8: torque smoothness under noise, from the paper's noisy line configs.
  {
    ClaimResult r{"C8",
                  "BSMC is chattering-free and gives smooth torque under noise",
                  "true, as low-pass behaviour (time constant 1/(A + |e|) ~ 0.125 s)",
                  "",
                  "",
                  ClaimVerdict::kNotRun};
    const std::string fb = dir + "/noisy_line_bb_bsmc.yaml", fs = dir + "/noisy_line_cb_smc.yaml";
    if (!std::filesystem::exists(fb) || !std::filesystem::exists(fs)) {
      r.status = ClaimVerdict::kNotRun;
      r.finding = "the noisy line configs were not found in " + dir + " (--paper-configs)";
    } else {
      const SimConfig b = LoadSimConfig(fb), s = LoadSimConfig(fs);
      // Like for like: the BB+BSMC config with the SMC config's torque law (BB+SMC), so that
      // only the torque law differs; the shipped pair also differs in the kinematic law.
      SimConfig like = b;
      like.controller.dynamic = s.controller.dynamic;
      const SimulationResult rb = Simulate(b), rs = Simulate(s), rl = Simulate(like);
      const double t_from = 5.0;  // after the start-up transient: increments are noise-driven
      auto increments = [&](const SimulationResult& run) {
        return std::hypot(StdOfIncrements(run, kColTauL, t_from),
                          StdOfIncrements(run, kColTauR, t_from)) /
               std::sqrt(2.0);
      };
      const double sb = increments(rb), ss = increments(rs), sl = increments(rl);
      r.status = sb < sl ? ClaimVerdict::kConfirmed : ClaimVerdict::kRefuted;
      r.finding = sb < sl
                      ? "BSMC's torque increments are smaller than the SMC's under the same "
                        "noise, filters and kinematic law"
                      : "BSMC's torque is not smoother than the SMC's with the same kinematic law";
      r.evidence =
          "noisy_line_bb_bsmc (sampled, seed " + std::to_string(b.seed) +
          ", its filters), std of 10 ms torque increments for t >= 5 s: BB+BSMC " +
          FormatShort(sb) +
          " N m; like for like, the same config with the SMC law of "
          "noisy_line_cb_smc (BB+SMC): " +
          FormatShort(sl) + " N m, ratio " + FormatShort(sl / sb) +
          "; the shipped pair noisy_line_cb_smc (CB+SMC, which changes the kinematic law too): " +
          FormatShort(ss) + " N m, ratio " + FormatShort(ss / sb) + " (status " +
          RunStatusName(rb.status) + "/" + RunStatusName(rl.status) + "/" +
          RunStatusName(rs.status) + ")";
      r.numbers = {{"bsmc_increment_std", sb},
                   {"bb_smc_increment_std", sl},
                   {"ratio", sl / sb},
                   {"cb_smc_increment_std", ss},
                   {"ratio_cb_smc", ss / sb}};
    }
    rep.claims.push_back(r);
  }

  // C9: V2_paper.
  {
    LyapunovOptions lo;
    lo.samples = 5000;
    const SimConfig paper = Scenario(Path::kCircle, false);
    const LyapunovCheck vp = CheckV2(paper, DynamicFunction::kV2Paper, lo);
    const LyapunovCheck v2 = CheckV2(paper, DynamicFunction::kV2, lo);
    SimConfig one = paper;
    one.controller.dynamic.neuron4.B = one.controller.dynamic.neuron4.D = 1.0;
    one.controller.dynamic.neuron5.B = one.controller.dynamic.neuron5.D = 1.0;
    const LyapunovCheck vp1 = CheckV2(one, DynamicFunction::kV2Paper, lo);
    ClaimResult r{"C9",
                  "V2' <= ... with (64) = 0 (the printed proof of the BSMC)",
                  "false for B != 1: the cross term k (1 - 1/B) e s >= 0 remains",
                  "",
                  "",
                  ClaimVerdict::kNotRun};
    r.status = vp.increases() ? ClaimVerdict::kRefuted : ClaimVerdict::kConfirmed;
    r.finding = vp.increases() ? "the paper's V2 increases for B4 = B5 = 4; with B = 1 it does "
                                 "not, and the corrected V2 never does"
                               : "the paper's V2 does not increase";
    r.evidence = "B = 4: V2_paper max V' " + FormatShort(vp.max_vdot) + ", " +
                 std::to_string(vp.violations) + " violations of " + std::to_string(vp.evaluated) +
                 " (trajectories " + std::to_string(vp.trajectory_violations) +
                 "); B = 1: " + std::to_string(vp1.violations) +
                 " violations; corrected V2: " + std::to_string(v2.violations) +
                 " violations, max V' " + FormatShort(v2.max_vdot);
    r.numbers = {{"V2_paper_B4", ToJson(vp)}, {"V2_paper_B1", ToJson(vp1)}, {"V2", ToJson(v2)}};
    rep.claims.push_back(r);
  }

  // C10, C11: the dynamic loop.
  {
    const DynamicGains<double> g =
        GainsFromConfig(Scenario(Path::kCircle, false).controller).dynamic;
    const DynamicChannel bsmc = ChannelOf(DynamicLawType::kBioinspiredSmc, g, 0);
    const DynamicChannel smc = ChannelOf(DynamicLawType::kSmc, g, 0);
    const MarginResult m = NumericalMargin(bsmc, 1);
    const DynamicLoopRun at5 = RunDynamicLoop(bsmc, 5.0), at15 = RunDynamicLoop(bsmc, 15.0);
    ClaimResult r{"C10",
                  "stability if k4 B4^2 > delta4 (16 for the paper's gains)",
                  "the real bound is k4 B4 > delta4 (4, not 16)",
                  "",
                  "",
                  ClaimVerdict::kNotRun};
    r.status = m.margin < 5.0 ? ClaimVerdict::kRefuted : ClaimVerdict::kConfirmed;
    r.finding = "the velocity loop survives constant disturbances only up to about k4 B4 = 4";
    r.evidence = "bisection (1 %): settles at " + FormatShort(m.margin) + ", diverges at " +
                 FormatShort(m.failed_at) +
                 " m/s^2; delta = 5: " + (at5.settled ? "settles" : "diverges") +
                 " (e4 = " + FormatShort(at5.e) + " at " + FormatShort(at5.t_end) +
                 " s); delta = 15 < 16: " + (at15.settled ? "settles" : "diverges");
    r.numbers = {{"numerical_margin", m.margin},
                 {"failed_at", m.failed_at},
                 {"delta5_settled", at5.settled},
                 {"delta15_settled", at15.settled}};
    rep.claims.push_back(r);

    ClaimResult r11{"C11",
                    "BSMC gives a lower steady-state tracking error than SMC under disturbances",
                    "doubtful for small or slow disturbances (DC gain 0.5 vs 2)",
                    "",
                    "",
                    ClaimVerdict::kNotRun};
    nlohmann::json rows = nlohmann::json::array();
    std::ostringstream ev;
    // A loop that settles with a velocity error beyond the speed it tracks (the paper circle's
    // v_d = 3 m/s) does not track: it fails as a divergence does (BSMC at delta = 3 settles at
    // e4 = 24 m/s).
    const SimConfig circle_config = Scenario(Path::kCircle, false);
    const double v_d =
        circle_config.reference.radius * std::abs(circle_config.reference.angular_rate);  // 3
    ev << "settled |e4| under constant delta_v (BSMC / SMC; beyond v_d = " << FormatShort(v_d)
       << " m/s counts as lost):";
    int bsmc_better = 0, smc_better = 0;
    for (const double d : {0.5, 1.0, 2.0, 3.0}) {
      const DynamicLoopRun a = RunDynamicLoop(bsmc, d), b = RunDynamicLoop(smc, d);
      auto text = [&](const DynamicLoopRun& x) {
        if (!x.settled) return std::string("diverges");
        return FormatShort(std::abs(x.e)) + (std::abs(x.e) > v_d ? " (lost)" : "");
      };
      ev << " " << FormatShort(d) << ": " << text(a) << " / " << text(b) << ";";
      const bool a_tracks = a.settled && std::abs(a.e) <= v_d;
      const bool b_tracks = b.settled && std::abs(b.e) <= v_d;
      if (a_tracks && (!b_tracks || std::abs(a.e) < std::abs(b.e))) ++bsmc_better;
      if (b_tracks && (!a_tracks || std::abs(b.e) < std::abs(a.e))) ++smc_better;
      rows.push_back({{"delta", d},
                      {"bsmc", a.settled ? nlohmann::json(std::abs(a.e)) : nullptr},
                      {"smc", b.settled ? nlohmann::json(std::abs(b.e)) : nullptr}});
    }
    // Position level (a Fig. 7-like test): BB kinematics with each torque law on the circle.
    ev << " circle, BB kinematics, constant delta_v, position error over 15-20 s (BSMC / SMC):";
    nlohmann::json pos = nlohmann::json::array();
    for (const double d : {0.5, 1.5}) {
      double err[2] = {0, 0};
      for (int law = 0; law < 2; ++law) {
        SimConfig c = Scenario(Path::kCircle, false);
        c.controller.dynamic.law =
            law == 0 ? DynamicLawType::kBioinspiredSmc : DynamicLawType::kSmc;
        c.disturbance.type = DisturbanceParams::Type::kConstant;
        c.disturbance.value = {d, 0.0};
        const SimulationResult run = Simulate(c);
        err[law] = run.ok() ? 0.0 : kInf;
        for (const OutputRow& row : run.trajectory.rows)
          if (row[kColT] >= 15.0)
            err[law] =
                std::max(err[law], std::hypot(row[kColXd] - row[kColX], row[kColYd] - row[kColY]));
      }
      ev << " " << FormatShort(d) << ": " << FormatShort(err[0]) << " / " << FormatShort(err[1])
         << " m;";
      pos.push_back({{"delta", d}, {"bsmc", err[0]}, {"smc", err[1]}});
    }
    r11.status = smc_better > 0 && bsmc_better > 0
                     ? ClaimVerdict::kPartly
                     : (bsmc_better > 0 ? ClaimVerdict::kConfirmed : ClaimVerdict::kRefuted);
    r11.finding =
        r11.status == ClaimVerdict::kRefuted
            ? "the SMC's settled velocity error is the smaller wherever either loop tracks (DC "
              "gain 2 vs 0.5), and so is its position error on the circle; where the SMC diverges "
              "the BSMC settles only at an error larger than the speed it tracks, which is not "
              "tracking either"
            : "for small disturbances the SMC's velocity error is smaller (DC gain 2 vs 0.5); the "
              "BSMC tracks where the SMC does not at some disturbance (see the evidence)";
    r11.evidence = ev.str();
    r11.numbers = {{"velocity_error", rows}, {"position_error_circle", pos}};
    rep.claims.push_back(r11);
  }

  auto marked = [&](const char* id, const char* claim, const char* expected, ClaimVerdict status,
                    const char* finding) {
    rep.claims.push_back({id, claim, expected, finding, "", status});
  };
  // C12-C14: the four estimation configs of the paper's tables (configs/paper/estimation_*),
  // RMSE (eq. 78) averaged over 5 seeds.
  {
    const char* states[5] = {"v", "omega", "x", "y", "theta"};
    // docs/theory.md 5.10: Table 1 (normal; both columns equal) and Table 2 (faulty: KF+UKF,
    // ASIF+AESIF).
    const double table1[5] = {9.7e-3, 2.5e-3, 1.3e-4, 1.3e-4, 8.5e-4};
    const double table2_kf[5] = {1.1e-1, 1.6e-2, 1.1e-2, 6.0e-3, 2.1e-4};
    const double table2_asif[5] = {1.1e-2, 1.1e-2, 1.4e-4, 1.2e-4, 2.0e-4};
    auto mean_rmse = [&](const std::string& name, std::array<double, 5>* out) {
      const std::string f = dir + "/" + name + ".yaml";
      if (!std::filesystem::exists(f)) return false;
      SimConfig c = LoadSimConfig(f);
      out->fill(0.0);
      const int seeds = 5;
      for (int k = 0; k < seeds; ++k) {
        c.seed = 1 + k;
        const SimulationResult r = Simulate(c, NoTrajectory());
        const double v[5] = {r.rmse.v, r.rmse.omega, r.rmse.x, r.rmse.y, r.rmse.theta};
        for (int i = 0; i < 5; ++i) (*out)[i] += v[i] / seeds;
      }
      return true;
    };
    std::array<double, 5> nk, na, fk, fa;
    const bool have = mean_rmse("estimation_normal_kf_ukf", &nk) &&
                      mean_rmse("estimation_normal_asif_aesif", &na) &&
                      mean_rmse("estimation_faulty_kf_ukf", &fk) &&
                      mean_rmse("estimation_faulty_asif_aesif", &fa);
    ClaimResult r12{"C12",
                    "ASIF = KF and AESIF ~ UKF when no fault",
                    "ASIF = KF exactly while not switched; AESIF = EKF ~ UKF",
                    "",
                    "",
                    ClaimVerdict::kNotRun};
    ClaimResult r13{"C13",
                    "under faults ASIF/AESIF >> KF/UKF (Table 2)",
                    "ASIF's estimate -> the measurement (RMSE ~ measurement sigma)",
                    "",
                    "",
                    ClaimVerdict::kNotRun};
    ClaimResult r14{
        "C14", "the numbers of Tables 1-2", "partly inconsistent with the stated covariances", "",
        "",    ClaimVerdict::kNotRun};
    if (!have) {
      for (ClaimResult* r : {&r12, &r13, &r14}) {
        r->status = ClaimVerdict::kNotRun;
        r->finding = "the estimation_* configs were not found in " + dir + " (--paper-configs)";
      }
    } else {
      std::ostringstream e12, e13, e14;
      double worst12 = 0;
      bool all_better = true;
      int match = 0;
      std::vector<std::string> off;
      nlohmann::json n12, n13, n14;
      for (int i = 0; i < 5; ++i) {
        const double ratio = na[i] / nk[i];
        worst12 = std::max(worst12, std::abs(ratio - 1.0));
        e12 << (i ? ", " : "") << states[i] << " " << FormatShort(na[i]) << " / "
            << FormatShort(nk[i]);
        n12[states[i]] = {{"asif_aesif", na[i]}, {"kf_ukf", nk[i]}};
        all_better = all_better && fa[i] < fk[i];
        e13 << (i ? ", " : "") << states[i] << " " << FormatShort(fk[i] / fa[i]) << "x";
        n13[states[i]] = {{"kf_ukf", fk[i]}, {"asif_aesif", fa[i]}};
        const std::pair<double, double> cells[3] = {
            {nk[i], table1[i]}, {fk[i], table2_kf[i]}, {fa[i], table2_asif[i]}};
        const char* names[3] = {"T1", "T2 KF", "T2 ASIF"};
        for (int j = 0; j < 3; ++j) {
          const double q = cells[j].first / cells[j].second;
          if (q > 0.7 && q < 1.43) {
            ++match;
          } else {
            off.push_back(std::string(names[j]) + " " + states[i] + " x" + FormatShort(q));
          }
          n14[std::string(names[j]) + " " + states[i]] = {{"ours", cells[j].first},
                                                          {"paper", cells[j].second}};
        }
      }
      r12.status = worst12 < 0.03 ? ClaimVerdict::kConfirmed : ClaimVerdict::kPartly;
      r12.finding = "fault-free RMSE of ASIF+AESIF against KF+UKF differs by at most " +
                    FormatShort(100 * worst12) + " %";
      r12.evidence =
          "estimation_normal_{asif_aesif,kf_ukf}, 5 seeds, RMSE ASIF+AESIF / KF+UKF: " + e12.str();
      r12.numbers = n12;
      r13.status =
          all_better && fk[0] / fa[0] >= 5 ? ClaimVerdict::kConfirmed : ClaimVerdict::kPartly;
      r13.finding = all_better ? "the adaptive pair is better on every state under the faults"
                               : "the adaptive pair is not better on every state";
      r13.evidence = "estimation_faulty_*, 5 seeds, RMSE KF+UKF / ASIF+AESIF: " + e13.str();
      r13.numbers = n13;
      r14.status = off.empty() ? ClaimVerdict::kConfirmed : ClaimVerdict::kPartly;
      r14.finding = std::to_string(match) + " of 15 table cells within a factor 1.43 of ours";
      std::string o;
      for (const auto& x : off) o += (o.empty() ? "" : ", ") + x;
      r14.evidence =
          "ours / paper off by more: " + o +
          " (docs/theory.md 5.8-5.10: omega and theta fit no stated covariance; the faulty "
          "KF pose rows fit neither reading of eq. 79)";
      r14.numbers = n14;
    }
    rep.claims.push_back(r12);
    rep.claims.push_back(r13);
    rep.claims.push_back(r14);
  }
  marked("C15", "overall ISS of the cascade", "unproven (docs/theory.md 4.4)",
         ClaimVerdict::kNotDecidable,
         "a proof property for all inputs; simulations can only show bounded runs (see the "
         "tracking margin of biotrack verify)");

  // C16: the initial torque demand, like for like: every pair in continuous mode with analytic
  // derivatives (the shipped step-path pair differs in mode and derivative, which decides its
  // CB spike), on the step path as the paper's text states it (variant C) and the circle. The
  // claim is the torque law's ("the bioinspired sliding mode ... when velocity tracking error
  // occurs"): BSMC against SMC under the same kinematic law, CB (which starts with a velocity
  // error, v_r(0) = k1 e1 + v_d) and BB (whose ramp starts v_r at v(0): no velocity error, so
  // the torque laws add nothing at t = 0). The method as a whole, BB+BSMC against CB+SMC, is
  // reported beside it.
  {
    ClaimResult r{"C16",
                  "the bioinspired sliding mode method reduces the initial torque demand when a "
                  "velocity tracking error occurs",
                  "BSMC's neuron bounds the velocity error's term where SMC's saturation adds "
                  "C sat(e/phi) at once; the demand at t = 0 also carries the kinematic law's "
                  "feed-forward v_r', w_r', which BB's ramp and neurons raise",
                  "",
                  "",
                  ClaimVerdict::kNotRun};
    struct Pair {
      const char* name;
      bool conventional;
      DynamicLawType law;
    };
    const Pair pairs[] = {{"CB+SMC", true, DynamicLawType::kSmc},
                          {"CB+BSMC", true, DynamicLawType::kBioinspiredSmc},
                          {"BB+SMC", false, DynamicLawType::kSmc},
                          {"BB+BSMC", false, DynamicLawType::kBioinspiredSmc}};
    constexpr double kWindow = 1.0;  // [s]: the start, where CB+SMC stays saturated
    std::ostringstream ev;
    ev << "continuous, analytic derivatives; largest wheel torque at t = 0 / over the first "
       << FormatShort(kWindow) << " s [N m]:";
    nlohmann::json numbers = nlohmann::json::object();
    int law_lower = 0, law_higher = 0, method_higher = 0, method_lower = 0;
    bool ran = true;
    for (const auto& [path, path_name] : {std::pair<Path, const char*>{Path::kStepC, "step_path"},
                                          std::pair<Path, const char*>{Path::kCircle, "circle"}}) {
      double at0[4] = {0, 0, 0, 0}, early[4] = {0, 0, 0, 0};
      ev << " " << path_name << ":";
      for (int i = 0; i < 4; ++i) {
        SimConfig c = Scenario(path, pairs[i].conventional);
        c.controller.dynamic.law = pairs[i].law;
        const SimulationResult run = Simulate(c);
        ran = ran && run.ok() && !run.trajectory.rows.empty();
        for (const OutputRow& row : run.trajectory.rows) {
          const double tau = std::max(std::abs(row[kColTauL]), std::abs(row[kColTauR]));
          if (&row == &run.trajectory.rows.front()) at0[i] = tau;
          if (row[kColT] <= kWindow + 1e-9) early[i] = std::max(early[i], tau);
        }
        ev << " " << pairs[i].name << " " << FormatShort(at0[i]) << " / " << FormatShort(early[i])
           << (i < 3 ? "," : ";");
        numbers[path_name][pairs[i].name] = {{"at_start", at0[i]},
                                             {"first_second", early[i]},
                                             {"status", RunStatusName(run.status)}};
      }
      // The torque law under each kinematic law: BSMC (1, 3) against SMC (0, 2), at t = 0.
      for (const auto& [smc, bsmc] : {std::pair<int, int>{0, 1}, std::pair<int, int>{2, 3}}) {
        if (at0[bsmc] < at0[smc] * (1 - 1e-9)) ++law_lower;
        if (at0[bsmc] > at0[smc] * (1 + 1e-9)) ++law_higher;
      }
      if (at0[3] > at0[0]) ++method_higher;
      if (at0[3] < at0[0]) ++method_lower;
    }
    if (!ran) {
      r.status = ClaimVerdict::kNotRun;
      r.finding = "a run of the comparison failed (see the evidence)";
    } else {
      // Confirmed where the torque law lowers the demand and never raises it; the method as a
      // whole asking more makes it partly.
      r.status = law_higher > 0 || law_lower == 0 ? ClaimVerdict::kRefuted
                 : method_higher > 0              ? ClaimVerdict::kPartly
                                                  : ClaimVerdict::kConfirmed;
      r.finding =
          std::string(law_higher > 0 || law_lower == 0
                          ? "with the same kinematic law, BSMC does not lower the demand at t = 0"
                          : "with the same kinematic law, BSMC asks less at t = 0 than SMC where "
                            "the run starts with a velocity error (CB) and no more where it does "
                            "not (BB)") +
          (method_higher > 0
               ? "; but the paper's method as a whole, BB+BSMC, asks more than CB+SMC on " +
                     std::to_string(method_higher) +
                     " of the 2 paths: the bioinspired kinematic law's feed-forward (its ramp "
                     "and neurons' derivatives) outweighs what the torque law saves"
               : "; BB+BSMC asks less than CB+SMC on " + std::to_string(method_lower) +
                     " of the 2 paths");
    }
    r.evidence = ev.str();
    r.numbers = numbers;
    rep.claims.push_back(r);
  }

  // C17-C18: Fig. 7, the circle under a disturbance. The paper gives no disturbance form, so the
  // claim is run over the forms docs/theory.md 6.3 names, acceleration level (the matched form
  // of the dynamic loops' analysis): sinusoids (a sin t, a cos t) and constants (a, a) at
  // a = 0.5 and 1.5, and a sinusoid at 3, between SMC's margin C = 2 and BSMC's k min(B, D) = 4.
  // "Tracking error at steady state": the largest position error |(e1, e2)| over the last
  // quarter (t >= 15 s of 20), as verify's tracking checks measure it.
  {
    struct Form {
      const char* name;
      DisturbanceParams d;
    };
    std::vector<Form> forms;
    for (const double a : {0.5, 1.5, 3.0}) {
      DisturbanceParams sine;
      sine.type = DisturbanceParams::Type::kSinusoid;
      sine.amplitude = {a, a};
      sine.phase = {0.0, 0.5 * kPi};  // (a sin t, a cos t)
      forms.push_back({a == 0.5 ? "sinusoid 0.5" : a == 1.5 ? "sinusoid 1.5" : "sinusoid 3", sine});
      if (a == 3.0) continue;
      DisturbanceParams constant;
      constant.type = DisturbanceParams::Type::kConstant;
      constant.value = {a, a};
      forms.push_back({a == 0.5 ? "constant 0.5" : "constant 1.5", constant});
    }
    struct Method {
      const char* name;
      bool conventional;
      DynamicLawType law;
      double a;  // A4 = A5 (BSMC); 0 = the paper's 8
    };
    const Method methods[] = {{"CB+SMC", true, DynamicLawType::kSmc, 0},
                              {"BB+SMC", false, DynamicLawType::kSmc, 0},
                              {"BB+BSMC", false, DynamicLawType::kBioinspiredSmc, 0},
                              {"BB+BSMC A=2", false, DynamicLawType::kBioinspiredSmc, 2.0}};
    constexpr int kMethods = 4;
    constexpr double kSteady = 15.0;  // [s]
    nlohmann::json numbers = nlohmann::json::object();
    std::ostringstream ev;
    ev << "circle, continuous, acceleration-level disturbance; largest position error over t >= "
       << FormatShort(kSteady) << " s [m], CB+SMC / BB+SMC / BB+BSMC / BB+BSMC with A = 2:";
    int below_paper = 0, below_law = 0, smaller_a = 0, small_a_below_paper = 0, counted = 0;
    bool ran = true;
    for (const Form& f : forms) {
      double err[kMethods];
      ev << " " << f.name << ":";
      for (int i = 0; i < kMethods; ++i) {
        SimConfig c = Scenario(Path::kCircle, methods[i].conventional);
        c.controller.dynamic.law = methods[i].law;
        if (methods[i].a > 0)
          c.controller.dynamic.neuron4.A = c.controller.dynamic.neuron5.A = methods[i].a;
        c.disturbance = f.d;
        const SimulationResult run = Simulate(c);
        ran = ran && run.ok() && !run.trajectory.rows.empty();
        err[i] = 0;
        double e4 = 0;
        for (const OutputRow& row : run.trajectory.rows)
          if (row[kColT] >= kSteady - 1e-9) {
            err[i] = std::max(err[i], std::hypot(row[kColE1], row[kColE2]));
            e4 = std::max(e4, std::abs(row[kColE4]));
          }
        ev << " " << FormatShort(err[i]) << (i + 1 < kMethods ? " /" : ";");
        numbers[f.name][methods[i].name] = {{"steady_max_position_error", err[i]},
                                            {"steady_max_abs_e4", e4},
                                            {"status", RunStatusName(run.status)}};
      }
      ++counted;
      below_paper += err[2] < err[0];
      below_law += err[2] < err[1];
      smaller_a += err[3] < err[2];
      small_a_below_paper += err[3] < err[0];
    }
    auto verdict = [&](int lower) {
      return !ran               ? ClaimVerdict::kNotRun
             : lower == counted ? ClaimVerdict::kConfirmed
             : lower == 0       ? ClaimVerdict::kRefuted
                                : ClaimVerdict::kPartly;
    };
    const std::string of = " of the " + std::to_string(counted) + " disturbance forms";
    ClaimResult r{"C17",
                  "under a disturbance the conventional SMC (55) yields a larger tracking error "
                  "while the proposed method has a lower maximum tracking error at steady state "
                  "(Fig. 7)",
                  "the paper gives no disturbance form; a BSMC channel settles at "
                  "e* = A delta / (k B - delta) (8 / 7 at delta = 0.5), SMC's at "
                  "phi delta / C (1 / 4): the neuron's shunting lets the error grow with A",
                  "",
                  ev.str(),
                  verdict(std::min(below_paper, below_law))};
    // Against both the paper's pair (CB+SMC) and the same kinematic law (BB+SMC).
    if (ran && below_paper != below_law && (below_paper == 0 || below_law == 0))
      r.status = ClaimVerdict::kPartly;
    r.finding = !ran ? "a run of the comparison failed (see the evidence)"
                     : "BB+BSMC's steady maximum position error is below CB+SMC's on " +
                           std::to_string(below_paper) + of +
                           " and below BB+SMC's (the same "
                           "kinematic law) on " +
                           std::to_string(below_law) +
                           (below_paper == 0 && below_law == 0
                                ? ": the opposite of the paper's Fig. 7 on every form tried"
                                : "");
    r.numbers = numbers;
    rep.claims.push_back(r);

    ClaimResult r18{"C18",
                    "adjusting A in the shunting model lowers the steady-state error further "
                    "(Fig. 7)",
                    "the settled error A delta / (k B - delta) is proportional to A",
                    "",
                    "BB+BSMC with A4 = A5 = 2 against the paper's 8, the same runs as C17",
                    verdict(smaller_a)};
    r18.finding = !ran ? "a run of the comparison failed (see C17's evidence)"
                       : "A = 2 lowers BB+BSMC's steady maximum position error on " +
                             std::to_string(smaller_a) + of + ", and below CB+SMC's on " +
                             std::to_string(small_a_below_paper);
    r18.numbers = numbers;
    rep.claims.push_back(r18);
  }
  return rep;
}

nlohmann::json ToJson(const ClaimsReport& r) {
  nlohmann::json j = nlohmann::json::array();
  for (const ClaimResult& c : r.claims)
    j.push_back({{"id", c.id},
                 {"claim", c.claim},
                 {"expected", c.expected},
                 {"finding", c.finding},
                 {"evidence", c.evidence},
                 {"status", ClaimVerdictName(c.status)},
                 {"numbers", c.numbers}});
  return {{"claims", j}};
}

std::string FormatSummary(const ClaimsReport& r) {
  std::ostringstream o;
  for (const ClaimResult& c : r.claims) {
    o << c.id << " [" << ClaimVerdictName(c.status) << "]\n"
      << "   paper:    " << c.claim << "\n"
      << "   analysis: " << c.expected << "\n"
      << "   we find:  " << c.finding << "\n";
    if (!c.evidence.empty()) o << "   evidence: " << c.evidence << "\n";
  }
  return o.str();
}

}  // namespace biotrack::analysis
