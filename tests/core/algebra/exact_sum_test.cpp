// SPDX-License-Identifier: BSD-3-Clause
// ExactSum (core/algebra/exact_sum.hpp) against the exact sum in integers (Boost.Multiprecision):
// its value is the double nearest the exact sum, ties to even, whatever the order of the terms.
#include "bitemesh/core/algebra/exact_sum.hpp"

#include <boost/multiprecision/cpp_int.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace bitemesh {
namespace {

using boost::multiprecision::cpp_int;

// A finite double as an integer count of 2^-1074.
cpp_int units(double x) {
  if (x == 0.0) return 0;
  int e = 0;
  const double m = std::frexp(std::abs(x), &e);  // |x| = m 2^e, 0.5 <= m < 1
  const auto mi = static_cast<std::int64_t>(std::ldexp(m, 53));
  const int shift = e - 53 + 1074;  // |x| = mi 2^(shift - 1074)
  cpp_int u = shift >= 0 ? cpp_int(mi) << shift : cpp_int(mi) >> -shift;  // exact: x is a multiple of 2^-1074
  return x < 0 ? cpp_int(-u) : u;
}

// Checks that d is the double nearest to `exact` (in units of 2^-1074), ties to even.
void expect_nearest(double d, const cpp_int& exact) {
  ASSERT_TRUE(std::isfinite(d));
  const cpp_int here = units(d);
  const cpp_int err = exact - here;
  const double toward = err > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
  if (err == 0) return;
  const double next = std::nextafter(d, toward);
  ASSERT_TRUE(std::isfinite(next));
  const cpp_int gap = abs(units(next) - here);
  const cpp_int twice = 2 * abs(err);
  EXPECT_LE(twice, gap) << "not the nearest double";
  if (twice == gap) {  // a tie: d's last mantissa bit is 0
    EXPECT_EQ(std::bit_cast<std::uint64_t>(d) & 1U, 0U) << "a tie not rounded to even";
  }
}

double sum_of(const std::vector<double>& xs) {
  ExactSum s;
  for (const double x : xs) s.add(x);
  return s.value();
}

TEST(ExactSum, SmallCasesHaveTheirExactValues) {
  EXPECT_EQ(sum_of({}), 0.0);
  EXPECT_EQ(sum_of({1.0, 1e-300, -1.0}), 1e-300);           // a double sum gives 0
  EXPECT_EQ(sum_of({1e308, 1e308, -1e308}), 1e308);         // a double sum gives inf
  EXPECT_EQ(sum_of({0.1, 0.2, -0.3}), std::ldexp(1.0, -55));   // a double sum gives 2^-54
  const double two53 = std::ldexp(1.0, 53);
  EXPECT_EQ(sum_of({two53, 1.0}), two53);                    // a tie, to even
  EXPECT_EQ(sum_of({two53, 1.0, 1.0}), two53 + 2.0);
  EXPECT_EQ(sum_of({two53, 1.0, std::ldexp(1.0, -1000)}), two53 + 2.0);  // past the tie by a hair
  EXPECT_EQ(sum_of({two53 + 2.0, 1.0}), two53 + 4.0);        // a tie, to even (upward)
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(sum_of({tiny, tiny, tiny}), 3 * tiny);
  EXPECT_EQ(sum_of({std::numeric_limits<double>::min(), -tiny}), std::numeric_limits<double>::min() - tiny);
  EXPECT_EQ(sum_of({-2.5, 1.0}), -1.5);
  const double big = std::numeric_limits<double>::max();
  EXPECT_EQ(sum_of({big, big}), std::numeric_limits<double>::infinity());
  EXPECT_EQ(sum_of({big, big, -big}), big);
}

TEST(ExactSum, InfinitiesAndNaNAsIEEE) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sum_of({1.0, inf}), inf);
  EXPECT_EQ(sum_of({1.0, -inf}), -inf);
  EXPECT_TRUE(std::isnan(sum_of({inf, -inf})));
  EXPECT_TRUE(std::isnan(sum_of({1.0, std::numeric_limits<double>::quiet_NaN()})));
}

// Terms of every magnitude and sign, with cancellations, in several orders and splits: the value
// is the nearest double to the exact sum, and the same bits every time.
TEST(ExactSum, AnyOrderAndSplitGivesTheNearestDoubleToTheExactSum) {
  std::mt19937_64 rng(20261218);
  for (int trial = 0; trial < 60; ++trial) {
    const int spread = trial % 3 == 0 ? 2000 : trial % 3 == 1 ? 60 : 8;  // exponent range
    std::uniform_int_distribution<int> exponent(-1074 + 60, std::min(-1074 + 60 + spread, 960));
    std::uniform_real_distribution<double> mantissa(0.5, 1.0);
    std::vector<double> xs;
    const int n = 1 + trial * 37;
    for (int i = 0; i < n; ++i) {
      double x = std::ldexp(mantissa(rng), trial % 3 == 2 ? exponent(rng) + 1000 : exponent(rng));
      if (rng() & 1) x = -x;
      xs.push_back(x);
      if (rng() % 4 == 0) xs.push_back(-x * 0.5);  // partial cancellations
    }
    if (trial % 5 == 0) xs.push_back(std::numeric_limits<double>::denorm_min());
    cpp_int exact = 0;
    for (const double x : xs) exact += units(x);
    const double first = sum_of(xs);
    expect_nearest(first, exact);
    for (int order = 0; order < 4; ++order) {
      std::shuffle(xs.begin(), xs.end(), rng);
      // split into three sums added together
      ExactSum a, b, c;
      for (std::size_t i = 0; i < xs.size(); ++i) (i % 3 == 0 ? a : i % 3 == 1 ? b : c).add(xs[i]);
      b.add(c);
      a.add(b);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(a.value()), std::bit_cast<std::uint64_t>(first));
      EXPECT_EQ(std::bit_cast<std::uint64_t>(sum_of(xs)), std::bit_cast<std::uint64_t>(first));
    }
  }
}

// Many terms of one sign move the digits far before they are normalised: still exact.
TEST(ExactSum, ManyLargeTermsStayExact) {
  ExactSum s;
  cpp_int exact = 0;
  const double x = std::numeric_limits<double>::max() / 4096;
  for (int i = 0; i < 3000; ++i) {
    s.add(x);
    s.add(-std::ldexp(1.0, -1074));
  }
  for (int i = 0; i < 3000; ++i) exact += units(x) - 1;
  expect_nearest(s.value(), exact);
}

}  // namespace
}  // namespace bitemesh
