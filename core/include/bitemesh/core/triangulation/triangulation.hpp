// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Delaunay triangulation of a point set in flat index arrays (the first half of issue 5; the
/// constraints, the metric flips and the flood fill build on it).
///
/// Method: incremental Bowyer-Watson insertion in Hilbert-curve order, each point located by a
/// visibility walk from the previous one. The convex hull is closed by "ghost" triangles that share
/// a vertex at infinity (as in CGAL and geogram), so points outside the current hull need no
/// special case and no bounding super-triangle distorts the result. Every decision is an exact
/// predicate taken through a policy type (ExactPredicates by default), so the output is a true
/// Delaunay triangulation of the input coordinates, whatever their degeneracies.
///
/// Not supported: constraints (see the CDT of issue 5, to come), weighted points.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/algebra/predicates.hpp"

namespace bitemesh {

/// A triangulation in flat arrays. Vocabulary: t2v[t][i] is the i-th vertex of triangle t
/// (counter-clockwise); t2t[t][i] is the triangle across the edge opposite t2v[t][i], or kNone on
/// the convex hull.
struct Triangulation {
  static constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<Vec2> vertices;                     ///< #V input points, in input order
  std::vector<std::array<std::uint32_t, 3>> t2v;  ///< #T triangles
  std::vector<std::array<std::uint32_t, 3>> t2t;  ///< #T neighbours
  /// For each input point, the vertex it became: itself, or the earlier point it duplicates.
  std::vector<std::uint32_t> merged_into;
};

/// Statistics of one triangulation run.
struct DelaunayStats {
  std::size_t duplicates = 0;        ///< input points equal to an earlier one (merged)
  std::size_t walk_steps = 0;        ///< triangles visited by point location, in total
  std::size_t cavity_triangles = 0;  ///< triangles removed by insertions, in total
  PredicateCounters predicates;      ///< calls and exact-stage fallbacks
};

/// The Delaunay triangulation of `points`. Duplicate points are merged (see merged_into). If all the
/// points are collinear (or fewer than three are distinct) the result has no triangles.
/// \throws InvalidInput if a coordinate is not finite (naming the point).
Triangulation delaunay(std::span<const Vec2> points, DelaunayStats* stats = nullptr);

/// The order in which delaunay() inserts: points sorted along a Hilbert curve over their bounding
/// box (16 bits per axis), ties by index. Deterministic.
std::vector<std::uint32_t> hilbert_order(std::span<const Vec2> points);

/// The triangle across each side of each triangle of t2v (side i opposite vertex i), found from the
/// vertices alone: the sides bucketed by their smaller end (a counting sort), and two sides of a
/// bucket with the same larger end joined. Triangulation::kNone where no other triangle has the
/// side. 16 bytes per triangle beside the result.
std::vector<std::array<std::uint32_t, 3>> triangle_neighbours(std::size_t vertex_count,
                                                              std::span<const std::array<std::uint32_t, 3>> t2v);

}  // namespace bitemesh
