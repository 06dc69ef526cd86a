// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// A metric field from a scalar solution u at the vertices of a background mesh: the Hessian of u
/// is recovered at each vertex, turned into the metric M = (c / eps) |H| (whose unit mesh
/// interpolates u linearly with an error of about eps), clamped, and interpolated as a background
/// field. Optionally the metric is normalised in Lp to a target vertex count instead (the
/// multiscale normalisation of Loseille and Alauzet, also in BAMG and MMG).

#include <span>
#include <vector>

#include "bitemesh/core/fields/background_field.hpp"
#include "bitemesh/core/mesh.hpp"

namespace bitemesh {

/// Least-squares Hessian of u at every vertex: a full quadratic is fitted to u over the vertex and
/// its neighbours (the 1-ring, widened ring by ring until the fit is well posed), in coordinates
/// centred at the vertex and scaled by the ring's size. Exact for quadratic u (any mesh).
/// \param mesh  triangles and vertices
/// \param u     #V values
/// \throws InvalidInput if u has the wrong size or a value is not finite (naming the vertex).
std::vector<Metric> recover_hessian(const Mesh& mesh, std::span<const double> u);

/// Options of the Hessian metric. Every field has a usable default.
struct HessianOptions {
  double error = 0.01;            ///< eps: the target interpolation error, in the units of u
  double constant = 2.0 / 9.0;    ///< c: the 2D P1 constant of M = (c / eps) |H| (Alauzet & Frey)
  double hmin = 0.0;              ///< smallest radius (0: none)
  double hmax = 0.0;              ///< largest radius (0: the diameter of the background mesh)
  double max_anisotropy = 1e4;    ///< largest r1 / r2
  /// > 0: ignore eps and scale the metric (Lp normalisation) so that its unit mesh has about this
  /// many vertices; the clamps apply afterwards and may change the count.
  double target_vertices = 0.0;
  double lp = 2.0;                ///< p of the Lp normalisation, >= 1; infinity: D |H|, every vertex alike
};

class HessianField final : public MetricField {
 public:
  /// \throws InvalidInput for bad options or values (see recover_hessian).
  HessianField(Mesh mesh, std::span<const double> u, const HessianOptions& options = {});
  /// Several fields (each #V values): each field's metric as above, intersected at every vertex
  /// (Def 4.9, in the fields' order: it is not associative). With a target count, each field's
  /// metric is normalised to it first, and the intersection, which asks for more, is scaled back
  /// to it. The clamps apply last.
  HessianField(Mesh mesh, const std::vector<std::vector<double>>& fields, const HessianOptions& options = {});
  Metric at(const Vec2& p) const override { return field_->at(p); }
  std::string describe() const override;
  std::span<const Vec2> feature_points() const override { return field_->feature_points(); }
  Discretisation discretisation() const override { return field_->discretisation(); }
  /// The metric at each background vertex.
  const std::vector<Metric>& vertex_metrics() const { return metrics_; }

 private:
  std::vector<Metric> metrics_;
  std::unique_ptr<BackgroundMeshField> field_;
  std::string description_;
};

}  // namespace bitemesh
