#pragma once
/// \file
/// The sequential pipeline: control spacing (step 1), biting (steps 2-5), constrained Delaunay
/// triangulation of the packing and metric flips (step 6, Section 4.6), gap filling (fill_gaps:
/// long edges split, then triangulated again), and the quality report (Section 5.3). `bitemesh mesh` and the C API call this.
///
/// No global state: two calls on two threads with different inputs do not interfere. The progress
/// callback, if any, is called from the calling thread.

#include <array>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include "bitemesh/core/biter.hpp"
#include "bitemesh/core/control_spacing.hpp"
#include "bitemesh/core/domain.hpp"
#include "bitemesh/core/executor.hpp"
#include "bitemesh/core/mesh.hpp"
#include "bitemesh/core/metric_field.hpp"
#include "bitemesh/core/metric_flips.hpp"
#include "bitemesh/core/quality.hpp"
#include "bitemesh/core/smoothing.hpp"

namespace bitemesh {

/// Everything generate() can be told. Every field has a documented default.
struct Options {
  SpacingOptions spacing;  ///< alpha (gradation), hmin, hmax, max anisotropy, lfs divisor, budget
  BiteOptions bite;        ///< c_b, the candidate rule, the point budget
  FlipOptions flips;       ///< rho and the pass bound
  GapOptions gaps;         ///< filling of long edges after triangulation (max_passes 0: off)
  SmoothOptions smooth;    ///< vertex smoothing on the final triangulation (passes 0: off)
  /// Merge exactly collinear boundary segments first (merge_collinear_segments), so that a boundary
  /// given finer than the metric does not force its vertices into the mesh.
  bool merge_collinear = true;
  /// Then resample the curves between corners by metric arc length (resample_curves), so that a
  /// boundary given as a fine polyline (a CAD curve, an airfoil's surface points, a background
  /// mesh's boundary) is followed as geometry. Needs a numerical metric. A curve the metric wants
  /// as many points on as it has is kept as given (resample_curves()), so a coarse polygon meshes
  /// as before. Both this and merge_collinear off: every input boundary vertex is protected (the
  /// command line's --keep-boundary). Measured in docs/inputs-and-spacing.md, "Boundaries as curves".
  bool resample_curves = true;
  CurveOptions curves;  ///< feature angle (-ar) and Hausdorff tolerance (-hausd)
  /// Threads for the parallel layer (parallel/); the sequential pipeline ignores it. The mesh never
  /// depends on it.
  int threads = 1;
  /// Measure quality at the end (a pass over all elements; off for pure throughput runs).
  bool measure = true;
  /// Runs core's data-parallel loops (the quality pass); null: the calling thread. The parallel
  /// layer sets it to its TBB arena. Results do not depend on it (core/executor.hpp).
  const Executor* executor = nullptr;
  /// Called with the stage name and the fraction done in [0, 1]; may be empty.
  std::function<void(std::string_view stage, double fraction)> progress;
};

/// Wall time of each stage, seconds (triangulation is the constrained Delaunay step).
/// The parallel layer adds its own stages (zero on the sequential path): decomposition, seam
/// protection, stitching, and the wall time of the concurrent part (biting to smoothing of every
/// subregion); biting ... smoothing are then sums over the subregions' threads.
struct Timings {
  /// boundary: validation, collinear merging and curve resampling (prepare_domain()).
  double boundary = 0, spacing = 0, biting = 0, triangulation = 0, flips = 0, gaps = 0, smoothing = 0, quality = 0, total = 0;
  double decompose = 0, seams = 0, parts = 0, stitch = 0;
};

struct Result {
  Mesh mesh;
  QualityReport quality;   ///< empty unless Options::measure
  SpacingReport spacing;
  BiteStats biting;
  std::size_t merged_vertices = 0;  ///< boundary vertices dropped by collinear merging
  CurveReport curves;               ///< what curve resampling did
  Domain domain;                    ///< the domain that was meshed (merged and resampled)
  std::size_t gap_points = 0;  ///< points added by gap filling
  int gap_passes = 0;          ///< gap-filling rounds that added points
  SmoothReport smoothing;
  FlipReport flips;
  Timings timings;
};

/// The stages of generate(), for the parallel layer, which runs them around its own:
/// prepare_domain() validates the input and merges (and, if asked, resamples) its boundary into
/// Result::domain; the caller builds the ControlSpacing on that domain; mesh_prepared() bites,
/// triangulates, fills, smooths and measures, filling every other field of the Result but
/// timings.spacing and timings.total.
Result prepare_domain(const Domain& input, const MetricField* metric, const Options& options);
void mesh_prepared(Result& r, const ControlSpacing& spacing, const Options& options);

/// The triangulation stages of generate() on a packing (triangulation, flips, gap filling,
/// smoothing), with what the parallel layer needs to stitch subregions afterwards: the adjacency and
/// constraint flags of the final triangulation and the metrics at its vertices. The mesh's vertex i
/// is packing point i (gap points are appended after the packing's points).
struct PackingMesh {
  Mesh mesh;
  std::vector<std::array<std::uint32_t, 3>> t2t;  ///< neighbours of mesh.t2v (Triangulation::kNone outside)
  std::vector<std::array<std::uint8_t, 3>> t2c;   ///< constraint flags, as ConstrainedTriangulation::t2c
  std::vector<Metric> metrics;                    ///< the spacing at the final vertex positions
  FlipReport flips;
  SmoothReport smoothing;
  std::size_t gap_points = 0;
  int gap_passes = 0;
  double triangulation_seconds = 0, flip_seconds = 0, gap_seconds = 0;
};
/// Consumes the packing. \pre packing = bite(domain, spacing, ...).
PackingMesh mesh_packing(const Domain& domain, Packing&& packing, const MetricField& spacing, const Options& options);

/// Meshes `domain` for `metric` (the numerical metric; null for geometry only).
/// \throws InvalidDomain, InvalidMetric, InvalidInput for bad input; BudgetExceeded when the size
///         budget refuses the request.
Result generate(const Domain& domain, const MetricField* metric, const Options& options = {});

/// The triangulation of a packing (step 6): constrained Delaunay with the domain's holes removed,
/// then metric flips. Exposed for tests and benchmarks.
/// With `smooth_spacing`, smoothing passes (smooth_vertices) alternate with flips after the first
/// flips; the packing's interior points move, its boundary points do not.
Mesh triangulate_packing(const Domain& domain, const Packing& packing, const FlipOptions& flips,
                         FlipReport* report = nullptr, double* flip_seconds = nullptr,
                         const MetricField* smooth_spacing = nullptr, const SmoothOptions& smooth = {},
                         SmoothReport* smooth_report = nullptr);

/// triangulate_packing() that also hands back the adjacency, the constraint flags and the final
/// vertex metrics in `out` (its mesh is the return value; out->mesh is left empty).
Mesh triangulate_packing(const Domain& domain, const Packing& packing, const FlipOptions& flips, FlipReport* report,
                         double* flip_seconds, const MetricField* smooth_spacing, const SmoothOptions& smooth,
                         SmoothReport* smooth_report, PackingMesh* out);

}  // namespace bitemesh
