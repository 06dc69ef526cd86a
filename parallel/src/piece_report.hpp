// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// What a partitioned run (issue 28) computes across its pieces, from what each process knows of
// its share: the report by reductions (combined on rank 0 into the report one process makes of the
// whole mesh, to the bit) and the regions' tags. Private to parallel/.
#include <span>

#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/parallel/partitioned.hpp"
#include "distributed.hpp"

namespace bitemesh::parallel {

// The whole mesh's id of a piece's local vertex v.
inline std::uint64_t piece_vertex_id(const MeshPiece& piece, std::uint32_t v) {
  return v < piece.own_vertices ? piece.first_vertex + v : piece.other_vertices[v - piece.own_vertices];
}

// The regions' tags over a partitioned mesh (finish()'s flood, which no piece can make alone):
// each piece's components (triangles joined across unconstrained sides, `t2t` and `t2c`), each
// region's seed (the lowest-numbered triangle of the whole mesh holding its point), and the sides
// between pieces go to rank 0, which joins the components across those sides and gives each
// joined set the tag of its first region, as the one-process flood does; every piece gets its
// components' tags back into piece.mesh.triangle_refs. Collective; a no-op (no message) when
// every tag is 0.
void tag_piece_regions(MeshPiece& piece, std::span<const std::array<std::uint32_t, 3>> t2t,
                       std::span<const std::array<std::uint8_t, 3>> t2c, std::span<const Domain::Region> regions,
                       const PartTransport& transport);

// The counts of the stitched meshes' reports (collapsed and gap points, flips, smoothing moves,
// the stitch's flips, moves and seam edges), each process's its share's: on rank 0, summed over
// the processes (pass counts: the largest; convergence: all of them), as the one-process run
// counts them. Elsewhere left as they are.
void reduce_counts(Result& r, ParallelReport& rep, const PartTransport& transport);

// The rho-Delaunay census of count_rho_delaunay_edges() (interior edges, and of those the
// rho-locally-Delaunay ones, each edge once from its lower triangle, in the mean of its
// quadrilateral's metrics), over the pieces: each counts the edges between two of its triangles,
// and rank 0 the edges between two pieces from the sides each sends. On rank 0, the number one
// process counts on the whole mesh; elsewhere, the piece's own edges'.
// `t2t`: the piece's triangle_neighbours(); `t2c`: its sides' constraints.
void count_pieces_rho_delaunay(const MeshPiece& piece, std::span<const std::array<std::uint32_t, 3>> t2t,
                               std::span<const std::array<std::uint8_t, 3>> t2c, std::span<const Metric> metrics, double rho,
                               const PartTransport& transport, FlipReport& flips);

// Measures this process's piece (QualityTally) against the control spacing, with the metrics at
// its vertices that the stitch left (`spacing_metrics`, freed once used), and against the input
// metric if there is one. r.quality gets the piece's per-triangle arrays (r.spacing_quality none:
// nothing writes them); their summaries are,
// on rank 0, the whole mesh's (the pieces' tallies summed, each edge two pieces hold taken once:
// the bits one process measures), and elsewhere of the piece alone. `vertices`: the whole mesh's.
// \throws InternalError if two pieces measure a shared edge differently.
void measure_pieces(const MeshPiece& piece, std::vector<Metric>&& spacing_metrics, const ControlSpacing& spacing,
                    const MetricField* input, std::uint64_t vertices, const Executor* executor,
                    const PartTransport& transport, Result& r);

}  // namespace bitemesh::parallel
