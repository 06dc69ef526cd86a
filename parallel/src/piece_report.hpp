// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The partitioned run's report by reductions (issue 28): what each process knows of its share,
// combined on rank 0 into the report one process makes of the whole mesh, to the bit. Private to
// parallel/.
#include <span>

#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/parallel/partitioned.hpp"
#include "distributed.hpp"

namespace bitemesh::parallel {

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
void count_pieces_rho_delaunay(const MeshPiece& piece, std::span<const Metric> metrics, double rho,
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
