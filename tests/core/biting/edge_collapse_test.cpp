// SPDX-License-Identifier: BSD-3-Clause
// Tests of short-edge collapse (core/biting/edge_collapse.hpp): the point it must remove from a
// lattice, the points it must never touch, what it does to a bitten packing under a turning metric
// (short edges measured by brute force), determinism and bad options.
#include "bitemesh/core/biting/edge_collapse.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "bitemesh/core/detail/triangulate_packing.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"
#include "bitemesh/core/triangulation/cdt.hpp"
#include "bitemesh/core/triangulation/collapse.hpp"
#include "bitemesh/core/triangulation/metric_flips.hpp"

namespace bitemesh {
namespace {

Domain unit_square() {
  Domain d;
  d.source = "unit square";
  d.vertices = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  d.vertex_markers.assign(4, 1);
  d.segments = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  d.segment_markers.assign(4, 1);
  return d;
}

void add(Packing& p, const Vec2& x, const Metric& m, PointKind kind, std::int32_t entity) {
  p.points.push_back(x);
  p.metrics.push_back(m);
  p.scale.push_back(0.93);
  p.kind.push_back(kind);
  p.entity.push_back(entity);
}

// The square lattice of spacing 1/n on the unit square: corners, segment points with their chains,
// interior points. Under the isotropic size 0.105 and n = 10 its edges are 0.952 long, its
// diagonals 1.347.
Packing lattice(int n, const Metric& m) {
  Packing p;
  const double h = 1.0 / n;
  for (int v = 0; v < 4; ++v) add(p, unit_square().vertices[static_cast<std::size_t>(v)], m, PointKind::kVertex, v);
  const Domain d = unit_square();
  p.chain_offsets.push_back(0);
  for (std::uint32_t s = 0; s < 4; ++s) {
    const Vec2 a = d.vertices[d.segments[s][0]], b = d.vertices[d.segments[s][1]];
    p.chain_points.push_back(d.segments[s][0]);
    for (int i = 1; i < n; ++i) {
      p.chain_points.push_back(static_cast<std::uint32_t>(p.size()));
      add(p, a + (i * h) * (b - a), m, PointKind::kSegment, static_cast<std::int32_t>(s));
    }
    p.chain_points.push_back(d.segments[s][1]);
    p.chain_offsets.push_back(static_cast<std::uint32_t>(p.chain_points.size()));
  }
  for (int i = 1; i < n; ++i)
    for (int j = 1; j < n; ++j) add(p, {i * h, j * h}, m, PointKind::kInterior, -1);
  return p;
}

// The boundary points, by position, in chain order: what collapse must leave as it is.
std::vector<std::vector<Vec2>> chains(const Packing& p) {
  std::vector<std::vector<Vec2>> out;
  for (std::size_t s = 0; s + 1 < p.chain_offsets.size(); ++s) {
    out.emplace_back();
    for (std::uint32_t i = p.chain_offsets[s]; i < p.chain_offsets[s + 1]; ++i) out.back().push_back(p.points[p.chain_points[i]]);
  }
  return out;
}

// A lattice point with a stray point 0.03 away: the stray goes (merging at the midpoint would make
// its diagonals 1.45 long), its neighbour stays where it was, and nothing else moves.
TEST(EdgeCollapse, RemovesTheStrayPointOfALattice) {
  const Metric m = metric_isotropic(0.105);
  const FunctionField f([m](const Vec2&) { return m; });
  const Domain d = unit_square();
  Packing p = lattice(10, m);
  const std::vector<Vec2> before = p.points;
  add(p, {0.53, 0.5}, m, PointKind::kInterior, -1);
  const Mesh mesh = detail::triangulate_packing(d, p, {});
  const CollapseReport r = collapse_short_edges(p, d, f, mesh.t2v);
  EXPECT_EQ(r.short_edges, 2u);  // the stray's edges to (0.5, 0.5) and (0.6, 0.5): 0.29 and 0.67 long
  EXPECT_EQ(r.collapsed, 1u);
  ASSERT_EQ(p.size(), before.size());
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_EQ(p.points[i], before[i]) << i;
  // Again: nothing short is left.
  const Mesh again = detail::triangulate_packing(d, p, {});
  EXPECT_EQ(collapse_short_edges(p, d, f, again.t2v).short_edges, 0u);
}

// Two free points close together, each with room around it, merge at their midpoint.
TEST(EdgeCollapse, MergesTwoFreePointsAtTheirMidpoint) {
  const Metric m = metric_isotropic(0.105);
  const FunctionField f([m](const Vec2&) { return m; });
  const Domain d = unit_square();
  Packing p = lattice(10, m);
  // Replace the lattice point (0.5, 0.5) by two points 0.04 apart on either side of it.
  const auto centre = std::find(p.points.begin(), p.points.end(), Vec2(0.5, 0.5)) - p.points.begin();
  p.points[static_cast<std::size_t>(centre)] = {0.48, 0.5};
  add(p, {0.52, 0.5}, m, PointKind::kInterior, -1);
  const Mesh mesh = detail::triangulate_packing(d, p, {});
  const CollapseReport r = collapse_short_edges(p, d, f, mesh.t2v);
  EXPECT_EQ(r.collapsed, 1u);
  EXPECT_EQ(std::count(p.points.begin(), p.points.end(), Vec2(0.5, 0.5)), 1);
  EXPECT_EQ(std::count(p.points.begin(), p.points.end(), Vec2(0.48, 0.5)), 0);
  EXPECT_EQ(std::count(p.points.begin(), p.points.end(), Vec2(0.52, 0.5)), 0);
}

// Boundary points are never removed or moved, however close: a crowded chain stays as it is.
TEST(EdgeCollapse, NeverTouchesTheBoundary) {
  const Metric m = metric_isotropic(0.105);
  const FunctionField f([m](const Vec2&) { return m; });
  const Domain d = unit_square();
  Packing p = lattice(10, m);
  // A segment point squeezed next to another on the bottom side, both kept.
  const std::size_t extra = p.size();
  add(p, {0.52, 0.0}, m, PointKind::kSegment, 0);
  p.chain_points.insert(p.chain_points.begin() + 6, static_cast<std::uint32_t>(extra));  // after (0.5, 0)
  for (std::size_t s = 1; s < p.chain_offsets.size(); ++s) ++p.chain_offsets[s];
  const auto before = chains(p);
  ASSERT_EQ(before[0][6], Vec2(0.52, 0.0));
  const Mesh mesh = detail::triangulate_packing(d, p, {});
  const CollapseReport r = collapse_short_edges(p, d, f, mesh.t2v);
  EXPECT_EQ(r.short_edges, 0u);  // no free end
  EXPECT_EQ(r.collapsed, 0u);
  EXPECT_EQ(chains(p), before);
}

// Simpson's rule over the field itself at many points: the brute-force length of an edge.
double true_length(const MetricField& f, const Vec2& a, const Vec2& b) {
  constexpr int kSteps = 32;
  double l = 0.0;
  for (int i = 0; i < kSteps; ++i) l += metric_length(f.at(a + ((i + 0.5) / kSteps) * (b - a)), b - a) / kSteps;
  return l;
}

// A bitten packing under a 1:10 metric whose direction turns by pi across the square (the
// conformity suite's square-rotating case, smaller): collapse removes points (never a boundary
// point), the triangulation of what is left is valid, and it has fewer short edges by brute force.
// The same input gives the same packing.
TEST(EdgeCollapse, FewerShortEdgesUnderATurningMetric) {
  const FunctionField f([](const Vec2& x) { return metric_from_radii(0.08, 0.008, 3.14159265358979 * x.x()); });
  const Domain d = unit_square();
  const Packing bitten = bite(d, f);
  auto count_short = [&](const Packing& p, const Mesh& mesh) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (const auto& t : mesh.t2v)
      for (int i = 0; i < 3; ++i) edges.insert(std::minmax(t[i], t[(i + 1) % 3]));
    std::size_t n = 0;
    for (const auto& [a, b] : edges) n += true_length(f, p.points[a], p.points[b]) < 0.8;
    return n;
  };
  Packing p = bitten;
  const Mesh before = detail::triangulate_packing(d, p, {});
  const std::size_t short_before = count_short(p, before);
  ASSERT_GT(short_before, 20u);
  const auto boundary = chains(p);
  const CollapseReport r = collapse_short_edges(p, d, f, before.t2v);
  EXPECT_GT(r.collapsed, 0u);
  EXPECT_EQ(p.size() + r.collapsed, bitten.size());
  EXPECT_EQ(chains(p), boundary);
  const Mesh after = detail::triangulate_packing(d, p, {});
  MeshCheckOptions o;
  o.expected_area = 1.0;
  o.area_tolerance = 1e-9;
  const MeshCheck c = check_mesh(after.vertices, after.t2v, {}, o);
  EXPECT_TRUE(c.ok) << c.problem;
  EXPECT_LT(count_short(p, after), short_before);
  Packing q = bitten;
  collapse_short_edges(q, d, f, before.t2v);
  EXPECT_EQ(q.points, p.points);
}

// A dying triangle's constrained side passes its flag on (issue 23): the unit square's corners
// round an interior point b near a = (0, 0), a fan of four triangles. Collapsing b into a kills
// (a, c, b) and (f, a, b), whose sides a-c and f-a are boundary constraints; the triangles across
// b-c and b-f take those sides, so their flags must come with them. Exactly the four sides are
// flagged after, the diagonal a-e is not.
TEST(EdgeCollapse, ADyingTrianglesConstrainedSideKeepsItsFlag) {
  const std::vector<Vec2> pts = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.2, 0.2}};  // a, c, e, f, b
  const std::vector<std::array<std::uint32_t, 2>> square = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  ConstrainedTriangulation ct = constrained_delaunay(pts, square, {}, true);
  ASSERT_EQ(ct.tri.t2v.size(), 4u);
  const std::array<std::array<std::uint32_t, 2>, 1> edge = {{{0, 4}}};
  const std::array<Vec2, 1> to = {Vec2(0, 0)};
  collapse_edges(ct, edge, to);
  ASSERT_EQ(ct.tri.vertices.size(), 4u);
  ASSERT_EQ(ct.tri.t2v.size(), 2u);
  std::size_t flagged = 0;
  for (std::size_t t = 0; t < 2; ++t)
    for (int i = 0; i < 3; ++i) {
      const auto [p, q] = std::minmax(ct.tri.t2v[t][(i + 1) % 3], ct.tri.t2v[t][(i + 2) % 3]);
      const bool side = (q - p == 1) || (p == 0 && q == 3);  // a-c, c-e, e-f, f-a; a-e is the diagonal
      EXPECT_EQ(ct.t2c[t][i] != 0, side) << "triangle " << t << " edge " << p << "-" << q;
      flagged += ct.t2c[t][i] != 0;
    }
  EXPECT_EQ(flagged, 4u);
}

// The plan made in place on the triangulation (collapse_edges, what triangulate()'s rounds do):
// a valid triangulation with symmetric neighbours and constraint flags, covering the domain, with
// the planned points gone and the others renumbered in order, and the same points as the
// packing's own collapse.
TEST(EdgeCollapse, InPlaceOnTheTriangulationMatchesThePlan) {
  const FunctionField f([](const Vec2& x) { return metric_from_radii(0.08, 0.008, 3.14159265358979 * x.x()); });
  const Domain d = unit_square();
  const Packing bitten = bite(d, f);
  const std::vector<std::array<std::uint32_t, 2>> segments = bitten.constraints();
  ConstrainedTriangulation ct = constrained_delaunay(bitten.points, segments, d.holes, true);
  metric_flips(ct, bitten.metrics);
  const std::vector<EdgeCollapse> plan = plan_edge_collapses(bitten, d, f, ct.tri.t2v);
  ASSERT_GT(plan.size(), 5u);
  std::vector<std::array<std::uint32_t, 2>> edges;
  std::vector<Vec2> to;
  for (const EdgeCollapse& c : plan) {
    edges.push_back({c.kept, c.gone});
    to.push_back(c.to);
  }
  const CollapsedTriangulation changed = collapse_edges(ct, edges, to);
  ASSERT_EQ(ct.tri.vertices.size(), bitten.size() - plan.size());
  ASSERT_EQ(changed.vertex_index.size(), bitten.size());
  // Renumbered in order, the gone ones dropped, the kept ones moved.
  std::vector<Vec2> expected = bitten.points;
  std::vector<std::uint8_t> gone(bitten.size(), 0);
  for (const EdgeCollapse& c : plan) {
    expected[c.kept] = c.to;
    gone[c.gone] = 1;
  }
  std::uint32_t k = 0;
  for (std::size_t v = 0; v < bitten.size(); ++v) {
    if (gone[v]) {
      EXPECT_EQ(changed.vertex_index[v], Triangulation::kNone);
      continue;
    }
    ASSERT_EQ(changed.vertex_index[v], k);
    EXPECT_EQ(ct.tri.vertices[k], expected[v]);
    ++k;
  }
  MeshCheckOptions o;
  o.expected_area = 1.0;
  o.area_tolerance = 1e-9;
  for (const auto& s : segments) o.segments.push_back({bitten.points[s[0]], bitten.points[s[1]]});
  const MeshCheck c = check_mesh(ct.tri.vertices, ct.tri.t2v, ct.tri.t2t, o);
  EXPECT_TRUE(c.ok) << c.problem;
  // The neighbours, by brute force: each edge's other triangle, or none on the boundary (a chain
  // edge of the square).
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> owners;
  for (std::uint32_t t = 0; t < ct.tri.t2v.size(); ++t)
    for (int i = 0; i < 3; ++i) owners[std::minmax(ct.tri.t2v[t][(i + 1) % 3], ct.tri.t2v[t][(i + 2) % 3])].push_back(t);
  for (std::uint32_t t = 0; t < ct.tri.t2v.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      const auto& own = owners[std::minmax(ct.tri.t2v[t][(i + 1) % 3], ct.tri.t2v[t][(i + 2) % 3])];
      ASSERT_LE(own.size(), 2u);
      const std::uint32_t other = own.size() == 2 ? (own[0] == t ? own[1] : own[0]) : Triangulation::kNone;
      EXPECT_EQ(ct.tri.t2t[t][i], other) << "triangle " << t << " edge " << i;
    }
  // The constraint flags: every chain edge is flagged on its triangle, and nothing else.
  std::set<std::pair<std::uint32_t, std::uint32_t>> chain;
  for (const auto& s : segments) chain.insert(std::minmax(changed.vertex_index[s[0]], changed.vertex_index[s[1]]));
  for (std::size_t t = 0; t < ct.tri.t2v.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      const auto e = std::minmax(ct.tri.t2v[t][(i + 1) % 3], ct.tri.t2v[t][(i + 2) % 3]);
      EXPECT_EQ(ct.t2c[t][i] != 0, chain.count(e) == 1) << "triangle " << t << " edge " << i;
    }
  // The packing's own collapse removes the same points and moves the same ones.
  Packing p = bitten;
  ConstrainedTriangulation again = constrained_delaunay(bitten.points, segments, d.holes, true);
  metric_flips(again, bitten.metrics);
  collapse_short_edges(p, d, f, again.tri.t2v);
  EXPECT_EQ(p.points, ct.tri.vertices);
}

TEST(EdgeCollapse, RefusesBadOptionsAndOffMeansOff) {
  const Metric m = metric_isotropic(0.105);
  const FunctionField f([m](const Vec2&) { return m; });
  const Domain d = unit_square();
  Packing p = lattice(10, m);
  add(p, {0.53, 0.5}, m, PointKind::kInterior, -1);
  const Mesh mesh = detail::triangulate_packing(d, p, {});
  CollapseOptions o;
  o.min_length = -1.0;
  EXPECT_THROW(collapse_short_edges(p, d, f, mesh.t2v, o), InvalidInput);
  o.min_length = std::nan("");
  EXPECT_THROW(collapse_short_edges(p, d, f, mesh.t2v, o), InvalidInput);
  o.min_length = 2.0;  // not below max_length
  EXPECT_THROW(collapse_short_edges(p, d, f, mesh.t2v, o), InvalidInput);
  o.min_length = 0.0;
  const std::size_t n = p.size();
  EXPECT_EQ(collapse_short_edges(p, d, f, mesh.t2v, o).collapsed, 0u);
  EXPECT_EQ(p.size(), n);
}

}  // namespace
}  // namespace bitemesh
