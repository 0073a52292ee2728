// The verdict's scope (issue "one loop, one truth"): by default a PASS covers the whole deployed
// loop, the dynamic-loop checks AND the loop as configured tracking under each corner of the
// bound; --scope dynamic covers the dynamic loops alone.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "biotrack/analysis/verify.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/sim/simulator.h"
#include "test_util.h"

namespace biotrack::analysis {
namespace {

SimConfig ScopeCircle() {
  return LoadSimConfig(testing::SourcePath("configs/paper/circle_bb_bsmc.yaml"));
}

VerifyOptions Cheap(double dv, double dw, VerifyScope scope) {
  VerifyOptions o;
  o.dv = dv;
  o.dw = dw;
  o.scope = scope;
  o.compute_tracking_margin = false;
  o.check_lyapunov = false;
  return o;
}

// The largest position error over t >= 0.75 T of the config under a constant disturbance,
// recomputed from the recorded trajectory (independent of the verifier's streaming maximum).
double RecomputedError(SimConfig c, double dv, double dw) {
  c.disturbance = DisturbanceParams{};
  c.disturbance.type = DisturbanceParams::Type::kConstant;
  c.disturbance.value = {dv, dw};
  const SimulationResult r = Simulate(c);
  EXPECT_TRUE(r.ok()) << r.message;
  double worst = 0;
  for (const OutputRow& row : r.trajectory.rows)
    if (row[kColT] >= 0.75 * c.simulation.duration)
      worst = std::max(worst, std::hypot(row[kColXd] - row[kColX], row[kColYd] - row[kColY]));
  return worst;
}

TEST(VerifyScope, DynamicLoopsHoldButTheRobotLosesThePath) {
  // The paper's gains hold (1, 1) in the dynamic loops (margin k4 min(B4, D4) = 4 > 1), but the
  // settled velocity error A4 delta / (k4 B4 - delta) = 8/3 m/s loses the circle.
  const SimConfig c = ScopeCircle();
  const VerifyReport loop = Verify(c, Cheap(1.0, 1.0, VerifyScope::kLoop));
  EXPECT_FALSE(loop.pass);
  ASSERT_EQ(loop.FailedChecks(), std::vector<VerifyCheck>{VerifyCheck::kTrackingAtBound});
  const VerifyReport dyn = Verify(c, Cheap(1.0, 1.0, VerifyScope::kDynamic));
  EXPECT_TRUE(dyn.pass) << (dyn.reasons.empty() ? "" : dyn.reasons[0]);
  EXPECT_FALSE(dyn.tracking_at_bound.in_verdict);
  EXPECT_FALSE(dyn.warnings.empty());  // the console says what the dynamic scope leaves out
  // Four distinct corners, each the recorded run's error (same run, same grid: to rounding).
  ASSERT_EQ(loop.tracking_at_bound.corners.size(), 4u);
  for (const CornerTracking& k : loop.tracking_at_bound.corners) {
    EXPECT_FALSE(k.holds);
    EXPECT_NEAR(k.max_position_error, RecomputedError(c, k.delta[0], k.delta[1]), 1e-12);
  }
  const nlohmann::json j = ToJson(loop);
  EXPECT_EQ(j["scope"], "loop");
  EXPECT_EQ(j["failed_checks"][0], "tracking_at_bound");
  EXPECT_EQ(j["tracking_at_bound"]["corners"].size(), 4u);
}

TEST(VerifyScope, CornersCollapseWhereTheBoundIsZero) {
  const SimConfig c = ScopeCircle();
  EXPECT_EQ(CheckTrackingAtBound(c, 0.0, 0.0, 0.1).corners.size(), 1u);
  EXPECT_EQ(CheckTrackingAtBound(c, 0.5, 0.0, 0.1).corners.size(), 2u);
  // Undisturbed, the paper's circle tracks (the ramp's transient is over by t = 15 s).
  const TrackingAtBound t = CheckTrackingAtBound(c, 0.0, 0.0, 0.1);
  EXPECT_TRUE(t.holds()) << t.corners[0].max_position_error;
}

TEST(VerifyScope, ToleranceFromTheConfigUnlessGiven) {
  SimConfig c = ScopeCircle();
  // A tolerance beyond the worst corner's error passes the loop scope at (1, 1).
  c.verification.tracking_tolerance = 50.0;
  EXPECT_TRUE(Verify(c, Cheap(1.0, 1.0, VerifyScope::kLoop)).pass);
  VerifyOptions o = Cheap(1.0, 1.0, VerifyScope::kLoop);
  o.tracking_tolerance = 0.1;  // the command line wins
  EXPECT_FALSE(Verify(c, o).pass);
  EXPECT_THROW(ParseScope("everything"), InputError);
}

}  // namespace
}  // namespace biotrack::analysis
