// SPDX-License-Identifier: BSD-3-Clause
// Tests of the ellipse geometry (core/algebra/ellipse.hpp) against brute force in long double.
#include "bitemesh/core/algebra/ellipse.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <random>
#include <utility>
#include <vector>

namespace bitemesh {
namespace {

// Sign changes of level2 - 1 along the boundary of e1, sampled at n angles in long double: the
// number of crossings, resolved down to 2 pi / n.
int brute_force_crossings(const Ellipse& e1, const Ellipse& e2, int n) {
  const Metric w = metric_inv_sqrt(e1.a);
  auto g = [&](long double t) {
    const long double ux = std::cos(t), uy = std::sin(t);
    const long double px = e1.centre.x() + w(0, 0) * ux + w(0, 1) * uy - e2.centre.x();
    const long double py = e1.centre.y() + w(1, 0) * ux + w(1, 1) * uy - e2.centre.y();
    return e2.a(0, 0) * px * px + 2.0L * e2.a(0, 1) * px * py + e2.a(1, 1) * py * py - 1.0L;
  };
  int changes = 0;
  long double prev = g(0);
  for (int i = 1; i <= n; ++i) {
    const long double cur = g(2.0L * M_PI * i / n);
    if ((cur < 0) != (prev < 0)) ++changes;
    prev = cur;
  }
  return changes;
}

Ellipse random_ellipse(std::mt19937_64& g) {
  std::uniform_real_distribution<double> u(0, 1);
  const double r2 = 0.3 + u(g), r1 = r2 * (1 + 9 * u(g));
  return {Vec2(2 * u(g) - 1, 2 * u(g) - 1), metric_from_radii(r1, r2, 2 * M_PI * u(g))};
}

// What every intersection must satisfy: as many points as brute force finds crossings, each on
// both boundaries (to tol_a, tol_b in level), each at c1 + a1^{-1/2} frame with a unit frame, in
// increasing angle on the first ellipse.
void expect_crossings(const Ellipse& a, const Ellipse& b, const EllipseIntersection& r, double tol_a, double tol_b) {
  ASSERT_FALSE(r.coincident);
  ASSERT_EQ(static_cast<int>(r.count), brute_force_crossings(a, b, 20000));
  const Metric w = metric_inv_sqrt(a.a);
  for (std::size_t i = 0; i < r.count; ++i) {
    ASSERT_NEAR(ellipse_level(a, r.points[i]), 1.0, tol_a);
    ASSERT_NEAR(ellipse_level(b, r.points[i]), 1.0, tol_b);
    ASSERT_NEAR(r.frame[i].norm(), 1.0, 1e-15);
    ASSERT_LT((a.centre + w * r.frame[i] - r.points[i]).norm(), 1e-14 * (1.0 + a.centre.norm()));
    if (i > 0) {
      ASSERT_LT(wrap_angle(std::atan2(r.frame[i - 1].y(), r.frame[i - 1].x())),
                wrap_angle(std::atan2(r.frame[i].y(), r.frame[i].x())));
    }
  }
}

TEST(Ellipse, PointAndAngleRoundTrip) {
  std::mt19937_64 g(1);
  for (int k = 0; k < 1000; ++k) {
    const Ellipse e = random_ellipse(g);
    const double t = std::uniform_real_distribution<double>(-3, 3)(g);
    const Vec2 p = ellipse_point(e, t);
    ASSERT_NEAR(ellipse_level(e, p), 1.0, 1e-12);
    ASSERT_NEAR(ellipse_angle(e, p), t, 1e-12);
    ASSERT_TRUE(ellipse_contains(e, e.centre));
  }
  const Ellipse bite = biting_ellipse(Vec2(0, 0), metric_isotropic(0.1), 0.5);  // radius 0.05
  EXPECT_TRUE(ellipse_contains(bite, Vec2(0.0499, 0)));
  EXPECT_FALSE(ellipse_contains(bite, Vec2(0.0501, 0)));
}

// The pseudo-angle orders directions as the angle in [0, 2 pi) does, hits the quarter turns
// exactly, and its inverse gives the direction back.
TEST(Ellipse, PseudoAngleOrdersAsTheAngle) {
  EXPECT_EQ(pseudo_angle(Vec2(2, 0)), 0.0);
  EXPECT_EQ(pseudo_angle(Vec2(0, 3)), 1.0);
  EXPECT_EQ(pseudo_angle(Vec2(-1, 0)), 2.0);
  EXPECT_EQ(pseudo_angle(Vec2(0, -0.5)), 3.0);
  EXPECT_EQ(pseudo_angle(Vec2(1, 1)), 0.5);
  EXPECT_EQ(pseudo_angle(Vec2(1, -1)), 3.5);
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(0, 2 * M_PI);
  std::vector<std::pair<double, double>> seen;  // (angle, pseudo-angle)
  for (int k = 0; k < 20000; ++k) {
    const double t = u(g);
    const Vec2 d(std::cos(t), std::sin(t));
    const double p = pseudo_angle(3.7 * d);
    ASSERT_GE(p, 0.0);
    ASSERT_LT(p, 4.0);
    ASSERT_LT((pseudo_angle_direction(p) - d).norm(), 1e-15) << t;  // a few ulps
    ASSERT_LT((pseudo_angle_direction(p + 4.0) - d).norm(), 2e-15) << t;  // p + 4 rounds p to 8.9e-16
    seen.push_back({wrap_angle(std::atan2(d.y(), d.x())), p});
  }
  std::sort(seen.begin(), seen.end());
  for (std::size_t i = 1; i < seen.size(); ++i) ASSERT_LE(seen[i - 1].second, seen[i].second) << seen[i].first;
  EXPECT_EQ(wrap_pseudo_angle(4.0), 0.0);
  EXPECT_EQ(wrap_pseudo_angle(7.5), 3.5);
  EXPECT_EQ(wrap_pseudo_angle(-0.5), 3.5);
}

TEST(EllipseIntersection, KnownConfigurations) {
  const Ellipse unit{Vec2(0, 0), Metric::Identity()};
  // Two unit circles one apart: (1/2, +-sqrt3/2).
  const auto two = intersect_ellipses(unit, {Vec2(1, 0), Metric::Identity()});
  ASSERT_EQ(two.count, 2u);
  EXPECT_NEAR(two.points[0].x(), 0.5, 1e-13);
  EXPECT_NEAR(std::abs(two.points[0].y()), std::sqrt(3.0) / 2, 1e-13);
  // Crossed ellipses 2 x 0.5 and 0.5 x 2: four points (+-x, +-x), x^2 (1/4 + 4) = 1.
  const Ellipse wide{Vec2(0, 0), metric_from_radii(2, 0.5, 0)}, tall{Vec2(0, 0), metric_from_radii(0.5, 2, 0)};
  const auto four = intersect_ellipses(wide, tall);
  ASSERT_EQ(four.count, 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(std::abs(four.points[i].x()), 1 / std::sqrt(4.25), 1e-12);
    EXPECT_NEAR(std::abs(four.points[i].y()), 1 / std::sqrt(4.25), 1e-12);
  }
  for (std::size_t i = 1; i < 4; ++i) EXPECT_LT(pseudo_angle(four.frame[i - 1]), pseudo_angle(four.frame[i]));
  // Nested and apart: none.
  EXPECT_EQ(intersect_ellipses(unit, {Vec2(0.1, 0), metric_isotropic(0.5)}).count, 0u);
  EXPECT_EQ(intersect_ellipses(unit, {Vec2(5, 0), Metric::Identity()}).count, 0u);
  // Tangent outside (at (1,0)) and inside (at (-1,0)): one point each, flagged.
  const auto out = intersect_ellipses(unit, {Vec2(2, 0), Metric::Identity()});
  ASSERT_EQ(out.count, 1u);
  EXPECT_TRUE(out.tangent[0]);
  EXPECT_NEAR(out.points[0].x(), 1.0, 1e-7);
  const auto in = intersect_ellipses(unit, {Vec2(1, 0), metric_isotropic(2.0)});
  ASSERT_EQ(in.count, 1u);
  EXPECT_TRUE(in.tangent[0]);
  EXPECT_NEAR(in.points[0].x(), -1.0, 1e-7);
  // The same ellipse twice, and concentric circles.
  EXPECT_TRUE(intersect_ellipses(wide, wide).coincident);
  EXPECT_FALSE(intersect_ellipses(unit, {Vec2(0, 0), metric_isotropic(2.0)}).coincident);
  EXPECT_EQ(intersect_ellipses(unit, {Vec2(0, 0), metric_isotropic(2.0)}).count, 0u);
}

TEST(EllipseIntersection, RandomPairsMatchBruteForce) {
  std::mt19937_64 g(7);
  std::array<int, 5> seen{};
  for (int k = 0; k < 600; ++k) {
    const Ellipse a = random_ellipse(g), b = random_ellipse(g);
    const auto r = intersect_ellipses(a, b);
    ASSERT_NO_FATAL_FAILURE(expect_crossings(a, b, r, 1e-10, 1e-9)) << "pair " << k;
    ++seen[r.count];
  }
  EXPECT_GT(seen[0], 30);
  EXPECT_GT(seen[2], 30);
  EXPECT_GT(seen[4], 5);
}

// The closed-form path: pairs with the same matrix (a constant metric) or proportional matrices.
TEST(EllipseIntersection, ProportionalPairsMatchBruteForce) {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::array<int, 5> seen{};
  for (int k = 0; k < 600; ++k) {
    Ellipse a = random_ellipse(g), b = random_ellipse(g);
    b.a = a.a * (k % 2 == 0 ? 1.0 : 0.25 + 3 * u(g));
    const auto r = intersect_ellipses(a, b);
    ASSERT_NO_FATAL_FAILURE(expect_crossings(a, b, r, 1e-12, 1e-11)) << "pair " << k;
    ++seen[r.count];
  }
  EXPECT_GT(seen[0], 30);
  EXPECT_GT(seen[2], 30);
}

// Nearly proportional pairs (a smooth spacing's neighbours): radii within 10 %, axes within 0.05
// rad, centres up to 2.5 of a's radii apart. Most take the path for a dominant first harmonic
// (r > 12 r2 in the notation of ellipse.cpp); counted here from the same coefficients.
TEST(EllipseIntersection, NearlyProportionalPairsMatchBruteForce) {
  std::mt19937_64 g(13);
  std::uniform_real_distribution<double> u(0, 1);
  std::array<int, 5> seen{};
  int dominant = 0;
  const int pairs = 1500;
  for (int k = 0; k < pairs; ++k) {
    const Ellipse a = random_ellipse(g);
    const EllipseShape sh = ellipse_shape(a.a);
    const double scale = k % 3 == 0 ? 1.0 : 0.5 + 1.5 * u(g);
    Ellipse b;
    b.a = metric_from_radii(scale * sh.r1 * (0.9 + 0.2 * u(g)), scale * sh.r2 * (0.9 + 0.2 * u(g)), sh.phi + 0.1 * (u(g) - 0.5));
    const double len = 2.5 * u(g), ang = 2 * M_PI * u(g);
    const Metric w = metric_inv_sqrt(a.a);
    b.centre = a.centre + w * Vec2(len * std::cos(ang), len * std::sin(ang));
    {
      const Metric n = w * b.a * w;
      const Vec2 bv = w * (b.a * (b.centre - a.centre));
      dominant += 2.0 * bv.norm() > 12.0 * std::hypot(0.5 * (n(0, 0) - n(1, 1)), n(0, 1));
    }
    const auto r = intersect_ellipses(a, b);
    ASSERT_NO_FATAL_FAILURE(expect_crossings(a, b, r, 1e-12, 1e-10)) << "pair " << k;
    ++seen[r.count];
  }
  EXPECT_GT(dominant, pairs / 2);
  EXPECT_GT(seen[0], 100);
  EXPECT_GT(seen[2], 300);
}

// Two equal circles touching from outside: one tangent point, midway.
TEST(EllipseIntersection, TouchingCirclesClosedForm) {
  const Ellipse a{Vec2(0, 0), Metric::Identity()}, b{Vec2(2, 0), Metric::Identity()};
  const auto r = intersect_ellipses(a, b);
  ASSERT_EQ(r.count, 1u);
  EXPECT_TRUE(r.tangent[0]);
  EXPECT_NEAR(r.points[0].x(), 1.0, 1e-12);
  EXPECT_NEAR(r.points[0].y(), 0.0, 1e-12);
}

TEST(EllipseIntersection, NearlyIdenticalEllipses) {
  // A thin ellipse and itself rotated by 1e-6 about its centre: four crossings, close to the
  // axes, and brute force agrees.
  const Ellipse a{Vec2(0.3, -0.2), metric_from_radii(3.0, 0.2, 0.4)};
  const Ellipse b{a.centre, metric_from_radii(3.0, 0.2, 0.4 + 1e-6)};
  const auto r = intersect_ellipses(a, b);
  EXPECT_FALSE(r.coincident);
  EXPECT_EQ(r.count, 4u);
  for (std::size_t i = 0; i < r.count; ++i) EXPECT_NEAR(ellipse_level(b, r.points[i]), 1.0, 1e-8);
}

TEST(EllipseSegment, Intersections) {
  const Ellipse unit{Vec2(0, 0), Metric::Identity()};
  const auto through = intersect_ellipse_segment(unit, Vec2(-2, 0), Vec2(2, 0));
  ASSERT_EQ(through.count, 2u);
  EXPECT_NEAR(through.s[0], 0.25, 1e-15);
  EXPECT_NEAR(through.s[1], 0.75, 1e-15);
  EXPECT_EQ(intersect_ellipse_segment(unit, Vec2(0, 0), Vec2(2, 0)).count, 1u);  // from inside
  EXPECT_EQ(intersect_ellipse_segment(unit, Vec2(-0.5, 0), Vec2(0.5, 0)).count, 0u);  // inside
  EXPECT_EQ(intersect_ellipse_segment(unit, Vec2(-2, 2), Vec2(2, 2)).count, 0u);
  const auto touch = intersect_ellipse_segment(unit, Vec2(-2, 1), Vec2(2, 1));
  ASSERT_EQ(touch.count, 1u);
  EXPECT_NEAR(touch.s[0], 0.5, 1e-8);
  const Ellipse thin{Vec2(1, 1), metric_from_radii(2, 0.01, M_PI / 4)};
  const auto diag = intersect_ellipse_segment(thin, Vec2(-3, -3), Vec2(5, 5));
  ASSERT_EQ(diag.count, 2u);
  for (double s : diag.s) EXPECT_NEAR(ellipse_level(thin, Vec2(-3, -3) + s * Vec2(8, 8)), 1.0, 1e-12);
}

}  // namespace
}  // namespace bitemesh
