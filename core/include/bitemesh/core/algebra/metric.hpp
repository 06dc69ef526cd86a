// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The metric algebra of Section 4 of "Biting Ellipses to Generate Anisotropic Mesh"
/// (Sections 4.1-4.3; the norms and distances of Section 4.4 are in metric_distance.hpp).
///
/// A metric is a 2x2 symmetric positive definite matrix M. Its tensor ellipse is
/// { v : v^T M v <= 1 }: the wanted edge length in every direction. Following the paper,
/// M(r1, r2, phi) = R(phi)^T diag(1/r1^2, 1/r2^2) R(phi) with R(t) = [cos t, sin t; -sin t, cos t],
/// so the radius r1 lies along the direction (cos phi, sin phi).
///
/// Every function here is pure, allocation-free and safe to call from many threads. Unless a
/// function says otherwise, its metric arguments must be valid (see validate_metric); the
/// functions do not re-check that on the hot path, and always return exactly symmetric matrices.
///
/// The binary operations (Defs 4.7-4.11) all go through the simultaneous reduction of Lemma 4.1.
/// We compute it in the M1-orthonormal frame, M1^{-1/2} M2 M1^{-1/2} = Q diag(d) Q^T, which is
/// symmetric and so well conditioned even when M1^{-1} M2 is far from normal; the paper's
/// P^{-T} diag(gamma) P^{-1} is then M1^{1/2} Q diag(gamma_i / lambda_i) Q^T M1^{1/2}, with no
/// inversion of the (possibly nearly singular) matrix P of oblique eigenvectors.
///
/// Accuracy: a metric's matrix entries fix its smaller eigenvalue only to about eps * cond(M)
/// relative (cond = l_max / l_min = (r1 / r2)^2), and the binary operations are accurate to about
/// eps * cond(M1) * cond(M2) relative (measured by tests/core/algebra/metric_test.cpp: at most 2.3 times
/// that). At the anisotropy 1e3 of strong boundary layers, that is 1e-6 relative at worst.

#include <Eigen/Core>

#include <cmath>
#include <span>

#include "bitemesh/core/error.hpp"

namespace bitemesh {

using Vec2 = Eigen::Vector2d;
/// A metric: 2x2 symmetric positive definite. Kept as a plain Eigen matrix so that flat arrays of
/// metrics (`v2m`) and Eigen expressions need no conversion.
using Metric = Eigen::Matrix2d;

/// Largest accepted ratio of the eigenvalues of a metric (radius ratio 1e7). Beyond it, the smaller
/// eigenvalue is lost in the rounding of the larger one and no operation below is meaningful.
inline constexpr double kMaxMetricConditionNumber = 1e14;

/// Range of the eigenvalues of an accepted metric (radii 1e-75 to 1e75): within it, a determinant
/// and an inverse are normal doubles. Beyond it, det M underflows to 0 or overflows (the .sol
/// fuzzer found h = 5e112, whose I / h^2 has det 1e-451).
inline constexpr double kMinMetricEigenvalue = 1e-150;
inline constexpr double kMaxMetricEigenvalue = 1e150;

/// The ellipse of a metric: radii and orientation. r1 >= r2 > 0 and phi, the direction of the
/// r1 axis, lies in (-pi/2, pi/2].
struct EllipseShape {
  double r1 = 1.0;   ///< major radius
  double r2 = 1.0;   ///< minor radius
  double phi = 0.0;  ///< angle of the major axis with the x axis, radians
};

/// Eigen-decomposition of a symmetric 2x2 matrix: M = l_max v v^T + l_min w w^T, w = perp(v).
struct SymEigen {
  double l_min = 1.0;     ///< smaller eigenvalue (the major radius is 1/sqrt(l_min))
  double l_max = 1.0;     ///< larger eigenvalue
  Vec2 v_max{1.0, 0.0};   ///< unit eigenvector of l_max, with v_max.x() > 0 or v_max = (0, 1)
};

/// Simultaneous reduction of two metrics (Lemma 4.1, after [10]).
/// e1, e2 are unit (Euclidean) eigenvectors of M1^{-1} M2; they satisfy e1^T M1 e2 = e1^T M2 e2 = 0,
/// and lambda_i = e_i^T M1 e_i, mu_i = e_i^T M2 e_i. 1/sqrt(lambda_i) and 1/sqrt(mu_i) are the radii of
/// the two ellipses along e_i. Ordered so that mu_1/lambda_1 >= mu_2/lambda_2.
struct SimultaneousReduction {
  Vec2 e1{1.0, 0.0};
  Vec2 e2{0.0, 1.0};
  double lambda1 = 1.0, lambda2 = 1.0;  ///< e_i^T M1 e_i
  double mu1 = 1.0, mu2 = 1.0;          ///< e_i^T M2 e_i
};

// ---------------------------------------------------------------------------------------------
// Construction, decomposition, validity

/// M(r1, r2, phi) of Section 3.2: radius r1 along (cos phi, sin phi), r2 across it.
/// \throws InvalidMetric if a radius is not finite and positive or phi is not finite.
Metric metric_from_radii(double r1, double r2, double phi);

/// The isotropic metric of edge length h: I / h^2. \throws InvalidMetric unless h is finite, > 0.
Metric metric_isotropic(double h);

/// A metric from its three independent entries (MMG's order m11 m12 m22), validated.
/// \throws InvalidMetric naming `where` if the result is not a valid metric.
Metric metric_from_components(double m11, double m12, double m22, const InputLocation& where = {});

/// Checks that M is a usable metric: finite entries, symmetric (to 1e-12 relative), positive
/// definite, eigenvalue ratio at most kMaxMetricConditionNumber, and eigenvalues in
/// [kMinMetricEigenvalue, kMaxMetricEigenvalue].
/// \throws InvalidMetric whose reason says which property failed and the offending values, and
///         whose location is `where`.
void validate_metric(const Metric& m, const InputLocation& where = {});

/// Non-throwing form of validate_metric, for loops that count or skip bad values.
bool is_valid_metric(const Metric& m) noexcept;

/// Closed-form eigen-decomposition of the symmetric part of m (no trigonometry, no iteration).
SymEigen sym_eigen(const Metric& m) noexcept;

/// Rebuilds l_max v v^T + l_min perp(v) perp(v)^T.
Metric from_sym_eigen(const SymEigen& e) noexcept;

/// Radii and orientation of the ellipse of a valid metric: the inverse of metric_from_radii
/// (up to phi modulo pi, and swapping r1 and r2 so that r1 >= r2).
EllipseShape ellipse_shape(const Metric& m) noexcept;

/// M^{1/2}, M^{-1/2} (the paper's M-tilde: its eigenvalues are the radii), log M and exp S for a
/// symmetric S (the roots in closed form, the others by the eigen-decomposition).
Metric metric_sqrt(const Metric& m) noexcept;
Metric metric_inv_sqrt(const Metric& m) noexcept;
Metric metric_log(const Metric& m) noexcept;
Metric metric_exp(const Metric& s) noexcept;

/// Clamps the radii of a metric into [hmin, hmax], then reduces the major radius to at most
/// max_anisotropy times the minor one. Reducing (not enlarging) keeps the accuracy that the small
/// radius asks for, at the cost of more points. Keeps the axes.
/// \pre 0 <= hmin <= hmax (hmax may be +inf), max_anisotropy >= 1.
Metric clamp_radii(const Metric& m, double hmin, double hmax, double max_anisotropy) noexcept;

// ---------------------------------------------------------------------------------------------
// Section 4.1: basic operations

/// Def 4.4, scaling: beta (x) M, the ellipse with both radii multiplied by beta.
/// The paper writes (m_ij / sqrt(beta)); that is a typo: radii scale as M^{-1/2}, so scaling the
/// radii by beta divides M by beta^2, which is what we do.
/// \throws InvalidInput unless beta is finite and > 0.
Metric scale(const Metric& m, double beta);

/// Def 4.5, expanding: M (+) c = M(r1 + c, r2 + c, phi); c < 0 shrinks.
/// Equal to summation with the circle of radius c (the paper's note after Def 4.7) when c > 0.
/// \throws UndefinedOperation if r2 + c <= 0 (the ellipse would vanish).
Metric expand(const Metric& m, double c);

/// Def 4.6, rotation: M^theta = R(theta)^T M R(theta) = M(r1, r2, phi + theta), counter-clockwise.
Metric rotate(const Metric& m, double theta) noexcept;

// ---------------------------------------------------------------------------------------------
// Section 4.2: simultaneous reduction and the operations built on it

/// Lemma 4.1: simultaneous reduction of M1 and M2. See SimultaneousReduction.
/// When M2 is a multiple of M1 every direction is an eigenvector; we return M1's own axes.
SimultaneousReduction simultaneous_reduction(const Metric& m1, const Metric& m2) noexcept;

/// Def 4.7, summation M1 (+) M2: in each reduced direction, the radius is the sum of the radii.
/// gamma_i = 1 / (1/sqrt(lambda_i) + 1/sqrt(mu_i))^2.
Metric sum(const Metric& m1, const Metric& m2) noexcept;

/// Def 4.8, subtraction M1 (-) M2: in each reduced direction, the radius of M1 minus that of M2.
/// \throws UndefinedOperation unless the ellipse of M1 is strictly larger than that of M2 in both
///         reduced directions (lambda_i < mu_i), where the paper's formula would otherwise give a
///         wrong matrix (the absolute value of a negative radius) or an infinite one.
Metric subtract(const Metric& m1, const Metric& m2);

/// Def 4.9, intersection M1 n M2 (after [10]): max(lambda_i, mu_i) in each reduced direction. The
/// ellipse lies inside both (Lemma 4.2). Not associative.
Metric intersect(const Metric& m1, const Metric& m2) noexcept;

/// Def 4.10, union M1 u M2: min(lambda_i, mu_i) in each reduced direction. The ellipse contains both
/// (Lemma 4.2). Not associative.
Metric unite(const Metric& m1, const Metric& m2) noexcept;

/// Def 4.11, transformation Phi_{M1}(Mk) = P^{-T} diag(mu_i / lambda_i) P^{-1}, with the unit
/// eigenvectors of SimultaneousReduction as P. Phi_{M1}(M1) = I. Note that the paper's matrix
/// depends on how P is normalised; when M1 and Mk share their axes it equals to_unit_frame.
Metric transform(const Metric& m1, const Metric& mk) noexcept;

/// The frame change behind Def 4.11 without its normalisation dependence: Mk expressed in the
/// coordinates where M1 is the unit circle, M1^{-1/2} Mk M1^{-1/2}. Its eigenvalues are exactly the
/// ratios mu_i / lambda_i.
Metric to_unit_frame(const Metric& m1, const Metric& mk) noexcept;

// ---------------------------------------------------------------------------------------------
// Section 4.3: interpolation

/// Def 4.12, interpolation: (+)_i (alpha_i (x) M_i), the summation (Def 4.7) of the scaled vertex
/// metrics, applied left to right (summation is not associative for more than two anisotropic
/// terms, so the order of the vertices matters slightly). Zero weights are skipped: 0 (x) M has zero
/// radii and is the neutral element of the summation.
///
/// When to prefer it: it interpolates radii (lengths) linearly along the reduced directions, so an
/// isotropic size field h that is linear on an element is reproduced exactly; it is what the paper
/// uses. Prefer interpolate_log_euclidean when the vertex metrics differ by orders of magnitude or in
/// orientation: that one is symmetric in the vertices, and it interpolates log-lengths, so it does
/// not let one large ellipse dominate its neighbourhood.
///
/// \param metrics  the n vertex metrics, n >= 1
/// \param weights  n barycentric weights, each >= 0, summing to 1 (to 1e-9)
/// \throws InvalidInput if the sizes differ, n == 0, a weight is negative or not finite, or the
///         weights do not sum to 1.
Metric interpolate(std::span<const Metric> metrics, std::span<const double> weights);

/// Log-Euclidean interpolation exp(sum_i alpha_i log M_i) (Arsigny et al.), the documented
/// alternative to Def 4.12. The weights may be any affine weights (summing to 1).
/// \throws InvalidInput as interpolate, except that negative weights are allowed.
Metric interpolate_log_euclidean(std::span<const Metric> metrics, std::span<const double> weights);

// ---------------------------------------------------------------------------------------------
// Section 4.1: lengths, angles, areas in a metric

/// sqrt(v^T M v): the length of v in the (constant) metric M.
inline double metric_length(const Metric& m, const Vec2& v) noexcept {
  return std::sqrt(v.dot(m * v));
}

/// Def 4.1, formula (1): length of the segment x0 x1 under the metric interpolated linearly between
/// M0 = M(x0) and M1 = M(x1): (2/3)(l0^2 + l0 l1 + l1^2)/(l0 + l1), l_i = sqrt(d^T M_i d),
/// d = x1 - x0. Exact for that linear interpolation of the matrices. Returns 0 when x0 == x1.
inline double edge_length(const Vec2& x0, const Metric& m0, const Vec2& x1, const Metric& m1) noexcept {
  const Vec2 d = x1 - x0;
  const double l0 = metric_length(m0, d);
  const double l1 = metric_length(m1, d);
  const double s = l0 + l1;
  if (s == 0.0) return 0.0;
  return (2.0 / 3.0) * (l0 * l0 + l0 * l1 + l1 * l1) / s;
}

/// Def 4.2, formula (2): the angle at r between r->p and r->q measured in M(r), in [0, pi].
/// Computed as atan2(sqrt(det M) |u x v|, u^T M v), which equals the paper's arccos form but keeps
/// full accuracy near 0 and pi. Returns 0 if p or q coincides with r.
double metric_angle(const Vec2& r, const Vec2& p, const Vec2& q, const Metric& m_r) noexcept;
/// The pair {y, x} whose atan2 is metric_angle(): y = sqrt(det M) |u x v| >= 0, x = u^T M v
/// ({0, 1} if p or q coincides with r). For comparing angles without computing them.
std::array<double, 2> metric_angle_coordinates(const Vec2& r, const Vec2& p, const Vec2& q, const Metric& m_r) noexcept;

/// Def 4.3, formula (3): signed area of the triangle pqr in the metric M_avg = (Mp + Mq + Mr)/3:
/// (1/2) sqrt(det M_avg) (p - r) x (q - r). Positive for a counter-clockwise triangle.
double metric_triangle_area(const Vec2& p, const Vec2& q, const Vec2& r, const Metric& mp,
                            const Metric& mq, const Metric& mr) noexcept;

/// det(M) computed without cancellation beyond one rounding (Kahan's difference of products).
double metric_det(const Metric& m) noexcept;

}  // namespace bitemesh
