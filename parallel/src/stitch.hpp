// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Step 5 of parallel/generate.hpp: the subregions' meshes merged into one triangulation of the
// partitioned domain, with no trace of the seams. Private to parallel/.
#include "arena.hpp"
#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/pipeline.hpp"
#include "bitemesh/parallel/generate.hpp"
#include "bitemesh/parallel/partition.hpp"
#include "distributed.hpp"
#include "subregions.hpp"

namespace bitemesh::parallel {

// Merges every subregion's mesh in subregion order (vertices: the protection points, then each
// subregion's own), joins the two sides of every seam edge and lifts its constraint, and stitches
// each neighbouring pair's band (seam_band.hpp: flips from its seams outward, smoothing two rings
// wide around them, flips again), the pairs concurrently. Consumes the
// pieces' meshes. The result is a PackingMesh of sub.guard's domain (part.domain), its provenance
// in that domain's numbering, its counts and reports those of the parts plus the stitch's, and its
// adjacency already freed; rep gets the seam edges, stitch flips and moves.
// \throws InternalError if a seam edge is not shared by exactly two subregions.
PackingMesh stitch(Subregions& sub, const Partition& part, const ControlSpacing& spacing, const TriangulateOptions& options,
                   const Arena& arena, ParallelReport& rep);

// One process's piece of a partitioned run: its mesh (own vertices first, then the others it
// uses, by id), with the ids of those others, and the parts' totals with its stitch's.
struct PieceStitch {
  PackingMesh mesh;
  PackingMesh totals;  // counts and reports of the subregions held here, and of the pairs stitched here
  std::uint32_t own_vertices = 0;
  std::vector<std::uint64_t> other_vertices;
};

// stitch() for a partitioned run: this process holds subregions first..last-1, meshed, whose
// first own vertex and first triangle have ids vertex_base and triangle_base in the whole mesh.
// Each pair is stitched by the process of its a (seam_band.hpp): the process of b sends its side
// there and gets the stitched band back (two all-to-all exchanges), so the piece's triangles are
// those the same ids hold in the mesh stitch() makes.
PieceStitch stitch_partitioned(Subregions& sub, const Partition& part, const ControlSpacing& spacing,
                               const TriangulateOptions& options, const Arena& arena, const PartTransport& transport,
                               const std::vector<int>& rank_of_part, std::uint32_t first, std::uint32_t last,
                               std::uint32_t vertex_base, std::uint32_t triangle_base, ParallelReport& rep);

}  // namespace bitemesh::parallel
