// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The stages of the pipeline, each a function of named value types that takes only its own
/// options (shared/ARCHITECTURE.md, "One pipeline, two drivers"):
///
///   prepare(Domain)                          -> PreparedDomain   validation, merging, curves
///   ControlSpacing(domain, metric)           -> ControlSpacing   step 1 (control_spacing.hpp)
///   bite(domain, spacing, BiteConstraints)   -> Packing          steps 2-5 (biter.hpp)
///   triangulate(domain, Packing)             -> PackingMesh      step 6: CDT, flips, gaps, smoothing
///   finish(PackingMesh, domain)              -> Mesh             references, corners, required vertices
///   measure(Mesh, spacing)                   -> QualityReport    Section 5.3
///
/// generate() (generate.hpp) chains them. The parallel driver (parallel/) replaces bite and
/// triangulate by partition, the biting and triangulation of each subregion, and the stitch, whose
/// result is again a PackingMesh, and shares the tail: conclude() runs finish and measure and
/// gathers the Result for both.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/domain/boundary_curves.hpp"
#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/executor.hpp"
#include "bitemesh/core/biting/edge_collapse.hpp"
#include "bitemesh/core/biting/gap_filling.hpp"
#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/mesh.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/core/triangulation/metric_flips.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "bitemesh/core/triangulation/smoothing.hpp"

namespace bitemesh {

// --- prepare ------------------------------------------------------------------------------------

/// The domain as the later stages see it: validated, its collinear boundary vertices merged and its
/// curves resampled as asked.
struct PreparedDomain {
  Domain domain;
  std::size_t merged_vertices = 0;  ///< boundary vertices dropped by collinear merging
  CurveReport curves;               ///< what curve resampling did
  double seconds = 0;
};

/// Validates `input`, merges its collinear segments and resamples its curves (PrepareOptions).
/// The curves are resampled in the spacing that `spacing` will build (so it takes those options,
/// and `boundary_length`, the biter's boundary edge length); `metric` null: no resampling.
/// \throws InvalidDomain for a domain that validate_domain() refuses; what ControlSpacing throws.
PreparedDomain prepare(const Domain& input, const MetricField* metric, const PrepareOptions& options,
                       const SpacingOptions& spacing, double boundary_length, const Executor* executor = nullptr);

// --- bite ---------------------------------------------------------------------------------------

/// The point limit of biting: BiteOptions::max_points, lowered to what the spacing's vertex budget
/// can need (4 points per estimated vertex, and 1000), so that a runaway is refused long before
/// memory runs out. Both drivers bite within it.
std::size_t point_budget(const SpacingOptions& spacing, const BiteOptions& bite);

// --- triangulate --------------------------------------------------------------------------------

/// What a driver imposes on the triangulation of one domain (the parallel layer's subregions).
struct TriangulateConstraints {
  /// Segments whose edges gap filling does not split (a non-zero flag per segment; empty: none).
  std::span<const std::uint8_t> frozen_segments;
};

/// A triangulated packing: the triangulation with its adjacency, constraint flags and vertex
/// metrics (which the parallel stitch needs), the provenance of every vertex (which finish() turns
/// into references), and what the triangulation stages measured. Vertex i is packing point i; gap
/// points come after the packing's points.
struct PackingMesh {
  /// vertices, t2v, e2v (the segments' chains) with edge_refs, and source. The vertex and triangle
  /// references, corners and required vertices are finish()'s.
  Mesh mesh;
  std::vector<PointKind> kind;                    ///< #V provenance, as Packing::kind
  std::vector<std::int32_t> entity;               ///< #V provenance, as Packing::entity
  std::vector<std::array<std::uint32_t, 3>> t2t;  ///< neighbours of mesh.t2v (Triangulation::kNone outside)
  std::vector<std::array<std::uint8_t, 3>> t2c;   ///< constraint flags, as ConstrainedTriangulation::t2c
  std::vector<Metric> metrics;                    ///< the spacing at the final vertex positions
  FlipReport flips;
  SmoothReport smoothing;
  std::size_t collapsed_points = 0;
  std::size_t gap_points = 0;
  int gap_passes = 0;
  /// gap_seconds: gap filling and short-edge collapse.
  double triangulation_seconds = 0, flip_seconds = 0, gap_seconds = 0;
};

/// Step 6 and its repairs: the constrained Delaunay triangulation of the packing's points (holes
/// removed), rho-Delaunay flips (Section 4.6), short-edge collapse (collapse_short_edges, once,
/// then triangulated again), gap filling (fill_gaps: triangulated again while it
/// adds points) and smoothing alternating with flips. Consumes the packing.
/// \pre packing = bite(domain, spacing, ...).
PackingMesh triangulate(const Domain& domain, Packing&& packing, const MetricField& spacing,
                        const TriangulateOptions& options, const TriangulateConstraints& constraints = {});

// --- finish and measure -------------------------------------------------------------------------

/// The vertex references, corners and required vertices of `pm.mesh`, from its provenance in
/// `domain` (whose vertex and segment markers it names): a protection point of an input vertex
/// takes the vertex's marker and is a corner if the vertex is one of the first `input_vertices`
/// (the parallel layer's seam junctions come after those); a point on a segment takes the
/// segment's marker. Triangles get the tag of the domain's region point whose region they are in
/// (flooded over `pm.t2t` without crossing a constraint, `pm.t2c`; the first point wins where a
/// region has two), or 0. Moves the mesh out of `pm`.
/// \throws InternalError if the domain has region points and `pm` lacks the adjacency.
/// \param tag  false: every triangle's reference 0, the regions not flooded (a piece of a
///             partitioned mesh, whose regions are flooded across the pieces: parallel/).
Mesh finish(PackingMesh& pm, const Domain& domain, std::size_t input_vertices, bool tag = true);

/// For each region point, the lowest-numbered triangle of `mesh` that holds it (its sides
/// included), or Triangulation::kNone: where finish() starts each region's flood.
std::vector<std::uint32_t> region_seeds(const Mesh& mesh, std::span<const Domain::Region> regions);

/// Section 5.3's report on `mesh` against `spacing`; `vertex_metrics` (#V, or empty) is the spacing
/// at the vertices, when the caller has it already. The same with any executor.
QualityReport measure(const Mesh& mesh, const MetricField& spacing, std::span<const Metric> vertex_metrics = {},
                      const Executor* executor = nullptr);

/// The tail both drivers share: finish() the triangulation of the whole domain, free its
/// adjacency, measure() it (Options::measure) against the metric the user gave (`input`, the
/// headline Result::quality) and against the control spacing (Result::spacing_quality), and gather
/// every report into the Result. `input` null (geometry only): the spacing is the only metric, and
/// Result::quality is measured against it.
/// `marked` is the domain the provenance names when it is not prepared.domain (null): the parallel
/// layer's partitioned domain, whose first vertices are prepared.domain's. `timings` holds the stages run
/// so far; conclude() adds the quality pass (total is the driver's).
Result conclude(PreparedDomain&& prepared, const ControlSpacing& spacing, const MetricField* input, const Domain* marked,
                PackingMesh&& pm,
                const BiteStats& biting, const Timings& timings, const Options& options, const Executor* executor);

/// What generate() does once the spacing is built: bite, triangulate and conclude (`input` as
/// there). The parallel driver takes this path when the domain is not split.
Result mesh_whole(PreparedDomain&& prepared, const ControlSpacing& spacing, const MetricField* input, const Timings& timings,
                  const Options& options, const Executor* executor);

}  // namespace bitemesh
