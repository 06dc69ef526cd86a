// SPDX-License-Identifier: BSD-3-Clause
// End-to-end tests of the pipeline (core/generate.hpp): every built-in domain with an anisotropic
// metric gives a valid mesh that meets the quality floors; two calls on two threads do not
// interfere; the same input gives the same mesh; budgets and bad metrics fail cleanly.
#include "bitemesh/core/generate.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <string>
#include <thread>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "core/required_segments.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

using test::domain_area;

void expect_valid(const Domain& d, const Result& r) {
  const MeshCheck check = check_mesh(r.mesh.vertices, r.mesh.t2v, {}, test::pipeline_check(d, r));
  EXPECT_TRUE(check.ok) << check.problem;
}

// The floors of issue 6, set from measurement (docs/biting.md), against the control spacing: on
// these cases the worst measured values were 98.97 % of edges in range and min Q 0.503. Where the
// spacing is the preset itself (no lfs, curve or gradation change of its area), the same floors
// hold against the preset, the headline report (issue 22); elsewhere the spacing is finer, and the
// mesh is too (a shorter mean length against the preset).
TEST(Generate, BuiltInDomainsMeetTheQualityFloors) {
  struct Case {
    const char* domain;
    const char* metric;
    bool spacing_is_input;
  };
  const Case cases[] = {{"square", "aniso", true},   {"rectangle", "aniso", true}, {"lshape", "aniso", true},
                        {"annulus", "aniso", true},  {"naca0012", "aniso", false}, {"annulus", "wall", false},
                        {"naca0012", "wall", false}};
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.domain) + " / " + c.metric);
    const Domain d = builtin_domain(c.domain);
    const auto metric = builtin_metric(c.metric, d);
    const Result r = generate(d, metric.get());
    expect_valid(d, r);
    EXPECT_GE(r.spacing_quality.edges_in_range, 0.98);
    EXPECT_GE(r.spacing_quality.q_min, 0.3);
    const SpacingReport& s = r.spacing;
    EXPECT_EQ(std::abs(s.metric_area / s.input_area - 1.0) < 1e-3, c.spacing_is_input) << s.metric_area / s.input_area;
    if (c.spacing_is_input) {
      EXPECT_GE(r.quality.edges_in_range, 0.98);
      EXPECT_GE(r.quality.q_min, 0.3);
    } else {
      EXPECT_LT(r.quality.length_mean, r.spacing_quality.length_mean - 0.05);
    }
    EXPECT_GT(r.mesh.t2v.size(), 1000u);
    // The sequential stages are disjoint parts of the run: they add up to at most its total.
    const Timings& t = r.timings;
    EXPECT_LE(t.boundary + t.spacing + t.biting + t.triangulation + t.flips + t.gaps + t.smoothing + t.quality,
              t.total * (1 + 1e-9));
  }
}

// A rotating anisotropy is harder (the lattice must turn): measured 97.9 % in range, min Q 0.68,
// against the spacing (the gradation adds 25 % to the preset's area here).
TEST(Generate, RotatedAnisotropy) {
  const Domain d = l_shape();
  const auto metric = builtin_metric("rotated", d);
  const Result r = generate(d, metric.get());
  expect_valid(d, r);
  EXPECT_GE(r.spacing_quality.edges_in_range, 0.96);
  EXPECT_GE(r.spacing_quality.q_min, 0.3);
}

TEST(Generate, TwoThreadsDoNotInterfere) {
  const Domain a = builtin_domain("naca0012"), b = builtin_domain("lshape");
  const auto ma = builtin_metric("wall", a), mb = builtin_metric("rotated", b);
  const Result ra = generate(a, ma.get()), rb = generate(b, mb.get());
  Result ta, tb;
  std::thread t1([&] { ta = generate(a, ma.get()); });
  std::thread t2([&] { tb = generate(b, mb.get()); });
  t1.join();
  t2.join();
  ASSERT_EQ(ta.mesh.vertices.size(), ra.mesh.vertices.size());
  ASSERT_EQ(tb.mesh.vertices.size(), rb.mesh.vertices.size());
  EXPECT_EQ(ta.mesh.vertices, ra.mesh.vertices);
  EXPECT_EQ(ta.mesh.t2v, ra.mesh.t2v);
  EXPECT_EQ(tb.mesh.vertices, rb.mesh.vertices);
  EXPECT_EQ(tb.mesh.t2v, rb.mesh.t2v);
}

TEST(Generate, ProgressIsReportedInOrder) {
  const Domain d = unit_square();
  const auto m = builtin_metric("iso", d);
  Options o;
  std::vector<std::string> stages;
  o.progress = [&](std::string_view stage, double) {
    if (stages.empty() || stages.back() != stage) stages.emplace_back(stage);
  };
  generate(d, m.get(), o);
  const std::vector<std::string> expected{"spacing", "biting", "triangulation", "quality", "done"};
  EXPECT_EQ(stages, expected);
}

// TriangulateOptions::stop: set once biting is over (from the progress callback at the
// triangulation stage), the run ends with Cancelled from inside the meshing, not with a mesh; unset,
// the same run meshes.
TEST(Generate, TheTriangulationStopsWhenAsked) {
  const Domain d = unit_square();
  const auto m = builtin_metric("iso", d);
  std::atomic<bool> stop{false};
  Options o;
  o.triangulation.stop = &stop;
  o.progress = [&](std::string_view stage, double) {
    if (stage == "triangulation") stop = true;
  };
  EXPECT_THROW(generate(d, m.get(), o), Cancelled);
  stop = false;
  o.progress = nullptr;
  EXPECT_GT(generate(d, m.get(), o).mesh.t2v.size(), 0u);
}

TEST(Generate, RefusalsAreTyped) {
  const Domain d = unit_square();
  const FunctionField fine([](const Vec2&) { return metric_isotropic(1e-3); });
  Options o;
  o.spacing.max_vertices = 1000;
  EXPECT_THROW(generate(d, &fine, o), BudgetExceeded);
  const FunctionField nan_field([](const Vec2&) { return Metric::Constant(std::nan("")); });
  EXPECT_THROW(generate(d, &nan_field), InvalidMetric);
  Domain open = d;
  open.segments.pop_back();
  open.segment_markers.pop_back();
  EXPECT_THROW(generate(open, &fine), InvalidDomain);
}

// A boundary given finer than the metric (a 40 x 40 grid's sides) is merged to four segments, so
// that its vertices do not force short edges.
// Domain::regions tag the triangles: a square with an inner square as an internal boundary and a
// region point on each side, with and without the parts of the parallel path elsewhere. Every
// triangle inside the inner square gets its tag, every other the outer one (exact: the inner square
// is a constraint, so no triangle straddles it).

TEST(Generate, RegionPointsTagTheirTriangles) {
  const Domain d = test::two_regions_domain();
  const FunctionField iso([](const Vec2&) { return metric_isotropic(0.05); });
  const Result r = generate(d, &iso);
  ASSERT_EQ(r.mesh.triangle_refs.size(), r.mesh.t2v.size());
  std::size_t inner = 0;
  for (std::size_t t = 0; t < r.mesh.t2v.size(); ++t) {
    const auto& v = r.mesh.t2v[t];
    const Vec2 c = (r.mesh.vertices[v[0]] + r.mesh.vertices[v[1]] + r.mesh.vertices[v[2]]) / 3.0;
    const bool in = c.x() > 0.3 && c.x() < 0.7 && c.y() > 0.3 && c.y() < 0.7;
    inner += in;
    EXPECT_EQ(r.mesh.triangle_refs[t], in ? 22 : 11) << "triangle " << t << " at " << c.transpose();
  }
  EXPECT_GT(inner, 50u);
  // Without region points every triangle keeps 0.
  Domain untagged = test::two_regions_domain();
  untagged.regions.clear();
  const Result u = generate(untagged, &iso);
  for (const int ref : u.mesh.triangle_refs) EXPECT_EQ(ref, 0);
}

// A FreeFem mesh of two materials (tests/data/dialects): meshed as mmg2d takes a mesh, the output
// keeps them. The disc of radius 1/4 is reference 0 in the file and the rest 1; away from the
// circle (where curve resampling may move it by its tolerance) every triangle has its material's.
TEST(Generate, SubdomainsOfAMeshAreKept) {
  const Domain d = domain_from_mesh_boundary(read_medit_mesh(std::string(BITEMESH_TEST_DATA) + "/dialects/freefem_two_regions.mesh"));
  const FunctionField iso([](const Vec2&) { return metric_isotropic(0.02); });
  const Result r = generate(d, &iso);
  std::size_t checked = 0;
  for (std::size_t t = 0; t < r.mesh.t2v.size(); ++t) {
    const auto& v = r.mesh.t2v[t];
    const Vec2 c = (r.mesh.vertices[v[0]] + r.mesh.vertices[v[1]] + r.mesh.vertices[v[2]]) / 3.0;
    const double from_circle = (c - Vec2(0.5, 0.5)).norm() - 0.25;
    if (std::abs(from_circle) < 0.03) continue;
    ++checked;
    EXPECT_EQ(r.mesh.triangle_refs[t], from_circle < 0 ? 0 : 1) << "triangle at " << c.transpose();
  }
  EXPECT_GT(checked, r.mesh.t2v.size() / 2);
}

// Required segments (mmg2d's RequiredEdges) stay single edges however long the metric finds them:
// no protection, front or gap point on them, not merged with a collinear neighbour; the segment
// beside one on the same line is split as usual, and the mesh is valid.
TEST(Generate, RequiredSegmentsStayWhole) {
  const Domain d = test::required_segments_domain();
  const FunctionField iso([](const Vec2&) { return metric_isotropic(0.02); });
  const Result r = generate(d, &iso);
  const MeshCheck check = check_mesh(r.mesh.vertices, r.mesh.t2v, {});
  EXPECT_TRUE(check.ok) << check.problem;
  EXPECT_NEAR(test::triangles_area(r.mesh), 1.0, 1e-9);  // a missing triangle would be 1e-5
  test::expect_required_segments_whole(d, r.mesh);
  std::size_t on_right_half = 0;  // the bottom's right half, not required: about 25 edges
  for (const auto& e : r.mesh.e2v) {
    const Vec2 &p = r.mesh.vertices[e[0]], &q = r.mesh.vertices[e[1]];
    if (p.y() == 0 && q.y() == 0 && std::min(p.x(), q.x()) >= 0.5) ++on_right_half;
  }
  EXPECT_GE(on_right_half, 20u);
  EXPECT_LE(on_right_half, 30u);
  // Without the flags, the same segments are split.
  Domain plain = d;
  plain.required_segments.clear();
  EXPECT_TRUE(generate(plain, &iso).mesh.required_edges.empty());
  EXPECT_GT(generate(plain, &iso).mesh.e2v.size(), r.mesh.e2v.size() + 60);
}

TEST(Generate, FineStraightBoundariesAreMerged) {
  Domain d;
  d.source = "fine square";
  const int n = 40;
  for (int i = 0; i < 4 * n; ++i) {
    const int side = i / n, k = i % n;
    const double t = double(k) / n;
    const Vec2 p = side == 0 ? Vec2(t, 0) : side == 1 ? Vec2(1, t) : side == 2 ? Vec2(1 - t, 1) : Vec2(0, 1 - t);
    d.vertices.push_back(p);
    d.segments.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>((i + 1) % (4 * n))});
  }
  d.vertex_markers.assign(d.vertices.size(), 1);
  d.segment_markers.assign(d.segments.size(), 1);
  const FunctionField coarse([](const Vec2&) { return metric_isotropic(0.1); });
  const Result r = generate(d, &coarse);
  EXPECT_EQ(r.merged_vertices, static_cast<std::size_t>(4 * n - 4));
  EXPECT_GE(r.quality.length_min, 0.7);
  EXPECT_GE(r.quality.q_min, 0.5);
  Domain merged = d;
  merge_collinear_segments(merged);
  EXPECT_EQ(merged.segments.size(), 4u);
  expect_valid(merged, r);
}

}  // namespace
}  // namespace bitemesh

namespace bitemesh {
namespace {

// Issue 22: at a corner whose angle in the metric is theta < 60 degrees, no triangle can beat the
// isosceles bound Q(theta) = 2 sqrt3 sin(theta) / (2 + 4 sin^2(theta / 2)); the mesh reaches 0.9 of
// it in the corner's wedge (out to 1 / (2 sin(theta / 2)) + 1 from it, where the wedge is a unit
// wide). The unit square under a 1:25 metric rotated by 30 degrees has two such corners, (1, 0) and
// (0, 1), of 5.3 degrees: edge protection dropped one side's points there, and the fan left from the
// other side's last point had Q 0.021 (the bound is 0.159).
TEST(Generate, SharpMetricCornersReachTheIsoscelesBound) {
  const Metric m = metric_from_radii(0.05, 0.002, M_PI / 6);
  const FunctionField field([&](const Vec2&) { return m; }, "1:25 at 30 degrees");
  const Domain d = unit_square();
  const Result r = generate(d, &field);
  expect_valid(d, r);
  auto q_of = [&](const std::array<std::uint32_t, 3>& t) {  // Q, computed here: 4 sqrt3 |K|_M / sum l_M^2
    const Vec2 &a = r.mesh.vertices[t[0]], &b = r.mesh.vertices[t[1]], &c = r.mesh.vertices[t[2]];
    const Vec2 ab = b - a, bc = c - b, ca = a - c;
    const double area = 0.5 * (ab.x() * (-ca).y() - ab.y() * (-ca).x());
    return 4.0 * std::sqrt(3.0) * area * std::sqrt(m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0)) / (ab.dot(m * ab) + bc.dot(m * bc) + ca.dot(m * ca));
  };
  int sharp = 0;
  for (const Vec2& corner : {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)}) {
    const Vec2 u = (Vec2(0.5, 0.5) - corner).x() > 0 ? Vec2(1, 0) : Vec2(-1, 0);
    const Vec2 w = (Vec2(0.5, 0.5) - corner).y() > 0 ? Vec2(0, 1) : Vec2(0, -1);
    const double theta = std::acos(u.dot(m * w) / std::sqrt(u.dot(m * u) * w.dot(m * w)));
    if (theta >= M_PI / 3) continue;
    ++sharp;
    EXPECT_NEAR(theta * 180 / M_PI, 5.3, 0.05);
    const double bound = 2 * std::sqrt(3.0) * std::sin(theta) / (2 + 4 * std::pow(std::sin(theta / 2), 2));
    const double reach = 1.0 / (2.0 * std::sin(theta / 2)) + 1.0;
    double worst = 1.0;
    int in_wedge = 0;
    for (const auto& t : r.mesh.t2v) {
      const Vec2 g = (r.mesh.vertices[t[0]] + r.mesh.vertices[t[1]] + r.mesh.vertices[t[2]]) / 3.0 - corner;
      if (g.dot(m * g) >= reach * reach) continue;
      ++in_wedge;
      worst = std::min(worst, q_of(t));
    }
    EXPECT_GT(in_wedge, 10);
    EXPECT_GE(worst, 0.9 * bound) << "corner " << corner.transpose() << ", bound " << bound;
  }
  EXPECT_EQ(sharp, 2);
}

}  // namespace
}  // namespace bitemesh
