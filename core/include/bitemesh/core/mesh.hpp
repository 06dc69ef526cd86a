// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// A 2D triangle mesh in flat arrays: what the triangulator produces, what the writers write, and
/// what a background mesh is read into. Vocabulary: t2v (triangle to vertices), e2v (edge to
/// vertices), refs are the integer references (Medit) or markers (Triangle) given by the user.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "bitemesh/core/algebra/metric.hpp"  // Vec2

namespace bitemesh {

struct Mesh {
  std::vector<Vec2> vertices;                         ///< #V positions
  std::vector<int> vertex_refs;                       ///< #V references
  std::vector<std::array<std::uint32_t, 3>> t2v;      ///< #T triangles, counter-clockwise
  std::vector<int> triangle_refs;                     ///< #T references (region tags)
  std::vector<std::array<std::uint32_t, 2>> e2v;      ///< #E boundary / constrained edges
  std::vector<int> edge_refs;                         ///< #E references
  std::vector<std::uint32_t> corners;                 ///< vertices marked as corners (Medit Corners)
  std::vector<std::uint32_t> required_vertices;       ///< vertices marked required (Medit RequiredVertices)
  std::vector<std::uint32_t> required_edges;          ///< indices into e2v marked required (Medit RequiredEdges; read only)
  std::string source;                                 ///< file it was read from, for messages
};

}  // namespace bitemesh
