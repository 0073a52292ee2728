// Torque allocation and the plant's input matrix (docs/theory.md 1.2-1.3, claim C1).
#include "biotrack/model/robot.h"

#include <gtest/gtest.h>

namespace biotrack {
namespace {

TEST(Robot, AllocationInvertsTheInputMatrixExactly) {
  // Claim C1: tau from (a_v, a_w) by (57)-(58) maps back through Mbar^-1 Bbar to (a_v, a_w).
  // 1e-15 relative: a handful of roundings in products of O(1) numbers.
  for (const RobotParams& p : {RobotParams{}, RobotParams{12.0, 0.7, 0.31, 0.08, kInf}}) {
    for (auto [av, aw] : {std::pair{0.7, -1.3}, std::pair{-4.0, 25.0}, std::pair{0.0, 0.0}}) {
      const WheelTorques<double> tau = AllocateTorques(p, av, aw);
      const BodyAccel<double> a = TorqueToAccel(p, tau);
      EXPECT_NEAR(a.v, av, 1e-15 * (1 + std::abs(av)));
      EXPECT_NEAR(a.omega, aw, 1e-14 * (1 + std::abs(aw)));
    }
  }
}

TEST(Robot, PaperNumbers) {
  // docs/theory.md 1.2: v' = 0.4 (tau_l + tau_r), w' = 20 (tau_r - tau_l); docs/theory.md 1.3: m r
  // / 2 = 1.25 and I r / (2 l) = 0.025. Exact in binary up to one rounding.
  const RobotParams p;
  const BodyAccel<double> a = TorqueToAccel(p, WheelTorques<double>{1.0, 3.0});
  EXPECT_DOUBLE_EQ(a.v, 0.4 * 4.0);
  EXPECT_DOUBLE_EQ(a.omega, 20.0 * 2.0);
  const WheelTorques<double> t = AllocateTorques(p, 1.0, 0.0);
  EXPECT_DOUBLE_EQ(t.left, 1.25);
  EXPECT_DOUBLE_EQ(t.right, 1.25);
  const WheelTorques<double> r = AllocateTorques(p, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(r.right, 0.025);
  EXPECT_DOUBLE_EQ(r.left, -0.025);
}

TEST(Robot, SaturationClipsEachWheel) {
  RobotParams p;
  p.torque_limit = 2.0;
  const WheelTorques<double> s = SaturateTorques(p, WheelTorques<double>{-7.0, 1.5});
  EXPECT_EQ(s.left, -2.0);
  EXPECT_EQ(s.right, 1.5);
}

}  // namespace
}  // namespace biotrack
