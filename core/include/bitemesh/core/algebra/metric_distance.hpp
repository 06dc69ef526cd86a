// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Section 4.4 of "Biting Ellipses to Generate Anisotropic Mesh": the polar function of an ellipse,
/// norms and distances between metrics, and the alpha-Lipschitz coefficient of a metric field.
///
/// Three distances are offered, as in the paper:
/// - the ellipse distance (Def 4.14), the mean gap between the two polar functions; a true
///   distance, computed by quadrature;
/// - the F-distance (Def 4.16), the Frobenius distance of M^{-1/2}; a true distance, closed form;
/// - the S-distance (Def 4.17), the gap between the two radii along the line of the centres;
///   cheap, but no triangle inequality. Theorem 5.1 is stated with it.
/// All three reduce to |r1 - r2| for two circles.

#include <array>
#include <cstddef>
#include <limits>
#include <span>

#include "bitemesh/core/algebra/metric.hpp"

namespace bitemesh {

/// Formula (10): the polar function f_M(theta), the distance from the centre of the ellipse of M to
/// its boundary in the direction theta: 1 / sqrt(u^T M u), u = (cos theta, sin theta). Equal to
/// ab / sqrt(a^2 sin^2(theta - phi) + b^2 cos^2(theta - phi)) for M = M(a, b, phi).
double polar(const Metric& m, double theta) noexcept;

/// The same radius for a direction given as a (non-zero) vector d: |d| / sqrt(d^T M d).
double polar(const Metric& m, const Vec2& d) noexcept;

/// Def 4.13, the norm: the mean radius (1/2pi) int_0^{2pi} f_M(theta) dtheta.
/// Evaluated in closed form: by Gauss's identity int_0^{pi/2} dt / sqrt(a^2 cos^2 t + b^2 sin^2 t)
/// = pi / (2 AGM(a, b)), the norm of the ellipse of radii a, b is a b / AGM(a, b), where AGM is the
/// arithmetic-geometric mean (quadratically convergent, exact to a few ulps). A circle's norm is its
/// radius. tests/core/algebra/metric_distance_test.cpp checks it against quadrature of (11).
double metric_norm(const Metric& m) noexcept;

/// Accuracy target of ellipse_distance: the returned value is within
/// rel_tol * (metric_norm(m1) + metric_norm(m2)) of the integral (12), or within the rounding floor
/// of the integrand, about 64 eps r1^2 / r2 summed over both ellipses, where that is larger (only for
/// anisotropy beyond about 1e3 at rel_tol = 1e-10). The work is bounded (at most 4000 Gauss-Kronrod
/// intervals, about 60000 evaluations; typically a few hundred).
struct QuadratureTolerance {
  double rel_tol = 1e-10;
};

/// Def 4.14, the ellipse distance (1/2pi) int_0^{2pi} |f_M1 - f_M2| dtheta.
/// The integrand is pi-periodic and has kinks where the ellipses cross; those (at most two per half
/// turn) are the roots of u^T (M1 - M2) u = 0, found in closed form. Between them the integrand is
/// smooth and is integrated by adaptive Gauss-Kronrod (7-15) to the tolerance given, which copes with
/// the narrow peak of f_M (width about r2/r1) of a very anisotropic ellipse.
double ellipse_distance(const Metric& m1, const Metric& m2, QuadratureTolerance tol = {}) noexcept;

/// Def 4.15, the F-norm: ( sum_ij mt_ij^2 / 2 )^{1/2} with mt = M^{-1/2}; equals
/// sqrt((r1^2 + r2^2) / 2).
double f_norm(const Metric& m) noexcept;

/// Def 4.16, the F-distance: ( sum_ij (mt_ij - nt_ij)^2 / 2 )^{1/2} with mt = M^{-1/2}, nt = N^{-1/2}.
double f_distance(const Metric& m, const Metric& n) noexcept;

/// Def 4.17, the S-distance of M(x) and M(y): |f(x) - f(y)| where f(x), f(y) are the radii of the two
/// ellipses along the line through the centres x and y (Figure 2). Returns 0 when x == y, where the
/// line is undefined.
double s_distance(const Metric& mx, const Vec2& x, const Metric& my, const Vec2& y) noexcept;

/// Which distance between metrics a Lipschitz estimate uses.
enum class MetricDistance {
  kEllipse,    ///< Def 4.14
  kFrobenius,  ///< Def 4.16
  kShimada,    ///< Def 4.17 (S-distance)
};

/// Result of lipschitz_coefficient.
struct LipschitzEstimate {
  /// max over the pairs of ||M(x) - M(y)|| / |x - y| (Def 4.18); 0 for no pairs; +inf if a pair
  /// has coincident points with different metrics.
  double alpha = 0.0;
  /// index into `pairs` of the pair that attains alpha; npos when there is none.
  std::size_t worst_pair = npos;
  static constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();
};

/// Def 4.18: estimates the Lipschitz coefficient alpha of a metric field sampled at points, over
/// the given point pairs (for instance the edges of a background mesh).
/// \param points   #P sample positions
/// \param metrics  #P metrics, metrics[i] = M(points[i])
/// \param pairs    #E pairs of indices into points
/// \param distance which distance of Section 4.4 measures ||M(x) - M(y)||
/// \throws InvalidInput if points and metrics differ in size or a pair index is out of range.
LipschitzEstimate lipschitz_coefficient(std::span<const Vec2> points, std::span<const Metric> metrics,
                                        std::span<const std::array<std::size_t, 2>> pairs,
                                        MetricDistance distance);

}  // namespace bitemesh
