// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Solution transfer, the step of the adaptation loop (Section 3.2) after the remeshing: values
/// given at the vertices of the old mesh, interpolated at the vertices of the new one.

#include <span>
#include <vector>

#include "bitemesh/core/mesh.hpp"

namespace bitemesh {

/// P1 interpolation at `points` of `width` values per vertex of `from` (vertex k's at
/// values[k * width + c]), each component on its own. A point is located in `from` by a
/// MeshLocator (walking from the previous point's triangle, so points in any spatially coherent
/// order, as a mesh's vertices are, cost a few steps each); a point outside `from` (a curved
/// boundary's new vertex outside the old polygon) takes the value at the nearest point of `from`.
/// Exact on linear fields inside `from`. Deterministic.
/// \returns points.size() * width values, in the same layout
/// \throws InvalidInput naming from.source if `from` has no triangles, values.size() is not
///         from.vertices.size() * width, width is 0, or a value is not finite (naming the vertex).
std::vector<double> transfer_p1(const Mesh& from, std::span<const double> values, std::size_t width,
                                std::span<const Vec2> points);

}  // namespace bitemesh
