// SPDX-License-Identifier: BSD-3-Clause
// Tests of the metric flips (core/triangulation/metric_flips.hpp).
#include "bitemesh/core/triangulation/metric_flips.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "bitemesh/core/algebra/predicates.hpp"

namespace bitemesh {
namespace {

std::vector<std::pair<std::uint32_t, std::uint32_t>> edge_set(const std::vector<std::array<std::uint32_t, 3>>& t2v) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> e;
  for (const auto& t : t2v)
    for (int i = 0; i < 3; ++i) e.emplace_back(std::min(t[i], t[(i + 1) % 3]), std::max(t[i], t[(i + 1) % 3]));
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

// A jittered 15 x 15 grid g in "metric space", sheared and squashed by A^{-1} into the plane (x),
// and the constant metric M = A^T A in which x is g.
struct ShearedGrid {
  std::vector<Vec2> g, x;
  Metric m;
};
ShearedGrid sheared_grid() {
  Eigen::Matrix2d a;
  a << 1.0, 0.8, 0.0, 0.25;
  ShearedGrid s;
  s.m = a.transpose() * a;
  std::mt19937_64 gen(6);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  for (int j = 0; j < 15; ++j)
    for (int i = 0; i < 15; ++i) {
      s.g.emplace_back(i + jitter(gen), j + jitter(gen));
      s.x.push_back(a.inverse() * s.g.back());
    }
  return s;
}

TEST(MetricFlips, ShearedGridRecoversTheTransformedDelaunay) {
  // In the constant metric M, the metric Delaunay triangulation of x = A^{-1} g is the Delaunay
  // triangulation of g.
  const auto [g, x, m] = sheared_grid();
  ConstrainedTriangulation ct = constrained_delaunay(x, {}, {}, false);
  const auto want = edge_set(delaunay(g).t2v);
  ASSERT_NE(edge_set(ct.tri.t2v), want);  // the Euclidean Delaunay of x is different
  const std::vector<Metric> metrics(x.size(), m);
  FlipOptions o;
  o.rho = 1.0;
  const FlipReport r = metric_flips(ct, metrics, o);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.flips, 50u);
  EXPECT_EQ(r.rho_delaunay_edges, r.interior_edges);
  EXPECT_EQ(edge_set(ct.tri.t2v), want);
  const MeshCheck c = check_mesh(ct.tri.vertices, ct.tri.t2v, ct.tri.t2t);
  EXPECT_TRUE(c.ok) << c.problem;
}

// The default rho must undo metric slivers. A 10:1 metric turned 45 degrees makes the Euclidean
// Delaunay triangulation of a lattice a field of needles in the metric, with huge circumcircles;
// Def 4.21's alpha is relative to the circumradius, so rho = 0.95 accepts them (the former default,
// which left 67 % of a square's edges in range). The default must give the metric Delaunay.
TEST(MetricFlips, DefaultRhoLeavesNoMetricSlivers) {
  const Metric m = metric_from_radii(1.0, 0.1, M_PI / 4);
  const Eigen::LLT<Eigen::Matrix2d> llt(m);
  const Eigen::Matrix2d h = llt.matrixU();  // h^T h = m
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  std::vector<Vec2> g, x;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) {
      g.emplace_back(i + 0.5 * (j % 2) + jitter(gen), 0.866 * j + jitter(gen));
      x.push_back(h.inverse() * g.back());
    }
  const auto want = edge_set(delaunay(g).t2v);
  const std::vector<Metric> metrics(x.size(), m);
  ConstrainedTriangulation ct = constrained_delaunay(x, {}, {}, false);
  const FlipReport r = metric_flips(ct, metrics, FlipOptions{});
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(edge_set(ct.tri.t2v), want);
  FlipOptions loose;
  loose.rho = 0.95;
  ConstrainedTriangulation old = constrained_delaunay(x, {}, {}, false);
  metric_flips(old, metrics, loose);
  EXPECT_NE(edge_set(old.tri.t2v), want);  // what the test guards against
}

// The pass bound (issue 9: every loop carries a bound): the sheared grid needs several passes; with
// one allowed, the flips stop after it, say they did not converge, and leave a valid mesh.
TEST(MetricFlips, StopAtThePassBound) {
  const ShearedGrid s = sheared_grid();
  const std::vector<Vec2>& x = s.x;
  const Metric& m = s.m;
  const std::vector<Metric> metrics(x.size(), m);
  FlipOptions o;
  o.rho = 1.0;
  ConstrainedTriangulation full = constrained_delaunay(x, {}, {}, false);
  const FlipReport unbounded = metric_flips(full, metrics, o);
  ASSERT_TRUE(unbounded.converged);
  ASSERT_GT(unbounded.passes, 2);  // else the bound below would not bind
  o.max_passes = 1;
  ConstrainedTriangulation ct = constrained_delaunay(x, {}, {}, false);
  const FlipReport r = metric_flips(ct, metrics, o);
  EXPECT_EQ(r.passes, 1);
  EXPECT_FALSE(r.converged);
  EXPECT_LT(r.flips, unbounded.flips);
  EXPECT_LT(r.rho_delaunay_edges, r.interior_edges);  // the report tells the truth about the result
  const MeshCheck c = check_mesh(ct.tri.vertices, ct.tri.t2v, ct.tri.t2t);
  EXPECT_TRUE(c.ok) << c.problem;
}

TEST(MetricFlips, NeverFlipsConstraintsNorInvertsTriangles) {
  const Domain d = l_shape();
  std::vector<Vec2> pts = d.vertices;
  std::mt19937_64 gen(2);
  std::uniform_real_distribution<double> u(0.0, 2.0);
  const DomainInterior in(d);
  while (pts.size() < 400) {
    const Vec2 p(u(gen), u(gen));
    if (in.classify(p) == 1) pts.push_back(p);
  }
  ConstrainedTriangulation ct = constrained_delaunay(pts, d.segments, d.holes);
  std::vector<Metric> metrics;
  for (const Vec2& p : pts) metrics.push_back(metric_from_radii(0.3, 0.01, 0.4 + p.x()));  // thin, turning
  const FlipReport r = metric_flips(ct, metrics);
  EXPECT_GT(r.flips, 100u);
  MeshCheckOptions o;
  o.expected_area = 3.0;
  for (const auto& s : d.segments) o.segments.push_back({pts[s[0]], pts[s[1]]});
  const MeshCheck c = check_mesh(ct.tri.vertices, ct.tri.t2v, ct.tri.t2t, o);
  EXPECT_TRUE(c.ok) << c.problem;
  EXPECT_GT(r.rho_delaunay_edges, r.interior_edges * 9 / 10);
}

// Max-min quality flips on a Delaunay triangulation of jittered points with a metric that turns
// and grades from vertex to vertex: afterwards no edge of a triangle below `below` has a flip that
// raises its pair's worst Q by more than 1e-3 (a brute-force check over every edge, Q in the mean
// of the corners' metrics), the mesh's worst Q did not fall, and every triangle is positive.
TEST(MetricFlips, QualityFlipsLeaveNoImprovingFlip) {
  std::mt19937_64 gen(17);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<Vec2> x;
  for (int j = 0; j < 14; ++j)
    for (int i = 0; i < 14; ++i) x.emplace_back(i + u(gen), j + u(gen));
  std::vector<Metric> m;
  for (const Vec2& p : x) m.push_back(metric_from_radii(1.5 + 0.1 * p.y(), 0.4, 0.35 * p.x()));
  ConstrainedTriangulation ct = constrained_delaunay(x, {}, {}, false);
  auto q = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    return triangle_quality(x[a], x[b], x[c], (m[a] + m[b] + m[c]) / 3.0);
  };
  auto worst = [&] {
    double w = 1.0;
    for (const auto& t : ct.tri.t2v) w = std::min(w, q(t[0], t[1], t[2]));
    return w;
  };
  const double before = worst();
  const std::size_t nt = ct.tri.t2v.size();
  const double below = 0.9;
  const std::size_t flips = quality_flips(ct, m, below, 50);
  EXPECT_GT(flips, 5u);
  EXPECT_EQ(ct.tri.t2v.size(), nt);
  EXPECT_GE(worst(), before);
  const MeshCheck check = check_mesh(ct.tri.vertices, ct.tri.t2v, ct.tri.t2t);
  EXPECT_TRUE(check.ok) << check.problem;
  std::size_t checked = 0;
  for (std::uint32_t t = 0; t < ct.tri.t2v.size(); ++t) {
    const auto& tv = ct.tri.t2v[t];
    if (!(q(tv[0], tv[1], tv[2]) < below)) continue;
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t nb = ct.tri.t2t[t][i];
      if (nb == Triangulation::kNone) continue;
      const std::uint32_t r = tv[i], a = tv[(i + 1) % 3], b = tv[(i + 2) % 3];
      std::uint32_t s = 0;
      for (const std::uint32_t w : ct.tri.t2v[nb])
        if (w != a && w != b) s = w;
      if (orient2d(x[r], x[a], x[s]) <= 0 || orient2d(x[r], x[s], x[b]) <= 0) continue;  // not convex
      ++checked;
      const double now = std::min(q(r, a, b), q(a, s, b)), flipped = std::min(q(r, a, s), q(r, s, b));
      EXPECT_LE(flipped, now + 1e-3) << "triangle " << t << " edge " << i;
    }
  }
  EXPECT_GT(checked, 10u);
}

TEST(MetricFlips, BadInput) {
  ConstrainedTriangulation ct = constrained_delaunay(std::vector<Vec2>{{0, 0}, {1, 0}, {0, 1}}, {}, {}, false);
  EXPECT_THROW(metric_flips(ct, std::vector<Metric>(2, Metric::Identity())), InvalidInput);
  FlipOptions o;
  o.rho = 1.5;
  EXPECT_THROW(metric_flips(ct, std::vector<Metric>(3, Metric::Identity()), o), InvalidInput);
}

}  // namespace
}  // namespace bitemesh
