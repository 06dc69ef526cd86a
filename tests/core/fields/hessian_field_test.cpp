// SPDX-License-Identifier: BSD-3-Clause
// Tests of Hessian recovery and the Hessian metric field (core/fields/hessian_field.hpp).
#include "bitemesh/core/fields/hessian_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "bitemesh/core/fields/metric_presets.hpp"
#include "bitemesh/core/generate.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

Mesh grid(int n, double jitter = 0.0, unsigned seed = 1) { return test::grid_mesh(n, jitter, seed); }

template <class F>
std::vector<double> sample(const Mesh& m, F f) {
  std::vector<double> u;
  for (const Vec2& p : m.vertices) u.push_back(f(p));
  return u;
}

TEST(HessianRecovery, ExactForQuadraticsOnAnIrregularMesh) {
  const Mesh m = grid(12, 0.3);
  const auto u = sample(m, [](const Vec2& p) {
    return 3 * p.x() * p.x() - 2 * p.x() * p.y() + 5 * p.y() * p.y() + p.x() - p.y() + 7;
  });
  Metric want;
  want << 6, -2, -2, 10;
  const auto h = recover_hessian(m, u);
  for (std::size_t v = 0; v < h.size(); ++v) ASSERT_LT((h[v] - want).norm(), 1e-8) << v;  // boundary vertices too
}

TEST(HessianRecovery, ConvergesOnATrigonometricFunction) {
  auto f = [](const Vec2& p) { return std::sin(2 * p.x()) * std::cos(3 * p.y()); };
  auto exact = [](const Vec2& p) {
    Metric h;
    const double s = std::sin(2 * p.x()), c = std::cos(2 * p.x()), sy = std::sin(3 * p.y()), cy = std::cos(3 * p.y());
    h << -4 * s * cy, -6 * c * sy, -6 * c * sy, -9 * s * cy;
    return h;
  };
  std::vector<double> err;
  for (int n : {8, 16, 32, 64}) {
    const Mesh m = grid(n, 0.2, 7);
    const auto h = recover_hessian(m, sample(m, f));
    double e = 0;
    for (std::size_t v = 0; v < h.size(); ++v) e = std::max(e, (h[v] - exact(m.vertices[v])).norm());
    err.push_back(e);
  }
  // At least first order in h under the max norm, boundary included.
  for (std::size_t k = 1; k < err.size(); ++k) {
    const double rate = std::log2(err[k - 1] / err[k]);
    EXPECT_GT(rate, 0.9) << "errors " << err[k - 1] << " -> " << err[k];
  }
}

TEST(HessianField, MetricIsCOverEpsTimesAbsH) {
  const Mesh m = grid(10);
  // H = diag(2, -8): |H| = diag(2, 8).
  const auto u = sample(m, [](const Vec2& p) { return p.x() * p.x() - 4 * p.y() * p.y(); });
  HessianOptions o;
  o.error = 0.001;
  const HessianField f(m, u, o);
  Metric want;
  want << 2, 0, 0, 8;
  want *= (2.0 / 9.0) / 0.001;
  for (const Metric& mv : f.vertex_metrics()) ASSERT_LT((mv - want).norm(), 1e-6 * want.norm());
  EXPECT_LT((f.at(Vec2(0.37, 0.61)) - want).norm(), 1e-6 * want.norm());
}

TEST(HessianField, LinearSolutionsFallBackToHmax) {
  const Mesh m = grid(6);
  HessianOptions o;
  o.hmax = 0.25;
  const HessianField f(m, sample(m, [](const Vec2& p) { return 2 * p.x() - p.y(); }), o);
  const EllipseShape e = ellipse_shape(f.at(Vec2(0.5, 0.5)));
  EXPECT_NEAR(e.r1, 0.25, 1e-9);
  EXPECT_NEAR(e.r2, 0.25, 1e-9);
}

// A quadratic has one Hessian everywhere, so the normalised metric is known in closed form: with
// |H| constant, M = c |H| with c fixed by the target count N = (2 / sqrt3) int sqrt(det M) over
// the unit square, c = (sqrt3 / 2) N / sqrt(det |H|), whatever the exponent of the Lp norm.
TEST(HessianField, LpNormalisationHitsTheTargetCount) {
  const Mesh m = grid(16);
  for (const double p : {1.0, 2.0, 4.0, std::numeric_limits<double>::infinity()}) {
    SCOPED_TRACE(p);
    HessianOptions o;
    o.target_vertices = 5000;
    o.lp = p;
    // H = diag(2, 6) - 2 (x y): |H| has eigenvalues 4 +- sqrt(8).
    const HessianField f(m, sample(m, [](const Vec2& q) { return q.x() * q.x() + 3 * q.y() * q.y() - 2 * q.x() * q.y(); }), o);
    Metric h;
    h << 2, -2, -2, 6;
    const Metric want = (std::sqrt(3.0) / 2.0 * 5000.0 / std::sqrt(metric_det(h))) * h;
    for (const Metric& mv : f.vertex_metrics()) ASSERT_LT((mv - want).norm(), 1e-6 * want.norm()) << mv;
  }
}

TEST(HessianRecovery, FirstOrderOnCubicsOnBitemeshMeshes) {
  // A cubic's Hessian is linear: the least-squares quadratic of a ring is off by O(h) (the cubic
  // terms over a patch of size h, divided by h^2), on meshes that no grid underlies (isotropic
  // bitemesh meshes of the square, h = 0.1 to 0.0125).
  auto u = [](const Vec2& p) {
    const double x = p.x(), y = p.y();
    return x * x * x - 2 * x * x * y + 0.5 * x * y * y + 3 * y * y * y + x * y - y;
  };
  auto exact = [](const Vec2& p) {
    const double x = p.x(), y = p.y();
    Metric h;
    h << 6 * x - 4 * y, -4 * x + y + 1, -4 * x + y + 1, x + 18 * y;
    return h;
  };
  std::vector<double> err;
  for (const double h : {0.1, 0.05, 0.025, 0.0125}) {
    Options o;
    o.measure = false;
    const Result r = generate(builtin_domain("square"), std::make_unique<ExpressionField>(ExpressionField::isotropic(std::to_string(h))).get(), o);
    const auto hh = recover_hessian(r.mesh, sample(r.mesh, u));
    double e = 0;
    for (std::size_t v = 0; v < hh.size(); ++v) e = std::max(e, (hh[v] - exact(r.mesh.vertices[v])).norm());
    err.push_back(e);
  }
  for (std::size_t k = 1; k < err.size(); ++k)
    EXPECT_GT(std::log2(err[k - 1] / err[k]), 0.9) << "errors " << err[k - 1] << " -> " << err[k];
  // And exact for a quadratic on the same kind of mesh.
  Options o;
  o.measure = false;
  const Result r = generate(builtin_domain("square"), std::make_unique<ExpressionField>(ExpressionField::isotropic("0.05")).get(), o);
  const auto hq = recover_hessian(r.mesh, sample(r.mesh, [](const Vec2& p) { return 2 * p.x() * p.x() - p.x() * p.y() + p.y(); }));
  Metric want;
  want << 4, -1, -1, 0;
  for (const Metric& x : hq) ASSERT_LT((x - want).norm(), 1e-7);
}

TEST(HessianField, SeveralFieldsAreIntersectedInTheirOrder) {
  const Mesh m = grid(10, 0.2, 3);
  // Constant Hessians diag(2, 0.02) and diag(0.02, 8) (from x^2 + 0.01 y^2 and 0.01 x^2 + 4 y^2).
  const auto u = sample(m, [](const Vec2& p) { return p.x() * p.x() + 0.01 * p.y() * p.y(); });
  const auto v = sample(m, [](const Vec2& p) { return 0.01 * p.x() * p.x() + 4 * p.y() * p.y(); });
  HessianOptions o;
  o.error = 0.01;
  const HessianField fu(m, u, o), fv(m, v, o), both(m, std::vector<std::vector<double>>{u, v}, o);
  for (std::size_t k = 0; k < m.vertices.size(); ++k) {
    const Metric want = clamp_radii(intersect(fu.vertex_metrics()[k], fv.vertex_metrics()[k]), 0.0, std::sqrt(2.0), 1e4);
    ASSERT_LT((both.vertex_metrics()[k] - want).norm(), 1e-9 * want.norm()) << k;
  }
  // The intersection of diagonal metrics is their entrywise max.
  EXPECT_NEAR(both.vertex_metrics()[50](0, 0), 2 * (2.0 / 9.0) / 0.01, 1e-6);
  EXPECT_NEAR(both.vertex_metrics()[50](1, 1), 8 * (2.0 / 9.0) / 0.01, 1e-6);
  EXPECT_NE(both.describe().find("2 fields of"), std::string::npos);
  // Normalised to a count: each field to it, then the intersection scaled back to it. With constant
  // Hessians the result is known: each field alone becomes k diag(10, 0.1) and k diag(0.05, 20)
  // (k = sqrt3 N / 2, sqrt det = k), their intersection k diag(10, 20), scaled back to sqrt det = k.
  o.target_vertices = 4000;
  const HessianField t(m, std::vector<std::vector<double>>{u, v}, o);
  const Metric& mt = t.vertex_metrics()[50];
  EXPECT_NEAR(2.0 / std::sqrt(3.0) * std::sqrt(metric_det(mt)), 4000.0, 1e-6 * 4000.0);
  EXPECT_NEAR(mt(1, 1) / mt(0, 0), 2.0, 1e-7);
}

TEST(HessianField, BadInput) {
  const Mesh m = grid(4);
  std::vector<double> u(m.vertices.size(), 1.0);
  EXPECT_THROW(HessianField(m, std::span<const double>(u).first(3)), InvalidInput);
  u[7] = std::nan("");
  try {
    HessianField f(m, u);
    ADD_FAILURE();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 8"), std::string::npos) << e.what();
  }
  u[7] = 1.0;
  HessianOptions o;
  o.error = 0;
  EXPECT_THROW(HessianField(m, u, o), InvalidInput);
}

}  // namespace
}  // namespace bitemesh
