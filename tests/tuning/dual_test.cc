// Dual<N> (tuning/internal/dual.h), the forward-mode numbers of the sensitivity solver: every
// operation against its closed-form derivative, and the value part against the same expression on
// doubles.

#include "biotrack/tuning/internal/dual.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace biotrack::tuning {
namespace {

using D = Dual<2>;

D Var(double value, int k) {
  D d(value);
  d.v[k] = 1.0;
  return d;
}

// f(x, y) = sin(x) exp(y) / (x + y) - cos(x y) + |x - 2 y| + 3 / x - 2 x + y / 4 + max(x, y),
// its partial derivatives by hand:
//   df/dx = [cos(x) exp(y) (x + y) - sin(x) exp(y)] / (x + y)^2 + y sin(x y) + sgn(x - 2 y)
//           - 3 / x^2 - 2 + [x >= y]
//   df/dy = [sin(x) exp(y) (x + y) - sin(x) exp(y)] / (x + y)^2 + x sin(x y) - 2 sgn(x - 2 y)
//           + 1 / 4 + [y > x]
template <typename T>
T F(const T& x, const T& y) {
  using std::abs;
  using std::cos;
  using std::exp;
  using std::max;
  using std::sin;
  return sin(x) * exp(y) / (x + y) - cos(x * y) + abs(x - 2.0 * y) + 3.0 / x - 2.0 * x + y / 4.0 +
         max(x, y);
}

TEST(Dual, OperationsMatchClosedFormDerivatives) {
  for (const auto& [x, y] : {std::pair{0.7, 1.3}, std::pair{2.1, -0.4}, std::pair{-1.5, 0.9}}) {
    const D f = F(Var(x, 0), Var(y, 1));
    // The value part runs the same double operations in the same order: equal to the bit.
    EXPECT_EQ(f.a, F(x, y));
    const double s = x + y, e = std::exp(y), sg = x - 2 * y > 0 ? 1.0 : -1.0;
    const double dfdx = (std::cos(x) * e * s - std::sin(x) * e) / (s * s) + y * std::sin(x * y) +
                        sg - 3.0 / (x * x) - 2.0 + (x >= y ? 1.0 : 0.0);
    const double dfdy = (std::sin(x) * e * s - std::sin(x) * e) / (s * s) + x * std::sin(x * y) -
                        2.0 * sg + 0.25 + (y > x ? 1.0 : 0.0);
    // Both sides round differently (a few ulps of terms of size ~10): 1e-13 absolute.
    EXPECT_NEAR(f.v[0], dfdx, 1e-13) << x << " " << y;
    EXPECT_NEAR(f.v[1], dfdy, 1e-13) << x << " " << y;
  }
}

TEST(Dual, CompoundAssignmentsAgreeWithTheBinaryOperators) {
  const D x = Var(1.7, 0), y = Var(-0.6, 1);
  D a = x;
  a += y;
  a *= x;
  a -= 2.0;
  a /= y;
  a *= 3.0;
  a += 0.5;
  const D b = ((x + y) * x - 2.0) / y * 3.0 + 0.5;
  EXPECT_EQ(a.a, b.a);
  EXPECT_EQ(a.v[0], b.v[0]);
  EXPECT_EQ(a.v[1], b.v[1]);
}

}  // namespace
}  // namespace biotrack::tuning
