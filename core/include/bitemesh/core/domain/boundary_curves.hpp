// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Boundaries as curves (issue 10): the input boundary cut into curves at its corners and each
/// curve resampled by metric arc length, so that a boundary given as a fine polyline is followed
/// as geometry (prepare(), pipeline.hpp). Measured in docs/inputs-and-spacing.md.

#include <cstddef>
#include <string>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {

/// Options of resample_curves.
struct CurveOptions {
  /// A vertex where the boundary turns by more than this (radians) is a corner (mmg2d's -ar, 45 deg).
  double feature_angle = 0.7853981633974483;
  /// Largest distance allowed between a new boundary edge and the polyline it replaces (mmg2d's
  /// -hausd). <= 0: 1e-3 times the diagonal of the domain's bounding box.
  double hausdorff = 0.0;
  /// Target metric length of a boundary edge.
  double boundary_length = 1.0;
};

/// What resample_curves did.
struct CurveReport {
  std::size_t corners = 0, curves = 0;   ///< kept corners; curves between them
  std::size_t input_vertices = 0, output_vertices = 0;
  std::size_t hausdorff_splits = 0;      ///< edges split because they strayed too far
  std::size_t kept_curves = 0;           ///< curves left as given: the metric wanted as many points
  double hausdorff = 0.0;                ///< the tolerance used
  /// Measured on the resampled curves: the largest distance between a chord and the piece of input
  /// polyline it replaces (both ways: the piece's vertices to the chord, 9 points of the chord to
  /// the piece), and the area between the chords and the input polyline (the sum over chords of
  /// the area each cuts off or adds; so at least the change of the domain's area).
  double max_distance = 0.0, area_change = 0.0;
  /// false if resampling would have made the domain invalid, or if every curve was kept (the
  /// domain is then left exactly as it was)
  bool applied = false;
  /// Why the resampled domain was refused (validate_domain's message), if it was: the command
  /// line warns with it, since the mesh then follows every input vertex.
  std::string refused;
};

/// Boundaries given as fine polylines (issue 10): the boundary is cut into curves at its corners
/// (a turn by more than the feature angle, a change of marker, a required vertex, the end of an open
/// chain, a vertex on more than two segments), and each curve is resampled by metric arc length in
/// `metric` into pieces of about `boundary_length` (the count nearest in ratio, as edge protection
/// does), with the new vertices on the input polyline, so that the new segments are its chords. A
/// chord further than the Hausdorff tolerance from the input vertices it replaces is split at its
/// middle in arc length, until it is close enough. Closed curves without a corner keep their
/// lowest-numbered vertex. A curve for which the metric (and the tolerance) asks for as many points
/// as it has, or more, is kept as given (a straight side, a coarse polygon). Every curve's segments,
/// kept or resampled, get its index in Domain::segment_curves, so that the lfs of a circle given as
/// a polygon is the circle's, not its facets' (lfs.hpp); when every curve is kept, that is the only
/// change (the numbering stays). If the resampled domain fails validate_domain (chords of two
/// close curves crossing), the domain is left as it was and report.applied is false.
CurveReport resample_curves(Domain& domain, const MetricField& metric, const CurveOptions& options = {});

}  // namespace bitemesh
