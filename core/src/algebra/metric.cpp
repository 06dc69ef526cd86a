// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/algebra/metric.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace bitemesh {
namespace {

// Kahan's difference of products a*b - c*d with one rounding error more than exact.
double diff_of_products(double a, double b, double c, double d) noexcept {
  const double w = c * d;
  const double e = std::fma(-c, d, w);
  const double f = std::fma(a, b, -w);
  return f + e;
}

Metric symmetric(double m11, double m12, double m22) noexcept {
  Metric m;
  m << m11, m12, m12, m22;
  return m;
}

// a v v^T + b w w^T for a unit v and w = perp(v), as l_min I + (l_max - l_min) v v^T.
Metric from_axes(double along_v, double across_v, const Vec2& v) noexcept {
  const double k = along_v - across_v;
  return symmetric(across_v + k * v.x() * v.x(), k * v.x() * v.y(), across_v + k * v.y() * v.y());
}

Vec2 perp(const Vec2& v) noexcept { return {-v.y(), v.x()}; }

// Fixes the sign of a direction so that results do not depend on how it was computed.
Vec2 canonical_direction(Vec2 v) noexcept {
  if (v.x() < 0.0 || (v.x() == 0.0 && v.y() < 0.0)) v = -v;
  return v;
}

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

enum class MetricProblem { kNone, kNotFinite, kAsymmetric, kNotPositiveDefinite, kTooAnisotropic, kOutOfRange };

MetricProblem classify(const Metric& m, SymEigen& eig) noexcept {
  if (!m.allFinite()) return MetricProblem::kNotFinite;
  const double scale = m.cwiseAbs().maxCoeff();
  if (std::abs(m(0, 1) - m(1, 0)) > 1e-12 * scale) return MetricProblem::kAsymmetric;
  if (!(scale > 0.0)) {  // the zero matrix
    eig.l_min = eig.l_max = 0.0;
    return MetricProblem::kNotPositiveDefinite;
  }
  // On the matrix scaled to entries of at most 1, so that the eigenvalues of a tiny or huge metric
  // (found by the .sol fuzzer) are not lost to underflow in between.
  eig = sym_eigen(m / scale);
  eig.l_min *= scale;
  eig.l_max *= scale;
  if (!(eig.l_min > 0.0) || !(m(0, 0) > 0.0)) return MetricProblem::kNotPositiveDefinite;
  if (!std::isfinite(eig.l_max) || eig.l_max > kMaxMetricConditionNumber * eig.l_min)
    return MetricProblem::kTooAnisotropic;
  if (eig.l_min < kMinMetricEigenvalue || eig.l_max > kMaxMetricEigenvalue) return MetricProblem::kOutOfRange;
  return MetricProblem::kNone;
}

// The reduced frame of a pair (M1, M2): M1 = H H, S = W M2 W = Q diag(d) Q^T with H = M1^{1/2},
// W = M1^{-1/2}, Q = [q, perp(q)], d_q >= d_p. See the file comment of metric.hpp for why.
struct ReducedFrame {
  Metric h;       // M1^{1/2}
  Metric w;       // M1^{-1/2}
  SymEigen s;     // eigen-decomposition of S: d_q = s.l_max along q = s.v_max, d_p = s.l_min
};

ReducedFrame reduce(const Metric& m1, const Metric& m2) noexcept {
  const SymEigen e = sym_eigen(m1);
  const double sq_min = std::sqrt(e.l_min), sq_max = std::sqrt(e.l_max);
  ReducedFrame f;
  f.h = from_axes(sq_max, sq_min, e.v_max);
  f.w = from_axes(1.0 / sq_max, 1.0 / sq_min, e.v_max);
  const Metric s = f.w * m2 * f.w;
  f.s = sym_eigen(s);
  // M2 proportional to M1 (up to rounding): S is a multiple of I, every direction reduces both, and
  // the computed eigenvector is noise. Take M1's own axes, so that e1, e2 are orthogonal and
  // Phi_{M1}(M1) = I (Def 4.11).
  const double rounding = 64.0 * std::numeric_limits<double>::epsilon() * (e.l_max / e.l_min);
  if (f.s.l_max - f.s.l_min <= rounding * f.s.l_max) f.s.v_max = e.v_max;
  return f;
}

// H (g_q q q^T + g_p p p^T) H: the metric whose reduced eigenvalues relative to M1 are g.
Metric rebuild(const ReducedFrame& f, double g_q, double g_p) noexcept {
  const Metric inner = from_axes(g_q, g_p, f.s.v_max);
  const Metric out = f.h * inner * f.h;
  return symmetric(out(0, 0), 0.5 * (out(0, 1) + out(1, 0)), out(1, 1));
}

void check_weights(std::span<const Metric> metrics, std::span<const double> weights, bool allow_negative) {
  if (metrics.empty())
    throw InvalidInput("interpolation needs at least one metric", {{}, 0, "Def 4.12"});
  if (metrics.size() != weights.size())
    throw InvalidInput("interpolation got " + std::to_string(metrics.size()) + " metrics but " +
                           std::to_string(weights.size()) + " weights",
                       {{}, 0, "Def 4.12"});
  double total = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || (!allow_negative && weights[i] < 0.0))
      throw InvalidInput("weight " + std::to_string(i) + " is " + fmt(weights[i]) +
                             (allow_negative ? "; weights must be finite" : "; weights must be >= 0"),
                         {{}, 0, "Def 4.12"});
    total += weights[i];
  }
  if (std::abs(total - 1.0) > 1e-9)
    throw InvalidInput("interpolation weights sum to " + fmt(total) + ", not 1", {{}, 0, "Def 4.12"});
}

}  // namespace

// ---------------------------------------------------------------------------------------------

double metric_det(const Metric& m) noexcept {
  const double b = 0.5 * (m(0, 1) + m(1, 0));
  return diff_of_products(m(0, 0), m(1, 1), b, b);
}

SymEigen sym_eigen(const Metric& m) noexcept {
  const double a = m(0, 0), c = m(1, 1), b = 0.5 * (m(0, 1) + m(1, 0));
  const double h = 0.5 * (a - c);
  // sqrt(h^2 + b^2) without hypot's care where the squares cannot overflow or underflow: glibc's
  // hypot (with its scalbn) was 13 % of the wall spacing's smoothing, perf.
  const double big = std::max(std::abs(h), std::abs(b));
  const double d = big < 1e140 && (big > 1e-140 || big == 0.0) ? std::sqrt(h * h + b * b) : std::hypot(h, b);
  const double mean = 0.5 * (a + c);
  const double det = diff_of_products(a, c, b, b);
  SymEigen out;
  // The eigenvalue of larger magnitude comes without cancellation; the other one from the
  // determinant, which keeps relative accuracy for very anisotropic metrics.
  if (mean >= 0.0) {
    out.l_max = mean + d;
    out.l_min = out.l_max != 0.0 ? det / out.l_max : 0.0;
  } else {
    out.l_min = mean - d;
    out.l_max = det / out.l_min;
  }
  // (M - l_max I) annihilates both (h + d, b) and (b, d - h); take the one without cancellation.
  Vec2 v = h >= 0.0 ? Vec2(h + d, b) : Vec2(b, d - h);
  const double n = v.norm();
  out.v_max = n > 0.0 ? canonical_direction(v / n) : Vec2(1.0, 0.0);
  return out;
}

Metric from_sym_eigen(const SymEigen& e) noexcept { return from_axes(e.l_max, e.l_min, e.v_max); }

bool is_valid_metric(const Metric& m) noexcept {
  // The common case without an eigen-decomposition (the biter validates every spacing sample):
  // symmetric, diagonal within [1e-100, 1e100], and det * 1e13 >= tr^2. Then l_max <= tr and
  // l_min >= det / tr give a ratio l_max / l_min <= tr^2 / det <= 1e13 and l_min >= 1e-113:
  // inside every limit of classify() by a factor of 10 or more, so it would say kNone too.
  const double a = m(0, 0), c = m(1, 1), b = m(0, 1);
  if (b == m(1, 0) && a > 1e-100 && a < 1e100 && c > 1e-100 && c < 1e100) {
    const double tr = a + c;
    if (diff_of_products(a, c, b, b) * 1e13 >= tr * tr) return true;
  }
  SymEigen eig;
  return classify(m, eig) == MetricProblem::kNone;
}

void validate_metric(const Metric& m, const InputLocation& where) {
  SymEigen eig;
  switch (classify(m, eig)) {
    case MetricProblem::kNone:
      return;
    case MetricProblem::kNotFinite:
      throw InvalidMetric("not a metric: entries [" + fmt(m(0, 0)) + ", " + fmt(m(0, 1)) + "; " +
                              fmt(m(1, 0)) + ", " + fmt(m(1, 1)) + "] are not all finite",
                          where);
    case MetricProblem::kAsymmetric:
      throw InvalidMetric("not a metric: not symmetric (m12 = " + fmt(m(0, 1)) +
                              ", m21 = " + fmt(m(1, 0)) + ")",
                          where);
    case MetricProblem::kNotPositiveDefinite:
      throw InvalidMetric("not a metric: not positive definite (eigenvalues " + fmt(eig.l_min) +
                              " and " + fmt(eig.l_max) + ")",
                          where);
    case MetricProblem::kTooAnisotropic:
      throw InvalidMetric("not a usable metric: eigenvalue ratio " + fmt(eig.l_max / eig.l_min) +
                              " exceeds " + fmt(kMaxMetricConditionNumber) +
                              " (radius ratio above " + fmt(std::sqrt(kMaxMetricConditionNumber)) +
                              ")",
                          where);
    case MetricProblem::kOutOfRange:
      throw InvalidMetric("not a usable metric: radii " + fmt(1.0 / std::sqrt(eig.l_min)) + " and " +
                              fmt(1.0 / std::sqrt(eig.l_max)) + " are outside [" +
                              fmt(1.0 / std::sqrt(kMaxMetricEigenvalue)) + ", " +
                              fmt(1.0 / std::sqrt(kMinMetricEigenvalue)) + "] (rescale the coordinates)",
                          where);
  }
}

Metric metric_from_components(double m11, double m12, double m22, const InputLocation& where) {
  const Metric m = symmetric(m11, m12, m22);
  if (!is_valid_metric(m)) validate_metric(m, where);  // the fast test first: no eigen-decomposition
  return m;
}

Metric metric_from_radii(double r1, double r2, double phi) {
  // The location string is built on the error path only: this runs once per point.
  auto where = [&] {
    return InputLocation{{}, 0, "M(r1 = " + fmt(r1) + ", r2 = " + fmt(r2) + ", phi = " + fmt(phi) + ")"};
  };
  if (!(std::isfinite(r1) && r1 > 0.0 && std::isfinite(r2) && r2 > 0.0))
    throw InvalidMetric("radii must be finite and positive", where());
  if (!std::isfinite(phi)) throw InvalidMetric("angle must be finite", where());
  const Vec2 axis1(std::cos(phi), std::sin(phi));
  const Metric m = from_axes(1.0 / (r1 * r1), 1.0 / (r2 * r2), axis1);
  if (!is_valid_metric(m)) validate_metric(m, where());
  return m;
}

Metric metric_isotropic(double h) {
  if (!(std::isfinite(h) && h > 0.0))
    throw InvalidMetric("edge length must be finite and positive", {{}, 0, "h = " + fmt(h)});
  const Metric m = Metric::Identity() / (h * h);
  if (!is_valid_metric(m)) validate_metric(m, {{}, 0, "h = " + fmt(h)});
  return m;
}

EllipseShape ellipse_shape(const Metric& m) noexcept {
  const SymEigen e = sym_eigen(m);
  const Vec2 major = perp(e.v_max);  // eigenvector of l_min
  double phi = std::atan2(major.y(), major.x());
  if (phi <= -M_PI / 2) phi += M_PI;
  if (phi > M_PI / 2) phi -= M_PI;
  return {1.0 / std::sqrt(e.l_min), 1.0 / std::sqrt(e.l_max), phi};
}

// The square roots of a 2x2 SPD matrix in closed form (Cayley-Hamilton): with s = sqrt(det M) and
// t = sqrt(tr M + 2 s), M^{1/2} = (M + s I) / t, and since det(M + s I) = s t^2,
// M^{-1/2} = adj(M + s I) / (s t). Every sum is of positive terms, so an anisotropy of 1e6 in
// eigenvalues loses nothing, and there is no eigen-decomposition (hypot, a normalisation): the
// biter takes both roots of every ellipse (three sym_eigen per point with validation, 6 % of its
// instructions, callgrind).
namespace {
struct RootTerms {
  double b, s, t;  // the off-diagonal, sqrt(det M), sqrt(tr M + 2 s)
};
RootTerms root_terms(const Metric& m) noexcept {
  const double b = 0.5 * (m(0, 1) + m(1, 0));
  const double s = std::sqrt(diff_of_products(m(0, 0), m(1, 1), b, b));
  return {b, s, std::sqrt(m(0, 0) + m(1, 1) + 2.0 * s)};
}
}  // namespace

Metric metric_sqrt(const Metric& m) noexcept {
  const auto [b, s, t] = root_terms(m);
  return symmetric((m(0, 0) + s) / t, b / t, (m(1, 1) + s) / t);
}

Metric metric_inv_sqrt(const Metric& m) noexcept {
  const auto [b, s, t] = root_terms(m);
  const double u = 1.0 / (s * t);
  return symmetric((m(1, 1) + s) * u, -b * u, (m(0, 0) + s) * u);
}

Metric metric_log(const Metric& m) noexcept {
  const SymEigen e = sym_eigen(m);
  return from_axes(std::log(e.l_max), std::log(e.l_min), e.v_max);
}

Metric metric_exp(const Metric& s) noexcept {
  // In closed form, without an eigen-decomposition: S = a I + B with B = [d q; q -d] traceless,
  // B^2 = beta^2 I, so exp(S) = e^a (cosh(beta) I + sinh(beta) / beta B). Smoothing evaluates one
  // per trial point (its log-linear metric model): 251 instructions a call through sym_eigen, 176
  // this way (callgrind, naca0012 --metric wall).
  const double a = 0.5 * (s(0, 0) + s(1, 1)), d = 0.5 * (s(0, 0) - s(1, 1)), q = 0.5 * (s(0, 1) + s(1, 0));
  const double beta = std::sqrt(d * d + q * q), ea = std::exp(a);
  double c = 1.0, sh = 1.0;  // cosh(beta), sinh(beta) / beta
  if (beta < 1e-4) {         // the series: the next terms are below 1e-17
    c += 0.5 * beta * beta;
    sh += beta * beta / 6.0;
  } else {
    const double e = std::exp(beta);
    c = 0.5 * (e + 1.0 / e);
    sh = 0.5 * (e - 1.0 / e) / beta;
  }
  return symmetric(ea * (c + sh * d), ea * sh * q, ea * (c - sh * d));
}

Metric clamp_radii(const Metric& m, double hmin, double hmax, double max_anisotropy) noexcept {
  SymEigen e = sym_eigen(m);
  const double r_minor = std::clamp(1.0 / std::sqrt(e.l_max), hmin, hmax);
  const double r_major = std::min(std::clamp(1.0 / std::sqrt(e.l_min), hmin, hmax), max_anisotropy * r_minor);
  e.l_min = 1.0 / (r_major * r_major);
  e.l_max = 1.0 / (r_minor * r_minor);
  return from_sym_eigen(e);
}

// --- Section 4.1 ------------------------------------------------------------------------------

Metric scale(const Metric& m, double beta) {
  if (!(std::isfinite(beta) && beta > 0.0))
    throw InvalidInput("scaling factor must be finite and positive", {{}, 0, "Def 4.4 beta = " + fmt(beta)});
  return m / (beta * beta);
}

Metric expand(const Metric& m, double c) {
  if (!std::isfinite(c))
    throw InvalidInput("expansion must be finite", {{}, 0, "Def 4.5 c = " + fmt(c)});
  const SymEigen e = sym_eigen(m);
  const double r_major = 1.0 / std::sqrt(e.l_min) + c;
  const double r_minor = 1.0 / std::sqrt(e.l_max) + c;
  if (!(r_minor > 0.0))
    throw UndefinedOperation("Def 4.5: expanding by " + fmt(c) + " makes the minor radius " +
                             fmt(r_minor) + ", not positive");
  return from_axes(1.0 / (r_minor * r_minor), 1.0 / (r_major * r_major), e.v_max);
}

Metric rotate(const Metric& m, double theta) noexcept {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix2d r;
  r << c, s, -s, c;
  const Metric out = r.transpose() * m * r;
  return symmetric(out(0, 0), 0.5 * (out(0, 1) + out(1, 0)), out(1, 1));
}

// --- Section 4.2 ------------------------------------------------------------------------------

SimultaneousReduction simultaneous_reduction(const Metric& m1, const Metric& m2) noexcept {
  const ReducedFrame f = reduce(m1, m2);
  SimultaneousReduction r;
  r.e1 = canonical_direction((f.w * f.s.v_max).normalized());
  r.e2 = canonical_direction((f.w * perp(f.s.v_max)).normalized());
  r.lambda1 = r.e1.dot(m1 * r.e1);
  r.lambda2 = r.e2.dot(m1 * r.e2);
  r.mu1 = r.e1.dot(m2 * r.e1);
  r.mu2 = r.e2.dot(m2 * r.e2);
  return r;
}

// In the reduced frame lambda_i = 1 and mu_i = d_i, so every gamma_i / lambda_i below is a
// function of d_i alone (the ratio mu_i / lambda_i, invariant under rescaling e_i).

Metric sum(const Metric& m1, const Metric& m2) noexcept {
  // gamma / lambda = 1 / (1 + sqrt(lambda / mu))^2 = d / (1 + sqrt d)^2.
  const ReducedFrame f = reduce(m1, m2);
  auto g = [](double d) {
    const double s = std::sqrt(d);
    return d / ((1.0 + s) * (1.0 + s));
  };
  return rebuild(f, g(f.s.l_max), g(f.s.l_min));
}

Metric subtract(const Metric& m1, const Metric& m2) {
  // gamma / lambda = 1 / (1 - sqrt(lambda / mu))^2 = d / (sqrt d - 1)^2, defined for d > 1 only.
  const ReducedFrame f = reduce(m1, m2);
  if (!(f.s.l_min > 1.0)) {
    const Vec2 e = (f.w * perp(f.s.v_max)).normalized();
    const double r1 = 1.0 / std::sqrt(e.dot(m1 * e)), r2 = 1.0 / std::sqrt(e.dot(m2 * e));
    throw UndefinedOperation("Def 4.8: M1 (-) M2 is undefined: along the reduced direction (" +
                             fmt(e.x()) + ", " + fmt(e.y()) + ") the radius of M1 (" + fmt(r1) +
                             ") is not larger than that of M2 (" + fmt(r2) + ")");
  }
  auto g = [](double d) {
    const double s = std::sqrt(d);
    return d / ((s - 1.0) * (s - 1.0));
  };
  return rebuild(f, g(f.s.l_max), g(f.s.l_min));
}

Metric intersect(const Metric& m1, const Metric& m2) noexcept {
  const ReducedFrame f = reduce(m1, m2);
  return rebuild(f, std::max(1.0, f.s.l_max), std::max(1.0, f.s.l_min));
}

Metric unite(const Metric& m1, const Metric& m2) noexcept {
  const ReducedFrame f = reduce(m1, m2);
  return rebuild(f, std::min(1.0, f.s.l_max), std::min(1.0, f.s.l_min));
}

Metric transform(const Metric& m1, const Metric& mk) noexcept {
  // gamma_i = mu_i / lambda_i with unit e_i = W q_i / n_i, n_i = |W q_i|: lambda_i = 1 / n_i^2,
  // mu_i = d_i / n_i^2, so gamma_i / lambda_i = d_i n_i^2.
  const ReducedFrame f = reduce(m1, mk);
  const double nq2 = (f.w * f.s.v_max).squaredNorm();
  const double np2 = (f.w * perp(f.s.v_max)).squaredNorm();
  return rebuild(f, f.s.l_max * nq2, f.s.l_min * np2);
}

Metric to_unit_frame(const Metric& m1, const Metric& mk) noexcept {
  const Metric w = metric_inv_sqrt(m1);
  const Metric out = w * mk * w;
  return symmetric(out(0, 0), 0.5 * (out(0, 1) + out(1, 0)), out(1, 1));
}

// --- Section 4.3 ------------------------------------------------------------------------------

Metric interpolate(std::span<const Metric> metrics, std::span<const double> weights) {
  check_weights(metrics, weights, /*allow_negative=*/false);
  // Proportional metrics in closed form: Def 4.7 adds radii along directions that reduce both, and
  // for M_i = M / s_i^2 every direction does, so the result is M / (sum_i w_i s_i)^2. Two cases are
  // exact to detect: all isotropic (M = I, s_i = h_i) and all equal (s_i = 1). A background mesh
  // of an isotropic or uniform spacing interpolates this way at every point (the two reduced-frame
  // sums cost two eigen-decompositions each: 8 % of the pipeline on the 1e6-triangle square).
  bool isotropic = true, equal = true;
  const Metric& first = metrics[0];
  for (const Metric& m : metrics) {
    isotropic = isotropic && m(0, 1) == 0.0 && m(1, 0) == 0.0 && m(0, 0) == m(1, 1);
    equal = equal && m == first;
  }
  if (equal || isotropic) {
    double r = 0.0;  // sum of w_i s_i
    for (std::size_t i = 0; i < metrics.size(); ++i) r += weights[i] * (equal ? 1.0 : 1.0 / std::sqrt(metrics[i](0, 0)));
    return equal ? Metric(first / (r * r)) : Metric(Metric::Identity() / (r * r));
  }
  Metric acc;
  bool have = false;
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    if (weights[i] == 0.0) continue;
    const Metric term = metrics[i] / (weights[i] * weights[i]);  // Def 4.4 with beta = alpha_i
    acc = have ? sum(acc, term) : term;
    have = true;
  }
  return acc;
}

Metric interpolate_log_euclidean(std::span<const Metric> metrics, std::span<const double> weights) {
  check_weights(metrics, weights, /*allow_negative=*/true);
  Metric acc = Metric::Zero();
  for (std::size_t i = 0; i < metrics.size(); ++i) acc += weights[i] * metric_log(metrics[i]);
  return metric_exp(acc);
}

// --- Section 4.1: angles and areas ------------------------------------------------------------

std::array<double, 2> metric_angle_coordinates(const Vec2& r, const Vec2& p, const Vec2& q, const Metric& m_r) noexcept {
  const Vec2 u = p - r, v = q - r;
  if (u.isZero(0.0) || v.isZero(0.0)) return {0.0, 1.0};
  const double dot = u.dot(m_r * v);
  const double cross = diff_of_products(u.x(), v.y(), u.y(), v.x());
  return {std::sqrt(metric_det(m_r)) * std::abs(cross), dot};
}

double metric_angle(const Vec2& r, const Vec2& p, const Vec2& q, const Metric& m_r) noexcept {
  const std::array<double, 2> yx = metric_angle_coordinates(r, p, q, m_r);
  return std::atan2(yx[0], yx[1]);
}

double metric_triangle_area(const Vec2& p, const Vec2& q, const Vec2& r, const Metric& mp,
                            const Metric& mq, const Metric& mr) noexcept {
  const Metric avg = (mp + mq + mr) / 3.0;
  const Vec2 a = p - r, b = q - r;
  return 0.5 * std::sqrt(metric_det(avg)) * diff_of_products(a.x(), b.y(), a.y(), b.x());
}

}  // namespace bitemesh
