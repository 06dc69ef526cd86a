// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// How well a mesh conforms to a metric field: the measures users judge anisotropic meshes by.
///
/// Per edge: the metric length (Def 4.1, formula (1)) from the metrics at its ends; the unit mesh
/// has all lengths in [1/sqrt2, sqrt2]. Per triangle, with M_avg the mean of its vertex metrics:
/// - Q = 4 sqrt3 |K|_M / sum l_M^2 (MMG's convention: 1 for the unit equilateral triangle, 0 for a
///   flat one), |K|_M = sqrt(det M_avg) |K| and l_M^2 = e^T M_avg e;
/// - its angles in the metric of each vertex (Def 4.2);
/// - the nonconformity (Def 5.3): ||M_K - M_c|| / ||M_c||, where M_K makes K unit equilateral
///   (solved from e_i^T M_K e_i = 1 for its three edges) and M_c is the metric at the barycentre;
///   ||.|| is the F-norm and F-distance (Defs 4.15, 4.16).
/// Global: the efficiency index tau = exp(mean over edges of (l - 1 if l < 1, else 1/l - 1)), 1 for
/// a unit mesh; and the triangle count over the ideal count int sqrt(det M) / (sqrt3 / 4).

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "bitemesh/core/algebra/exact_sum.hpp"
#include "bitemesh/core/executor.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {

/// Q of triangle abc in the metric m (MMG's convention). Signed: negative if abc is clockwise.
double triangle_quality(const Vec2& a, const Vec2& b, const Vec2& c, const Metric& m) noexcept;

/// The metric in which triangle abc is equilateral with unit edges (Section 5.3).
/// \pre abc is not degenerate.
Metric unit_metric_of_triangle(const Vec2& a, const Vec2& b, const Vec2& c) noexcept;

/// Def 5.3 with the F-distance and F-norm: ||M_K - M_c|| / ||M_c||.
double nonconformity(const Vec2& a, const Vec2& b, const Vec2& c, const Metric& m_centre) noexcept;

/// Per-element and summary measures of a mesh against a metric field.
struct QualityReport {
  // Per triangle (what the VTU and SVG writers show). Per-edge values are not kept: at 10^6
  // triangles they were 24 bytes per triangle of the peak; unique_edges() and edge_length() give
  // them to whoever needs them.
  std::vector<double> quality;       ///< #T values of Q
  std::vector<double> nonconformity; ///< #T Def 5.3 values
  // Summary.
  std::size_t vertices = 0, triangles = 0, edges = 0;
  double q_min = 0, q_mean = 0, q_max = 0;
  double length_min = 0, length_mean = 0, length_max = 0;
  double edges_in_range = 0;      ///< fraction of edges with length in [1/sqrt2, sqrt2]
  double bad_triangles = 0;       ///< fraction of triangles with Q < 0.5
  double min_angle_deg = 0;       ///< smallest metric angle in the mesh, degrees
  double nonconformity_mean = 0, nonconformity_max = 0;
  double efficiency_index = 0;
  double ideal_triangles = 0;     ///< int sqrt(det M) / (sqrt3 / 4), midpoint rule per triangle
  std::array<std::size_t, 10> q_histogram{};       ///< Q in [0,0.1), [0.1,0.2), ..., [0.9,1]
  std::array<std::size_t, 9> length_histogram{};   ///< MMG's length bins, see kLengthBins
  static constexpr std::array<double, 10> kLengthBins{0.0, 0.3, 0.6, 0.7071, 0.9, 1.3, 1.4142, 2.0, 5.0, 1e300};

  /// Several lines for people: counts, ranges, fractions, histograms. (The command line writes
  /// the summary as JSON: tools/cli/report.hpp.)
  std::string text() const;
};

/// The summary of a measure before its means are taken: counts, exact sums, extremes and
/// histograms of a set of edges and triangles. The tallies of disjoint sets add up to the tally of
/// their union to the bit, in any order (the sums are ExactSum): a mesh measured in pieces, by
/// threads or by processes, reports what it does whole.
struct QualityTally {
  std::uint64_t vertices = 0, triangles = 0, edges = 0, edges_in_range = 0, bad_triangles = 0;
  ExactSum length_sum, efficiency_sum, q_sum, nonconformity_sum, ideal_sum;
  double length_min = std::numeric_limits<double>::infinity(), length_max = 0;
  double q_min = std::numeric_limits<double>::infinity(), q_max = -std::numeric_limits<double>::infinity();
  double min_angle_deg = 180.0, nonconformity_max = 0;
  std::array<std::uint64_t, 10> q_histogram{};
  std::array<std::uint64_t, 9> length_histogram{};

  /// An edge of metric length l.
  void add_edge(double l) noexcept;
  /// Takes back one of two add_edge(l) of the same edge (a piece's edge that a neighbouring piece
  /// holds too). Its extremes stay: the edge is still there once.
  void remove_duplicate_edge(double l) noexcept;
  void add(const QualityTally& other) noexcept;
  /// The summary fields of a QualityReport (not its per-triangle arrays).
  void summarise(QualityReport& r) const;
};

/// The unique edges of a triangle mesh by their smaller end: for vertex x, larger(x) lists the
/// larger ends y > x of its edges, sorted. 12 bytes per triangle (one slot per directed side), and
/// with `count_uses` 3 more: uses(x) gives, in the same order, how many triangles have each edge
/// (1 on a boundary, 2 inside a conforming mesh; at most 255 is told).
class EdgeStars {
 public:
  EdgeStars(std::size_t vertex_count, std::span<const std::array<std::uint32_t, 3>> t2v,
            const Executor* executor = nullptr, bool count_uses = false);
  std::span<const std::uint32_t> larger(std::size_t x) const {
    return {larger_.data() + offset_[x], count_[x]};
  }
  /// \pre constructed with count_uses
  std::span<const std::uint8_t> uses(std::size_t x) const { return {uses_.data() + offset_[x], count_[x]}; }

 private:
  std::vector<std::uint32_t> offset_, count_, larger_;
  std::vector<std::uint8_t> uses_;
};

/// The unique edges (x, y), x < y, in increasing order of x then y.
std::vector<std::array<std::uint32_t, 2>> unique_edges(std::size_t vertex_count,
                                                       std::span<const std::array<std::uint32_t, 3>> t2v);

/// Measures a triangle mesh against a metric field (evaluated once at each vertex and at each
/// triangle's barycentre).
/// \param vertices  #V positions
/// \param t2v       #T triangles, counter-clockwise
/// \param executor  runs the per-vertex, per-edge and per-triangle loops (null: this thread); the
///                  metric must then be safe to evaluate concurrently. The report is the same with
///                  any executor (exact sums: QualityTally).
/// \param vertex_metrics  metric.at(vertices[i]) for every i, if the caller has them (the pipeline
///                  keeps them with its vertices); empty: evaluated here. The report is the same
///                  either way. \throws InvalidInput if it is neither empty nor of #V metrics.
QualityReport measure_quality(std::span<const Vec2> vertices, std::span<const std::array<std::uint32_t, 3>> t2v,
                              const MetricField& metric, const Executor* executor = nullptr,
                              std::span<const Metric> vertex_metrics = {});

/// The pieces of measure_quality(), for a mesh held in pieces (parallel/partitioned.hpp).
///
/// metric.at(vertices[i]) for every i, by chunks on the executor (at_many: the bits of at()).
std::vector<Metric> metrics_at(const MetricField& metric, std::span<const Vec2> vertices, const Executor* executor = nullptr);

/// An edge used by one triangle only of the mesh measured (a boundary edge, or one that another
/// piece's triangle has too): its ends' ids, a < b, and its metric length.
struct OpenEdge {
  std::uint64_t a = 0, b = 0;
  double length = 0;
};

/// The tally of the unique edges of t2v. Each edge's length is taken from its end with the smaller
/// id (ids[i] is vertex i's; empty: i), so that a piece numbered apart from its whole mesh
/// measures its edges as the whole mesh does. With `open`, the edges of one triangle are listed
/// there too.
QualityTally tally_edges(std::span<const Vec2> vertices, std::span<const std::array<std::uint32_t, 3>> t2v,
                         std::span<const Metric> vertex_metrics, const Executor* executor = nullptr,
                         std::span<const std::uint64_t> ids = {}, std::vector<OpenEdge>* open = nullptr);

/// The tally of the triangles (with `vertices` and `triangles` counts), and each triangle's Q and
/// nonconformity in quality[k] and nonconformity[k] (spans of #T, or both empty: not kept).
/// \throws InvalidInput if the spans are of other sizes.
QualityTally tally_triangles(std::span<const Vec2> vertices, std::span<const std::array<std::uint32_t, 3>> t2v,
                             const MetricField& metric, std::span<const Metric> vertex_metrics, std::span<double> quality,
                             std::span<double> nonconformity, const Executor* executor = nullptr);

}  // namespace bitemesh
