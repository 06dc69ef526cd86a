// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The parallel pipeline (issue 7): the sequential one of core/generate.hpp, with the biting and
/// triangulation of subregions run concurrently on oneTBB.
///
/// 1. prepare the domain and build the control spacing (as generate() does);
/// 2. partition() it into K metric-coherent subregions, K from the problem size alone;
/// 3. protect every vertex and segment of the partitioned domain, seams included, once
///    (protect_boundary(): seams are bitten first, as 1D packings, with their junctions protected
///    like input vertices, from the geometry and the metric alone);
/// 4. concurrently, for each subregion: bite its interior around its protection points
///    (BiteConstraints::boundary_given), triangulate, flip, fill gaps (not on its segments, which may be
///    seams) and smooth (its boundary and seam points stay put), as the sequential path does.
///    Between biting and triangulation, a step taken in subregion order keeps the union a packing
///    in the order protection, part 0, part 1, ...: a point inside the ellipse of an earlier part's
///    point is dropped. A subregion is triangulated as soon as it and every earlier one are bitten
///    (a task graph, no barrier between the stages). Each subregion also bites around the
///    protection points of its neighbours that reach it (its halo), as the sequential biter would;
/// 5. stitch, in order: merge the subregion meshes (the seam points are shared, so the merge is
///    exact), make the seam edges ordinary edges, flip from the seams outward, smooth the band two
///    rings wide around the seams and flip it again, so that the seams leave no constraint and no
///    trace;
/// 6. measure quality.
///
/// Every subregion's work depends on the subregion alone and the merge goes in subregion order, so
/// the mesh is the same, byte for byte, for any thread count. When K is 1 this is generate().

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/pipeline.hpp"
#include "bitemesh/parallel/partition.hpp"

namespace bitemesh::parallel {

/// What one subregion produced.
struct PartReport {
  double estimated_vertices = 0, coherence = 1;
  std::size_t boundary_points = 0;  ///< its protection points (boundary and seams)
  std::size_t points = 0;           ///< its vertices in the final mesh, protection points included
  std::size_t triangles = 0;
  double seconds = 0;               ///< biting to smoothing, on its thread
};

/// Wall time of the parallel driver's own stages, seconds (zero on the sequential path):
/// decomposition, seam protection, the concurrent part (biting to smoothing of every subregion)
/// and the stitch.
struct ParallelTimings {
  double decompose = 0, seams = 0, parts = 0, stitch = 0;
};

struct ParallelReport {
  ParallelTimings timings;
  int parts = 1;
  int threads = 1;                     ///< threads the arena had (on each process)
  int processes = 1;                   ///< processes the subregions were spread over (the MPI driver)
  std::size_t seam_segments = 0, seam_points = 0;
  std::size_t seam_edges = 0;          ///< edges on seams, unconstrained by the stitch
  std::size_t stitch_flips = 0, stitch_moves = 0;
  std::size_t nudged_cuts = 0;
  std::size_t frozen = 0;              ///< front vertices on segments the subregions skipped
  /// Points of a subregion inside the ellipse of an earlier subregion's point, dropped: where a
  /// seam's protection leaves a gap, both fronts reach it (see the file comment, step 4).
  std::size_t dropped = 0;
  std::vector<PartReport> part;
  std::vector<Cut> cuts;
};

/// What the parallel driver is told beyond core's Options.
struct ParallelOptions {
  /// Threads of the arena (0: all cores). The mesh never depends on it.
  int threads = 1;
  PartitionOptions partition;
  /// Sizes below this many estimated vertices take the sequential path whatever K would be, unless
  /// partition.parts asks for parts.
  double min_parallel_vertices = 100000;
};

/// Meshes `domain` for `metric` on parallel.threads threads (0: all cores).
/// \throws what generate() throws; an exception inside a subregion's task reaches the caller as
///         itself (oneTBB carries it across).
Result generate(const Domain& domain, const MetricField* metric, const Options& options,
                const ParallelOptions& parallel = {}, ParallelReport* report = nullptr);

}  // namespace bitemesh::parallel
