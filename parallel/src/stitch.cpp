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

namespace bitemesh::parallel {
namespace {

constexpr std::uint32_t kNone = Triangulation::kNone;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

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
// each subregion's own vertices; triangles in subregion order.
struct Merged {
  ConstrainedTriangulation ct;
  std::vector<Metric> metrics;
  std::vector<PointKind> kind;
  std::vector<std::int32_t> entity;  // in the partitioned domain's numbering
  std::vector<std::array<std::uint32_t, 2>> e2v;  // the boundary: every constrained edge but the seams
  std::vector<int> edge_refs;
  std::vector<std::uint8_t> own_on_boundary;  // own points a subregion put on a segment: they stay
  std::vector<std::uint32_t> first_triangle;  // of each subregion, and the total
  std::uint32_t ng = 0;
};

// The copies go one array at a time, one task per subregion (disjoint ranges), and each
// subregion's copy of an array is freed before the next array is allocated: the merge holds the
// parts plus one merged array, never the mesh twice (docs/memory.md).
Merged merge(Subregions& sub, const SeamEdges& open, const Arena& arena) {
  std::vector<Piece>& pieces = sub.pieces;
  const Packing& guard = sub.guard;
  const std::size_t k = pieces.size();
  Merged m;
  m.ng = static_cast<std::uint32_t>(guard.size());
  const std::uint32_t ng = m.ng;
  std::vector<std::uint32_t> first_own(k + 1, ng);
  m.first_triangle.assign(k + 1, 0);
  for (std::size_t p = 0; p < k; ++p) {
    Piece& pc = pieces[p];
    pc.vertices = pc.mesh.mesh.vertices.size();
    pc.triangles = pc.mesh.mesh.t2v.size();
    first_own[p + 1] = first_own[p] + static_cast<std::uint32_t>(pc.vertices - pc.fixed_global.size());
    m.first_triangle[p + 1] = m.first_triangle[p] + static_cast<std::uint32_t>(pc.triangles);
  }
  const std::size_t nv = first_own[k], nt = m.first_triangle[k];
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
    total.flips.interior_edges += pm.flips.interior_edges;  // corrected for the band by the stitch
    total.flips.rho_delaunay_edges += pm.flips.rho_delaunay_edges;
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

// The band around the seams: the vertices within two rings of a seam point, and the triangles
// touching them.
struct Band {
  std::vector<std::uint8_t> ring;  // per vertex: 1 seam point, 2/3 its first/second ring, 0 outside
  std::vector<std::uint8_t> in_band;  // per triangle
  std::vector<std::uint32_t> triangles;
};

Band find_band(const Merged& m, const Partition& part, const Packing& guard, const Arena& arena) {
  const Triangulation& tri = m.ct.tri;
  Band band;
  band.ring.assign(tri.vertices.size(), 0);
  for (std::size_t s = 0; s < part.domain.segments.size(); ++s) {
    if (!part.seam[s]) continue;
    for (std::uint32_t c = guard.chain_offsets[s] + 1; c + 1 < guard.chain_offsets[s + 1]; ++c) band.ring[guard.chain_points[c]] = 1;
  }
  for (std::uint8_t level = 1; level <= 2; ++level) {
    const std::vector<std::uint32_t> reached =
        collect(arena, m.first_triangle, [&](std::uint32_t b, std::uint32_t e, std::vector<std::uint32_t>& out) {
          for (std::uint32_t t = b; t < e; ++t) {
            const auto& tv = tri.t2v[t];
            if (band.ring[tv[0]] != level && band.ring[tv[1]] != level && band.ring[tv[2]] != level) continue;
            for (const std::uint32_t v : tv)
              if (band.ring[v] == 0) out.push_back(v);
          }
        });
    for (const std::uint32_t v : reached) band.ring[v] = static_cast<std::uint8_t>(level + 1);
  }
  band.in_band.assign(tri.t2v.size(), 0);
  band.triangles = collect(arena, m.first_triangle, [&](std::uint32_t b, std::uint32_t e, std::vector<std::uint32_t>& out) {
    for (std::uint32_t t = b; t < e; ++t) {
      const auto& tv = tri.t2v[t];
      if (!band.ring[tv[0]] && !band.ring[tv[1]] && !band.ring[tv[2]]) continue;
      out.push_back(t);
      band.in_band[t] = 1;
    }
  });
  return band;
}

// Each seam edge is on the boundary of the two subregions beside it: joins them across it and
// lifts the constraint. Returns the triangles on both sides of the seams.
std::vector<std::uint32_t> join_seams(Merged& m, SeamEdges& open, const std::vector<std::uint8_t>& is_seam_edge_point,
                                      const Arena& arena) {
  ConstrainedTriangulation& ct = m.ct;
  // Open sides whose two ends are seam points, in triangle order: (t, i) pairs, flat.
  const std::vector<std::uint32_t> open_sides =
      collect(arena, m.first_triangle, [&](std::uint32_t b, std::uint32_t e, std::vector<std::uint32_t>& out) {
        for (std::uint32_t t = b; t < e; ++t)
          for (std::uint32_t i = 0; i < 3; ++i) {
            if (ct.tri.t2t[t][i] != kNone) continue;
            const std::uint32_t va = ct.tri.t2v[t][(i + 1) % 3], vb = ct.tri.t2v[t][(i + 2) % 3];
            if (va < m.ng && vb < m.ng && is_seam_edge_point[va] && is_seam_edge_point[vb]) out.insert(out.end(), {t, i});
          }
      });
  std::vector<std::uint32_t> seam_triangles;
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
    seam_triangles.push_back(t);
    seam_triangles.push_back(u);
  }
  for (const auto& [key, side] : open)
    if (side.second != -1)
      throw InternalError("parallel stitch: seam edge (" + std::to_string(key >> 32) + ", " + std::to_string(key & 0xffffffffu) +
                          ") is not shared by two subregions");
  return seam_triangles;
}

// Smooths the band (its seam points and the subregions' own points move; junctions, boundary
// points and the band's rim do not) and returns the band triangles with a moved vertex.
std::vector<std::uint32_t> smooth_band(Merged& m, const Band& band, const ControlSpacing& spacing, const SmoothOptions& smooth,
                                       SmoothReport& report) {
  Triangulation& tri = m.ct.tri;
  // The band in local numbering: every triangle around a ring vertex is in it.
  std::vector<std::uint32_t> local(tri.vertices.size(), kNone), band_vertices;
  std::vector<std::array<std::uint32_t, 3>> band_t2v;
  for (const std::uint32_t t : band.triangles) {
    std::array<std::uint32_t, 3> lt{};
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t v = tri.t2v[t][i];
      if (local[v] == kNone) {
        local[v] = static_cast<std::uint32_t>(band_vertices.size());
        band_vertices.push_back(v);
      }
      lt[i] = local[v];
    }
    band_t2v.push_back(lt);
  }
  std::vector<Vec2> bx(band_vertices.size());
  std::vector<Metric> bm(band_vertices.size());
  std::vector<std::uint8_t> movable(band_vertices.size(), 0);
  for (std::size_t i = 0; i < band_vertices.size(); ++i) {
    const std::uint32_t v = band_vertices[i];
    bx[i] = tri.vertices[v];
    bm[i] = m.metrics[v];
    const bool own = v >= m.ng && !m.own_on_boundary[v - m.ng];
    const bool seam_point = v < m.ng && band.ring[v] == 1;
    movable[i] = (band.ring[v] != 0) && (own || seam_point);
  }
  SmoothOptions band_smooth = smooth;
  band_smooth.passes = std::max(1, smooth.passes);
  if (smooth.passes > 0) report = smooth_vertices(bx, bm, band_t2v, movable, spacing, band_smooth);
  std::vector<std::uint8_t> moved(band_vertices.size(), 0);
  for (std::size_t i = 0; i < band_vertices.size(); ++i) {
    moved[i] = bx[i] != tri.vertices[band_vertices[i]];
    tri.vertices[band_vertices[i]] = bx[i];
    m.metrics[band_vertices[i]] = bm[i];
  }
  // After the first flips the band is rho-Delaunay; the smoothing can only have spoilt the edges of
  // triangles with a moved vertex (an edge's test reads the four points of its two triangles, and
  // their metrics), so those are the seeds (412 moves on the 1e6-triangle square: the flips from
  // every band triangle took 13.6 ms, serial, at the end of the stitch).
  std::vector<std::uint32_t> touched;
  for (std::size_t b = 0; b < band.triangles.size(); ++b) {
    const auto& lt = band_t2v[b];
    if (moved[lt[0]] || moved[lt[1]] || moved[lt[2]]) touched.push_back(band.triangles[b]);
  }
  return touched;
}

}  // namespace

PackingMesh stitch(Subregions& sub, const Partition& part, const ControlSpacing& spacing, const TriangulateOptions& options,
                   const Arena& arena, const Executor* executor, ParallelReport& rep) {
  std::vector<std::uint8_t> is_seam_edge_point;
  SeamEdges open = seam_edges(part, sub.guard, is_seam_edge_point);
  Merged m = merge(sub, open, arena);
  PackingMesh out = part_totals(sub.pieces);
  Band band = find_band(m, part, sub.guard, arena);
  // The parts counted their rho-Delaunay edges; only the band's can change (its flips stay in it,
  // checked below): take its edges' count out now and put it back after the stitch.
  const double rho = options.flips.rho;
  const FlipReport band_before = count_rho_delaunay_edges(m.ct, m.metrics, rho, &arena, band.triangles, band.in_band);

  rep.seam_edges = open.size();
  const std::vector<std::uint32_t> seam_triangles = join_seams(m, open, is_seam_edge_point, arena);
  release_storage(open);

  FlipOptions quiet = options.flips;
  quiet.count_edges = false;
  std::vector<std::uint32_t> flipped;
  const FlipReport f1 = metric_flips(m.ct, m.metrics, quiet, seam_triangles, nullptr, &flipped);
  const bool escaped = std::any_of(flipped.begin(), flipped.end(), [&](std::uint32_t t) { return !band.in_band[t]; });
  if (escaped) {  // a flip left the band (not seen so far): take every triangle touching a ring vertex
    band.triangles.clear();
    for (std::uint32_t t = 0; t < m.ct.tri.t2v.size(); ++t) {
      const auto& tv = m.ct.tri.t2v[t];
      if (band.ring[tv[0]] || band.ring[tv[1]] || band.ring[tv[2]]) band.triangles.push_back(t);
    }
  }
  SmoothReport sr;
  const std::vector<std::uint32_t> touched = smooth_band(m, band, spacing, options.smooth, sr);
  FlipReport f2;  // nothing moved: nothing to flip (an empty start would mean every triangle)
  f2.converged = true;
  if (!touched.empty()) f2 = metric_flips(m.ct, m.metrics, quiet, touched, nullptr, &flipped);
  rep.stitch_flips = f1.flips + f2.flips;
  rep.stitch_moves = sr.moves;
  out.flips.flips += rep.stitch_flips;
  out.flips.converged = f1.converged && f2.converged;
  const bool escaped_again = escaped || std::any_of(flipped.begin(), flipped.end(), [&](std::uint32_t t) { return !band.in_band[t]; });
  if (options.flips.count_edges) {
    if (!escaped_again) {
      const FlipReport band_after = count_rho_delaunay_edges(m.ct, m.metrics, rho, &arena, band.triangles, band.in_band);
      out.flips.interior_edges += band_after.interior_edges - band_before.interior_edges;
      out.flips.rho_delaunay_edges += band_after.rho_delaunay_edges - band_before.rho_delaunay_edges;
    } else {  // the count of the whole mesh
      const FlipReport c = count_rho_delaunay_edges(m.ct, m.metrics, rho, executor);
      out.flips.interior_edges = c.interior_edges;
      out.flips.rho_delaunay_edges = c.rho_delaunay_edges;
    }
  }
  out.smoothing.moves += sr.moves;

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

}  // namespace bitemesh::parallel
