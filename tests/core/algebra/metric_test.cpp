// SPDX-License-Identifier: BSD-3-Clause
// Tests of the metric algebra of Sections 4.1-4.3 (core/algebra/metric.hpp).
#include "bitemesh/core/algebra/metric.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "core/random_metrics.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

using test::cond;
using test::max_on_boundary;
using test::MetricSampler;
using test::tol;

constexpr int kCases = 4000;

double rel_err(const Metric& a, const Metric& b) {
  return (a - b).norm() / std::max(a.norm(), b.norm());
}

// Tolerance of the binary operations (Defs 4.7-4.11): eps cond(M1) cond(M2), see metric.hpp.
double pair_tol(const Metric& m1, const Metric& m2) { return tol(8, cond(m1), cond(m2)); }

// Radius of the ellipse of m along the unit direction e.
double radius_along(const Metric& m, const Vec2& e) { return 1.0 / std::sqrt(e.dot(m * e)); }

// Rotation of points by +theta (counter-clockwise): the geometric rotation matching Def 4.6.
Vec2 rotate_point(const Vec2& p, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}

// --- construction and decomposition ---------------------------------------------------------

TEST(Metric, FromRadiiRoundTrip) {
  MetricSampler rng(1);
  for (int k = 0; k < kCases; ++k) {
    const double r2 = rng.log_uniform(1e-3, 1e3);
    const double r1 = r2 * rng.log_uniform(1.0 + 1e-3, 1e4);
    const double phi = rng.uniform(-M_PI / 2 + 1e-6, M_PI / 2);
    const EllipseShape e = ellipse_shape(metric_from_radii(r1, r2, phi));
    const double c = (r1 / r2) * (r1 / r2);
    ASSERT_NEAR(e.r1 / r1, 1.0, tol(8, c) + 1e-14);
    ASSERT_NEAR(e.r2 / r2, 1.0, 1e-14);
    // phi is recovered to about the square root of the anisotropy's rounding.
    ASSERT_NEAR(e.phi, phi, 1e-8) << r1 << " " << r2;
  }
}

TEST(Metric, FromRadiiPutsR1AlongPhi) {
  const Metric m = metric_from_radii(3.0, 0.5, M_PI / 6);
  const Vec2 along(std::cos(M_PI / 6), std::sin(M_PI / 6));
  const Vec2 across(-along.y(), along.x());
  EXPECT_NEAR(radius_along(m, along), 3.0, 1e-14);
  EXPECT_NEAR(radius_along(m, across), 0.5, 1e-14);
  // Swapped radii describe the same ellipse turned by a quarter.
  EXPECT_LT(rel_err(metric_from_radii(0.5, 3.0, M_PI / 6 + M_PI / 2), m), 1e-14);
}

TEST(Metric, SymEigenReconstructs) {
  MetricSampler rng(2);
  for (int k = 0; k < kCases; ++k) {
    const Metric m = rng.metric(1e5);
    const SymEigen e = sym_eigen(m);
    ASSERT_LE(e.l_min, e.l_max);
    ASSERT_NEAR(e.v_max.norm(), 1.0, 1e-15);
    ASSERT_LT((m * e.v_max - e.l_max * e.v_max).norm(), 1e-13 * e.l_max);
    ASSERT_LT(rel_err(from_sym_eigen(e), m), 1e-14);
    // The smaller eigenvalue keeps relative accuracy: det = l_min l_max.
    ASSERT_NEAR(e.l_min * e.l_max / metric_det(m), 1.0, 1e-9);
  }
}

// metric_exp's closed form (cosh and sinh of the traceless part) against the eigen-decomposition,
// on both sides of its series branch (beta = 1e-4) and at log-radii 14 apart (1 : 1100).
TEST(Metric, ExpMatchesTheEigenDecomposition) {
  for (const double beta : {0.0, 1e-9, 5e-5, 1.5e-4, 0.3, 7.0})
    for (const double phi : {0.0, 0.4, 2.0})
      for (const double a : {-30.0, 0.0, 12.0}) {
        const Vec2 v(std::cos(phi), std::sin(phi)), n(-v.y(), v.x());
        // S = a I + beta (v v^T - perp(v) perp(v)^T): eigenvalues a + beta along v, a - beta across
        const Metric s = a * Metric::Identity() + beta * (v * v.transpose() - n * n.transpose());
        const Metric want = from_sym_eigen(SymEigen{std::exp(a - beta), std::exp(a + beta), v});
        ASSERT_LT(rel_err(metric_exp(s), want), 1e-13) << "beta " << beta << " phi " << phi << " a " << a;
      }
}

TEST(Metric, SqrtLogExpAreInverses) {
  MetricSampler rng(3);
  for (int k = 0; k < kCases; ++k) {
    const Metric m = rng.metric(1e3);
    const Metric h = metric_sqrt(m), w = metric_inv_sqrt(m);
    ASSERT_LT(rel_err(h * h, m), 1e-13);
    ASSERT_LT((h * w - Metric::Identity()).norm(), 1e-12);
    ASSERT_LT(rel_err(metric_exp(metric_log(m)), m), 1e-12);
  }
  // The closed-form roots at radii 1 : 1000, turned (eigenvalues 1e6 apart), and tiny radii.
  for (const double phi : {0.0, 0.3, 1.2, 2.9})
    for (const double scale : {1.0, 1e-4}) {
      const Metric m = metric_from_radii(scale, 1e-3 * scale, phi);
      const Metric h = metric_sqrt(m), w = metric_inv_sqrt(m);
      ASSERT_LT(rel_err(h * h, m), 1e-13);
      // The product itself rounds at cond(m) eps: the eigen-decomposition's roots read 1e-15 to
      // 1.7e-11 on these cases, the closed form 0 to 1.4e-11.
      ASSERT_LT(rel_err(w * m * w, Metric::Identity()), 1e-10);
      ASSERT_GT(h(0, 0), 0.0);  // the SPD root (h * h = m fixes it up to sign per axis)
      ASSERT_GT(metric_det(h), 0.0);
    }
}

// --- validity: typed errors ---------------------------------------------------------------

TEST(MetricValidity, BadMatricesAreTypedErrors) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    Metric m;
    const char* fragment;
  };
  auto mat = [](double a, double b, double c, double d) {
    Metric m;
    m << a, b, c, d;
    return m;
  };
  const Case cases[] = {
      {mat(nan, 0, 0, 1), "not all finite"},
      {mat(1, inf, inf, 1), "not all finite"},
      {mat(1, 0, 0, -inf), "not all finite"},
      {mat(0, 0, 0, 0), "not positive definite"},
      {mat(-1, 0, 0, -2), "not positive definite"},
      {mat(1, 0, 0, -2), "not positive definite"},  // indefinite
      {mat(1, 2, 2, 1), "not positive definite"},   // indefinite, positive diagonal
      {mat(1, 1, 1, 1), "not positive definite"},   // singular
      {mat(1, 0.5, 0.25, 1), "not symmetric"},
      {mat(1, 0, 0, 1e-15), "eigenvalue ratio"},    // 1 : 10^7.5 radii
      {mat(3e-226, 0, 0, 3e-226), "are outside [1e-75, 1e+75]"},  // h = 5e112: det underflows (fuzzer)
      {mat(1e151, 0, 0, 1e151), "are outside"},
  };
  for (const Case& c : cases) {
    EXPECT_FALSE(is_valid_metric(c.m)) << c.m;
    try {
      validate_metric(c.m, {"field.sol", 12, "vertex 7"});
      ADD_FAILURE() << "no error for " << c.m;
    } catch (const InvalidMetric& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("field.sol:12: vertex 7: "), std::string::npos) << what;
      EXPECT_NE(what.find(c.fragment), std::string::npos) << what;
      EXPECT_EQ(e.where().line, 12u);
    }
  }
  EXPECT_TRUE(is_valid_metric(Metric::Identity()));
  EXPECT_NO_THROW(validate_metric(metric_from_radii(1e3, 1e-3, 0.3)));
  // The ends of the accepted range: radii 1e-75 and 1e75 (eigenvalues 1e150 and 1e-150).
  EXPECT_TRUE(is_valid_metric(Metric::Identity() * kMaxMetricEigenvalue));
  EXPECT_TRUE(is_valid_metric(Metric::Identity() * kMinMetricEigenvalue));
  EXPECT_GT((Metric::Identity() * kMinMetricEigenvalue).determinant(), std::numeric_limits<double>::min());
}

// is_valid_metric's shortcut (no eigen-decomposition) agrees with validate_metric's full check, on
// matrices at every scale, around the anisotropy limit, near singular and slightly asymmetric.
TEST(MetricValidity, ShortcutAgreesWithTheFullCheck) {
  std::mt19937_64 g(17);
  std::uniform_real_distribution<double> u(0, 1);
  int valid = 0, invalid = 0;
  for (int k = 0; k < 20000; ++k) {
    const double scale = std::pow(10.0, -160 + 320 * u(g));
    const double ratio = std::pow(10.0, 16 * u(g));  // eigenvalue ratio 1 to 1e16
    const double phi = M_PI * u(g), c = std::cos(phi), s = std::sin(phi);
    const double l1 = scale, l2 = k % 7 == 0 ? -scale / ratio : scale / ratio;
    Metric m;
    m(0, 0) = l1 * c * c + l2 * s * s;
    m(1, 1) = l1 * s * s + l2 * c * c;
    m(0, 1) = m(1, 0) = (l1 - l2) * c * s;
    if (k % 11 == 0) m(1, 0) *= 1 + 1e-9;
    bool full = true;
    try {
      validate_metric(m, {});
    } catch (const InvalidMetric&) {
      full = false;
    }
    ASSERT_EQ(is_valid_metric(m), full) << m;
    ++(full ? valid : invalid);
  }
  EXPECT_GT(valid, 5000);
  EXPECT_GT(invalid, 5000);
}

TEST(MetricValidity, ConstructorsRejectBadNumbers) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(metric_from_radii(0.0, 1.0, 0.0), InvalidMetric);
  EXPECT_THROW(metric_from_radii(-1.0, 1.0, 0.0), InvalidMetric);
  EXPECT_THROW(metric_from_radii(1.0, nan, 0.0), InvalidMetric);
  EXPECT_THROW(metric_from_radii(1.0, 1.0, nan), InvalidMetric);
  EXPECT_THROW(metric_from_radii(1e8, 1.0, 0.0), InvalidMetric);  // beyond the usable anisotropy
  EXPECT_THROW(metric_isotropic(0.0), InvalidMetric);
  EXPECT_THROW(metric_from_components(1.0, 2.0, 1.0, {"a.sol", 3, ""}), InvalidMetric);
  EXPECT_THROW(metric_from_components(nan, 0.0, 1.0), InvalidMetric);
  // InvalidMetric is an InvalidInput is an Error.
  EXPECT_THROW(metric_from_components(0.0, 0.0, 0.0), InvalidInput);
  EXPECT_THROW(metric_from_components(0.0, 0.0, 0.0), Error);
}

// --- Section 4.1 --------------------------------------------------------------------------

TEST(Metric, ScalingMultipliesRadii) {  // Def 4.4, with the paper's typo corrected
  MetricSampler rng(4);
  for (int k = 0; k < kCases; ++k) {
    const Metric m = rng.metric(1e3);
    const double beta = rng.log_uniform(1e-2, 1e2);
    const EllipseShape a = ellipse_shape(m), b = ellipse_shape(scale(m, beta));
    ASSERT_NEAR(b.r1 / (beta * a.r1), 1.0, tol(8, cond(m)) + 1e-14);
    ASSERT_NEAR(b.r2 / (beta * a.r2), 1.0, 1e-14);
    const double beta2 = rng.log_uniform(1e-2, 1e2);
    ASSERT_LT(rel_err(scale(m, beta * beta2), scale(scale(m, beta2), beta)), 1e-14);
  }
  EXPECT_THROW(scale(Metric::Identity(), 0.0), InvalidInput);
  EXPECT_THROW(scale(Metric::Identity(), -2.0), InvalidInput);
}

TEST(Metric, ExpandingAddsToBothRadii) {  // Def 4.5
  MetricSampler rng(5);
  for (int k = 0; k < kCases; ++k) {
    const Metric m = rng.metric(1e3);
    const EllipseShape a = ellipse_shape(m);
    const double c = rng.uniform(-0.9, 3.0) * a.r2;
    const EllipseShape b = ellipse_shape(expand(m, c));
    ASSERT_NEAR(b.r1, a.r1 + c, tol(64, cond(m)) * a.r1);
    ASSERT_NEAR(b.r2, a.r2 + c, 1e-14 * a.r1);
    if (c > 0.0) {  // the paper's note: expanding is summation with the circle of radius c
      ASSERT_LT(rel_err(expand(m, c), sum(m, metric_isotropic(c))), tol(16, cond(m)));
    }
  }
  EXPECT_THROW(expand(metric_from_radii(2.0, 1.0, 0.0), -1.0), UndefinedOperation);
}

TEST(Metric, RotationTurnsTheEllipse) {  // Def 4.6
  MetricSampler rng(6);
  for (int k = 0; k < kCases; ++k) {
    const double r2 = rng.log_uniform(0.1, 10.0), r1 = r2 * rng.log_uniform(1.01, 100.0);
    const double phi = rng.uniform(-M_PI, M_PI), theta = rng.uniform(-M_PI, M_PI);
    ASSERT_LT(rel_err(rotate(metric_from_radii(r1, r2, phi), theta), metric_from_radii(r1, r2, phi + theta)),
              1e-13);
  }
}

TEST(Metric, LengthsAnglesAreasAreRotationInvariant) {
  MetricSampler rng(7);
  for (int k = 0; k < kCases; ++k) {
    const Metric mp = rng.metric(100), mq = rng.metric(100), mr = rng.metric(100);
    const Vec2 p = rng.point(), q = rng.point(), r = rng.point();
    const double t = rng.uniform(-M_PI, M_PI);
    const Vec2 pt = rotate_point(p, t), qt = rotate_point(q, t), rt = rotate_point(r, t);
    const Metric mpt = rotate(mp, t), mqt = rotate(mq, t), mrt = rotate(mr, t);
    const double len = edge_length(p, mp, q, mq);
    ASSERT_NEAR(edge_length(pt, mpt, qt, mqt), len, 1e-11 * len);
    ASSERT_NEAR(metric_angle(rt, pt, qt, mrt), metric_angle(r, p, q, mr), 1e-9);
    const double area = metric_triangle_area(p, q, r, mp, mq, mr);
    ASSERT_NEAR(metric_triangle_area(pt, qt, rt, mpt, mqt, mrt), area, 1e-9 * std::abs(area) + 1e-12);
  }
}

// The unit equilateral triangle of a metric M, mapped from the plane where M is the unit circle.
std::array<Vec2, 3> unit_equilateral(const Metric& m, const Vec2& at) {
  const Metric w = metric_inv_sqrt(m);
  return {at + w * Vec2(0, 0), at + w * Vec2(1, 0), at + w * Vec2(0.5, std::sqrt(3.0) / 2)};
}

TEST(Metric, EquilateralTriangleOfTheMetric) {  // Defs 4.1-4.3 on a hand-made triangle
  MetricSampler rng(8);
  for (int k = 0; k < 500; ++k) {
    const Metric m = rng.metric(1e3);
    const auto [a, b, c] = unit_equilateral(m, rng.point());
    const double t = tol(16, cond(m)) + 1e-13;
    for (const auto& [x, y] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}})
      ASSERT_NEAR(edge_length(x, m, y, m), 1.0, t);
    ASSERT_NEAR(metric_angle(a, b, c, m), M_PI / 3, t);
    ASSERT_NEAR(metric_angle(b, c, a, m), M_PI / 3, t);
    ASSERT_NEAR(metric_triangle_area(a, b, c, m, m, m), std::sqrt(3.0) / 4, t);
    ASSERT_NEAR(metric_triangle_area(b, a, c, m, m, m), -std::sqrt(3.0) / 4, t);
  }
}

TEST(Metric, AngleMatchesFormulaTwo) {
  MetricSampler rng(9);
  for (int k = 0; k < kCases; ++k) {
    const Metric m = rng.metric(100);
    const Vec2 r = rng.point(), p = rng.point(), q = rng.point();
    // Formula (2) with Lambda^{1/2} R(phi) = M^{1/2} up to a rotation, which keeps the norms.
    const Metric h = metric_sqrt(m);
    const double cosine = (p - r).dot(m * (q - r)) / ((h * (p - r)).norm() * (h * (q - r)).norm());
    ASSERT_NEAR(std::cos(metric_angle(r, p, q, m)), cosine, 1e-12);
  }
  // Angles of a triangle in one constant metric add up to pi.
  for (int k = 0; k < kCases; ++k) {
    const Metric m = rng.metric(100);
    const Vec2 a = rng.point(), b = rng.point(), c = rng.point();
    ASSERT_NEAR(metric_angle(a, b, c, m) + metric_angle(b, c, a, m) + metric_angle(c, a, b, m), M_PI, 1e-9);
  }
}

template <class F>
long double adaptive_simpson(const F& f, long double a, long double b, long double eps, int depth = 0) {
  const long double c = (a + b) / 2, h = b - a;
  const long double whole = h / 6 * (f(a) + 4 * f(c) + f(b));
  const long double left = h / 12 * (f(a) + 4 * f((a + c) / 2) + f(c));
  const long double right = h / 12 * (f(c) + 4 * f((c + b) / 2) + f(b));
  if (depth > 40 || std::abs(left + right - whole) <= 15 * eps) return left + right + (left + right - whole) / 15;
  return adaptive_simpson(f, a, c, eps / 2, depth + 1) + adaptive_simpson(f, c, b, eps / 2, depth + 1);
}

TEST(Metric, EdgeLengthMatchesQuadrature) {  // Def 4.1, formula (1)
  MetricSampler rng(10);
  for (int k = 0; k < 1000; ++k) {
    const Metric m0 = rng.metric(1e3), m1 = rng.metric(1e3);
    const Vec2 x0 = rng.point(), x1 = rng.point();
    const Vec2 d = x1 - x0;
    // Adaptive Simpson in long double on int_0^1 sqrt(d^T ((1-t) M0 + t M1) d) dt: the integrand
    // has a near-singular derivative at an end where the edge is short in that end's metric.
    auto f = [&](long double t) {
      const long double a = d.dot(m0 * d), b = d.dot(m1 * d);
      return std::sqrt((1 - t) * a + t * b);
    };
    const double reference = static_cast<double>(adaptive_simpson(f, 0.0L, 1.0L, 1e-14L * f(0.5L)));
    const double len = edge_length(x0, m0, x1, m1);
    ASSERT_NEAR(len, reference, 1e-9 * reference);
    ASSERT_NEAR(edge_length(x1, m1, x0, m0), len, 1e-14 * len);  // symmetric in the endpoints
  }
  EXPECT_EQ(edge_length(Vec2(1, 2), Metric::Identity(), Vec2(1, 2), Metric::Identity()), 0.0);
}

// --- Section 4.2 --------------------------------------------------------------------------

TEST(SimultaneousReduction, LemmaFourOne) {
  MetricSampler rng(11);
  for (int k = 0; k < kCases; ++k) {
    const Metric m1 = rng.metric(1e3), m2 = rng.metric(1e3);
    const SimultaneousReduction r = simultaneous_reduction(m1, m2);
    ASSERT_NEAR(r.e1.norm(), 1.0, 1e-14);
    ASSERT_NEAR(r.e2.norm(), 1.0, 1e-14);
    // e1^T M1 e2 = e1^T M2 e2 = 0, to rounding relative to the size of the matrices.
    ASSERT_LE(std::abs(r.e1.dot(m1 * r.e2)), 1e-12 * m1.norm());
    ASSERT_LE(std::abs(r.e1.dot(m2 * r.e2)), 1e-12 * m2.norm());
    // They are eigenvectors of M1^{-1} M2, with eigenvalues mu_i / lambda_i, in decreasing order.
    const Metric n = m1.inverse() * m2;
    ASSERT_LT((n * r.e1 - (r.mu1 / r.lambda1) * r.e1).norm(), 1e-9 * n.norm());
    ASSERT_LT((n * r.e2 - (r.mu2 / r.lambda2) * r.e2).norm(), 1e-9 * n.norm());
    ASSERT_GE(r.mu1 / r.lambda1, r.mu2 / r.lambda2 * (1 - 1e-12));
    ASSERT_NEAR(r.lambda1, r.e1.dot(m1 * r.e1), 1e-15 * m1.norm());
  }
}

TEST(SimultaneousReduction, GoldenValues) {
  Metric m, n;
  m << 508, -504, -504, 502;
  n << 4020, -2020, -2020, 1020;
  const SimultaneousReduction r = simultaneous_reduction(m, n);
  // (lambda, mu) = (1, 500) on (1,1)/sqrt2, and (100, 4) on (1,2)/sqrt5.
  EXPECT_NEAR(r.lambda1, 1.0, 1e-10);
  EXPECT_NEAR(r.mu1, 500.0, 1e-9);
  EXPECT_NEAR(r.lambda2, 100.0, 1e-9);
  EXPECT_NEAR(r.mu2, 4.0, 1e-10);
  EXPECT_LT((r.e1 - Vec2(1, 1) / std::sqrt(2.0)).norm(), 1e-12);
  EXPECT_LT((r.e2 - Vec2(1, 2) / std::sqrt(5.0)).norm(), 1e-12);
}

TEST(SimultaneousReduction, ProportionalMetricsUseTheAxesOfTheFirst) {
  const Metric m = metric_from_radii(2.0, 1.0, 0.4);
  const SimultaneousReduction r = simultaneous_reduction(m, scale(m, 0.5));
  EXPECT_NEAR(std::abs(r.e1.dot(r.e2)), 0.0, 1e-14);
  EXPECT_NEAR(r.mu1 / r.lambda1, 4.0, 1e-12);
  EXPECT_NEAR(r.mu2 / r.lambda2, 4.0, 1e-12);
}

TEST(MetricOperations, LemmaFourTwoContainment) {
  MetricSampler rng(12);
  for (int k = 0; k < kCases; ++k) {
    const Metric m1 = rng.metric(1e3), m2 = rng.metric(1e3);
    const Metric i = intersect(m1, m2), u = unite(m1, m2);
    // Measured: the violation stays below 2.3 eps cond(M1) cond(M2) over this suite.
    const double t = pair_tol(m1, m2);
    ASSERT_LE(max_on_boundary(i, m1), 1.0 + t);
    ASSERT_LE(max_on_boundary(i, m2), 1.0 + t);
    ASSERT_LE(max_on_boundary(m1, u), 1.0 + t);
    ASSERT_LE(max_on_boundary(m2, u), 1.0 + t);
    // And they are as tight as Def 4.9 / 4.10 say: along e_i, the radius is the min (max) of the two.
    const SimultaneousReduction r = simultaneous_reduction(m1, m2);
    ASSERT_NEAR(r.e1.dot(i * r.e1), std::max(r.lambda1, r.mu1), t * std::max(r.lambda1, r.mu1));
    ASSERT_NEAR(r.e2.dot(i * r.e2), std::max(r.lambda2, r.mu2), t * std::max(r.lambda2, r.mu2));
    ASSERT_NEAR(r.e1.dot(u * r.e1), std::min(r.lambda1, r.mu1), t * std::min(r.lambda1, r.mu1));
    ASSERT_NEAR(r.e2.dot(u * r.e2), std::min(r.lambda2, r.mu2), t * std::min(r.lambda2, r.mu2));
  }
}

TEST(MetricOperations, SummationAddsRadiiAlongReducedDirections) {  // Def 4.7
  MetricSampler rng(13);
  for (int k = 0; k < kCases; ++k) {
    const Metric m1 = rng.metric(1e3), m2 = rng.metric(1e3);
    const Metric s = sum(m1, m2);
    const SimultaneousReduction r = simultaneous_reduction(m1, m2);
    for (const auto& [e, l, mu] : {std::tuple{r.e1, r.lambda1, r.mu1}, std::tuple{r.e2, r.lambda2, r.mu2}}) {
      const double expected = 1.0 / std::sqrt(l) + 1.0 / std::sqrt(mu);
      ASSERT_NEAR(radius_along(s, e), expected, pair_tol(m1, m2) * expected);
    }
    // e1, e2 still reduce the sum: it is diagonal in the same oblique frame.
    ASSERT_LE(std::abs(r.e1.dot(s * r.e2)), pair_tol(m1, m2) * s.norm());
    ASSERT_LT(rel_err(sum(m2, m1), s), pair_tol(m1, m2));
  }
}

TEST(MetricOperations, SubtractionUndoesSummation) {  // Def 4.8
  MetricSampler rng(14);
  for (int k = 0; k < kCases; ++k) {
    const Metric m1 = rng.metric(100), m2 = rng.metric(100);
    // Subtracting radii is ill-conditioned where M1 is much smaller than M2 along a reduced
    // direction (the difference of two nearly equal radii): allow cond(M2) times the ratio.
    const SimultaneousReduction r = simultaneous_reduction(m1, m2);
    const double ratio = std::max(std::sqrt(r.lambda1 / r.mu1), std::sqrt(r.lambda2 / r.mu2));
    ASSERT_LT(rel_err(subtract(sum(m1, m2), m2), m1), tol(64, cond(m1), cond(m2)) * (1 + ratio));
  }
  const Metric big = metric_from_radii(3.0, 2.0, 0.2), small = metric_from_radii(1.0, 0.5, 1.0);
  EXPECT_NO_THROW(subtract(big, small));
  EXPECT_THROW(subtract(small, big), UndefinedOperation);
  EXPECT_THROW(subtract(big, big), UndefinedOperation);
  // Larger along one reduced direction only: still undefined.
  EXPECT_THROW(subtract(metric_from_radii(3.0, 0.5, 0.0), metric_from_radii(1.0, 1.0, 0.0)), UndefinedOperation);
}

TEST(MetricOperations, TransformationMapsTheFirstToTheUnitCircle) {  // Def 4.11
  MetricSampler rng(15);
  for (int k = 0; k < kCases; ++k) {
    const Metric m1 = rng.metric(1e3), mk = rng.metric(1e3);
    ASSERT_LT((transform(m1, m1) - Metric::Identity()).norm(), pair_tol(m1, m1));
    ASSERT_LT((to_unit_frame(m1, m1) - Metric::Identity()).norm(), pair_tol(m1, m1));
    // to_unit_frame has exactly the ratios mu_i / lambda_i as eigenvalues.
    const SimultaneousReduction r = simultaneous_reduction(m1, mk);
    const SymEigen e = sym_eigen(to_unit_frame(m1, mk));
    ASSERT_NEAR(e.l_max, r.mu1 / r.lambda1, 1e-9 * e.l_max);
    ASSERT_NEAR(e.l_min, r.mu2 / r.lambda2, 1e-9 * e.l_max);
    // With shared axes, the paper's formula and the frame change agree.
    const EllipseShape s = ellipse_shape(m1);
    const Metric same_axes = metric_from_radii(rng.log_uniform(0.1, 10), rng.log_uniform(0.1, 10), s.phi);
    ASSERT_LT(rel_err(transform(m1, same_axes), to_unit_frame(m1, same_axes)), 1e-9);
  }
}

TEST(MetricOperations, EveryResultIsSymmetricPositiveDefinite) {
  MetricSampler rng(16);
  const std::array<double, 3> w{0.2, 0.5, 0.3};
  for (int k = 0; k < kCases; ++k) {
    const std::array<Metric, 3> m{rng.metric(1e3), rng.metric(1e3), rng.metric(1e3)};
    for (const Metric& r : {sum(m[0], m[1]), intersect(m[0], m[1]), unite(m[0], m[1]),
                            to_unit_frame(m[0], m[1]), scale(m[0], 3.0), expand(m[0], 0.5),
                            rotate(m[0], 1.0), interpolate(m, w), interpolate_log_euclidean(m, w),
                            subtract(sum(m[0], m[1]), m[1])}) {
      ASSERT_TRUE(is_valid_metric(r)) << r;
      ASSERT_EQ(r(0, 1), r(1, 0));
    }
  }
}

TEST(MetricOperations, PaperTransformationIsPositiveDefiniteAtModerateAnisotropy) {
  // Def 4.11's P^{-T} D P^{-1} squares the conditioning of M1: the unit columns of P become nearly
  // parallel as M1 gets thin, so its condition number grows like cond(M1)^2 cond(Mk) and leaves
  // double precision at radius ratios near 1e3 (seen in this suite). Below 1e2 it is SPD.
  MetricSampler rng(21);
  for (int k = 0; k < kCases; ++k) {
    const Metric m1 = rng.metric(1e2), mk = rng.metric(1e2);
    const Metric r = transform(m1, mk);
    ASSERT_TRUE(is_valid_metric(r)) << r;
    ASSERT_EQ(r(0, 1), r(1, 0));
  }
}

TEST(MetricOperations, CirclesReduceToCircleArithmetic) {
  MetricSampler rng(17);
  auto radius = [](const Metric& m) {
    const EllipseShape e = ellipse_shape(m);
    EXPECT_NEAR(e.r1, e.r2, 1e-12 * e.r1) << "not a circle";
    return e.r1;
  };
  for (int k = 0; k < kCases; ++k) {
    const double a = rng.log_uniform(0.01, 100), b = rng.log_uniform(0.01, 100), c = rng.log_uniform(0.01, 100);
    const Metric ca = metric_isotropic(a), cb = metric_isotropic(b), cc = metric_isotropic(c);
    ASSERT_NEAR(radius(sum(ca, cb)), a + b, 1e-12 * (a + b));
    ASSERT_NEAR(radius(intersect(ca, cb)), std::min(a, b), 1e-12 * (a + b));
    ASSERT_NEAR(radius(unite(ca, cb)), std::max(a, b), 1e-12 * (a + b));
    if (a > b * (1 + 1e-6)) {
      ASSERT_NEAR(radius(subtract(ca, cb)), a - b, 1e-9 * a);
    }
    ASSERT_NEAR(radius(scale(ca, 2.5)), 2.5 * a, 1e-12 * a);
    ASSERT_NEAR(radius(expand(ca, 0.5 * a)), 1.5 * a, 1e-12 * a);
    ASSERT_NEAR(radius(rotate(ca, 0.7)), a, 1e-12 * a);
    ASSERT_NEAR(radius(transform(ca, cb)), b / a, 1e-12 * b / a);
    const std::array<Metric, 3> m{ca, cb, cc};
    const std::array<double, 3> w{0.2, 0.3, 0.5};
    ASSERT_NEAR(radius(interpolate(m, w)), 0.2 * a + 0.3 * b + 0.5 * c, 1e-12 * (a + b + c));
    const double geometric = std::pow(a, 0.2) * std::pow(b, 0.3) * std::pow(c, 0.5);
    ASSERT_NEAR(radius(interpolate_log_euclidean(m, w)), geometric, 1e-12 * geometric);
    const double l = edge_length(Vec2(0, 0), ca, Vec2(3, 4), cb);
    ASSERT_NEAR(l, 5.0 * (2.0 / 3.0) * (1 / (a * a) + 1 / (a * b) + 1 / (b * b)) / (1 / a + 1 / b), 1e-12 * l);
  }
}

// --- Section 4.3 --------------------------------------------------------------------------

TEST(Interpolation, ReproducesVertexMetrics) {  // Def 4.12 and log-Euclidean
  MetricSampler rng(18);
  for (int k = 0; k < kCases; ++k) {
    const std::array<Metric, 3> m{rng.metric(1e3), rng.metric(1e3), rng.metric(1e3)};
    for (int v = 0; v < 3; ++v) {
      std::array<double, 3> w{0, 0, 0};
      w[v] = 1.0;
      ASSERT_LT(rel_err(interpolate(m, w), m[v]), 1e-14);
      ASSERT_LT(rel_err(interpolate_log_euclidean(m, w), m[v]), 1e-12);
    }
  }
}

TEST(Interpolation, LogEuclideanIsSymmetricInTheVertices) {
  MetricSampler rng(19);
  for (int k = 0; k < 1000; ++k) {
    const std::array<Metric, 3> m{rng.metric(1e3), rng.metric(1e3), rng.metric(1e3)};
    const std::array<Metric, 3> p{m[2], m[0], m[1]};
    const std::array<double, 3> w{0.2, 0.3, 0.5}, wp{0.5, 0.2, 0.3};
    ASSERT_LT(rel_err(interpolate_log_euclidean(m, w), interpolate_log_euclidean(p, wp)), 1e-12);
  }
}

TEST(Interpolation, TwoVerticesInterpolateRadiiAlongReducedDirections) {
  // With two vertices, Def 4.12 is alpha1 (x) M1 (+) alpha2 (x) M2, whose radius along each reduced
  // direction e_i of (M1, M2) is alpha1 r1_i + alpha2 r2_i.
  MetricSampler rng(20);
  for (int k = 0; k < kCases; ++k) {
    const std::array<Metric, 2> m{rng.metric(1e3), rng.metric(1e3)};
    const double t = rng.uniform(0.0, 1.0);
    const Metric mt = interpolate(m, std::array<double, 2>{1 - t, t});
    const SimultaneousReduction r = simultaneous_reduction(m[0], m[1]);
    const double want1 = (1 - t) / std::sqrt(r.lambda1) + t / std::sqrt(r.mu1);
    ASSERT_NEAR(radius_along(mt, r.e1), want1, 1e-10 * want1);
  }
}

// Isotropic and equal metrics take a closed form (radii add): it must give the exact answer, and
// agree with the pairwise Def 4.7 sums that the general case computes (which round at cond(M) eps:
// up to 1.4e-11 here).
TEST(Interpolation, ProportionalMetricsMatchThePairwiseSums) {
  MetricSampler rng(21);
  for (int k = 0; k < kCases; ++k) {
    const double a = rng.uniform(0.0, 1.0), b = rng.uniform(0.0, 1.0 - a);
    const std::array<double, 3> w{a, b, 1.0 - a - b};
    const Metric any = rng.metric(1e3);
    const std::array<double, 3> h{rng.uniform(1e-3, 1.0), rng.uniform(1e-3, 1.0), rng.uniform(1e-3, 1.0)};
    const std::array<Metric, 3> iso{metric_isotropic(h[0]), metric_isotropic(h[1]), metric_isotropic(h[2])};
    const std::array<Metric, 3> same{any, any, any};
    const double hw = w[0] * h[0] + w[1] * h[1] + w[2] * h[2];
    const std::array<std::pair<std::array<Metric, 3>, Metric>, 2> cases{{{iso, metric_isotropic(hw)}, {same, any}}};
    for (const auto& [m, exact] : cases) {
      Metric ref;
      bool have = false;
      for (std::size_t i = 0; i < 3; ++i) {
        if (w[i] == 0.0) continue;
        const Metric term = m[i] / (w[i] * w[i]);
        ref = have ? sum(ref, term) : term;
        have = true;
      }
      ASSERT_LT(rel_err(interpolate(m, w), exact), 1e-14);
      ASSERT_LT(rel_err(interpolate(m, w), ref), 1e-10);
    }
  }
}

TEST(Interpolation, RejectsBadWeights) {
  const std::array<Metric, 2> m{Metric::Identity(), Metric::Identity()};
  EXPECT_THROW(interpolate(m, std::array<double, 2>{1.5, -0.5}), InvalidInput);
  EXPECT_THROW(interpolate(m, std::array<double, 2>{0.5, 0.6}), InvalidInput);
  EXPECT_THROW(interpolate(m, std::array<double, 1>{1.0}), InvalidInput);
  EXPECT_THROW(interpolate(std::span<const Metric>{}, std::span<const double>{}), InvalidInput);
  EXPECT_THROW(interpolate(m, std::array<double, 2>{std::nan(""), 1.0}), InvalidInput);
  // Log-Euclidean takes affine weights, so extrapolation is allowed.
  EXPECT_NO_THROW(interpolate_log_euclidean(m, std::array<double, 2>{1.5, -0.5}));
}

}  // namespace
}  // namespace bitemesh
