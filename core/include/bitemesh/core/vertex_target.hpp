// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// A target vertex count (issue 26; mmg2d has none, MmgTools/mmg#84): the metric is scaled by a
/// constant s and the domain meshed again until the mesh has the count asked for, to a tolerance.
/// The unit mesh of s M has s times the vertices of M's where nothing else decides the size; the
/// local feature size, hmin/hmax and the gradation make the count grow more slowly than s, so s
/// is found by the secant method on log(count) against log(s), from s = 1.

#include <cstddef>
#include <functional>

#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/core/generate.hpp"

namespace bitemesh {

struct VertexTarget {
  double vertices = 0.0;    ///< the count asked for, > 0
  double tolerance = 0.02;  ///< accepted |count / vertices - 1|
  int max_meshes = 6;       ///< meshes made at most
};

struct VertexTargetReport {
  int meshes = 0;            ///< meshes made
  double scale = 1.0;        ///< s of the mesh returned
  std::size_t vertices = 0;  ///< its vertex count
  bool reached = false;      ///< within the tolerance (else the closest mesh made is returned)
};

/// The mesh for s `metric` whose vertex count is within target.tolerance of target.vertices, or,
/// if max_meshes meshes do not get there (hmin, hmax or the domain's features bound the count),
/// the closest of them. Deterministic: the scales tried depend on the counts alone.
/// \param mesh  makes the mesh for a metric: generate(), parallel::generate() or the MPI driver,
///              with the caller's options
/// \throws InvalidInput for a target that is not finite and positive, a tolerance outside (0, 1)
///         or max_meshes < 1; whatever `mesh` throws (BudgetExceeded if a scale asks too much).
Result generate_to_vertex_count(const MetricField& metric, const VertexTarget& target,
                                const std::function<Result(const MetricField&)>& mesh, VertexTargetReport* report = nullptr);

}  // namespace bitemesh
