// SPDX-License-Identifier: BSD-3-Clause
// Short-edge collapse after triangulation (see edge_collapse.hpp).
#include "bitemesh/core/biting/edge_collapse.hpp"

#include <algorithm>
#include <cmath>

#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/algebra/predicates.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "biting/edge_measure.hpp"
#include "biting/stars.hpp"

namespace bitemesh {
namespace {

bool is_free(const Packing& p, std::uint32_t v) {
  return p.kind[v] == PointKind::kInterior || (p.kind[v] == PointKind::kGap && p.entity[v] < 0);
}

struct Short {
  double length;
  std::uint32_t a, b;
};

}  // namespace

std::vector<EdgeCollapse> plan_edge_collapses(const Packing& packing, const Domain& domain, const MetricField& spacing,
                                              std::span<const std::array<std::uint32_t, 3>> t2v, const CollapseOptions& options,
                                              CollapseReport* counts) {
  CollapseReport report;
  std::vector<EdgeCollapse> plan;
  if (!(options.min_length >= 0.0) || !(options.max_length > options.min_length) || !(options.min_quality <= 1.0))
    throw InvalidInput("edge collapse needs 0 <= min_length < max_length and min_quality <= 1", {{}, 0, "collapse options"});
  if (options.min_length == 0.0) return plan;
  const std::size_t n = packing.size();
  detail::EdgeMeasure length(spacing, domain);
  std::vector<Short> shorts;
  for (const auto& t : t2v)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = t[i], b = t[(i + 1) % 3];
      // Each interior edge once (a < b in one of its two triangles); an edge with a free end is
      // interior, since the boundary's edges join boundary points.
      if (a > b || a >= n || b >= n || !(is_free(packing, a) || is_free(packing, b))) continue;
      const double l = edge_length(packing.points[a], packing.metrics[a], packing.points[b], packing.metrics[b]);
      if (l >= options.min_length * 1.25) continue;  // not measured again 25 % over the threshold
      const double ls = length(packing.points[a], packing.metrics[a], packing.points[b], packing.metrics[b]);
      if (ls < options.min_length) shorts.push_back({ls, a, b});
    }
  report.short_edges = shorts.size();
  if (counts) *counts = report;
  if (shorts.empty()) return plan;
  std::sort(shorts.begin(), shorts.end(), [](const Short& x, const Short& y) {
    return x.length != y.length ? x.length < y.length : (x.a != y.a ? x.a < y.a : x.b < y.b);
  });

  const detail::VertexStars stars(n, t2v);
  std::vector<std::uint8_t> locked(n, 0);
  std::vector<std::uint32_t> around;  // the triangles of both stars
  auto triangle_q = [&](const Vec2& p, const Vec2& q, const Vec2& r, const Metric& mp, const Metric& mq,
                        const Metric& mr) { return triangle_quality(p, q, r, (mp + mq + mr) / 3.0); };
  // Whether the triangles around ab, with `m` applied, are acceptable.
  auto acceptable = [&](const EdgeCollapse& m, std::uint32_t a, std::uint32_t b) {
    double q_before = 1.0, q_after = 1.0;
    for (const std::uint32_t t : around) {
      const auto& tri = t2v[t];
      if (tri[0] >= n || tri[1] >= n || tri[2] >= n) return false;  // a triangle off the packing
      q_before = std::min(q_before, triangle_q(packing.points[tri[0]], packing.points[tri[1]], packing.points[tri[2]],
                                               packing.metrics[tri[0]], packing.metrics[tri[1]], packing.metrics[tri[2]]));
      const bool has_a = tri[0] == a || tri[1] == a || tri[2] == a;
      const bool has_b = tri[0] == b || tri[1] == b || tri[2] == b;
      if (has_a && has_b) continue;  // collapses with the edge
      std::array<Vec2, 3> p;
      std::array<Metric, 3> mm;
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t v = tri[i];
        const bool moved = v == a || v == b;
        p[i] = moved ? m.to : packing.points[v];
        mm[i] = moved ? m.metric : packing.metrics[v];
        if (moved) {
          for (int j = 1; j < 3; ++j) {
            const std::uint32_t w = tri[(i + j) % 3];
            if (length(m.to, m.metric, packing.points[w], packing.metrics[w]) > options.max_length) return false;
          }
        }
      }
      if (orient2d(p[0], p[1], p[2]) <= 0) return false;
      q_after = std::min(q_after, triangle_q(p[0], p[1], p[2], mm[0], mm[1], mm[2]));
    }
    return q_after >= std::min(q_before, options.min_quality);
  };
  // The link condition: a and b have exactly two common neighbours, the vertices opposite their
  // edge, or the collapse would fold the triangulation.
  std::vector<std::uint32_t> ring_a, ring_b;
  auto ring = [&](std::uint32_t v, std::vector<std::uint32_t>& out) {
    out.clear();
    for (const std::uint32_t t : stars.of(v))
      for (const std::uint32_t w : t2v[t])
        if (w != v) out.push_back(w);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  };
  auto link_ok = [&](std::uint32_t a, std::uint32_t b) {
    ring(a, ring_a);
    ring(b, ring_b);
    std::size_t common = 0;
    for (std::size_t i = 0, j = 0; i < ring_a.size() && j < ring_b.size();) {
      if (ring_a[i] < ring_b[j]) ++i;
      else if (ring_b[j] < ring_a[i]) ++j;
      else ++common, ++i, ++j;
    }
    return common == 2;
  };
  for (const Short& e : shorts) {
    if (locked[e.a] || locked[e.b] || !link_ok(e.a, e.b)) continue;
    around.clear();
    std::merge(stars.of(e.a).begin(), stars.of(e.a).end(), stars.of(e.b).begin(), stars.of(e.b).end(),
               std::back_inserter(around));
    around.erase(std::unique(around.begin(), around.end()), around.end());
    std::array<EdgeCollapse, 3> moves;  // the ways of collapsing ab
    std::size_t count = 0;
    if (is_free(packing, e.a) && is_free(packing, e.b)) {
      const Vec2 x = 0.5 * (packing.points[e.a] + packing.points[e.b]);
      const Metric mx = spacing.at(x);
      if (!is_valid_metric(mx)) validate_metric(mx, {domain.source, 0, "spacing at a collapsed edge's midpoint"});
      moves[count++] = {e.a, e.b, x, mx};
    }
    if (is_free(packing, e.b)) moves[count++] = {e.a, e.b, packing.points[e.a], packing.metrics[e.a]};
    if (is_free(packing, e.a)) moves[count++] = {e.b, e.a, packing.points[e.b], packing.metrics[e.b]};
    for (std::size_t i = 0; i < count; ++i) {
      if (!acceptable(moves[i], e.a, e.b)) continue;
      plan.push_back(moves[i]);
      // The collapses share no triangle of their stars: a later one is planned on the
      // triangulation as it was (collapse_edges() needs it).
      for (const std::uint32_t t : around)
        for (const std::uint32_t v : t2v[t]) locked[v] = 1;
      break;
    }
  }
  if (counts) counts->collapsed = plan.size();
  return plan;
}

CollapseReport collapse_short_edges(Packing& packing, const Domain& domain, const MetricField& spacing,
                                    std::span<const std::array<std::uint32_t, 3>> t2v, const CollapseOptions& options) {
  CollapseReport report;
  const std::vector<EdgeCollapse> plan = plan_edge_collapses(packing, domain, spacing, t2v, options, &report);
  if (plan.empty()) return report;
  const std::size_t n = packing.size();
  std::vector<std::uint8_t> gone(n, 0);
  for (const EdgeCollapse& c : plan) {
    packing.points[c.kept] = c.to;
    packing.metrics[c.kept] = c.metric;
    gone[c.gone] = 1;
  }
  // Remove the collapsed points (free points: never on a chain); the others keep their order.
  std::vector<std::uint32_t> index(n);
  std::uint32_t k = 0;
  for (std::size_t v = 0; v < n; ++v) index[v] = gone[v] ? Packing::kRemoved : k++;
  packing.remove_points(index);
  return report;
}

}  // namespace bitemesh
