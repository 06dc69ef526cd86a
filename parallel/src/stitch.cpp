// SPDX-License-Identifier: BSD-3-Clause
// Step 5 of parallel/generate.hpp (stitch.hpp).
#include "stitch.hpp"

#include <algorithm>
#include <string>
#include <unordered_map>

#include "bitemesh/core/triangulation/cdt.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/triangulation/metric_flips.hpp"
#include "bitemesh/core/triangulation/smoothing.hpp"
#include "bitemesh/core/storage.hpp"
#include "seam_band.hpp"
#include "wire.hpp"

namespace bitemesh::parallel {
namespace {

constexpr std::uint32_t kNone = Triangulation::kNone;

// The seam edges (consecutive points of a seam's chain), each with the first open triangle side
// found on it (t, i), kNone until then; i is set to -1 once both sides are joined.
using SeamEdges = std::unordered_map<std::uint64_t, std::pair<std::uint32_t, int>>;

SeamEdges seam_edges(const Partition& part, const Packing& guard, std::vector<std::uint8_t>& is_seam_edge_point) {
  SeamEdges open;
  is_seam_edge_point.assign(guard.size(), 0);
  for (std::size_t s = 0; s < part.domain.segments.size(); ++s) {
    if (!part.seam[s]) continue;
    for (std::uint32_t c = guard.chain_offsets[s]; c + 1 < guard.chain_offsets[s + 1]; ++c) {
      open.emplace(edge_key(guard.chain_points[c], guard.chain_points[c + 1]), std::make_pair(kNone, 0));
      is_seam_edge_point[guard.chain_points[c]] = is_seam_edge_point[guard.chain_points[c + 1]] = 1;
    }
  }
  return open;
}

// The subregions' meshes in one triangulation: the protection points first (ng of them), then
// each subregion's own vertices; triangles in subregion order. On one process it holds every
// subregion; in a partitioned run, a process's run of them, and the vertices of others that the
// stitch brings into its triangles (ghosts, after its own).
struct Merged {
  ConstrainedTriangulation ct;
  std::vector<Metric> metrics;
  std::vector<PointKind> kind;
  std::vector<std::int32_t> entity;  // in the partitioned domain's numbering
  std::vector<std::array<std::uint32_t, 2>> e2v;  // the boundary: every constrained edge but the seams
  std::vector<int> edge_refs;
  std::vector<std::uint8_t> own_on_boundary;  // own points a subregion put on a segment: they stay
  std::vector<std::uint32_t> first_triangle;  // of each subregion held, and the total
  std::vector<std::uint32_t> first_own;       // local id of each one's first own vertex, and the end
  std::uint32_t ng = 0, own = 0;
  // Where the held subregions sit in the whole mesh (all of them on one process: 0, ng, 0): the
  // first one's index, its first own vertex's id, its first triangle's id.
  std::uint32_t first_part = 0, vertex_base = 0, triangle_base = 0;
  std::vector<std::uint32_t> ghost_ids;                    // after the own vertices
  std::unordered_map<std::uint32_t, std::uint32_t> ghosts;  // id -> local

  bool holds(std::uint32_t g) const { return g < ng || (g >= vertex_base && g - vertex_base < own); }
  std::uint32_t global_vertex(std::uint32_t v) const {
    return v < ng ? v : v < ng + own ? v - ng + vertex_base : ghost_ids[v - ng - own];
  }
  std::uint32_t local_vertex(std::uint32_t g) const { return holds(g) ? (g < ng ? g : g - vertex_base + ng) : ghosts.at(g); }
  std::uint32_t global_triangle(std::uint32_t t) const { return t + triangle_base; }
  std::uint32_t local_triangle(std::uint32_t g) const { return g - triangle_base; }
  bool holds_triangle(std::uint32_t g) const { return g >= triangle_base && g - triangle_base < ct.tri.t2v.size(); }
  // Local id of vertex g, made a ghost if it is not held.
  std::uint32_t vertex_for(std::uint32_t g, const Vec2& x, const Metric& metric, PointKind k, std::int32_t e) {
    if (holds(g)) return local_vertex(g);
    const auto [it, added] = ghosts.try_emplace(g, static_cast<std::uint32_t>(ct.tri.vertices.size()));
    if (added) {
      ghost_ids.push_back(g);
      ct.tri.vertices.push_back(x);
      metrics.push_back(metric);
      kind.push_back(k);
      entity.push_back(e);
      own_on_boundary.push_back(1);
    }
    return it->second;
  }
};

// The copies go one array at a time, one task per subregion (disjoint ranges), and each
// subregion's copy of an array is freed before the next array is allocated: the merge holds the
// parts plus one merged array, never the mesh twice (docs/memory.md).
// Subregions first..last-1 (every one: 0, K), whose first own vertex and first triangle are
// vertex_base and triangle_base in the whole mesh (ng and 0 for the first subregion).
Merged merge(Subregions& sub, const SeamEdges& open, const Arena& arena, std::uint32_t first, std::uint32_t last,
             std::uint32_t vertex_base, std::uint32_t triangle_base) {
  std::span<Piece> pieces = std::span(sub.pieces).subspan(first, last - first);
  const Packing& guard = sub.guard;
  const std::size_t k = pieces.size();
  Merged m;
  m.ng = static_cast<std::uint32_t>(guard.size());
  m.first_part = first;
  m.vertex_base = vertex_base;
  m.triangle_base = triangle_base;
  const std::uint32_t ng = m.ng;
  std::vector<std::uint32_t>& first_own = m.first_own;
  first_own.assign(k + 1, ng);
  m.first_triangle.assign(k + 1, 0);
  for (std::size_t p = 0; p < k; ++p) {
    Piece& pc = pieces[p];
    pc.vertices = pc.mesh.mesh.vertices.size();
    pc.triangles = pc.mesh.mesh.t2v.size();
    first_own[p + 1] = first_own[p] + static_cast<std::uint32_t>(pc.vertices - pc.fixed_global.size());
    m.first_triangle[p + 1] = m.first_triangle[p] + static_cast<std::uint32_t>(pc.triangles);
  }
  const std::size_t nv = first_own[k], nt = m.first_triangle[k];
  m.own = static_cast<std::uint32_t>(nv - ng);
  auto global = [&](std::size_t p, std::uint32_t v) {
    const auto nfixed = static_cast<std::uint32_t>(pieces[p].fixed_global.size());
    return v < nfixed ? pieces[p].fixed_global[v] : first_own[p] + (v - nfixed);
  };
  auto each = [&](auto& merged, std::size_t n, auto&& copy) {
    merged.resize(n);
    arena.run(k, [&](std::size_t p) { copy(p, merged); });
    release_free_memory();
  };
  // Copies subregion p's own entries of a per-vertex array after the protection's.
  auto own_of = [&](std::size_t p, auto& part_array, auto& out, const auto& protection) {
    if (p == 0) std::copy(protection.begin(), protection.end(), out.begin());
    const auto nfixed = static_cast<std::ptrdiff_t>(pieces[p].fixed_global.size());
    std::copy(part_array.begin() + nfixed, part_array.end(), out.begin() + first_own[p]);
    release_storage(part_array);
  };
  each(m.ct.tri.vertices, nv, [&](std::size_t p, auto& out) { own_of(p, pieces[p].mesh.mesh.vertices, out, guard.points); });
  each(m.metrics, nv, [&](std::size_t p, auto& out) { own_of(p, pieces[p].mesh.metrics, out, guard.metrics); });
  each(m.kind, nv, [&](std::size_t p, auto& out) { own_of(p, pieces[p].mesh.kind, out, guard.kind); });
  // A subregion's own points name its own segments: in the partitioned domain's numbering.
  each(m.entity, nv, [&](std::size_t p, std::vector<std::int32_t>& out) {
    if (p == 0) std::copy(guard.entity.begin(), guard.entity.end(), out.begin());
    const Piece& pc = pieces[p];
    const std::vector<std::int32_t>& e = pc.mesh.entity;
    for (std::size_t v = pc.fixed_global.size(); v < e.size(); ++v) {
      const std::size_t at = first_own[p] + (v - pc.fixed_global.size());
      const std::vector<std::uint32_t>& map = m.kind[at] == PointKind::kVertex ? pc.vertex_map : pc.segment_map;
      out[at] = e[v] < 0 ? e[v] : static_cast<std::int32_t>(map[static_cast<std::size_t>(e[v])]);
    }
    release_storage(pieces[p].mesh.entity);
  });
  each(m.ct.tri.t2v, nt, [&](std::size_t p, std::vector<std::array<std::uint32_t, 3>>& out) {
    Mesh& pm = pieces[p].mesh.mesh;
    const std::uint32_t tbase = m.first_triangle[p];
    for (std::size_t t = 0; t < pm.t2v.size(); ++t)
      out[tbase + t] = {global(p, pm.t2v[t][0]), global(p, pm.t2v[t][1]), global(p, pm.t2v[t][2])};
    release_storage(pm.t2v);
  });
  each(m.ct.tri.t2t, nt, [&](std::size_t p, std::vector<std::array<std::uint32_t, 3>>& out) {
    auto& pt = pieces[p].mesh.t2t;
    const std::uint32_t tbase = m.first_triangle[p];
    for (std::size_t t = 0; t < pt.size(); ++t) {
      std::array<std::uint32_t, 3> n = pt[t];
      for (auto& u : n)
        if (u != kNone) u += tbase;
      out[tbase + t] = n;
    }
    release_storage(pt);
  });
  each(m.ct.t2c, nt, [&](std::size_t p, std::vector<std::array<std::uint8_t, 3>>& out) {
    auto& pc = pieces[p].mesh.t2c;
    std::copy(pc.begin(), pc.end(), out.begin() + m.first_triangle[p]);
    release_storage(pc);
  });
  // The boundary: each subregion's constrained edges but its seams (a subregion may have added
  // points on its own pieces of the input's segments, as the sequential biter does).
  m.own_on_boundary.assign(nv - ng, 0);
  std::vector<std::vector<std::array<std::uint32_t, 2>>> part_e2v(k);
  std::vector<std::vector<int>> part_refs(k);
  arena.run(k, [&](std::size_t p) {
    Mesh& pm = pieces[p].mesh.mesh;
    for (std::size_t e = 0; e < pm.e2v.size(); ++e) {
      const std::uint32_t a = global(p, pm.e2v[e][0]), b = global(p, pm.e2v[e][1]);
      if (a < ng && b < ng && open.count(edge_key(a, b))) continue;  // a seam (the map is read only here)
      part_e2v[p].push_back({a, b});
      for (const std::uint32_t w : {a, b})
        if (w >= ng) m.own_on_boundary[w - ng] = 1;  // w is this part's own
      part_refs[p].push_back(e < pm.edge_refs.size() ? pm.edge_refs[e] : 0);
    }
    pm = Mesh{};
  });
  for (std::size_t p = 0; p < k; ++p) {
    m.e2v.insert(m.e2v.end(), part_e2v[p].begin(), part_e2v[p].end());
    m.edge_refs.insert(m.edge_refs.end(), part_refs[p].begin(), part_refs[p].end());
  }
  return m;
}

// The parts' reports as one: counts summed, pass counts the largest (the stitch adds its own).
PackingMesh part_totals(std::vector<Piece>& pieces) {
  PackingMesh total;
  for (Piece& pc : pieces) {
    const PackingMesh& pm = pc.mesh;
    total.collapsed_points += pm.collapsed_points;
    total.gap_points += pm.gap_points;
    total.gap_passes = std::max(total.gap_passes, pm.gap_passes);
    total.flips.flips += pm.flips.flips;
    total.flips.passes = std::max(total.flips.passes, pm.flips.passes);
    total.smoothing.moves += pm.smoothing.moves;
    total.smoothing.passes = std::max(total.smoothing.passes, pm.smoothing.passes);
    total.triangulation_seconds += pm.triangulation_seconds;
    total.flip_seconds += pm.flip_seconds;
    total.gap_seconds += pm.gap_seconds;
    total.smoothing.seconds += pm.smoothing.seconds;
    pc.mesh = PackingMesh{};
  }
  return total;
}

// The passes over every triangle below run one task per subregion, over its own range of the
// merged triangles; each task only reads what the others may read and writes its own list (or its
// own triangles' slots), and the lists are joined in subregion order: the result is that of one
// pass in triangle order, with any thread count. (Serial, the stitch's passes took 0.13 s of the
// 1e6-triangle square's 2.7 s on 2 threads.)
template <class Body>
std::vector<std::uint32_t> collect(const Arena& arena, const std::vector<std::uint32_t>& first_triangle, Body&& body) {
  const std::size_t k = first_triangle.size() - 1;
  std::vector<std::vector<std::uint32_t>> lists(k);
  arena.run(k, [&](std::size_t p) { body(first_triangle[p], first_triangle[p + 1], lists[p]); });
  std::vector<std::uint32_t> all;
  for (const auto& l : lists) all.insert(all.end(), l.begin(), l.end());
  return all;
}

// Open sides whose two ends are seam points, in triangle order: (t, i) pairs, flat.
std::vector<std::uint32_t> open_seam_sides(const Merged& m, const std::vector<std::uint8_t>& is_seam_edge_point,
                                           const Arena& arena) {
  const ConstrainedTriangulation& ct = m.ct;
  return collect(arena, m.first_triangle, [&](std::uint32_t b, std::uint32_t e, std::vector<std::uint32_t>& out) {
        for (std::uint32_t t = b; t < e; ++t)
          for (std::uint32_t i = 0; i < 3; ++i) {
            if (ct.tri.t2t[t][i] != kNone) continue;
            const std::uint32_t va = ct.tri.t2v[t][(i + 1) % 3], vb = ct.tri.t2v[t][(i + 2) % 3];
            if (va < m.ng && vb < m.ng && is_seam_edge_point[va] && is_seam_edge_point[vb]) out.insert(out.end(), {t, i});
          }
      });
}

// Each seam edge is on the boundary of the two subregions beside it: joins them across it (its two
// open sides, from open_seam_sides()) and lifts the constraint.
void join_seams(Merged& m, SeamEdges& open, const std::vector<std::uint32_t>& open_sides) {
  ConstrainedTriangulation& ct = m.ct;
  for (std::size_t side = 0; side < open_sides.size(); side += 2) {
    const std::uint32_t t = open_sides[side];
    const int i = static_cast<int>(open_sides[side + 1]);
    const std::uint32_t a = ct.tri.t2v[t][(i + 1) % 3], b = ct.tri.t2v[t][(i + 2) % 3];
    const auto it = open.find(edge_key(a, b));
    if (it == open.end()) continue;
    if (it->second.first == kNone) {
      it->second = {t, i};
      continue;
    }
    const auto [u, j] = it->second;
    ct.tri.t2t[t][i] = u;
    ct.tri.t2t[u][j] = t;
    ct.t2c[t][i] = ct.t2c[u][j] = 0;
    it->second.second = -1;  // joined
  }
  for (const auto& [key, side] : open)
    if (side.second != -1)
      throw InternalError("parallel stitch: seam edge (" + std::to_string(key >> 32) + ", " + std::to_string(key & 0xffffffffu) +
                          ") is not shared by two subregions");
}

// The bands' labels (seam_band.hpp) on the merged mesh: each subregion labels its own triangles.
struct Labels {
  std::vector<std::uint32_t> triangle;  // per triangle: a pair, kManyPairs or kNoPair
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> star;  // per held subregion, by local vertex id
  std::vector<std::uint32_t> seam_pair;  // per protection point: the pair it is a seam point of
  // Per pair and side (0: its a, 1: its b), that side's triangles labelled with it, increasing.
  std::vector<std::array<std::vector<std::uint32_t>, 2>> of_pair;
  std::vector<std::uint64_t> seam_edges;  // of every pair, sorted
};

Labels label_sides(const Merged& m, const std::vector<SeamPair>& pairs, const Arena& arena) {
  const std::size_t k = m.first_triangle.size() - 1;  // the subregions held here
  std::vector<std::vector<std::uint32_t>> pairs_of(k);
  for (std::uint32_t q = 0; q < pairs.size(); ++q)
    for (const std::uint32_t p : {pairs[q].a, pairs[q].b})
      if (p >= m.first_part && p < m.first_part + k) pairs_of[p - m.first_part].push_back(q);
  Labels l;
  const std::vector<std::array<std::uint32_t, 3>>& t2v = m.ct.tri.t2v;
  l.triangle.assign(t2v.size(), kNoPair);
  l.star.resize(k);
  arena.run(k, [&](std::size_t p) {
    const std::uint32_t b = m.first_triangle[p], e = m.first_triangle[p + 1];
    SideLabels side = label_side(std::span(t2v).subspan(b, e - b), pairs, pairs_of[p], m.first_own[p], m.first_own[p + 1]);
    std::copy(side.triangle.begin(), side.triangle.end(), l.triangle.begin() + b);
    l.star[p] = std::move(side.star);
  });
  l.seam_pair.assign(m.ng, kNoPair);
  for (std::uint32_t q = 0; q < pairs.size(); ++q)
    for (const std::uint32_t v : pairs[q].points) l.seam_pair[v] = q;
  for (const SeamPair& sp : pairs) l.seam_edges.insert(l.seam_edges.end(), sp.edges.begin(), sp.edges.end());
  std::sort(l.seam_edges.begin(), l.seam_edges.end());
  l.of_pair.resize(pairs.size());
  for (std::size_t p = 0; p < k; ++p)
    for (std::uint32_t t = m.first_triangle[p]; t < m.first_triangle[p + 1]; ++t) {
      const std::uint32_t q = l.triangle[t];
      if (q >= kManyPairs) continue;
      l.of_pair[q][pairs[q].a == m.first_part + p ? 0 : 1].push_back(t);
    }
  return l;
}

// Side `side` of pair q, from the merged mesh before the seams are joined, in the ids of the whole
// mesh. Its sides on seams (of any pair) are unconstrained already, as the join leaves them.
BandSide side_of(const Merged& m, const Labels& l, const std::vector<SeamPair>& pairs, std::uint32_t q, int side) {
  const SeamPair& pair = pairs[q];
  const std::uint32_t part = side == 0 ? pair.a : pair.b;
  const auto& star = l.star[part - m.first_part];
  const Triangulation& tri = m.ct.tri;
  BandSide out;
  const std::vector<std::uint32_t>& ts = l.of_pair[q][static_cast<std::size_t>(side)];
  std::vector<std::uint32_t> local_vertices(pair.points);  // the seam points, whatever this side's labels
  for (const std::uint32_t t : ts) {
    out.triangles.push_back(m.global_triangle(t));
    std::array<std::uint32_t, 3> gv{}, gt{};
    for (int i = 0; i < 3; ++i) {
      gv[i] = m.global_vertex(tri.t2v[t][i]);
      const std::uint32_t u = tri.t2t[t][i];
      gt[i] = u == kNone ? kNone : m.global_triangle(u);
      local_vertices.push_back(tri.t2v[t][i]);
    }
    std::array<std::uint8_t, 3> c = m.ct.t2c[t];
    for (int i = 0; i < 3; ++i)
      if (gt[i] == kNone &&
          std::binary_search(l.seam_edges.begin(), l.seam_edges.end(), edge_key(tri.t2v[t][(i + 1) % 3], tri.t2v[t][(i + 2) % 3])))
        c[i] = 0;
    out.t2v.push_back(gv);
    out.t2t.push_back(gt);
    out.t2c.push_back(c);
  }
  std::sort(local_vertices.begin(), local_vertices.end());
  local_vertices.erase(std::unique(local_vertices.begin(), local_vertices.end()), local_vertices.end());
  // Increasing local ids are increasing global ids: the protection points come first in both.
  for (const std::uint32_t v : local_vertices) {
    out.vertices.push_back(m.global_vertex(v));
    out.x.push_back(tri.vertices[v]);
    out.metrics.push_back(m.metrics[v]);
    out.kind.push_back(m.kind[v]);
    out.entity.push_back(m.entity[v]);
    const auto st = std::lower_bound(star.begin(), star.end(), std::make_pair(v, std::uint32_t{0}));
    const bool exclusive = st != star.end() && st->first == v && st->second == q;
    const bool own = v >= m.ng && !m.own_on_boundary[v - m.ng];
    const bool seam_point = v < m.ng && l.seam_pair[v] == q;
    out.movable.push_back(exclusive && (own || seam_point));
  }
  return out;
}

// A side of a band triangle that leaves its pair's band, as it was before the pair's stitch: the
// triangle on the other side (kNone on the boundary) and that triangle's side facing it.
struct Outside {
  std::uint64_t key;
  std::uint32_t u;
  int j;
  bool operator<(const Outside& o) const { return key < o.key; }
};

// Writes a stitched band back into the merged mesh: the triangles it holds (on one process, all),
// their neighbours within the band, and the moved vertices it holds; a vertex of another process
// that one of its triangles now uses becomes a ghost. Returns the band's sides that leave it, for
// rejoin(), as Outside records of the band's own triangle and side (u, j). Not concurrently with another write_back that may make ghosts.
std::vector<Outside> write_back(Merged& m, const PairBand& band) {
  Triangulation& tri = m.ct.tri;
  std::unordered_map<std::uint32_t, std::uint32_t> index;  // band vertex of an id
  for (std::uint32_t i = 0; i < band.vertices.size(); ++i) index.emplace(band.vertices[i], i);
  std::vector<Outside> open;
  for (std::size_t i = 0; i < band.triangles.size(); ++i) {
    if (!m.holds_triangle(band.triangles[i])) continue;
    const std::uint32_t t = m.local_triangle(band.triangles[i]);
    for (int s = 0; s < 3; ++s) {
      const std::uint32_t g = band.t2v[i][s], j = index.at(g);
      tri.t2v[t][s] = m.vertex_for(g, band.x[j], band.metrics[j], band.kind[j], band.entity[j]);
    }
    m.ct.t2c[t] = band.t2c[i];
    for (int s = 0; s < 3; ++s) {
      const std::uint32_t u = band.t2t[i][s];
      if (u != kNone && m.holds_triangle(band.triangles[u])) {
        tri.t2t[t][s] = m.local_triangle(band.triangles[u]);
        continue;
      }
      if (u != kNone) {  // the other side, on another process: no neighbour here
        tri.t2t[t][s] = kNone;
        continue;
      }
      open.push_back({edge_key(tri.t2v[t][(s + 1) % 3], tri.t2v[t][(s + 2) % 3]), t, s});
    }
  }
  for (std::size_t i = 0; i < band.vertices.size(); ++i)
    if (band.movable[i] && m.holds(band.vertices[i])) {
      const std::uint32_t v = m.local_vertex(band.vertices[i]);
      tri.vertices[v] = band.x[i];
      m.metrics[v] = band.metrics[i];
    }
  return open;
}

// The sides that leave a band, joined again: to the same side of another pair's band, or to the
// triangle (or boundary) that was there before, which no pair changed.
void rejoin(Merged& m, const std::vector<std::vector<Outside>>& before, const std::vector<std::vector<Outside>>& after) {
  Triangulation& tri = m.ct.tri;
  struct Open {
    std::uint64_t key;
    std::uint32_t t;
    int s;
    std::uint32_t q;
  };
  std::vector<Open> all;
  for (std::uint32_t q = 0; q < after.size(); ++q)
    for (const Outside& o : after[q]) all.push_back({o.key, o.u, o.j, q});
  std::sort(all.begin(), all.end(), [](const Open& a, const Open& b) { return a.key != b.key ? a.key < b.key : a.q < b.q; });
  for (std::size_t i = 0; i < all.size();) {
    std::size_t e = i;
    while (e < all.size() && all[e].key == all[i].key) ++e;
    if (e - i == 2) {
      tri.t2t[all[i].t][all[i].s] = all[i + 1].t;
      tri.t2t[all[i + 1].t][all[i + 1].s] = all[i].t;
    } else if (e - i == 1) {
      const std::vector<Outside>& was = before[all[i].q];
      const auto it = std::lower_bound(was.begin(), was.end(), Outside{all[i].key, 0, 0});
      if (it == was.end() || it->key != all[i].key)
        throw InternalError("parallel stitch: a band side lost its edge (" + std::to_string(all[i].key >> 32) + ", " +
                            std::to_string(all[i].key & 0xffffffffu) + ")");
      tri.t2t[all[i].t][all[i].s] = it->u;
      if (it->u != kNone) tri.t2t[it->u][it->j] = all[i].t;
    } else {
      throw InternalError("parallel stitch: an edge on more than two band sides");
    }
    i = e;
  }
}

// The sides of pair q's band triangles that leave it, with what is across them (after the join).
std::vector<Outside> outside_of(const Merged& m, const Labels& l, std::uint32_t q) {
  const Triangulation& tri = m.ct.tri;
  std::vector<Outside> out;
  for (const auto& ts : l.of_pair[q])
    for (const std::uint32_t t : ts)
      for (int s = 0; s < 3; ++s) {
        const std::uint32_t u = tri.t2t[t][s];
        if (u != kNone && l.triangle[u] == q) continue;
        int j = -1;
        if (u != kNone)
          for (int r = 0; r < 3; ++r)
            if (tri.t2t[u][r] == t) j = r;
        out.push_back({edge_key(tri.t2v[t][(s + 1) % 3], tri.t2v[t][(s + 2) % 3]), u, j});
      }
  std::sort(out.begin(), out.end());
  return out;
}

PairReport total_of(const std::vector<PairReport>& reports) {
  PairReport total;
  for (const PairReport& r : reports) {
    total.flips += r.flips;
    total.moves += r.moves;
    total.converged = total.converged && r.converged;
  }
  return total;
}

}  // namespace

PackingMesh stitch(Subregions& sub, const Partition& part, const ControlSpacing& spacing, const TriangulateOptions& options,
                   const Arena& arena, ParallelReport& rep) {
  std::vector<std::uint8_t> is_seam_edge_point;
  SeamEdges open = seam_edges(part, sub.guard, is_seam_edge_point);
  Merged m = merge(sub, open, arena, 0, static_cast<std::uint32_t>(sub.pieces.size()), static_cast<std::uint32_t>(sub.guard.size()), 0);
  PackingMesh out = part_totals(sub.pieces);
  const std::vector<SeamPair> pairs = seam_pairs(part, sub.guard);
  Labels labels = label_sides(m, pairs, arena);
  const std::vector<std::uint32_t> open_sides = open_seam_sides(m, is_seam_edge_point, arena);

  // Each pair's sides as the processes holding them would send them (before the join), then the
  // join, and what lies outside each band; then the pairs, each on its own.
  const std::size_t np = pairs.size();
  std::vector<std::array<BandSide, 2>> sides(np);
  arena.run(np, [&](std::size_t q) {
    for (int side = 0; side < 2; ++side) sides[q][side] = side_of(m, labels, pairs, static_cast<std::uint32_t>(q), side);
  });
  rep.seam_edges = open.size();
  join_seams(m, open, open_sides);
  release_storage(open);
  std::vector<std::vector<Outside>> before(np), after(np);
  arena.run(np, [&](std::size_t q) { before[q] = outside_of(m, labels, static_cast<std::uint32_t>(q)); });
  std::vector<PairReport> reports(np);
  arena.run(np, [&](std::size_t q) {
    PairBand band = join_sides(sides[q][0], sides[q][1], pairs[q]);
    sides[q] = {};
    reports[q] = stitch_pair(band, pairs[q], spacing, options);
    after[q] = write_back(m, band);  // its triangles and moved vertices are its own
  });
  rejoin(m, before, after);
  const PairReport stitched = total_of(reports);
  rep.stitch_flips = stitched.flips;
  rep.stitch_moves = stitched.moves;
  out.flips.flips += stitched.flips;
  out.flips.converged = stitched.converged;
  if (options.flips.count_edges) {
    // The census of the stitched mesh, every edge once (the parts took none: a part's count would
    // be wrong on its band, and a partitioned run counts the same way, piece by piece).
    const FlipReport census = count_rho_delaunay_edges(m.ct, m.metrics, options.flips.rho, &arena);
    out.flips.interior_edges = census.interior_edges;
    out.flips.rho_delaunay_edges = census.rho_delaunay_edges;
  }
  out.smoothing.moves += stitched.moves;

  out.mesh.source = part.domain.source;
  out.mesh.vertices = std::move(m.ct.tri.vertices);
  out.mesh.t2v = std::move(m.ct.tri.t2v);
  out.mesh.e2v = std::move(m.e2v);
  out.mesh.edge_refs = std::move(m.edge_refs);
  out.kind = std::move(m.kind);
  out.entity = std::move(m.entity);
  out.metrics = std::move(m.metrics);
  if (!part.domain.regions.empty()) {  // finish() floods the regions' tags over the neighbours
    out.t2t = std::move(m.ct.tri.t2t);
    out.t2c = std::move(m.ct.t2c);
  }
  m = Merged{};  // otherwise the adjacency is not needed past the stitch
  release_free_memory();
  return out;
}

namespace {

// A band's side (BandSide), or a stitched band (PairBand) as the process of its b side needs it
// back: the two have the same arrays.
template <class Band>
void write_band(wire::Writer& w, const Band& b) {
  w.array(b.triangles);
  w.array(b.t2v);
  w.array(b.t2t);
  w.array(b.t2c);
  w.array(b.vertices);
  w.array(b.x);
  w.array(b.metrics);
  w.array(b.kind);
  w.array(b.entity);
  w.array(b.movable);
}
template <class Band>
void read_band(wire::Reader& r, Band& b) {
  r.array(b.triangles);
  r.array(b.t2v);
  r.array(b.t2t);
  r.array(b.t2c);
  r.array(b.vertices);
  r.array(b.x);
  r.array(b.metrics);
  r.array(b.kind);
  r.array(b.entity);
  r.array(b.movable);
}

}  // namespace

PieceStitch stitch_partitioned(Subregions& sub, const Partition& part, const ControlSpacing& spacing,
                               const TriangulateOptions& options, const Arena& arena, const PartTransport& transport,
                               const std::vector<int>& rank_of_part, std::uint32_t first, std::uint32_t last,
                               std::uint32_t vertex_base, std::uint32_t triangle_base, ParallelReport& rep) {
  std::vector<std::uint8_t> is_seam_edge_point;
  SeamEdges open = seam_edges(part, sub.guard, is_seam_edge_point);
  Merged m = merge(sub, open, arena, first, last, vertex_base, triangle_base);
  PieceStitch out;
  out.totals = part_totals(sub.pieces);
  const std::vector<SeamPair> pairs = seam_pairs(part, sub.guard);
  const Labels labels = label_sides(m, pairs, arena);
  const std::size_t np = pairs.size();
  auto held = [&](std::uint32_t p) { return p >= first && p < last; };
  // The sides held here; the b sides of pairs whose a is elsewhere go to a's process.
  std::vector<std::array<BandSide, 2>> sides(np);
  std::vector<std::uint32_t> mine;  // pairs whose a is held here: stitched here
  for (std::uint32_t q = 0; q < np; ++q) {
    if (held(pairs[q].a)) mine.push_back(q);
    rep.seam_edges += held(pairs[q].a) ? pairs[q].edges.size() : 0;
  }
  arena.run(np, [&](std::size_t q) {
    for (int side = 0; side < 2; ++side)
      if (held(side == 0 ? pairs[q].a : pairs[q].b)) sides[q][side] = side_of(m, labels, pairs, static_cast<std::uint32_t>(q), side);
  });
  const auto ranks = static_cast<std::size_t>(transport.size());
  std::vector<std::vector<std::byte>> to(ranks);
  for (std::uint32_t q = 0; q < np; ++q) {
    if (!held(pairs[q].b) || held(pairs[q].a)) continue;  // a's process stitches it
    wire::Writer w(to[static_cast<std::size_t>(rank_of_part[pairs[q].a])]);
    w.value(q);
    write_band(w, sides[q][1]);
    sides[q][1] = BandSide{};
  }
  // Each band in a message follows its pair's index; `from_side` says which side the sender holds.
  auto receive = [&](std::vector<std::vector<std::byte>> to_each, int from_side, auto&& take) {
    const std::vector<std::vector<std::byte>> from = transport.all_to_all(std::move(to_each));
    for (std::size_t r = 0; r < ranks; ++r)
      for (wire::Reader rd(from[r]); !rd.done();) {
        const auto q = rd.value<std::uint32_t>();
        const bool known = q < np;
        const std::uint32_t ours = !known ? 0 : from_side == 1 ? pairs[q].a : pairs[q].b;
        const std::uint32_t theirs = !known ? 0 : from_side == 1 ? pairs[q].b : pairs[q].a;
        if (!known || !held(ours) || rank_of_part[theirs] != static_cast<int>(r))
          throw InternalError("parallel transport: a band arrived for a pair that is not held here");
        take(q, rd);
      }
  };
  receive(std::move(to), 1, [&](std::uint32_t q, wire::Reader& rd) { read_band(rd, sides[q][1]); });
  // The pairs stitched here, concurrently; written back in pair order (ghosts are made then).
  std::vector<PairBand> bands(np);
  std::vector<PairReport> reports(mine.size());
  arena.run(mine.size(), [&](std::size_t i) {
    const std::uint32_t q = mine[i];
    bands[q] = join_sides(sides[q][0], sides[q][1], pairs[q]);
    sides[q] = {};
    reports[i] = stitch_pair(bands[q], pairs[q], spacing, options);
  });
  to = std::vector<std::vector<std::byte>>(ranks);
  for (const std::uint32_t q : mine) {
    write_back(m, bands[q]);
    if (held(pairs[q].b)) continue;
    wire::Writer w(to[static_cast<std::size_t>(rank_of_part[pairs[q].b])]);
    w.value(q);
    write_band(w, bands[q]);
    bands[q] = PairBand{};
  }
  receive(std::move(to), 0, [&](std::uint32_t, wire::Reader& rd) {
    PairBand band;
    read_band(rd, band);
    write_back(m, band);
  });
  const PairReport stitched = total_of(reports);
  rep.stitch_flips = stitched.flips;
  rep.stitch_moves = stitched.moves;
  out.totals.flips.flips += stitched.flips;
  out.totals.flips.converged = stitched.converged;
  out.totals.smoothing.moves += stitched.moves;

  // The piece: its own vertices first, then the others its triangles use, by id, with their
  // spacing metrics (the quality pass measures the piece with them, as stitch()'s caller does the
  // whole mesh) and its sides' constraints (the regions' flood and the census must not cross
  // them). Its adjacency, stale where bands were written back, is freed before the piece's arrays
  // are made.
  release_storage(m.ct.tri.t2t);
  bands = {};
  // A seam edge is no constraint in the whole mesh (join_seams() clears it on one process): the
  // bands' triangles came back so, the others' seam sides are cleared here. Seam edges join
  // protection points, whose local ids are their ids.
  for (std::size_t t = 0; t < m.ct.tri.t2v.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = m.ct.tri.t2v[t][(i + 1) % 3], b = m.ct.tri.t2v[t][(i + 2) % 3];
      if (m.ct.t2c[t][i] && a < m.ng && b < m.ng && open.count(edge_key(a, b))) m.ct.t2c[t][i] = 0;
    }
  release_storage(open);
  release_free_memory();
  const std::uint32_t nlocal = static_cast<std::uint32_t>(m.ct.tri.vertices.size());
  // The vertices its triangles use, and those of its boundary edges: the edges stay with the
  // subregion that made them (so the pieces' edges, in rank order, are the whole mesh's), though a
  // stitch's flip near where a seam meets the boundary can give the triangle on one to the
  // neighbour's piece (lshape, metric rotated, 6 subregions on 4 processes).
  std::vector<std::uint8_t> used(nlocal, 0);
  for (const auto& tv : m.ct.tri.t2v)
    for (const std::uint32_t v : tv) used[v] = 1;
  for (const auto& ev : m.e2v)
    for (const std::uint32_t v : ev) used[v] = 1;
  std::vector<std::uint32_t> others;  // local ids of the used vertices outside the own range
  for (std::uint32_t v = 0; v < nlocal; ++v)
    if (used[v] && (v < m.ng || v >= m.ng + m.own)) others.push_back(v);
  std::sort(others.begin(), others.end(), [&](std::uint32_t a, std::uint32_t b) { return m.global_vertex(a) < m.global_vertex(b); });
  std::vector<std::uint32_t> renumber(nlocal, kNone);
  for (std::uint32_t i = 0; i < m.own; ++i) renumber[m.ng + i] = i;
  for (std::uint32_t i = 0; i < others.size(); ++i) renumber[others[i]] = m.own + i;
  PackingMesh& pm = out.mesh;
  pm.mesh.source = part.domain.source;
  const std::uint32_t n = m.own + static_cast<std::uint32_t>(others.size());
  pm.mesh.vertices.resize(n);
  pm.kind.resize(n);
  pm.entity.resize(n);
  pm.metrics.resize(n);
  for (std::uint32_t v = 0; v < nlocal; ++v) {
    const std::uint32_t w = renumber[v];
    if (w == kNone) continue;
    pm.mesh.vertices[w] = m.ct.tri.vertices[v];
    pm.kind[w] = m.kind[v];
    pm.entity[w] = m.entity[v];
    pm.metrics[w] = m.metrics[v];
  }
  release_storage(m.metrics);
  release_storage(m.ct.tri.vertices);
  release_storage(m.kind);
  release_storage(m.entity);
  pm.mesh.t2v = std::move(m.ct.tri.t2v);
  pm.t2c = std::move(m.ct.t2c);
  for (auto& tv : pm.mesh.t2v)
    for (auto& v : tv) v = renumber[v];
  pm.mesh.e2v = std::move(m.e2v);
  for (auto& e : pm.mesh.e2v)
    for (auto& v : e) {
      v = renumber[v];
    }
  pm.mesh.edge_refs = std::move(m.edge_refs);
  out.own_vertices = m.own;
  for (const std::uint32_t v : others) out.other_vertices.push_back(m.global_vertex(v));
  return out;
}

}  // namespace bitemesh::parallel
