// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The one mesh validator that every meshing test uses (and that a debug build may run on its own
/// output): exact positive orientation, neighbour symmetry, conformity to the PSLG segments, the
/// area sum, no duplicate vertices, and, for boundaries followed as curves, the distance to the
/// input polyline.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "bitemesh/core/algebra/metric.hpp"

namespace bitemesh {

struct MeshCheckOptions {
  /// Segments (pairs of end points) that must be unions of mesh edges.
  std::vector<std::array<Vec2, 2>> segments;
  /// A vertex counts as on a segment when its distance to the segment's line is at most this times
  /// the segment's length (0: exactly, by orient2d). Points that the mesher computes on a slanted
  /// segment, p + u (q - p), are off its line by rounding.
  double on_segment_tolerance = 1e-13;
  /// The area the triangles must add up to; NaN to skip the check.
  double expected_area = std::numeric_limits<double>::quiet_NaN();
  /// Relative tolerance of the area check.
  double area_tolerance = 1e-12;
  /// Boundaries followed as curves (issue 10): the input polyline, whose chords the mesh boundary
  /// may be, and the Hausdorff tolerance. When the polyline is given, the mesh boundary (the edges
  /// of one triangle) and the polyline must be within `hausdorff` of each other both ways (sampled:
  /// the ends and 9 inner points of every edge of each), and every point of `on_polyline` (the
  /// chords' ends) must lie on the polyline, within on_segment_tolerance times its bounding box's
  /// diagonal.
  std::vector<std::array<Vec2, 2>> polyline;
  double hausdorff = 0.0;
  std::vector<Vec2> on_polyline;
};

/// The result: ok, or the first problem found in words (naming the triangle, edge or vertex).
struct MeshCheck {
  bool ok = true;
  std::string problem;
  double area = 0.0;  ///< the area sum that was computed
};

/// Checks a triangulation given as flat arrays.
/// \param vertices  #V positions
/// \param t2v       #T triangles, expected counter-clockwise
/// \param t2t       #T neighbours (kNone = 0xffffffff on the boundary), or empty to skip symmetry
MeshCheck check_mesh(std::span<const Vec2> vertices, std::span<const std::array<std::uint32_t, 3>> t2v,
                     std::span<const std::array<std::uint32_t, 3>> t2t, const MeshCheckOptions& options = {});

}  // namespace bitemesh
