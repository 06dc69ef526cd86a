// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Edge collapse in place on a constrained triangulation: what the repairs after triangulation use
/// to remove points without triangulating everything again (pipeline.cpp).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "bitemesh/core/triangulation/cdt.hpp"

namespace bitemesh {

/// What collapse_edges() changed.
struct CollapsedTriangulation {
  /// #V before: each vertex's new index, or Triangulation::kNone for a removed one (the others keep
  /// their order).
  std::vector<std::uint32_t> vertex_index;
  /// The triangles (new indices) whose vertices or neighbours changed, each once.
  std::vector<std::uint32_t> touched;
};

/// Collapses each edge {kept, gone} of `ct`: the triangles of `gone` take `kept` instead, the two
/// triangles of the edge disappear (their outer neighbours become neighbours, with the constraint
/// flag of either), and `kept` moves to `to[i]`. Then removes the dead triangles and the gone
/// vertices. The caller guarantees what makes it valid:
/// - every edge is an unconstrained interior edge with two triangles, whose ends have exactly the
///   two vertices opposite it as common neighbours (the link condition);
/// - no two collapses share a triangle of the stars of their ends;
/// - every triangle that changes stays counter-clockwise.
/// \throws InternalError if an edge is not an interior edge of ct.
CollapsedTriangulation collapse_edges(ConstrainedTriangulation& ct, std::span<const std::array<std::uint32_t, 2>> edges,
                                      std::span<const Vec2> to);

}  // namespace bitemesh
