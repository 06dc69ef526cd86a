// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/domain/domain.hpp"

#include "bitemesh/core/triangulation/cdt.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>

#include "bitemesh/core/algebra/predicates.hpp"
#include "bitemesh/index/box_tree.hpp"

namespace bitemesh {
namespace {

std::string fmt_point(const Vec2& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g)", p.x(), p.y());
  return buf;
}

std::size_t line_of(const std::vector<std::size_t>& lines, std::size_t i) {
  return i < lines.size() ? lines[i] : 0;
}

// Adds a closed polygon loop through `points` with one marker.
void add_loop(Domain& d, const std::vector<Vec2>& points, int marker) {
  const auto first = static_cast<std::uint32_t>(d.vertices.size());
  const auto n = static_cast<std::uint32_t>(points.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    d.vertices.push_back(points[i]);
    d.vertex_markers.push_back(marker);
    d.segments.push_back({first + i, first + (i + 1) % n});
    d.segment_markers.push_back(marker);
  }
}

std::vector<Vec2> circle(double r, int n) {
  std::vector<Vec2> p;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * M_PI * i / n;
    p.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  return p;
}

// ---------------------------------------------------------------------------------------------
// Validation helpers

// Union-find over vertices, for the connected components of the segment graph.
struct Components {
  std::vector<std::uint32_t> parent;
  explicit Components(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  void join(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
};

// Half-plane of a direction for the angular order: 0 for angles in [0, pi), 1 for [pi, 2 pi).
int half(const Vec2& from, const Vec2& to) {
  return (to.y() < from.y() || (to.y() == from.y() && to.x() < from.x())) ? 1 : 0;
}

// Segment adjacency sorted counter-clockwise around each vertex, by exact comparisons.
struct Star {
  std::vector<std::uint32_t> offset;  // neighbours of v: entries [offset[v], offset[v+1])
  std::vector<std::uint32_t> to;      // neighbour vertex
  std::vector<std::uint32_t> seg;     // segment index

  Star(const Domain& d) {
    const std::size_t nv = d.vertices.size();
    offset.assign(nv + 1, 0);
    for (const auto& s : d.segments) {
      ++offset[s[0] + 1];
      ++offset[s[1] + 1];
    }
    std::partial_sum(offset.begin(), offset.end(), offset.begin());
    to.resize(offset[nv]);
    seg.resize(offset[nv]);
    std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
    for (std::uint32_t s = 0; s < d.segments.size(); ++s) {
      const auto [a, b] = d.segments[s];
      to[fill[a]] = b, seg[fill[a]++] = s;
      to[fill[b]] = a, seg[fill[b]++] = s;
    }
    std::vector<std::uint32_t> idx;
    for (std::uint32_t v = 0; v < nv; ++v) {
      const Vec2& c = d.vertices[v];
      idx.resize(offset[v + 1] - offset[v]);
      std::iota(idx.begin(), idx.end(), offset[v]);
      std::sort(idx.begin(), idx.end(), [&](std::uint32_t i, std::uint32_t j) {
        const Vec2 &p = d.vertices[to[i]], &q = d.vertices[to[j]];
        const int hp = half(c, p), hq = half(c, q);
        if (hp != hq) return hp < hq;
        return orient2d(c, p, q) > 0;
      });
      std::vector<std::uint32_t> t2, s2;
      for (std::uint32_t i : idx) t2.push_back(to[i]), s2.push_back(seg[i]);
      std::copy(t2.begin(), t2.end(), to.begin() + offset[v]);
      std::copy(s2.begin(), s2.end(), seg.begin() + offset[v]);
    }
  }
  std::uint32_t degree(std::uint32_t v) const { return offset[v + 1] - offset[v]; }
  // Position of neighbour u in v's list.
  std::uint32_t position(std::uint32_t v, std::uint32_t u) const {
    for (std::uint32_t i = offset[v]; i < offset[v + 1]; ++i)
      if (to[i] == u) return i - offset[v];
    return 0;
  }
};

// The outer face of every connected component, as closed walks of vertex indices (a segment in the
// outer face that has the outer face on both sides is walked twice, once each way).
std::vector<std::vector<std::uint32_t>> outer_walks(const Domain& d, const Star& star) {
  const std::size_t nv = d.vertices.size();
  Components comp(nv);
  for (const auto& s : d.segments) comp.join(s[0], s[1]);
  // Lowest (then leftmost) vertex of each component that has a segment.
  std::vector<std::int64_t> lowest(nv, -1);
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (star.degree(v) == 0) continue;
    const std::uint32_t r = comp.find(v);
    const Vec2& p = d.vertices[v];
    if (lowest[r] < 0) {
      lowest[r] = v;
      continue;
    }
    const Vec2& q = d.vertices[static_cast<std::size_t>(lowest[r])];
    if (p.y() < q.y() || (p.y() == q.y() && p.x() < q.x())) lowest[r] = v;
  }
  std::vector<std::vector<std::uint32_t>> walks;
  for (std::uint32_t r = 0; r < nv; ++r) {
    if (lowest[r] < 0) continue;
    const auto v0 = static_cast<std::uint32_t>(lowest[r]);
    // All neighbours of v0 are in [0, pi); the last one counter-clockwise has the outer face
    // (which contains the downward direction) on its left.
    const std::uint32_t first = star.to[star.offset[v0 + 1] - 1];
    std::vector<std::uint32_t> walk{v0};
    std::uint32_t u = v0, v = first;
    const std::size_t limit = 2 * d.segments.size() + 2;
    while (walk.size() <= limit) {
      walk.push_back(v);
      // Keep the face on the left: leave v by the first neighbour clockwise from u.
      const std::uint32_t k = star.position(v, u), deg = star.degree(v);
      const std::uint32_t w = star.to[star.offset[v] + (k + deg - 1) % deg];
      u = v;
      v = w;
      if (u == v0 && v == first) break;
    }
    walks.push_back(std::move(walk));
  }
  return walks;
}

// Crossing parity of p against a closed walk: +1 inside, 0 outside, -1 on the walk. Exact.
int walk_parity(const Domain& d, const std::vector<std::uint32_t>& walk, const Vec2& p) {
  bool inside = false;
  for (std::size_t i = 0; i + 1 < walk.size(); ++i) {
    const Vec2 &a = d.vertices[walk[i]], &b = d.vertices[walk[i + 1]];
    const int o = orient2d(a, b, p);
    if (o == 0 && std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
        std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y()))
      return -1;
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const bool upward = b.y() > a.y();
      if ((upward && o > 0) || (!upward && o < 0)) inside = !inside;
    }
  }
  return inside ? 1 : 0;
}

bool on_closed_segment(const Vec2& q, const Vec2& a, const Vec2& b) {
  return orient2d(a, b, q) == 0 && std::min(a.x(), b.x()) <= q.x() && q.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= q.y() && q.y() <= std::max(a.y(), b.y());
}

// A uniform grid of buckets over the bounding box, holding segment indices by bounding box.
struct BucketGrid {
  Vec2 lo, cell;
  int nx = 1, ny = 1;
  std::vector<std::vector<std::uint32_t>> buckets;

  BucketGrid(const Domain& d) {
    lo = d.vertices[0];
    Vec2 hi = lo;
    for (const Vec2& p : d.vertices) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const int g = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(d.segments.size()))), 1, 1024);
    nx = ny = g;
    cell = ((hi - lo) / g).cwiseMax(Vec2::Constant(1e-300));
    buckets.resize(static_cast<std::size_t>(nx) * ny);
    for (std::uint32_t s = 0; s < d.segments.size(); ++s) {
      const Vec2 &a = d.vertices[d.segments[s][0]], &b = d.vertices[d.segments[s][1]];
      const auto [i0, j0] = cell_of(a.cwiseMin(b));
      const auto [i1, j1] = cell_of(a.cwiseMax(b));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) buckets[static_cast<std::size_t>(j) * nx + i].push_back(s);
    }
  }
  std::pair<int, int> cell_of(const Vec2& p) const {
    const Vec2 f = (p - lo).cwiseQuotient(cell);
    return {std::clamp(static_cast<int>(f.x()), 0, nx - 1), std::clamp(static_cast<int>(f.y()), 0, ny - 1)};
  }
};

void check_pair(const Domain& d, std::uint32_t s, std::uint32_t t) {
  const auto [p1, p2] = d.segments[s];
  const auto [q1, q2] = d.segments[t];
  const Vec2 &a = d.vertices[p1], &b = d.vertices[p2], &c = d.vertices[q1], &e = d.vertices[q2];
  const std::string both = "segments " + std::to_string(s) + " and " + std::to_string(t);
  const std::size_t tline = line_of(d.segment_lines, t);
  const std::string other = tline ? " (line " + std::to_string(tline) + ")" : "";
  // Sharing a vertex: they may only overlap, when collinear and on the same side of it.
  const bool shared = p1 == q1 || p1 == q2 || p2 == q1 || p2 == q2;
  if (shared) {
    const std::uint32_t v = (p1 == q1 || p1 == q2) ? p1 : p2;
    const Vec2& x = d.vertices[v];
    const Vec2& ao = d.vertices[v == p1 ? p2 : p1];
    const Vec2& co = d.vertices[(q1 == v) ? q2 : q1];
    if ((p1 == q1 && p2 == q2) || (p1 == q2 && p2 == q1))
      throw InvalidDomain(both + other + " join the same two vertices", d.segment_location(s));
    if (orient2d(ao, x, co) == 0) {
      const bool same_side = (ao.x() != x.x()) ? ((ao.x() > x.x()) == (co.x() > x.x()))
                                               : ((ao.y() > x.y()) == (co.y() > x.y()));
      if (same_side)
        throw InvalidDomain(both + other + " overlap along a piece of line from vertex " +
                                std::to_string(v) + " " + fmt_point(x),
                            d.segment_location(s));
    }
    return;
  }
  const int o1 = orient2d(a, b, c), o2 = orient2d(a, b, e), o3 = orient2d(c, e, a), o4 = orient2d(c, e, b);
  if (o1 * o2 < 0 && o3 * o4 < 0)
    throw InvalidDomain(both + other + " cross", d.segment_location(s));
  auto touches = [&](std::uint32_t v, const Vec2& q, const Vec2& x, const Vec2& y, std::uint32_t seg) {
    if (on_closed_segment(q, x, y))
      throw InvalidDomain("vertex " + std::to_string(v) + " " + fmt_point(q) + " lies in the interior of segment " +
                              std::to_string(seg) + "; split the segment there",
                          d.vertex_location(v));
  };
  touches(q1, c, a, b, s);
  touches(q2, e, a, b, s);
  touches(p1, a, c, e, t);
  touches(p2, b, c, e, t);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

InputLocation Domain::vertex_location(std::size_t v) const {
  return {source, line_of(vertex_lines, v), "vertex " + std::to_string(v)};
}
InputLocation Domain::segment_location(std::size_t s) const {
  return {source, line_of(segment_lines, s), "segment " + std::to_string(s)};
}
InputLocation Domain::hole_location(std::size_t h) const {
  return {source, line_of(hole_lines, h), "hole " + std::to_string(h)};
}

bool enclosed_by_segments(const Domain& d, const Vec2& p) {
  const Star star(d);
  for (const auto& walk : outer_walks(d, star))
    if (walk_parity(d, walk, p) != 0) return true;
  return false;
}

void validate_domain(const Domain& d) {
  const InputLocation whole{d.source, 0, ""};
  if (d.vertices.empty()) throw InvalidDomain("empty domain: no vertices", whole);
  if (d.segments.empty()) throw InvalidDomain("empty domain: no segments bound it", whole);
  if (!d.segment_curves.empty() && d.segment_curves.size() != d.segments.size())
    throw InvalidDomain("curve ids are given for " + std::to_string(d.segment_curves.size()) + " of " +
                            std::to_string(d.segments.size()) + " segments",
                        whole);
  if (!d.required_segments.empty() && d.required_segments.size() != d.segments.size())
    throw InvalidDomain("required-segment flags are given for " + std::to_string(d.required_segments.size()) + " of " +
                            std::to_string(d.segments.size()) + " segments",
                        whole);
  const std::size_t nv = d.vertices.size();
  for (const Domain::SizePoint& sp : d.size_points)
    if (!(sp.size > 0.0 && std::isfinite(sp.size) && sp.at.allFinite()))
      throw InvalidDomain("a size point needs a finite position and a positive finite size", whole);
  for (std::size_t v = 0; v < nv; ++v)
    if (!d.vertices[v].allFinite())
      throw InvalidDomain("coordinates are not finite", d.vertex_location(v));
  for (std::size_t s = 0; s < d.segments.size(); ++s) {
    const auto [a, b] = d.segments[s];
    if (a >= nv || b >= nv)
      throw InvalidDomain("refers to vertex " + std::to_string(std::max(a, b)) + " of " + std::to_string(nv),
                          d.segment_location(s));
    if (a == b) throw InvalidDomain("has zero length: both ends are vertex " + std::to_string(a), d.segment_location(s));
  }
  // Duplicate positions.
  std::vector<std::uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0u);
  auto less = [&](std::uint32_t i, std::uint32_t j) {
    const Vec2 &p = d.vertices[i], &q = d.vertices[j];
    return p.x() < q.x() || (p.x() == q.x() && (p.y() < q.y() || (p.y() == q.y() && i < j)));
  };
  std::sort(order.begin(), order.end(), less);
  for (std::size_t k = 0; k + 1 < nv; ++k)
    if (d.vertices[order[k]] == d.vertices[order[k + 1]])
      throw InvalidDomain("duplicates vertex " + std::to_string(order[k]) + " at " + fmt_point(d.vertices[order[k]]),
                          d.vertex_location(order[k + 1]));
  // Crossings, overlaps, vertices inside segments: test each pair once, in the first bucket that
  // both segments' boxes share.
  const BucketGrid grid(d);
  for (std::size_t b = 0; b < grid.buckets.size(); ++b) {
    const auto& bucket = grid.buckets[b];
    const int bi = static_cast<int>(b % grid.nx), bj = static_cast<int>(b / grid.nx);
    for (std::size_t x = 0; x < bucket.size(); ++x)
      for (std::size_t y = x + 1; y < bucket.size(); ++y) {
        const std::uint32_t s = bucket[x], t = bucket[y];
        auto box_lo = [&](std::uint32_t q) {
          return grid.cell_of(d.vertices[d.segments[q][0]].cwiseMin(d.vertices[d.segments[q][1]]));
        };
        const auto [si, sj] = box_lo(s);
        const auto [ti, tj] = box_lo(t);
        if (std::max(si, ti) != bi || std::max(sj, tj) != bj) continue;  // tested in another bucket
        check_pair(d, std::min(s, t), std::max(s, t));
      }
  }
  // Vertices that belong to no segment must not lie on one either.
  const Star star(d);
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (star.degree(v) != 0) continue;
    const auto [i, j] = grid.cell_of(d.vertices[v]);
    for (std::uint32_t s : grid.buckets[static_cast<std::size_t>(j) * grid.nx + i]) {
      const Vec2 &a = d.vertices[d.segments[s][0]], &b = d.vertices[d.segments[s][1]];
      if (on_closed_segment(d.vertices[v], a, b))
        throw InvalidDomain("vertex " + std::to_string(v) + " " + fmt_point(d.vertices[v]) +
                                " lies in the interior of segment " + std::to_string(s) + "; split the segment there",
                            d.vertex_location(v));
    }
  }
  // Boundaries that do not close: a segment walked both ways by its component's outer face has the
  // outside on both sides, unless another component encloses it.
  const auto walks = outer_walks(d, star);
  for (std::size_t w = 0; w < walks.size(); ++w) {
    const auto& walk = walks[w];
    std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
    for (std::size_t i = 0; i + 1 < walk.size(); ++i) directed.emplace_back(walk[i], walk[i + 1]);
    std::sort(directed.begin(), directed.end());
    // The first segment of the walk that is walked both ways, if any. One per component suffices:
    // a component partly inside and partly outside another would cross it, which is caught above.
    std::size_t twice = walk.size();
    for (std::size_t i = 0; i + 1 < walk.size() && twice == walk.size(); ++i)
      if (std::binary_search(directed.begin(), directed.end(), std::pair{walk[i + 1], walk[i]})) twice = i;
    if (twice == walk.size()) continue;
    const std::uint32_t a = walk[twice], b = walk[twice + 1];
    const Vec2 mid = 0.5 * (d.vertices[a] + d.vertices[b]);
    bool enclosed = false;
    for (std::size_t o = 0; o < walks.size() && !enclosed; ++o) enclosed = o != w && walk_parity(d, walks[o], mid) == 1;
    if (enclosed) continue;  // an inner structure (cracks, constraint lines) inside the domain
    for (std::uint32_t v : walk)
      if (star.degree(v) == 1)
        throw InvalidDomain("the boundary does not close: an open chain of segments ends at vertex " +
                                std::to_string(v) + " " + fmt_point(d.vertices[v]),
                            d.vertex_location(v));
    throw InvalidDomain("lies outside the domain: it bounds no region",
                        d.segment_location(star.seg[star.offset[a] + star.position(a, b)]));
  }
  for (std::size_t h = 0; h < d.holes.size(); ++h) {
    const Vec2& p = d.holes[h];
    for (std::size_t s = 0; s < d.segments.size(); ++s)
      if (on_closed_segment(p, d.vertices[d.segments[s][0]], d.vertices[d.segments[s][1]]))
        throw InvalidDomain("hole seed " + fmt_point(p) + " lies on a segment (segment " + std::to_string(s) + ")",
                            d.hole_location(h));
    bool inside = false;
    for (std::size_t w = 0; w < walks.size() && !inside; ++w) inside = walk_parity(d, walks[w], p) == 1;
    if (!inside) throw InvalidDomain("hole seed " + fmt_point(p) + " lies outside the domain", d.hole_location(h));
  }
  // A seed may eat a whole component (a loop beside the others with its seed inside it; a seed
  // between an outer boundary and an island): its boundary then has the outside on both sides and
  // bounds nothing, and the mesh would silently lack it (found by the pipeline fuzzer). Triangulate
  // the input as the mesher will, eat the outside and the holes, and look for a segment that no
  // remaining triangle borders.
  if (!d.holes.empty()) {
    const ConstrainedTriangulation ct = constrained_delaunay(d.vertices, d.segments, d.holes, true);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    edges.reserve(3 * ct.tri.t2v.size());
    for (const auto& t : ct.tri.t2v)
      for (int i = 0; i < 3; ++i) edges.emplace_back(std::minmax(t[(i + 1) % 3], t[(i + 2) % 3]));
    std::sort(edges.begin(), edges.end());
    for (std::size_t s = 0; s < d.segments.size(); ++s) {
      const auto e = std::minmax(d.segments[s][0], d.segments[s][1]);
      if (std::binary_search(edges.begin(), edges.end(), std::pair{e.first, e.second})) continue;
      throw InvalidDomain("bounds no region: hole seeds remove the regions on both of its sides (put seeds only "
                          "inside inner boundaries)",
                          d.segment_location(s));
    }
  }
  for (std::size_t r = 0; r < d.regions.size(); ++r)
    if (!enclosed_by_segments(d, d.regions[r].point))
      throw InvalidDomain("region point " + fmt_point(d.regions[r].point) + " lies outside the domain",
                          {d.source, 0, "region " + std::to_string(r)});
}

// ---------------------------------------------------------------------------------------------
// DomainInterior

struct DomainInterior::Impl {
  std::vector<Vec2> vertices;
  std::vector<std::array<std::uint32_t, 2>> segments;
  std::vector<std::int32_t> walk_of;   // per segment: the outer walk it lies on, or -1
  std::vector<std::uint8_t> times;     // per segment: how often that walk traverses it (1 or 2)
  std::vector<double> walk_area;       // |signed area| of each outer walk
  std::vector<std::uint8_t> is_hole;   // per walk
  index::BoxTree tree;                 // segment boxes

  // Outer walks enclosing p (odd crossings), or -1 in `on_segment` if p is on a segment.
  void enclosing(const Vec2& p, std::vector<std::int32_t>& out, bool& on_segment) const {
    on_segment = false;
    std::vector<std::uint32_t> cand;
    const double big = std::numeric_limits<double>::max();
    tree.query_box({{p.x(), p.y()}, {big, p.y()}}, cand);
    std::vector<std::pair<std::int32_t, int>> count;  // (walk, crossings)
    for (std::uint32_t s : cand) {
      const Vec2 &a = vertices[segments[s][0]], &b = vertices[segments[s][1]];
      if (on_closed_segment(p, a, b)) {
        on_segment = true;
        return;
      }
      if (walk_of[s] < 0 || (a.y() > p.y()) == (b.y() > p.y())) continue;
      const int o = orient2d(a, b, p);
      const bool upward = b.y() > a.y();
      if (!((upward && o > 0) || (!upward && o < 0))) continue;
      auto it = std::find_if(count.begin(), count.end(), [&](const auto& c) { return c.first == walk_of[s]; });
      if (it == count.end()) count.emplace_back(walk_of[s], times[s]);
      else it->second += times[s];
    }
    out.clear();
    for (const auto& [w, c] : count)
      if (c % 2 == 1) out.push_back(w);
  }

  std::int32_t innermost(const std::vector<std::int32_t>& walks) const {
    std::int32_t best = -1;
    for (std::int32_t w : walks)
      if (best < 0 || walk_area[w] < walk_area[best] || (walk_area[w] == walk_area[best] && w < best)) best = w;
    return best;
  }
};

DomainInterior::DomainInterior(const Domain& d) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.vertices = d.vertices;
  m.segments = d.segments;
  m.walk_of.assign(d.segments.size(), -1);
  m.times.assign(d.segments.size(), 0);
  const Star star(d);
  const auto walks = outer_walks(d, star);
  for (std::size_t w = 0; w < walks.size(); ++w) {
    double area = 0.0;
    for (std::size_t i = 0; i + 1 < walks[w].size(); ++i) {
      const std::uint32_t a = walks[w][i], b = walks[w][i + 1];
      const std::uint32_t s = star.seg[star.offset[a] + star.position(a, b)];
      m.walk_of[s] = static_cast<std::int32_t>(w);
      ++m.times[s];
      area += d.vertices[a].x() * d.vertices[b].y() - d.vertices[b].x() * d.vertices[a].y();
    }
    m.walk_area.push_back(std::abs(0.5 * area));
  }
  std::vector<index::Box> boxes;
  for (const auto& s : d.segments) {
    const Vec2 lo = d.vertices[s[0]].cwiseMin(d.vertices[s[1]]), hi = d.vertices[s[0]].cwiseMax(d.vertices[s[1]]);
    boxes.push_back({{lo.x(), lo.y()}, {hi.x(), hi.y()}});
  }
  m.tree = index::BoxTree(boxes);
  m.is_hole.assign(walks.size(), 0);
  std::vector<std::int32_t> enc;
  for (const Vec2& h : d.holes) {
    bool on = false;
    m.enclosing(h, enc, on);
    const std::int32_t w = m.innermost(enc);
    if (!on && w >= 0) m.is_hole[w] = 1;
  }
}

DomainInterior::~DomainInterior() = default;
DomainInterior::DomainInterior(DomainInterior&&) noexcept = default;
DomainInterior& DomainInterior::operator=(DomainInterior&&) noexcept = default;

int DomainInterior::classify(const Vec2& p) const {
  std::vector<std::int32_t> enc;
  bool on = false;
  impl_->enclosing(p, enc, on);
  if (on) return -1;
  const std::int32_t w = impl_->innermost(enc);
  return w >= 0 && !impl_->is_hole[w] ? 1 : 0;
}

// ---------------------------------------------------------------------------------------------
// Built-in domains

Domain rectangle(double w, double h) {
  if (!(std::isfinite(w) && w > 0 && std::isfinite(h) && h > 0))
    throw InvalidInput("rectangle sides must be finite and positive", {{}, 0, "built-in rectangle"});
  Domain d;
  d.source = "built-in rectangle";
  add_loop(d, {{0, 0}, {w, 0}, {w, h}, {0, h}}, 1);
  return d;
}

Domain unit_square() {
  Domain d = rectangle(1.0, 1.0);
  d.source = "built-in square";
  return d;
}

Domain l_shape() {
  Domain d;
  d.source = "built-in lshape";
  add_loop(d, {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 1);
  return d;
}

Domain annulus(double r_inner, double r_outer, int n_outer) {
  if (!(std::isfinite(r_inner) && r_inner > 0 && std::isfinite(r_outer) && r_outer > r_inner && n_outer >= 3))
    throw InvalidInput("annulus needs 0 < r_inner < r_outer and at least 3 sides", {{}, 0, "built-in annulus"});
  Domain d;
  d.source = "built-in annulus";
  add_loop(d, circle(r_outer, n_outer), 1);
  const int n_inner = std::max(3, static_cast<int>(std::lround(n_outer * r_inner / r_outer)));
  add_loop(d, circle(r_inner, n_inner), 2);
  d.holes.emplace_back(0.0, 0.0);
  return d;
}

Domain naca0012_in_box(int n_side) {
  if (n_side < 4) throw InvalidInput("the airfoil needs at least 4 points per side", {{}, 0, "built-in naca0012"});
  Domain d;
  d.source = "built-in naca0012";
  add_loop(d, {{-2, -2}, {3, -2}, {3, 2}, {-2, 2}}, 1);
  auto thickness = [](double x) {
    return 0.6 * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x - 0.1036 * x * x * x * x);
  };
  // Trailing edge (1, 0), along the upper surface to the leading edge (0, 0), back along the lower.
  std::vector<Vec2> foil;
  for (int i = 0; i < n_side; ++i) {
    const double x = 0.5 * (1.0 + std::cos(M_PI * i / n_side));  // 1 -> 0, cosine spacing
    foil.emplace_back(x, i == 0 ? 0.0 : thickness(x));
  }
  foil.emplace_back(0.0, 0.0);
  for (int i = n_side - 1; i >= 1; --i) {
    const double x = 0.5 * (1.0 + std::cos(M_PI * i / n_side));
    foil.emplace_back(x, -thickness(x));
  }
  add_loop(d, foil, 2);
  d.holes.emplace_back(0.5, 0.0);
  return d;
}

std::vector<std::string_view> builtin_domain_names() { return {"square", "rectangle", "lshape", "annulus", "naca0012"}; }

Domain builtin_domain(std::string_view name) {
  if (name == "square") return unit_square();
  if (name == "rectangle") return rectangle(2.0, 1.0);
  if (name == "lshape") return l_shape();
  if (name == "annulus") return annulus();
  if (name == "naca0012") return naca0012_in_box();
  std::string known;
  for (auto n : builtin_domain_names()) known += (known.empty() ? "" : ", ") + std::string(n);
  throw InvalidInput("unknown built-in domain '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace bitemesh

namespace bitemesh {

std::size_t require_vertices_with_marker(Domain& d, int marker) {
  std::size_t n = 0;
  for (std::uint32_t v = 0; v < d.vertices.size(); ++v)
    if (v < d.vertex_markers.size() && d.vertex_markers[v] == marker) {
      d.required_vertices.push_back(v);
      ++n;
    }
  if (n == 0)
    throw InvalidInput("no vertex has the marker " + std::to_string(marker) + " that marks required vertices",
                       {d.source, 0, "--required-marker"});
  std::sort(d.required_vertices.begin(), d.required_vertices.end());
  d.required_vertices.erase(std::unique(d.required_vertices.begin(), d.required_vertices.end()), d.required_vertices.end());
  return n;
}

Domain empty_like(const Domain& d) {
  Domain out;
  out.source = d.source;
  out.holes = d.holes;
  out.hole_lines = d.hole_lines;
  out.regions = d.regions;
  out.size_points = d.size_points;
  return out;
}

std::size_t merge_collinear_segments(Domain& d) {
  const std::size_t nv = d.vertices.size(), ns = d.segments.size();
  std::vector<std::vector<std::uint32_t>> at(nv);  // segments at each vertex
  for (std::uint32_t s = 0; s < ns; ++s) {
    at[d.segments[s][0]].push_back(s);
    at[d.segments[s][1]].push_back(s);
  }
  std::vector<bool> required(nv, false);
  for (const std::uint32_t v : d.required_vertices)
    if (v < nv) required[v] = true;
  auto marker = [&](std::uint32_t s) { return s < d.segment_markers.size() ? d.segment_markers[s] : 0; };
  auto other = [&](std::uint32_t s, std::uint32_t v) { return d.segments[s][0] == v ? d.segments[s][1] : d.segments[s][0]; };
  const bool curves = d.segment_curves.size() == ns;
  auto curve = [&](std::uint32_t s) { return curves ? d.segment_curves[s] : Domain::kNoCurve; };
  std::vector<bool> removable(nv, false);
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (at[v].size() != 2 || required[v] || marker(at[v][0]) != marker(at[v][1])) continue;
    if (curve(at[v][0]) != curve(at[v][1])) continue;
    if (d.segment_required(at[v][0]) || d.segment_required(at[v][1])) continue;  // kept whole, ends too
    const Vec2 &a = d.vertices[other(at[v][0], v)], &p = d.vertices[v], &b = d.vertices[other(at[v][1], v)];
    removable[v] = orient2d(a, p, b) == 0 && (a - p).dot(b - p) < 0.0;
  }
  // Walk each chain from a kept vertex through removable ones.
  std::vector<bool> used(ns, false);
  std::vector<std::array<std::uint32_t, 2>> segments;
  std::vector<int> markers;
  std::vector<std::uint32_t> curve_of;
  std::vector<std::size_t> lines;
  std::vector<std::uint8_t> required_of;  // a required segment is a chain of its own
  for (std::uint32_t s0 = 0; s0 < ns; ++s0) {
    if (used[s0]) continue;
    std::uint32_t start = d.segments[s0][0];
    if (removable[start] && removable[d.segments[s0][1]]) continue;  // visit from a chain's kept end
    if (removable[start]) start = d.segments[s0][1];
    std::uint32_t s = s0, v = other(s0, start);
    used[s] = true;
    while (removable[v]) {
      s = at[v][0] == s ? at[v][1] : at[v][0];
      used[s] = true;
      v = other(s, v);
    }
    segments.push_back({start, v});
    markers.push_back(marker(s0));
    curve_of.push_back(curve(s0));
    required_of.push_back(d.segment_required(s0) ? 1 : 0);
    if (s0 < d.segment_lines.size()) lines.push_back(d.segment_lines[s0]);
  }
  for (std::uint32_t s = 0; s < ns; ++s)  // a closed straight loop cannot exist; keep anything left
    if (!used[s]) {
      segments.push_back(d.segments[s]);
      markers.push_back(marker(s));
      curve_of.push_back(curve(s));
      required_of.push_back(d.segment_required(s) ? 1 : 0);
      if (s < d.segment_lines.size()) lines.push_back(d.segment_lines[s]);
    }
  // Renumber the vertices that are left.
  std::vector<std::uint32_t> map(nv, 0xffffffffu);
  Domain out = empty_like(d);
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (removable[v]) continue;
    map[v] = static_cast<std::uint32_t>(out.vertices.size());
    out.vertices.push_back(d.vertices[v]);
    out.vertex_markers.push_back(v < d.vertex_markers.size() ? d.vertex_markers[v] : 0);
    if (v < d.vertex_lines.size()) out.vertex_lines.push_back(d.vertex_lines[v]);
  }
  for (auto& seg : segments) seg = {map[seg[0]], map[seg[1]]};
  out.segments = std::move(segments);
  out.segment_markers = std::move(markers);
  if (curves) out.segment_curves = std::move(curve_of);
  if (!d.required_segments.empty()) out.required_segments = std::move(required_of);
  if (lines.size() == out.segments.size()) out.segment_lines = std::move(lines);
  for (const std::uint32_t v : d.required_vertices)
    if (v < nv && map[v] != 0xffffffffu) out.required_vertices.push_back(map[v]);
  const std::size_t removed = nv - out.vertices.size();
  d = std::move(out);
  return removed;
}

}  // namespace bitemesh
