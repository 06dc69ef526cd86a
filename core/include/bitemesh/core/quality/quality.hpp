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
#include <span>
#include <string>
#include <vector>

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

/// The unique edges of a triangle mesh by their smaller end: for vertex x, larger(x) lists the
/// larger ends y > x of its edges, sorted. 12 bytes per triangle (one slot per directed side).
class EdgeStars {
 public:
  EdgeStars(std::size_t vertex_count, std::span<const std::array<std::uint32_t, 3>> t2v,
            const Executor* executor = nullptr);
  std::span<const std::uint32_t> larger(std::size_t x) const {
    return {larger_.data() + offset_[x], count_[x]};
  }

 private:
  std::vector<std::uint32_t> offset_, count_, larger_;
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
///                  any executor (fixed chunks, sums combined in chunk order).
/// \param vertex_metrics  metric.at(vertices[i]) for every i, if the caller has them (the pipeline
///                  keeps them with its vertices); empty: evaluated here. The report is the same
///                  either way. \throws InvalidInput if it is neither empty nor of #V metrics.
QualityReport measure_quality(std::span<const Vec2> vertices, std::span<const std::array<std::uint32_t, 3>> t2v,
                              const MetricField& metric, const Executor* executor = nullptr,
                              std::span<const Metric> vertex_metrics = {});

}  // namespace bitemesh
