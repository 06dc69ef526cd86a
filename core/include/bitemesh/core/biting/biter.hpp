// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The ellipse biter: steps 2 to 5 of Algorithm Biting Ellipse (Section 5.2). It turns a domain and
/// its control spacing into an ellipse packing (Theorem 5.1), whose centres the triangulator joins.
///
/// Every bitten point x owns the biting ellipse c (x) M(x) (Def 4.4), where c is c_b, or less for a
/// boundary point whose boundary neighbour is closer than c_b (see below). The front is kept
/// exactly: for each ellipse, the intervals of its boundary (in pseudo-angle, ellipse.hpp) that are
/// inside the domain and outside every other ellipse (its live arcs). Arcs are cut where they cross a segment of the
/// domain, so that every front vertex is where two arcs meet or where an arc meets a segment.
///
/// 1. Fixed points (pre-bitten, e.g. along a seam of the parallel layer) are inserted as given.
/// 2. Vertex protection: every input vertex in the closed domain is bitten.
/// 3. Edge protection: each segment is walked by metric arc length and cut into n pieces of equal
///    metric length, n chosen so that L / n is as close to `boundary_length` as possible in ratio:
///    L / n is within [1/sqrt2, sqrt2] * boundary_length whenever L >= boundary_length / sqrt2, so
///    there is never a sliver gap at a segment's end. A point that would fall inside the biting
///    ellipse of a point other than its walk neighbours (near a sharp corner, or near a fixed
///    point), or whose ellipse would hold one, is not placed: the interior biting reaches that piece
///    of the segment later and places points on it at the front, so points never crowd. Except in
///    the wedge of a corner that is sharp in the metric (narrower than 60 degrees there, on the
///    domain's side): both sides keep their points out to where the wedge is a unit wide, so that
///    its triangles zig-zag across it instead of fanning from one side (issue 22).
///    Then each boundary point's scale is c = min(c_b, metric distance to every other boundary
///    point in its own metric), so that no boundary point lies inside another's ellipse: the packing
///    property holds for the boundary too, even where a balanced spacing is shorter than c_b.
/// 4. Interior biting: a front vertex is taken by the candidate rule, its ellipse is bitten, and
///    the arcs it covers are clipped, until no front vertex is left. A front vertex on a segment
///    becomes a point of that segment.
///
/// Every point is outside (to rounding) every ellipse bitten before it: the packing property.
/// Points are stored in bite order.
///
/// Indexes (index/BoxTree): one R-tree of the bounding boxes of all biting ellipses answers both
/// "which ellipses may contain this point" (coverage) and "which live arcs does this new ellipse
/// touch" (clipping: the same query, filtered by whether the ellipse still has live arcs, since an
/// arc lies on its ellipse's boundary). A second, static R-tree holds the segments. See
/// docs/biting.md for why one tree, and for the measurements behind the defaults.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/algebra/ellipse.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {

/// Which front vertex to bite next. All rules break ties by the order in which candidates appeared,
/// so the result is deterministic.
enum class CandidateRule : std::uint8_t {
  kLayer,        ///< oldest pair first: the front vertex whose newer ellipse was bitten earliest
  kClosestPair,  ///< the front vertex whose two ellipses' centres are closest in the metric
};

/// Options of the biter. Every field has a usable default.
struct BiteOptions {
  /// c_b: biting ellipses are c_b (x) M. Each new point lies c_b (in the metric) from the two
  /// points whose arcs meet there, so c_b is the length of the shortest interior edge. Theorem 5.1
  /// asks alpha * c_b <= 0.5 for the spacing's Lipschitz coefficient alpha. The default is chosen by
  /// measurement (docs/biting.md).
  double c_b = 0.93;
  /// The biting radius of an interior point whose two parents (the points whose arcs meet there)
  /// have the point's own metric in every radius: a lattice there packs as under a constant
  /// metric, where c_b below 1 only adds points (about 1/c_b of them per c_b^-1 of side). The
  /// radius goes linearly from c_uniform (the same metric) to c_b (a radius `uniform_tolerance`
  /// off, or more). A c_uniform below c_b counts as c_b: one radius everywhere. Chosen by
  /// measurement (docs/conformity.md): 0.97 brought the constant metrics' triangle count from
  /// 1.10 to 1.05 times the ideal and no case of the suite or the presets lost edges in range;
  /// 0.98 (session 16, with smoothing in the barycentre's metric) to 1.02-1.03.
  double c_uniform = 0.98;
  double uniform_tolerance = 0.05;
  /// Target metric length of boundary edges (edge protection).
  double boundary_length = 1.0;
  CandidateRule rule = CandidateRule::kLayer;
  /// Refuse to place more points than this: biting stops with InvalidInput (the size budget).
  std::size_t max_points = 100'000'000;
  /// Called every 4096 points with the number of points so far; may be empty.
  std::function<void(std::size_t)> progress;
  /// If not null, read every 4096 points (from any thread: the parallel layer's subregions too);
  /// once true, biting throws Cancelled. How a shell stops a long run (the Python module on Ctrl-C).
  const std::atomic<bool>* stop = nullptr;
};

/// Where a point came from. kGap points are not bitten: fill_gaps() adds them after triangulation.
enum class PointKind : std::uint8_t { kFixed, kVertex, kSegment, kInterior, kGap };

/// A pre-bitten point: its ellipse is scale (x) m. `segment` is the input segment it lies on, or -1.
struct FixedPoint {
  Vec2 x{0.0, 0.0};
  Metric m = Metric::Identity();
  double scale = 1.0;
  std::int32_t segment = -1;
  std::int32_t vertex = -1;  ///< the input vertex it stands for (its protection point), or -1
};

/// What one driver imposes on the biting of one domain, apart from what a user sets (BiteOptions):
/// the parallel layer bites each subregion around the protection of the whole partitioned domain.
/// The spans must outlive the call.
struct BiteConstraints {
  /// Pre-bitten points, inserted as given (step 1): a subregion's share of the protection.
  std::span<const FixedPoint> fixed;
  /// The fixed points are the complete protection of the boundary (steps 2 and 3 were done
  /// elsewhere, by protect_boundary() on a larger domain): every vertex on a segment has a fixed
  /// point naming it (FixedPoint::vertex), the fixed points on a segment are all of its
  /// protection points, and their scales are final. The biter then only bites the interior (step
  /// 4). \throws InvalidInput if a vertex on a segment has no fixed point.
  bool boundary_given = false;
  /// Segments on which biting adds no point (a non-zero flag per segment; empty: none): a front
  /// vertex there is skipped and counted in BiteStats::frozen. The parallel layer freezes the seams
  /// of a subregion, which its neighbour shares.
  std::span<const std::uint8_t> frozen_segments;
};

/// What biting counted.
struct BiteStats {
  std::size_t fixed = 0, vertices = 0, segment_points = 0, interior = 0;
  std::size_t rejected_boundary = 0;  ///< edge-protection points not placed (crowding)
  std::size_t shrunk_boundary = 0;    ///< boundary points whose scale is below c_b
  std::size_t candidates = 0;         ///< front vertices pushed
  std::size_t stale = 0;              ///< popped after their arc had changed
  std::size_t covered = 0;            ///< popped with an unchanged arc, but found covered (rounding)
  std::size_t frozen = 0;             ///< front vertices on a frozen segment, skipped
  std::size_t tree_queries = 0;       ///< R-tree queries (ellipses and segments)
  std::size_t neighbours = 0;         ///< ellipses returned by those queries
  std::size_t intersections = 0;      ///< ellipse/ellipse intersections computed
  std::size_t metric_evaluations = 0; ///< spacing evaluations
};

/// The ellipse packing: the points in bite order, with their metrics and provenance.
struct Packing {
  std::vector<Vec2> points;
  std::vector<Metric> metrics;        ///< M(x) of the spacing at each point
  std::vector<double> scale;          ///< c: the biting ellipse is scale (x) M
  std::vector<PointKind> kind;
  /// The input vertex (kVertex), the input segment (kSegment, or kFixed / kGap on a segment), else -1.
  std::vector<std::int32_t> entity;
  /// The points on input segment s, in order from its first vertex to its second, are
  /// chain_points[chain_offsets[s] .. chain_offsets[s + 1]).
  std::vector<std::uint32_t> chain_offsets, chain_points;
  BiteStats stats;

  std::size_t size() const { return points.size(); }
  static constexpr std::uint32_t kRemoved = 0xffffffffu;
  /// Point v moves to index[v], or is removed where index[v] is kRemoved, in every per-point array
  /// and in the segment chains (a removed point leaves its chain; the chains keep their order).
  /// \pre index.size() == size(), and the kept points' new indices are 0, 1, 2, ... in their order.
  void remove_points(std::span<const std::uint32_t> index);
  Ellipse ellipse(std::size_t i) const { return biting_ellipse(points[i], metrics[i], scale[i]); }
  /// The sub-segments of every input segment between consecutive points on it (the triangulator's
  /// constraints).
  std::vector<std::array<std::uint32_t, 2>> constraints() const;
};

/// Steps 2 and 3 alone: the vertex and edge protection points of `domain`, with their final scales
/// and chains, exactly as bite() computes them (bite() = protect_boundary() + interior biting). The
/// parallel layer protects the whole domain with its seams once, then bites each subregion with
/// BiteConstraints::boundary_given. Points are kVertex (entity: the vertex) or kSegment (the segment).
/// \param dense_segments  a non-zero flag per segment on which every balanced point is placed, even
///                        where it crowds a neighbour's ellipse (the scales shrink instead), so that
///                        a seam, which no front may later reach, is covered up to its ends (empty:
///                        none).
Packing protect_boundary(const Domain& domain, const MetricField& spacing, const BiteOptions& options = {},
                         std::span<const std::uint8_t> dense_segments = {});

/// Bites the domain. `spacing` is usually a ControlSpacing.
/// \pre domain passed validate_domain.
/// \throws InvalidInput if options are out of range or the packing would exceed max_points;
///         InvalidMetric if the spacing is invalid at a point where it is needed.
Packing bite(const Domain& domain, const MetricField& spacing, const BiteOptions& options = {},
             const BiteConstraints& constraints = {});

}  // namespace bitemesh
