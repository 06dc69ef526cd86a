#include "bitemesh/core/ellipse.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <limits>

namespace bitemesh {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr int kGrid = 64;  // samples of g' per turn: g' has at most 4 roots

// g(t) = a0 + a1 cos t + b1 sin t + a2 cos 2t + b2 sin 2t, with its first two derivatives from one
// sin/cos pair (cos 2t and sin 2t by the double-angle formulas).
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
  Eval at(double t) const { return eval(std::cos(t), std::sin(t)); }
  double value(double t) const { return at(t).g; }
};

// The sample angles of the grid, computed once (immutable data, not state).
const std::array<std::array<double, 2>, 64 + 1>& grid() {
  static const auto table = [] {
    std::array<std::array<double, 2>, 64 + 1> t{};
    for (int i = 0; i < 64; ++i) t[i] = {std::cos(2.0 * M_PI * i / 64), std::sin(2.0 * M_PI * i / 64)};
    t[64] = t[0];  // exactly: an extremum at angle 0 must be seen at the end of the turn
    return t;
  }();
  return table;
}

// Root of f on [lo, hi] where f(lo) and f(hi) have opposite signs: Newton steps kept inside the
// bracket, bisection when a step would leave it or stalls (a safeguarded Newton). `fd` returns
// {f, f'} at t.
template <class FD>
double solve_bracketed(const FD& fd, double lo, double hi, double flo) {
  double t = 0.5 * (lo + hi);
  for (int i = 0; i < 80; ++i) {
    const auto [f, d] = fd(t);
    if (f == 0.0) return t;
    if ((f < 0) == (flo < 0)) {
      lo = t;
      flo = f;
    } else {
      hi = t;
    }
    if (!(hi - lo > 4 * std::numeric_limits<double>::epsilon() * (std::abs(lo) + std::abs(hi) + 1.0))) break;
    const double newton = d != 0.0 ? t - f / d : lo - 1.0;
    t = (newton > lo && newton < hi) ? newton : 0.5 * (lo + hi);
  }
  return t;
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
    // Proportional matrices (a constant metric, or an isotropic one): two circles in this frame and
    // g = a0 + r cos(t - phi), solved in closed form without trigonometry: the crossings are the
    // unit vector of phi turned by +-h, cos h = -a0 / r.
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
    return out;
  }
  // Extrema of g: sign changes of g' on the grid, refined by safeguarded Newton on g'.
  std::array<double, 8> ext{};
  int m = 0;
  const auto& table = grid();
  auto slope_fd = [&](double t) {
    const auto e = g.at(t);
    return std::pair{e.d1, e.d2};
  };
  double t_prev = 0.0, s_prev = g.eval(table[0][0], table[0][1]).d1;
  for (int i = 1; i <= kGrid && m < 8; ++i) {
    const double t = kTwoPi * i / kGrid;
    const double s = g.eval(table[i][0], table[i][1]).d1;
    if (s == 0.0) {
      ext[m++] = t;
    } else if ((s < 0) != (s_prev < 0) && s_prev != 0.0) {
      ext[m++] = solve_bracketed(slope_fd, t_prev, t, s_prev);
    }
    t_prev = t;
    s_prev = s;
  }
  if (m == 0) return out;
  for (int i = 0; i < m; ++i) ext[i] = wrap_angle(ext[i]);
  std::sort(ext.begin(), ext.begin() + m);
  // Roots: one per monotone piece between consecutive extrema with a sign change; tangency at an
  // extremum where g vanishes to rounding.
  std::array<double, 8> gext{};
  for (int i = 0; i < m; ++i) gext[i] = g.value(ext[i]);
  std::array<double, 8> roots{};
  std::array<bool, 8> touch{};
  int r = 0;
  for (int i = 0; i < m && r < 4; ++i) {
    if (std::abs(gext[i]) <= tol) {
      roots[r] = ext[i];
      touch[r++] = true;
      continue;
    }
    const int j = (i + 1) % m;
    const double lo = ext[i], hi = j == 0 ? ext[0] + kTwoPi : ext[j];
    if (std::abs(gext[j]) <= tol) continue;  // the next extremum is itself the (tangent) root
    if ((gext[i] < 0) != (gext[j] < 0)) {
      auto value_fd = [&](double t) {
        const auto e = g.at(t);
        return std::pair{e.g, e.d1};
      };
      roots[r] = wrap_angle(solve_bracketed(value_fd, lo, hi, gext[i]));
      touch[r++] = false;
    }
  }
  std::array<int, 8> order{};
  for (int i = 0; i < r; ++i) order[i] = i;
  std::sort(order.begin(), order.begin() + r, [&](int x, int y) { return roots[x] < roots[y]; });
  for (int i = 0; i < r; ++i) {
    const double t = roots[order[i]];
    out.frame[i] = Vec2(std::cos(t), std::sin(t));
    out.points[i] = e1.centre + w * out.frame[i];
    out.tangent[i] = touch[order[i]];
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
