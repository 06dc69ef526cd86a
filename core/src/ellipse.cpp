#include "bitemesh/core/ellipse.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bitemesh {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr int kGrid = 64;  // samples of g' per turn: g' has at most 4 roots

// g(t) = a0 + a1 cos t + b1 sin t + a2 cos 2t + b2 sin 2t.
struct TrigPoly {
  double a0, a1, b1, a2, b2;
  double value(double t) const {
    return a0 + a1 * std::cos(t) + b1 * std::sin(t) + a2 * std::cos(2 * t) + b2 * std::sin(2 * t);
  }
  double slope(double t) const {
    return -a1 * std::sin(t) + b1 * std::cos(t) - 2 * a2 * std::sin(2 * t) + 2 * b2 * std::cos(2 * t);
  }
};

// Root of f on [lo, hi] where f(lo) and f(hi) have opposite signs, by bisection to the last bit.
template <class F>
double bisect(const F& f, double lo, double hi, double flo) {
  for (int i = 0; i < 100 && hi - lo > 0; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const double fm = f(mid);
    if (fm == 0.0) return mid;
    if ((fm < 0) == (flo < 0)) {
      lo = mid;
      flo = fm;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

double wrap(double t) {
  t = std::fmod(t, kTwoPi);
  return t < 0 ? t + kTwoPi : t;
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
  EllipseIntersection out;
  // Frame where e1 is the unit circle: p = c1 + W u, W = a1^{-1/2}.
  const Metric w = metric_inv_sqrt(e1.a);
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
  // Extrema of g: sign changes of g' on the grid, refined by bisection.
  std::array<double, 8> ext{};
  int m = 0;
  double t_prev = 0.0, s_prev = g.slope(0.0);
  for (int i = 1; i <= kGrid && m < 8; ++i) {
    const double t = kTwoPi * i / kGrid;
    const double s = i == kGrid ? g.slope(0.0) : g.slope(t);
    if (s == 0.0) {
      ext[m++] = t;
    } else if ((s < 0) != (s_prev < 0) && s_prev != 0.0) {
      ext[m++] = bisect([&](double x) { return g.slope(x); }, t_prev, t, s_prev);
    }
    t_prev = t;
    s_prev = s;
  }
  if (m == 0) return out;
  for (int i = 0; i < m; ++i) ext[i] = wrap(ext[i]);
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
      roots[r] = wrap(bisect([&](double x) { return g.value(x); }, lo, hi, gext[i]));
      touch[r++] = false;
    }
  }
  std::array<int, 8> order{};
  for (int i = 0; i < r; ++i) order[i] = i;
  std::sort(order.begin(), order.begin() + r, [&](int x, int y) { return roots[x] < roots[y]; });
  for (int i = 0; i < r; ++i) {
    const double t = roots[order[i]];
    out.angle_first[i] = t;
    out.points[i] = e1.centre + w * Vec2(std::cos(t), std::sin(t));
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
