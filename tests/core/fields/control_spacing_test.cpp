// SPDX-License-Identifier: BSD-3-Clause
// Tests of the control spacing (core/fields/control_spacing.hpp): clamps, Def 4.19 smoothing, the budget.
#include "bitemesh/core/fields/control_spacing.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bitemesh/core/algebra/metric_distance.hpp"
#include "bitemesh/core/fields/background_field.hpp"
#include "bitemesh/core/fields/hessian_field.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

using test::max_on_boundary;

// Unique edges of the background triangulation.
std::vector<std::array<std::size_t, 2>> edges(const Mesh& m) {
  std::vector<std::array<std::size_t, 2>> e;
  for (const auto& t : m.t2v)
    for (int k = 0; k < 3; ++k) e.push_back({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

std::vector<Metric> node_metrics(const ControlSpacing& s) {
  std::vector<Metric> m;
  for (const Vec2& p : s.background().mesh().vertices) m.push_back(s.at(p));
  return m;
}

// The executor runs the quadtree's samples, the missing nodes and the size integral: the spacing
// must be the same bits whichever runs them (the mesh's determinism across thread counts rests on
// it), on a case with curves, features and smoothing (the main job's).
TEST(ControlSpacing, SameSpacingWithAnyExecutor) {
  const Domain d = builtin_domain("naca0012");
  const std::shared_ptr<const MetricField> wall = builtin_metric("wall", d);
  const ControlSpacing serial(d, wall.get());
  const test::ReverseExecutor reverse;
  const test::ThreadExecutor threads;
  for (const Executor* e : {static_cast<const Executor*>(&reverse), static_cast<const Executor*>(&threads)}) {
    const ControlSpacing s(d, wall.get(), {}, e);
    EXPECT_EQ(s.report().estimated_vertices, serial.report().estimated_vertices);
    EXPECT_EQ(s.report().smoothed_nodes, serial.report().smoothed_nodes);
    const Mesh& a = serial.background().mesh();
    const Mesh& b = s.background().mesh();
    ASSERT_EQ(a.vertices, b.vertices);
    ASSERT_EQ(a.t2v, b.t2v);
    const auto ma = node_metrics(serial), mb = node_metrics(s);
    for (std::size_t v = 0; v < ma.size(); ++v) ASSERT_EQ(ma[v], mb[v]) << "node " << v;
  }
}

// The message of the InvalidMetric that building the spacing of the unit square for `field` on
// `executor` throws.
std::string spacing_error(const MetricField& field, const Executor* executor) {
  try {
    const ControlSpacing s(unit_square(), &field, {}, executor);
  } catch (const InvalidMetric& x) {
    return std::string(x.what());
  }
  return std::string("no error");
}

// An invalid metric in two small discs around samples of the same level (the quadtree's third,
// points 1/16 apart, none of them on a coarser level's grid), far apart in the order of that
// level's samples, so in different chunks: the error names the first in that order whatever the
// executor, not whichever a task reached first.
TEST(ControlSpacing, FirstInvalidSampleNamedWhateverTheExecutor) {
  const FunctionField bad([](const Vec2& p) {
    Metric m = metric_isotropic(0.01);
    if ((p - Vec2(3.0 / 16, 5.0 / 16)).norm() < 0.02 || (p - Vec2(13.0 / 16, 11.0 / 16)).norm() < 0.02) m(1, 1) = -1.0;
    return m;
  }, "two bad spots");
  const std::string serial = spacing_error(bad, nullptr);
  EXPECT_NE(serial.find("(0.1875"), std::string::npos) << serial;
  EXPECT_NE(serial.find("two bad spots"), std::string::npos) << serial;
  const test::ReverseExecutor reverse;
  const test::ThreadExecutor threads;
  EXPECT_EQ(spacing_error(bad, &reverse), serial);
  EXPECT_EQ(spacing_error(bad, &threads), serial);
}

// The same spots through a field that validates its own values and is evaluated a chunk at a
// time (at_many): an expression negative in the two discs. The error names the first bad sample
// in key order whatever the executor, and what the expression gave there.
TEST(ControlSpacing, FirstInvalidExpressionSampleNamedWhateverTheExecutor) {
  const ExpressionField bad = ExpressionField::isotropic(
      "0.01 - ((x - 0.1875)^2 + (y - 0.3125)^2 < 0.0004) - ((x - 0.8125)^2 + (y - 0.6875)^2 < 0.0004)");
  const std::string serial = spacing_error(bad, nullptr);
  EXPECT_NE(serial.find("at (0.1875, 0.3125)"), std::string::npos) << serial;
  EXPECT_NE(serial.find("h1 = -0.99"), std::string::npos) << serial;
  const test::ReverseExecutor reverse;
  const test::ThreadExecutor threads;
  EXPECT_EQ(spacing_error(bad, &reverse), serial);
  EXPECT_EQ(spacing_error(bad, &threads), serial);
}

TEST(ControlSpacing, ClampKeepsTheSmallRadius) {
  SpacingOptions o;
  o.hmin = 0.01;
  o.hmax = 1.0;
  o.max_anisotropy = 10;
  const EllipseShape a = ellipse_shape(ControlSpacing::clamp(metric_from_radii(5.0, 0.001, 0.3), o));
  EXPECT_NEAR(a.r2, 0.01, 1e-12);  // raised to hmin
  EXPECT_NEAR(a.r1, 0.1, 1e-12);   // cut to hmax, then to 10 r2
  EXPECT_NEAR(a.phi, 0.3, 1e-9);
}

TEST(ControlSpacing, BudgetMatchesTheExactIntegral) {
  // Isotropic h = 0.02 + 0.1 x on the unit square: int 1/h^2 = 10 (1/0.02 - 1/0.12).
  const ExpressionField iso = ExpressionField::isotropic("0.02 + 0.1 * x");
  const ControlSpacing s(unit_square(), &iso);
  const double exact = 10.0 * (1 / 0.02 - 1 / 0.12);
  EXPECT_NEAR(s.report().metric_area / exact, 1.0, 0.05) << s.report().metric_area;
  EXPECT_EQ(s.report().smoothed_nodes, 0u);  // already 0.1-Lipschitz under alpha = 0.3
  // Anisotropic boundary layer: h1 = 0.1, h2 = 0.001 + 0.05 y: int 1/(h1 h2) = 200 ln 51.
  const ExpressionField layer(ExpressionField::Form::kSizes, "0.1", "0.001 + 0.05 * y", "0");
  const ControlSpacing t(unit_square(), &layer);
  EXPECT_NEAR(t.report().metric_area / (200 * std::log(51.0)), 1.0, 0.05) << t.report().metric_area;
  // The L-shape (area 3) at constant h = 0.05: 3 / 0.05^2.
  const ExpressionField c = ExpressionField::isotropic("0.05");
  const ControlSpacing l(l_shape(), &c);
  EXPECT_NEAR(l.report().metric_area / (3 / 0.0025), 1.0, 0.05);
  EXPECT_NEAR(l.report().estimated_vertices, l.report().metric_area * 2 / std::sqrt(3.0), 1e-9);
}

// Issue 22, item 2: where nothing else applies (no lfs, no clamps, no gradation), the spacing
// reproduces the input: every radius within 5 % at 99 % of 2000 random points of its own, for a
// 10:1 metric that turns by pi across the square and a boundary layer. Its fidelity report says the
// same. With the former cell tolerance (15 %) neither holds for the turning one, so the measure can
// fail.
TEST(ControlSpacing, ReproducesTheInputWithinFivePercent) {
  const ExpressionField turning(ExpressionField::Form::kSizes, "0.05", "0.005", "3.141592653589793 * x");
  const ExpressionField layer(ExpressionField::Form::kSizes, "0.05", "0.002 + 0.2 * abs(y - 0.5)", "0");
  for (const ExpressionField* f : {&turning, &layer}) {
    SCOPED_TRACE(f->describe());
    auto within = [&](const ControlSpacing& s) {
      std::uint64_t state = 12345;
      auto uniform = [&] {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return static_cast<double>(state >> 11) * 0x1.0p-53;
      };
      int good = 0;
      for (int k = 0; k < 2000; ++k) {
        const Vec2 p(uniform(), uniform());
        const EllipseShape want = ellipse_shape(f->at(p)), have = ellipse_shape(s.at(p));
        // the radii of `have` in want's axes: have's metric along want's two directions
        const Metric h = s.at(p);
        const Vec2 e1(std::cos(want.phi), std::sin(want.phi)), e2(-e1.y(), e1.x());
        const double r1 = 1.0 / std::sqrt(e1.dot(h * e1)), r2 = 1.0 / std::sqrt(e2.dot(h * e2));
        good += std::abs(r1 / want.r1 - 1) <= 0.05 && std::abs(r2 / want.r2 - 1) <= 0.05 &&
                std::abs(have.r1 * have.r2 / (want.r1 * want.r2) - 1) <= 0.1;
      }
      return good / 2000.0;
    };
    SpacingOptions o;
    o.lfs_divisor = 0;
    o.alpha = 0;
    const ControlSpacing s(unit_square(), f, o);
    const SpacingReport& r = s.report();
    EXPECT_GE(within(s), 0.99);
    EXPECT_GE(static_cast<double>(r.fidelity_within) / static_cast<double>(r.fidelity_samples), 0.99);
    EXPECT_EQ(r.fidelity_samples, 2000u);  // an expression has no vertices: the random points only
    if (f != &turning) continue;  // Def 4.12 is exact for the layer's linear sizes at any tolerance
    o.cell_tolerance = 0.15;
    const ControlSpacing coarse(unit_square(), f, o);
    EXPECT_LT(within(coarse), 0.95);
    EXPECT_LT(static_cast<double>(coarse.report().fidelity_within) / static_cast<double>(coarse.report().fidelity_samples),
              0.95);
  }
}

TEST(ControlSpacing, SmoothingSatisfiesAlphaAndNeverGrows) {
  // A jump from h = 0.01 to h = 0.2 at x = 0.5, rotated anisotropy on the right.
  const FunctionField jump([](const Vec2& p) {
    return p.x() < 0.5 ? metric_isotropic(0.01) : metric_from_radii(0.2, 0.05, 0.7);
  });
  SpacingOptions o;
  o.alpha = 0.3;
  o.lfs_divisor = 0;  // numerical metric only
  const ControlSpacing s(unit_square(), &jump, o);
  EXPECT_GT(s.report().smoothed_nodes, 100u);
  const Mesh& bg = s.background().mesh();
  const auto m = node_metrics(s);
  for (std::size_t v = 0; v < m.size(); ++v) {
    const Metric raw = ControlSpacing::clamp(jump.at(bg.vertices[v]), o);
    ASSERT_LE(max_on_boundary(m[v], raw), 1.0 + 1e-8) << "smoothing grew node " << v;  // Lemma 4.2
  }
  for (const auto& [a, b] : edges(bg)) {
    const double d = (bg.vertices[a] - bg.vertices[b]).norm();
    // Def 4.19's fixed point: each ellipse inside its neighbour expanded by alpha d.
    ASSERT_LE(max_on_boundary(m[a], expand(m[b], o.alpha * d)), 1.0 + 1e-8);
    ASSERT_LE(max_on_boundary(m[b], expand(m[a], o.alpha * d)), 1.0 + 1e-8);
  }
  // And the Def 4.18 estimate meets alpha here too (measured: 0.3000 with all three distances).
  const auto e = edges(bg);
  for (MetricDistance dist : {MetricDistance::kFrobenius, MetricDistance::kShimada, MetricDistance::kEllipse})
    EXPECT_LE(lipschitz_coefficient(bg.vertices, m, e, dist).alpha, o.alpha * (1 + 1e-6));
}

// SpacingOptions::pregrade, on what it is for: the Hessian metric of a layer, u = tanh(40 d) with
// d the distance to an oblique line, on a 60 x 60 grid. |H| vanishes on the layer's centre line and
// peaks on its flanks, so the metric varies by orders of magnitude inside the background's
// triangles there, and the quadtree splits down to the smallest radius along the layer, only for
// Def 4.19 to flatten it afterwards; graded on its own mesh first, it does not. The spacing it ends
// with is the same within a few per cent of area, the report's input area is still the input's,
// and a scaled copy of the field grades after its scale.
TEST(ControlSpacing, PregradingKeepsTheSpacingAndCutsTheQuadtree) {
  const Mesh grid = test::grid_mesh(60, 0.2, 3);
  std::vector<double> u;
  for (const Vec2& p : grid.vertices) u.push_back(std::tanh(40.0 * (p.x() - 0.4 * p.y() - 0.3) / std::sqrt(1.16)));
  HessianOptions ho;
  ho.target_vertices = 2000;
  const HessianField hessian(grid, u, ho);
  const std::vector<Metric> metrics = hessian.vertex_metrics();
  const BackgroundMeshField field(grid, metrics);
  SpacingOptions o;
  o.alpha = 0.3;
  o.lfs_divisor = 0;
  o.pregrade = true;
  const ControlSpacing with(unit_square(), &field, o);
  o.pregrade = false;
  const ControlSpacing without(unit_square(), &field, o);
  EXPECT_EQ(without.report().pregraded_nodes, 0u);
  EXPECT_GT(with.report().pregraded_nodes, 20u);
  // Measured: 10544 nodes against 21144 (on the FreeFem example's cycle 5, 144841 against 561518).
  EXPECT_LT(3 * with.report().nodes, 2 * without.report().nodes) << with.report().nodes << " against " << without.report().nodes;
  EXPECT_NEAR(with.report().metric_area / without.report().metric_area, 1.0, 0.05);
  EXPECT_NEAR(with.report().input_area / without.report().input_area, 1.0, 0.02);
  EXPECT_LT(with.report().input_area, 0.8 * with.report().metric_area);  // the gradation's share is still reported
  // Both are alpha-Lipschitz and below the input (what Def 4.19 guarantees) at the nodes.
  const Mesh& bg = with.background().mesh();
  const auto m = node_metrics(with);
  for (std::size_t v = 0; v < m.size(); ++v)
    ASSERT_LE(max_on_boundary(m[v], ControlSpacing::clamp(field.at(bg.vertices[v]), o)), 1.0 + 1e-8) << v;
  // A scaled field is graded after its scale: the same quadtree as the field with scaled metrics.
  o.pregrade = true;
  std::vector<Metric> times4 = metrics;
  for (Metric& x : times4) x *= 4.0;
  const BackgroundMeshField field4(grid, times4);
  const ScaledField scaled(field, 4.0);
  const ControlSpacing a(unit_square(), &field4, o), b(unit_square(), &scaled, o);
  EXPECT_EQ(a.report().nodes, b.report().nodes);
  EXPECT_EQ(a.report().metric_area, b.report().metric_area);
  EXPECT_NEAR(a.report().input_area / b.report().input_area, 1.0, 1e-12);
  // A field already graded on its mesh is sampled as it is: pre-grading changes nothing.
  const BackgroundMeshField iso(grid, std::vector<Metric>(grid.vertices.size(), metric_isotropic(0.05)));
  const ControlSpacing c(unit_square(), &iso, o);
  o.pregrade = false;
  const ControlSpacing d(unit_square(), &iso, o);
  EXPECT_EQ(c.report().pregraded_nodes, 0u);
  EXPECT_EQ(c.report().nodes, d.report().nodes);
  EXPECT_EQ(c.report().metric_area, d.report().metric_area);
}

// The relaxation bound (issue 9: every loop carries a bound). A fine anisotropic corner region in a
// coarse field under gradation 1.05 needs more than one relaxation per node (2 measured); with
// max_smoothing_passes = 1 the worklist stops after one per node on average, says it did not
// converge, and what it did is still Def 4.19's monotone part: no node grew.
TEST(ControlSpacing, SmoothingStopsAtItsBound) {
  const FunctionField jump([](const Vec2& p) {
    return p.x() + 0.5 * p.y() > 1.2 ? metric_from_radii(0.01, 0.002, 0.5) : metric_isotropic(0.3);
  });
  SpacingOptions o;
  o.alpha = 0.05;
  o.lfs_divisor = 0;
  const ControlSpacing full(unit_square(), &jump, o);
  ASSERT_TRUE(full.report().smoothing_converged);
  ASSERT_GT(full.report().smoothing_passes, 1);  // else the bound below would not bind
  o.max_smoothing_passes = 1;
  const ControlSpacing s(unit_square(), &jump, o);
  EXPECT_FALSE(s.report().smoothing_converged);
  EXPECT_EQ(s.report().smoothing_passes, 1);
  EXPECT_LT(s.report().smoothed_nodes, full.report().smoothed_nodes);
  const Mesh& bg = s.background().mesh();
  const auto m = node_metrics(s);
  for (std::size_t v = 0; v < m.size(); ++v)
    ASSERT_LE(max_on_boundary(m[v], ControlSpacing::clamp(jump.at(bg.vertices[v]), o)), 1.0 + 1e-8) << v;
}

TEST(ControlSpacing, IsotropicSmoothingMeetsTheLipschitzEstimate) {
  const FunctionField jump([](const Vec2& p) { return metric_isotropic(p.x() < 0.5 ? 0.01 : 0.2); });
  SpacingOptions o;
  o.alpha = 0.25;
  o.lfs_divisor = 0;
  const ControlSpacing s(unit_square(), &jump, o);
  const Mesh& bg = s.background().mesh();
  const auto m = node_metrics(s);
  const auto e = edges(bg);
  for (MetricDistance dist : {MetricDistance::kFrobenius, MetricDistance::kShimada, MetricDistance::kEllipse})
    EXPECT_LE(lipschitz_coefficient(bg.vertices, m, e, dist).alpha, o.alpha * (1 + 1e-6));
  // Without smoothing the same field is far from 0.25-Lipschitz.
  o.alpha = 0;
  const ControlSpacing raw(unit_square(), &jump, o);
  const auto mr = node_metrics(raw);
  EXPECT_GT(lipschitz_coefficient(raw.background().mesh().vertices, mr, edges(raw.background().mesh()),
                                  MetricDistance::kFrobenius).alpha, 1.0);
}

TEST(ControlSpacing, GeometryOnlyFollowsTheLocalFeatureSize) {
  const ControlSpacing s(l_shape(), nullptr);
  EXPECT_GT(s.report().nodes, 10u);
  // Near the reentrant corner the spacing is finer than far from it.
  const double near = ellipse_shape(s.at(Vec2(0.95, 0.95))).r1, far = ellipse_shape(s.at(Vec2(0.1, 0.1))).r1;
  EXPECT_LT(near, far);
  EXPECT_LE(near, 1.0);
}

TEST(ControlSpacing, RefusesBadRequests) {
  const ExpressionField fine = ExpressionField::isotropic("0.01");
  SpacingOptions o;
  o.max_vertices = 1000;
  try {
    ControlSpacing s(unit_square(), &fine, o);
    ADD_FAILURE();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("over the limit of 1000"), std::string::npos) << e.what();
  }
  SpacingOptions cells;
  cells.max_cells = 100;  // h = 0.01 needs 256 cells of 8 h at most
  EXPECT_THROW(ControlSpacing(unit_square(), &fine, cells), InvalidInput);
  SpacingOptions bad;
  bad.hmin = 2;
  bad.hmax = 1;
  EXPECT_THROW(ControlSpacing(unit_square(), &fine, bad), InvalidInput);
  const ExpressionField nan = ExpressionField::isotropic("x - 0.5");  // negative on half the square
  EXPECT_THROW(ControlSpacing(unit_square(), &nan), InvalidMetric);
}

}  // namespace
}  // namespace bitemesh
