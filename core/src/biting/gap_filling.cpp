// SPDX-License-Identifier: BSD-3-Clause
// Gap filling after triangulation (see biter.hpp): midpoints of long edges, kept apart from every
// packing point by a minimum metric distance.
#include <algorithm>
#include <cmath>
#include <map>

#include "bitemesh/core/biting/gap_filling.hpp"
#include "bitemesh/core/algebra/ellipse.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/index/box_tree.hpp"
#include "biting/stars.hpp"

namespace bitemesh {
namespace {

index::Box box_of(const Vec2& x, const Metric& m, double radius) {
  const Vec2 h = ellipse_half_extents(m, radius);
  return {{x.x() - h.x(), x.y() - h.y()}, {x.x() + h.x(), x.y() + h.y()}};
}

}  // namespace

std::size_t fill_gaps(Packing& packing, const Domain& domain, const MetricField& spacing,
                      std::span<const std::array<std::uint32_t, 3>> t2v, const GapOptions& options,
                      std::span<const std::uint8_t> frozen_segments) {
  if (!(options.max_length > 0.0) || !(options.min_distance > 0.0) || options.min_distance * 2.0 > options.max_length)
    throw InvalidInput("gap filling needs 0 < 2 min_distance <= max_length", {{}, 0, "gap options"});
  const std::size_t n0 = packing.size();
  // Boundary edges: consecutive chain points, by segment.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::int32_t> chain_edge;
  for (std::size_t s = 0; s + 1 < packing.chain_offsets.size(); ++s)
    for (std::uint32_t i = packing.chain_offsets[s]; i + 1 < packing.chain_offsets[s + 1]; ++i) {
      const std::uint32_t a = packing.chain_points[i], b = packing.chain_points[i + 1];
      chain_edge[{std::min(a, b), std::max(a, b)}] = static_cast<std::int32_t>(s);
    }
  struct Long {
    double length;
    std::uint32_t a, b;
  };
  std::vector<Long> longs;
  auto consider = [&](std::uint32_t a, std::uint32_t b) {
    if (a >= n0 || b >= n0) return;
    const double l = edge_length(packing.points[a], packing.metrics[a], packing.points[b], packing.metrics[b]);
    if (l > options.max_length) longs.push_back({l, std::min(a, b), std::max(a, b)});
  };
  // Interior edges once each (as a < b in one of their two triangles), boundary edges from the
  // chains; no edge list of the whole mesh is built.
  for (const auto& t : t2v)
    for (int i = 0; i < 3; ++i)
      if (t[i] < t[(i + 1) % 3]) consider(t[i], t[(i + 1) % 3]);
  for (const auto& [edge, seg] : chain_edge) consider(edge.first, edge.second);
  // A seam's edges (frozen) and a required segment's edge stay whole.
  std::erase_if(longs, [&](const Long& e) {
    const auto it = chain_edge.find({e.a, e.b});
    if (it == chain_edge.end()) return false;
    const auto s = static_cast<std::size_t>(it->second);
    return (s < frozen_segments.size() && frozen_segments[s] != 0) || domain.segment_required(s);
  });
  if (longs.empty()) return 0;
  std::sort(longs.begin(), longs.end(), [](const Long& x, const Long& y) {
    return x.length != y.length ? x.length > y.length : (x.a != y.a ? x.a < y.a : x.b < y.b);
  });
  longs.erase(std::unique(longs.begin(), longs.end(), [](const Long& x, const Long& y) { return x.a == y.a && x.b == y.b; }),
              longs.end());
  // The points near a midpoint are those of the stars of its edge's ends (the triangulation is
  // Delaunay-like), and the gap points added so far (a small R-tree of their own).
  const detail::VertexStars stars(n0, t2v);
  const double r = options.min_distance;
  index::BoxTree added;
  std::vector<std::uint32_t> near;
  std::vector<std::pair<std::int32_t, std::uint32_t>> added_on_segment;
  auto too_close = [&](std::uint32_t k, const Vec2& m, const Metric& mm) {
    const Vec2 d = packing.points[k] - m;
    return metric_length(mm, d) < r || metric_length(packing.metrics[k], d) < r;
  };
  for (const Long& e : longs) {
    const Vec2 m = 0.5 * (packing.points[e.a] + packing.points[e.b]);
    const Metric mm = spacing.at(m);
    if (!is_valid_metric(mm)) validate_metric(mm, {domain.source, 0, "spacing at a gap point"});
    bool ok = true;
    for (const std::uint32_t end : {e.a, e.b})
      for (const std::uint32_t t : stars.of(end)) {
        for (const std::uint32_t v : t2v[t])
          if (v < n0 && too_close(v, m, mm)) {
            ok = false;
            break;
          }
        if (!ok) break;
      }
    if (ok) {
      near.clear();
      added.query_box(box_of(m, mm, r), near);
      for (const std::uint32_t k : near)
        if (too_close(k, m, mm)) {
          ok = false;
          break;
        }
    }
    if (!ok) continue;
    const auto it = chain_edge.find({e.a, e.b});
    const std::int32_t seg = it == chain_edge.end() ? -1 : it->second;
    const auto id = static_cast<std::uint32_t>(packing.size());
    packing.points.push_back(m);
    packing.metrics.push_back(mm);
    packing.scale.push_back(r);
    packing.kind.push_back(PointKind::kGap);
    packing.entity.push_back(seg);
    added.insert(id, box_of(m, mm, r));
    if (seg >= 0) added_on_segment.push_back({seg, id});
  }
  // Rebuild the chains with the new boundary points in place (a midpoint sits between its edge's
  // ends, so ordering by the parameter along the segment is enough).
  if (!added_on_segment.empty()) {
    std::vector<std::uint32_t> offsets{0}, points;
    std::sort(added_on_segment.begin(), added_on_segment.end());
    std::size_t k = 0;
    for (std::size_t s = 0; s + 1 < packing.chain_offsets.size(); ++s) {
      const auto& seg = domain.segments[s];
      const Vec2 &p = domain.vertices[seg[0]], &q = domain.vertices[seg[1]];
      std::vector<std::pair<double, std::uint32_t>> chain;
      for (std::uint32_t i = packing.chain_offsets[s]; i < packing.chain_offsets[s + 1]; ++i) {
        const std::uint32_t v = packing.chain_points[i];
        chain.push_back({(packing.points[v] - p).dot(q - p), v});
      }
      for (; k < added_on_segment.size() && added_on_segment[k].first == static_cast<std::int32_t>(s); ++k) {
        const std::uint32_t v = added_on_segment[k].second;
        chain.push_back({(packing.points[v] - p).dot(q - p), v});
      }
      std::sort(chain.begin(), chain.end());
      for (const auto& [u, v] : chain) points.push_back(v);
      offsets.push_back(static_cast<std::uint32_t>(points.size()));
    }
    packing.chain_offsets = std::move(offsets);
    packing.chain_points = std::move(points);
  }
  return packing.size() - n0;
}

}  // namespace bitemesh
