// SPDX-License-Identifier: BSD-3-Clause
// The parallel driver (parallel/generate.hpp): core's stages, with bite and triangulate replaced
// by the partition, the subregions (subregions.hpp) on the arena (arena.hpp), spread over
// processes when there is a transport (exchange.hpp), and the stitch (stitch.hpp).
#include "bitemesh/parallel/generate.hpp"

#include "bitemesh/parallel/detail/bite_partitioned.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <vector>

#include "arena.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/pipeline.hpp"
#include "bitemesh/core/storage.hpp"
#include "bitemesh/core/triangulation/triangulation.hpp"
#include "distributed.hpp"
#include "exchange.hpp"
#include "piece_report.hpp"
#include "stitch.hpp"
#include "subregions.hpp"
#include "wire.hpp"

namespace bitemesh::parallel {
namespace {

using clock = std::chrono::steady_clock;

double seconds_since(clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); }

// Step 4 on one process: a subregion is meshed as soon as it is resolved, i.e. once it and every
// earlier one are bitten: no barrier between biting and meshing, so the tail of one overlaps the
// other (two barriers left a thread idle for 0.044 s of the 1e6-triangle square's 1.03 s of parts
// on 2 threads). The tasks take the subregions to bite in order, whichever of them runs.
void bite_and_mesh(const Arena& arena, Subregions& sub, const PartTask& bite_one, const PartTask& mesh_one,
                   ParallelReport& rep) {
  const std::size_t k = sub.pieces.size();
  std::mutex resolving;
  std::vector<std::uint8_t> bitten(k, 0);
  std::size_t resolved = 0, own = 0;
  // Set, under the lock, by the resolution that threw: the tasks still biting then stand down
  // instead of resolving again. Without it a later task re-resolved the failed part and threw
  // InternalError("out of order"), and TBB rethrew whichever error reached the group first
  // (seen once in CI: the point budget's BudgetExceeded masked by the InternalError).
  bool failed = false;
  std::atomic<std::size_t> next_bite{0};
  arena.run_graph([&](const Arena::Spawn& spawn) {
    for (std::size_t i = 0; i < k; ++i)
      spawn([&] {
        const std::size_t p = next_bite++;
        bite_one(p);
        std::vector<std::size_t> ready;
        {
          const std::lock_guard<std::mutex> lock(resolving);
          if (failed) return;
          bitten[p] = 1;
          try {
            for (; resolved < k && bitten[resolved]; ++resolved) {
              rep.dropped += sub.resolve_part(resolved);
              own += sub.pieces[resolved].own_points();
              sub.check_total(own);  // a prefix of the subregions is over the limit iff all are
              ready.push_back(resolved);
            }
          } catch (...) {
            failed = true;
            throw;
          }
        }
        for (const std::size_t q : ready) spawn([&mesh_one, q] { mesh_one(q); });
      });
  });
}

// The subregions' biting counts and times as the whole run's, and a PartReport for each.
BiteStats sum_parts(const Subregions& sub, const Partition& part, Timings& timings, ParallelReport& rep) {
  BiteStats b;
  for (std::size_t p = 0; p < sub.pieces.size(); ++p) {
    const Piece& pc = sub.pieces[p];
    rep.part.push_back({part.parts[p].estimated_vertices, part.parts[p].coherence, pc.fixed_global.size(), pc.vertices,
                        pc.triangles, pc.seconds});
    const BiteStats& s = pc.stats;
    b.fixed += s.fixed;
    b.interior += s.interior;
    b.candidates += s.candidates;
    b.stale += s.stale;
    b.covered += s.covered;
    b.tree_queries += s.tree_queries;
    b.neighbours += s.neighbours;
    b.intersections += s.intersections;
    b.metric_evaluations += s.metric_evaluations;
    rep.frozen += s.frozen;
    timings.biting += pc.bite_seconds;
  }
  // The protection's counts: it was bitten once, for every subregion.
  b.vertices = sub.guard.stats.vertices;
  b.segment_points = sub.guard.stats.segment_points;
  b.rejected_boundary = sub.guard.stats.rejected_boundary;
  b.shrunk_boundary = sub.guard.stats.shrunk_boundary;
  return b;
}

}  // namespace

PartitionedPacking bite_partitioned(const Domain& prepared, const ControlSpacing& spacing, const Options& options,
                                    const ParallelOptions& po) {
  PartitionedPacking out;
  out.partition = partition(prepared, spacing, po.partition);
  Subregions sub(out.partition, spacing, options);
  const Arena arena(po.threads);
  arena.run(sub.pieces.size(), [&](std::size_t p) { sub.bite_piece(p); });
  out.dropped = sub.resolve_conflicts();
  std::size_t own = 0;
  for (Piece& pc : sub.pieces) {
    out.fixed.push_back(pc.fixed_global);
    own += pc.own_points();
    out.parts.push_back(std::move(pc.packing));
  }
  sub.check_total(own);
  out.protection = std::move(sub.guard);
  return out;
}

Result generate(const Domain& input, const MetricField* metric, const Options& options, const ParallelOptions& po,
                ParallelReport* report_out) {
  return generate_distributed(input, metric, options, po, report_out, nullptr);
}

namespace {

// The partitioned run's ending (generate_partitioned()): this process's piece, numbered within
// the whole mesh, and on rank 0 every piece's summary.
void finish_piece(PieceStitch& ps, const Partition& part, const std::vector<std::size_t>& mine, std::uint32_t first_vertex,
                  std::uint32_t first_triangle, std::size_t input_vertices, std::uint64_t protection, std::uint64_t vertices,
                  const PartTransport& transport, PartitionedResult& out) {
  MeshPiece& piece = out.piece;
  piece.rank = transport.rank();
  piece.mesh = finish(ps.mesh, part.domain, input_vertices, false);  // the regions: tag_piece_regions()
  piece.first_vertex = first_vertex;
  piece.own_vertices = ps.own_vertices;
  piece.other_vertices = std::move(ps.other_vertices);
  piece.first_triangle = first_triangle;
  for (const std::size_t p : mine) piece.subregions.push_back(static_cast<std::uint32_t>(p));
  // Every process's counts, for the totals and the edge offsets; the rest to rank 0 only.
  std::vector<std::byte> counts;
  wire::Writer cw(counts);
  cw.value<std::uint64_t>(piece.mesh.vertices.size());
  cw.value<std::uint64_t>(piece.mesh.t2v.size());
  cw.value<std::uint64_t>(piece.mesh.e2v.size());
  const std::vector<std::vector<std::byte>> all = transport.all_gather(std::move(counts));
  std::vector<std::array<std::uint64_t, 3>> c(all.size());
  for (std::size_t r = 0; r < all.size(); ++r) {
    wire::Reader rd(all[r]);
    for (auto& x : c[r]) x = rd.value<std::uint64_t>();
  }
  out.protection = protection;
  out.vertices = vertices;
  for (std::size_t r = 0; r < c.size(); ++r) {
    if (static_cast<int>(r) == piece.rank) piece.first_edge = out.edges;
    out.triangles += c[r][1];
    out.edges += c[r][2];
  }
  std::vector<std::byte> summary;
  wire::Writer w(summary);
  w.value<std::uint64_t>(piece.first_vertex);
  w.value<std::uint64_t>(piece.own_vertices);
  w.value<std::uint64_t>(piece.first_triangle);
  w.array(piece.other_vertices);
  w.array(piece.subregions);
  std::vector<std::vector<std::byte>> pieces = transport.gather(std::move(summary));
  for (std::size_t r = 0; r < pieces.size(); ++r) {
    wire::Reader rd(pieces[r]);
    PieceSummary ps_r;
    ps_r.rank = static_cast<int>(r);
    ps_r.vertices = c[r][0];
    ps_r.triangles = c[r][1];
    ps_r.edges = c[r][2];
    ps_r.first_vertex = rd.value<std::uint64_t>();
    ps_r.own_vertices = rd.value<std::uint64_t>();
    ps_r.first_triangle = rd.value<std::uint64_t>();
    rd.array(ps_r.other_vertices);
    rd.array(ps_r.subregions);
    out.pieces.push_back(std::move(ps_r));
  }
  std::uint64_t e = 0;
  for (PieceSummary& ps_r : out.pieces) {
    ps_r.first_edge = e;
    e += ps_r.edges;
  }
}

// The whole mesh as rank 0's piece (a run too small to partition: every process made it).
void whole_piece(Mesh&& mesh, const PartTransport& transport, PartitionedResult& out) {
  out.vertices = mesh.vertices.size();
  out.triangles = mesh.t2v.size();
  out.edges = mesh.e2v.size();
  out.piece.rank = transport.rank();
  if (transport.rank() == 0) {
    out.piece.own_vertices = out.vertices;
    out.piece.subregions = {0};
    out.piece.mesh = std::move(mesh);
  } else {
    out.piece.first_vertex = out.vertices;
    out.piece.first_triangle = out.triangles;
    out.piece.first_edge = out.edges;
    out.piece.mesh.source = mesh.source;
    mesh = Mesh{};
  }
  if (transport.rank() != 0) return;
  for (int r = 0; r < transport.size(); ++r) {
    PieceSummary ps;
    ps.rank = r;
    if (r == 0) {
      ps.vertices = ps.own_vertices = out.vertices;
      ps.triangles = out.triangles;
      ps.edges = out.edges;
      ps.subregions = {0};
    } else {
      ps.first_vertex = out.vertices;
      ps.first_triangle = out.triangles;
      ps.first_edge = out.edges;
    }
    out.pieces.push_back(std::move(ps));
  }
}

}  // namespace

Result generate_distributed(const Domain& input, const MetricField* metric, const Options& options, const ParallelOptions& po,
                            ParallelReport* report_out, const PartTransport* transport) {
  return run_distributed(input, metric, options, po, report_out, transport, nullptr);
}

PartitionedResult generate_partitioned(const Domain& input, const MetricField* metric, const Options& options,
                                       const ParallelOptions& po, ParallelReport* report_out, const PartTransport& transport) {
  PartitionedResult out;
  out.result = run_distributed(input, metric, options, po, report_out, &transport, &out);
  return out;
}

Result run_distributed(const Domain& input, const MetricField* metric, const Options& options, const ParallelOptions& po,
                       ParallelReport* report_out, const PartTransport* transport, PartitionedResult* partitioned) {
  const auto start = clock::now();
  auto progress = [&](std::string_view stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  if (po.threads < 0) throw InvalidInput("the thread count must be >= 0", {{}, 0, "options"});
  const Arena arena(po.threads);
  const Executor* executor = options.executor ? options.executor : &arena;  // core's loops too
  ParallelReport rep;
  rep.threads = arena.threads();
  rep.processes = transport ? transport->size() : 1;
  auto finish = [&](Result&& r) {
    if (report_out) *report_out = std::move(rep);
    progress("done", 1.0);
    r.timings.total = seconds_since(start);
    return std::move(r);
  };

  Timings timings;
  PreparedDomain prepared = prepare(input, metric, options.prepare, options.spacing, options.bite.boundary_length, executor);
  timings.boundary = prepared.seconds;
  progress("spacing", 0.0);
  auto t0 = clock::now();
  const ControlSpacing spacing(prepared.domain, metric, options.spacing, executor);
  timings.spacing = seconds_since(t0);

  const bool wanted = po.partition.parts > 1 ||
                      (po.partition.parts == 0 && spacing.report().estimated_vertices >= po.min_parallel_vertices);
  Partition part;
  if (wanted) {
    progress("decompose", 0.0);
    t0 = clock::now();
    part = partition(prepared.domain, spacing, po.partition);
    rep.timings.decompose = seconds_since(t0);
  }
  if (!wanted || part.parts.size() <= 1) {
    Result r = mesh_whole(std::move(prepared), spacing, metric, timings, options, executor);
    const Timings& t = r.timings;
    rep.part.push_back({spacing.report().estimated_vertices, 1.0, r.mesh.e2v.size(), r.mesh.vertices.size(),
                        r.mesh.t2v.size(), t.biting + t.triangulation + t.flips + t.gaps + t.smoothing});
    if (partitioned) {
      whole_piece(std::move(r.mesh), *transport, *partitioned);
      if (transport->rank() != 0)  // its piece is empty: so are its per-triangle measures
        for (QualityReport* q : {&r.quality, &r.spacing_quality}) {
          release_storage(q->quality);
          release_storage(q->nonconformity);
        }
    }
    return finish(std::move(r));
  }
  rep.parts = static_cast<int>(part.parts.size());
  rep.cuts = part.cuts;
  rep.nudged_cuts = part.nudged;
  for (const std::uint8_t s : part.seam) rep.seam_segments += s;

  // Seams first: the protection of every vertex and segment of the partitioned domain.
  progress("seams", 0.0);
  t0 = clock::now();
  Subregions sub(part, spacing, options);
  for (std::size_t s = 0; s < part.domain.segments.size(); ++s)
    if (part.seam[s]) rep.seam_points += sub.guard.chain_offsets[s + 1] - sub.guard.chain_offsets[s] - 2;
  rep.timings.seams = seconds_since(t0);

  // The subregions, concurrently. Each task touches its own Piece only.
  progress("biting", 0.0);
  t0 = clock::now();
  const PartTask bite_one = [&](std::size_t p) {
    const auto tp = clock::now();
    sub.bite_piece(p);
    sub.pieces[p].bite_seconds = seconds_since(tp);
  };
  const PartTask mesh_one = [&](std::size_t p) {
    const auto tp = clock::now();
    sub.mesh_piece(p, options.triangulation);
    sub.pieces[p].seconds = sub.pieces[p].bite_seconds + seconds_since(tp);
  };
  if (!transport) {
    bite_and_mesh(arena, sub, bite_one, mesh_one, rep);
  } else {
    exchange_packings(arena, *transport, part, sub, bite_one);
    rep.dropped = sub.resolve_conflicts();
    std::size_t own = 0;
    for (const Piece& pc : sub.pieces) own += pc.own_points();
    sub.check_total(own);
    if (partitioned) {
      mesh_and_count(arena, *transport, sub, mesh_one);
      rep.timings.parts = seconds_since(t0);
      progress("stitch", 0.0);
      t0 = clock::now();
      const std::size_t k = sub.pieces.size();
      const std::vector<std::size_t> mine = share(k, transport->size(), transport->rank());
      std::vector<int> rank_of_part(k);
      for (std::size_t p = 0; p < k; ++p) rank_of_part[p] = owner(p, k, transport->size());
      std::uint32_t first = 0;
      while (first < k && rank_of_part[first] < transport->rank()) ++first;
      const auto last = static_cast<std::uint32_t>(first + mine.size());
      const auto ng = static_cast<std::uint32_t>(sub.guard.size());
      std::uint32_t vertex_base = ng, triangle_base = 0;
      std::uint64_t vertices = ng;
      for (std::size_t p = 0; p < k; ++p) {
        const std::size_t own_p = sub.pieces[p].vertices - sub.pieces[p].fixed_global.size();
        vertices += own_p;
        if (p < first) {
          vertex_base += static_cast<std::uint32_t>(own_p);
          triangle_base += static_cast<std::uint32_t>(sub.pieces[p].triangles);
        }
      }
      PieceStitch ps = stitch_partitioned(sub, part, spacing, options.triangulation, arena, *transport, rank_of_part, first, last,
                                          vertex_base, triangle_base, rep);
      const BiteStats biting = sum_parts(sub, part, timings, rep);
      Result r;
      r.timings = timings;
      r.timings.triangulation = ps.totals.triangulation_seconds;
      r.timings.flips = ps.totals.flip_seconds;
      r.timings.gaps = ps.totals.gap_seconds;
      r.timings.smoothing = ps.totals.smoothing.seconds;
      r.spacing = spacing.report();
      r.biting = biting;
      r.flips = ps.totals.flips;
      r.smoothing = ps.totals.smoothing;
      r.collapsed_points = ps.totals.collapsed_points;
      r.gap_points = ps.totals.gap_points;
      r.gap_passes = ps.totals.gap_passes;
      r.merged_vertices = prepared.merged_vertices;
      r.curves = prepared.curves;
      finish_piece(ps, part, mine, vertex_base, triangle_base, prepared.domain.vertices.size(), ng, vertices, *transport,
                   *partitioned);
      r.domain = std::move(prepared.domain);
      reduce_counts(r, rep, *transport);
      {
        MeshPiece& piece = partitioned->piece;
        const std::vector<std::array<std::uint32_t, 3>> t2t = triangle_neighbours(piece.mesh.vertices.size(), piece.mesh.t2v);
        tag_piece_regions(piece, t2t, ps.mesh.t2c, part.domain.regions, *transport);
        if (options.triangulation.flips.count_edges)
          count_pieces_rho_delaunay(piece, t2t, ps.mesh.t2c, ps.mesh.metrics, options.triangulation.flips.rho, *transport, r.flips);
        release_storage(ps.mesh.t2c);
      }
      rep.timings.stitch = seconds_since(t0);
      if (options.measure) {  // by reductions: on rank 0, the one-process report's bits
        progress("quality", 0.0);
        t0 = clock::now();
        measure_pieces(partitioned->piece, std::move(ps.mesh.metrics), spacing, metric, vertices, executor, *transport, r);
        r.timings.quality = seconds_since(t0);
      }
      return finish(std::move(r));
    }
    if (!gather_meshes(arena, *transport, sub, mesh_one)) {  // not rank 0: its share is sent
      rep.timings.parts = seconds_since(t0);
      Result r;
      r.spacing = spacing.report();
      r.timings = timings;
      r.merged_vertices = prepared.merged_vertices;
      r.curves = prepared.curves;
      r.domain = std::move(prepared.domain);
      rep.part.clear();
      return finish(std::move(r));
    }
  }
  rep.timings.parts = seconds_since(t0);

  // Stitch, in subregion order.
  progress("stitch", 0.0);
  t0 = clock::now();
  PackingMesh whole = stitch(sub, part, spacing, options.triangulation, arena, rep);
  const BiteStats biting = sum_parts(sub, part, timings, rep);
  timings.triangulation = whole.triangulation_seconds;
  timings.flips = whole.flip_seconds;
  timings.gaps = whole.gap_seconds;
  timings.smoothing = whole.smoothing.seconds;
  whole.smoothing.seconds = 0;  // the stages' sums over the threads are in the timings only
  rep.timings.stitch = seconds_since(t0);
  return finish(conclude(std::move(prepared), spacing, metric, &part.domain, std::move(whole), biting, timings, options, executor));
}

}  // namespace bitemesh::parallel
