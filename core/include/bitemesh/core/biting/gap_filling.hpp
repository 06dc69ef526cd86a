// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Gap filling: points added at the midpoints of the long edges of a triangulated packing, where
/// fronts met head-on (a step of triangulate(), pipeline.hpp).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {

/// Gap filling, after triangulation. Where fronts meet head-on, two ellipses can just overlap, so
/// nothing is left to bite between them, and the edge joining their centres is up to 2 c_b long;
/// in a steeply graded layer this leaves a row of flat triangles. Each edge longer than
/// `max_length` (Def 4.1) gets a point at its midpoint, unless that point would be closer than
/// `min_distance` (in its own metric and in each neighbour's) to a point of the packing, so that no
/// edge shorter than min_distance appears. A midpoint of a boundary edge joins that segment's chain.
struct GapOptions {
  double max_length = 1.4142135623730951;
  double min_distance = 0.7;
  int max_passes = 1;  ///< triangulate-and-fill rounds (generate()); a 2nd and 3rd round added 0-3 points and changed no summary on the presets
};

/// Adds kGap points at the midpoints of the long edges of `t2v` (a triangulation of the packing's
/// points), longest first. Returns how many it added; 0 means no long edge can be split.
/// Deterministic: the order depends on the lengths and the vertex ids only.
/// \param frozen_segments  a non-zero flag per segment whose edges are not split (empty: none): a
///                         constraint, not an option; the parallel layer freezes a subregion's
///                         seams, which its neighbour shares.
std::size_t fill_gaps(Packing& packing, const Domain& domain, const MetricField& spacing,
                      std::span<const std::array<std::uint32_t, 3>> t2v, const GapOptions& options = {},
                      std::span<const std::uint8_t> frozen_segments = {});

}  // namespace bitemesh
