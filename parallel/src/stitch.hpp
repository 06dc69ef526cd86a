// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Step 5 of parallel/generate.hpp: the subregions' meshes merged into one triangulation of the
// partitioned domain, with no trace of the seams. Private to parallel/.
#include "arena.hpp"
#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/pipeline.hpp"
#include "bitemesh/parallel/generate.hpp"
#include "bitemesh/parallel/partition.hpp"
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

}  // namespace bitemesh::parallel
