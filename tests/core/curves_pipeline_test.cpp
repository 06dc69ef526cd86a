// SPDX-License-Identifier: BSD-3-Clause
// Boundaries given as fine polylines, through the whole pipeline (issue 10): a structured
// background's boundary, a 300-gon circle, an airfoil from 200 points, references and required
// vertices, the exact-boundary mode, and the quality of the boundary triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

Domain closed_polygon(const std::vector<Vec2>& v, int marker = 1) {
  Domain d;
  d.source = "test polygon";
  d.vertices = v;
  const auto n = static_cast<std::uint32_t>(v.size());
  d.vertex_markers.assign(n, marker);
  for (std::uint32_t i = 0; i < n; ++i) {
    d.segments.push_back({i, (i + 1) % n});
    d.segment_markers.push_back(marker);
  }
  return d;
}

// Metric lengths of the mesh's boundary edges (its e2v), in the spacing that generate() followed.
std::vector<double> boundary_lengths(const Result& r, const MetricField& metric) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> len;
  for (const test::MeshEdge& e : test::spacing_edge_lengths(r, metric)) len[{e.a, e.b}] = e.length;
  std::vector<double> out;
  for (const auto& e : r.mesh.e2v) out.push_back(len.at({std::min(e[0], e[1]), std::max(e[0], e[1])}));
  return out;
}

// Every boundary edge's metric length in [lo, hi], except the edges with an end within `skip` of
// the point `except` (a sharp corner).
void expect_boundary_spacing_in(const Result& r, const MetricField& metric, double lo, double hi,
                                const Vec2& except = Vec2(1e300, 0), double skip = 0.0) {
  const std::vector<double> l = boundary_lengths(r, metric);
  ASSERT_FALSE(l.empty());
  for (std::size_t e = 0; e < l.size(); ++e) {
    const Vec2 &a = r.mesh.vertices[r.mesh.e2v[e][0]], &b = r.mesh.vertices[r.mesh.e2v[e][1]];
    if ((a - except).norm() < skip || (b - except).norm() < skip) continue;
    EXPECT_TRUE(l[e] >= lo && l[e] <= hi) << "boundary edge " << a.transpose() << " - " << b.transpose() << ": " << l[e];
  }
}

void expect_valid(const Domain& input, const Result& r) {
  const MeshCheck c = check_mesh(r.mesh.vertices, r.mesh.t2v, {}, test::pipeline_check(input, r));
  EXPECT_TRUE(c.ok) << c.problem;
}

// Min Q and the fraction of edges in range over the triangles with a vertex on the boundary, and
// over the others.
struct Split {
  double boundary_min_q = 1, interior_min_q = 1, boundary_in_range = 0, interior_in_range = 0;
};
Split quality_by_position(const Result& r, const MetricField& metric) {
  std::set<std::uint32_t> on;
  for (const auto& e : r.mesh.e2v) on.insert(e[0]), on.insert(e[1]);
  Split s;
  for (std::size_t t = 0; t < r.mesh.t2v.size(); ++t) {
    const auto& k = r.mesh.t2v[t];
    const bool b = on.count(k[0]) || on.count(k[1]) || on.count(k[2]);
    double& m = b ? s.boundary_min_q : s.interior_min_q;
    m = std::min(m, r.quality.quality[t]);
  }
  std::size_t nb = 0, ni = 0, gb = 0, gi = 0;
  for (const test::MeshEdge& e : test::spacing_edge_lengths(r, metric)) {
    const bool b = on.count(e.a) || on.count(e.b);
    const double l = e.length;
    const bool good = l >= 1 / std::sqrt(2.0) && l <= std::sqrt(2.0);
    (b ? nb : ni)++;
    (b ? gb : gi) += good;
  }
  s.boundary_in_range = double(gb) / double(nb);
  s.interior_in_range = double(gi) / double(ni);
  return s;
}

TEST(CurvesPipeline, StructuredBackgroundBoundaryHasFourCorners) {
  // The boundary of a 200 x 200 grid: 800 edges, 200 to a side.
  const Domain d = domain_from_mesh_boundary(test::grid_mesh(200));
  ASSERT_EQ(d.segments.size(), 800u);
  const FunctionField metric([](const Vec2&) { return metric_from_radii(0.1, 0.02, 0.0); }, "constant");
  const Result r = generate(d, &metric);
  expect_valid(d, r);
  EXPECT_EQ(r.merged_vertices, 796u);
  EXPECT_EQ(r.domain.vertices.size(), 4u);
  EXPECT_EQ(r.mesh.corners.size(), 4u);
  expect_boundary_spacing_in(r, metric, 0.7, 1.4);
  const Split s = quality_by_position(r, metric);
  EXPECT_GE(s.boundary_min_q, 0.8);  // no slivers along the straight sides
  EXPECT_GE(s.boundary_in_range, 0.99);
}

TEST(CurvesPipeline, CircleFrom300PointsFollowsTheCurve) {
  std::vector<Vec2> v;
  for (int i = 0; i < 300; ++i) v.emplace_back(std::cos(2 * M_PI * i / 300), std::sin(2 * M_PI * i / 300));
  const Domain d = closed_polygon(v);
  const FunctionField metric([](const Vec2&) { return metric_isotropic(0.04); }, "h = 0.04");
  const Result r = generate(d, &metric);
  ASSERT_TRUE(r.curves.applied);
  EXPECT_EQ(r.curves.curves, 1u);
  EXPECT_EQ(r.curves.kept_curves, 0u);
  expect_valid(d, r);  // chord ends on the polygon, boundary within the tolerance both ways
  // The documented default tolerance: 1e-3 of the bounding box's diagonal, here [-1, 1]^2.
  EXPECT_NEAR(r.curves.hausdorff, 1e-3 * 2.0 * std::sqrt(2.0), 1e-15);
  EXPECT_LE(r.curves.max_distance, r.curves.hausdorff);
  const double perimeter = 300 * 2 * std::sin(M_PI / 300);
  EXPECT_LT(r.curves.area_change, r.curves.hausdorff * perimeter);
  // The area between the chords and the polygon is the change of area, exactly (the chords cut
  // the convex polygon from inside).
  EXPECT_NEAR(test::domain_area(d) - test::domain_area(r.domain), r.curves.area_change, 1e-12);
  // 2 pi / 0.04 = 157 unit edges instead of 300.
  EXPECT_NEAR(static_cast<double>(r.mesh.e2v.size()), 157.0, 2.0);
  expect_boundary_spacing_in(r, metric, 0.7, 1.4);
  const Split s = quality_by_position(r, metric);
  EXPECT_GE(s.boundary_min_q, 0.8);
  EXPECT_GE(s.boundary_in_range, 0.99);
  EXPECT_GE(s.boundary_min_q, s.interior_min_q - 0.1);
}

// NACA 0012 from 200 surface points (cosine spacing, closed trailing edge) in a box.
Domain airfoil_200() {
  auto yt = [](double x) {
    return 0.6 * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x - 0.1036 * x * x * x * x);
  };
  Domain d = closed_polygon({{-1, -1}, {2, -1}, {2, 1}, {-1, 1}}, 1);
  const int n = 100;
  std::vector<Vec2> foil;
  for (int i = 0; i < n; ++i) {  // the trailing edge, then the upper surface to the leading edge
    const double x = 0.5 * (1 + std::cos(M_PI * i / n));
    foil.emplace_back(x, i == 0 ? 0.0 : yt(x));
  }
  for (int i = n; i > 0; --i) {  // the leading edge, then the lower surface back
    const double x = 0.5 * (1 + std::cos(M_PI * i / n));
    foil.emplace_back(x, i == n ? 0.0 : -yt(x));
  }
  const auto b = static_cast<std::uint32_t>(d.vertices.size()), m = static_cast<std::uint32_t>(foil.size());
  for (std::uint32_t i = 0; i < m; ++i) {
    d.vertices.push_back(foil[i]);
    d.vertex_markers.push_back(2);
    d.segments.push_back({b + i, b + (i + 1) % m});
    d.segment_markers.push_back(2);
  }
  d.holes.emplace_back(0.5, 0.0);
  return d;
}

TEST(CurvesPipeline, AirfoilFrom200PointsKeepsItsTrailingEdge) {
  const Domain d = airfoil_200();
  ASSERT_EQ(d.vertices.size(), 204u);
  validate_domain(d);
  const FunctionField metric([](const Vec2& p) { return metric_isotropic(0.01 + 0.1 * (p - Vec2(0.5, 0)).norm()); }, "graded");
  const Result r = generate(d, &metric);
  ASSERT_TRUE(r.curves.applied);
  expect_valid(d, r);
  // Corners: the box's four and the trailing edge; the leading edge turns gently and is not one.
  EXPECT_EQ(r.curves.corners, 5u);
  bool te = false, le = false;
  for (const std::uint32_t c : r.mesh.corners) {
    te = te || r.mesh.vertices[c] == Vec2(1, 0);
    le = le || r.mesh.vertices[c] == Vec2(0, 0);
  }
  EXPECT_TRUE(te);
  EXPECT_FALSE(le);
  // The airfoil has fewer boundary points than its 200 input points: it follows the metric.
  std::size_t on_foil = 0;
  for (const auto& e : r.mesh.e2v) on_foil += std::abs(r.mesh.vertices[e[0]].y()) < 0.2 && r.mesh.vertices[e[0]].x() > -0.1;
  EXPECT_LT(on_foil, 200u);
  EXPECT_LE(r.curves.max_distance, r.curves.hausdorff);
  // Away from the 16-degree trailing edge. There, edge protection drops the points of one surface
  // that fall inside the other's ellipses, and one boundary edge is 2.9 long (the same without
  // resampling: a sharp-corner limit of the biter, not of the curves).
  expect_boundary_spacing_in(r, metric, 0.7, 1.4, Vec2(1, 0), 0.05);
  // Against the spacing: the lfs of the trailing edge and the sizes that the Hausdorff tolerance
  // asks for at the leading edge make it finer than the metric there (87.5 % in range against the
  // metric as given).
  EXPECT_GE(r.spacing_quality.edges_in_range, 0.98);
}

TEST(CurvesPipeline, ReferencesAndRequiredVerticesAreKept) {
  // A square with 50 points to a side; the bottom changes reference at x = 0.5, and (1, 0.37) on the
  // right side is required.
  const int n = 50;
  std::vector<Vec2> v = test::fine_square_points(n);
  std::vector<int> ref;
  for (int side = 0; side < 4; ++side)
    for (int k = 0; k < n; ++k) ref.push_back(side == 0 && k >= n / 2 ? 7 : 1 + side);
  v[n + 18] = Vec2(1, 0.37);  // on the right side, between its 18th and 19th points
  Domain d = closed_polygon(v);
  for (std::size_t s = 0; s < d.segments.size(); ++s) d.segment_markers[s] = ref[s];
  d.required_vertices.push_back(n + 18);
  const FunctionField metric([](const Vec2&) { return metric_isotropic(0.07); }, "h = 0.07");
  const Result r = generate(d, &metric);
  expect_valid(d, r);
  bool required = false, change = false;
  for (const std::uint32_t c : r.mesh.corners) {
    required = required || r.mesh.vertices[c] == Vec2(1, 0.37);
    change = change || r.mesh.vertices[c] == Vec2(0.5, 0);
  }
  EXPECT_TRUE(required);
  EXPECT_TRUE(change);
  EXPECT_EQ(r.mesh.required_vertices.size(), 1u);
  // Every reference is still on the boundary, on the edges of its own side.
  std::map<int, std::size_t> count;
  for (std::size_t e = 0; e < r.mesh.e2v.size(); ++e) {
    const Vec2 mid = 0.5 * (r.mesh.vertices[r.mesh.e2v[e][0]] + r.mesh.vertices[r.mesh.e2v[e][1]]);
    const int want = mid.y() < 1e-12 ? (mid.x() > 0.5 ? 7 : 1) : mid.x() > 1 - 1e-12 ? 2 : mid.y() > 1 - 1e-12 ? 3 : 4;
    EXPECT_EQ(r.mesh.edge_refs[e], want) << mid.transpose();
    ++count[r.mesh.edge_refs[e]];
  }
  EXPECT_EQ(count.size(), 5u);
}

TEST(CurvesPipeline, ExactBoundaryModeKeepsEveryVertex) {
  std::vector<Vec2> v;
  for (int i = 0; i < 300; ++i) v.emplace_back(std::cos(2 * M_PI * i / 300), std::sin(2 * M_PI * i / 300));
  v.emplace_back(0.3, 0.0);  // and a loose vertex inside: kept in both modes
  Domain d = closed_polygon({v.begin(), v.end() - 1});
  d.vertices.push_back(v.back());
  d.vertex_markers.push_back(0);
  const FunctionField metric([](const Vec2&) { return metric_isotropic(0.04); }, "h = 0.04");
  Options o;
  o.prepare.merge_collinear = o.prepare.resample_curves = false;
  const Result r = generate(d, &metric, o);
  EXPECT_FALSE(r.curves.applied);
  EXPECT_EQ(r.domain.vertices, d.vertices);
  std::set<std::pair<double, double>> mesh;
  for (const Vec2& x : r.mesh.vertices) mesh.insert({x.x(), x.y()});
  for (const Vec2& x : d.vertices) EXPECT_TRUE(mesh.count({x.x(), x.y()})) << x.transpose();
  expect_valid(d, r);
  // By default the same circle keeps about half of them.
  const Result followed = generate(d, &metric);
  std::size_t kept = 0;
  for (const Vec2& x : followed.mesh.vertices) kept += std::abs(x.norm() - 1) < 1e-12;
  EXPECT_LT(kept, 200u);
}

}  // namespace
}  // namespace bitemesh
