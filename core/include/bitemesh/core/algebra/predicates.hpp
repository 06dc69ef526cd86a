// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Robust geometric predicates: orient2d and incircle, decided exactly.
///
/// Each predicate evaluates its determinant in floating point first and returns that sign when it
/// exceeds a forward error bound (Shewchuk's "A" bounds, which cover the whole computation from the
/// input coordinates). Otherwise it recomputes the determinant exactly with floating-point expansion
/// arithmetic (error-free two_sum / two_product, zero-eliminating expansion sums and scalings; see
/// J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and Fast Robust Geometric
/// Predicates", 1997). The exact stage allocates nothing: its expansions live on the stack.
///
/// Limits: exactness assumes that no product of coordinates overflows or underflows, which holds for
/// coordinates of magnitude between about 1e-70 and 1e70 (or exactly zero). Inputs must be finite.
///
/// tests/core/algebra/predicates_test.cpp compares every sign with Boost.Multiprecision cpp_rational on
/// random, nearly collinear, nearly cocircular and grid-snapped inputs.

#include <cmath>
#include <cstdint>

#include "bitemesh/core/algebra/metric.hpp"  // Vec2

namespace bitemesh {

/// How often the floating-point filter decided and how often the exact stage had to run. Owned by
/// the caller (one per thread), never global.
struct PredicateCounters {
  std::uint64_t orient_calls = 0;
  std::uint64_t orient_exact = 0;    ///< orient2d calls that fell back to exact arithmetic
  std::uint64_t incircle_calls = 0;
  std::uint64_t incircle_exact = 0;  ///< incircle calls that fell back to exact arithmetic
};

/// The exact stages, out of line: called when the floating-point filter cannot decide.
int orient2d_exact(const Vec2& a, const Vec2& b, const Vec2& c) noexcept;
int incircle_exact(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) noexcept;

namespace predicates_detail {
// Shewchuk's error bounds for the floating-point evaluation (epsilon = 2^-53).
inline constexpr double kEps = 0x1p-53;
inline constexpr double kOrientBound = (3.0 + 16.0 * kEps) * kEps;
inline constexpr double kInCircleBound = (10.0 + 96.0 * kEps) * kEps;
inline int sign_of(double v) noexcept { return (v > 0.0) - (v < 0.0); }
}  // namespace predicates_detail

/// Sign of det [bx-ax, cx-ax; by-ay, cy-ay]: +1 if a, b, c turn counter-clockwise, -1 if clockwise,
/// 0 if they are collinear. Exact. The filter is inline (it decides almost every call); the exact
/// stage is a function call.
/// \param counters  if not null, counts the call and whether it needed the exact stage
inline int orient2d(const Vec2& a, const Vec2& b, const Vec2& c, PredicateCounters* counters = nullptr) noexcept {
  using namespace predicates_detail;
  if (counters) ++counters->orient_calls;
  const double left = (a.x() - c.x()) * (b.y() - c.y());
  const double right = (a.y() - c.y()) * (b.x() - c.x());
  const double det = left - right;
  const double bound = kOrientBound * (std::abs(left) + std::abs(right));
  if (det > bound || -det > bound) return sign_of(det);
  if (counters) ++counters->orient_exact;
  return orient2d_exact(a, b, c);
}

/// Sign of the in-circle determinant: +1 if d lies strictly inside the circle through a, b, c when
/// a, b, c are counter-clockwise (outside if they are clockwise), -1 on the other side, 0 if the four
/// points are cocircular (or a, b, c collinear and d on their line). Exact; inline filter.
inline int incircle(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d,
                    PredicateCounters* counters = nullptr) noexcept {
  using namespace predicates_detail;
  if (counters) ++counters->incircle_calls;
  const double adx = a.x() - d.x(), ady = a.y() - d.y();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double alift = adx * adx + ady * ady;
  const double blift = bdx * bdx + bdy * bdy;
  const double clift = cdx * cdx + cdy * cdy;
  const double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * alift +
                           (std::abs(cdxady) + std::abs(adxcdy)) * blift +
                           (std::abs(adxbdy) + std::abs(bdxady)) * clift;
  const double bound = kInCircleBound * permanent;
  if (det > bound || -det > bound) return sign_of(det);
  if (counters) ++counters->incircle_exact;
  return incircle_exact(a, b, c, d);
}

/// The predicate policy that the triangulator takes (as CGAL's traits do): exact orientation and
/// in-circle, optionally counting the calls into counters owned by the caller.
struct ExactPredicates {
  PredicateCounters* counters = nullptr;

  int orient(const Vec2& a, const Vec2& b, const Vec2& c) const noexcept {
    return orient2d(a, b, c, counters);
  }
  int in_circle(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) const noexcept {
    return incircle(a, b, c, d, counters);
  }
};

}  // namespace bitemesh
