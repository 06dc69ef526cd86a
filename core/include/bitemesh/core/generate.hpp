// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The sequential pipeline, what it can be told and what it gives back. generate() chains the
/// stages of pipeline.hpp: prepare the domain, build the control spacing (step 1), bite (steps
/// 2-5), triangulate the packing with metric flips, gap filling and smoothing (step 6, Section
/// 4.6), finish the mesh and measure it (Section 5.3). The parallel layer's generate()
/// (parallel/generate.hpp) takes the same Options and gives the same Result; `bitemesh mesh` and
/// the C API call that one.
///
/// No global state: two calls on two threads with different inputs do not interfere. The progress
/// callback, if any, is called from the calling thread.

#include <atomic>
#include <cstddef>
#include <functional>
#include <string_view>

#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/domain/boundary_curves.hpp"
#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/executor.hpp"
#include "bitemesh/core/biting/edge_collapse.hpp"
#include "bitemesh/core/biting/gap_filling.hpp"
#include "bitemesh/core/mesh.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/core/triangulation/metric_flips.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "bitemesh/core/triangulation/smoothing.hpp"

namespace bitemesh {

/// What happens to the input boundary before meshing (prepare()).
struct PrepareOptions {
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
  /// Feature angle (-ar) and Hausdorff tolerance (-hausd); its boundary_length is replaced by the
  /// biter's (BiteOptions::boundary_length), which the curves are resampled for.
  CurveOptions curves;
};

/// The triangulation of a packing and its repairs (triangulate()).
struct TriangulateOptions {
  FlipOptions flips;    ///< rho and the pass bound
  CollapseOptions collapse;  ///< collapse of short edges after the first triangulation (min_length 0: off)
  GapOptions gaps;      ///< filling of long edges after triangulation (max_passes 0: off)
  SmoothOptions smooth; ///< vertex smoothing on the final triangulation (passes 0: off)
  /// If not null, read between the triangulation's passes (gap filling, the last triangulation,
  /// each collapse round): once true, triangulate() throws Cancelled. BiteOptions::stop's twin:
  /// a subregion's meshing takes seconds at 10^6 points, too long to wait for on Ctrl-C.
  const std::atomic<bool>* stop = nullptr;
};

/// Everything generate() can be told. Every field has a documented default. The thread count is
/// the parallel layer's (parallel::ParallelOptions).
struct Options {
  PrepareOptions prepare;          ///< collinear merging and curve resampling of the boundary
  SpacingOptions spacing;          ///< alpha (gradation), hmin, hmax, max anisotropy, lfs divisor, budget
  BiteOptions bite;                ///< c_b, the candidate rule, the point budget
  TriangulateOptions triangulation;  ///< flips, gap filling, smoothing
  /// Measure quality at the end (a pass over all elements; off for pure throughput runs).
  bool measure = true;
  /// Runs core's data-parallel loops (the spacing's samples, the quality pass); null: the calling
  /// thread. The parallel layer uses its TBB arena unless this is set. Results do not depend on it
  /// (core/executor.hpp).
  const Executor* executor = nullptr;
  /// Called with the stage name and the fraction done in [0, 1]; may be empty.
  std::function<void(std::string_view stage, double fraction)> progress;
};

/// Wall time of each stage, seconds (triangulation is the constrained Delaunay step). On the
/// parallel path biting ... smoothing are sums over the subregions' threads; its own stages are in
/// parallel::ParallelReport::timings.
struct Timings {
  /// boundary: validation, collinear merging and curve resampling (prepare()).
  double boundary = 0, spacing = 0, biting = 0, triangulation = 0, flips = 0, gaps = 0, smoothing = 0, quality = 0, total = 0;
};

struct Result {
  Mesh mesh;
  /// Against the metric the user gave (the numerical metric as given: no lfs, clamps or
  /// gradation), as `bitemesh quality` measures it; against the control spacing when there is no
  /// numerical metric. Empty unless Options::measure.
  QualityReport quality;
  /// Against the control spacing, the metric the mesh was made for (SpacingReport says how far it
  /// is from the input, by area). Empty unless Options::measure.
  QualityReport spacing_quality;
  SpacingReport spacing;
  BiteStats biting;
  std::size_t merged_vertices = 0;  ///< boundary vertices dropped by collinear merging
  CurveReport curves;               ///< what curve resampling did
  Domain domain;                    ///< the domain that was meshed (merged and resampled)
  std::size_t collapsed_points = 0;  ///< points removed by short-edge collapse
  std::size_t gap_points = 0;  ///< points added by gap filling
  int gap_passes = 0;          ///< gap-filling rounds that added points
  SmoothReport smoothing;
  FlipReport flips;
  Timings timings;
};

/// Meshes `domain` for `metric` (the numerical metric; null for geometry only).
/// \throws InvalidDomain, InvalidMetric, InvalidInput for bad input; BudgetExceeded when the size
///         budget refuses the request.
Result generate(const Domain& domain, const MetricField* metric, const Options& options = {});

}  // namespace bitemesh
