// The deployed controller (runtime/controller.h): closed forms of one step, the exact neuron
// hold, refusal of bad input, reset, the two stages apart, no allocation per step, and the
// sampled simulator's torques reproduced from its own trajectory.
#include "biotrack/runtime/controller.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <map>
#include <new>
#include <set>

#include "biotrack/config/build.h"
#include "biotrack/config/config_io.h"
#include "biotrack/deploy/from_header.h"
#include "biotrack/runtime/parameter_table.h"
#include "biotrack/sim/simulator.h"
#include "runtime/data/waypoints_asif_aesif_gains.h"
#include "test_util.h"

// Every heap allocation of this test binary is counted while g_counting is set. The replaced
// operators pair malloc with free; GCC, seeing both inlined, warns of a mismatch that is not one.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
int* volatile g_sink = nullptr;
}  // namespace
void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace biotrack::runtime {
namespace {

using testing::SourcePath;

ControllerParams FromConfig(const SimConfig& c) {
  return ControllerParamsFromConfig(c, BuildReference(c.reference, c.base_dir));
}

SimConfig Paper(const std::string& name) {
  return LoadSimConfig(SourcePath("configs/paper/" + name));
}

// The filters' order (config/estimation.h): the pose filter predicts with the velocity
// estimate of the previous sample, not the current one. The pose filter trusts its model almost
// completely (W = 1e-14, N = 1): its gain is about P / N ~ 1e-13, so the estimate is the
// prediction to ~1e-13 m. The velocity filter is off, so v_hat_k is the measurement z_v,k: 2 at
// k = 0 and 5 at k = 1.

// A sampled loop (dt = 0.01 s) with the two filters of the given types, otherwise the defaults.
SimConfig SampledEstimationConfig(FilterConfig::Type velocity, FilterConfig::Type pose) {
  SimConfig c;
  c.simulation.mode = SimulationConfig::Mode::kSampled;
  c.simulation.sample_time = 0.01;
  c.estimation.enabled = true;
  c.estimation.velocity_filter.type = velocity;
  c.estimation.pose_filter.type = pose;
  return c;
}

TEST(RuntimeController, PosePredictionUsesTheVelocityEstimateOfThePreviousSample) {
  SimConfig c = SampledEstimationConfig(FilterConfig::Type::kNone, FilterConfig::Type::kEkf);
  c.estimation.pose_filter.process_cov = Eigen::Matrix3d::Identity() * 1e-14;
  c.estimation.pose_filter.meas_cov = Eigen::Matrix3d::Identity();
  Controller ctl(FromConfig(c));
  WheelTorques<double> tau;
  ASSERT_EQ(ctl.Step(0.0, Measurement{{0.0, 0.0, 0.0}, {2.0, 0.0}}, &tau), Status::kOk);
  // k = 0 predicts with zero inputs: the pose stays at the initial state (the origin).
  EXPECT_NEAR(ctl.estimate().pose.x, 0.0, 1e-12);
  EXPECT_EQ(ctl.estimate().velocity.v, 2.0);  // type none passes the measurement through
  ASSERT_EQ(ctl.Step(0.01, Measurement{{0.0, 0.0, 0.0}, {5.0, 0.0}}, &tau), Status::kOk);
  // x_1 = x_0 + v_hat_0 dt = 2 * 0.01 (the current estimate, 5, would give 0.05).
  EXPECT_NEAR(ctl.estimate().pose.x, 0.02, 1e-12);
}

// A dropout (Measurement::has_velocity / has_pose false): the KF's estimate is its prediction,
// q_k = q_(k-1) + Gamma tau_(k-1) with Gamma = dt [[1/(m r), 1/(m r)], [-l/(I r), l/(I r)]] (no
// friction, no fault), and its covariance grows by W; the pose filter likewise predicts
// p_k = p_(k-1) + (v cos(theta), v sin(theta), omega) dt; without a filter the last value holds.
TEST(RuntimeController, ADropoutPredictsWithTheFilterAndHoldsWithout) {
  SimConfig c = SampledEstimationConfig(FilterConfig::Type::kKf, FilterConfig::Type::kEkf);
  Controller ctl(FromConfig(c));
  const RobotParams& rb = c.robot;
  WheelTorques<double> tau;
  Measurement none;
  none.has_pose = none.has_velocity = false;
  EXPECT_EQ(ctl.Step(0.0, none, &tau), Status::kNoMeasurement);  // nothing to start from
  ASSERT_EQ(ctl.Step(0.0, Measurement{{0.1, 2.0, 0.05}, {0.3, 0.1}}, &tau), Status::kOk);
  for (int k = 1; k <= 3; ++k) {
    const Measurement before = ctl.estimate();
    const WheelTorques<double> held = ctl.torque();
    none.pose = {1e300, -1e300, 7.0};  // not read: a missing group's values are ignored
    ASSERT_EQ(ctl.Step(0.01 * k, none, &tau), Status::kOk);
    const double dt = 0.01, mr = rb.mass * rb.wheel_radius, ir = rb.inertia * rb.wheel_radius;
    const double v = before.velocity.v + dt * (held.left + held.right) / mr;
    const double w = before.velocity.omega + dt * rb.half_track * (held.right - held.left) / ir;
    // Rounding of O(1) sums: a few ulps.
    EXPECT_NEAR(ctl.estimate().velocity.v, v, 1e-14) << k;
    EXPECT_NEAR(ctl.estimate().velocity.omega, w, 1e-14) << k;
    // The pose prediction takes the previous call's velocity estimate.
    const Pose& p = before.pose;
    EXPECT_NEAR(ctl.estimate().pose.x, p.x + before.velocity.v * std::cos(p.theta) * dt, 1e-14);
    EXPECT_NEAR(ctl.estimate().pose.y, p.y + before.velocity.v * std::sin(p.theta) * dt, 1e-14);
    EXPECT_NEAR(ctl.estimate().pose.theta, p.theta + before.velocity.omega * dt, 1e-14);
    EXPECT_FALSE(ctl.velocity_switched() || ctl.pose_switched());
  }
  // Without filters the estimate is the last value the controller acted on.
  c.estimation.velocity_filter.type = FilterConfig::Type::kNone;
  c.estimation.pose_filter.type = FilterConfig::Type::kNone;
  Controller raw(FromConfig(c));
  ASSERT_EQ(raw.Step(0.0, Measurement{{0.1, 2.0, 0.05}, {0.3, 0.1}}, &tau), Status::kOk);
  Measurement half{{0.2, 2.1, 0.06}, {0.0, 0.0}};
  half.has_velocity = false;
  ASSERT_EQ(raw.Step(0.01, half, &tau), Status::kOk);
  EXPECT_EQ(raw.estimate().velocity.v, 0.3);
  EXPECT_EQ(raw.estimate().velocity.omega, 0.1);
  EXPECT_EQ(raw.estimate().pose.x, 0.2);
  // A present group is still checked.
  half.pose.x = NAN;
  EXPECT_EQ(raw.Step(0.02, half, &tau), Status::kNonFiniteMeasurement);
}

// CB + SMC, no saturation, on a line reference: one step by hand from the paper's formulas.
TEST(RuntimeController, FirstStepOfCbSmcMatchesTheFormulas) {
  ControllerParams p;
  p.structure = {KinematicLawType::kBackstepping, Neuron2Input::kE3, DynamicLawType::kSmc, 0.0};
  p.gains.kinematic = {1.5, 2.0, 3.0, {}, {}};
  p.gains.dynamic.C4 = 2.0;
  p.gains.dynamic.C5 = 3.0;
  p.gains.dynamic.phi4 = 0.5;
  p.gains.dynamic.phi5 = 0.25;
  p.robot = {4.0, 0.2, 0.3, 0.1, kInf};
  p.reference = std::make_shared<LineReference>(0.0, 1.0, 0.8, 0.0);  // v_d = 0.8, theta_d = 0
  Controller c(p);
  const Measurement z{{0.1, 0.6, 0.2}, {0.3, -0.1}};
  WheelTorques<double> tau;
  ASSERT_EQ(c.Step(0.0, z, &tau), Status::kOk);
  // Errors (paper eq. 8), rates (eq. 9), CB (eqs. 43-44 and their derivatives), SMC (55-56),
  // allocation (model/robot.h). Tolerance: a few ulps of the O(1) torques.
  const double th = 0.2, ex = 0.0 - 0.1, ey = 1.0 - 0.6, vd = 0.8, v = 0.3, w = -0.1;
  const double e1 = std::cos(th) * ex + std::sin(th) * ey;
  const double e2 = -std::sin(th) * ex + std::cos(th) * ey;
  const double e3 = -th;
  const double e1d = w * e2 - v + vd * std::cos(e3), e2d = -w * e1 + vd * std::sin(e3);
  const double e3d = -w;
  const double sinc = std::sin(e3) / e3;
  const double dsinc = (e3 * std::cos(e3) - std::sin(e3)) / (e3 * e3);
  const double vr = 1.5 * e1 + vd * std::cos(e3);
  const double wr = 2.0 * e3 + 3.0 * vd * e2 * sinc;
  const double vr_dot = 1.5 * e1d - vd * std::sin(e3) * e3d;
  const double wr_dot = 2.0 * e3d + 3.0 * (e2d * vd * sinc + e2 * vd * dsinc * e3d);
  auto sat = [](double x) { return x > 1 ? 1.0 : x < -1 ? -1.0 : x; };
  const double av = vr_dot + 2.0 * sat((vr - v) / 0.5);
  const double aw = wr_dot + 3.0 * sat((wr - w) / 0.25);
  const double cv = 0.5 * 4.0 * 0.1, cw = 0.5 * 0.2 * 0.1 / 0.3;
  EXPECT_NEAR(tau.left, cv * av - cw * aw, 1e-14);
  EXPECT_NEAR(tau.right, cv * av + cw * aw, 1e-14);
}

// BB + BSMC: between two calls each neuron follows the exact hold with the input of the first
// call: s(dt) = s_inf + (0 - s_inf) exp(-(A + |e|) dt), s_inf = B e / (A + |e|) (D for e < 0).
TEST(RuntimeController, NeuronsAdvanceByTheExactHoldAndUseElapsedTimeOnAMissedSample) {
  SimConfig cfg = Paper("circle_bb_bsmc.yaml");
  cfg.controller.kinematic.neuron1 = {3.0, 1.5, 0.7};  // B != D
  cfg.controller.dynamic.neuron4 = {6.0, 2.0, 5.0};
  ValidateSimConfig(&cfg);
  Controller c(FromConfig(cfg));
  const double dt = c.period();
  const Measurement z{{0.2, -0.3, 0.1}, {0.0, 0.0}};
  WheelTorques<double> tau;
  ASSERT_EQ(c.Step(0.0, z, &tau), Status::kOk);
  const double e1 = c.signals().e.e1, e4 = c.signals().e4;
  auto hold = [](double A, double B, double D, double e, double h) {
    const double s_inf = (e >= 0 ? B : D) * e / (A + std::abs(e));
    return s_inf - s_inf * std::exp(-(A + std::abs(e)) * h);
  };
  ASSERT_EQ(c.Step(dt, z, &tau), Status::kOk);
  // Tolerance: the closed form evaluated in another order, a few ulps of |s| <= max(B, D).
  EXPECT_NEAR(c.s1(), hold(3.0, 1.5, 0.7, e1, dt), 1e-15);
  EXPECT_NEAR(c.s4(), hold(6.0, 2.0, 5.0, e4, dt), 1e-15);
  // A missed sample: the next call 3.2 periods later holds over the 3.2 periods that elapsed.
  Controller m(FromConfig(cfg));
  ASSERT_EQ(m.Step(0.0, z, &tau), Status::kOk);
  ASSERT_EQ(m.Step(3.2 * dt, z, &tau), Status::kOk);
  EXPECT_NEAR(m.s1(), hold(3.0, 1.5, 0.7, e1, 3.2 * dt), 1e-15);
  EXPECT_NEAR(m.s4(), hold(6.0, 2.0, 5.0, e4, 3.2 * dt), 1e-15);
}

// A refused call changes nothing: the run after it is the run without it, bit for bit.
TEST(RuntimeController, BadInputIsRefusedAndChangesNothing) {
  SimConfig cfg = Paper("estimation_normal_asif_aesif.yaml");
  Controller a(FromConfig(cfg)), b(FromConfig(cfg));
  const double dt = a.period();
  const double nan = std::nan("");
  WheelTorques<double> ta, tb;
  for (int k = 0; k < 200; ++k) {
    const double t = k * dt;
    const Measurement z{{0.01 * k, 0.02 * std::sin(0.1 * k), 0.01}, {0.5, 0.05 * std::cos(k)}};
    if (k == 50 || k == 120) {
      const WheelTorques<double> before = tb;
      Measurement bad = z;
      bad.velocity.omega = nan;
      EXPECT_EQ(b.Step(t, bad, &tb), Status::kNonFiniteMeasurement);
      bad = z;
      bad.pose.x = std::numeric_limits<double>::infinity();
      EXPECT_EQ(b.Step(t, bad, &tb), Status::kNonFiniteMeasurement);
      EXPECT_EQ(b.Step(t - dt, z, &tb), Status::kTimeNotAdvancing);  // the last accepted time
      EXPECT_EQ(b.Step(nan, z, &tb), Status::kNonFiniteTime);
      DesiredMotion d;
      d.v = nan;
      EXPECT_EQ(b.StepDesired(t, z, d, &tb), Status::kNonFiniteDesired);
      EXPECT_EQ(tb.left, before.left);  // the previous command is held
      EXPECT_EQ(tb.right, before.right);
    }
    ASSERT_EQ(a.Step(t, z, &ta), Status::kOk);
    ASSERT_EQ(b.Step(t, z, &tb), Status::kOk);
    ASSERT_EQ(ta.left, tb.left) << k;
    ASSERT_EQ(ta.right, tb.right) << k;
  }
  // Reset: the same inputs again give the same torques as a fresh controller.
  b.Reset();
  Controller fresh(FromConfig(cfg));
  for (int k = 0; k < 20; ++k) {
    const Measurement z{{0.01 * k, 0.0, 0.0}, {0.4, 0.0}};
    ASSERT_EQ(b.Step(k * dt, z, &tb), Status::kOk);
    ASSERT_EQ(fresh.Step(k * dt, z, &ta), Status::kOk);
    ASSERT_EQ(ta.left, tb.left);
    ASSERT_EQ(ta.right, tb.right);
  }
}

// A measurement range that takes every finite value: the refusal after the fact is then what
// stops a DBL_MAX (the default range refuses it before anything runs).
void TakeEveryFiniteReading(SimConfig* cfg) {
  const double huge = std::numeric_limits<double>::max();
  cfg->controller.measurement_range = {huge, huge, huge, huge};
}

// What would poison the state or lock the controller is refused, and the run after it is the run
// without it, bit for bit: a DBL_MAX "no reading" (finite, but e4 = -1.8e308 would be kept), a
// clock glitch 1e6 s ahead, a duplicate 1 us after an accepted call, calls at twice the rate.
TEST(RuntimeController, WhatWouldPoisonOrLockItIsRefusedAndChangesNothing) {
  SimConfig cfg = Paper("estimation_normal_kf_ukf.yaml");
  cfg.robot.torque_limit = 20.0;
  TakeEveryFiniteReading(&cfg);
  Controller a(FromConfig(cfg)), b(FromConfig(cfg));
  const double dt = a.period();
  const double huge = std::numeric_limits<double>::max();
  WheelTorques<double> ta, tb;
  for (int k = 0; k < 300; ++k) {
    const double t = k * dt;
    const Measurement z{{0.01 * k, 0.02 * std::sin(0.1 * k), 0.01}, {0.5, 0.05 * std::cos(k)}};
    if (k == 40 || k == 150) {
      const WheelTorques<double> before = tb;
      for (const Measurement& bad :
           {Measurement{z.pose, {huge, z.velocity.omega}}, Measurement{z.pose, {-huge, 0.0}},
            Measurement{{huge, z.pose.y, z.pose.theta}, z.velocity},
            Measurement{z.pose, {z.velocity.v, huge}}})
        EXPECT_EQ(b.Step(t, bad, &tb), Status::kNonFiniteResult);
      EXPECT_EQ(b.Step(t + 1e6, z, &tb), Status::kTimeJump);
      EXPECT_EQ(b.Step(t - dt + 1e-6, z, &tb), Status::kTooEarly);  // 1 us after the last
      EXPECT_EQ(tb.left, before.left);                              // the previous command is held
      EXPECT_EQ(tb.right, before.right);
    }
    ASSERT_EQ(a.Step(t, z, &ta), Status::kOk) << k;
    ASSERT_EQ(b.Step(t, z, &tb), Status::kOk) << k;
    ASSERT_EQ(ta.left, tb.left) << k;
    ASSERT_EQ(ta.right, tb.right) << k;
    // Twice the rate: a call just short of half a period in is too early.
    if (k % 7 == 3) {
      EXPECT_EQ(b.Step(t + 0.5 * dt - 1e-9, z, &tb), Status::kTooEarly);
    }
  }
  // A gap just inside the limit is a missed-sample catch-up, accepted.
  EXPECT_EQ(b.Step(299 * dt + (kMaxGapPeriods - 1) * dt, {{3.0, 0.0, 0.0}, {0.5, 0.0}}, &tb),
            Status::kOk);
}

// A reading beyond the measurement range is refused before anything runs, with the previous
// torque held and the run after it bit-equal to one without it. Without a torque limit nothing
// after the fact catches it: x = 1e20 used to command about 1e20 N m with status 0. The bounds
// are inclusive (a value at the bound is taken, the next double above it is not).
TEST(RuntimeController, AReadingBeyondTheMeasurementRangeIsRefusedAndChangesNothing) {
  SimConfig cfg = Paper("circle_bb_bsmc.yaml");
  ASSERT_FALSE(std::isfinite(cfg.robot.torque_limit));  // no limit: the case at issue
  {
    Controller c(FromConfig(cfg));  // the default range
    WheelTorques<double> tau;
    EXPECT_EQ(c.Step(0.0, {{1e20, 0.0, 0.0}, {0.0, 0.0}}, &tau), Status::kImplausibleMeasurement);
    EXPECT_EQ(tau.left, 0.0);
  }
  cfg.controller.measurement_range = {50.0, 100.0, 5.0, 4.0, 30.0, 20.0};
  Controller a(FromConfig(cfg)), b(FromConfig(cfg));
  const double dt = a.period();
  const double above = [](double x) { return std::nextafter(x, 2 * x); }(50.0);
  WheelTorques<double> ta{0.0, 0.0}, tb{0.0, 0.0};
  for (int k = 0; k < 100; ++k) {
    const double t = k * dt;
    const Measurement z{{0.01 * k, 0.02 * std::sin(0.1 * k), 0.01}, {0.5, 0.05 * std::cos(k)}};
    if (k == 0 || k == 40) {
      const WheelTorques<double> before = tb;
      for (const Measurement& bad : {Measurement{{1e20, z.pose.y, z.pose.theta}, z.velocity},
                                     Measurement{{z.pose.x, -above, z.pose.theta}, z.velocity},
                                     Measurement{{z.pose.x, z.pose.y, 100.5}, z.velocity},
                                     Measurement{z.pose, {-5.0000001, z.velocity.omega}},
                                     Measurement{z.pose, {z.velocity.v, 4.5}}})
        EXPECT_EQ(b.Step(t, bad, &tb), Status::kImplausibleMeasurement) << k;
      DesiredMotion far;
      far.x = 1e20;
      EXPECT_EQ(b.StepDesired(t, z, far, &tb), Status::kImplausibleDesired);
      DesiredMotion fast;
      fast.v = 6.0;
      EXPECT_EQ(b.StepDesired(t, z, fast, &tb), Status::kImplausibleDesired);
      DesiredMotion jerky;  // a planner's acceleration: 1e20 used to give 1.25e20 N m
      jerky.v_dot = 1e20;
      EXPECT_EQ(b.StepDesired(t, z, jerky, &tb), Status::kImplausibleDesired);
      jerky.v_dot = 0.0;
      jerky.omega_dot = -20.5;
      EXPECT_EQ(b.StepDesired(t, z, jerky, &tb), Status::kImplausibleDesired);
      EXPECT_EQ(tb.left, before.left);
      EXPECT_EQ(tb.right, before.right);
    }
    ASSERT_EQ(a.Step(t, z, &ta), Status::kOk) << k;
    ASSERT_EQ(b.Step(t, z, &tb), Status::kOk) << k;
    ASSERT_EQ(ta.left, tb.left) << k;
    ASSERT_EQ(ta.right, tb.right) << k;
  }
  // At the bounds: taken.
  EXPECT_EQ(b.Step(100 * dt, {{50.0, -50.0, -100.0}, {-5.0, 4.0}}, &tb), Status::kOk);
  // Each stage apart checks what it reads.
  const ControllerParams p = FromConfig(cfg);
  KinematicStage kin(p);
  DynamicStage dyn(p);
  VelocityCommand command;
  EXPECT_EQ(kin.StepReference(0.0, {1e20, 0.0, 0.0}, {0.0, 0.0}, &command),
            Status::kImplausibleMeasurement);
  EXPECT_EQ(kin.StepReference(0.0, {0.0, 0.0, 0.0}, {9.0, 0.0}, &command),
            Status::kImplausibleMeasurement);
  EXPECT_FALSE(kin.started());
  DesiredMotion far;
  far.y = -60.0;
  EXPECT_EQ(kin.Step(0.0, {0.0, 0.0, 0.0}, {0.0, 0.0}, far, &command), Status::kImplausibleDesired);
  WheelTorques<double> tau;
  EXPECT_EQ(dyn.Step(0.0, {0.5, 0.0, 0.0, 0.0}, {0.0, -1e20}, &tau),
            Status::kImplausibleMeasurement);
  // A velocity command is not range-checked (v_r beyond `speed`, a rate beyond `acceleration` are
  // taken): only what it leaves beyond 1e150 is refused, after the fact, with the state rolled
  // back (the stage then gives a fresh stage's torques).
  DynamicStage fresh(p);
  EXPECT_EQ(dyn.Step(0.0, {1e200, 0.0, 0.0, 0.0}, {0.0, 0.0}, &tau), Status::kNonFiniteResult);
  EXPECT_EQ(dyn.Step(0.0, {6.0, -4.5, 31.0, 0.0}, {0.0, 0.0}, &tau), Status::kOk);
  WheelTorques<double> tau_fresh;
  EXPECT_EQ(fresh.Step(0.0, {6.0, -4.5, 31.0, 0.0}, {0.0, 0.0}, &tau_fresh), Status::kOk);
  EXPECT_EQ(tau.left, tau_fresh.left);
  EXPECT_EQ(tau.right, tau_fresh.right);
}

// The carried reference's desired motion is the file's own and is not a reading: with a heading
// range of 1 rad (a robot reporting its heading wrapped), the circle's unwrapped theta_d passes
// 1 rad after about a second and both the stage apart and the combined step keep serving it,
// with the same commands.
TEST(RuntimeController, TheCarriedReferenceIsServedBeyondTheRange) {
  SimConfig cfg = Paper("circle_bb_bsmc.yaml");
  cfg.controller.measurement_range.heading = 1.0;
  const ControllerParams p = FromConfig(cfg);
  Controller combined(p);
  KinematicStage kin(p);
  for (int k = 0; k < 300; ++k) {  // 3 s: theta_d reaches about 3 rad
    const double t = k * p.sample_time;
    const Measurement z{{3.0 + 3.0 * std::sin(0.01 * k), 3.0 - 3.0 * std::cos(0.01 * k),
                         std::remainder(0.01 * k, 1.0)},
                        {3.0, 1.0}};
    WheelTorques<double> tau;
    VelocityCommand command;
    ASSERT_EQ(combined.Step(t, z, &tau), Status::kOk) << k;
    ASSERT_EQ(kin.StepReference(t, z.pose, z.velocity, &command), Status::kOk) << k;
    EXPECT_EQ(command.v_r, combined.signals().kin.v_r) << k;
  }
  EXPECT_GT(combined.signals().desired.theta, 2.5);
}

// The trial step a deployment must pass: a range just above the start's speed (the circle's
// v_d = 3 m/s) does not refuse it (the trial is 0.1 off toward zero), a controller without a
// reference is tried at rest, and a gain of 1e308 is refused either way; a robot whose
// allocation underflows is refused by Validate, naming the coefficient.
TEST(RuntimeController, TheTrialStepRefusesOnlyParametersWithNoUsableStep) {
  SimConfig cfg = Paper("circle_bb_bsmc.yaml");
  cfg.controller.measurement_range.speed = 3.05;
  ControllerParams p = FromConfig(cfg);
  EXPECT_EQ(TrialStepProblem(p), "");
  p.reference = nullptr;
  EXPECT_EQ(TrialStepProblem(p), "");
  p.gains.kinematic.k1 = 1e308;
  EXPECT_NE(TrialStepProblem(p).find("a trial step at the start"), std::string::npos);
  p = FromConfig(cfg);
  p.gains.kinematic.k1 = 1e308;
  EXPECT_NE(TrialStepProblem(p).find("no usable step"), std::string::npos);
  p = FromConfig(cfg);
  p.robot.inertia = 1e-320;
  // 0.5 I r / l = 2.5e-321, subnormal: its inverse overflows.
  EXPECT_NE(p.Validate().find("0.5 I r / l = 2.49997"), std::string::npos) << p.Validate();
  p.robot.inertia = 0.1;
  p.robot.half_track = 1e-310;  // 0.5 I r / l overflows
  EXPECT_NE(p.Validate().find("must be normal positive numbers"), std::string::npos)
      << p.Validate();
}

TEST(RuntimeController, WithoutAReferenceStepIsRefusedAndStepDesiredServes) {
  ControllerParams p = FromConfig(Paper("circle_bb_bsmc.yaml"));
  p.reference = nullptr;
  Controller c(p);
  WheelTorques<double> tau{1.0, 1.0};
  EXPECT_EQ(c.Step(0.0, {}, &tau), Status::kNoReference);
  EXPECT_EQ(tau.left, 0.0);  // nothing commanded yet
  DesiredMotion d;
  d.v = 1.0;
  d.x = 1.0;
  EXPECT_EQ(c.StepDesired(0.0, {}, d, &tau), Status::kOk);
}

// The combined step is the two stages run in order (velocity estimate from the dynamic stage
// into the kinematic stage), so a robot running them in two nodes gets the same torques.
TEST(RuntimeController, TheTwoStagesApartGiveTheCombinedTorques) {
  const SimConfig cfg = Paper("circle_bb_bsmc.yaml");  // no filters: the velocity is as measured
  const ControllerParams p = FromConfig(cfg);
  Controller whole(p);
  KinematicStage kin(p);
  DynamicStage dyn(p);
  const double dt = whole.period();
  for (int k = 0; k < 100; ++k) {
    const double t = k * dt;
    const Measurement z{{0.02 * k, 0.01 * k, 0.05}, {0.3 + 0.01 * k, 0.1}};
    WheelTorques<double> a, b;
    ASSERT_EQ(whole.Step(t, z, &a), Status::kOk);
    VelocityCommand cmd;
    ASSERT_EQ(kin.StepReference(t, z.pose, z.velocity, &cmd), Status::kOk);
    ASSERT_EQ(dyn.Step(t, cmd, z.velocity, &b), Status::kOk);
    ASSERT_EQ(a.left, b.left) << k;
    ASSERT_EQ(a.right, b.right) << k;
  }
}

// The stages apart take a dropout as the combined controller does: without filters a missing
// group holds the last value the stage acted on, so dropouts of either group give the combined
// torques bit for bit; with filters each stage's filter predicts only (the KF's q_k = q_(k-1) +
// Gamma tau_(k-1), the EKF's p_k = p_(k-1) + (v cos(theta), v sin(theta), omega) dt), and the
// first call needs its reading (kNoMeasurement).
TEST(RuntimeController, TheTwoStagesApartTakeADropoutAsTheCombinedController) {
  const ControllerParams p = FromConfig(Paper("circle_bb_bsmc.yaml"));  // no filters
  Controller whole(p);
  KinematicStage kin(p);
  DynamicStage dyn(p);
  VelocityCommand cmd;
  WheelTorques<double> a, b;
  EXPECT_EQ(kin.StepReference(0.0, {}, {}, &cmd, nullptr, false), Status::kNoMeasurement);
  EXPECT_EQ(dyn.Step(0.0, cmd, {}, &b, false), Status::kNoMeasurement);
  const double dt = whole.period();
  for (int k = 0; k < 100; ++k) {
    const double t = k * dt;
    Measurement z{{0.02 * k, 0.01 * k, 0.05}, {0.3 + 0.01 * k, 0.1}};
    z.has_pose = k == 0 || k % 7 != 3;
    z.has_velocity = k == 0 || k % 5 != 2;
    ASSERT_EQ(whole.Step(t, z, &a), Status::kOk) << k;
    // What the kinematic stage sees of the velocity: the reading, or the dynamic stage's last.
    const Velocity seen = z.has_velocity ? z.velocity : dyn.velocity_estimate();
    ASSERT_EQ(kin.StepReference(t, z.pose, seen, &cmd, nullptr, z.has_pose), Status::kOk) << k;
    ASSERT_EQ(dyn.Step(t, cmd, z.velocity, &b, z.has_velocity), Status::kOk) << k;
    ASSERT_EQ(a.left, b.left) << k;
    ASSERT_EQ(a.right, b.right) << k;
  }

  SimConfig c = SampledEstimationConfig(FilterConfig::Type::kKf, FilterConfig::Type::kEkf);
  const ControllerParams pf = FromConfig(c);
  KinematicStage fkin(pf);
  DynamicStage fdyn(pf);
  const DesiredMotion desired{};
  ASSERT_EQ(fkin.Step(0.0, {0.1, 2.0, 0.05}, {0.3, 0.1}, desired, &cmd), Status::kOk);
  ASSERT_EQ(fdyn.Step(0.0, cmd, {0.3, 0.1}, &b), Status::kOk);
  const RobotParams& rb = c.robot;
  Velocity given{0.3, 0.1};  // what the kinematic stage was given at the call before
  for (int k = 1; k <= 3; ++k) {
    const Pose pose = fkin.pose_estimate();
    const Velocity q = fdyn.velocity_estimate();
    const WheelTorques<double> held = fdyn.torque();
    const Pose unread{1e300, -1e300, 7.0};  // a missing group's values are not read
    ASSERT_EQ(fkin.Step(0.01 * k, unread, q, desired, &cmd, nullptr, false), Status::kOk);
    ASSERT_EQ(fdyn.Step(0.01 * k, cmd, {-1e300, 1e300}, &b, false), Status::kOk);
    const double mr = rb.mass * rb.wheel_radius, ir = rb.inertia * rb.wheel_radius;
    // Rounding of O(1) sums: a few ulps.
    EXPECT_NEAR(fdyn.velocity_estimate().v, q.v + 0.01 * (held.left + held.right) / mr, 1e-14);
    EXPECT_NEAR(fdyn.velocity_estimate().omega,
                q.omega + 0.01 * rb.half_track * (held.right - held.left) / ir, 1e-14);
    // The pose prediction takes the velocity the stage was given at the call before.
    const double dx = given.v * std::cos(pose.theta) * 0.01,
                 dy = given.v * std::sin(pose.theta) * 0.01;
    EXPECT_NEAR(fkin.pose_estimate().x, pose.x + dx, 1e-14) << k;
    EXPECT_NEAR(fkin.pose_estimate().y, pose.y + dy, 1e-14) << k;
    EXPECT_NEAR(fkin.pose_estimate().theta, pose.theta + given.omega * 0.01, 1e-14) << k;
    given = q;
    EXPECT_FALSE(fkin.pose_switched() || fdyn.velocity_switched());
  }
}

// The kinematic stage apart takes the velocity's covariance with the velocity (a Nav2 plugin
// has odometry's): its pose filter propagates it from the next call on (input_uncertainty
// velocity_filter); a zero covariance is the same as none, bit for bit.
TEST(RuntimeController, TheKinematicStageApartTakesTheVelocitysCovariance) {
  SimConfig cfg = Paper("estimation_normal_asif_aesif.yaml");
  cfg.estimation.pose_filter.input_uncertainty = FilterConfig::InputUncertainty::kVelocityFilter;
  const ControllerParams p = FromConfig(cfg);
  KinematicStage none(p), zero(p), with(p);
  Eigen::Matrix2d c;
  c << 1e-4, 0.0, 0.0, 1e-4;
  const Eigen::Matrix2d z0 = Eigen::Matrix2d::Zero();
  for (int k = 0; k < 20; ++k) {
    const double t = k * 0.01;
    // The velocity's motion plus a small offset that alternates (innovations of ~1 sigma).
    const Pose pose{0.01 * k + (k % 2 ? 1e-4 : -1e-4), 2.0, 0.0};
    const Velocity q{1.0, 0.0};
    VelocityCommand a, b, d;
    ASSERT_EQ(none.StepReference(t, pose, q, &a), Status::kOk);
    ASSERT_EQ(zero.StepReference(t, pose, q, &b, &z0), Status::kOk);
    ASSERT_EQ(with.StepReference(t, pose, q, &d, &c), Status::kOk);
    EXPECT_EQ(zero.pose_estimate().x, none.pose_estimate().x) << k;
    if (k >= 1) {  // the covariance of call k-1's velocity reaches call k's prediction
      EXPECT_NE(with.pose_estimate().x, none.pose_estimate().x) << k;
    }
  }
  // Odometry's "unknown" (NaN, -1) or an asymmetric matrix is refused and changes nothing.
  Eigen::Matrix2d bad[3];
  bad[0] << NAN, 0.0, 0.0, 1e-4;
  bad[1] << -1.0, 0.0, 0.0, -1.0;
  bad[2] << 1e-4, 1e-5, 0.0, 1e-4;
  const Pose before = with.pose_estimate();
  for (const Eigen::Matrix2d& b : bad) {
    VelocityCommand cmd;
    EXPECT_EQ(with.StepReference(0.2, Pose{0.2, 2.0, 0.0}, Velocity{1.0, 0.0}, &cmd, &b),
              Status::kNonFiniteMeasurement);
    EXPECT_EQ(with.pose_estimate().x, before.x);
  }
}

// Each stage apart rolls a refused call back whole (its neurons, errors, estimate and filter):
// with the filters on, the stage fed poisoned calls (DBL_MAX as a "no reading") between good ones
// gives the outputs of one that never saw them, bit for bit, and Reset gives a fresh stage's.
TEST(RuntimeController, EachStageApartRollsARefusedCallBackWhole) {
  SimConfig cfg = Paper("estimation_normal_asif_aesif.yaml");
  cfg.robot.torque_limit = 20.0;
  TakeEveryFiniteReading(&cfg);
  const ControllerParams p = FromConfig(cfg);
  KinematicStage kin_a(p), kin_b(p);
  DynamicStage dyn_a(p), dyn_b(p);
  const double huge = std::numeric_limits<double>::max();
  auto measured = [](int k) {
    return Measurement{{0.01 * k, 0.02 * std::sin(0.1 * k), 0.01}, {0.5, 0.05 * std::cos(k)}};
  };
  for (int k = 0; k < 150; ++k) {
    const double t = k * p.sample_time;
    const Measurement z = measured(k);
    VelocityCommand ca, cb;
    WheelTorques<double> ta, tb;
    if (k == 30 || k == 90) {
      EXPECT_EQ(kin_b.StepReference(t, {huge, z.pose.y, z.pose.theta}, z.velocity, &cb),
                Status::kNonFiniteResult);
      EXPECT_EQ(dyn_b.Step(t, {0.5, 0.0, 0.0, 0.0}, {huge, 0.0}, &tb), Status::kNonFiniteResult);
    }
    ASSERT_EQ(kin_a.StepReference(t, z.pose, z.velocity, &ca), Status::kOk);
    ASSERT_EQ(kin_b.StepReference(t, z.pose, z.velocity, &cb), Status::kOk);
    ASSERT_EQ(ca.v_r, cb.v_r) << k;
    ASSERT_EQ(ca.omega_r, cb.omega_r) << k;
    ASSERT_EQ(kin_a.pose_estimate().x, kin_b.pose_estimate().x) << k;
    ASSERT_EQ(dyn_a.Step(t, ca, z.velocity, &ta), Status::kOk);
    ASSERT_EQ(dyn_b.Step(t, ca, z.velocity, &tb), Status::kOk);
    ASSERT_EQ(ta.left, tb.left) << k;
    ASSERT_EQ(ta.right, tb.right) << k;
    ASSERT_EQ(dyn_a.velocity_estimate().v, dyn_b.velocity_estimate().v) << k;
  }
  kin_b.Reset();
  dyn_b.Reset();
  KinematicStage kin_fresh(p);
  DynamicStage dyn_fresh(p);
  for (int k = 0; k < 20; ++k) {
    const double t = k * p.sample_time;
    const Measurement z = measured(k);
    VelocityCommand ca, cb;
    WheelTorques<double> ta, tb;
    ASSERT_EQ(kin_fresh.StepReference(t, z.pose, z.velocity, &ca), Status::kOk);
    ASSERT_EQ(kin_b.StepReference(t, z.pose, z.velocity, &cb), Status::kOk);
    ASSERT_EQ(ca.v_r, cb.v_r) << k;
    ASSERT_EQ(dyn_fresh.Step(t, ca, z.velocity, &ta), Status::kOk);
    ASSERT_EQ(dyn_b.Step(t, ca, z.velocity, &tb), Status::kOk);
    ASSERT_EQ(ta.left, tb.left) << k;
  }
}

TEST(RuntimeController, TenThousandStepsAllocateNothing) {
  for (const char* name : {"estimation_faulty_kf_ukf.yaml", "estimation_normal_asif_aesif.yaml",
                           "circle_cb_smc.yaml"}) {
    SimConfig cfg = Paper(name);
    cfg.simulation.reference_derivative =
        SimulationConfig::ReferenceDerivative::kBackwardDifference;
    Controller c(FromConfig(cfg));
    const double dt = c.period();
    WheelTorques<double> tau;
    g_allocations = 0;
    g_counting = true;  // the counter itself counts: one new, one count
    g_sink = new int(1);
    g_counting = false;
    delete g_sink;
    ASSERT_EQ(g_allocations.load(), 1);
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 10000; ++k) {
      const Measurement z{{0.01 * k, 0.5 * std::sin(0.01 * k), 0.1}, {0.5, 0.1}};
      c.Step(k * dt, z, &tau);
      if (k == 5000) c.Step(k * dt, {{std::nan(""), 0, 0}, {0, 0}}, &tau);  // a refusal
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << name;
  }
}

TEST(RuntimeController, ParameterTableNamesEveryGainAndChecksItsRange) {
  ControllerParams p = FromConfig(Paper("circle_bb_bsmc.yaml"));
  const std::vector<ParameterEntry> table = ParameterTable(p);
  bool found = false;
  for (const ParameterEntry& e : table)
    if (e.name == "controller.dynamic.neuron5.D")
      found = e.value == &p.gains.dynamic.neuron5.D;  // the field itself (B5 = D5 here)
  EXPECT_TRUE(found);
  EXPECT_EQ(CheckParameterTable(table), "");
  p.gains.dynamic.k4 = -1.0;
  EXPECT_NE(CheckParameterTable(table).find("controller.dynamic.k4 = -1"), std::string::npos);
  EXPECT_NE(p.Validate().find("controller.dynamic.k4"), std::string::npos);
}

// The one table: each of the 21 gain slots is one entry, found by its key; GainOf reaches the same
// field in the config and in the laws' gains (21 distinct values carried through GainsFromConfig);
// and Validate refuses exactly what the table's ranges refuse, with the table's message.
TEST(RuntimeParameters, OneTableBehindTheGainSlotsTheConfigAndValidate) {
  std::set<int> slots;
  for (const ParameterInfo& p : DeployedParameters()) {
    EXPECT_EQ(FindParameter(p.key), &p) << p.key;  // keys are unique
    if (p.gain_slot >= 0) {
      EXPECT_TRUE(slots.insert(p.gain_slot).second) << p.key;
    }
  }
  EXPECT_EQ(slots.size(), static_cast<size_t>(kNumGainSlots));
  ControllerConfig c;
  for (int i = 0; i < kNumGainSlots; ++i) GainOf(c, i) = 1.0 + i;  // all distinct
  const ControllerGains<double> g = GainsFromConfig(c);
  for (int i = 0; i < kNumGainSlots; ++i) {
    EXPECT_EQ(GainOf(g, i), 1.0 + i) << GainParameter(i).key;
    EXPECT_EQ(GainParameter(i).gain_slot, i);
  }

  // Every entry a BB + BSMC and a CB + SMC controller use: out of range, both refuse it alike.
  for (const char* name : {"circle_bb_bsmc.yaml", "circle_cb_smc.yaml"}) {
    const ControllerParams good = FromConfig(Paper(name));
    ASSERT_EQ(good.Validate(), "");
    const std::vector<ParameterEntry> entries = ParameterTable(good);
    for (size_t i = 0; i < entries.size(); ++i) {
      const ParameterInfo& info = *entries[i].info;
      const double inf = std::numeric_limits<double>::infinity();
      // Below the bound (an unbounded entry, the bias: -inf), NaN, and +inf unless allowed.
      const double below = !std::isfinite(info.min) ? -inf
                           : info.min_inclusive     ? info.min - 1e-9
                                                    : info.min;
      for (const double bad : {below, std::nan(""), info.inf_allowed ? -1.0 : inf}) {
        ControllerParams p = good;
        *const_cast<double*>(ParameterTable(p)[i].value) = bad;
        const std::string table = CheckParameterTable(ParameterTable(p));
        EXPECT_EQ(table.rfind(entries[i].name + " = ", 0), 0u) << entries[i].name << " " << bad;
        EXPECT_EQ(p.Validate(), table) << info.key;
      }
    }
  }
  // A list parameter is listed entry by entry, NAME[i], pointing at the field.
  {
    ControllerParams q = FromConfig(Paper("circle_bb_bsmc.yaml"));
    q.robot.viscous_friction = {0.4, 0.6};
    q.robot.accel_bias = {-0.2, 0.1};
    std::map<std::string, const double*> by_name;
    for (const ParameterEntry& e : ParameterTable(q)) by_name[e.name] = e.value;
    EXPECT_EQ(by_name.at("robot.viscous_friction[0]"), &q.robot.viscous_friction[0]);
    EXPECT_EQ(by_name.at("robot.viscous_friction[1]"), &q.robot.viscous_friction[1]);
    EXPECT_EQ(*by_name.at("robot.accel_bias[0]"), -0.2);
    EXPECT_EQ(by_name.count("robot.viscous_friction"), 0u);
    EXPECT_EQ(q.Validate(), "");
    q.robot.accel_bias[1] = std::numeric_limits<double>::infinity();
    EXPECT_EQ(q.Validate(), "robot.accel_bias[1] = inf: must be a finite number");
  }
  // No torque limit is a value; an infinite gain is not.
  ControllerParams p = FromConfig(Paper("circle_bb_bsmc.yaml"));
  p.robot.torque_limit = std::numeric_limits<double>::infinity();
  EXPECT_EQ(p.Validate(), "");
  p.gains.kinematic.k1 = std::numeric_limits<double>::infinity();
  EXPECT_EQ(p.Validate(), "controller.kinematic.k1 = inf: must be a finite number > 0");
}

// The sampled simulator runs this controller: fed the trajectory it recorded (the true state
// without estimation, the measurements with it), a fresh controller gives its torques exactly.
TEST(RuntimeController, ReproducesASampledSimulationBitForBit) {
  for (const char* name : {"estimation_normal_asif_aesif.yaml", "estimation_faulty_kf_ukf.yaml",
                           "step_path_bb_bsmc.yaml", "circle_cb_smc.yaml"}) {
    SimConfig cfg = Paper(name);
    cfg.simulation.mode = SimulationConfig::Mode::kSampled;
    cfg.simulation.duration = 4.0;
    cfg.faults.clear();  // faults are the simulator's, not the deployed controller's
    ValidateSimConfig(&cfg);
    const SimulationResult r = Simulate(cfg);
    ASSERT_TRUE(r.ok()) << name << ": " << r.message;
    Controller c(FromConfig(cfg));
    const bool est = cfg.estimation.enabled;
    ASSERT_FALSE(r.trajectory.rows.empty()) << name;
    for (const OutputRow& row : r.trajectory.rows) {
      const Measurement z =
          est ? Measurement{{row[kColXMeas], row[kColYMeas], row[kColThetaMeas]},
                            {row[kColVMeas], row[kColOmegaMeas]}}
              : Measurement{{row[kColX], row[kColY], row[kColTheta]}, {row[kColV], row[kColOmega]}};
      WheelTorques<double> tau;
      ASSERT_EQ(c.Step(row[kColT], z, &tau), Status::kOk);
      ASSERT_EQ(tau.left, row[kColTauL]) << name << " t = " << row[kColT];
      ASSERT_EQ(tau.right, row[kColTauR]) << name << " t = " << row[kColT];
    }
  }
}

// The generated header's struct (tests/runtime/data, exported from the YAML beside it: another
// robot, B != D neurons, a waypoint reference, ASIF + AESIF on noisy measurements) builds the
// controller that reproduces the YAML's sampled simulation exactly.
TEST(RuntimeController, BuiltFromTheGeneratedHeaderItReproducesTheSimulation) {
  const SimConfig cfg = LoadSimConfig(SourcePath("tests/runtime/data/waypoints_asif_aesif.yaml"));
  const SimulationResult r = Simulate(cfg);
  ASSERT_TRUE(r.ok()) << r.message;
  Controller c(ControllerParamsFromHeader(rt_waypoints::kParameters));
  ASSERT_TRUE(c.has_reference());
  ASSERT_FALSE(r.trajectory.rows.empty());
  for (const OutputRow& row : r.trajectory.rows) {
    WheelTorques<double> tau;
    ASSERT_EQ(c.Step(row[kColT],
                     {{row[kColXMeas], row[kColYMeas], row[kColThetaMeas]},
                      {row[kColVMeas], row[kColOmegaMeas]}},
                     &tau),
              Status::kOk);
    ASSERT_EQ(tau.left, row[kColTauL]) << row[kColT];
    ASSERT_EQ(tau.right, row[kColTauR]) << row[kColT];
  }
  // A bad value in the struct is refused with the command's message.
  rt_waypoints::Parameters bad;
  bad.controller.dynamic.k4 = -1.0;
  try {
    ControllerParamsFromHeader(bad);
    ADD_FAILURE() << "k4 = -1 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.dynamic.k4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace biotrack::runtime
