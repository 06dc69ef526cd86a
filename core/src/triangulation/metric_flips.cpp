// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/triangulation/metric_flips.hpp"

#include <algorithm>
#include <cmath>
#include <vector>
#include <limits>
#include <string>

#include "bitemesh/core/quality/quality.hpp"
#include "triangulation/triangulation_editor.hpp"

namespace bitemesh {
namespace {

// alpha_K(x)^2 = |x - c|^2 / r^2 for the circumcircle (c, r) of triangle abc; +inf if abc is flat.
// Squared, so that the test alpha >= rho takes no square root (rho_locally_delaunay was 12 % of
// the 1e6-triangle square's pipeline with two norms per alpha, perf).
double alpha_squared(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& x) {
  const Vec2 ab = b - a, ac = c - a;
  const double d = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (d == 0.0) return std::numeric_limits<double>::infinity();
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Vec2 centre = a + Vec2(ac.y() * ab2 - ab.y() * ac2, ab.x() * ac2 - ac.x() * ab2) / d;
  return (x - centre).squaredNorm() / (a - centre).squaredNorm();
}

}  // namespace

bool rho_locally_delaunay(const Vec2& p, const Vec2& q, const Vec2& r, const Vec2& s, const Metric& m_avg, double rho) {
  // Any map h with h^T h = M gives the same metric circumcircles up to a rotation, and alpha is a
  // ratio of distances: the Cholesky factor costs two square roots where M^{1/2} costs an
  // eigendecomposition. (M is SPD, so both pivots are positive.)
  const double l11 = std::sqrt(m_avg(0, 0)), l12 = m_avg(0, 1) / l11;
  const double l22 = std::sqrt(std::max(m_avg(1, 1) - l12 * l12, 0.0));
  Metric h;
  h << l11, l12, 0.0, l22;
  const Vec2 P = h * p, Q = h * q, R = h * r, S = h * s;
  const double rho2 = rho * rho;
  return alpha_squared(P, Q, S, R) >= rho2 && alpha_squared(P, Q, R, S) >= rho2;
}

FlipReport metric_flips(ConstrainedTriangulation& ct, std::span<const Metric> metrics, const FlipOptions& o,
                        std::span<const std::uint32_t> start, const Executor* executor,
                        std::vector<std::uint32_t>* flipped_triangles) {
  if (metrics.size() != ct.tri.vertices.size())
    throw InvalidInput("metric flips got " + std::to_string(metrics.size()) + " metrics for " +
                           std::to_string(ct.tri.vertices.size()) + " vertices",
                       {{}, 0, "metric flips"});
  if (!(o.rho > 0.0 && o.rho <= 1.0)) throw InvalidInput("rho must be in (0, 1]", {{}, 0, "metric flips"});
  detail::Editor ed(ct);
  FlipReport rep;
  auto check = [&](std::uint32_t t, int i, std::uint32_t& u_out, int& j_out) {
    const std::uint32_t u = ed.neighbour(t, i);
    u_out = u;
    if (u == detail::kNone || ed.constrained(t, i)) return true;
    int j = 0;
    while (ed.neighbour(u, j) != t) ++j;
    j_out = j;
    const std::uint32_t r = ed.vertex(t, i), p = ed.vertex(t, detail::next(i)), q = ed.vertex(t, detail::prev(i)),
                        s = ed.vertex(u, j);
    const Metric avg = 0.25 * (metrics[p] + metrics[q] + metrics[r] + metrics[s]);
    return rho_locally_delaunay(ed.point(p), ed.point(q), ed.point(r), ed.point(s), avg, o.rho);
  };
  // Pass 1 checks every edge once (from the triangle of lower index). A later pass checks only the
  // edges of the triangles that the previous pass flipped (a flip changes the quadrilaterals of
  // exactly those six edges), so the work after the first pass is proportional to the flips.
  const auto nt = static_cast<std::uint32_t>(ed.triangle_count());
  std::vector<std::uint32_t> current, next;
  std::vector<std::uint8_t> queued(nt, 0);
  bool first = start.empty();  // every triangle: each edge once, from its lower-index triangle
  if (first) {
    current.reserve(nt);
    for (std::uint32_t t = 0; t < nt; ++t) current.push_back(t);
  } else {
    for (const std::uint32_t t : start)
      if (t >= nt) throw InvalidInput("metric flips: start triangle " + std::to_string(t) + " does not exist", {{}, 0, "metric flips"});
    current.assign(start.begin(), start.end());
    std::sort(current.begin(), current.end());
    current.erase(std::unique(current.begin(), current.end()), current.end());
  }
  for (rep.passes = 1; rep.passes <= o.max_passes; ++rep.passes) {
    std::size_t flipped = 0;
    next.clear();
    for (const std::uint32_t t : current) queued[t] = 0;
    for (const std::uint32_t t : current)
      for (int i = 0; i < 3; ++i) {
        if (first && ed.neighbour(t, i) != detail::kNone && ed.neighbour(t, i) < t) continue;
        std::uint32_t u = 0;
        int j = 0;
        if (check(t, i, u, j)) continue;
        if (!ed.flippable(t, i)) continue;  // non-convex: flipping would invert a triangle
        ed.flip(t, i);
        ++flipped;
        if (flipped_triangles) {
          flipped_triangles->push_back(t);
          flipped_triangles->push_back(u);
        }
        for (const std::uint32_t w : {t, u})
          if (!queued[w]) {
            queued[w] = 1;
            next.push_back(w);
          }
      }
    first = false;
    rep.flips += flipped;
    if (flipped == 0) {
      rep.converged = true;
      break;
    }
    std::sort(next.begin(), next.end());  // a deterministic order, independent of the flip order
    std::swap(current, next);
  }
  rep.passes = std::min(rep.passes, o.max_passes);
  if (!o.count_edges) return rep;
  const FlipReport count = count_rho_delaunay_edges(ct, metrics, o.rho, executor);
  rep.interior_edges = count.interior_edges;
  rep.rho_delaunay_edges = count.rho_delaunay_edges;
  return rep;
}

std::size_t quality_flips(ConstrainedTriangulation& ct, std::span<const Metric> metrics, double below, int max_passes) {
  if (metrics.size() != ct.tri.vertices.size())
    throw InvalidInput("quality flips got " + std::to_string(metrics.size()) + " metrics for " +
                           std::to_string(ct.tri.vertices.size()) + " vertices",
                       {{}, 0, "quality flips"});
  detail::Editor ed(ct);
  const auto nt = static_cast<std::uint32_t>(ed.triangle_count());
  // Q in the mean of the corners' metrics, as the quality report takes it (and mmg2d's).
  auto q_of = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    return triangle_quality(ed.point(a), ed.point(b), ed.point(c), (metrics[a] + metrics[b] + metrics[c]) / 3.0);
  };
  std::vector<std::uint32_t> current, next;
  for (std::uint32_t t = 0; t < nt; ++t)
    if (q_of(ed.vertex(t, 0), ed.vertex(t, 1), ed.vertex(t, 2)) < below) current.push_back(t);
  std::vector<std::uint8_t> queued(nt, 0);
  std::size_t flips = 0;
  for (int pass = 0; pass < max_passes && !current.empty(); ++pass) {
    next.clear();
    for (const std::uint32_t t : current) queued[t] = 0;
    for (const std::uint32_t t : current) {
      for (int i = 0; i < 3; ++i) {
        const double qt = q_of(ed.vertex(t, 0), ed.vertex(t, 1), ed.vertex(t, 2));
        if (!(qt < below)) break;
        if (!ed.flippable(t, i)) continue;  // a hull edge, a constrained one, or a non-convex pair
        const std::uint32_t u = ed.neighbour(t, i);
        int j = 0;
        while (ed.neighbour(u, j) != t) ++j;
        // t = (r, p, q) with the edge pq opposite r; u holds q, p and s. Flipped: (r, p, s), (r, s, q).
        const std::uint32_t r = ed.vertex(t, i), p = ed.vertex(t, detail::next(i)), q = ed.vertex(t, detail::prev(i)),
                            s = ed.vertex(u, j);
        const double now = std::min(qt, q_of(ed.vertex(u, 0), ed.vertex(u, 1), ed.vertex(u, 2)));
        const double after = std::min(q_of(r, p, s), q_of(r, s, q));
        if (!(after > now + 1e-3)) continue;
        ed.flip(t, i);
        ++flips;
        for (const std::uint32_t w : {t, u})
          if (!queued[w]) queued[w] = 1, next.push_back(w);
      }
    }
    std::sort(next.begin(), next.end());  // a deterministic order
    std::swap(current, next);
  }
  return flips;
}

FlipReport count_rho_delaunay_edges(const ConstrainedTriangulation& ct, std::span<const Metric> metrics, double rho,
                                    const Executor* executor, std::span<const std::uint32_t> triangles,
                                    std::span<const std::uint8_t> in_set) {
  const Triangulation& tri = ct.tri;
  // By chunks of triangles (read only, so any executor gives the same numbers). An edge between two
  // triangles of the set is counted from the lower one.
  constexpr std::size_t kChunk = 16384;
  const bool all = triangles.empty();
  const std::size_t n = all ? tri.t2v.size() : triangles.size();
  std::vector<std::array<std::size_t, 2>> counts(chunk_count(n, kChunk), {0, 0});
  for_chunks(executor, n, kChunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const auto t = all ? static_cast<std::uint32_t>(k) : triangles[k];
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t u = tri.t2t[t][i];
        if (u == Triangulation::kNone || ct.t2c[t][i] || ((all || in_set[u]) && u < t)) continue;
        int j = 0;
        while (tri.t2t[u][j] != t) ++j;
        const std::uint32_t r = tri.t2v[t][i], p = tri.t2v[t][(i + 1) % 3], q = tri.t2v[t][(i + 2) % 3], s = tri.t2v[u][j];
        ++counts[c][0];
        counts[c][1] += rho_delaunay_edge(tri.vertices[p], tri.vertices[q], tri.vertices[r], tri.vertices[s], metrics[p],
                                          metrics[q], metrics[r], metrics[s], rho);
      }
    }
  });
  FlipReport rep;
  for (const auto& c : counts) {
    rep.interior_edges += c[0];
    rep.rho_delaunay_edges += c[1];
  }
  return rep;
}

}  // namespace bitemesh
