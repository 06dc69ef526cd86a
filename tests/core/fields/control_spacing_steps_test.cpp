// SPDX-License-Identifier: BSD-3-Clause
// Tests of the control spacing's steps one by one (core/src/fields/control_spacing_steps.hpp), each
// against a brute-force reference: the 2:1 balance against a check of every leaf's neighbours, the
// background triangulation against conformity and area, Def 4.19 on isotropic metrics against
// shortest paths, and the size integral against a constant metric's exact value.
#include "fields/control_spacing_steps.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>

#include "bitemesh/core/algebra/predicates.hpp"

namespace bitemesh::detail {
namespace {

// Every leaf whose neighbour across an edge is more than one level coarser.
std::size_t unbalanced_leaves(const Quadtree& qt) {
  std::size_t bad = 0;
  for (const Cell& c : qt.cells) {
    if (c.child >= 0) continue;
    for (const Vec2& p : qt.probes(c))
      if (qt.contains(p) && qt.cells[qt.locate(p)].level < c.level - 1) {
        ++bad;
        break;
      }
  }
  return bad;
}

// The unit square's quadtree with the leaf at `p` split down to `level`.
Quadtree deep_corner(const Vec2& p, int level) {
  Quadtree qt = Quadtree::around(Vec2(0, 0), Vec2(1, 1));
  for (int l = 0; l < level; ++l) qt.split(qt.locate(p));
  return qt;
}

TEST(SpacingSteps, BalanceLeavesNoLeafNextToOneTwoLevelsCoarser) {
  Quadtree qt = deep_corner(Vec2(0.3, 0.01), 7);
  ASSERT_GT(unbalanced_leaves(qt), 0u);  // else the test tests nothing
  const std::size_t before = qt.leaves();
  balance(qt, SpacingOptions{}, "test", nullptr);
  EXPECT_EQ(unbalanced_leaves(qt), 0u);
  EXPECT_GT(qt.leaves(), before);
  // The deep leaves are still there: balancing only splits.
  EXPECT_EQ(qt.cells[qt.locate(Vec2(0.3, 0.01))].level, 7);
}

TEST(SpacingSteps, BalanceRefusesMoreCellsThanTheLimit) {
  Quadtree qt = deep_corner(Vec2(0.3, 0.01), 12);
  SpacingOptions o;
  o.max_cells = qt.leaves() + 3;
  EXPECT_THROW(balance(qt, o, "test", nullptr), BudgetExceeded);
}

TEST(SpacingSteps, LeavesAreTriangulatedConformingly) {
  Quadtree qt = deep_corner(Vec2(0.7, 0.6), 5);
  balance(qt, SpacingOptions{}, "test", nullptr);
  const Background bg = triangulate_leaves(qt, "test", nullptr);
  const Mesh& m = bg.mesh;
  ASSERT_EQ(bg.cells, qt.leaves());
  ASSERT_EQ(bg.node_key.size(), m.vertices.size());
  double area = 0.0;
  for (const auto& t : m.t2v) {
    ASSERT_GT(orient2d(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]), 0) << "a triangle is not counter-clockwise";
    const Vec2 a = m.vertices[t[1]] - m.vertices[t[0]], b = m.vertices[t[2]] - m.vertices[t[0]];
    area += 0.5 * (a.x() * b.y() - a.y() * b.x());
  }
  EXPECT_NEAR(area, qt.size * qt.size, 1e-12);
  // Conforming: no node lies inside another triangle's edge (a hanging node).
  for (const auto& t : m.t2v)
    for (int e = 0; e < 3; ++e) {
      const Vec2 &p = m.vertices[t[e]], &q = m.vertices[t[(e + 1) % 3]];
      for (const Vec2& x : m.vertices) {
        if (x == p || x == q || orient2d(p, q, x) != 0) continue;
        EXPECT_FALSE((x - p).dot(q - p) > 0 && (x - q).dot(p - q) > 0) << "a hanging node on an edge";
      }
    }
}

// Def 4.19 on isotropic metrics, relaxed until nothing changes, is the shortest-path closure of
// the sizes over the edges: h(v) = min over w of h(w) + alpha |path from w to v| (Dijkstra).
TEST(SpacingSteps, LipschitzSmoothingOfSizesIsTheShortestPathClosure) {
  Quadtree qt = deep_corner(Vec2(0.2, 0.3), 4);
  balance(qt, SpacingOptions{}, "test", nullptr);
  const Background bg = triangulate_leaves(qt, "test", nullptr);
  const Mesh& m = bg.mesh;
  const std::size_t n = m.vertices.size();
  std::vector<double> h(n);
  for (std::size_t v = 0; v < n; ++v) h[v] = 0.5 + 0.3 * std::sin(7.0 * m.vertices[v].x()) * std::cos(5.0 * m.vertices[v].y());
  h[n / 2] = 0.001;  // a dip the smoothing must spread
  std::vector<Metric> metrics(n);
  for (std::size_t v = 0; v < n; ++v) metrics[v] = metric_isotropic(h[v]);
  const double alpha = 0.3;
  const LipschitzSmoothing s = smooth_lipschitz(m, metrics, alpha, 400);
  ASSERT_TRUE(s.converged);
  EXPECT_GT(s.reduced, 0u);
  // Dijkstra from every node at once, each starting at its own size.
  std::vector<std::vector<std::pair<std::size_t, double>>> adj(n);
  for (const auto& t : m.t2v)
    for (int e = 0; e < 3; ++e) {
      const std::size_t a = t[e], b = t[(e + 1) % 3];
      const double d = alpha * (m.vertices[a] - m.vertices[b]).norm();
      adj[a].push_back({b, d});
      adj[b].push_back({a, d});
    }
  std::vector<double> best = h;
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (std::size_t v = 0; v < n; ++v) heap.push({h[v], v});
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > best[v]) continue;
    for (const auto& [u, w] : adj[v])
      if (d + w < best[u]) heap.push({best[u] = d + w, u});
  }
  for (std::size_t v = 0; v < n; ++v) {
    const EllipseShape e = ellipse_shape(metrics[v]);
    EXPECT_NEAR(e.r1, best[v], 1e-8 * best[v]) << "node " << v;
    EXPECT_NEAR(e.r2, best[v], 1e-8 * best[v]) << "node " << v;
  }
}

// The three spaces on one edge, exactly. Node A's ellipse is 0.1 along x and 0.001 along y; node B
// is coarse, either 0.01 above A (across: 10 of A's metric lengths) or 0.05 beside it (along: 0.5).
// Across: Def 4.19 gives B A's radii plus alpha d = 0.003 (0.103 and 0.004); metric space both times
// 1 + alpha 10 = 4 (0.4 and 0.004), the shape A had; mixed the larger of each (0.4, 0.004). Along:
// physical plus 0.015 (0.115, 0.016), metric times 1.15 (0.115, 0.00115), mixed (0.115, 0.016).
TEST(SpacingSteps, GradationSpacesOnOneEdgeGiveTheirRadiiExactly) {
  using Space = SpacingOptions::GradationSpace;
  struct Case {
    Vec2 b;
    Space space;
    double r_along_x, r_along_y;
  };
  const Case cases[] = {
      {Vec2(0, 0.01), Space::kPhysical, 0.103, 0.004}, {Vec2(0, 0.01), Space::kMetric, 0.4, 0.004},
      {Vec2(0, 0.01), Space::kMixed, 0.4, 0.004},      {Vec2(0.05, 0), Space::kPhysical, 0.115, 0.016},
      {Vec2(0.05, 0), Space::kMetric, 0.115, 0.00115}, {Vec2(0.05, 0), Space::kMixed, 0.115, 0.016},
  };
  const Metric thin = metric_from_radii(0.1, 0.001, 0.0);
  for (const Case& c : cases) {
    Mesh m;
    m.vertices = {Vec2(0, 0), c.b, Vec2(50, 50)};
    m.t2v = {{0u, 1u, 2u}};
    std::vector<Metric> metrics{thin, metric_isotropic(1.0), metric_isotropic(1.0)};
    const LipschitzSmoothing s = smooth_lipschitz(m, metrics, 0.3, 400, c.space);
    ASSERT_TRUE(s.converged);
    const Metric want = metric_from_radii(c.r_along_x, c.r_along_y, 0.0);
    EXPECT_LT((metrics[1] - want).norm(), 1e-9 * want.norm())
        << "space " << int(c.space) << " at " << c.b.transpose() << "\n" << metrics[1];
    EXPECT_LT((metrics[0] - thin).norm(), 1e-12 * thin.norm());  // the finer node is left alone
  }
}

// Each space, relaxed until nothing changes, is at its fixed point: along every edge (u, v), v's
// ellipse lies inside u's expanded by that space's rule (M_v - E positive semi-definite), E built by
// the formulas from u's radii and axis (ellipse_shape), not by the code's own expansion.
TEST(SpacingSteps, EveryGradationSpaceReachesItsFixedPoint) {
  using Space = SpacingOptions::GradationSpace;
  Quadtree qt = deep_corner(Vec2(0.2, 0.3), 4);
  balance(qt, SpacingOptions{}, "test", nullptr);
  const Background bg = triangulate_leaves(qt, "test", nullptr);
  const Mesh& m = bg.mesh;
  std::vector<Metric> start;
  for (const Vec2& p : m.vertices)  // a thin layer along y = 0.5 that turns with x
    start.push_back(metric_from_radii(0.2, 0.001 + 0.5 * std::abs(p.y() - 0.5), 0.8 * p.x()));
  const double alpha = 0.3;
  for (const Space space : {Space::kPhysical, Space::kMetric, Space::kMixed}) {
    std::vector<Metric> metrics = start;
    const LipschitzSmoothing s = smooth_lipschitz(m, metrics, alpha, 400, space);
    ASSERT_TRUE(s.converged);
    EXPECT_GT(s.reduced, 0u);
    std::size_t edges = 0;
    for (const auto& t : m.t2v)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t u = t[k], v = t[(k + 1) % 3];
        for (const auto& [a, b] : {std::pair{u, v}, std::pair{v, u}}) {
          const Vec2 d = m.vertices[b] - m.vertices[a];
          const double f = 1.0 + alpha * std::sqrt(d.dot(metrics[a] * d)), c = alpha * d.norm();
          const EllipseShape sh = ellipse_shape(metrics[a]);
          auto grown = [&](double r) {
            return space == Space::kPhysical ? r + c : space == Space::kMetric ? r * f : std::max(r + c, r * f);
          };
          const Metric e = metric_from_radii(grown(sh.r1), grown(sh.r2), sh.phi);
          EXPECT_GE(sym_eigen(metrics[b] - e).l_min, -1e-8 * metrics[b].norm())
              << "space " << int(space) << ", edge " << a << " -> " << b;
          ++edges;
        }
      }
    EXPECT_GT(edges, 100u);
    for (std::size_t v = 0; v < metrics.size(); ++v)  // only ever finer
      EXPECT_GE(sym_eigen(metrics[v] - start[v]).l_min, -1e-9 * metrics[v].norm()) << "node " << v;
  }
}

TEST(SpacingSteps, MetricAreaOfAConstantMetricIsItsDeterminantTimesTheArea) {
  Domain d = unit_square();
  Quadtree qt = deep_corner(Vec2(0.5, 0.5), 3);
  balance(qt, SpacingOptions{}, "test", nullptr);
  const Background bg = triangulate_leaves(qt, "test", nullptr);
  const Metric m = metric_from_radii(0.1, 0.02, 0.4);
  const std::vector<Metric> metrics(bg.mesh.vertices.size(), m);
  // The background covers the root, a little larger than the square: only the triangles whose
  // centroid is inside count, and every triangle inside the square's leaves does.
  const double area = metric_area(bg.mesh, metrics, d, nullptr);
  EXPECT_NEAR(area, std::sqrt(metric_det(m)), 1e-6 * std::sqrt(metric_det(m)));
}

// The demand: the numerical metric n lfs n the sizes at size points, clamped.
TEST(SpacingSteps, DemandIntersectsTheSizePointsAndClamps) {
  Domain d = unit_square();
  d.size_points.push_back({Vec2(0.5, 0.5), 0.01});
  const FunctionField big([](const Vec2&) { return metric_isotropic(10.0); });
  SpacingOptions o;
  o.lfs_divisor = 0;  // the numerical metric and the size points only
  o.hmax = 0.2;
  const Demand demand(d, &big, o, nullptr);
  for (const Vec2& p : {Vec2(0.5, 0.5), Vec2(0.52, 0.5), Vec2(0.9, 0.1)}) {
    const double expected = std::min(0.2, 0.01 + (p - Vec2(0.5, 0.5)).norm());
    const EllipseShape e = ellipse_shape(demand.at(p));
    EXPECT_NEAR(e.r1, expected, 1e-12) << p.transpose();
    EXPECT_NEAR(e.r2, expected, 1e-12) << p.transpose();
  }
  // at_all gives at()'s bits.
  const std::vector<Vec2> points{Vec2(0.1, 0.2), Vec2(0.5, 0.5), Vec2(0.7, 0.9)};
  std::vector<Metric> out(points.size());
  demand.at_all(points, out);
  for (std::size_t k = 0; k < points.size(); ++k) EXPECT_EQ(out[k], demand.at(points[k]));
}

}  // namespace
}  // namespace bitemesh::detail
