// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/fields/background_field.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace bitemesh {
BackgroundMeshField::BackgroundMeshField(Mesh mesh, std::vector<Metric> metrics, MetricInterpolation interpolation,
                                         bool conforming)
    : mesh_(std::move(mesh)), metrics_(std::move(metrics)), interpolation_(interpolation) {
  check();
  locator_ = MeshLocator(mesh_, conforming);
}

BackgroundMeshField::BackgroundMeshField(Mesh mesh, std::vector<Metric> metrics, MetricInterpolation interpolation,
                                         MeshLocator locator)
    : mesh_(std::move(mesh)), metrics_(std::move(metrics)), interpolation_(interpolation), locator_(std::move(locator)) {
  check();
  if (locator_.size() != mesh_.t2v.size())
    throw InvalidInput("the background mesh's locator is not of its " + std::to_string(mesh_.t2v.size()) + " triangles",
                       {mesh_.source, 0, ""});
}

void BackgroundMeshField::check() const {
  if (mesh_.t2v.empty()) throw InvalidInput("the background mesh has no triangles", {mesh_.source, 0, ""});
  if (metrics_.size() != mesh_.vertices.size())
    throw InvalidInput("the background mesh has " + std::to_string(mesh_.vertices.size()) + " vertices but " +
                           std::to_string(metrics_.size()) + " metrics were given",
                       {mesh_.source, 0, ""});
  for (std::size_t v = 0; v < metrics_.size(); ++v)
    if (!is_valid_metric(metrics_[v])) validate_metric(metrics_[v], {mesh_.source, 0, "metric at vertex " + std::to_string(v + 1)});
}

Metric BackgroundMeshField::interpolated(const Location& loc) const {
  const auto& tri = mesh_.t2v[loc.triangle];
  const std::array<Metric, 3> m{metrics_[tri[0]], metrics_[tri[1]], metrics_[tri[2]]};
  return interpolation_ == MetricInterpolation::kPaper ? interpolate(m, loc.weights)
                                                        : interpolate_log_euclidean(m, loc.weights);
}

Metric BackgroundMeshField::at(const Vec2& p) const { return interpolated(locator_.locate(mesh_, p)); }

void BackgroundMeshField::at_many(std::span<const Vec2> points, std::span<Metric> out) const {
  std::uint32_t hint = kNoHint;
  for (std::size_t i = 0; i < points.size(); ++i) out[i] = at_near(points[i], hint);
}

Metric BackgroundMeshField::at_near(const Vec2& p, std::uint32_t& hint) const {
  return interpolated(locator_.locate_near(mesh_, p, hint));  // locate() itself where the mesh is not conforming
}

std::string BackgroundMeshField::describe() const {
  return "background mesh " + mesh_.source + " (" + std::to_string(mesh_.vertices.size()) + " vertices, " +
         (interpolation_ == MetricInterpolation::kPaper ? "Def 4.12" : "log-Euclidean") + " interpolation)";
}

}  // namespace bitemesh
