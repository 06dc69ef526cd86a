// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Vertex smoothing in the metric, after triangulation. Where fronts meet head-on (the core of a
/// layer, the junction of two lattices) biting leaves vertices that no flip can connect well.
/// Each free vertex is moved towards one of two averages over its star's opposite edges jk, in the
/// metric of each edge (the mean of M_j and M_k): the apex whose edges to j and k are one unit
/// long (it fixes sizes), and the apex of the equilateral triangle on jk (it fixes shapes). Steps of
/// 1, 1/2 and 1/4 towards each are tried, and the best is kept if it beats the current position
/// and every triangle of the star stays positively oriented (exact orient2d). Best means, with Q
/// the quality report's (M averaged over the three vertices): the largest harmonic mean of the
/// star's Qs, among positions that keep the star's worst Q at least min(its current worst,
/// SmoothOptions::rescue_below); for a star whose worst is below rescue_below, the largest worst.
/// The harmonic mean weighs a bad triangle heavily and still rewards the rest of the star, which
/// the worst alone does not (issue 22, docs/conformity.md "Smoothing's objective": mean Q against
/// the input up on 10 of the 11 conformity cases, e.g. square-rotating 0.930 -> 0.943). The moved
/// vertex takes the spacing's metric at its new position.
///
/// Only the vertices near a triangle worse than SmoothOptions::below move (the vertices of the
/// stars of its vertices), so that a large mesh of good triangles costs one quality sweep.
///
/// Bounded: `passes` sweeps over the vertices in index order (deterministic), six trial positions
/// per vertex.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {

struct SmoothOptions {
  int passes = 3;  ///< sweeps at most (0: off)
  /// Only vertices within two rings of a triangle with Q below this move: good regions are left
  /// alone, which keeps smoothing cheap on large meshes (most triangles of a biting mesh are near
  /// equilateral).
  double below = 0.9;
  /// A star whose worst Q is below this maximises its worst Q; every other star its harmonic mean,
  /// keeping its worst at least min(current, rescue_below). 1 gives the worst-Q objective alone.
  double rescue_below = 0.7;
  /// After the two targets, a compass search from the best point so far: steps of this length
  /// (and a third of it) along the vertex metric's unit axes (0: none). A star being rescued
  /// (below rescue_below) searches three rounds more, each a third of the last, down to compass / 81.
  double compass = 0.1;
};

struct SmoothReport {
  std::size_t moves = 0;  ///< vertex moves kept, over all passes
  int passes = 0;         ///< sweeps run
  double seconds = 0.0;   ///< wall time (filled in by generate())
};

/// \param vertices, metrics  #V positions and their metrics; updated for the vertices that move
/// \param t2v     #T counter-clockwise triangles
/// \param movable #V flags: only vertices with a non-zero flag move (interior vertices)
SmoothReport smooth_vertices(std::vector<Vec2>& vertices, std::vector<Metric>& metrics,
                             std::span<const std::array<std::uint32_t, 3>> t2v, std::span<const std::uint8_t> movable,
                             const MetricField& spacing, const SmoothOptions& options = {});

}  // namespace bitemesh
