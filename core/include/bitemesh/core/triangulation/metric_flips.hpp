// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Metric edge flips (Section 4.6, Defs 4.20-4.22): make a constrained triangulation rho-Delaunay
/// in the metric of its vertices.
///
/// For an unconstrained interior edge pq between triangles pqr and pqs, take M_avg, the mean of the
/// four vertex metrics (Def 4.20's first choice), and map the four points by M_avg^{1/2}: there the
/// metric is Euclidean and the metric circumcentre of Section 4.6 is the ordinary one. With
/// alpha_K(x) = |x - c_K| / r_K, the edge is rho-locally-Delaunay (Def 4.21) when
/// alpha_pqs(r) >= rho and alpha_pqr(s) >= rho; otherwise it is flipped to rs.
///
/// Default rho = 1 - 1e-9, the plain metric Delaunay test with a hysteresis of rounding size (a
/// cocircular quadrilateral is not flipped both ways by rounding). An earlier default of 0.95 was a
/// mistake: alpha is relative to the circumradius, so for a metric sliver (a triangle of the
/// Euclidean CDT that the metric turns into a needle, with a huge circumcircle) 0.95 tolerates an
/// opposite vertex far inside it, and such slivers were kept. A constant 10:1 metric turned 45
/// degrees on the unit square had 67.3 % of its edges in range at 0.95 and 99.75 % at 1, with 4576
/// triangles against 2628 (ideal 2309): the gap filling had split the slivers' long edges. Over
/// the 30 preset cases (5 domains x 6 metrics) rho = 1 was never worse by more than 0.07 % in range
/// and gained up to 12.9 % (annulus/layer 86.77 -> 99.62 %, min Q 0.036 -> 0.783); see
/// docs/triangulation.md.
///
/// Guarantees: a flip is made only when the quadrilateral is strictly convex by the exact orient2d,
/// so no triangle is ever inverted; constrained edges are never flipped. Termination: the flipped
/// edge rs has the same four vertices, hence the same M_avg, and there alpha >= 1 > rho, so it never
/// flips straight back; longer cycles are possible in principle because M_avg changes from one
/// quadrilateral to the next (the inconsistency the paper notes after Def 4.20), so the passes are
/// bounded (max_passes) and the report says whether the last pass was clean.

#include <cstddef>
#include <span>
#include <vector>

#include "bitemesh/core/triangulation/cdt.hpp"
#include "bitemesh/core/executor.hpp"

namespace bitemesh {

struct FlipOptions {
  double rho = 1.0 - 1e-9;  ///< Def 4.21's rho, in (0, 1] (see the file comment)
  int max_passes = 50;  ///< sweeps over all edges at most
  /// Count the rho-locally-Delaunay edges at the end (FlipReport::interior_edges and
  /// rho_delaunay_edges): one more pass over every edge.
  bool count_edges = true;
};

struct FlipReport {
  std::size_t flips = 0;
  int passes = 0;
  bool converged = false;             ///< the last pass flipped nothing
  std::size_t interior_edges = 0;     ///< unconstrained interior edges at the end
  std::size_t rho_delaunay_edges = 0; ///< of those, how many are rho-locally-Delaunay
};

/// Is the edge opposite vertex i of triangle t rho-locally-Delaunay in the mean metric of its
/// quadrilateral? (A free function for tests and reports.)
bool rho_locally_delaunay(const Vec2& p, const Vec2& q, const Vec2& r, const Vec2& s, const Metric& m_avg, double rho);

/// What count_rho_delaunay_edges() asks of an edge pq: triangle (r, p, q) and its neighbour's
/// apex s, in the mean of their four metrics (summed in this order, so that whoever asks, a
/// process holding one side of a partitioned mesh too, gets the same bit).
inline bool rho_delaunay_edge(const Vec2& p, const Vec2& q, const Vec2& r, const Vec2& s, const Metric& mp, const Metric& mq,
                              const Metric& mr, const Metric& ms, double rho) {
  const Metric avg = 0.25 * (mp + mq + mr + ms);
  return rho_locally_delaunay(p, q, r, s, avg, rho);
}

/// Flips ct in place. \param metrics  #V metrics at ct.tri.vertices
/// \throws InvalidInput if the sizes differ or rho is not in (0, 1].
/// \param start  the triangles whose edges the first pass checks; empty: all of them. Later passes
///               follow the flips, so a local change (a seam) costs work local to it.
/// \param executor  runs the final count (FlipOptions::count_edges) in chunks; null: this thread.
/// \param flipped_triangles  if given, gets the two triangles of every flip appended (a flip keeps
///                           their indices), so that a caller knows which region changed.
FlipReport metric_flips(ConstrainedTriangulation& ct, std::span<const Metric> metrics, const FlipOptions& options = {},
                        std::span<const std::uint32_t> start = {}, const Executor* executor = nullptr,
                        std::vector<std::uint32_t>* flipped_triangles = nullptr);

/// Max-min quality flips, after smoothing: an unconstrained edge of a triangle with Q below `below`
/// is flipped where the worse of its two triangles gets better by more than 1e-3 (Q in the mean
/// of the corners' metrics, as the quality report takes it). The rho-Delaunay diagonal (Def 4.21,
/// in the mean metric of the quadrilateral) is not always the one of the better worst triangle,
/// most often where the metric turns within the quadrilateral. Each flip raises its pair's worst,
/// so the passes end; at most `max_passes`. Returns the flips made.
std::size_t quality_flips(ConstrainedTriangulation& ct, std::span<const Metric> metrics, double below = 0.8,
                          int max_passes = 10);

/// The census of FlipOptions::count_edges, without a flip: FlipReport::interior_edges (unconstrained
/// interior edges) and rho_delaunay_edges (of those, the rho-locally-Delaunay ones). Over every
/// edge, each once; or, given `triangles`, over the edges of those triangles, with `in_set` (#T
/// flags) marking them, an edge between two of them counted once (the parallel stitch's band).
/// The same numbers with any executor.
FlipReport count_rho_delaunay_edges(const ConstrainedTriangulation& ct, std::span<const Metric> metrics, double rho,
                                    const Executor* executor = nullptr, std::span<const std::uint32_t> triangles = {},
                                    std::span<const std::uint8_t> in_set = {});

}  // namespace bitemesh
