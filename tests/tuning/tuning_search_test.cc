// The search (tuning/tuner.h) on small problems: a constrained optimum with a closed form is
// found; constraints active at the solution still hold when the tuned config is re-simulated;
// ties hold; a resumed run ends exactly where an uninterrupted one does; failed runs are large
// finite penalties.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/sim/simulator.h"
#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/problem.h"
#include "biotrack/tuning/report.h"
#include "biotrack/tuning/tuner.h"
#include "biotrack/workflows/tune.h"
#include "test_util.h"
#include "tuning/tuning_test_util.h"

namespace biotrack::tuning {
namespace {

using testing::WriteProblem;

// One gain, k4, against the BSMC margin k4 min(B4, D4) > delta4 (docs/theory.md 4.3) with B4 = D4 =
// 4 fixed: the margin bounds k4 from below by delta4 / B4 = 0.5. The cost (ISE of e1 on a short
// circle under a constant 1 m/s^2 disturbance) grows with k4, as checked below, so the
// constrained optimum is that bound.
TEST(TuningSearch, FindsTheMarginBoundWhenTheCostGrowsWithTheGain) {
  const std::string path = WriteProblem("tuning_search_margin", R"(scenarios:
  - name: circle
    set: {simulation.duration: 3.0, disturbance: {type: constant, value: [1.0, 0.0]}}
parameters:
  controller.dynamic.k4: [0.1, 5.0]
objective: {ise: {e1: 1.0}}
constraints:
  disturbance_bound: [2.0, 0.5]
optimizer: {algorithm: auto, max_evaluations: 60, seed: 1}
verification: {skip: [tracking]}  # a 3 s run: the margin, not the tracking, is tested
)");
  const TuningProblem p = LoadTuningProblem(path);
  Evaluator ev(p, 1);
  double prev = -1;
  for (double k4 : {0.5, 1.0, 2.0, 4.0}) {  // the premise: cost increasing in k4
    const double c = ev.Evaluate({k4}, false).cost;
    EXPECT_GT(c, prev) << "k4 = " << k4;
    prev = c;
  }
  const TuneResult r = Tune(ev, {});
  ASSERT_EQ(r.x_best.size(), 1u);
  const double bound = 2.0 / 4.0;
  // The margin constraint is k4 B4 > 1.01 delta4 (verify's numerical margin, the lower end of a
  // bisection to 1 %, can lie 1 % below the closed form), kept strict with a slack of 1e-6
  // (evaluator.cc), and SLSQP stops at xtol_rel 1e-6 of the unit box (width 4.9): the optimum
  // lies within ~1e-5 above 1.01 x 0.5, and verify passes it.
  EXPECT_GT(r.x_best[0], 1.01 * bound);
  EXPECT_NEAR(r.x_best[0], 1.01 * bound, 1e-4);
  EXPECT_TRUE(r.verification.pass);
  EXPECT_TRUE(r.final.feasible);
  EXPECT_LT(r.final.cost, r.initial.cost);
  // The optimum is set by the margin, inside the box: no bound is reported.
  EXPECT_TRUE(ParametersOnBounds(p, r.x_best).empty());
  EXPECT_EQ(BoundReport(p, r.x_best), "");
}

// The same cost, increasing in k4, in a box whose lower face 0.6 lies above the margin's 0.5:
// the optimum is that face, and `tune` says so and suggests a wider box.
TEST(TuningSearch, ReportsAnOptimumOnABoundOfTheBox) {
  const std::string dir = testing::TempDir("tuning_search_on_bound");
  const std::string path = testing::WriteProblemInDir(dir, R"(scenarios:
  - name: circle
    set: {simulation.duration: 3.0, disturbance: {type: constant, value: [1.0, 0.0]}}
parameters:
  controller.dynamic.k4: [0.6, 5.0]
objective: {ise: {e1: 1.0}}
constraints:
  disturbance_bound: [2.0, 0.5]
optimizer: {algorithm: auto, max_evaluations: 60, seed: 1}
verification: {skip: [tracking]}  # a 3 s run: the margin, not the tracking, is tested
)");
  const testing::CommandResult t = testing::RunBiotrack("tune " + path + " --out " + dir + "/out");
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_NE(t.output.find("1 of 1 parameters ended on a bound"), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("is on its lower bound 0.6: widen parameters.controller.dynamic.k4"),
            std::string::npos)
      << t.output;
  std::ifstream in(dir + "/out/tuning.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["parameters"]["controller.dynamic.k4"]["on_bound"], "lower");
  // The table names the base column "base".
  EXPECT_NE(t.output.find(" base "), std::string::npos) << t.output;
  EXPECT_EQ(t.output.find("paper (base)"), std::string::npos) << t.output;
}

const char* kTorqueProblem = R"(scenarios:
  - {name: circle, set: {simulation.duration: 4.0}}
  - name: line
    set:
      simulation.duration: 4.0
      reference: {type: line, start: [0.0, 1.0], velocity: [1.0, 0.0]}
parameters:
  controller.kinematic.k1: [0.2, 5.0]
  controller.kinematic.neuron1.B: [0.5, 6.0]
  controller.dynamic.k4: [0.2, 6.0]
tie: {controller.kinematic.neuron1.D: controller.kinematic.neuron1.B}
objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}}
constraints:
  max_torque: 9.0
  disturbance_bound: [0.5, 0.5]
optimizer: {algorithm: auto, max_evaluations: 80, seed: 7}
verification: {skip: [tracking]}  # 4 s runs: the search and its resume are tested here
)";

TEST(TuningSearch, ActiveConstraintsHoldAfterResimulationAndTiesHold) {
  const std::string path = WriteProblem("tuning_search_torque", kTorqueProblem);
  const TuningProblem p = LoadTuningProblem(path);
  Evaluator ev(p);
  const TuneResult r = Tune(ev, {});
  EXPECT_FALSE(r.initial.feasible);  // the base gains break the torque bound
  ASSERT_TRUE(r.final.feasible);
  // Re-simulate each scenario from the tuned config as `biotrack simulate` would.
  double peak = 0;
  for (const Scenario& s : p.scenarios) {
    SimConfig c = s.config;
    ApplyParameters(p, r.x_best, &c.controller);
    EXPECT_EQ(c.controller.kinematic.neuron1.D, c.controller.kinematic.neuron1.B);  // the tie
    const SimulationResult sim = Simulate(c);
    ASSERT_TRUE(sim.ok());
    peak = std::max({peak, sim.metrics.max_abs.tau_l, sim.metrics.max_abs.tau_r});
  }
  EXPECT_LE(peak, 9.0);
  // Active: tracking better needs more torque, so the optimum presses against the bound, within
  // the smooth maximum's safety margin (at most log(samples)/200 of the limit, about 4.5 %).
  EXPECT_GT(peak, 9.0 * (1 - 0.05));
  const SimConfig tuned = TunedConfig(p, r.x_best);
  EXPECT_EQ(tuned.controller.kinematic.neuron1.D, tuned.controller.kinematic.neuron1.B);
}

TEST(TuningSearch, ResumeEndsWhereAnUninterruptedRunEnds) {
  const std::string path = WriteProblem("tuning_search_resume", kTorqueProblem);
  const TuningProblem p = LoadTuningProblem(path);
  Evaluator ev(p);
  const TuneResult full = Tune(ev, {});

  TuneOptions killed;
  killed.checkpoint_path = testing::TempDir("tuning_search_resume_ck") + "/checkpoint.json";
  killed.stop_after = 23;  // inside the local phase of this budget
  const TuneResult part = Tune(ev, killed);
  EXPECT_TRUE(part.interrupted);
  EXPECT_EQ(part.stop, TuningStop::kInterrupted);
  EXPECT_EQ(part.evaluations, 23);

  // A search an exception stops keeps its checkpoint: during the resume's replay (here at its
  // first progress report, evaluation 1 of the 23 recorded) the file keeps all 23; after 3 new
  // evaluations, all 26.
  auto recorded = [&] {
    return nlohmann::json::parse(ReadFile(killed.checkpoint_path)).at("evaluations").size();
  };
  struct Stop {};
  for (const long stop_at : {1L, 26L}) {
    TuneOptions stopped;
    stopped.checkpoint_path = killed.checkpoint_path;
    stopped.resume = true;
    stopped.progress_interval = 0;  // a report at every evaluation
    stopped.on_progress = [stop_at](const TuneProgress& pr) {
      if (pr.evaluations >= stop_at) throw Stop{};
    };
    EXPECT_THROW(Tune(ev, stopped), Stop);
    EXPECT_EQ(recorded(), static_cast<size_t>(stop_at == 1 ? 23 : 26)) << stop_at;
  }

  TuneOptions resume;
  resume.checkpoint_path = killed.checkpoint_path;
  resume.resume = true;
  const TuneResult rest = Tune(ev, resume);
  EXPECT_EQ(rest.cached_evaluations, 26);
  EXPECT_EQ(rest.evaluations, full.evaluations);
  ASSERT_EQ(rest.x_best.size(), full.x_best.size());
  for (size_t j = 0; j < full.x_best.size(); ++j) EXPECT_EQ(rest.x_best[j], full.x_best[j]);
  EXPECT_EQ(rest.final.cost, full.final.cost);
  EXPECT_EQ(rest.stop, full.stop);
}

TEST(TuningSearch, ResumeThroughTheCommandMatchesAnUninterruptedCommand) {
  const std::string path = WriteProblem("tuning_search_cli", kTorqueProblem);
  const std::string dir = testing::TempDir("tuning_search_cli_out");
  const testing::CommandResult a = testing::RunBiotrack("tune " + path + " -q --out " + dir + "/a");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const testing::CommandResult b =
      testing::RunBiotrack("tune " + path + " -q --stop-after 30 --out " + dir + "/b");
  EXPECT_EQ(b.exit_code, 3) << b.output;
  const testing::CommandResult c =
      testing::RunBiotrack("tune " + path + " -q --resume --out " + dir + "/b");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  // The tuned configs agree in every gain and cost (the provenance block is the same too).
  EXPECT_EQ(ReadFile(dir + "/a/tuned.yaml"), ReadFile(dir + "/b/tuned.yaml"));
  // tuned.yaml runs; each scenario's tuned config reproduces its tuned cost through `simulate`
  // (the ISE weights are 1: the cost is the sum of summary.json's three ISE values).
  const testing::CommandResult s =
      testing::RunBiotrack("simulate " + dir + "/a/tuned.yaml -q --out " + dir + "/sim");
  EXPECT_EQ(s.exit_code, 0) << s.output;
  const nlohmann::json tuning = nlohmann::json::parse(ReadFile(dir + "/a/tuning.json"));
  for (const auto& sc : tuning.at("scenarios")) {
    const std::string name = sc.at("name").get<std::string>();
    const std::string run = dir + "/sim_" + name;
    const testing::CommandResult r =
        testing::RunBiotrack("simulate " + dir + "/a/scenarios/" + name + ".yaml -q --out " + run);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json sum = nlohmann::json::parse(ReadFile(run + "/summary.json"));
    const auto& ise = sum.at("metrics").at("ise");
    const double cost =
        ise.at("e1").get<double>() + ise.at("e2").get<double>() + ise.at("e3").get<double>();
    // summary.json prints its numbers to round-trip precision: the same run, the same number.
    EXPECT_NEAR(cost, sc.at("final").at("cost").get<double>(), 1e-12 * cost) << name;
  }
}

TEST(TuningSearch, FailedRunsAreLargeFinitePenalties) {
  // A divergence threshold the loop crosses at once: every run "diverges".
  const std::string path = WriteProblem("tuning_search_penalty", R"(scenarios:
  - {name: circle, set: {simulation.duration: 2.0, simulation.divergence_threshold: 0.5}}
parameters:
  controller.dynamic.k4: [0.5, 2.0]
objective: {ise: {e1: 1.0}}
constraints: {max_torque: 50.0}
optimizer: {algorithm: auto, max_evaluations: 12, seed: 1}
)");
  const TuningProblem p = LoadTuningProblem(path);
  Evaluator ev(p, 1);
  for (bool gradient : {false, true}) {
    const Evaluation e = ev.Evaluate({1.0}, gradient);
    EXPECT_FALSE(e.all_ok);
    EXPECT_FALSE(e.feasible);
    EXPECT_TRUE(std::isfinite(e.cost));
    EXPECT_GE(e.cost, kFailurePenalty);
    for (const ConstraintValue& c : e.constraints) {
      EXPECT_TRUE(std::isfinite(c.Scaled()));
      // The simulated maxima are infeasible for the optimizer; closed forms of the gains
      // (control_period4/5) do not depend on the runs.
      if (c.name.rfind("max_", 0) == 0) {
        EXPECT_GT(c.Scaled(), 0.0) << c.name;
      }
    }
    for (double g : e.gradient) EXPECT_TRUE(std::isfinite(g));
  }
  const TuneResult r = Tune(ev, {});
  EXPECT_FALSE(r.final.feasible);
  EXPECT_TRUE(std::isfinite(r.final.cost));
  const testing::CommandResult t = testing::RunBiotrack(
      "tune " + path + " -q --out " + testing::TempDir("tuning_search_penalty_out"));
  EXPECT_EQ(t.exit_code, 2) << t.output;  // a tuned result that violates the constraints
}

// The command's and Python's tune into a folder (workflows/tune.h): a folder holding a previous
// result, with its verify.json and a scenario file the new result does not have, is replaced as a
// whole (Python's copy listed no verify.json, so such a folder was written into file by file and
// kept the stale file); a stopped search writes no result; a resume needs a checkpoint.
TEST(TuningSearch, TuneToFolderReplacesAPreviousResultWhole) {
  const std::string path = WriteProblem("tuning_search_folder", kTorqueProblem);
  const TuningProblem p = LoadTuningProblem(path);
  const std::string dir = testing::TempDir("tuning_search_folder_out") + "/tune";
  workflows::TuneFolderOptions o;
  o.out = dir;
  const TuneResult first = workflows::TuneToFolder(p, o);
  ASSERT_FALSE(first.interrupted);
  ASSERT_TRUE(std::filesystem::exists(dir + "/tuned.yaml"));
  ASSERT_TRUE(std::filesystem::exists(dir + "/verify.json"));
  std::filesystem::create_directories(dir + "/scenarios");
  WriteFileAtomically(dir + "/scenarios/stale.yaml", "# from an older result\n");

  const TuneResult second = workflows::TuneToFolder(p, o);
  EXPECT_EQ(second.final.cost, first.final.cost);  // deterministic: the same search
  EXPECT_FALSE(std::filesystem::exists(dir + "/scenarios/stale.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/tuned.yaml"));

  workflows::TuneFolderOptions stop = o;
  stop.out = testing::TempDir("tuning_search_folder_stop") + "/tune";
  stop.tune.stop_after = 5;
  EXPECT_TRUE(workflows::TuneToFolder(p, stop).interrupted);
  EXPECT_TRUE(std::filesystem::exists(stop.out + "/checkpoint.json"));
  EXPECT_FALSE(std::filesystem::exists(stop.out + "/tuned.yaml"));

  workflows::TuneFolderOptions resume = o;
  resume.out = testing::TempDir("tuning_search_folder_none") + "/tune";
  resume.tune.resume = true;
  try {
    workflows::TuneToFolder(p, resume);
    ADD_FAILURE() << "a resume without a checkpoint ran";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint to resume from (run without --resume)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace biotrack::tuning
