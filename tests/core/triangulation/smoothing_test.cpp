// SPDX-License-Identifier: BSD-3-Clause
// Tests of vertex smoothing (core/triangulation/smoothing.hpp): its documented invariants, on
// meshes made here in "metric space" and mapped into the plane, so that the metric is constant,
// and on one star in a turning, graded metric against a brute-force optimum.
#include "bitemesh/core/triangulation/smoothing.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <random>

#include "bitemesh/core/algebra/predicates.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/core/quality/quality.hpp"

namespace bitemesh {
namespace {

using Triangles = std::vector<std::array<std::uint32_t, 3>>;

// The plane is A^{-1} of the metric space, so M = A^T A: a 1:4 metric turned by 30 degrees.
Eigen::Matrix2d map_a() {
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  Eigen::Matrix2d r, d;
  r << c, s, -s, c;
  d << 1.0, 0.0, 0.0, 4.0;
  return d * r;
}

struct Mesh {
  std::vector<Vec2> x;
  std::vector<Metric> m;
  Triangles t;
  std::vector<std::uint8_t> movable;
};

double q_of(const Mesh& s, const std::array<std::uint32_t, 3>& t) {
  return triangle_quality(s.x[t[0]], s.x[t[1]], s.x[t[2]], (s.m[t[0]] + s.m[t[1]] + s.m[t[2]]) / 3.0);
}

// An n x n grid of equilateral triangles (rows shifted by half a unit) in metric space, interior
// vertices moved by up to `jitter` in metric units, mapped into the plane.
Mesh lattice(int n, double jitter, unsigned seed) {
  const Eigen::Matrix2d a = map_a(), inv = a.inverse();
  Mesh s;
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const bool inner = i > 0 && j > 0 && i < n - 1 && j < n - 1;
      Vec2 p(i + 0.5 * (j % 2), j * std::sqrt(3.0) / 2);
      if (inner) p += Vec2(u(g), u(g));
      s.x.push_back(inv * p);
      s.movable.push_back(inner ? 1 : 0);
    }
  s.m.assign(s.x.size(), Metric(a.transpose() * a));
  auto id = [n](int i, int j) { return static_cast<std::uint32_t>(j * n + i); };
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      if (j % 2 == 0) {
        s.t.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        s.t.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        s.t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        s.t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      }
    }
  // the map A^{-1} keeps orientation (det A > 0), so every triangle is counter-clockwise
  for (const auto& t : s.t) EXPECT_GT(orient2d(s.x[t[0]], s.x[t[1]], s.x[t[2]]), 0.0);
  return s;
}

FunctionField constant_field(const Metric& m) {
  return FunctionField([m](const Vec2&) { return m; }, "constant");
}

double inverse_sum(const Mesh& s) {
  double sum = 0.0;
  for (const auto& t : s.t) sum += 1.0 / q_of(s, t);
  return sum;
}

double worst(const Mesh& s) {
  double w = 1.0;
  for (const auto& t : s.t) w = std::min(w, q_of(s, t));
  return w;
}

// No star has a triangle below rescue_below, so every move raises its star's harmonic mean, and
// the triangles outside the star keep theirs: the sum of 1/Q over the mesh falls with every move,
// and no triangle falls below min(its star's worst, 0.7).
TEST(Smoothing, RaisesTheHarmonicMeanAndKeepsTheWorst) {
  Mesh s = lattice(12, 0.12, 3);
  const double w0 = worst(s), sum0 = inverse_sum(s);
  ASSERT_GE(w0, 0.7);  // the premise: no rescue
  const FunctionField field = constant_field(s.m[0]);
  SmoothOptions o;
  o.passes = 5;
  o.below = 1.0;  // every vertex may move
  const SmoothReport r = smooth_vertices(s.x, s.m, s.t, s.movable, field, o);
  EXPECT_GT(r.moves, 50u);
  for (const auto& t : s.t) ASSERT_GT(orient2d(s.x[t[0]], s.x[t[1]], s.x[t[2]]), 0.0);
  EXPECT_LT(inverse_sum(s), sum0);
  EXPECT_GE(worst(s), std::min(w0, o.rescue_below) - 1e-12);
  // the lattice is the optimum: smoothing goes most of the way back to it
  EXPECT_LT(inverse_sum(s) - static_cast<double>(s.t.size()), 0.5 * (sum0 - static_cast<double>(s.t.size())));
  // the fixed vertices stayed
  const Mesh fresh = lattice(12, 0.12, 3);
  for (std::size_t v = 0; v < s.x.size(); ++v) {
    if (!s.movable[v]) {
      ASSERT_EQ(s.x[v], fresh.x[v]);
    }
  }
}

// A vertex pushed almost onto an edge of its hexagon (a star with a triangle of Q far below 0.7)
// raises the star's worst Q (the rescue), back towards the centre where every triangle is
// equilateral.
TEST(Smoothing, RescuesAStarWithABadTriangle) {
  Mesh s = lattice(5, 0.0, 1);
  const std::uint32_t centre = 2 * 5 + 2;
  const Eigen::Matrix2d a = map_a();
  const Vec2 home = s.x[centre];
  // the neighbours (3,2) and (3,3) in metric space: push the centre 90 % of the way to their edge
  const Vec2 edge_mid = 0.5 * (a * s.x[2 * 5 + 3] + a * s.x[3 * 5 + 3]);
  s.x[centre] = a.inverse() * (a * home + 0.9 * (edge_mid - a * home));
  std::vector<std::uint32_t> star;
  for (std::uint32_t k = 0; k < s.t.size(); ++k)
    if (std::find(s.t[k].begin(), s.t[k].end(), centre) != s.t[k].end()) star.push_back(k);
  auto star_worst = [&] {
    double w = 1.0;
    for (const std::uint32_t k : star) w = std::min(w, q_of(s, s.t[k]));
    return w;
  };
  const double before = star_worst();
  ASSERT_LT(before, 0.3);
  const FunctionField field = constant_field(s.m[0]);
  SmoothOptions o;
  o.passes = 20;
  smooth_vertices(s.x, s.m, s.t, s.movable, field, o);
  EXPECT_GT(star_worst(), 0.95);
  EXPECT_LT((a * (s.x[centre] - home)).norm(), 0.2);  // from 0.78 away (steps of 1, 1/2, 1/4 only)
}

// One movable vertex in a random star of 5 to 8 fixed neighbours. With rescue_below just under the
// star's worst, the worst is the floor: a move that raises the harmonic mean by lowering the worst
// is refused, however much it would gain, and the harmonic mean never falls.
TEST(Smoothing, NoMoveLowersTheStarsWorstBelowTheFloor) {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Metric m = metric_from_radii(1.0, 0.3, 0.4);
  const FunctionField field = constant_field(m);
  const Eigen::Matrix2d inv = metric_inv_sqrt(m);  // metric space -> plane
  int moved_stars = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Mesh s;
    const int n = 5 + static_cast<int>(u(g) * 4);
    s.x.push_back(inv * Vec2(0.3 * (u(g) - 0.5), 0.3 * (u(g) - 0.5)));
    for (int k = 0; k < n; ++k) {
      const double th = 2 * M_PI * (k + 0.3 * (u(g) - 0.5)) / n, r = 0.7 + 0.6 * u(g);
      s.x.push_back(inv * Vec2(r * std::cos(th), r * std::sin(th)));
    }
    s.m.assign(s.x.size(), m);
    s.movable.assign(s.x.size(), 0);
    s.movable[0] = 1;
    for (int k = 0; k < n; ++k)
      s.t.push_back({0u, static_cast<std::uint32_t>(1 + k), static_cast<std::uint32_t>(1 + (k + 1) % n)});
    bool positive = true;
    for (const auto& t : s.t) positive = positive && orient2d(s.x[t[0]], s.x[t[1]], s.x[t[2]]) > 0;
    if (!positive) continue;
    const double w0 = worst(s), sum0 = inverse_sum(s);
    SmoothOptions o;
    o.passes = 10;
    o.below = 1.0;
    o.rescue_below = w0 - 0.01;  // no rescue; the floor is w0 - 0.01
    const SmoothReport r = smooth_vertices(s.x, s.m, s.t, s.movable, field, o);
    moved_stars += r.moves > 0;
    ASSERT_GE(worst(s), w0 - 0.01) << "trial " << trial;
    ASSERT_LE(inverse_sum(s), sum0 + 1e-12) << "trial " << trial;
  }
  EXPECT_GT(moved_stars, 100);
}

// One movable vertex in a hexagon, in a metric that turns fast along its long axis (1:10, by 0.15
// rad per long radius) and grades (the radii grow by 30 % per unit along x): smoothing leaves the
// vertex where the star's harmonic mean of Q (in the mean of the corners' metrics, the moving
// vertex's taken from the field at its place) is within 0.05 % of the best over a grid of
// 101 x 101 positions (a brute-force reference). With the steps towards the two targets alone
// (compass 0), smoothing stopped 0.38 % short (0.8926 against 0.8960) and this test failed.
TEST(Smoothing, CompassSearchReachesTheStarsOptimum) {
  const FunctionField field(
      [](const Vec2& p) {
        const double g = std::exp(0.3 * p.x());
        return metric_from_radii(g, 0.1 * g, 0.15 * p.x());
      },
      "turning and graded");
  const Eigen::Matrix2d inv = metric_inv_sqrt(field.at(Vec2(0, 0)));
  Mesh s;
  s.x.push_back(inv * Vec2(0.2, -0.15));
  for (int k = 0; k < 6; ++k) s.x.push_back(inv * Vec2(std::cos(k * M_PI / 3), std::sin(k * M_PI / 3)));
  for (const Vec2& p : s.x) s.m.push_back(field.at(p));
  s.movable.assign(s.x.size(), 0);
  s.movable[0] = 1;
  for (std::uint32_t k = 0; k < 6; ++k) s.t.push_back({0u, 1 + k, 1 + (k + 1) % 6});
  auto harmonic_at = [&](const Vec2& p) {
    Mesh trial = s;
    trial.x[0] = p;
    trial.m[0] = field.at(p);
    for (const auto& t : trial.t)
      if (orient2d(trial.x[t[0]], trial.x[t[1]], trial.x[t[2]]) <= 0) return 0.0;
    return static_cast<double>(trial.t.size()) / inverse_sum(trial);
  };
  double best = 0.0;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) best = std::max(best, harmonic_at(inv * Vec2(-0.5 + 0.01 * i, -0.5 + 0.01 * j)));
  ASSERT_GT(best, 0.85);
  const double start = harmonic_at(s.x[0]);
  SmoothOptions o;
  o.passes = 50;
  o.below = 1.0;
  smooth_vertices(s.x, s.m, s.t, s.movable, field, o);
  EXPECT_GT(harmonic_at(s.x[0]), start);
  EXPECT_GT(harmonic_at(s.x[0]), 0.9995 * best) << "best " << best << ", start " << start << ", got " << harmonic_at(s.x[0]);
  EXPECT_EQ(s.m[0], field.at(s.x[0]));  // the moved vertex carries the metric at its new place
}

}  // namespace
}  // namespace bitemesh
