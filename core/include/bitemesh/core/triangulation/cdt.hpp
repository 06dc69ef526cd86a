// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Constrained Delaunay triangulation of points and segments, with the exterior and the holes
/// removed by flood fill (issue 5).
///
/// The Delaunay triangulation of the points comes first (triangulation.hpp). Each segment missing
/// from it is then recovered by Sloan's flips: the edges that cross it are flipped, in a queue,
/// whenever their quadrilateral is strictly convex, until none crosses (Sloan 1993 shows this
/// terminates). A segment that passes exactly through a vertex is split there. Finally the edges
/// that the recovery created are made Delaunay again by Lawson flips that never cross a
/// constraint, so the result is the constrained Delaunay triangulation. The outside is eaten from
/// the convex hull across unconstrained edges, and each hole from its seed, as Triangle does.
///
/// Not supported: segments that cross each other (validate_domain refuses them).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "bitemesh/core/triangulation/triangulation.hpp"

namespace bitemesh {

/// A triangulation with constraint flags: t2c[t][i] is true if the edge opposite t2v[t][i] is
/// (part of) a constraint.
struct ConstrainedTriangulation {
  Triangulation tri;
  std::vector<std::array<std::uint8_t, 3>> t2c;
  std::size_t flips = 0;          ///< flips made by recovery and by the Delaunay restoration
  std::size_t split_segments = 0; ///< segments split at a vertex lying exactly on them
};

/// The constrained Delaunay triangulation.
/// \param points    #P points
/// \param segments  #S pairs of point indices; each becomes a union of triangle edges
/// \param holes     seed points of holes to remove, with the exterior (see remove_exterior)
/// \param remove_exterior  eat the triangles outside the segments and in the holes
/// \throws InvalidInput for an index out of range, a zero-length segment, or non-finite points.
ConstrainedTriangulation constrained_delaunay(std::span<const Vec2> points,
                                              std::span<const std::array<std::uint32_t, 2>> segments,
                                              std::span<const Vec2> holes = {}, bool remove_exterior = true);

}  // namespace bitemesh
