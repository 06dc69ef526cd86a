// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Geometry of one biting ellipse c_b (x) M(x) (Section 5.2) and of pairs of them: containment, the
/// boundary parametrised by angle, and the intersections of two ellipses and of an ellipse with a
/// segment (the first pieces of issue 4).
///
/// An ellipse is { p : (p - c)^T A (p - c) <= 1 } for an SPD matrix A. For the biting ellipse of a
/// point x, A = M(x) / c_b^2 (Def 4.4: scaling the radii by c_b).
///
/// The boundary is parametrised by the angle t of the unit circle it comes from:
/// p(t) = c + A^{-1/2} (cos t, sin t). Arcs of the front are intervals of the pseudo-angle of
/// (cos t, sin t) (pseudo_angle below), which orders the boundary as t does without trigonometry.
///
/// Intersections of ellipses E1 and E2 are found in the frame where E1 is the unit circle. There
/// the condition on the angle t of E1 is g(t) = (u(t) - c')^T N (u(t) - c') - 1 = 0, a trigonometric
/// polynomial of degree 2 with at most 4 roots and at most 4 extrema. We locate the extrema (roots
/// of g', bracketed on a fine grid and refined by bisection), so that g is monotone between
/// consecutive ones and each piece holds at most one root, found by bisection: no quartic solver,
/// no missed root unless two extrema of g are closer than the grid (a near-triple root). A tangency
/// is an extremum where |g| is below the rounding level; it is reported once, flagged tangent.
/// Every root is bracketed within one grid step before it is refined, and the refinement turns
/// (cos t, sin t) by Taylor series from the bracket's end: the solver calls no sin or cos.

#include <array>
#include <cmath>
#include <cstddef>

#include "bitemesh/core/algebra/metric.hpp"

namespace bitemesh {

/// t modulo 2 pi, in [0, 2 pi): the angles of ellipse boundaries. Exact: t in [0, 4 pi) takes no
/// division (t - 2 pi is exact there, by Sterbenz's lemma, and it is what fmod returns), other
/// values go through fmod.
inline double wrap_angle(double t) {
  constexpr double kTwoPi = 2.0 * M_PI;
  if (t >= 0.0 && t < kTwoPi) return t;
  if (t >= kTwoPi && t < 2.0 * kTwoPi) return t - kTwoPi;
  t = std::fmod(t, kTwoPi);
  return t < 0.0 ? t + kTwoPi : t;
}

/// The pseudo-angle of direction u != 0, in [0, 4): the diamond angle, a quarter turn per unit
/// (0 along +x, 1 along +y, 2 along -x, 3 along -y), strictly increasing with the true angle in
/// [0, 2 pi) and within a factor 2 of it in slope (1 on the axes, 1/2 on the diagonals). It orders
/// and cuts arcs as angles do, with one division instead of atan2: the biter's arcs are intervals
/// of it (callgrind, 10^5 points on a constant metric: atan2 and sincos were 23 % of bite()).
inline double pseudo_angle(const Vec2& u) noexcept {
  const double x = u.x(), y = u.y();
  if (y >= 0.0) return x > 0.0 ? y / (x + y) : 1.0 - x / (y - x);
  return x < 0.0 ? 2.0 + y / (x + y) : 3.0 + x / (x - y);
}

/// The unit vector of pseudo-angle p in [0, 8) (values past 4 wrap once): pseudo_angle's inverse.
inline Vec2 pseudo_angle_direction(double p) noexcept {
  if (p >= 4.0) p -= 4.0;  // exact on [4, 8) (Sterbenz)
  Vec2 d;
  if (p < 1.0) {
    d = {1.0 - p, p};
  } else if (p < 2.0) {
    d = {1.0 - p, 2.0 - p};
  } else if (p < 3.0) {
    d = {p - 3.0, 2.0 - p};
  } else {
    d = {p - 3.0, p - 4.0};
  }
  return d / std::sqrt(d.x() * d.x() + d.y() * d.y());
}

/// p modulo 4, in [0, 4), for pseudo-angles: exact on [0, 8).
inline double wrap_pseudo_angle(double p) noexcept {
  if (p >= 0.0 && p < 4.0) return p;
  if (p >= 4.0 && p < 8.0) return p - 4.0;
  p = std::fmod(p, 4.0);
  return p < 0.0 ? p + 4.0 : p;
}

struct Ellipse {
  Vec2 centre{0.0, 0.0};
  Metric a = Metric::Identity();  ///< SPD: the ellipse is (p - c)^T a (p - c) <= 1
};

/// The biting ellipse c_b (x) M at centre x: a = M / c_b^2. \pre c_b > 0.
inline Ellipse biting_ellipse(const Vec2& x, const Metric& m, double c_b) { return {x, m / (c_b * c_b)}; }

/// Half the width and height of the bounding box of the ellipse scale (x) m, i.e. of
/// { p : p^T (m / scale^2) p <= 1 }: scale times the root of the diagonal of m^{-1}.
inline Vec2 ellipse_half_extents(const Metric& m, double scale = 1.0) noexcept {
  const double det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  return {scale * std::sqrt(m(1, 1) / det), scale * std::sqrt(m(0, 0) / det)};
}

/// (p - c)^T a (p - c): < 1 inside, 1 on the boundary, > 1 outside.
inline double ellipse_level(const Ellipse& e, const Vec2& p) noexcept {
  const Vec2 d = p - e.centre;
  return d.dot(e.a * d);
}

/// Is p in the closed ellipse? (Floating point; the biter treats the boundary with a tolerance.)
inline bool ellipse_contains(const Ellipse& e, const Vec2& p) noexcept { return ellipse_level(e, p) <= 1.0; }

/// The boundary point of angle t: c + a^{-1/2} (cos t, sin t).
Vec2 ellipse_point(const Ellipse& e, double t) noexcept;

/// The angle of the boundary point nearest to p in the unit-circle frame: atan2 of a^{1/2} (p - c),
/// in (-pi, pi]. Inverse of ellipse_point on the boundary.
double ellipse_angle(const Ellipse& e, const Vec2& p) noexcept;

/// Intersections of two ellipse boundaries.
struct EllipseIntersection {
  std::size_t count = 0;                 ///< 0 to 4 distinct points
  std::array<Vec2, 4> points{};          ///< the points, by increasing angle on the first ellipse
  /// Where they are on the first ellipse's unit circle: points[i] = c1 + a1^{-1/2} frame[i], frame[i]
  /// a unit vector (its angle is the t of ellipse_point; pseudo_angle orders them the same way).
  std::array<Vec2, 4> frame{};
  std::array<bool, 4> tangent{};         ///< a double root: the boundaries touch there
  bool coincident = false;               ///< the two ellipses are the same (to rounding): no finite answer
};

/// All intersection points of the boundaries of e1 and e2.
EllipseIntersection intersect_ellipses(const Ellipse& e1, const Ellipse& e2) noexcept;
/// The same with w1 = e1.a^{-1/2} already known (the biter keeps it per ellipse). When the two
/// matrices are proportional (a constant or isotropic metric) the answer is in closed form.
EllipseIntersection intersect_ellipses(const Ellipse& e1, const Metric& w1, const Ellipse& e2) noexcept;

/// Intersections of the boundary of e with the closed segment pq: 0, 1 or 2 points, as parameters
/// s in [0, 1] along p + s (q - p), increasing. A tangent segment gives one point.
struct SegmentIntersection {
  std::size_t count = 0;
  std::array<double, 2> s{};
};
SegmentIntersection intersect_ellipse_segment(const Ellipse& e, const Vec2& p, const Vec2& q) noexcept;

}  // namespace bitemesh
