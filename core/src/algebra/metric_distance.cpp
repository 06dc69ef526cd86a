// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/algebra/metric_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace bitemesh {
namespace {

// Gauss-Kronrod 7-15 on [-1, 1] (the QUADPACK rule): Kronrod nodes, Kronrod weights, and the
// weights of the embedded 7-point Gauss rule on the odd-indexed nodes.
constexpr double kXgk[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                            0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                            0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                            0.207784955007898467600689403773245, 0.0};
constexpr double kWgk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                            0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                            0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                            0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

struct Piece {
  double integral;
  double error;
};

template <class F>
Piece gauss_kronrod15(const F& f, double a, double b) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = f(c);
  double k = kWgk[7] * fc, g = kWg[3] * fc;
  for (int j = 0; j < 7; ++j) {
    const double dx = h * kXgk[j];
    const double f2 = f(c - dx) + f(c + dx);
    k += kWgk[j] * f2;
    if (j % 2 == 1) g += kWg[j / 2] * f2;
  }
  return {k * h, std::abs((k - g) * h)};
}

// Adaptive bisection on a fixed-size stack: no allocation. An interval is accepted when its
// error estimate is below its share of abs_tol, or below the rounding floor of the integrand
// (floor_density per unit length: no bisection can beat it), or when it is too short to split.
template <class F>
double integrate_adaptive(const F& f, double a, double b, double abs_tol, double total_length,
                          double floor_density) {
  struct Interval {
    double a, b;
    int depth;
  };
  constexpr int kMaxDepth = 40;
  // A hard bound on the work, whatever the integrand: never a hang, at worst a coarser answer.
  constexpr int kMaxIntervals = 4000;
  Interval stack[kMaxDepth + 2];
  int top = 0, visited = 0;
  stack[top++] = {a, b, 0};
  double result = 0.0;
  while (top > 0) {
    const Interval iv = stack[--top];
    const Piece p = gauss_kronrod15(f, iv.a, iv.b);
    const double share = std::max(abs_tol / total_length, floor_density) * (iv.b - iv.a);
    if (p.error <= share || iv.depth >= kMaxDepth || ++visited >= kMaxIntervals) {
      result += p.integral;
      continue;
    }
    const double mid = 0.5 * (iv.a + iv.b);
    stack[top++] = {mid, iv.b, iv.depth + 1};
    stack[top++] = {iv.a, mid, iv.depth + 1};
  }
  return result;
}

double agm(double a, double b) noexcept {
  for (int i = 0; i < 64 && std::abs(a - b) > 1e-15 * a; ++i) {
    const double m = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = m;
  }
  return 0.5 * (a + b);
}

}  // namespace

double polar(const Metric& m, double theta) noexcept {
  const Vec2 u(std::cos(theta), std::sin(theta));
  return 1.0 / std::sqrt(u.dot(m * u));
}

double polar(const Metric& m, const Vec2& d) noexcept { return d.norm() / std::sqrt(d.dot(m * d)); }

double metric_norm(const Metric& m) noexcept {
  const EllipseShape e = ellipse_shape(m);
  return e.r1 * e.r2 / agm(e.r1, e.r2);
}

double ellipse_distance(const Metric& m1, const Metric& m2, QuadratureTolerance tol) noexcept {
  // |f1 - f2| is pi-periodic, so its mean over [0, 2pi) is its mean over any half turn.
  // Crossings: u^T D u = A + B cos 2t + C sin 2t = 0 with D = M1 - M2.
  const Metric d = m1 - m2;
  const double a = 0.5 * (d(0, 0) + d(1, 1)), b = 0.5 * (d(0, 0) - d(1, 1));
  const double c = 0.5 * (d(0, 1) + d(1, 0));
  const double r = std::hypot(b, c);
  // The polar functions are evaluated in each ellipse's own axes, l_max (u.v)^2 + l_min (u.w)^2:
  // near the peak of a thin ellipse, u^T M u from the matrix entries would lose eps * cond(M)
  // relative accuracy to cancellation; in the axes it loses about eps * sqrt(cond(M)).
  const SymEigen e1 = sym_eigen(m1), e2 = sym_eigen(m2);
  auto inv_radius2 = [](const SymEigen& e, const Vec2& u) {
    const double along = u.dot(e.v_max), across = u.x() * e.v_max.y() - u.y() * e.v_max.x();
    return e.l_max * along * along + e.l_min * across * across;
  };
  auto gap = [&](double t) {
    const Vec2 u(std::cos(t), std::sin(t));
    return std::abs(1.0 / std::sqrt(inv_radius2(e1, u)) - 1.0 / std::sqrt(inv_radius2(e2, u)));
  };
  const double abs_tol = tol.rel_tol * (metric_norm(m1) + metric_norm(m2)) * M_PI;
  // Rounding floor of the integrand per unit angle: a few ulps of r1 * sqrt(cond) for each ellipse.
  auto noise = [](const SymEigen& e) { return std::sqrt(e.l_max) / e.l_min; };
  const double floor_density = 64.0 * std::numeric_limits<double>::epsilon() * (noise(e1) + noise(e2));
  double integral = 0.0;
  if (r == 0.0 || std::abs(a) >= r) {
    // One ellipse contains the other (or they coincide): no sign change.
    integral = integrate_adaptive(gap, 0.0, M_PI, abs_tol, M_PI, floor_density);
  } else {
    const double psi = std::atan2(c, b), w = std::acos(-a / r);
    double t0 = std::remainder(0.5 * (psi - w), M_PI);
    double t1 = std::remainder(0.5 * (psi + w), M_PI);
    if (t0 < 0.0) t0 += M_PI;
    if (t1 < 0.0) t1 += M_PI;
    if (t1 < t0) std::swap(t0, t1);
    integral = integrate_adaptive(gap, t0, t1, abs_tol, M_PI, floor_density) +
               integrate_adaptive(gap, t1, t0 + M_PI, abs_tol, M_PI, floor_density);
  }
  return integral / M_PI;
}

double f_norm(const Metric& m) noexcept { return std::sqrt(0.5 * metric_inv_sqrt(m).squaredNorm()); }

double f_distance(const Metric& m, const Metric& n) noexcept {
  return std::sqrt(0.5 * (metric_inv_sqrt(m) - metric_inv_sqrt(n)).squaredNorm());
}

double s_distance(const Metric& mx, const Vec2& x, const Metric& my, const Vec2& y) noexcept {
  const Vec2 d = y - x;
  if (d.isZero(0.0)) return 0.0;
  return std::abs(polar(mx, d) - polar(my, d));
}

LipschitzEstimate lipschitz_coefficient(std::span<const Vec2> points, std::span<const Metric> metrics,
                                        std::span<const std::array<std::size_t, 2>> pairs,
                                        MetricDistance distance) {
  if (points.size() != metrics.size())
    throw InvalidInput("Lipschitz estimate got " + std::to_string(points.size()) + " points but " +
                           std::to_string(metrics.size()) + " metrics",
                       {{}, 0, "Def 4.18"});
  LipschitzEstimate best;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [i, j] = pairs[k];
    if (i >= points.size() || j >= points.size())
      throw InvalidInput("pair refers to point " + std::to_string(std::max(i, j)) + " of " +
                             std::to_string(points.size()),
                         {{}, 0, "Def 4.18 pair " + std::to_string(k)});
    double dm = 0.0;
    switch (distance) {
      case MetricDistance::kEllipse: dm = ellipse_distance(metrics[i], metrics[j]); break;
      case MetricDistance::kFrobenius: dm = f_distance(metrics[i], metrics[j]); break;
      case MetricDistance::kShimada: dm = s_distance(metrics[i], points[i], metrics[j], points[j]); break;
    }
    const double dx = (points[i] - points[j]).norm();
    double ratio = 0.0;
    if (dx > 0.0) ratio = dm / dx;
    else if (dm > 0.0) ratio = std::numeric_limits<double>::infinity();
    if (best.worst_pair == LipschitzEstimate::npos || ratio > best.alpha) {
      best.alpha = ratio;
      best.worst_pair = k;
    }
  }
  return best;
}

}  // namespace bitemesh
