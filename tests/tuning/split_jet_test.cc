// SplitJetGradient (tuning/internal/split_jet.h), the noise fits' gradient in two halves on two
// threads: its cost and gradient are Ceres' AutoDiffFirstOrderFunction's, bit for bit, and the
// gradient matches central differences.

#include "biotrack/tuning/internal/split_jet.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include <ceres/autodiff_first_order_function.h>

#include <algorithm>
#include <cmath>

namespace biotrack::noise_internal {
namespace {

// A likelihood-shaped function of n parameters, with the operations the filter pass uses (exp of
// log variances, products, quotients, log, sqrt) and every parameter coupled to the others.
template <int kN>
struct Coupled {
  template <typename T>
  bool operator()(const T* th, T* cost) const {
    using std::exp;
    using std::log;
    using std::sqrt;
    T total(0.0), running(1.0);
    for (int k = 0; k < 200; ++k) {
      const double z = std::sin(0.37 * k);
      for (int i = 0; i < kN; ++i) {
        const T var = exp(th[i]) + T(0.1) * running;
        total += log(var) + T(z * z) / var;
        running = sqrt(running * running + var) / (T(1.0) + var);
      }
    }
    *cost = total;
    return true;
  }
};

template <int kN>
void ExpectBitForBit() {
  Coupled<kN> f;
  const SplitJetGradient<Coupled<kN>, kN> split(f);
  const ceres::AutoDiffFirstOrderFunction<Coupled<kN>, kN> whole(new Coupled<kN>(f));
  double x[kN];
  for (int i = 0; i < kN; ++i) x[i] = -1.0 + 0.3 * i;
  double cost_split = 0, cost_whole = 0, g_split[kN], g_whole[kN];
  ASSERT_TRUE(split.Evaluate(x, &cost_split, g_split));
  ASSERT_TRUE(whole.Evaluate(x, &cost_whole, g_whole));
  EXPECT_EQ(cost_split, cost_whole);  // bit for bit: the same operations on the value part
  for (int i = 0; i < kN; ++i) EXPECT_EQ(g_split[i], g_whole[i]) << "direction " << i;
  // And in one pass of all directions on the calling thread (the observed information's columns).
  double cost_one = 0, g_one[kN];
  ASSERT_TRUE(split.EvaluateOnThisThread(x, &cost_one, g_one));
  EXPECT_EQ(cost_one, cost_whole);
  for (int i = 0; i < kN; ++i) EXPECT_EQ(g_one[i], g_whole[i]) << "direction " << i;
  // Without a gradient both take the double pass (whose value may differ from a jet's in the
  // last bit: a jet divides by multiplying with the inverse), the same one.
  double plain_split = 0, plain_whole = 0;
  ASSERT_TRUE(split.Evaluate(x, &plain_split, nullptr));
  ASSERT_TRUE(whole.Evaluate(x, &plain_whole, nullptr));
  EXPECT_EQ(plain_split, plain_whole);
  // The gradient against central differences (step 1e-6: truncation ~1e-12 of the second
  // derivative's size, rounding ~1e-16 |cost| / 1e-6 = 1e-10 |cost|; 1e-7 relative bounds both).
  for (int i = 0; i < kN; ++i) {
    double xp[kN], xm[kN], cp = 0, cm = 0;
    std::copy(x, x + kN, xp);
    std::copy(x, x + kN, xm);
    xp[i] += 1e-6;
    xm[i] -= 1e-6;
    f(xp, &cp);
    f(xm, &cm);
    EXPECT_NEAR(g_split[i], (cp - cm) / 2e-6, 1e-7 * std::abs(cost_whole)) << "direction " << i;
  }
}

// The sizes the fits use: 4 and 6 (diagonal velocity, pose), 6 and 12 (full), and an odd one.
TEST(SplitJetGradient, EqualsCeresAutodiffBitForBit) {
  ExpectBitForBit<4>();
  ExpectBitForBit<6>();
  ExpectBitForBit<12>();
  ExpectBitForBit<5>();
}

// OnTwoThreads runs both and rethrows, once both have ended, what either threw: a()'s first.
TEST(OnTwoThreads, RunsBothAndRethrowsTheFirstsFailure) {
  bool ran_a = false, ran_b = false;
  OnTwoThreads([&] { ran_a = true; }, [&] { ran_b = true; });
  EXPECT_TRUE(ran_a && ran_b);
  auto what = [](auto a, auto b) {
    try {
      OnTwoThreads(a, b);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("nothing");
  };
  EXPECT_EQ(what([] { throw std::runtime_error("a"); }, [] {}), "a");
  EXPECT_EQ(what([] {}, [] { throw std::runtime_error("b"); }), "b");
  EXPECT_EQ(what([] { throw std::runtime_error("a"); }, [] { throw std::runtime_error("b"); }),
            "a");
}

}  // namespace
}  // namespace biotrack::noise_internal
