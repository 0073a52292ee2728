// Lyapunov checks (docs/theory.md 4.2-4.3), conditions and verdict of biotrack verify (interfaces
// 6).

#include "biotrack/analysis/verify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "biotrack/config/config_io.h"
#include "test_util.h"

namespace biotrack::analysis {
namespace {

SimConfig PaperCircle() {
  return LoadSimConfig(testing::SourcePath("configs/paper/circle_bb_bsmc.yaml"));
}

SimConfig PaperLine() {
  SimConfig c = PaperCircle();
  c.reference.type = ReferenceConfig::Type::kLine;
  c.reference.start = {0.0, 2.0};
  c.reference.velocity = {1.0, 0.0};
  ValidateSimConfig(&c);
  return c;
}

LyapunovOptions FastLyapunov() {
  LyapunovOptions o;
  o.samples = 3000;
  o.nlopt_evaluations = 500;
  return o;
}

KinematicLoopOptions Assumptions(double ramp = 0.0, Neuron2Input input = Neuron2Input::kE3) {
  KinematicLoopOptions o;
  o.ramp_time_constant = ramp;
  o.neuron2_input = input;
  return o;
}

TEST(Lyapunov, V1DecreasesUnderItsAssumptions) {
  for (const SimConfig& c : {PaperLine(), PaperCircle()}) {
    const LyapunovCheck v = CheckV1(c, Assumptions(), FastLyapunov());
    EXPECT_FALSE(v.increases()) << v.max_vdot;
    // V-dot is -(k1/B1)(A1 + |e1|) s1^2 - ...: zero only at s = 0, so the maximum is 0 up to
    // the round-off tolerance of lyapunov.h.
    EXPECT_LE(v.max_vdot, 1e-12);
  }
  // And the errors converge along the trajectory (v_d != 0): V1 falls by many decades.
  KinematicLoopOptions o = Assumptions();
  o.duration = 30.0;
  const std::vector<KinematicSample> s = SimulateKinematicLoop(PaperLine(), o);
  EXPECT_LT(s.back().V, 1e-6 * s.front().V);
}

TEST(Lyapunov, V1IncreasesWithTheRamp) {
  const LyapunovCheck v = CheckV1(PaperLine(), Assumptions(0.5), FastLyapunov());
  EXPECT_TRUE(v.increases());
  EXPECT_GT(v.trajectory_violations, 0);  // on the actual trajectory, not only in the box
}

TEST(Lyapunov, V1IncreasesWithNeuron2OnE2) {
  const LyapunovCheck v = CheckV1(PaperLine(), Assumptions(0.0, Neuron2Input::kE2), FastLyapunov());
  EXPECT_TRUE(v.increases());
  EXPECT_GT(v.trajectory_violations, 0);
}

TEST(Lyapunov, V1DotClosedFormAtAPoint) {
  // docs/theory.md 4.2: V1-dot = -(k1/B1)(A1 + |e1|) s1^2 - (k2/(k3 B2))(A2 + |e3|) s2^2 at any
  // state.
  const SimConfig c = PaperCircle();
  const VdotValue v = KinematicVdot(c, Assumptions(), 1.3, {0.4, -0.7, 0.3}, 0.5, -0.2);
  const double exact = -(1.0 / 2.0) * (4 + 0.4) * 0.25 - (1.0 / (2.0 * 2.0)) * (4 + 0.3) * 0.04;
  EXPECT_NEAR(v.vdot, exact, 1e-14);
}

SimConfig WithDynamicGains(double k4, double B4, double k5, double B5) {
  SimConfig c = PaperCircle();
  c.controller.dynamic.k4 = k4;
  c.controller.dynamic.neuron4.B = c.controller.dynamic.neuron4.D = B4;
  c.controller.dynamic.k5 = k5;
  c.controller.dynamic.neuron5.B = c.controller.dynamic.neuron5.D = B5;
  ValidateSimConfig(&c);
  return c;
}

TEST(Lyapunov, V2DecreasesAndV2PaperIncreasesForBNotOne) {
  for (const SimConfig& c : {PaperCircle(), WithDynamicGains(0.5, 3.0, 0.8, 2.5)}) {
    const LyapunovCheck v2 = CheckV2(c, DynamicFunction::kV2, FastLyapunov());
    EXPECT_FALSE(v2.increases()) << v2.max_vdot;
    const LyapunovCheck vp = CheckV2(c, DynamicFunction::kV2Paper, FastLyapunov());
    EXPECT_TRUE(vp.increases());
    EXPECT_GT(vp.trajectory_violations, 0);
  }
}

TEST(Lyapunov, V2WithUnequalBoundsUsesTheShuntingWeightedFunction) {
  // B != D: docs/theory.md 4.3's V2 has the sign-indefinite cross term k s e (D/B - 1); the
  // shunting-weighted V2 of lyapunov.h decreases. A wrong weight would show up in the box.
  SimConfig c = PaperCircle();
  c.controller.dynamic.neuron4 = {8.0, 3.0, 4.0};
  c.controller.dynamic.neuron5 = {6.0, 2.0, 1.2};
  ValidateSimConfig(&c);
  const LyapunovCheck v2 = CheckV2(c, DynamicFunction::kV2, FastLyapunov());
  EXPECT_FALSE(v2.increases()) << v2.max_vdot;
  // Its closed form at a point with e < 0 (spec's V2 would give a positive cross term here).
  const VdotValue v = DynamicVdot(c, DynamicFunction::kV2, {-1.0, 0.0, -0.5, 0.0});
  const double exact = -1.0 * 8 * 0.25 / (3.5 * 3.5) - 1.0 * 0.25 * 1.0 / (3.0 * 3.5);
  EXPECT_NEAR(v.vdot, exact, 1e-14);
}

TEST(Lyapunov, V2PaperDecreasesForBOne) {
  const LyapunovCheck vp =
      CheckV2(WithDynamicGains(1.0, 1.0, 2.0, 1.0), DynamicFunction::kV2Paper, FastLyapunov());
  EXPECT_FALSE(vp.increases()) << vp.max_vdot;
}

TEST(Lyapunov, V2PaperIncreaseIsFoundEvenForBCloseToOne) {
  // B = 1.05: the cross term k (1 - 1/B) e s is ~5 % of k e s, far above the round-off
  // tolerance (32 eps times the terms), so the check must still see it.
  const LyapunovCheck vp =
      CheckV2(WithDynamicGains(1.0, 1.05, 1.0, 1.05), DynamicFunction::kV2Paper, FastLyapunov());
  EXPECT_TRUE(vp.increases());
}

TEST(Lyapunov, V2PaperDotHasTheCrossTerm) {
  // docs/theory.md 4.3: V2_paper-dot = -(k/B)(A + |e|) s^2 + k (1 - 1/B) e s per channel (B = D).
  const SimConfig c = PaperCircle();
  const VdotValue v = DynamicVdot(c, DynamicFunction::kV2Paper, {2.0, 0.0, 0.5, 0.0});
  const double exact = -(1.0 / 4.0) * (8 + 2) * 0.25 + (1 - 0.25) * 2.0 * 0.5;
  EXPECT_NEAR(v.vdot, exact, 1e-14);
  EXPECT_GT(v.vdot, 0.0);
}

// The dynamic-loop certificate (scope dynamic): the loop scope is tested in scope_test.cc.
VerifyOptions Quick(double dv, double dw) {
  VerifyOptions o;
  o.dv = dv;
  o.dw = dw;
  o.scope = VerifyScope::kDynamic;
  o.compute_tracking_margin = false;
  o.lyapunov = FastLyapunov();
  return o;
}

const ConditionResult& Find(const VerifyReport& r, const std::string& id) {
  for (const ConditionResult& c : r.conditions)
    if (c.id == id) return c;
  throw std::runtime_error("no condition " + id);
}

TEST(Verify, BoundBetweenKBAndKB2FailsAndThePaperConditionIsNotSufficient) {
  // k4 B4 = 1.5, k4 B4^2 = 4.5; k5 B5 = 2, k5 B5^2 = 5.
  const SimConfig c = WithDynamicGains(0.5, 3.0, 0.8, 2.5);
  const VerifyReport r = Verify(c, Quick(2.5, 3.0));
  EXPECT_FALSE(r.pass);
  EXPECT_TRUE(Find(r, "paper_velocity").holds);
  EXPECT_EQ(Find(r, "paper_velocity").sufficient, std::optional<bool>(false));
  EXPECT_TRUE(Find(r, "paper_angular").holds);
  EXPECT_EQ(Find(r, "paper_angular").sufficient, std::optional<bool>(false));
  EXPECT_FALSE(Find(r, "derived_velocity").holds);
  EXPECT_FALSE(Find(r, "derived_angular").holds);
  // The numerical margins are the bisection's lower ends: within 1 % below k B.
  EXPECT_NEAR(r.velocity.numerical, 1.5, 0.01 * 1.5);
  EXPECT_NEAR(r.angular.numerical, 2.0, 0.01 * 2.0);
  EXPECT_LE(r.velocity.numerical, 1.5);
  const nlohmann::json j = ToJson(r);
  EXPECT_EQ(j["verdict"], "fail");
  EXPECT_EQ(j["conditions"][0]["sufficient"], false);
  EXPECT_TRUE(j["ultimate_bound"]["velocity"]["predicted"].is_null());
}

TEST(Verify, SmallBoundPassesWithTheSettledErrorPredicted) {
  const SimConfig c = WithDynamicGains(0.5, 3.0, 0.8, 2.5);
  const VerifyReport r = Verify(c, Quick(0.3, 0.4));
  EXPECT_TRUE(r.pass) << (r.reasons.empty() ? "" : r.reasons[0]);
  EXPECT_EQ(Find(r, "derived_velocity").sufficient, std::optional<bool>(true));
  ASSERT_TRUE(r.ultimate_velocity.measured && r.ultimate_velocity.predicted);
  // 8 * 0.3 / (1.5 - 0.3) = 2; tolerance as in dynamic_loop_test (2 eta delta (A + e*)/(kB - d)).
  EXPECT_NEAR(*r.ultimate_velocity.predicted, 2.0, 1e-12);
  EXPECT_NEAR(*r.ultimate_velocity.measured, 2.0, 2 * 1e-4 * 0.3 * 10 / 1.2);
}

TEST(Verify, TrackingMarginEntersTheVerdictOnlyWithATolerance) {
  VerifyOptions o = Quick(0.5, 0.0);
  o.check_lyapunov = false;
  o.compute_tracking_margin = true;
  const VerifyReport without = Verify(PaperCircle(), o);
  EXPECT_TRUE(without.pass);
  EXPECT_FALSE(without.tracking.in_verdict);
  // The circle's position error under delta_v = 0.5 settles near 0.8 m (far from 1e-3).
  o.tracking_tolerance = 1e-3;
  const VerifyReport with = Verify(PaperCircle(), o);
  EXPECT_FALSE(with.pass);
  EXPECT_LT(with.tracking.velocity, 0.5);
}

// End to end: exit codes 2, 0 and 1 of the README.
const std::string kGains =
    " --set controller.dynamic.k4=0.5 --set controller.dynamic.neuron4.B=3"
    " --set controller.dynamic.neuron4.D=3 --set controller.dynamic.k5=0.8"
    " --set controller.dynamic.neuron5.B=2.5 --set controller.dynamic.neuron5.D=2.5";

TEST(VerifyCommand, ExitCodes) {
  const std::string config = testing::SourcePath("configs/paper/circle_bb_bsmc.yaml");
  const std::string dir = testing::TempDir("verify-cmd");
  const auto fail = testing::RunBiotrack("verify " + config + kGains +
                                         " --disturbance-bound 2.5,3 --out " + dir + "/fail");
  EXPECT_EQ(fail.exit_code, 2) << fail.output;
  std::ifstream in(dir + "/fail/verify.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["verdict"], "fail");
  EXPECT_NEAR(j["margins"]["velocity"]["numerical"].get<double>(), 1.5, 0.015);
  EXPECT_NEAR(j["margins"]["angular"]["numerical"].get<double>(), 2.0, 0.02);
  EXPECT_EQ(j["conditions"][0]["expression"], "k4*B4^2 > delta4");
  EXPECT_EQ(j["conditions"][0]["holds"], true);
  EXPECT_EQ(j["conditions"][0]["sufficient"], false);
  for (const auto& l : j["lyapunov"]) {
    const bool expected = l["id"] == "V2_paper";  // only the paper's function increases
    EXPECT_EQ(l["increases"].get<bool>(), expected) << l["id"];
  }
  const auto pass =
      testing::RunBiotrack("verify " + config + kGains +
                           " --disturbance-bound 0.2,0.2 --scope dynamic --out " + dir + "/pass");
  EXPECT_EQ(pass.exit_code, 0) << pass.output;
  EXPECT_EQ(
      testing::RunBiotrack("verify " + config + " --disturbance-bound 1,x --out " + dir).exit_code,
      1);
  EXPECT_EQ(testing::RunBiotrack("verify " + config + " --out " + dir).exit_code, 1);
}

TEST(VerifyCommand, ClaimsWritesEveryClaim) {
  const std::string dir = testing::TempDir("verify-claims");
  const auto r = testing::RunBiotrack("verify --claims --paper-configs " +
                                      testing::SourcePath("configs/paper") + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir + "/claims.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["claims"].size(), 18u);
  for (const auto& c : j["claims"]) {
    if (c["id"] == "C10") {
      // The numerical margin of the paper's gains is k4 B4 = 4 (1 % bisection), not 16.
      EXPECT_NEAR(c["numbers"]["numerical_margin"].get<double>(), 4.0, 0.04);
      EXPECT_EQ(c["status"], "refuted");
    }
    if (c["id"] == "C1") {
      EXPECT_EQ(c["status"], "confirmed");
    }
    // Readings the paper does not assert are rejected, not refuted; V1' <= 0 gives stability,
    // not "asymptotic" (partly).
    if (c["id"] == "C3" || c["id"] == "C4") {
      EXPECT_EQ(c["status"], "reading_rejected") << c["id"];
    }
    if (c["id"] == "C2") {
      EXPECT_EQ(c["status"], "partly");
    }
    if (c["id"] == "C8") {
      // Like for like (BB kinematics both) the ratio is about half the shipped pair's, whose
      // CB kinematics add their own torque noise: 11.9 and 23.9 measured (verify --claims).
      const double like = c["numbers"]["ratio"].get<double>();
      const double shipped = c["numbers"]["ratio_cb_smc"].get<double>();
      EXPECT_GT(like, 5.0);
      EXPECT_GT(shipped, 1.5 * like);
    }
    if (c["id"] == "C16") {
      // The torque law, like for like under CB (which starts with e4(0) = k1 e1 + v_d - 0): SMC
      // adds C4 sat(e4) = 2 m/s^2 at once, BSMC nothing yet (its neuron starts at 0), so with
      // the allocation's 1.25 N m per m/s^2 (m r / 2 = 5 * 0.5 / 2) CB+SMC asks 1.25 (2 + 2) =
      // 5 plus the angular channel's 0.05 and CB+BSMC 1.25 * 2 = 2.5 on the step path. The
      // method as a whole (BB+BSMC) asks more than CB+SMC on both paths: partly.
      EXPECT_EQ(c["status"], "partly");
      const auto& step = c["numbers"]["step_path"];
      EXPECT_NEAR(step["CB+SMC"]["at_start"].get<double>(), 5.05, 1e-9);
      EXPECT_NEAR(step["CB+BSMC"]["at_start"].get<double>(), 2.5, 1e-9);
      for (const char* path : {"step_path", "circle"}) {
        const auto& n = c["numbers"][path];
        EXPECT_LT(n["CB+BSMC"]["at_start"].get<double>(), n["CB+SMC"]["at_start"].get<double>());
        EXPECT_GT(n["BB+BSMC"]["at_start"].get<double>(), n["CB+SMC"]["at_start"].get<double>());
      }
    }
    if (c["id"] == "C17" || c["id"] == "C18") {
      // Fig. 7 over the disturbance forms, against the channels' closed forms at steady state
      // (t >= 15 s). A constant delta: BSMC settles at e4 = A delta / (k B - delta) (k = 1,
      // B = 4; within 2 %: near the margin, A = 8 at 1.5, it is still closing in at 15 s), SMC
      // inside its layer at phi delta / C (C = 2, phi = 1; to 1e-6 relative: the kinematic loop's
      // tail at 15 s leaves 1.4e-7). A sinusoid a sin t:
      // SMC's linear layer e4' = -(C / phi) e4 - a sin t has the amplitude a / sqrt(1 + (C /
      // phi)^2) (1e-4: the 10 ms grid's samples of the peak, and a transient of e^-30).
      const auto& n = c["numbers"];
      for (const double a : {0.5, 1.5}) {
        const std::string constant = a == 0.5 ? "constant 0.5" : "constant 1.5";
        const std::string sine = a == 0.5 ? "sinusoid 0.5" : "sinusoid 1.5";
        auto e4 = [&](const std::string& form, const char* method) {
          return n[form][method]["steady_max_abs_e4"].get<double>();
        };
        EXPECT_NEAR(e4(constant, "BB+BSMC"), 8 * a / (4 - a), 0.02 * 8 * a / (4 - a));
        EXPECT_NEAR(e4(constant, "BB+BSMC A=2"), 2 * a / (4 - a), 0.02 * 2 * a / (4 - a));
        EXPECT_NEAR(e4(constant, "BB+SMC"), a / 2, 1e-6 * a / 2);
        EXPECT_NEAR(e4(sine, "BB+SMC"), a / std::sqrt(5.0), 1e-4);
      }
      // BB+BSMC is above both SMC pairs on every form (the opposite of Fig. 7); A = 2 lowers it.
      for (const auto& [form, m] : n.items()) {
        const double bsmc = m["BB+BSMC"]["steady_max_position_error"].get<double>();
        EXPECT_GT(bsmc, m["CB+SMC"]["steady_max_position_error"].get<double>()) << form;
        EXPECT_GT(bsmc, m["BB+SMC"]["steady_max_position_error"].get<double>()) << form;
        EXPECT_LT(m["BB+BSMC A=2"]["steady_max_position_error"].get<double>(), bsmc) << form;
      }
      EXPECT_EQ(c["status"], c["id"] == "C17" ? "refuted" : "confirmed");
    }
    if (c["id"] == "C11") {
      // BSMC at delta = 3 settles at e4 = A delta / (k B - delta) = 8 * 3 / (4 - 3) = 24 m/s:
      // beyond the 3 m/s it tracks, so it is not counted as surviving.
      EXPECT_EQ(c["status"], "refuted");
      EXPECT_NEAR(c["numbers"]["velocity_error"][3]["bsmc"].get<double>(), 24.0, 1e-3);
    }
  }
}

}  // namespace
}  // namespace biotrack::analysis
