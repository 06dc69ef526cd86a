// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The control spacing of step 1 of Algorithm Biting Ellipse: the numerical metric intersected
/// (Def 4.9) with the geometry metric lfs(x)/k (Section 3.1), clamped to [hmin, hmax] and a maximum
/// anisotropy, then smoothed to be alpha-Lipschitz by Def 4.19.
///
/// It is stored at the nodes of a background quadtree: cells are split until they are no larger
/// than cell_factor times the largest radius the metric asks for in them and the metric is close to
/// linear across them (cell_tolerance), the tree is 2:1 balanced, and each leaf is
/// triangulated conformingly (two triangles, or a fan from its centre when a side has a hanging
/// node). Values between nodes come from Def 4.12 (BackgroundMeshField), and Def 4.19 runs over the
/// edges of that triangulation.
///
/// What alpha means for a user: along any background edge of length d, no radius may exceed the
/// neighbour's by more than alpha d. For an isotropic field, two neighbouring mesh edges of length h
/// then differ by a factor of at most 1 + alpha, so alpha plays the role of mmg's hgrad - 1
/// (hgrad 1.3 ~ alpha 0.3). Theorem 5.1 asks alpha c_b <= 0.5.

#include <cstddef>
#include <limits>
#include <memory>

#include "bitemesh/core/fields/background_field.hpp"
#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/executor.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {

/// Options of the control spacing. Every field has a usable default.
struct SpacingOptions {
  /// k: the geometry metric is the circle of radius lfs(x) / k (more than 1 puts k edges across the
  /// narrowest feature). <= 0 disables the geometry metric.
  double lfs_divisor = 1.0;
  double hmin = 0.0;                                         ///< smallest radius allowed (0: none)
  double hmax = std::numeric_limits<double>::infinity();     ///< largest radius allowed
  /// Largest r1 / r2. A thinner ellipse keeps its small radius and has its large one reduced, so
  /// that the accuracy asked for is kept (at the cost of more points).
  double max_anisotropy = 1e4;
  /// Lipschitz coefficient of Def 4.18/4.19 (see the file comment). <= 0 disables smoothing.
  double alpha = 0.3;
  /// Where the gradation measures distance (the command line's --gradation-space):
  /// - kPhysical, Def 4.19 itself: a neighbour's ellipse at Euclidean distance d is expanded by
  ///   Def 4.5, every radius plus alpha d. Alpha-Lipschitz, as Theorem 5.1 asks; across a thin
  ///   layer the long radius grows by alpha d like the short one, so the transition around the
  ///   layer turns round.
  /// - kMetric: every radius times 1 + alpha d_M, d_M the edge's length in the neighbour's metric
  ///   (the neighbour's metric divided by (1 + alpha d_M)^2): the ellipse keeps its shape as it
  ///   grows. Not alpha-Lipschitz in the plane. On the Hessian of a thin layer at adaptmesh's
  ///   vertex counts, 3.1 to 3.5 times smaller L2 errors than kPhysical, the curved shock and the
  ///   smooth field within 5 %; on metrics that turn along a shock (conformity.py --hgrad 1.3,
  ///   the circular shock) 2.1 times the input's count against 1.3 (docs/adaptation.md). Hence not
  ///   the default.
  /// - kMixed: each radius the larger of the two, r + alpha d and r (1 + alpha d_M): across a
  ///   layer the long radius grows as in metric space, along it the short one as in the plane. The
  ///   looser of the two constraints, so not alpha-Lipschitz either. Measured (docs/adaptation.md):
  ///   the thin layer's L2 error 3.3 to 3.5 times smaller than kPhysical's, and better than
  ///   kPhysical on every case of conformity.py --hgrad 1.3 that moves (naca-layer: 95.72 ->
  ///   99.31 % in range) and on naca0012/wall (85.8 -> 95.6 %); but in the FreeFem++ solver loop
  ///   the solution's L2 error at 8000 vertices is 1.7 times kPhysical's. A candidate default.
  enum class GradationSpace : std::uint8_t { kPhysical, kMetric, kMixed };
  GradationSpace gradation_space = GradationSpace::kPhysical;
  /// Background cells are at most this times the largest radius demanded at their nine samples
  /// and at the feature points inside them (the input's vertices, a background mesh's vertices)
  /// ... The default 8 was chosen by measurement (docs/biting.md): against 2, the presets' summaries
  /// are unchanged but naca0012/aniso (98.97 -> 99.07 % in range, 5049 -> 5350 triangles, min Q
  /// 0.615 -> 0.556), and the spacing of a 946k-triangle square takes 0.11 s instead of 2.4 s.
  double cell_factor = 8.0;
  /// ... and are split further while the metric inside differs from the average of the cell's
  /// corners by more than this fraction in some radius (down to the smallest radius demanded).
  /// 0.05 (issue 22: the spacing reproduces the input within 5 %; SpacingReport::fidelity_*): on a
  /// gmsh annulus with a turning 1:5 metric, 0.15 left 81.2 % of 20330 sample points within 5 %
  /// (worst 16.2 %) with 1177 nodes; 0.05 leaves 99.92 % (worst 5.9 %) with 2823.
  double cell_tolerance = 0.05;
  /// Refuse (before meshing) a request whose estimated vertex count exceeds this.
  double max_vertices = 1e8;
  /// Refuse a background quadtree with more leaves than this (memory guard).
  std::size_t max_cells = 4'000'000;
  /// Def 4.19 smoothing relaxes at most this many nodes per node, on average (a worklist that
  /// follows the changes; 400 is the bound of the former 200 forward-and-backward sweeps). When it
  /// binds, SpacingReport::smoothing_converged is false and the command line warns.
  int max_smoothing_passes = 400;
  /// With alpha > 0 and a numerical metric that has its own discretisation (a background mesh, a
  /// Hessian metric: MetricField::discretisation()), grade it by Def 4.19 on its own edges first
  /// and sample that. A metric that varies by orders of magnitude inside a background triangle (the
  /// Hessian of a layer, whose |H| vanishes on the layer's centre line) otherwise makes the quadtree
  /// split down to the smallest radius along the whole layer only for the smoothing to flatten it
  /// afterwards: 561518 nodes and 18.5 s on the FreeFem example's cycle 5 against 144841 and 3.6 s
  /// (docs/adaptation.md). The areas of SpacingReport stay those of the metric as given. Off by
  /// default: on that example the loop ran 4.6 times faster but its L2 error came out 1.25 to 2.1
  /// times larger from cycle 3 on (H1 5 to 10 % smaller), a trade not yet understood
  /// (docs/adaptation.md).
  bool pregrade = false;
  /// Measure what the spacing did to the numerical metric (SpacingReport's areas and fidelity):
  /// the numerical metric evaluated once more at every node and at up to 22000 sample points.
  /// prepare()'s provisional spacing, which only shapes the curves, turns it off.
  bool report_input = true;
};

/// What building the spacing measured.
struct SpacingReport {
  std::size_t cells = 0;                ///< quadtree leaves
  std::size_t nodes = 0;                ///< background nodes (metric samples)
  std::size_t triangles = 0;            ///< background triangles
  int smoothing_passes = 0;             ///< relaxations of Def 4.19 per node, rounded up (a sweep's worth each)
  bool smoothing_converged = true;      ///< false if the relaxation cap stopped it
  std::size_t smoothed_nodes = 0;       ///< nodes whose metric smoothing reduced
  std::size_t pregraded_nodes = 0;      ///< vertices of the numerical metric's own mesh that pre-grading reduced (SpacingOptions::pregrade)
  double metric_area = 0.0;             ///< integral of sqrt(det M) over the domain
  /// What each deliberate change of the numerical metric did to its area (on the background,
  /// before metric_area's last step): the numerical metric as given, then intersected with the
  /// geometry (the lfs, and the sizes that curve resampling asked for), then clamped to [hmin,
  /// hmax], then to the largest anisotropy; the gradation (Def 4.19) takes that to metric_area. All
  /// 0 without a numerical metric. Ideal triangle counts are these over sqrt3 / 4.
  double input_area = 0.0, geometry_area = 0.0, limited_area = 0.0, anisotropy_area = 0.0;
  /// How closely the background reproduces what it was asked for (the numerical metric n the
  /// geometry, clamped: the spacing before the gradation), at the numerical field's own vertices
  /// (a background mesh's, at most 20000) and at 2000 random points of the domain: the samples,
  /// those whose every radius is within 5 %, and the worst relative error of a radius, where.
  /// Only with a numerical metric.
  std::size_t fidelity_samples = 0, fidelity_within = 0;
  double fidelity_worst = 0.0;
  Vec2 fidelity_worst_at{0.0, 0.0};
  double estimated_vertices = 0.0;      ///< metric_area * 2 / sqrt(3): the unit-mesh vertex count
};

class ControlSpacing final : public MetricField {
 public:
  /// Builds the spacing. `numerical` may be null (geometry only).
  /// \pre domain passed validate_domain.
  /// \throws InvalidInput if the options are out of range, the background would exceed max_cells, or
  ///         the estimate exceeds max_vertices; InvalidMetric (naming the point) if the numerical
  ///         field is invalid anywhere it is sampled.
  /// `executor` runs the metric evaluations (the quadtree's samples, a level at a time) and the
  /// size integral; null: this thread. The spacing is the same with any executor.
  ControlSpacing(const Domain& domain, const MetricField* numerical, const SpacingOptions& options = {},
                 const Executor* executor = nullptr);

  Metric at(const Vec2& p) const override { return field_->at(p); }
  /// The same bits as at(), faster for runs of nearby points (BackgroundMeshField::at_many).
  void at_many(std::span<const Vec2> points, std::span<Metric> out) const override { field_->at_many(points, out); }
  Metric at_near(const Vec2& p, std::uint32_t& hint) const override { return field_->at_near(p, hint); }
  std::string describe() const override;

  const SpacingReport& report() const { return report_; }
  /// The background triangulation and its node metrics (for tests, pictures and diagnostics).
  const BackgroundMeshField& background() const { return *field_; }

  /// The clamps of SpacingOptions applied to one metric: radii into [hmin, hmax], then r1 reduced
  /// to at most max_anisotropy * r2.
  static Metric clamp(const Metric& m, const SpacingOptions& options);

 private:
  std::unique_ptr<BackgroundMeshField> field_;
  SpacingReport report_;
  std::string numerical_name_;
};

}  // namespace bitemesh
