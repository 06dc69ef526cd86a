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
/// tests/core/predicates_test.cpp compares every sign with Boost.Multiprecision cpp_rational on
/// random, nearly collinear, nearly cocircular and grid-snapped inputs.

#include <cstdint>

#include "bitemesh/core/metric.hpp"  // Vec2

namespace bitemesh {

/// How often the floating-point filter decided and how often the exact stage had to run. Owned by
/// the caller (one per thread), never global.
struct PredicateCounters {
  std::uint64_t orient_calls = 0;
  std::uint64_t orient_exact = 0;    ///< orient2d calls that fell back to exact arithmetic
  std::uint64_t incircle_calls = 0;
  std::uint64_t incircle_exact = 0;  ///< incircle calls that fell back to exact arithmetic
};

/// Sign of det [bx-ax, cx-ax; by-ay, cy-ay]: +1 if a, b, c turn counter-clockwise, -1 if clockwise,
/// 0 if they are collinear. Exact.
/// \param counters  if not null, counts the call and whether it needed the exact stage
int orient2d(const Vec2& a, const Vec2& b, const Vec2& c, PredicateCounters* counters = nullptr) noexcept;

/// Sign of the in-circle determinant: +1 if d lies strictly inside the circle through a, b, c when
/// a, b, c are counter-clockwise (outside if they are clockwise), -1 on the other side, 0 if the four
/// points are cocircular (or a, b, c collinear and d on their line). Exact.
int incircle(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d,
             PredicateCounters* counters = nullptr) noexcept;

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
