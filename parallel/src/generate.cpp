#include "bitemesh/parallel/generate.hpp"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <string>
#include <unordered_map>

#include "bitemesh/core/cdt.hpp"
#include "bitemesh/core/error.hpp"

namespace bitemesh::parallel {
namespace {

using clock = std::chrono::steady_clock;
constexpr std::uint32_t kNone = Triangulation::kNone;

double seconds_since(clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); }

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

// One subregion: its domain, which protection points it holds, and what it made.
struct Piece {
  Domain domain;
  std::vector<std::uint32_t> vertex_map, segment_map;
  std::vector<std::uint32_t> fixed_global;  // protection point (of the whole packing) of each fixed point
  PackingMesh mesh;
  BiteStats stats;
  double seconds = 0, bite_seconds = 0;
};

}  // namespace

Result generate(const Domain& input, const MetricField* metric, const Options& options, const ParallelOptions& po,
                ParallelReport* report_out) {
  const auto start = clock::now();
  auto progress = [&](std::string_view stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  if (options.threads < 0) throw InvalidInput("the thread count must be >= 0", {{}, 0, "options"});
  ParallelReport rep;
  Result r = prepare_domain(input, metric, options);
  progress("spacing", 0.0);
  auto t0 = clock::now();
  const ControlSpacing spacing(r.domain, metric, options.spacing);
  r.timings.spacing = seconds_since(t0);

  const bool wanted = po.partition.parts > 1 ||
                      (po.partition.parts == 0 && spacing.report().estimated_vertices >= po.min_parallel_vertices);
  Partition part;
  if (wanted) {
    progress("decompose", 0.0);
    t0 = clock::now();
    part = partition(r.domain, spacing, po.partition);
    r.timings.decompose = seconds_since(t0);
  }
  if (!wanted || part.parts.size() <= 1) {
    mesh_prepared(r, spacing, options);
    rep.part.push_back({spacing.report().estimated_vertices, 1.0, r.mesh.e2v.size(), r.mesh.vertices.size(),
                        r.mesh.t2v.size(), r.timings.biting + r.timings.triangulation + r.timings.flips +
                                               r.timings.gaps + r.timings.smoothing});
    if (report_out) *report_out = std::move(rep);
    progress("done", 1.0);
    r.timings.total = seconds_since(start);
    return r;
  }
  const Domain& pd = part.domain;
  rep.parts = static_cast<int>(part.parts.size());
  rep.cuts = part.cuts;
  rep.nudged_cuts = part.nudged;
  for (const std::uint8_t s : part.seam) rep.seam_segments += s;

  // Seams first: the protection of every vertex and segment of the partitioned domain.
  progress("seams", 0.0);
  t0 = clock::now();
  BiteOptions bite_options = options.bite;
  bite_options.max_points = std::min<std::size_t>(
      bite_options.max_points, static_cast<std::size_t>(4.0 * options.spacing.max_vertices) + 1000);
  bite_options.progress = nullptr;
  const Packing guard = protect_boundary(pd, spacing, bite_options);
  std::vector<std::uint32_t> point_of_vertex(pd.vertices.size(), kNone);
  for (std::uint32_t i = 0; i < guard.size(); ++i)
    if (guard.kind[i] == PointKind::kVertex) point_of_vertex[static_cast<std::size_t>(guard.entity[i])] = i;
  for (std::size_t s = 0; s < pd.segments.size(); ++s)
    if (part.seam[s]) rep.seam_points += guard.chain_offsets[s + 1] - guard.chain_offsets[s] - 2;

  const std::size_t k = part.parts.size();
  std::vector<Piece> pieces(k);
  for (std::size_t p = 0; p < k; ++p) {
    Piece& pc = pieces[p];
    pc.domain = part_domain(part, p, pc.vertex_map, pc.segment_map);
  }
  r.timings.seams = seconds_since(t0);

  // The subregions, concurrently. Each task touches its own Piece only.
  progress("biting", 0.0);
  t0 = clock::now();
  BiteOptions part_bite = bite_options;
  part_bite.boundary_given = true;
  Options part_options = options;
  part_options.gaps.split_boundary = false;
  part_options.progress = nullptr;
  auto run_piece = [&](std::size_t p) {
    const auto tp = clock::now();
    Piece& pc = pieces[p];
    std::vector<FixedPoint> fixed;
    for (std::uint32_t v = 0; v < pc.vertex_map.size(); ++v) {
      const std::uint32_t g = point_of_vertex[pc.vertex_map[v]];
      if (g == kNone) continue;  // a loose vertex outside the domain (none reach a part)
      fixed.push_back({guard.points[g], guard.metrics[g], guard.scale[g], -1, static_cast<std::int32_t>(v)});
      pc.fixed_global.push_back(g);
    }
    for (std::uint32_t j = 0; j < pc.segment_map.size(); ++j) {
      const std::uint32_t s = pc.segment_map[j];
      for (std::uint32_t c = guard.chain_offsets[s] + 1; c + 1 < guard.chain_offsets[s + 1]; ++c) {
        const std::uint32_t g = guard.chain_points[c];
        fixed.push_back({guard.points[g], guard.metrics[g], guard.scale[g], static_cast<std::int32_t>(j), -1});
        pc.fixed_global.push_back(g);
      }
    }
    Packing packing = bite(pc.domain, spacing, part_bite, fixed);
    pc.stats = packing.stats;
    pc.bite_seconds = seconds_since(tp);
    pc.mesh = mesh_packing(pc.domain, std::move(packing), spacing, part_options);
    pc.seconds = seconds_since(tp);
  };
  const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  rep.threads = threads;
  // More threads than cores (a determinism test, say) needs the process-wide limit raised, for the
  // duration of this call only.
  std::optional<tbb::global_control> allow;
  if (threads > static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)))
    allow.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, k, [&](std::size_t p) { run_piece(p); });
  });
  r.timings.parts = seconds_since(t0);

  // Stitch: merge in subregion order. Vertices: the protection points, then each subregion's own.
  progress("stitch", 0.0);
  t0 = clock::now();
  const auto ng = static_cast<std::uint32_t>(guard.size());
  std::size_t nv = ng, nt = 0;
  for (const Piece& pc : pieces) {
    nv += pc.mesh.mesh.vertices.size() - pc.fixed_global.size();
    nt += pc.mesh.mesh.t2v.size();
  }
  ConstrainedTriangulation ct;
  ct.tri.vertices.reserve(nv);
  ct.tri.vertices.assign(guard.points.begin(), guard.points.end());
  std::vector<Metric> metrics(guard.metrics.begin(), guard.metrics.end());
  metrics.reserve(nv);
  ct.tri.t2v.reserve(nt);
  ct.tri.t2t.reserve(nt);
  ct.t2c.reserve(nt);
  std::vector<std::uint32_t> first_own(k + 1, 0);  // first merged vertex id of each subregion's own points
  for (std::size_t p = 0; p < k; ++p) {
    Piece& pc = pieces[p];
    const Mesh& m = pc.mesh.mesh;
    const auto nfixed = static_cast<std::uint32_t>(pc.fixed_global.size());
    const auto vbase = static_cast<std::uint32_t>(ct.tri.vertices.size());
    const auto tbase = static_cast<std::uint32_t>(ct.tri.t2v.size());
    first_own[p] = vbase;
    for (std::uint32_t v = nfixed; v < m.vertices.size(); ++v) {
      ct.tri.vertices.push_back(m.vertices[v]);
      metrics.push_back(pc.mesh.metrics[v]);
    }
    auto global = [&](std::uint32_t v) { return v < nfixed ? pc.fixed_global[v] : vbase + (v - nfixed); };
    for (std::size_t t = 0; t < m.t2v.size(); ++t) {
      ct.tri.t2v.push_back({global(m.t2v[t][0]), global(m.t2v[t][1]), global(m.t2v[t][2])});
      std::array<std::uint32_t, 3> n = pc.mesh.t2t[t];
      for (auto& u : n)
        if (u != kNone) u += tbase;
      ct.tri.t2t.push_back(n);
      ct.t2c.push_back(pc.mesh.t2c[t]);
    }
    rep.part.push_back({part.parts[p].estimated_vertices, part.parts[p].coherence, nfixed, m.vertices.size(),
                        m.t2v.size(), pc.seconds});
    r.biting.fixed += pc.stats.fixed;
    r.biting.interior += pc.stats.interior;
    r.biting.candidates += pc.stats.candidates;
    r.biting.stale += pc.stats.stale;
    r.biting.covered += pc.stats.covered;
    r.biting.tree_queries += pc.stats.tree_queries;
    r.biting.neighbours += pc.stats.neighbours;
    r.biting.intersections += pc.stats.intersections;
    r.biting.metric_evaluations += pc.stats.metric_evaluations;
    rep.frozen += pc.stats.frozen;
    r.gap_points += pc.mesh.gap_points;
    r.gap_passes = std::max(r.gap_passes, pc.mesh.gap_passes);
    r.flips.flips += pc.mesh.flips.flips;
    r.flips.passes = std::max(r.flips.passes, pc.mesh.flips.passes);
    r.smoothing.moves += pc.mesh.smoothing.moves;
    r.smoothing.passes = std::max(r.smoothing.passes, pc.mesh.smoothing.passes);
    r.timings.biting += pc.bite_seconds;
    r.timings.triangulation += pc.mesh.triangulation_seconds;
    r.timings.flips += pc.mesh.flip_seconds;
    r.timings.gaps += pc.mesh.gap_seconds;
    r.timings.smoothing += pc.mesh.smoothing.seconds;
    pc.mesh = PackingMesh{};
  }
  first_own[k] = static_cast<std::uint32_t>(ct.tri.vertices.size());
  r.biting.vertices = guard.stats.vertices;
  r.biting.segment_points = guard.stats.segment_points;
  r.biting.rejected_boundary = guard.stats.rejected_boundary;
  r.biting.shrunk_boundary = guard.stats.shrunk_boundary;

  // Seam edges: consecutive points of a seam's chain. Each is on the boundary of the two
  // subregions beside it: join them across it and lift the constraint.
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, int>> open;
  std::vector<std::uint8_t> is_seam_edge_point(ng, 0);
  for (std::size_t s = 0; s < pd.segments.size(); ++s) {
    if (!part.seam[s]) continue;
    for (std::uint32_t c = guard.chain_offsets[s]; c + 1 < guard.chain_offsets[s + 1]; ++c) {
      open.emplace(edge_key(guard.chain_points[c], guard.chain_points[c + 1]), std::make_pair(kNone, 0));
      is_seam_edge_point[guard.chain_points[c]] = is_seam_edge_point[guard.chain_points[c + 1]] = 1;
    }
  }
  rep.seam_edges = open.size();
  std::vector<std::uint32_t> seam_triangles;
  for (std::uint32_t t = 0; t < ct.tri.t2v.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      if (ct.tri.t2t[t][i] != kNone) continue;
      const std::uint32_t a = ct.tri.t2v[t][(i + 1) % 3], b = ct.tri.t2v[t][(i + 2) % 3];
      if (a >= ng || b >= ng || !is_seam_edge_point[a] || !is_seam_edge_point[b]) continue;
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
      throw Error("parallel stitch: seam edge (" + std::to_string(key >> 32) + ", " + std::to_string(key & 0xffffffffu) +
                  ") is not shared by two subregions");
  open = {};

  FlipOptions stitch_flips = options.flips;
  stitch_flips.count_edges = false;
  const FlipReport f1 = metric_flips(ct, metrics, stitch_flips, seam_triangles);
  // The band: vertices within two rings of a seam point; its triangles are those touching it.
  std::vector<std::uint8_t> ring(ct.tri.vertices.size(), 0);  // 1: seam point, 2/3: first/second ring
  for (std::size_t s = 0; s < pd.segments.size(); ++s) {
    if (!part.seam[s]) continue;
    for (std::uint32_t c = guard.chain_offsets[s] + 1; c + 1 < guard.chain_offsets[s + 1]; ++c) {
      ring[guard.chain_points[c]] = 1;
    }
  }
  for (std::uint8_t level = 1; level <= 2; ++level)
    for (const auto& t : ct.tri.t2v) {
      bool touches = false;
      for (const std::uint32_t v : t) touches |= ring[v] == level;
      if (touches)
        for (const std::uint32_t v : t)
          if (ring[v] == 0) ring[v] = static_cast<std::uint8_t>(level + 1);
    }
  std::vector<std::uint32_t> band_triangles, local(ct.tri.vertices.size(), kNone), band_vertices;
  std::vector<std::array<std::uint32_t, 3>> band_t2v;
  for (std::uint32_t t = 0; t < ct.tri.t2v.size(); ++t) {
    const auto& tv = ct.tri.t2v[t];
    if (!ring[tv[0]] && !ring[tv[1]] && !ring[tv[2]]) continue;
    band_triangles.push_back(t);
    std::array<std::uint32_t, 3> lt{};
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t v = tv[i];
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
    bx[i] = ct.tri.vertices[v];
    bm[i] = metrics[v];
    // Seam points and the subregions' own points within the band move; junctions, boundary points
    // and the band's rim do not.
    const bool own = v >= ng;
    const bool seam_point = v < ng && ring[v] == 1;
    movable[i] = (ring[v] != 0) && (own || seam_point);
  }
  SmoothOptions band_smooth = options.smooth;
  band_smooth.passes = std::max(1, options.smooth.passes);
  SmoothReport sr;
  if (options.smooth.passes > 0) sr = smooth_vertices(bx, bm, band_t2v, movable, spacing, band_smooth);
  for (std::size_t i = 0; i < band_vertices.size(); ++i) {
    ct.tri.vertices[band_vertices[i]] = bx[i];
    metrics[band_vertices[i]] = bm[i];
  }
  FlipOptions final_flips = options.flips;
  final_flips.count_edges = true;
  const FlipReport f2 = metric_flips(ct, metrics, final_flips, band_triangles);
  rep.stitch_flips = f1.flips + f2.flips;
  rep.stitch_moves = sr.moves;
  r.flips.flips += rep.stitch_flips;
  r.flips.converged = f1.converged && f2.converged;
  r.flips.interior_edges = f2.interior_edges;
  r.flips.rho_delaunay_edges = f2.rho_delaunay_edges;
  r.smoothing.moves += sr.moves;

  // The mesh: boundary edges are the chains of the input's segments (pieces), not the seams.
  Mesh& mesh = r.mesh;
  mesh.source = r.domain.source;
  mesh.vertices = std::move(ct.tri.vertices);
  mesh.t2v = std::move(ct.tri.t2v);
  mesh.triangle_refs.assign(mesh.t2v.size(), 0);
  mesh.vertex_refs.assign(mesh.vertices.size(), 0);
  for (std::size_t s = 0; s < pd.segments.size(); ++s) {
    if (part.seam[s]) continue;
    const int marker = s < pd.segment_markers.size() ? pd.segment_markers[s] : 0;
    for (std::uint32_t c = guard.chain_offsets[s]; c + 1 < guard.chain_offsets[s + 1]; ++c) {
      mesh.e2v.push_back({guard.chain_points[c], guard.chain_points[c + 1]});
      mesh.edge_refs.push_back(marker);
    }
    for (std::uint32_t c = guard.chain_offsets[s] + 1; c + 1 < guard.chain_offsets[s + 1]; ++c)
      mesh.vertex_refs[guard.chain_points[c]] = marker;
  }
  const std::size_t input_vertices = r.domain.vertices.size();  // partition() appends its junctions
  std::vector<std::uint32_t> point_of_input(input_vertices, kNone);
  for (std::uint32_t i = 0; i < ng; ++i) {
    if (guard.kind[i] != PointKind::kVertex) continue;
    const auto v = static_cast<std::size_t>(guard.entity[i]);
    if (v < input_vertices) {
      mesh.vertex_refs[i] = v < pd.vertex_markers.size() ? pd.vertex_markers[v] : 0;
      mesh.corners.push_back(i);
      point_of_input[v] = i;
    } else {
      mesh.vertex_refs[i] = v < pd.vertex_markers.size() ? pd.vertex_markers[v] : 0;
    }
  }
  for (const std::uint32_t v : r.domain.required_vertices)
    if (v < input_vertices && point_of_input[v] != kNone) mesh.required_vertices.push_back(point_of_input[v]);
  r.timings.stitch = seconds_since(t0);

  if (options.measure) {
    progress("quality", 0.0);
    t0 = clock::now();
    r.quality = measure_quality(mesh.vertices, mesh.t2v, spacing);
    r.timings.quality = seconds_since(t0);
  }
  r.spacing = spacing.report();
  if (report_out) *report_out = std::move(rep);
  progress("done", 1.0);
  r.timings.total = seconds_since(start);
  return r;
}

}  // namespace bitemesh::parallel
