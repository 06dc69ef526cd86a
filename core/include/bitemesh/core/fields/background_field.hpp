// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// A metric field stored at the vertices of a background mesh (Section 4.3): M(x) is interpolated
/// in the triangle that contains x, by Def 4.12 or, as an option, log-Euclidean. Triangles are
/// found by a MeshLocator. A point outside the background mesh snaps to the nearest point of the
/// nearest triangle, so the field is defined everywhere and continuous (the domain may stick out
/// of the background mesh by rounding, or more).

#include <array>
#include <cstdint>
#include <vector>

#include "bitemesh/core/fields/mesh_locator.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/core/mesh.hpp"

namespace bitemesh {

/// How a background field interpolates inside a triangle.
enum class MetricInterpolation {
  kPaper,         ///< Def 4.12: summation of the scaled vertex metrics (exact for linear sizes)
  kLogEuclidean,  ///< exp(sum alpha_i log M_i): symmetric in the vertices, for wild variations
};

class BackgroundMeshField final : public MetricField {
 public:
  /// \param mesh     the background mesh; needs triangles
  /// \param metrics  one metric per mesh vertex (e.g. from read_medit_sol)
  /// \throws InvalidInput if the mesh has no triangles or the counts differ; InvalidMetric naming
  ///         the vertex if a metric is not valid.
  /// \param conforming  the triangles do not overlap (the control spacing's quadtree triangulation
  ///                    is built so); lets at_many() try the previous point's triangle first.
  BackgroundMeshField(Mesh mesh, std::vector<Metric> metrics,
                      MetricInterpolation interpolation = MetricInterpolation::kPaper, bool conforming = false);

  /// As above, with `locator` = MeshLocator(mesh, conforming) made beforehand (the control spacing
  /// builds it while it computes the metrics).
  /// \throws InvalidInput as above, or if the locator is not of as many triangles as the mesh.
  BackgroundMeshField(Mesh mesh, std::vector<Metric> metrics, MetricInterpolation interpolation, MeshLocator locator);

  Metric at(const Vec2& p) const override;
  /// The same bits as at() for each point. On a conforming mesh each point walks from the previous
  /// point's triangle to one that holds it well inside (every weight above 1e-9), without a tree
  /// query: no other triangle can then hold it, so locate() would choose it too.
  void at_many(std::span<const Vec2> points, std::span<Metric> out) const override;
  /// On a conforming mesh: the walk of at_many() from the hint's triangle.
  Metric at_near(const Vec2& p, std::uint32_t& hint) const override;
  std::string describe() const override;
  std::span<const Vec2> feature_points() const override { return mesh_.vertices; }
  Discretisation discretisation() const override {
    return {&mesh_, metrics_, 1.0, interpolation_ == MetricInterpolation::kLogEuclidean};
  }

  /// The triangle used for p and the barycentric weights of the point interpolated (p itself, or its
  /// projection onto the nearest triangle). Exposed for tests and diagnostics.
  using Location = MeshLocator::Location;
  Location locate(const Vec2& p) const { return locator_.locate(mesh_, p); }

  const Mesh& mesh() const { return mesh_; }
  const std::vector<Metric>& metrics() const { return metrics_; }  ///< at mesh().vertices

 private:
  Mesh mesh_;
  std::vector<Metric> metrics_;
  Metric interpolated(const Location& loc) const;

  void check() const;

  MetricInterpolation interpolation_;
  MeshLocator locator_;
};

}  // namespace bitemesh
