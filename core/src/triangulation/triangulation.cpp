// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/triangulation/triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/storage.hpp"

namespace bitemesh {
namespace {

constexpr std::uint32_t kNone = Triangulation::kNone;
constexpr std::uint32_t kInf = 0xfffffffeu;  // the vertex at infinity of the ghost triangles

std::uint64_t hilbert_key(std::uint32_t n, std::uint32_t x, std::uint32_t y) {
  std::uint64_t d = 0;
  for (std::uint32_t s = n / 2; s > 0; s /= 2) {
    const std::uint32_t rx = (x & s) ? 1u : 0u, ry = (y & s) ? 1u : 0u;
    d += static_cast<std::uint64_t>(s) * s * ((3u * rx) ^ ry);
    if (ry == 0) {
      if (rx == 1) {
        x = n - 1 - x;
        y = n - 1 - y;
      }
      std::swap(x, y);
    }
  }
  return d;
}

// Incremental Bowyer-Watson with ghost triangles. Triangles are stored as vertex triples in
// "positive" order: finite ones counter-clockwise; a ghost (b, a, inf) lies beyond the hull edge
// a -> b of the finite triangle on the other side.
class Builder {
 public:
  Builder(std::span<const Vec2> points, DelaunayStats& stats) : p_(points), stats_(stats), link_(points.size() + 1) {
    pred_.counters = &stats_.predicates;
  }

  // Returns false if no three points are affinely independent.
  bool start(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (pred_.orient(p_[a], p_[b], p_[c]) < 0) std::swap(a, b);
    const std::uint32_t t = make(a, b, c);
    const std::uint32_t g[3] = {make(c, b, kInf), make(a, c, kInf), make(b, a, kInf)};
    tt_[t] = {g[0], g[1], g[2]};
    // Link the ghosts around infinity: brute force over the four triangles.
    const std::uint32_t all[4] = {t, g[0], g[1], g[2]};
    for (std::uint32_t x : all)
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t u = tv_[x][(i + 1) % 3], v = tv_[x][(i + 2) % 3];
        for (std::uint32_t y : all)
          for (int j = 0; j < 3; ++j)
            if (tv_[y][(j + 1) % 3] == v && tv_[y][(j + 2) % 3] == u) tt_[x][i] = y;
      }
    last_ = t;
    return true;
  }

  // Inserts point q; returns the existing vertex it duplicates, or q itself.
  std::uint32_t insert(std::uint32_t q) {
    const Vec2& pq = p_[q];
    const std::uint32_t start = locate(pq);
    if (!ghost(start))
      for (std::uint32_t v : tv_[start])
        if (p_[v] == pq) return v;
    // The cavity: every triangle whose circumcircle (or half-plane, for a ghost) contains q,
    // connected to the one that holds q.
    cavity_.assign(1, start);
    mark(start, true);
    boundary_.clear();
    for (std::size_t k = 0; k < cavity_.size(); ++k) {
      const std::uint32_t t = cavity_[k];
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t n = tt_[t][i];
        if (in_cavity_[n]) continue;
        if (conflict(n, pq)) {
          mark(n, true);
          cavity_.push_back(n);
        } else {
          int j = 0;
          while (tt_[n][j] != t) ++j;  // n's side that faces the cavity
          boundary_.push_back({tv_[t][(i + 1) % 3], tv_[t][(i + 2) % 3], n, j});
        }
      }
    }
    stats_.cavity_triangles += cavity_.size();
    for (std::uint32_t t : cavity_) {
      mark(t, false);
      free_.push_back(t);
    }
    // Star the cavity boundary from q; link each new triangle to the outside and to its two
    // neighbours around q (matched through the boundary vertices).
    // The cavity boundary is one closed loop, so every boundary vertex is the v1 of exactly one new
    // triangle: link_ maps it to that triangle (a slot per vertex, kInf in the last one; no reset
    // is needed, as each insertion reads only the slots it has just written). It replaced a sort
    // of (v1, triangle) pairs and a binary search per triangle.
    for (const Edge& e : boundary_) {
      const std::uint32_t t = make(q, e.v1, e.v2);
      tt_[t][0] = e.outside;
      // By side index, not by the old triangle's id: new triangles reuse the cavity's slots.
      tt_[e.outside][e.side] = t;
      link_[slot(e.v1)] = t;
      if (e.v1 != kInf && e.v2 != kInf) last_ = t;
    }
    for (const Edge& e : boundary_) {
      // Edge (q, v1) is opposite v2 (index 2): its neighbour is the new triangle whose v2 is v1.
      // Edge (v2, q) is opposite v1 (index 1): its neighbour is the new triangle whose v1 is v2.
      const std::uint32_t t = link_[slot(e.v1)], u = link_[slot(e.v2)];
      tt_[t][1] = u;
      tt_[u][2] = t;
    }
    return q;
  }

  // The triangles in the input's numbering (vertex k of the builder is input point order[k]).
  Triangulation finish(std::span<const Vec2> points, std::span<const std::uint32_t> order) const {
    Triangulation out;
    out.vertices.assign(points.begin(), points.end());
    std::vector<std::uint32_t> index(tv_.size(), kNone);
    std::vector<std::uint8_t> dead(tv_.size(), 0);
    for (std::uint32_t t : free_) dead[t] = 1;
    for (std::uint32_t t = 0; t < tv_.size(); ++t)
      if (!dead[t] && !ghost(t)) {
        index[t] = static_cast<std::uint32_t>(out.t2v.size());
        out.t2v.push_back({order[tv_[t][0]], order[tv_[t][1]], order[tv_[t][2]]});
      }
    out.t2t.resize(out.t2v.size());
    for (std::uint32_t t = 0; t < tv_.size(); ++t)
      if (index[t] != kNone)
        for (int i = 0; i < 3; ++i) out.t2t[index[t]][i] = index[tt_[t][i]];  // ghosts map to kNone
    return out;
  }

 private:
  struct Edge {
    std::uint32_t v1, v2, outside;
    int side;  // which side of `outside` faces the cavity
  };

  std::size_t slot(std::uint32_t v) const { return v == kInf ? p_.size() : v; }

  bool ghost(std::uint32_t t) const { return tv_[t][0] == kInf || tv_[t][1] == kInf || tv_[t][2] == kInf; }

  std::uint32_t make(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    std::uint32_t t;
    if (!free_.empty()) {
      t = free_.back();
      free_.pop_back();
      tv_[t] = {a, b, c};
      tt_[t] = {kNone, kNone, kNone};
    } else {
      t = static_cast<std::uint32_t>(tv_.size());
      tv_.push_back({a, b, c});
      tt_.push_back({kNone, kNone, kNone});
      in_cavity_.push_back(0);
    }
    return t;
  }

  void mark(std::uint32_t t, bool on) { in_cavity_[t] = on ? 1 : 0; }

  // Is q strictly inside the circumcircle of t? A ghost (x, y, inf) stands for the open half-plane
  // left of x -> y (beyond the hull edge y -> x of its finite neighbour) plus the open segment xy.
  bool conflict(std::uint32_t t, const Vec2& q) {
    const auto& v = tv_[t];
    int k = -1;
    for (int i = 0; i < 3; ++i)
      if (v[i] == kInf) k = i;
    if (k < 0) return pred_.in_circle(p_[v[0]], p_[v[1]], p_[v[2]], q) > 0;
    const Vec2& x = p_[v[(k + 1) % 3]];
    const Vec2& y = p_[v[(k + 2) % 3]];
    const int o = pred_.orient(x, y, q);
    if (o != 0) return o > 0;
    // Collinear with the hull edge: in conflict only strictly inside the segment.
    const bool along_x = x.x() != y.x();
    const double lo = along_x ? std::min(x.x(), y.x()) : std::min(x.y(), y.y());
    const double hi = along_x ? std::max(x.x(), y.x()) : std::max(x.y(), y.y());
    const double c = along_x ? q.x() : q.y();
    return lo < c && c < hi;
  }

  // Visibility walk from the last finite triangle; returns a finite triangle that contains q
  // (closed) or a ghost triangle beyond whose hull edge q lies.
  std::uint32_t locate(const Vec2& q) {
    std::uint32_t t = last_, from = kNone;
    const std::size_t cap = 4 * tv_.size() + 16;
    for (std::size_t steps = 0; steps < cap; ++steps) {
      ++stats_.walk_steps;
      bool moved = false;
      for (int i = 0; i < 3 && !moved; ++i) {
        // The edge the walk came in through has q on its inner side: no need to test it again.
        if (tt_[t][i] == from) continue;
        const std::uint32_t a = tv_[t][(i + 1) % 3], b = tv_[t][(i + 2) % 3];
        if (pred_.orient(p_[a], p_[b], q) < 0) {
          from = t;
          t = tt_[t][i];
          moved = true;
        }
      }
      if (!moved) return t;
      if (ghost(t)) return t;
    }
    // Never reached on a Delaunay triangulation (the visibility walk terminates there); kept so
    // that a broken invariant costs time, not a hang.
    for (std::uint32_t s = 0; s < tv_.size(); ++s) {
      if (in_free(s) || ghost(s)) continue;
      bool inside = true;
      for (int i = 0; i < 3; ++i) inside = inside && pred_.orient(p_[tv_[s][(i + 1) % 3]], p_[tv_[s][(i + 2) % 3]], q) >= 0;
      if (inside) return s;
    }
    for (std::uint32_t s = 0; s < tv_.size(); ++s)
      if (!in_free(s) && ghost(s) && conflict(s, q)) return s;
    return last_;
  }

  bool in_free(std::uint32_t t) const { return std::find(free_.begin(), free_.end(), t) != free_.end(); }

  std::span<const Vec2> p_;
  DelaunayStats& stats_;
  ExactPredicates pred_;
  std::vector<std::array<std::uint32_t, 3>> tv_, tt_;
  std::vector<std::uint8_t> in_cavity_;
  std::vector<std::uint32_t> free_, cavity_;
  std::vector<Edge> boundary_;
  std::vector<std::uint32_t> link_;  // insert()'s scratch: boundary vertex -> new triangle
  std::uint32_t last_ = 0;
};

}  // namespace

std::vector<std::uint32_t> hilbert_order(std::span<const Vec2> points) {
  std::vector<std::uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  if (points.empty()) return order;
  Vec2 lo = points[0], hi = lo;
  for (const Vec2& q : points) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double scale = span > 0 ? 65535.0 / span : 0.0;
  // Sort (key, index) pairs in one contiguous array: an index sort that looks keys up elsewhere
  // spent half of its time in cache misses (perf, 4e5 points).
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto x = static_cast<std::uint32_t>((points[i].x() - lo.x()) * scale);
    const auto y = static_cast<std::uint32_t>((points[i].y() - lo.y()) * scale);
    keyed[i] = {hilbert_key(65536, std::min(x, 65535u), std::min(y, 65535u)), static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t i = 0; i < keyed.size(); ++i) order[i] = keyed[i].second;
  return order;
}

namespace {

// The insertion order: Hilbert order, with duplicates found first (equal keys and coordinates are
// adjacent in the sort), so a point merges into the earliest equal one in input order and is never
// inserted. BRIO (rounds of doubling size, shuffled) was tried in session 5: 10 % fewer
// instructions (cavities of fewer triangles, most points falling inside what is built), but slower
// in time at 1.6e6 points in both of two alternated runs (2768 and 2037 ms against 2189 and 1660
// ms): its rounds visit triangles that are near in space but scattered in memory.
std::vector<std::uint32_t> insertion_order(std::span<const Vec2> points, std::vector<std::uint32_t>& merged_into,
                                           std::size_t& duplicates) {
  const std::size_t n = points.size();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
  {
    Vec2 lo = points[0], hi = lo;
    for (const Vec2& q : points) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    // A grid of about 4 cells per point is fine enough for locality: 2^bits cells to a side.
    unsigned bits = 4;
    while (bits < 16 && (std::uint64_t{1} << (2 * bits)) < 4 * static_cast<std::uint64_t>(n)) ++bits;
    const std::uint32_t cells = 1u << bits;
    const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
    const double scale = span > 0 ? (cells - 1) / span : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto x = static_cast<std::uint32_t>((points[i].x() - lo.x()) * scale);
      const auto y = static_cast<std::uint32_t>((points[i].y() - lo.y()) * scale);
      keyed[i] = {hilbert_key(cells, std::min(x, cells - 1), std::min(y, cells - 1)), static_cast<std::uint32_t>(i)};
    }
  }
  std::sort(keyed.begin(), keyed.end());
  // Equal points have equal keys: within each run of equal keys, order by position, then index,
  // so that equal points are adjacent with the earliest first.
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && keyed[j].first == keyed[i].first) ++j;
    if (j - i > 1)
      std::sort(keyed.begin() + static_cast<std::ptrdiff_t>(i), keyed.begin() + static_cast<std::ptrdiff_t>(j),
                [&](const auto& a, const auto& b) {
                  const Vec2 &p = points[a.second], &q = points[b.second];
                  if (p.x() != q.x()) return p.x() < q.x();
                  if (p.y() != q.y()) return p.y() < q.y();
                  return a.second < b.second;
                });
    i = j;
  }
  // One representative per position (its lowest index, first in its run), with its key.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> reps;
  reps.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!reps.empty() && points[reps.back().second] == points[keyed[i].second]) {
      merged_into[keyed[i].second] = reps.back().second;
      ++duplicates;
      continue;
    }
    reps.push_back(keyed[i]);
  }
  release_storage(keyed);  // (not keyed = {}: that keeps the capacity)
  std::vector<std::uint32_t> order(reps.size());
  for (std::size_t i = 0; i < reps.size(); ++i) order[i] = reps[i].second;
  return order;
}

}  // namespace

Triangulation delaunay(std::span<const Vec2> points, DelaunayStats* stats) {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite()) throw InvalidInput("coordinates are not finite", {{}, 0, "point " + std::to_string(i)});
  DelaunayStats local;
  DelaunayStats& st = stats ? *stats : local;
  Triangulation out;
  out.merged_into.resize(points.size());
  std::iota(out.merged_into.begin(), out.merged_into.end(), 0u);
  if (points.empty()) return out;
  const std::vector<std::uint32_t> order = insertion_order(points, out.merged_into, st.duplicates);

  // The Builder works on the points in insertion order (vertex k is order[k]): the walk and the
  // predicates read the coordinates of vertices inserted close together, which are close in
  // memory too; on the input's order they were a cache miss each on large random inputs.
  const std::size_t n = order.size();
  std::vector<Vec2> sorted(n);
  for (std::size_t k = 0; k < n; ++k) sorted[k] = points[order[k]];
  // The first three affinely independent points in insertion order start the triangulation.
  Builder b(sorted, st);
  std::size_t i1 = 1, i2 = 0;
  while (i1 < n && sorted[i1] == sorted[0]) ++i1;
  ExactPredicates pred;
  for (i2 = i1 + 1; i2 < n; ++i2)
    if (pred.orient(sorted[0], sorted[i1], sorted[i2]) != 0) break;
  if (n < 3 || i1 >= n || i2 >= n) {
    out.vertices.assign(points.begin(), points.end());
    return out;  // collinear or too few distinct points: no triangle
  }
  b.start(0, static_cast<std::uint32_t>(i1), static_cast<std::uint32_t>(i2));
  for (std::size_t k = 1; k < n; ++k) {
    if (k == i1 || k == i2) continue;
    const auto q = static_cast<std::uint32_t>(k);
    const std::uint32_t v = b.insert(q);
    if (v != q) {
      out.merged_into[order[q]] = order[v];
      ++st.duplicates;
    }
  }
  release_storage(sorted);
  Triangulation t = b.finish(points, order);
  t.merged_into = std::move(out.merged_into);
  return t;
}

std::vector<std::array<std::uint32_t, 3>> triangle_neighbours(std::size_t vertex_count,
                                                              std::span<const std::array<std::uint32_t, 3>> t2v) {
  const std::size_t nt = t2v.size();
  auto side_ends = [&](std::size_t side) {
    const auto& tri = t2v[side / 3];
    const std::uint32_t a = tri[(side % 3 + 1) % 3], b = tri[(side % 3 + 2) % 3];
    return std::array<std::uint32_t, 2>{std::min(a, b), std::max(a, b)};
  };
  std::vector<std::uint32_t> first(vertex_count + 1, 0), bucket(3 * nt);
  for (std::size_t side = 0; side < 3 * nt; ++side) ++first[side_ends(side)[0] + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) first[v + 1] += first[v];
  {
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::size_t side = 0; side < 3 * nt; ++side) bucket[fill[side_ends(side)[0]]++] = static_cast<std::uint32_t>(side);
  }
  std::vector<std::array<std::uint32_t, 3>> t2t(nt, {kNone, kNone, kNone});
  for (std::size_t v = 0; v < vertex_count; ++v)
    for (std::uint32_t i = first[v]; i < first[v + 1]; ++i)
      for (std::uint32_t j = i + 1; j < first[v + 1]; ++j) {
        const std::uint32_t x = bucket[i], y = bucket[j];
        if (side_ends(x)[1] != side_ends(y)[1]) continue;
        t2t[x / 3][x % 3] = y / 3;
        t2t[y / 3][y % 3] = x / 3;
      }
  return t2t;
}

}  // namespace bitemesh
