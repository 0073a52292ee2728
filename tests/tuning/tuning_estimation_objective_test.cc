// The tuner scores what the robot did, not what its filters believed: on a sampled scenario with
// filters in the loop (an `estimation` block), `biotrack evaluate`'s cost is the weighted ISE /
// IAE of the true errors, summary.json's `metrics`, not of `metrics_perceived`.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace biotrack {
namespace {

using testing::RunBiotrack;
using testing::SourcePath;

using testing::Slurp;

TEST(TuningEstimationObjective, CostIsOfTheTrueErrors) {
  const std::string dir = testing::TempDir("tune-true-errors");
  const std::string problem = dir + "/problem.yaml";
  std::ofstream(problem) << "base: " << SourcePath("configs/paper/noisy_line_bb_bsmc.yaml")
                         << "\nparameters: {controller.dynamic.k4: [0.5, 2.0]}\n"
                            "objective: {ise: {e1: 1.0, e2: 2.0, e3: 3.0}, iae: {e1: 0.5}, "
                            "normalize: false}\n";
  const auto e = RunBiotrack("evaluate " + problem +
                             " --params '{\"controller.dynamic.k4\": 1.5}' --set "
                             "simulation.duration=5 --threads 1 -q");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  const double cost = nlohmann::json::parse(e.output).at("cost").get<double>();
  const auto s = RunBiotrack("simulate " + SourcePath("configs/paper/noisy_line_bb_bsmc.yaml") +
                             " --set controller.dynamic.k4=1.5 --set simulation.duration=5 --out " +
                             dir + "/run -q");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const auto summary = nlohmann::json::parse(Slurp(dir + "/run/summary.json"));
  auto weighted = [](const nlohmann::json& m) {
    return m["ise"]["e1"].get<double>() + 2.0 * m["ise"]["e2"].get<double>() +
           3.0 * m["ise"]["e3"].get<double>() + 0.5 * m["iae"]["e1"].get<double>();
  };
  const double truth = weighted(summary["metrics"]);
  const double seen = weighted(summary.at("metrics_perceived"));
  // The same run (same config, seed and code) summed with the same weights, printed and parsed
  // at round-trip precision: equal up to the order of a 4-term sum, ~1e-15 relative.
  EXPECT_NEAR(cost, truth, 1e-12 * truth);
  // The perceived cost differs by far more (measured: 2.5e-5 relative), so a tuner reading the
  // perceived errors fails the check above.
  EXPECT_GT(std::abs(seen - truth), 1e-8 * truth);
}

}  // namespace
}  // namespace biotrack
