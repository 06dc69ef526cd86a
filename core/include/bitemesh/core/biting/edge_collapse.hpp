// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Short-edge collapse: interior points of a triangulated packing removed where they sit too close
/// to a neighbour (a step of triangulate(), pipeline.hpp; the counterpart of gap filling).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {

/// Where fronts meet at an angle, and where the metric turns or grades fast, biting can place a
/// point closer than a unit to a neighbour: its parents' ellipses (Def 4.1's endpoint metrics)
/// measure the edge, not the metric between them. Each edge shorter than `min_length` (Def 4.1)
/// that has a free end (an interior point, or a gap point off the boundary) is collapsed,
/// shortest first: two free ends merge at the midpoint, one free end moves onto the other. A
/// collapse is kept only if every triangle around the edge stays counter-clockwise, no new edge
/// is longer than `max_length` (below gap filling's, so that the two never undo each other), and
/// the smallest Q (in the average of the vertices' metrics) of those triangles is at least the
/// smaller of what it was and `min_quality`.
struct CollapseOptions {
  double min_length = 0.8;  ///< 0: off
  double max_length = 1.4142135623730951;
  double min_quality = 0.6;
  /// Rounds of triangulate() (each collapses, fills gaps, then triangulates and smooths again).
  int rounds = 3;
  /// A round after the first only if the last one removed and added more than this fraction of
  /// the points.
  double further_rounds_above = 0.005;
  /// The gap filling of each round keeps its new points this far (in the metric) from the others,
  /// instead of GapOptions::min_distance (0.7, for the biting packing). After smoothing, a long
  /// edge's midpoint is often 0.6 to 0.7 from a vertex of its stars, and 0.7 refused 284 of the
  /// 332 long edges of the sine case (docs/conformity.md, "Gaps after smoothing").
  double gap_min_distance = 0.6;
};

/// What collapse_short_edges() did.
struct CollapseReport {
  std::size_t short_edges = 0;  ///< edges shorter than min_length with a free end
  std::size_t collapsed = 0;    ///< points removed
};

/// One collapse: point `gone` is removed, point `kept` moves to `to`, where the spacing is `metric`.
struct EdgeCollapse {
  std::uint32_t kept, gone;
  Vec2 to;
  Metric metric;
};

/// The collapses that collapse_short_edges() makes, without making them (the packing unchanged):
/// for collapse_edges() (triangulation/collapse.hpp), which makes them in place on the
/// triangulation `t2v` is from. No two of them share a triangle of the stars of their ends.
/// \param counts  if given, gets the short edges and the number of collapses
std::vector<EdgeCollapse> plan_edge_collapses(const Packing& packing, const Domain& domain, const MetricField& spacing,
                                              std::span<const std::array<std::uint32_t, 3>> t2v,
                                              const CollapseOptions& options = {}, CollapseReport* counts = nullptr);

/// Collapses the short edges of `t2v` (a triangulation of the packing's points) as CollapseOptions
/// says, and removes the collapsed points from the packing (the others keep their order; the
/// chains are renumbered). Around one collapse no other happens in the same call, since its
/// triangles changed: call again on a new triangulation for more. Deterministic: the order depends
/// on the lengths and the vertex ids only. Boundary points never move.
CollapseReport collapse_short_edges(Packing& packing, const Domain& domain, const MetricField& spacing,
                                    std::span<const std::array<std::uint32_t, 3>> t2v, const CollapseOptions& options = {});

}  // namespace bitemesh
