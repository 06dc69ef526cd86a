// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/algebra/ellipse.hpp"

#include <algorithm>
#include <bit>
#include <array>
#include <utility>
#include <cmath>
#include <cstdint>
#include <limits>

namespace bitemesh {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr int kGrid = 64;  // samples of g' per turn: g' has at most 4 roots

// g(t) = a0 + a1 cos t + b1 sin t + a2 cos 2t + b2 sin 2t, with its first two derivatives, from
// (cos t, sin t) (cos 2t and sin 2t by the double-angle formulas).
struct TrigPoly {
  double a0, a1, b1, a2, b2;
  struct Eval {
    double g, d1, d2;
  };
  Eval eval(double c, double s) const {
    const double c2 = c * c - s * s, s2 = 2.0 * c * s;
    return {a0 + a1 * c + b1 * s + a2 * c2 + b2 * s2, -a1 * s + b1 * c - 2 * a2 * s2 + 2 * b2 * c2,
            -a1 * c - b1 * s - 4 * a2 * c2 - 4 * b2 * s2};
  }
};

// The sample angles of the grid, computed once (immutable data, not state).
const std::array<std::array<double, 2>, 64 + 1>& grid() {
  static const auto table = [] {
    std::array<std::array<double, 2>, 64 + 1> t{};
    for (int i = 0; i < 32; ++i) {
      t[i] = {std::cos(2.0 * M_PI * i / 64), std::sin(2.0 * M_PI * i / 64)};
      t[i + 32] = {-t[i][0], -t[i][1]};  // exactly opposite: the scan below uses g's symmetry
    }
    t[64] = t[0];  // exactly: an extremum at angle 0 must be seen at the end of the turn
    return t;
  }();
  return table;
}

// An angle with its cosine and sine, so that the solver below never calls sincos: every angle it
// tries is a turn of at most one grid step (2 pi / 64) from a known one.
struct Dir {
  double t, c, s;
};

// base turned by d, |d| <= 0.2: the Taylor series of sin d and cos d to rounding (their next
// terms are below 1e-17 there). (The general path took ~50 sincos per intersection with angles:
// 30 % of the wall case's pipeline, perf.)
Dir turned(const Dir& base, double d) {
  const double d2 = d * d;
  const double sn = d * (1 - d2 / 6 * (1 - d2 / 20 * (1 - d2 / 42 * (1 - d2 / 72 * (1 - d2 / 110)))));
  const double cs = 1 - d2 / 2 * (1 - d2 / 12 * (1 - d2 / 30 * (1 - d2 / 56 * (1 - d2 / 90))));
  return {base.t + d, base.c * cs - base.s * sn, base.s * cs + base.c * sn};
}

// Sorts a[0 .. n) (n <= 8) by key(a[i]): an insertion sort, since std::sort on these small arrays
// trips a false -Warray-bounds in GCC 12 (its 16-element threshold).
template <class T, class Key>
void by_angle(T* a, int n, const Key& key) {
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && key(a[j]) < key(a[j - 1]); --j) std::swap(a[j], a[j - 1]);
}

// Root of f on [lo, lo + width] (width <= one grid step) where f(lo) = flo and f(lo + width) = fhi
// have opposite signs: from the secant's guess, Newton steps kept inside the bracket, bisection
// when a step would leave it (a safeguarded Newton), in the offset from lo, until the step is at
// the rounding level. `fd` returns {f, f'} at a Dir. (Stopping on the bracket's width alone ran to
// the iteration cap whenever Newton closed in from one side.)
template <class FD>
Dir solve_bracketed(const FD& fd, const Dir& base, double dlo, double dhi, double flo, double fhi) {
  double lo = dlo, hi = dhi;
  const double eps = 4 * std::numeric_limits<double>::epsilon() * (2 * std::abs(base.t) + std::abs(dlo) + std::abs(dhi) + 1.0);
  double d = flo != fhi ? lo + (hi - lo) * flo / (flo - fhi) : 0.5 * (lo + hi);
  if (!(d > lo && d < hi)) d = 0.5 * (lo + hi);
  for (int i = 0; i < 80; ++i) {
    const Dir at = turned(base, d);
    const auto [f, slope] = fd(at);
    if (f == 0.0) return at;
    if ((f < 0) == (flo < 0)) {
      lo = d;
      flo = f;
    } else {
      hi = d;
    }
    if (!(hi - lo > eps)) return at;
    const double newton = slope != 0.0 ? d - f / slope : lo - 1.0;
    const double next = (newton > lo && newton < hi) ? newton : 0.5 * (lo + hi);
    if (std::abs(next - d) <= eps) return turned(base, next);
    d = next;
  }
  return turned(base, d);
}
template <class FD>
Dir solve_bracketed(const FD& fd, const Dir& lo_dir, double width, double flo, double fhi) {
  return solve_bracketed(fd, lo_dir, 0.0, width, flo, fhi);
}

}  // namespace

Vec2 ellipse_point(const Ellipse& e, double t) noexcept {
  return e.centre + metric_inv_sqrt(e.a) * Vec2(std::cos(t), std::sin(t));
}

double ellipse_angle(const Ellipse& e, const Vec2& p) noexcept {
  const Vec2 u = metric_sqrt(e.a) * (p - e.centre);
  return std::atan2(u.y(), u.x());
}

EllipseIntersection intersect_ellipses(const Ellipse& e1, const Ellipse& e2) noexcept {
  return intersect_ellipses(e1, metric_inv_sqrt(e1.a), e2);
}

namespace {

// Two ellipses whose matrices are nearly proportional (a smooth spacing: 93 % of the general
// intersections of the wall case, 45-82 % on the coarse presets): in e1's frame g = a0 +
// r cos(t - phi) + r2 cos(2t - psi) with r > 12 r2. Then g' = -r sin(t - phi) - 2 r2 sin(2t - psi)
// is nonzero wherever |sin(t - phi)| > 2 r2 / r, and strictly monotone within the two windows
// left around phi and phi + pi (there |r cos| >= 0.98 r > 4 r2 >= |g''s second term|): g has
// exactly one maximum, near phi, one minimum, near phi + pi, and at most one root on each arc
// between them. Each window is narrower than 0.17, each root is bracketed by steps of 0.15 from
// the first harmonic's own root, so the solver turns by small angles only. Fills `out` and
// returns true, or returns false (not this case) and the grid search below takes it.
template <class SlopeFD, class ValueFD>
bool nearly_circles(const TrigPoly& g, double tol, const Ellipse& e1, const Metric& w, EllipseIntersection& out,
                    const SlopeFD& slope_fd, const ValueFD& value_fd) {
  const double r = std::sqrt(g.a1 * g.a1 + g.b1 * g.b1), r2 = std::sqrt(g.a2 * g.a2 + g.b2 * g.b2);
  if (!(r > 12.0 * r2)) return false;
  // The directions carry a dummy angle of 2 pi: the solver reads it only as a size, for its
  // tolerance; the results are ordered by pseudo-angle at the end.
  constexpr double kT = kTwoPi;
  const Dir up{kT, g.a1 / r, g.b1 / r}, down{kT, -g.a1 / r, -g.b1 / r};
  // The sine of the windows' half width: above 2 r2 / r with room for g''s rounding at the window's
  // ends (relative 1e-6 of r2, or 1e-5 of r when r2 is tiny), below 1/6 + a hair.
  const double sw = std::max(2.0 * r2 / r * (1.0 + 1e-6), 1e-5);
  const double hw = sw * (1.0 + 0.5 * sw * sw);  // >= asin(sw) for sw <= 1/6
  // g' is positive at the maximum's window's start and negative at its end, the other way round
  // at the minimum's: the signs are known, so the search starts at the window's centre.
  auto extremum = [&](const Dir& centre, double sign_at_start) {
    return solve_bracketed(slope_fd, centre, -hw, hw, sign_at_start, -sign_at_start);
  };
  const Dir top = extremum(up, 1.0), bottom = extremum(down, -1.0);
  const double g_top = g.eval(top.c, top.s).g, g_bottom = g.eval(bottom.c, bottom.s).g;
  std::array<Dir, 2> at{};
  std::array<bool, 2> tangent{};
  std::size_t n = 0;
  if (std::abs(g_top) <= tol) {
    at[n] = top;
    tangent[n++] = true;
  } else if (std::abs(g_bottom) <= tol) {
    at[n] = bottom;
    tangent[n++] = true;
  } else if (g_top > 0.0 && g_bottom < 0.0) {
    // The first harmonic's roots, phi +- h with cos h = -a0 / r, kept inside [hw, pi - hw] so that
    // each guess lies on its arc (the extrema are within hw of phi and phi + pi).
    const double cos_hw = turned(Dir{0.0, 1.0, 0.0}, hw).c;
    const double ch = std::clamp(-g.a0 / r, -cos_hw, cos_hw), sh = std::sqrt((1.0 - ch) * (1.0 + ch));
    for (const double side : {1.0, -1.0}) {
      // side +1: the arc from the maximum to the minimum (g falls); -1: from the minimum back up.
      Dir guess{kT, up.c * ch - side * up.s * sh, up.s * ch + side * up.c * sh};
      const auto e0 = g.eval(guess.c, guess.s);
      double f = e0.g;
      // Walk towards the sign change: along t while g still has the sign of the arc's start. The
      // first step is the Newton step from the guess, 1.25 times over so as to cross the root,
      // when that is shorter than the walk's 0.15 (nearly always: the guess is close).
      const bool start_positive = side > 0;
      const double dir_sign = (f > 0.0) == start_positive ? 1.0 : -1.0;
      const double newton = e0.d1 != 0.0 ? -1.25 * f / e0.d1 : 0.0;
      double step = newton * dir_sign > 1e-12 && newton * dir_sign < 0.15 ? newton : 0.15 * dir_sign;
      int k = 0;
      for (; k < 25; ++k, step = 0.15 * dir_sign) {
        const Dir next = turned(guess, step);
        const double fn = g.eval(next.c, next.s).g;
        if (f == 0.0 || (fn < 0.0) != (f < 0.0)) {
          const Dir& lo = step > 0 ? guess : next;
          const double flo = step > 0 ? f : fn, fhi = step > 0 ? fn : f;
          at[n] = f == 0.0 ? guess : solve_bracketed(value_fd, Dir{kT, lo.c, lo.s}, 0.0, std::abs(step), flo, fhi);
          tangent[n++] = false;
          break;
        }
        guess = {kT, next.c, next.s};
        f = fn;
      }
      if (k == 25) return false;  // not reached for these arcs; the grid search decides
    }
  }
  if (n == 2 && pseudo_angle(Vec2(at[1].c, at[1].s)) < pseudo_angle(Vec2(at[0].c, at[0].s))) {
    std::swap(at[0], at[1]);
    std::swap(tangent[0], tangent[1]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double len = std::sqrt(at[i].c * at[i].c + at[i].s * at[i].s);
    out.frame[i] = Vec2(at[i].c / len, at[i].s / len);
    out.points[i] = e1.centre + w * out.frame[i];
    out.tangent[i] = tangent[i];
  }
  out.count = n;
  return true;
}

// Proportional matrices (a constant metric, or an isotropic one): two circles in e1's unit frame and
// g = a0 + r cos(t - phi), solved in closed form without trigonometry: the crossings are the unit
// vector of phi turned by +-h, cos h = -a0 / r.
void intersect_proportional(const TrigPoly& g, double tol, const Ellipse& e1, const Metric& w,
                            EllipseIntersection& out) noexcept {
  const double r = std::sqrt(g.a1 * g.a1 + g.b1 * g.b1);
  const Vec2 dir(g.a1 / r, g.b1 / r);  // phi
  const double c = -g.a0 / r;
  if (std::abs(std::abs(g.a0) - r) <= tol) {  // touching circles
    out.count = 1;
    out.frame[0] = c > 0 ? dir : Vec2(-dir);
    out.tangent[0] = true;
  } else if (std::abs(c) < 1.0) {
    const double s = std::sqrt((1.0 - c) * (1.0 + c));
    Vec2 u0(dir.x() * c + dir.y() * s, dir.y() * c - dir.x() * s);  // phi - h
    Vec2 u1(dir.x() * c - dir.y() * s, dir.y() * c + dir.x() * s);  // phi + h
    if (pseudo_angle(u1) < pseudo_angle(u0)) std::swap(u0, u1);
    out.count = 2;
    out.frame[0] = u0;
    out.frame[1] = u1;
  }
  for (std::size_t i = 0; i < out.count; ++i) out.points[i] = e1.centre + w * out.frame[i];
}

}  // namespace

EllipseIntersection intersect_ellipses(const Ellipse& e1, const Metric& w, const Ellipse& e2) noexcept {
  EllipseIntersection out;
  // Frame where e1 is the unit circle: p = c1 + W u, W = a1^{-1/2}.
  const Metric n = w * e2.a * w;
  const Vec2 d = e2.centre - e1.centre;
  const Vec2 b = w * (e2.a * d);
  const double k = d.dot(e2.a * d);
  const double n12 = 0.5 * (n(0, 1) + n(1, 0));
  const TrigPoly g{0.5 * (n(0, 0) + n(1, 1)) + k - 1.0, -2.0 * b.x(), -2.0 * b.y(), 0.5 * (n(0, 0) - n(1, 1)), n12};
  // Rounding level of g: its terms are of the size of N, k and 1.
  const double scale = 1.0 + std::abs(n(0, 0)) + std::abs(n(1, 1)) + std::abs(n12) + k + 2.0 * b.norm();
  const double tol = 64.0 * std::numeric_limits<double>::epsilon() * scale;
  const double variation = std::abs(g.a1) + std::abs(g.b1) + std::abs(g.a2) + std::abs(g.b2);
  if (variation <= tol) {
    out.coincident = std::abs(g.a0) <= tol;  // concentric circles in this frame: equal, or apart
    return out;
  }
  if (std::abs(g.a2) + std::abs(g.b2) <= tol) {
    intersect_proportional(g, tol, e1, w, out);
    return out;
  }
  auto slope_fd = [&](const Dir& x) {
    const auto e = g.eval(x.c, x.s);
    return std::pair{e.d1, e.d2};
  };
  auto value_fd = [&](const Dir& x) {
    const auto e = g.eval(x.c, x.s);
    return std::pair{e.g, e.d1};
  };
  if (nearly_circles(g, tol, e1, w, out, slope_fd, value_fd)) return out;
  // Extrema of g: sign changes of g' on the grid, refined by safeguarded Newton on g'.
  const auto& table = grid();
  constexpr double kStep = kTwoPi / kGrid;
  auto grid_dir = [&](int i) { return Dir{kTwoPi * i / kGrid, table[i][0], table[i][1]}; };
  std::array<Dir, 8> ext{};
  int m = 0;
  // g and g' on the grid (g also for the roots' brackets below). Opposite points share their
  // double-angle terms and negate the others, so half the grid gives the whole.
  std::array<double, kGrid + 1> g_at, d_at;  // every entry is written below
  for (std::size_t i = 0; i < kGrid / 2; ++i) {
    const double c = table[i][0], sn = table[i][1], c2 = c * c - sn * sn, s2 = 2.0 * c * sn;
    const double even = g.a0 + g.a2 * c2 + g.b2 * s2, odd = g.a1 * c + g.b1 * sn;
    const double even_d = 2.0 * (g.b2 * c2 - g.a2 * s2), odd_d = g.b1 * c - g.a1 * sn;
    g_at[i] = even + odd;
    g_at[i + kGrid / 2] = even - odd;
    d_at[i] = even_d + odd_d;
    d_at[i + kGrid / 2] = even_d - odd_d;
  }
  g_at[kGrid] = g_at[0];
  d_at[kGrid] = d_at[0];
  // The sign changes of g' as bits: bit i of `change` (1 <= i < 64) is set when g' changes sign
  // from grid point i - 1 to i, bit 0 from 63 to 64 (= 0). Usually two or four bits, visited in
  // order; a grid point where g' is exactly 0 takes the point-by-point scan instead.
  std::uint64_t negative = 0, zero = 0;
  for (std::size_t i = 0; i < kGrid; ++i) {
    negative |= static_cast<std::uint64_t>(d_at[i] < 0.0) << i;
    zero |= static_cast<std::uint64_t>(d_at[i] == 0.0) << i;
  }
  if (zero == 0) {
    const std::uint64_t change = negative ^ ((negative << 1) | (negative >> 63));
    for (std::uint64_t rest = change; rest != 0 && m < 8;) {
      const int bit = std::countr_zero(rest);
      rest &= rest - 1;
      const int i = bit == 0 ? kGrid : bit;  // the interval ending at grid point i
      ext[m++] = solve_bracketed(slope_fd, grid_dir(i - 1), kStep, d_at[static_cast<std::size_t>(i - 1)],
                                 d_at[static_cast<std::size_t>(i)]);
    }
  } else {
    double s_prev = d_at[0];
    for (int i = 1; i <= kGrid && m < 8; ++i) {
      const double sl = d_at[static_cast<std::size_t>(i)];
      if (sl == 0.0) {
        ext[m++] = grid_dir(i);
      } else if ((sl < 0) != (s_prev < 0) && s_prev != 0.0) {
        ext[m++] = solve_bracketed(slope_fd, grid_dir(i - 1), kStep, s_prev, sl);
      }
      s_prev = sl;
    }
  }
  if (m == 0) return out;
  for (int i = 0; i < m; ++i) ext[i].t = wrap_angle(ext[i].t);
  by_angle(ext.data(), m, [](const Dir& x) { return x.t; });
  // Roots: one per monotone piece between consecutive extrema with a sign change; tangency at an
  // extremum where g vanishes to rounding. The root is bracketed within one grid step first (g on
  // the grid points inside the piece), so that the solver only turns by small angles.
  std::array<double, 8> gext{};
  for (int i = 0; i < m; ++i) gext[i] = g.eval(ext[i].c, ext[i].s).g;
  struct Root {
    Dir at;
    bool tangent;
  };
  std::array<Root, 4> roots{};
  int r = 0;
  for (int i = 0; i < m && r < 4; ++i) {
    if (std::abs(gext[i]) <= tol) {
      roots[r++] = {ext[i], true};
      continue;
    }
    const int j = (i + 1) % m;
    if (std::abs(gext[j]) <= tol) continue;  // the next extremum is itself the (tangent) root
    if ((gext[i] < 0) == (gext[j] < 0)) continue;
    const double hi = j == 0 ? ext[0].t + kTwoPi : ext[j].t;
    // The grid points strictly inside (lo, hi), in order: the first where g has the far end's sign
    // closes the bracket, the one before opens it. Either way it is at most one grid step wide.
    Dir lo = ext[i];
    double flo = gext[i], width = hi - lo.t, fhi = gext[j];
    for (int gk = static_cast<int>(std::floor(lo.t / kStep)) + 1; kStep * gk < hi; ++gk) {
      const auto q = static_cast<std::size_t>(gk < kGrid ? gk : gk - kGrid);  // gk < 2 kGrid
      const double gq = g_at[q];
      const double tq = kStep * gk;
      if ((gq < 0) != (flo < 0)) {
        width = tq - lo.t;
        fhi = gq;
        break;
      }
      lo = {tq, table[q][0], table[q][1]};
      flo = gq;
      width = hi - tq;
    }
    Dir root = solve_bracketed(value_fd, lo, width, flo, fhi);
    root.t = wrap_angle(root.t);
    roots[r++] = {root, false};
  }
  by_angle(roots.data(), r, [](const Root& x) { return x.at.t; });
  for (int i = 0; i < r; ++i) {
    const Dir& at = roots[i].at;
    const double len = std::sqrt(at.c * at.c + at.s * at.s);  // 1 to rounding after a turn
    out.frame[i] = Vec2(at.c / len, at.s / len);
    out.points[i] = e1.centre + w * out.frame[i];
    out.tangent[i] = roots[i].tangent;
  }
  out.count = static_cast<std::size_t>(r);
  return out;
}

SegmentIntersection intersect_ellipse_segment(const Ellipse& e, const Vec2& p, const Vec2& q) noexcept {
  SegmentIntersection out;
  const Vec2 v = q - p, f = p - e.centre;
  const double a = v.dot(e.a * v), b = 2.0 * v.dot(e.a * f), c = f.dot(e.a * f) - 1.0;
  if (!(a > 0.0)) return out;  // a point, not a segment
  const double disc = b * b - 4.0 * a * c;
  const double tol = 64.0 * std::numeric_limits<double>::epsilon() * (b * b + std::abs(4.0 * a * c));
  std::array<double, 2> s{};
  int n = 0;
  if (disc < -tol) return out;
  if (disc <= tol) {
    s[n++] = -b / (2.0 * a);  // tangent
  } else {
    // Citardauq: no cancellation between -b and the root of the discriminant.
    const double root = std::sqrt(disc);
    const double qq = -0.5 * (b + (b >= 0 ? root : -root));
    s[n++] = qq / a;
    if (qq != 0.0) s[n++] = c / qq;
    std::sort(s.begin(), s.begin() + n);
  }
  for (int i = 0; i < n; ++i)
    if (s[i] >= 0.0 && s[i] <= 1.0) out.s[out.count++] = s[i];
  return out;
}

}  // namespace bitemesh
