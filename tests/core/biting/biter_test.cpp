// SPDX-License-Identifier: BSD-3-Clause
// Tests of the ellipse biter (core/biting/biter.hpp): the packing property and coverage by brute force,
// Theorem 5.1's weak packing, the hexagonal packing of a constant metric, the point count against
// the spacing's estimate, balanced edge protection, fixed points, degenerate domains, the budget.
#include "bitemesh/core/biting/biter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/detail/triangulate_packing.hpp"
#include "bitemesh/core/biting/gap_filling.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"
#include "bitemesh/core/triangulation/cdt.hpp"
#include "bitemesh/core/triangulation/metric_flips.hpp"
#include "bitemesh/core/triangulation/triangulation.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

constexpr double kTol = 1e-9;

Domain polygon(std::vector<Vec2> v, std::vector<Vec2> holes = {}) {
  Domain d;
  d.source = "test polygon";
  const auto n = static_cast<std::uint32_t>(v.size());
  d.vertices = std::move(v);
  d.vertex_markers.assign(n, 1);
  for (std::uint32_t i = 0; i < n; ++i) d.segments.push_back({i, (i + 1) % n});
  d.segment_markers.assign(n, 1);
  d.holes = std::move(holes);
  return d;
}

// Every bitten point lies outside (to rounding) the biting ellipse of every earlier point.
void expect_packing(const Packing& p) {
  std::size_t checked = 0;
  for (std::size_t j = 0; j < p.size(); ++j) {
    if (p.kind[j] == PointKind::kGap) continue;
    for (std::size_t i = 0; i < j; ++i) {
      ASSERT_GE(ellipse_level(p.ellipse(i), p.points[j]), 1.0 - kTol)
          << "point " << j << " (kind " << int(p.kind[j]) << ") inside ellipse " << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 0u);
}

// Grid samples of the domain are each inside some biting ellipse.
void expect_coverage(const Domain& d, const Packing& p, int n = 120) {
  const DomainInterior in(d);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Vec2& v : d.vertices) {
    x0 = std::min(x0, v.x()), x1 = std::max(x1, v.x()), y0 = std::min(y0, v.y()), y1 = std::max(y1, v.y());
  }
  int inside = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec2 q(x0 + (x1 - x0) * (i + 0.5) / n, y0 + (y1 - y0) * (j + 0.5) / n);
      if (in.classify(q) != 1) continue;
      ++inside;
      bool covered = false;
      for (std::size_t k = 0; k < p.size() && !covered; ++k) covered = ellipse_level(p.ellipse(k), q) <= 1.0 + kTol;
      ASSERT_TRUE(covered) << "(" << q.x() << ", " << q.y() << ") is not covered";
    }
  EXPECT_GT(inside, n * n / 10);
}

TEST(Biter, PackingAndCoverageOnBuiltInDomains) {
  const FunctionField iso([](const Vec2&) { return metric_isotropic(0.08); }, "iso");
  const FunctionField aniso([](const Vec2&) { return metric_from_radii(0.2, 0.04, 0.5); }, "aniso");
  const FunctionField layer([](const Vec2& p) {
    return metric_from_radii(0.1, std::min(0.1, 0.01 + 0.3 * std::abs(p.y())), 0.0);
  }, "layer");
  for (const char* name : {"square", "lshape", "annulus", "naca0012"})
    for (const MetricField* f : {static_cast<const MetricField*>(&iso), static_cast<const MetricField*>(&aniso),
                                 static_cast<const MetricField*>(&layer)}) {
      SCOPED_TRACE(std::string(name) + " / " + f->describe());
      const Domain d = builtin_domain(name);
      const ControlSpacing spacing(d, f);
      const Packing p = bite(d, spacing);
      ASSERT_GT(p.size(), 50u);
      expect_packing(p);
      expect_coverage(d, p, 80);
      EXPECT_EQ(p.stats.fixed + p.stats.vertices + p.stats.segment_points + p.stats.interior, p.size());
    }
}

TEST(Biter, BothRulesGivePackings) {
  const Domain d = l_shape();
  const FunctionField f([](const Vec2& p) { return metric_from_radii(0.1, 0.03, p.x()); });
  for (const CandidateRule rule : {CandidateRule::kLayer, CandidateRule::kClosestPair}) {
    BiteOptions o;
    o.rule = rule;
    const Packing p = bite(d, f, o);
    expect_packing(p);
    expect_coverage(d, p);
  }
}

// Theorem 5.1: with f alpha-Lipschitz (an isotropic field h(x) = 0.04 + 0.2 x, alpha = 0.2), the
// ellipses c_b / (2 + alpha c_b) (x) M at the interior points form a weak packing: along the line of
// two centres, the two radii add up to at most the distance.
TEST(Biter, WeakPackingOfTheorem51) {
  const double alpha = 0.2;
  const FunctionField f([](const Vec2& p) { return metric_isotropic(0.04 + 0.2 * p.x()); });
  const Domain d = unit_square();
  BiteOptions o;
  const Packing p = bite(d, f, o);
  const double c = o.c_b, k = c / (2.0 + alpha * c);
  std::size_t pairs = 0;
  for (std::size_t j = 0; j < p.size(); ++j)
    for (std::size_t i = 0; i < j; ++i) {
      if (p.kind[i] != PointKind::kInterior || p.kind[j] != PointKind::kInterior) continue;
      const double hx = 0.04 + 0.2 * p.points[i].x(), hy = 0.04 + 0.2 * p.points[j].x();
      ASSERT_LE(k * (hx + hy), (p.points[i] - p.points[j]).norm() * (1 + kTol)) << i << ", " << j;
      ++pairs;
    }
  EXPECT_GT(pairs, 2000u);
  // And the first condition of the proof: a later point is at least c_b h(x) from an earlier x.
  for (std::size_t j = 0; j < p.size(); ++j)
    for (std::size_t i = 0; i < j; ++i)
      if (p.kind[i] == PointKind::kInterior) {
        ASSERT_GE((p.points[i] - p.points[j]).norm(), c * (0.04 + 0.2 * p.points[i].x()) * (1 - kTol));
      }
}

// A constant metric is a hexagonal packing in metric space away from the boundary and from the
// seams where fronts meet: with c_b = boundary_length = 1, most interior Delaunay edges are one
// metric unit long within 1 %. (The lattice takes its row spacing from the boundary spacing and its
// other sides from c_b: with the defaults, 0.93 and 1, it is isosceles.)
TEST(Biter, ConstantMetricGivesHexagonalPacking) {
  const Metric m = metric_from_radii(0.03, 0.01, 0.3);
  const FunctionField f([&](const Vec2&) { return m; });
  const Domain d = unit_square();
  BiteOptions o;
  o.c_b = 1.0;
  o.boundary_length = 1.0;
  const Packing p = bite(d, f, o);
  // Delaunay in the metric's unit frame, where the metric is the identity.
  const Metric s = metric_sqrt(m);
  std::vector<Vec2> unit_frame;
  for (const Vec2& x : p.points) unit_frame.push_back(s * x);
  const Triangulation t = delaunay(unit_frame);
  std::size_t interior_edges = 0, unit = 0;
  std::vector<double> lengths;
  auto deep = [&](std::uint32_t v) {  // at least 0.1 (3 to 10 metric units) from the boundary
    const Vec2& x = p.points[v];
    return p.kind[v] == PointKind::kInterior && std::min({x.x(), x.y(), 1 - x.x(), 1 - x.y()}) > 0.1;
  };
  for (const auto& tri : t.t2v)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = tri[e], b = tri[(e + 1) % 3];
      if (a > b || !deep(a) || !deep(b)) continue;
      const double l = metric_length(m, p.points[a] - p.points[b]);
      lengths.push_back(l);
      ++interior_edges;
      if (std::abs(l - o.c_b) <= 0.01 * o.c_b) ++unit;
    }
  ASSERT_GT(interior_edges, 1000u);
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  EXPECT_NEAR(lengths[lengths.size() / 2], o.c_b, 0.01 * o.c_b);
  // Measured: 92.5 % (6346 of 6858); the rest are where the lattices grown from the four sides meet.
  EXPECT_GT(double(unit) / double(interior_edges), 0.85);
  std::printf("hexagonal: %zu of %zu deep interior edges within 1 %% of c_b\n", unit, interior_edges);
  const auto in_range = std::count_if(lengths.begin(), lengths.end(), [](double l) { return l <= std::sqrt(2.0); });
  EXPECT_GT(double(in_range) / double(interior_edges), 0.9) << in_range << " of " << interior_edges;
  // No Delaunay edge between two bitten points is shorter than c_b (the packing property).
  for (const double l : lengths) ASSERT_GE(l, o.c_b * (1 - 1e-6));
}

// The point count against the spacing's complexity estimate (the vertex count of a unit mesh), for
// unit biting (c_b = boundary_length = 1). With the default c_b = 0.93 the count is about 1.15 times
// the estimate (docs/biting.md).
TEST(Biter, PointCountMatchesTheEstimate) {
  const FunctionField iso([](const Vec2&) { return metric_isotropic(0.05); });
  const FunctionField aniso([](const Vec2&) { return metric_from_radii(0.1, 0.025, 0.5); });
  for (const char* name : {"square", "lshape", "annulus", "naca0012"})
    for (const MetricField* f : {static_cast<const MetricField*>(&iso), static_cast<const MetricField*>(&aniso)}) {
    SCOPED_TRACE(std::string(name) + (f == &iso ? " isotropic" : " anisotropic"));
    const Domain d = builtin_domain(name);
    const ControlSpacing spacing(d, f);
    BiteOptions o;
    o.c_b = 1.0;
    const Packing p = bite(d, spacing, o);
    const double expected = spacing.report().estimated_vertices;
    // Measured: 0.958 (annulus, isotropic) to 1.052 (square, anisotropic); see docs/biting.md.
    EXPECT_NEAR(double(p.size()) / expected, 1.0, 0.07) << p.size() << " points, expected " << expected;
  }
}

// BiteOptions::c_uniform: where the metric does not change between a point and its parents (a
// constant metric), the interior bites with c_uniform, so the lattice is as dense as c_uniform's:
// at the defaults (c_b 0.93, c_uniform 0.98) the square's isotropic count over the estimate is
// below what c_b alone gives (c_uniform = c_b) by about 0.98 / 0.93, and every interior point's
// scale is c_uniform. With a metric that changes by more than the tolerance per unit, c_b is used.
TEST(Biter, UniformMetricBitesWithCUniform) {
  const FunctionField iso([](const Vec2&) { return metric_isotropic(0.02); });
  const Domain d = unit_square();
  const ControlSpacing spacing(d, &iso);
  BiteOptions o;
  const Packing graded = bite(d, spacing, o);
  o.c_uniform = o.c_b;
  const Packing single = bite(d, spacing, o);
  const double ratio = double(single.size()) / double(graded.size());
  EXPECT_GT(ratio, 1.03);
  EXPECT_LT(ratio, 1.09);
  std::size_t interior = 0;
  for (std::size_t i = 0; i < graded.size(); ++i)
    if (graded.kind[i] == PointKind::kInterior) {
      ++interior;
      EXPECT_NEAR(graded.scale[i], 0.98, 1e-9);
    }
  EXPECT_GT(interior, 2000u);
  // h grows by 0.3 of itself per unit of metric length: the parents are 30 % off, past the tolerance.
  const FunctionField steep([](const Vec2& p) { return metric_isotropic(0.02 * std::exp(0.3 / 0.02 * p.x())); });
  const ControlSpacing steep_spacing(d, &steep, SpacingOptions{.lfs_divisor = 0, .alpha = 0});
  const Packing s = bite(d, steep_spacing, BiteOptions{});
  std::size_t at_c_b = 0;
  for (std::size_t i = 0; i < s.size(); ++i) at_c_b += s.kind[i] == PointKind::kInterior && s.scale[i] == 0.93;
  EXPECT_GT(at_c_b, 0u);
}

// Edge protection: between consecutive protection points of a segment, the metric length is
// within [0.7, 1.42] of the boundary length, for a metric that varies along the segment.
TEST(Biter, BalancedEdgeProtection) {
  const FunctionField f([](const Vec2& p) { return metric_isotropic(0.02 + 0.1 * p.x() + 0.05 * p.y()); });
  const Domain d = unit_square();
  const Packing p = bite(d, f);
  std::size_t checked = 0;
  for (std::size_t s = 0; s < d.segments.size(); ++s)
    for (std::uint32_t i = p.chain_offsets[s]; i + 1 < p.chain_offsets[s + 1]; ++i) {
      const std::uint32_t a = p.chain_points[i], b = p.chain_points[i + 1];
      const double l = edge_length(p.points[a], p.metrics[a], p.points[b], p.metrics[b]);
      EXPECT_GE(l, 0.7) << "segment " << s;
      EXPECT_LE(l, 1.42) << "segment " << s;
      ++checked;
    }
  EXPECT_GT(checked, 40u);
  EXPECT_EQ(p.stats.rejected_boundary, 0u);
}

// Fixed points are kept as given and bitten around.
TEST(Biter, FixedPointsAreBittenAround) {
  const Metric m = metric_isotropic(0.05);
  const FunctionField f([&](const Vec2&) { return m; });
  const Domain d = unit_square();
  std::vector<FixedPoint> fixed;
  for (int i = 1; i < 20; ++i) fixed.push_back({Vec2(0.5, i / 20.0), m, 0.9, -1});
  BiteConstraints constraints;
  constraints.fixed = fixed;
  const Packing p = bite(d, f, {}, constraints);
  ASSERT_EQ(p.stats.fixed, fixed.size());
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    EXPECT_EQ(p.kind[i], PointKind::kFixed);
    EXPECT_EQ(p.points[i], fixed[i].x);
  }
  expect_packing(p);
  expect_coverage(d, p);
}

TEST(Biter, Deterministic) {
  const FunctionField f([](const Vec2& p) { return metric_from_radii(0.1, 0.02, 3 * p.x()); });
  const Domain d = annulus();
  const Packing a = bite(d, f), b = bite(d, f);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]);
}

TEST(Biter, DegenerateDomains) {
  // A thin strip, a 5-degree wedge, a hole close to the boundary, and 1:1000 anisotropy.
  const double w = std::tan(5.0 * M_PI / 180.0);
  struct Case {
    const char* name;
    Domain domain;
    Metric metric;
  };
  std::vector<Case> cases;
  cases.push_back({"thin strip", rectangle(1.0, 0.01), metric_isotropic(0.05)});
  cases.push_back({"wedge", polygon({{0, 0}, {1, 0}, {1, w}}), metric_isotropic(0.05)});
  cases.push_back({"hole near boundary",
                   [] {
                     Domain d = polygon({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
                     const std::uint32_t b = 4;
                     for (const Vec2& v : {Vec2(0.3, 0.01), Vec2(0.7, 0.01), Vec2(0.7, 0.3), Vec2(0.3, 0.3)})
                       d.vertices.push_back(v);
                     for (std::uint32_t i = 0; i < 4; ++i) d.segments.push_back({b + i, b + (i + 1) % 4});
                     d.vertex_markers.assign(8, 1);
                     d.segment_markers.assign(8, 1);
                     d.holes.push_back({0.5, 0.1});
                     return d;
                   }(),
                   metric_isotropic(0.05)});
  cases.push_back({"anisotropy 1:1000", rectangle(1.0, 0.05), metric_from_radii(1.0, 0.001, 0.2)});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    validate_domain(c.domain);
    const Metric m = c.metric;
    const FunctionField f([&](const Vec2&) { return m; });
    SpacingOptions so;
    so.max_anisotropy = 1e4;
    const ControlSpacing spacing(c.domain, &f, so);
    const Packing p = bite(c.domain, spacing);
    expect_packing(p);
    if (p.size() < 20000) expect_coverage(c.domain, p, 60);
    // The triangulated packing is a valid mesh of the domain: the segments unions of edges, the
    // neighbours symmetric, and the area the shoelace area of the domain's loops.
    ConstrainedTriangulation ct = constrained_delaunay(p.points, p.constraints(), c.domain.holes, true);
    metric_flips(ct, p.metrics);
    MeshCheckOptions co;
    for (const auto& s : c.domain.segments) co.segments.push_back({c.domain.vertices[s[0]], c.domain.vertices[s[1]]});
    co.expected_area = test::domain_area(c.domain);
    co.area_tolerance = 1e-12;
    const MeshCheck check = check_mesh(ct.tri.vertices, ct.tri.t2v, ct.tri.t2t, co);
    EXPECT_TRUE(check.ok) << check.problem;
  }
}

TEST(Biter, BudgetAndOptionsAreChecked) {
  const FunctionField f([](const Vec2&) { return metric_isotropic(0.01); });
  const Domain d = unit_square();
  BiteOptions o;
  o.max_points = 500;
  EXPECT_THROW(bite(d, f, o), BudgetExceeded);
  o = {};
  o.c_b = 0.0;
  EXPECT_THROW(bite(d, f, o), InvalidInput);
  o = {};
  o.boundary_length = std::nan("");
  EXPECT_THROW(bite(d, f, o), InvalidInput);
  const FunctionField nan_field([](const Vec2& p) { return p.x() > 0.5 ? Metric::Constant(std::nan("")) : metric_isotropic(0.1); });
  EXPECT_THROW(bite(d, nan_field), InvalidMetric);
}

// Gap filling splits long edges and never creates an edge shorter than its minimum distance.
TEST(Biter, GapFillingSplitsLongEdges) {
  const FunctionField f([](const Vec2& p) {
    return metric_from_radii(0.1, std::min(0.1, 0.004 + 0.3 * std::abs(p.y() - 0.5)), 0.0);
  });
  const Domain d = unit_square();
  Packing p = bite(d, f);
  const std::size_t n0 = p.size();
  Mesh mesh = detail::triangulate_packing(d, p, {});
  auto longest = [&](const Mesh& m, std::size_t& count_long) {
    double worst = 0.0;
    count_long = 0;
    for (const auto& t : m.t2v)
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t a = t[e], b = t[(e + 1) % 3];
        const double l = edge_length(p.points[a], p.metrics[a], p.points[b], p.metrics[b]);
        worst = std::max(worst, l);
        count_long += l > std::sqrt(2.0);
      }
    return worst;
  };
  std::size_t long_before = 0, long_after = 0;
  longest(mesh, long_before);
  const std::size_t added = fill_gaps(p, d, f, mesh.t2v);
  ASSERT_GT(added, 0u);
  mesh = detail::triangulate_packing(d, p, {});
  longest(mesh, long_after);
  EXPECT_LT(long_after, long_before);
  for (std::size_t j = n0; j < p.size(); ++j)
    for (std::size_t i = 0; i < j; ++i) {
      const Vec2 v = p.points[j] - p.points[i];
      ASSERT_GE(std::min(metric_length(p.metrics[i], v), metric_length(p.metrics[j], v)), 0.7 - 1e-12);
    }
}

}  // namespace
}  // namespace bitemesh
