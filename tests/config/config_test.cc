// Config loading: defaults, round trips, and the messages bad input gets.
#include "biotrack/config/config_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "biotrack/core/error.h"
#include "biotrack/sim/simulator.h"
#include "test_util.h"

namespace biotrack {
namespace {

using testing::SourcePath;
using testing::TempDir;

using testing::WriteText;

// The message of the InputError that loading `text` throws ("" if none).
std::string LoadError(const std::string& text, std::vector<std::string> sets = {}) {
  const std::string dir = TempDir("config-errors");
  const std::string p = WriteText(dir, "c.yaml", text);
  std::vector<Override> o;
  for (const auto& s : sets) o.push_back(ParseOverride(s));
  try {
    LoadSimConfig(p, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, EmptyMapGivesThePaperDefaultsAndAnEmptyFileIsRefused) {
  EXPECT_NE(LoadError("").find("empty"), std::string::npos);  // a failed write, a wrong path
  EXPECT_EQ(LoadError("{}"), "");
  const std::string dir = TempDir("config-defaults");
  const SimConfig c = LoadSimConfig(WriteText(dir, "c.yaml", "{}"));
  EXPECT_EQ(c.robot.mass, 5.0);
  EXPECT_EQ(c.controller.dynamic.neuron4.A, 8.0);
  EXPECT_EQ(c.controller.kinematic.ramp_time_constant, 0.5);  // BB's default ramp
  const SimConfig cb =
      LoadSimConfig(WriteText(dir, "cb.yaml", "controller: {kinematic: {law: backstepping}}"));
  EXPECT_EQ(cb.controller.kinematic.ramp_time_constant, 0.0);  // off for CB (spec decisions)
}

TEST(Config, ResolvedConfigRoundTripsAndReproducesTheRun) {
  const std::string dir = TempDir("config-roundtrip");
  for (const char* name :
       {"circle_bb_bsmc.yaml", "step_path_cb_smc.yaml", "noisy_line_bb_bsmc.yaml"}) {
    const SimConfig a = LoadSimConfig(SourcePath(std::string("configs/paper/") + name));
    const std::string yaml = SimConfigToYaml(a);
    const SimConfig b = LoadSimConfig(WriteText(dir, name, yaml));
    EXPECT_EQ(SimConfigToYaml(b), yaml) << name;
    EXPECT_EQ(Simulate(a).metrics.ise.e1, Simulate(b).metrics.ise.e1) << name;
  }
}

TEST(Config, SetOverridesApplyAfterTheFile) {
  const std::string dir = TempDir("config-set");
  const std::string p = WriteText(dir, "c.yaml", "controller: {dynamic: {k4: 1.0}}\n");
  const SimConfig c = LoadSimConfig(
      p, {ParseOverride("controller.dynamic.k4=2.5"), ParseOverride("robot.torque_limit=.inf"),
          ParseOverride("reference={type: line, start: [0, 1], velocity: [1, 0]}")});
  EXPECT_EQ(c.controller.dynamic.k4, 2.5);
  EXPECT_TRUE(std::isinf(c.robot.torque_limit));
  EXPECT_EQ(c.reference.type, ReferenceConfig::Type::kLine);
  EXPECT_EQ(c.reference.start[1], 1.0);
}

struct BadCase {
  std::string text;
  std::vector<std::string> sets;
  std::vector<std::string> must_contain;
};

TEST(Config, BadInputIsRejectedWithAMessageNamingWhatIsWrong) {
  const std::vector<BadCase> cases = {
      {"robot:\n  mas: 5\n", {}, {"c.yaml:2", "robot.mas", "did you mean 'mass'"}},
      {"robot: {mass: -1}\n", {}, {"robot.mass", "> 0", "'-1'"}},
      {"robot: {mass: .nan}\n", {}, {"robot.mass", "finite"}},
      {"robot: {mass: heavy}\n", {}, {"robot.mass", "'heavy'"}},
      {"robot: [1, 2]\n", {}, {"robot", "expected a map"}},
      {"controller: {kinematic: {law: bioinspred}}\n",
       {},
       {"controller.kinematic.law", "did you mean 'bioinspired'"}},
      {"reference: {type: circle, radius: 3, start: [0, 0]}\n",
       {},
       {"reference.start", "unknown key"}},
      {"reference: {type: line, velocity: [0, 0]}\n", {}, {"reference.velocity", "nonzero"}},
      {"simulation: {duration: 1.0e12}\n", {}, {"simulation.duration", "limit"}},
      {"simulation: {duration: 1.0e5, sample_time: 1.0e-4}\n",
       {},
       {"simulation.duration", "output samples", "limit"}},
      {"simulation: {duration: 1.005}\n", {}, {"whole number of sample_time"}},
      {"simulation: {reference_derivative: backward_difference}\n", {}, {"sampled"}},
      {"noise: {velocity: {meas_cov: [1, 2, 3]}}\n",
       {},
       {"noise.velocity.meas_cov", "2 variances"}},
      {"noise: {pose: {meas_cov: [[1, 2, 0], [2, 1, 0], [0, 0, 1]]}}\n", {}, {"positive definite"}},
      {"faults: [{at: 4, model: pose, factors: [1.5, 1.5]}]\n",
       {},
       {"faults[0].factors", "3 factors"}},
      {"seed: -3\n", {}, {"seed", "whole number"}},
      {"{}",
       {"controller.dynamic.k4=-2"},
       {"--set controller.dynamic.k4=-2", "controller.dynamic.k4"}},
      {"{}", {"robot.wheel_radiu=1"}, {"--set robot.wheel_radiu=1", "did you mean 'wheel_radius'"}},
      {"robot: {mass: 5\n", {}, {"not valid YAML"}},
      {"- 1\n- 2\n", {}, {"top level", "map"}},
  };
  for (const BadCase& bc : cases) {
    const std::string msg = LoadError(bc.text, bc.sets);
    ASSERT_FALSE(msg.empty()) << "accepted: " << bc.text;
    for (const auto& part : bc.must_contain)
      EXPECT_NE(msg.find(part), std::string::npos) << "message: " << msg << "\nmissing: " << part;
  }
}

TEST(Config, MissingAndBinaryFiles) {
  try {
    LoadSimConfig("/nonexistent/biotrack.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos);
  }
  const std::string dir = TempDir("config-binary");
  const std::string p = dir + "/b.yaml";
  std::ofstream(p, std::ios::binary) << std::string("robot:\0\x01\x02", 9);
  EXPECT_THROW(LoadSimConfig(p), InputError);
}

TEST(Config, FormatNumberRoundTripsAndLooksLikeAFloat) {
  for (double x : {0.1, 1e-8, 5.0, -1.5707963267948966, 1e300, 123456789.0}) {
    const std::string s = FormatNumber(x);
    EXPECT_EQ(std::stod(s), x) << s;
    EXPECT_NE(s.find_first_of(".eE"), std::string::npos) << s;
  }
  EXPECT_EQ(FormatNumber(kInf), ".inf");
}

}  // namespace
}  // namespace biotrack

namespace biotrack {
namespace {

// A key of ten million characters (a Python dict's, or a generated file's) is refused with a
// message of its first 60 characters and its length, not ten megabytes, and "did you mean" does
// not compare it character by character with every known key (EditDistance is exact up to a
// length difference of 32 and the difference beyond: a lower bound).
TEST(Config, AHugeKeyGivesAShortMessage) {
  const std::string key(10000000, 'k');
  YAML::Node n;
  n["robot"][key] = 5.0;
  try {
    ParseSimConfig(n, "big.yaml", ".", {});
    FAIL() << "a key of 10^7 characters was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_LT(what.size(), 1000u);
    EXPECT_NE(what.find("robot." + std::string(54, 'k') + "... (10000006 characters)"),
              std::string::npos)
        << what.substr(0, 300);
    EXPECT_NE(what.find("unknown key"), std::string::npos);
  }
  EXPECT_EQ(EditDistance("mas", "mass"), 1);  // exact when close in length
  EXPECT_EQ(EditDistance(std::string(40, 'a'), "a"), 39);
  EXPECT_EQ(ShortForMessage("robot.mass"), "robot.mass");
  EXPECT_THROW(ParseOverride(std::string(1000000, 'x')), InputError);
  try {
    ParseOverride(std::string(1000000, 'x'));
  } catch (const InputError& e) {
    EXPECT_LT(std::string(e.what()).size(), 300u);
  }
}

}  // namespace
}  // namespace biotrack
