// Sensitivities of the continuous loop (tuning/sensitivity.h): the run reproduces the plain
// Simulator's metrics, and the gradients of the trapezoid metrics match central differences of
// the plain Simulator.

#include <gtest/gtest.h>

#include <cmath>

#include "biotrack/config/config_io.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/gains.h"
#include "biotrack/tuning/sensitivity.h"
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
  ASSERT_EQ(r.status, "ok") << r.message;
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
    const double h = 1e-5 * p0;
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
      // spike; measured: the differences drift as 1/h below h = 1e-4), 5e-7 of f/p once divided
      // by 2h. Tolerance: 1e-5 relative plus 5e-6 of the scale, about 10x that budget.
      const double scale = std::abs(pv[i]) / p0;
      EXPECT_NEAR(g[i], fd, 5e-6 * scale + 1e-5 * std::abs(fd))
          << kKeys[j] << " metric " << i << " fd " << fd;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(PaperConfigs, SensitivityTest,
                         ::testing::Values("configs/paper/circle_bb_bsmc.yaml",
                                           "configs/paper/step_path_bb_bsmc.yaml"));

}  // namespace
}  // namespace biotrack::tuning
