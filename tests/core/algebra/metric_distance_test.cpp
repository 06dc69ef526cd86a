// SPDX-License-Identifier: BSD-3-Clause
// Tests of Section 4.4 (core/algebra/metric_distance.hpp): polar function, norms, distances, Lipschitz.
#include "bitemesh/core/algebra/metric_distance.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "core/random_metrics.hpp"

namespace bitemesh {
namespace {

using test::MetricSampler;

// Brute-force mean of g over [0, 2pi) by the trapezoid rule on n points.
template <class G>
double mean_over_turn(const G& g, int n) {
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += g(2 * M_PI * k / n);
  return s / n;
}

TEST(Polar, MatchesFormulaTen) {
  MetricSampler rng(31);
  for (int k = 0; k < 4000; ++k) {
    const double b = rng.log_uniform(0.01, 10), a = b * rng.log_uniform(1.0, 1e3);
    const double phi = rng.uniform(-M_PI, M_PI), t = rng.uniform(-M_PI, M_PI);
    const Metric m = metric_from_radii(a, b, phi);
    const double s = std::sin(t - phi), c = std::cos(t - phi);
    const double formula = a * b / std::sqrt(a * a * s * s + b * b * c * c);
    // u^T M u from the entries loses about eps * cond(M) to cancellation near the major axis.
    ASSERT_NEAR(polar(m, t), formula, test::tol(8, test::cond(m)) * formula);
    ASSERT_NEAR(polar(m, Vec2(3 * std::cos(t), 3 * std::sin(t))), formula, test::tol(8, test::cond(m)) * formula);
  }
}

TEST(Norm, ClosedFormMatchesQuadratureOfEleven) {  // Def 4.13
  MetricSampler rng(32);
  for (int k = 0; k < 300; ++k) {
    const Metric m = rng.metric(30);
    // The trapezoid rule converges geometrically for smooth periodic integrands.
    const double reference = mean_over_turn([&](double t) { return polar(m, t); }, 20000);
    ASSERT_NEAR(metric_norm(m), reference, 1e-12 * reference);
  }
  EXPECT_NEAR(metric_norm(metric_isotropic(2.5)), 2.5, 1e-15);
}

TEST(EllipseDistance, CirclesGiveTheRadiusGap) {  // Def 4.14 respects circles
  MetricSampler rng(33);
  for (int k = 0; k < 1000; ++k) {
    const double a = rng.log_uniform(0.01, 100), b = rng.log_uniform(0.01, 100);
    ASSERT_NEAR(ellipse_distance(metric_isotropic(a), metric_isotropic(b)), std::abs(a - b), 1e-12 * (a + b));
  }
}

TEST(EllipseDistance, NestedEllipsesGiveTheNormGap) {
  // When one ellipse contains the other, |f1 - f2| = f_outer - f_inner, so the distance is the
  // difference of the closed-form norms: an exact reference, also for strong anisotropy.
  MetricSampler rng(34);
  for (int k = 0; k < 1000; ++k) {
    const Metric m1 = rng.metric(1e4), m2 = rng.metric(1e4);
    const Metric inner = intersect(m1, m2);
    const double want = metric_norm(m1) - metric_norm(inner);
    ASSERT_NEAR(ellipse_distance(m1, inner), want, 1e-9 * metric_norm(m1));
  }
}

TEST(EllipseDistance, CrossingEllipsesMatchBruteForce) {
  MetricSampler rng(35);
  int crossing = 0;
  for (int k = 0; k < 200; ++k) {
    const Metric m1 = rng.metric(20), m2 = rng.metric(20);
    auto gap = [&](double t) { return std::abs(polar(m1, t) - polar(m2, t)); };
    // The kinks make the trapezoid rule second order only: 2e5 points give about 1e-9.
    const double reference = mean_over_turn(gap, 200000);
    const double scale = metric_norm(m1) + metric_norm(m2);
    ASSERT_NEAR(ellipse_distance(m1, m2), reference, 1e-8 * scale);
    const bool m1_contains = (unite(m1, m2) - m1).norm() < 1e-12 * m1.norm();
    const bool m2_contains = (unite(m1, m2) - m2).norm() < 1e-12 * m2.norm();
    crossing += !m1_contains && !m2_contains;
  }
  EXPECT_GT(crossing, 30);  // the test really exercises the split at crossings
}

TEST(Distances, AxiomsIncludingTriangleInequality) {  // Defs 4.14 and 4.16
  MetricSampler rng(36);
  for (int k = 0; k < 2000; ++k) {
    const Metric a = rng.metric(100), b = rng.metric(100), c = rng.metric(100);
    const double scale = metric_norm(a) + metric_norm(b) + metric_norm(c);
    for (auto d : {+[](const Metric& x, const Metric& y) { return ellipse_distance(x, y); },
                   +[](const Metric& x, const Metric& y) { return f_distance(x, y); }}) {
      ASSERT_EQ(d(a, a), 0.0);
      ASSERT_GT(d(a, b), 0.0);
      ASSERT_NEAR(d(a, b), d(b, a), 1e-9 * scale);
      ASSERT_LE(d(a, c), d(a, b) + d(b, c) + 1e-9 * scale);
    }
  }
}

TEST(Distances, FNormAndFDistanceInRadii) {  // Defs 4.15, 4.16
  MetricSampler rng(37);
  for (int k = 0; k < 4000; ++k) {
    const double r2 = rng.log_uniform(0.01, 10), r1 = r2 * rng.log_uniform(1, 100), phi = rng.uniform(-3, 3);
    const Metric m = metric_from_radii(r1, r2, phi);
    ASSERT_NEAR(f_norm(m), std::sqrt((r1 * r1 + r2 * r2) / 2), test::tol(8, test::cond(m)) * r1);
    // Same axes: M-tilde differ by diag(dr1, dr2) in the common frame.
    const double s1 = r1 * rng.log_uniform(0.5, 2), s2 = r2 * rng.log_uniform(0.5, 2);
    const Metric n = metric_from_radii(s1, s2, phi);
    ASSERT_NEAR(f_distance(m, n), std::sqrt(((r1 - s1) * (r1 - s1) + (r2 - s2) * (r2 - s2)) / 2), 1e-10 * (r1 + s1));
  }
  EXPECT_NEAR(f_distance(metric_isotropic(1.0), metric_isotropic(3.0)), 2.0, 1e-14);
}

TEST(Distances, SDistanceIsTheRadiusGapAlongTheCentreLine) {  // Def 4.17
  const Metric m = metric_from_radii(4.0, 1.0, 0.0);   // radius 4 along x, 1 along y
  const Metric n = metric_from_radii(2.0, 3.0, 0.0);   // radius 2 along x, 3 along y
  EXPECT_NEAR(s_distance(m, Vec2(0, 0), n, Vec2(5, 0)), 2.0, 1e-14);
  EXPECT_NEAR(s_distance(m, Vec2(0, 0), n, Vec2(0, -7)), 2.0, 1e-14);
  EXPECT_NEAR(s_distance(m, Vec2(1, 1), metric_isotropic(2.5), Vec2(1, 3)), 1.5, 1e-14);
  EXPECT_EQ(s_distance(m, Vec2(1, 1), n, Vec2(1, 1)), 0.0);
}

// A grid of points 0.1 apart with all horizontal and vertical neighbour pairs.
struct Grid {
  std::vector<Vec2> points;
  std::vector<std::array<std::size_t, 2>> pairs;
};

Grid grid(int n) {
  Grid g;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) g.points.emplace_back(0.1 * i, 0.1 * j);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::size_t v = j * n + i;
      if (i + 1 < n) g.pairs.push_back({v, v + 1});
      if (j + 1 < n) g.pairs.push_back({v, v + n});
    }
  return g;
}

TEST(Lipschitz, IsotropicLinearSizeField) {  // Def 4.18: h = 1 + 0.3 x is 0.3-Lipschitz
  const Grid g = grid(11);
  std::vector<Metric> m;
  for (const Vec2& p : g.points) m.push_back(metric_isotropic(1.0 + 0.3 * p.x()));
  for (MetricDistance d : {MetricDistance::kEllipse, MetricDistance::kFrobenius, MetricDistance::kShimada}) {
    const LipschitzEstimate e = lipschitz_coefficient(g.points, m, g.pairs, d);
    EXPECT_NEAR(e.alpha, 0.3, 1e-9);
    ASSERT_NE(e.worst_pair, LipschitzEstimate::npos);
    const auto [i, j] = g.pairs[e.worst_pair];
    EXPECT_NEAR(std::abs(g.points[i].y() - g.points[j].y()), 0.0, 1e-12);  // a horizontal pair
  }
}

TEST(Lipschitz, AnisotropicFieldAndItsWorstPair) {
  // r1 = 1 + 0.2 x along x, r2 = 0.5 fixed, except one spike at point 60.
  Grid g = grid(11);
  std::vector<Metric> m;
  for (const Vec2& p : g.points) m.push_back(metric_from_radii(1.0 + 0.2 * p.x(), 0.5, 0.0));
  EXPECT_NEAR(lipschitz_coefficient(g.points, m, g.pairs, MetricDistance::kFrobenius).alpha, 0.2 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(lipschitz_coefficient(g.points, m, g.pairs, MetricDistance::kShimada).alpha, 0.2, 1e-9);
  m[60] = metric_from_radii(1.0 + 0.2 * g.points[60].x(), 0.9, 0.0);
  const LipschitzEstimate e = lipschitz_coefficient(g.points, m, g.pairs, MetricDistance::kFrobenius);
  const auto [i, j] = g.pairs[e.worst_pair];
  EXPECT_TRUE(i == 60 || j == 60);
  // The worst pair is horizontal: dr1 = 0.02 and dr2 = 0.4 over a distance of 0.1.
  EXPECT_NEAR(e.alpha, std::hypot(0.02, 0.4) / std::sqrt(2.0) / 0.1, 1e-9);
  EXPECT_NEAR(g.points[i].y(), g.points[j].y(), 1e-12);
}

TEST(Lipschitz, BadInput) {
  const std::vector<Vec2> p{{0, 0}, {1, 0}, {1, 0}};
  const std::vector<Metric> m{metric_isotropic(1), metric_isotropic(2), metric_isotropic(3)};
  const std::vector<std::array<std::size_t, 2>> bad{{0, 3}};
  EXPECT_THROW(lipschitz_coefficient(p, m, bad, MetricDistance::kFrobenius), InvalidInput);
  EXPECT_THROW(lipschitz_coefficient(p, std::span<const Metric>(m).first(2), {}, MetricDistance::kFrobenius),
               InvalidInput);
  // Coincident points with different metrics: no finite alpha.
  const std::vector<std::array<std::size_t, 2>> same{{1, 2}};
  EXPECT_TRUE(std::isinf(lipschitz_coefficient(p, m, same, MetricDistance::kFrobenius).alpha));
  EXPECT_EQ(lipschitz_coefficient(p, m, {}, MetricDistance::kFrobenius).worst_pair, LipschitzEstimate::npos);
}

}  // namespace
}  // namespace bitemesh
