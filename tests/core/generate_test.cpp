// SPDX-License-Identifier: BSD-3-Clause
// End-to-end tests of the pipeline (core/generate.hpp): every built-in domain with an anisotropic
// metric gives a valid mesh that meets the quality floors; two calls on two threads do not
// interfere; the same input gives the same mesh; budgets and bad metrics fail cleanly.
#include "bitemesh/core/generate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <thread>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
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
    EXPECT_GT(r.timings.total, 0.0);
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
