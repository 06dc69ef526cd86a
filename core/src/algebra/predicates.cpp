// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/algebra/predicates.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace bitemesh {
namespace {

// --- error-free transformations ---------------------------------------------------------------
// Each returns the rounded result x and the exact error y, with x + y equal to the exact value.

struct Pair {
  double x, y;
};

inline Pair two_sum(double a, double b) noexcept {
  const double x = a + b;
  const double bv = x - a;
  const double av = x - bv;
  return {x, (a - av) + (b - bv)};
}

inline Pair two_product(double a, double b) noexcept {
  const double x = a * b;
  return {x, std::fma(a, b, -x)};
}

// --- expansions ---------------------------------------------------------------------------------
// An expansion is a sum of doubles, stored in increasing order of magnitude, nonoverlapping, with
// zeros removed (except that the empty sum is stored as one zero). Its sign is the sign of its last
// (largest) component. Capacity is fixed at compile time: no allocation.

template <std::size_t N>
struct Expansion {
  double c[N];
  std::size_t n = 0;

  double sign_component() const noexcept { return n == 0 ? 0.0 : c[n - 1]; }
  void push(double v) noexcept {
    if (v != 0.0) c[n++] = v;
  }
  void finish(double q) noexcept {
    if (q != 0.0 || n == 0) c[n++] = q;
  }
};

inline int sign_of(double v) noexcept { return (v > 0.0) - (v < 0.0); }

// h = e + f (Shewchuk's fast expansion sum with zero elimination): merge the components by
// magnitude, then accumulate them with two_sum; the errors are the output components. `scratch`
// holds en + fn doubles and h at least en + fn. Returns the length of h.
std::size_t sum_into(const double* e, std::size_t en, const double* f, std::size_t fn, double* scratch,
                     double* h) noexcept {
  std::size_t i = 0, j = 0, k = 0;
  while (i < en && j < fn) scratch[k++] = std::abs(e[i]) < std::abs(f[j]) ? e[i++] : f[j++];
  while (i < en) scratch[k++] = e[i++];
  while (j < fn) scratch[k++] = f[j++];
  std::size_t hn = 0;
  double q = k > 0 ? scratch[0] : 0.0;
  for (std::size_t m = 1; m < k; ++m) {
    const Pair s = two_sum(q, scratch[m]);
    if (s.y != 0.0) h[hn++] = s.y;
    q = s.x;
  }
  if (q != 0.0 || hn == 0) h[hn++] = q;
  return hn;
}

template <std::size_t N, std::size_t A, std::size_t B>
void expansion_sum(const Expansion<A>& e, const Expansion<B>& f, Expansion<N>& h) noexcept {
  static_assert(N >= A + B, "expansion_sum: output too small");
  double scratch[A + B];
  h.n = sum_into(e.c, e.n, f.c, f.n, scratch, h.c);
}

// h = e * b (Shewchuk's scale expansion with zero elimination).
template <std::size_t N, std::size_t A>
void scale_expansion(const Expansion<A>& e, double b, Expansion<N>& h) noexcept {
  static_assert(N >= 2 * A, "scale_expansion: output too small");
  h.n = 0;
  if (e.n == 0 || b == 0.0) {
    h.finish(0.0);
    return;
  }
  Pair p = two_product(e.c[0], b);
  h.push(p.y);
  double q = p.x;
  for (std::size_t i = 1; i < e.n; ++i) {
    const Pair t = two_product(e.c[i], b);
    const Pair s = two_sum(q, t.y);
    h.push(s.y);
    const Pair u = two_sum(t.x, s.x);  // |t.x| >= |s.x|: a fast two-sum would do
    h.push(u.y);
    q = u.x;
  }
  h.finish(q);
}

// h = e * f, as the sum over the components of f of e scaled by each. After j terms h holds at
// most 2 A j components, so N = 2 A B always suffices.
template <std::size_t N, std::size_t A, std::size_t B>
void expansion_product(const Expansion<A>& e, const Expansion<B>& f, Expansion<N>& h) noexcept {
  static_assert(N >= 2 * A * B, "expansion_product: output too small");
  h.n = 0;
  h.finish(0.0);
  double acc[N], scratch[N];
  for (std::size_t j = 0; j < f.n; ++j) {
    Expansion<2 * A> t;
    scale_expansion(e, f.c[j], t);
    const std::size_t n = sum_into(h.c, h.n, t.c, t.n, scratch, acc);
    std::copy(acc, acc + n, h.c);
    h.n = n;
  }
}

template <std::size_t A>
Expansion<A> negated(Expansion<A> e) noexcept {
  for (std::size_t i = 0; i < e.n; ++i) e.c[i] = -e.c[i];
  return e;
}

Expansion<2> from_pair(Pair p) noexcept {
  Expansion<2> e;
  e.push(p.y);
  e.finish(p.x);
  return e;
}

Expansion<2> exact_diff(double a, double b) noexcept { return from_pair(two_sum(a, -b)); }

// p*q - r*s for 2-component expansions, exactly.
Expansion<16> cross(const Expansion<2>& p, const Expansion<2>& q, const Expansion<2>& r,
                    const Expansion<2>& s) noexcept {
  Expansion<8> pq, rs;
  expansion_product(p, q, pq);
  expansion_product(r, s, rs);
  Expansion<16> out;
  expansion_sum(pq, negated(rs), out);
  return out;
}

// --- exact stages -------------------------------------------------------------------------------

int orient2d_exact_impl(const Vec2& a, const Vec2& b, const Vec2& c) noexcept {
  // det = (ax by - ay bx) + (bx cy - by cx) + (cx ay - cy ax), from exact products of the inputs.
  auto minor = [](const Vec2& p, const Vec2& q) {
    Expansion<4> m;
    expansion_sum(from_pair(two_product(p.x(), q.y())), negated(from_pair(two_product(p.y(), q.x()))), m);
    return m;
  };
  Expansion<8> ab_bc;
  expansion_sum(minor(a, b), minor(b, c), ab_bc);
  Expansion<12> det;
  expansion_sum(ab_bc, minor(c, a), det);
  return sign_of(det.sign_component());
}

int incircle_exact_impl(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) noexcept {
  const Expansion<2> adx = exact_diff(a.x(), d.x()), ady = exact_diff(a.y(), d.y());
  const Expansion<2> bdx = exact_diff(b.x(), d.x()), bdy = exact_diff(b.y(), d.y());
  const Expansion<2> cdx = exact_diff(c.x(), d.x()), cdy = exact_diff(c.y(), d.y());
  auto lift = [](const Expansion<2>& x, const Expansion<2>& y) {
    Expansion<8> xx, yy;
    expansion_product(x, x, xx);
    expansion_product(y, y, yy);
    Expansion<16> out;
    expansion_sum(xx, yy, out);
    return out;
  };
  auto term = [](const Expansion<16>& l, const Expansion<16>& m) {
    Expansion<512> out;
    expansion_product(l, m, out);
    return out;
  };
  const Expansion<512> ta = term(lift(adx, ady), cross(bdx, cdy, bdy, cdx));
  const Expansion<512> tb = term(lift(bdx, bdy), cross(cdx, ady, cdy, adx));
  const Expansion<512> tc = term(lift(cdx, cdy), cross(adx, bdy, ady, bdx));
  Expansion<1024> tab;
  expansion_sum(ta, tb, tab);
  Expansion<1536> det;
  expansion_sum(tab, tc, det);
  return sign_of(det.sign_component());
}

}  // namespace

int orient2d_exact(const Vec2& a, const Vec2& b, const Vec2& c) noexcept { return orient2d_exact_impl(a, b, c); }

int incircle_exact(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) noexcept {
  return incircle_exact_impl(a, b, c, d);
}

}  // namespace bitemesh
