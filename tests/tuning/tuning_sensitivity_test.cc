// Sensitivities of the continuous loop (tuning/internal/sensitivity.h): the run reproduces the
// plain Simulator's metrics, and the gradients of the trapezoid metrics match central differences
// of the plain Simulator.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "biotrack/config/config_io.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/internal/gains.h"
#include "biotrack/tuning/internal/sensitivity.h"
#include "biotrack/tuning/problem.h"
#include "test_util.h"

namespace biotrack::tuning {
namespace {

// The 13 gains of the paper problem, on the circle and the step path (which has a reference
// jump, so a breakpoint restart with sensitivities carried across it).
const char* kKeys[] = {"controller.kinematic.k1",        "controller.kinematic.k2",
                       "controller.kinematic.k3",        "controller.kinematic.neuron1.A",
                       "controller.kinematic.neuron1.B", "controller.kinematic.neuron2.A",
                       "controller.kinematic.neuron2.B", "controller.dynamic.k4",
                       "controller.dynamic.k5",          "controller.dynamic.neuron4.A",
                       "controller.dynamic.neuron4.B",   "controller.dynamic.neuron5.A",
                       "controller.dynamic.neuron5.B"};

std::vector<std::vector<int>> Slots() {
  std::vector<std::vector<int>> slots;
  for (const char* k : kKeys) {
    std::vector<int> s{GainSlotOfKey(k)};
    // B drives D too (the tie of the paper problem): B = D is kept under differentiation.
    const std::string key = k;
    if (key.back() == 'B') s.push_back(GainSlotOfKey(key.substr(0, key.size() - 1) + "D"));
    slots.push_back(s);
  }
  return slots;
}

void SetGain(SimConfig* c, const std::vector<int>& slots, double v) {
  for (int s : slots) GainField(c->controller, s) = v;
}

std::vector<double> MetricVector(const Metrics& m) {
  return {m.ise.e1, m.ise.e2, m.ise.e3,         m.iae.e1,
          m.iae.e2, m.iae.e3, m.control_energy, m.torque_total_variation};
}
std::vector<double> GradientVector(const SensitivityResult& r, size_t j) {
  return {r.d_ise[0][j], r.d_ise[1][j], r.d_ise[2][j],         r.d_iae[0][j],
          r.d_iae[1][j], r.d_iae[2][j], r.d_control_energy[j], r.d_torque_total_variation[j]};
}

class SensitivityTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SensitivityTest, MetricsAndGradientsMatchThePlainSimulator) {
  SimConfig c =
      LoadSimConfig(testing::SourcePath(GetParam()),
                    {ParseOverride("simulation.duration=10"),
                     ParseOverride("simulation.rtol=1e-12"), ParseOverride("simulation.atol=1e-14"),
                     ParseOverride("disturbance={type: sinusoid, amplitude: [0.3, 0.2], "
                                   "frequency: [1.3, 0.7]}")});
  const std::vector<std::vector<int>> slots = Slots();
  SensitivitySimulator sens;
  const SensitivityResult r = sens.Run(c, slots, {});
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  const SimulationResult plain = Simulate(c);
  ASSERT_TRUE(plain.ok());
  // The two runs integrate the same ODE to rtol 1e-12 under the same error test (on the states;
  // the sensitivities do not enter it by default): the metrics agree to ~1e-11 relative;
  // 1e-9 leaves room for error accumulation over 1000 samples.
  const std::vector<double> mv = MetricVector(r.metrics), pv = MetricVector(plain.metrics);
  for (size_t i = 0; i < mv.size(); ++i)
    EXPECT_NEAR(mv[i], pv[i], 1e-9 * std::abs(pv[i]) + 1e-14) << i;

  for (size_t j = 0; j < slots.size(); ++j) {
    const double p0 = GainField(c.controller, slots[j][0]);
    // Step 1e-5 relative. Error budget of the central difference: truncation h^2/6 f''' ~ 1e-10
    // relative for the smooth metrics; the IAE and the total variation are only piecewise
    // smooth (|e| at zero crossings), which adds an O(h) error, ~1e-6 relative here (measured:
    // it shrinks in proportion to h); the integrator's error (rtol 1e-12) amplified by 1/h is
    // ~1e-7 of f/p. The sensitivities themselves are accurate to ~1e-7 relative here.
    // The mismatched plant with friction: its plain runs carry more integrator noise (measured
    // with `biotrack evaluate`: the difference quotient for neuron5.B scatters by 4e-5 relative
    // at 1e-5 and by 7e-5 at 1e-6, but agrees with the sensitivity to 2e-8 at 1e-4, where the
    // truncation is still ~1e-8), so it takes the larger step.
    const bool plant = std::string(GetParam()).find("plant") != std::string::npos;
    const double h = (plant ? 1e-4 : 1e-5) * p0;
    SimConfig cp = c, cm = c;
    SetGain(&cp, slots[j], p0 + h);
    SetGain(&cm, slots[j], p0 - h);
    const std::vector<double> fp = MetricVector(Simulate(cp).metrics),
                              fm = MetricVector(Simulate(cm).metrics);
    const std::vector<double> g = GradientVector(r, j);
    for (size_t i = 0; i < g.size(); ++i) {
      const double fd = (fp[i] - fm[i]) / (2 * h);
      // Scale: the metric's own size over the parameter's (a relative sensitivity of 1). The
      // plain run's own error is ~1e-11 of f after the step path's jump at 8 s (the torque
      // spike; measured under variant A's larger jump, a bound for the shipped C's: the
      // differences drift as 1/h below h = 1e-4), 5e-7 of f/p once divided
      // by 2h. Tolerance: 1e-5 relative plus 5e-6 of the scale, about 10x that budget.
      const double scale = std::abs(pv[i]) / p0;
      EXPECT_NEAR(g[i], fd, 5e-6 * scale + 1e-5 * std::abs(fd))
          << kKeys[j] << " metric " << i << " fd " << fd;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(PaperConfigs, SensitivityTest,
                         ::testing::Values("configs/paper/circle_bb_bsmc.yaml",
                                           "configs/paper/step_path_bb_bsmc.yaml",
                                           // a plant heavier than the model, with friction
                                           "configs/plant/circle_heavier_plant.yaml"));

}  // namespace
}  // namespace biotrack::tuning

namespace biotrack::tuning {
namespace {

// The evaluator's gradients (what `biotrack evaluate --gradient` prints and the local phase
// uses) against central differences of its plain evaluations, on a two-scenario problem over
// the paper problem's 13 gains with ties, at tight integrator tolerances.
TEST(TuningEvaluatorGradient, CostAndSmoothConstraintsMatchCentralDifferences) {
  const std::string dir = testing::TempDir("tuning_evaluator_gradient");
  const std::string path = dir + "/problem.yaml";
  std::ofstream(path) << "base: " << testing::SourcePath("configs/paper/circle_bb_bsmc.yaml") << R"(
scenarios:
  - {name: circle, set: {simulation: {duration: 4.0, rtol: 1.0e-12, atol: 1.0e-14}}}
  - name: line
    set:
      simulation: {duration: 4.0, rtol: 1.0e-12, atol: 1.0e-14}
      reference: {type: line, start: [0.0, 1.0], velocity: [1.0, 0.0]}
      disturbance: {type: sinusoid, amplitude: [0.5, 0.3], frequency: [1.0, 2.0]}
parameters:
  controller.kinematic.k1: [0.2, 5.0]
  controller.kinematic.k2: [0.2, 10.0]
  controller.kinematic.k3: [0.2, 10.0]
  controller.kinematic.neuron1.A: [0.5, 20.0]
  controller.kinematic.neuron1.B: [0.5, 10.0]
  controller.kinematic.neuron2.A: [0.5, 20.0]
  controller.kinematic.neuron2.B: [0.5, 10.0]
  controller.dynamic.k4: [0.2, 10.0]
  controller.dynamic.k5: [0.2, 10.0]
  controller.dynamic.neuron4.A: [0.5, 30.0]
  controller.dynamic.neuron4.B: [0.5, 10.0]
  controller.dynamic.neuron5.A: [0.5, 30.0]
  controller.dynamic.neuron5.B: [0.5, 10.0]
tie:
  controller.kinematic.neuron1.D: controller.kinematic.neuron1.B
  controller.kinematic.neuron2.D: controller.kinematic.neuron2.B
  controller.dynamic.neuron4.D: controller.dynamic.neuron4.B
  controller.dynamic.neuron5.D: controller.dynamic.neuron5.B
objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}, iae: {e3: 0.5}, control_energy: 0.01}
constraints: {max_linear_velocity: 3.5, max_torque: 20.0, disturbance_bound: [1.0, 1.0]}
)";
  const TuningProblem p = LoadTuningProblem(path);
  Evaluator ev(p, 1);
  // A point away from the base gains, inside the box.
  const std::vector<double> x = {1.3, 1.7, 2.5, 3.0, 1.5, 5.0, 2.5, 2.0, 1.5, 6.0, 3.0, 7.0, 2.5};
  const Evaluation g = ev.Evaluate(x, true);
  const Evaluation f = ev.Evaluate(x, false);
  ASSERT_TRUE(g.all_ok && f.all_ok);
  // Same ODE, same error test, rtol 1e-12: the sensitivity run's cost is the plain one's to
  // ~1e-11 relative.
  EXPECT_NEAR(g.cost, f.cost, 1e-9 * f.cost);
  for (size_t j = 0; j < x.size(); ++j) {
    // h = 1e-5 relative; error budget as in SensitivityTest (kinks of |e| in the IAE O(h),
    // integrator noise ~1e-11 f amplified by 1/2h): tolerance 2e-5 relative plus 5e-6 f/x.
    const double h = 1e-5 * x[j];
    std::vector<double> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const Evaluation ep = ev.Evaluate(xp, false), em = ev.Evaluate(xm, false);
    const double fd = (ep.cost - em.cost) / (2 * h);
    EXPECT_NEAR(g.gradient[j], fd, 2e-5 * std::abs(fd) + 5e-6 * f.cost / x[j])
        << p.parameters[j].key;
    for (size_t i = 0; i < g.constraints.size(); ++i) {
      const double cfd = (ep.constraints[i].smooth - em.constraints[i].smooth) / (2 * h);
      // The smooth maxima are smooth (log-sum-exp) but dominated by a few samples near the
      // peak; same budget, scaled by the constraint's value.
      EXPECT_NEAR(g.constraints[i].smooth_gradient[j], cfd,
                  2e-5 * std::abs(cfd) + 5e-6 * std::abs(f.constraints[i].smooth) / x[j])
          << g.constraints[i].name << " / " << p.parameters[j].key;
    }
  }
}

}  // namespace
}  // namespace biotrack::tuning

namespace biotrack::tuning {
namespace {

// The two integration paths of SensitivitySimulator on the paper circle with a disturbance:
// Adams (states and sensitivities as one ODE, the sensitivities outside the error test) and BDF
// (CVODES's staggered sensitivities). The smooth metrics (ISE, control energy) against central
// differences of the plain Simulator to 1e-6 relative: at rtol 1e-12 and step h = 1e-4 p the
// truncation error of the difference is ~h^2 f'''/6 ~ 1e-8 of f'h, the plain runs' own error
// ~1e-12 f amplified by 1/2h is ~5e-9 of f/p; the sensitivities' error (not controlled) is what
// this bounds. 1e-6 relative plus 1e-8 of f/p (derivatives near zero). BDF (orders <= 5, a
// modified Newton corrector) integrates the plain runs less precisely at the same rtol: their
// differences scatter by up to ~4e-6 relative here, 1.5e-5 on the smallest ISE(e2) derivative
// (measured), so 3e-5 relative and 1e-6 f/p.
class SensitivityMethodTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SensitivityMethodTest, SmoothMetricGradientsMatchCentralDifferencesToOnePpm) {
  SimConfig c =
      LoadSimConfig(testing::SourcePath("configs/paper/circle_bb_bsmc.yaml"),
                    {ParseOverride("simulation.duration=6"), ParseOverride("simulation.rtol=1e-12"),
                     ParseOverride("simulation.atol=1e-14"),
                     ParseOverride(std::string("simulation.method=") + GetParam()),
                     ParseOverride("disturbance={type: sinusoid, amplitude: [0.3, 0.2], "
                                   "frequency: [1.3, 0.7]}")});
  const std::vector<std::vector<int>> slots = Slots();
  SensitivitySimulator sens;
  const SensitivityResult r = sens.Run(c, slots, {});
  ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
  const SimulationResult plain = Simulate(c);
  ASSERT_TRUE(plain.ok());
  const std::vector<double> pv = MetricVector(plain.metrics);
  const size_t smooth[] = {0, 1, 2, 6};  // ISE e1, e2, e3; control energy
  for (size_t j = 0; j < slots.size(); ++j) {
    const double p0 = GainField(c.controller, slots[j][0]);
    const double h = 1e-4 * p0;
    SimConfig cp = c, cm = c;
    SetGain(&cp, slots[j], p0 + h);
    SetGain(&cm, slots[j], p0 - h);
    const std::vector<double> fp = MetricVector(Simulate(cp).metrics),
                              fm = MetricVector(Simulate(cm).metrics);
    const std::vector<double> g = GradientVector(r, j);
    for (size_t i : smooth) {
      const double fd = (fp[i] - fm[i]) / (2 * h);
      const bool bdf = std::string(GetParam()) == "bdf";
      EXPECT_NEAR(g[i], fd,
                  (bdf ? 3e-5 : 1e-6) * std::abs(fd) + (bdf ? 1e-6 : 1e-8) * std::abs(pv[i]) / p0)
          << GetParam() << " " << kKeys[j] << " metric " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, SensitivityMethodTest, ::testing::Values("adams", "bdf"));

}  // namespace
}  // namespace biotrack::tuning

namespace biotrack::tuning {
namespace {

// Stiff gains (a point of the paper problem's box: neuron4.A = 29.5, k2 = 9.1) at the default
// tolerances, where the fixed-point corrector's step is limited by the fast modes and a state
// correction can be small while the sensitivities' is not: the gradient of the ISE must still
// match central differences of plain runs at tight tolerances. Tolerance: the sensitivities at
// rtol 1e-8 (their step sequence is the states', without error control on S) agree with these
// differences to 5e-6 of the largest component (measured; the differences' own error at rtol
// 1e-11 and h = 1e-5 p is ~1e-6 of it), so 1e-4 of the largest component. A corrector that
// stops early on the sensitivities is off by 1e47 here (measured with the test disabled).
TEST(SensitivityStiffGains, DefaultToleranceGradientMatchesTightCentralDifferences) {
  const char* values[] = {"4.85727", "9.11038", "3.08143",  "5.4415",  "5.0316",
                          "2.45252", "6.69448", "0.588278", "0.30296", "29.4862",
                          "3.30772", "18.0988", "4.77352"};
  const std::vector<std::vector<int>> slots = Slots();
  for (const char* path :
       {"configs/paper/circle_bb_bsmc.yaml", "configs/paper/step_path_bb_bsmc.yaml"}) {
    std::vector<Override> o;
    for (size_t j = 0; j < slots.size(); ++j) {
      o.push_back(ParseOverride(std::string(kKeys[j]) + "=" + values[j]));
      const std::string key = kKeys[j];
      if (key.back() == 'B')
        o.push_back(ParseOverride(key.substr(0, key.size() - 1) + "D=" + values[j]));
    }
    SimConfig c = LoadSimConfig(testing::SourcePath(path), o);
    c.simulation.rtol = 1e-8;
    c.simulation.atol = 1e-10;
    SensitivitySimulator sens;
    const SensitivityResult r = sens.Run(c, slots, {});
    ASSERT_EQ(r.status, RunStatus::kOk) << r.message;
    SimConfig tight = c;
    tight.simulation.rtol = 1e-11;
    tight.simulation.atol = 1e-13;
    std::vector<double> fd(slots.size());
    double largest = 0;
    for (size_t j = 0; j < slots.size(); ++j) {
      const double p0 = GainField(c.controller, slots[j][0]), h = 1e-5 * p0;
      SimConfig cp = tight, cm = tight;
      SetGain(&cp, slots[j], p0 + h);
      SetGain(&cm, slots[j], p0 - h);
      const std::vector<double> mp = MetricVector(Simulate(cp).metrics),
                                mm = MetricVector(Simulate(cm).metrics);
      double up = 0, down = 0;
      for (size_t i = 0; i < 3; ++i) {  // ISE of e1, e2, e3
        up += mp[i];
        down += mm[i];
      }
      fd[j] = (up - down) / (2 * h);
      largest = std::max(largest, std::abs(fd[j]));
    }
    for (size_t j = 0; j < slots.size(); ++j) {
      const double g = r.d_ise[0][j] + r.d_ise[1][j] + r.d_ise[2][j];
      EXPECT_NEAR(g, fd[j], 1e-4 * largest) << path << " " << kKeys[j];
    }
  }
}

}  // namespace
}  // namespace biotrack::tuning

namespace biotrack::tuning {
namespace {

// One divergence rule for the plain and the sensitivity runs (sim/closed_loop.h StateDiverged):
// over 60 s of the paper circle the unwrapped heading reaches ~60 rad, beyond a threshold of 50
// that every other state stays under; the heading diverges only when not finite, so both runs
// end ok with the same metrics (it used to be "ok" without gradients and "diverged" with them).
TEST(SensitivityDivergence, TheUnwrappedHeadingIsExemptInBothDrivers) {
  const SimConfig c = LoadSimConfig(testing::SourcePath("configs/paper/circle_bb_bsmc.yaml"),
                                    {ParseOverride("simulation.duration=60"),
                                     ParseOverride("simulation.divergence_threshold=50")});
  const SimulationResult plain = Simulate(c);
  ASSERT_EQ(plain.status, RunStatus::kOk) << plain.message;
  ASSERT_GT(std::abs(plain.trajectory.rows.back()[kColTheta]), 50.0);  // the premise
  SensitivitySimulator sens;
  const SensitivityResult r = sens.Run(c, {{0}}, {});
  EXPECT_EQ(r.status, RunStatus::kOk) << r.message;
  // The same ODE under the same error test at the config's tolerances (rtol 3e-11): the ISE
  // agrees to ~1e-9 relative over 60 s.
  EXPECT_NEAR(r.metrics.ise.e1, plain.metrics.ise.e1, 1e-7 * plain.metrics.ise.e1);
  // A state beyond the threshold still diverges in both: the position soon exceeds 0.5 m.
  const SimConfig low = LoadSimConfig(testing::SourcePath("configs/paper/circle_bb_bsmc.yaml"),
                                      {ParseOverride("simulation.divergence_threshold=0.5")});
  EXPECT_EQ(Simulate(low).status, RunStatus::kDiverged);
  EXPECT_EQ(sens.Run(low, {{0}}, {}).status, RunStatus::kDiverged);
}

}  // namespace
}  // namespace biotrack::tuning
