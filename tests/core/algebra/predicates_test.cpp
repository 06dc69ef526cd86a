// SPDX-License-Identifier: BSD-3-Clause
// Tests of the exact predicates (core/algebra/predicates.hpp) against exact rational arithmetic.
#include "bitemesh/core/algebra/predicates.hpp"

#include <boost/multiprecision/cpp_int.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

namespace bitemesh {
namespace {

using Rational = boost::multiprecision::cpp_rational;
using boost::multiprecision::cpp_int;

// The exact value of a finite double as a rational: mantissa * 2^exponent.
Rational exact(double x) {
  if (x == 0.0) return Rational(0);
  int e = 0;
  const double m = std::frexp(x, &e);  // x = m 2^e, 0.5 <= |m| < 1
  const auto mi = static_cast<std::int64_t>(std::ldexp(m, 53));
  e -= 53;
  Rational r = Rational(cpp_int(mi));
  if (e > 0) r *= Rational(cpp_int(1) << e);
  if (e < 0) r /= Rational(cpp_int(1) << -e);
  return r;
}

int sgn(const Rational& r) { return r > 0 ? 1 : (r < 0 ? -1 : 0); }

int orient_reference(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Rational ax = exact(a.x()), ay = exact(a.y()), bx = exact(b.x()), by = exact(b.y());
  const Rational cx = exact(c.x()), cy = exact(c.y());
  return sgn(Rational((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)));
}

int incircle_reference(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const Rational dx = exact(d.x()), dy = exact(d.y());
  const Rational adx = exact(a.x()) - dx, ady = exact(a.y()) - dy;
  const Rational bdx = exact(b.x()) - dx, bdy = exact(b.y()) - dy;
  const Rational cdx = exact(c.x()) - dx, cdy = exact(c.y()) - dy;
  const Rational al = adx * adx + ady * ady, bl = bdx * bdx + bdy * bdy, cl = cdx * cdx + cdy * cdy;
  return sgn(Rational(al * (bdx * cdy - bdy * cdx) + bl * (cdx * ady - cdy * adx) + cl * (adx * bdy - ady * bdx)));
}

// Runs `n` cases from `make` through both predicates and the references; returns disagreements.
struct Tally {
  int disagreements = 0;
  int zeros = 0;  // exact degeneracies met: the suite must contain some
  PredicateCounters counters;
};

Tally check_orient(int n, const std::function<std::array<Vec2, 3>()>& make) {
  Tally t;
  for (int k = 0; k < n; ++k) {
    const auto [a, b, c] = make();
    const int want = orient_reference(a, b, c);
    t.zeros += want == 0;
    const int got = orient2d(a, b, c, &t.counters);
    if (got != want) {
      ++t.disagreements;
      ADD_FAILURE() << "orient2d(" << a.transpose() << " | " << b.transpose() << " | " << c.transpose()
                    << ") = " << got << ", exact " << want;
    }
  }
  return t;
}

Tally check_incircle(int n, const std::function<std::array<Vec2, 4>()>& make) {
  Tally t;
  for (int k = 0; k < n; ++k) {
    const auto [a, b, c, d] = make();
    const int want = incircle_reference(a, b, c, d);
    t.zeros += want == 0;
    const int got = incircle(a, b, c, d, &t.counters);
    if (got != want) {
      ++t.disagreements;
      ADD_FAILURE() << std::hexfloat << "incircle(" << a.transpose() << " | " << b.transpose() << " | "
                    << c.transpose() << " | " << d.transpose() << ") = " << got << ", exact " << want;
    }
  }
  return t;
}

class Gen {
 public:
  explicit Gen(unsigned seed) : g_(seed) {}
  double u(double lo = -1, double hi = 1) { return std::uniform_real_distribution<double>(lo, hi)(g_); }
  int i(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g_); }
  // x moved by k ulps, k in [-n, n].
  double ulps(double x, int n) {
    for (int k = i(-n, n); k != 0; k += (k < 0 ? 1 : -1)) x = std::nextafter(x, k < 0 ? -INFINITY : INFINITY);
    return x;
  }

 private:
  std::mt19937_64 g_;
};

TEST(Predicates, KnownSigns) {
  const Vec2 o(0, 0), x(1, 0), y(0, 1), xy(1, 1);
  EXPECT_EQ(orient2d(o, x, y), 1);
  EXPECT_EQ(orient2d(o, y, x), -1);
  EXPECT_EQ(orient2d(o, x, Vec2(2, 0)), 0);
  EXPECT_EQ(incircle(o, x, y, Vec2(0.5, 0.5)), 1);
  EXPECT_EQ(incircle(o, x, y, Vec2(2, 2)), -1);
  EXPECT_EQ(incircle(o, x, y, xy), 0);   // the unit square is cocircular
  EXPECT_EQ(incircle(o, y, x, Vec2(0.5, 0.5)), -1);  // clockwise flips the sign
}

TEST(Predicates, RandomInputsAgreeWithRationals) {
  Gen g(101);
  const Tally o = check_orient(100000, [&] { return std::array<Vec2, 3>{Vec2(g.u(), g.u()), Vec2(g.u(), g.u()), Vec2(g.u(), g.u())}; });
  const Tally c = check_incircle(20000, [&] {
    return std::array<Vec2, 4>{Vec2(g.u(), g.u()), Vec2(g.u(), g.u()), Vec2(g.u(), g.u()), Vec2(g.u(), g.u())};
  });
  EXPECT_EQ(o.disagreements + c.disagreements, 0);
}

TEST(Predicates, NearlyCollinearAgreeWithRationals) {
  Gen g(102);
  const Tally t = check_orient(100000, [&] {
    const Vec2 a(g.u(), g.u()), b(g.u(-1e3, 1e3), g.u(-1e3, 1e3));
    const double s = g.u(-2, 3);
    const Vec2 c = a + s * (b - a);  // on the line, up to rounding
    return std::array<Vec2, 3>{a, b, Vec2(g.ulps(c.x(), 3), g.ulps(c.y(), 3))};
  });
  EXPECT_EQ(t.disagreements, 0);
  EXPECT_GT(t.counters.orient_exact, 50000u);  // the exact stage really ran
}

TEST(Predicates, NearlyCocircularAgreeWithRationals) {
  Gen g(103);
  const Tally t = check_incircle(20000, [&] {
    const Vec2 centre(g.u(-100, 100), g.u(-100, 100));
    const double r = g.u(1e-3, 10);
    auto on_circle = [&] {
      const double th = g.u(0, 2 * M_PI);
      const Vec2 p = centre + r * Vec2(std::cos(th), std::sin(th));
      return Vec2(g.ulps(p.x(), 2), g.ulps(p.y(), 2));
    };
    return std::array<Vec2, 4>{on_circle(), on_circle(), on_circle(), on_circle()};
  });
  EXPECT_EQ(t.disagreements, 0);
  EXPECT_GT(t.counters.incircle_exact, 5000u);
}

TEST(Predicates, GridSnappedPointsAgreeWithRationals) {
  // Points of a tiny grid far from the origin: spacing 2^-40 around 1024. Many exact degeneracies.
  Gen g(104);
  auto grid = [&] { return Vec2(1024.0 + g.i(-4, 4) * 0x1p-40, -512.0 + g.i(-4, 4) * 0x1p-40); };
  const Tally o = check_orient(50000, [&] { return std::array<Vec2, 3>{grid(), grid(), grid()}; });
  const Tally c = check_incircle(20000, [&] { return std::array<Vec2, 4>{grid(), grid(), grid(), grid()}; });
  EXPECT_EQ(o.disagreements + c.disagreements, 0);
  EXPECT_GT(o.zeros, 1000);
  EXPECT_GT(c.zeros, 1000);
}

TEST(Predicates, ExactlyCocircularIntegerPointsAreZero) {
  // Pythagorean points on the circle of radius 5 (scaled by 2^-k and shifted: still exact).
  const std::vector<Vec2> ring{{5, 0}, {4, 3}, {3, 4}, {0, 5}, {-3, 4}, {-4, 3}, {-5, 0}, {-4, -3},
                               {-3, -4}, {0, -5}, {3, -4}, {4, -3}};
  for (int k : {0, 10, 30}) {
    const double s = std::ldexp(1.0, -k);
    const Vec2 shift(3.0, -7.0);
    for (std::size_t i = 0; i + 3 < ring.size(); ++i)
      EXPECT_EQ(incircle(shift + s * ring[i], shift + s * ring[i + 1], shift + s * ring[i + 2], shift + s * ring[i + 3]), 0);
  }
}

TEST(Predicates, PolicyCountsCalls) {
  PredicateCounters counters;
  const ExactPredicates p{&counters};
  EXPECT_EQ(p.orient(Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)), 0);
  EXPECT_EQ(p.in_circle(Vec2(0, 0), Vec2(1, 0), Vec2(0, 1), Vec2(1, 1)), 0);
  EXPECT_EQ(counters.orient_calls, 1u);
  EXPECT_EQ(counters.orient_exact, 1u);
  EXPECT_EQ(counters.incircle_calls, 1u);
  EXPECT_EQ(counters.incircle_exact, 1u);
}

}  // namespace
}  // namespace bitemesh
