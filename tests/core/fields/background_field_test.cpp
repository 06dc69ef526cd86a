// SPDX-License-Identifier: BSD-3-Clause
// Tests of the background-mesh metric field (core/fields/background_field.hpp).
#include "bitemesh/core/fields/background_field.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

Mesh grid(int n) { return test::grid_mesh(n); }

double h_linear(const Vec2& p) { return 0.05 + 0.2 * p.x() + 0.1 * p.y(); }

TEST(BackgroundField, ReproducesVertexMetrics) {
  const Mesh m = grid(8);
  std::vector<Metric> metrics;
  for (const Vec2& p : m.vertices) metrics.push_back(metric_from_radii(0.1 + p.x(), 0.02 + 0.01 * p.y(), 3 * p.x()));
  for (auto kind : {MetricInterpolation::kPaper, MetricInterpolation::kLogEuclidean}) {
    const BackgroundMeshField f(m, metrics, kind);
    for (std::size_t v = 0; v < m.vertices.size(); ++v)
      ASSERT_LT((f.at(m.vertices[v]) - metrics[v]).norm(), 1e-9 * metrics[v].norm()) << v;
  }
}

TEST(BackgroundField, ExactForLinearSizeFields) {
  // Def 4.12 interpolates radii linearly, so a size field linear on each triangle is reproduced.
  const Mesh m = grid(10);
  std::vector<Metric> metrics;
  for (const Vec2& p : m.vertices) metrics.push_back(metric_isotropic(h_linear(p)));
  const BackgroundMeshField f(m, metrics);
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 2000; ++k) {
    const Vec2 p(u(g), u(g));
    const EllipseShape e = ellipse_shape(f.at(p));
    ASSERT_NEAR(e.r1, h_linear(p), 1e-12);
    ASSERT_NEAR(e.r2, h_linear(p), 1e-12);
    ASSERT_TRUE(f.locate(p).inside);
  }
}

TEST(BackgroundField, OutsidePointsSnapToTheNearestTriangle) {
  const Mesh m = grid(4);
  std::vector<Metric> metrics;
  for (const Vec2& p : m.vertices) metrics.push_back(metric_isotropic(h_linear(p)));
  const BackgroundMeshField f(m, metrics);
  const auto loc = f.locate(Vec2(1.5, 0.3));
  EXPECT_FALSE(loc.inside);
  EXPECT_NEAR(ellipse_shape(f.at(Vec2(1.5, 0.3))).r1, h_linear(Vec2(1.0, 0.3)), 1e-12);
  EXPECT_NEAR(ellipse_shape(f.at(Vec2(-3, -3))).r1, h_linear(Vec2(0, 0)), 1e-12);
}

TEST(BackgroundField, BadInput) {
  const Mesh m = grid(2);
  EXPECT_THROW(BackgroundMeshField(m, std::vector<Metric>(3, Metric::Identity())), InvalidInput);
  std::vector<Metric> metrics(m.vertices.size(), Metric::Identity());
  metrics[4] = -Metric::Identity();
  try {
    BackgroundMeshField f(m, metrics);
    ADD_FAILURE();
  } catch (const InvalidMetric& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 5"), std::string::npos) << e.what();
  }
  Mesh empty = m;
  empty.t2v.clear();
  EXPECT_THROW(BackgroundMeshField(empty, std::vector<Metric>(m.vertices.size(), Metric::Identity())), InvalidInput);
  // An index made beforehand must be of this mesh's triangles; one of another mesh is refused.
  const Mesh other = grid(3);
  const std::vector<Metric> ones(m.vertices.size(), Metric::Identity());
  EXPECT_THROW(BackgroundMeshField(m, ones, MetricInterpolation::kPaper, MeshLocator(other, true)), InvalidInput);
  const BackgroundMeshField given(m, ones, MetricInterpolation::kPaper, MeshLocator(m, true));
  const BackgroundMeshField built(m, ones, MetricInterpolation::kPaper, true);
  for (const Vec2& p : {Vec2(0.3, 0.7), Vec2(0.5, 0.5), Vec2(1.5, -0.2)}) {
    std::uint32_t hint = MetricField::kNoHint;
    EXPECT_TRUE(given.at_near(p, hint) == built.at(p));
  }
}

}  // namespace
}  // namespace bitemesh

namespace bitemesh {
namespace {

// The control spacing's at_many() walks from point to point through its (conforming) background;
// each answer must be the bits of at(), for points in a walking order and in a random one, on
// vertices and edge midpoints of the background (where two triangles tie), and outside it.
TEST(BackgroundField, WalkingAtManyGivesTheBitsOfAt) {
  const Domain d = builtin_domain("annulus");
  const FunctionField f([](const Vec2& p) { return metric_from_radii(0.02 + 0.1 * std::abs(p.x()), 0.01, 3.0 * p.y()); });
  const ControlSpacing spacing(d, &f);
  const Mesh& bg = spacing.background().mesh();
  std::vector<Vec2> pts;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.3, 1.3);
  for (int i = 0; i < 20000; ++i) pts.emplace_back(u(rng), u(rng));
  std::vector<Vec2> walk(pts);
  std::sort(walk.begin(), walk.end(), [](const Vec2& a, const Vec2& b) { return a.x() < b.x(); });
  pts.insert(pts.end(), walk.begin(), walk.end());
  for (const auto& t : bg.t2v)
    for (int i = 0; i < 3; ++i) {
      pts.push_back(bg.vertices[t[i]]);
      pts.push_back(0.5 * (bg.vertices[t[i]] + bg.vertices[t[(i + 1) % 3]]));
      pts.push_back((bg.vertices[t[0]] + bg.vertices[t[1]] + bg.vertices[t[2]]) / 3.0);
    }
  std::vector<Metric> many(pts.size());
  spacing.at_many(pts, many);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Metric one = spacing.at(pts[i]);
    differ += !(one == many[i]);
  }
  EXPECT_EQ(differ, 0u) << "of " << pts.size() << " points";
  // at_near() from the previous point's triangle, from a random triangle, and from a hint that is
  // no triangle at all.
  std::uint32_t walking = MetricField::kNoHint;
  std::uniform_int_distribution<std::uint32_t> any_triangle(0, static_cast<std::uint32_t>(bg.t2v.size() - 1));
  differ = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::uint32_t random = any_triangle(rng), garbage = static_cast<std::uint32_t>(bg.t2v.size()) + 7;
    const Metric one = spacing.at(pts[i]);
    differ += !(spacing.at_near(pts[i], walking) == one) + !(spacing.at_near(pts[i], random) == one) +
              !(spacing.at_near(pts[i], garbage) == one);
  }
  EXPECT_EQ(differ, 0u) << "of " << 3 * pts.size() << " evaluations";
  // A grid declared conforming, with the other interpolation.
  const Mesh m = test::grid_mesh(12);
  std::vector<Metric> metrics;
  for (const Vec2& p : m.vertices) metrics.push_back(metric_from_radii(0.1 + p.x(), 0.02 + 0.01 * p.y(), 3 * p.x()));
  const BackgroundMeshField conforming(m, metrics, MetricInterpolation::kLogEuclidean, true);
  std::vector<Vec2> grid_pts;
  std::uniform_real_distribution<double> g(-0.2, 1.2);
  for (int i = 0; i < 5000; ++i) grid_pts.emplace_back(g(rng), g(rng));
  for (const Vec2& p : m.vertices) grid_pts.push_back(p);
  std::vector<Metric> grid_many(grid_pts.size());
  conforming.at_many(grid_pts, grid_many);
  for (std::size_t i = 0; i < grid_pts.size(); ++i) ASSERT_TRUE(conforming.at(grid_pts[i]) == grid_many[i]) << i;
}

}  // namespace
}  // namespace bitemesh
