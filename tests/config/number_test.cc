// The one number reader (core/number.h): YAML 1.2 core-schema floats, the same in a config, a
// tuning problem, a campaign and a deployment file.

#include "biotrack/core/number.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "biotrack/config/config_io.h"
#include "biotrack/tuning/problem.h"
#include "test_util.h"

namespace biotrack {
namespace {

double Read(const char* s) {
  double x = -12345;
  EXPECT_TRUE(ParseNumber(s, &x)) << s;
  return x;
}

TEST(ParseNumber, ReadsDecimalsAndTheCoreSchemaSpecials) {
  // Exact: these decimals are the doubles from_chars rounds them to, the same as the literals.
  EXPECT_EQ(Read("12"), 12.0);
  EXPECT_EQ(Read("+1.5"), 1.5);
  EXPECT_EQ(Read("-2.5e-3"), -2.5e-3);
  EXPECT_EQ(Read(".5"), 0.5);
  const double inf = std::numeric_limits<double>::infinity();
  for (const char* s : {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "inf", "infinity"})
    EXPECT_EQ(Read(s), inf) << s;
  for (const char* s : {"-.inf", "-.Inf", "-.INF", "-inf"}) EXPECT_EQ(Read(s), -inf) << s;
  for (const char* s : {".nan", ".NaN", ".NAN", "nan"}) EXPECT_TRUE(std::isnan(Read(s))) << s;
  // Beyond the double range: +-inf above, +-0 below (as strtod).
  EXPECT_EQ(Read("1e999"), inf);
  EXPECT_EQ(Read("-1e999"), -inf);
  EXPECT_EQ(Read("1e-999"), 0.0);
  EXPECT_TRUE(std::signbit(Read("-1e-999")));
}

TEST(ParseNumber, RefusesWhatIsNotANumber) {
  double x = 7;
  for (const char* s :
       {"", "+", "-", "++1", "+-1", "1.5x", " 1", "1 ", "0x10", ".INf", "1,5", "e5"})
    EXPECT_FALSE(ParseNumber(s, &x)) << "'" << s << "'";
  EXPECT_EQ(x, 7);  // untouched
}

TEST(ParseNumber, ATuningBoundReadsInfinityAsAConfigDoes) {
  // .INF was accepted for a config's torque_limit and refused for a tuning max_torque.
  const std::string dir = testing::TempDir("number_inf");
  std::ofstream(dir + "/p.yaml") << "base: "
                                 << testing::SourcePath("configs/paper/circle_bb_bsmc.yaml")
                                 << "\nscenarios: [{name: circle}]\n"
                                    "parameters: {controller.dynamic.k4: [0.5, 2.0]}\n"
                                    "objective: {ise: {e1: 1.0}}\n"
                                    "constraints: {max_torque: .INF, max_linear_velocity: +.Inf}\n";
  const tuning::TuningProblem p = tuning::LoadTuningProblem(dir + "/p.yaml");
  EXPECT_TRUE(std::isinf(p.constraints.max_torque));
  EXPECT_TRUE(std::isinf(p.constraints.max_linear_velocity));
  const SimConfig c = LoadSimConfig(testing::SourcePath("configs/paper/circle_bb_bsmc.yaml"),
                                    {ParseOverride("robot.torque_limit=.INF")});
  EXPECT_TRUE(std::isinf(c.robot.torque_limit));
}

}  // namespace
}  // namespace biotrack

#include "biotrack/core/internal/hash.h"

namespace biotrack {
namespace {

TEST(Fnv1a, MatchesThePublishedTestVectors) {
  // The FNV reference's 64-bit FNV-1a vectors (exact integers).
  EXPECT_EQ(Fnv1a(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a("foobar"), 0x85944171f73967e8ULL);
  // Continuing from a value is hashing the concatenation.
  EXPECT_EQ(Fnv1a("bar", Fnv1a("foo")), Fnv1a("foobar"));
  EXPECT_EQ(Hex16(0xaf63dc4c8601ec8cULL), "af63dc4c8601ec8c");
}

}  // namespace
}  // namespace biotrack
