// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/vertex_target.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "bitemesh/core/error.hpp"

namespace bitemesh {

Result generate_to_vertex_count(const MetricField& metric, const VertexTarget& target,
                                const std::function<Result(const MetricField&)>& mesh, VertexTargetReport* report) {
  const InputLocation where{{}, 0, "target vertex count"};
  if (!(target.vertices > 0.0) || !std::isfinite(target.vertices))
    throw InvalidInput("the target vertex count must be finite and positive", where);
  if (!(target.tolerance > 0.0 && target.tolerance < 1.0)) throw InvalidInput("the tolerance must be in (0, 1)", where);
  if (target.max_meshes < 1) throw InvalidInput("at least one mesh must be allowed", where);
  const double goal = std::log(target.vertices);
  VertexTargetReport r;
  std::optional<Result> best;
  double best_miss = 0.0;
  double ls = 0.0, ln = 0.0, ls_prev = 0.0, ln_prev = 0.0;  // log s and log count, this mesh and the last
  for (int k = 0; k < target.max_meshes; ++k) {
    if (k > 0) {
      // Secant on (log s, log count), its slope kept in [0.25, 2]: the count never falls as s
      // grows, and grows at most like s where nothing clamps it (slope 1) plus the boundary's
      // share; a flat stretch (clamped everywhere) must not send s to infinity in one step.
      double slope = 1.0;
      if (k > 1 && ls != ls_prev) slope = (ln - ln_prev) / (ls - ls_prev);
      if (!std::isfinite(slope)) slope = 1.0;
      slope = std::clamp(slope, 0.25, 2.0);
      ls_prev = ls, ln_prev = ln;
      ls += std::clamp((goal - ln) / slope, -std::log(16.0), std::log(16.0));
    }
    const double s = std::exp(ls);
    Result res = k == 0 ? mesh(metric) : mesh(ScaledField(metric, s));
    ++r.meshes;
    const std::size_t n = res.mesh.vertices.size();
    ln = std::log(static_cast<double>(std::max<std::size_t>(n, 1)));
    const double miss = std::abs(ln - goal);
    if (!best || miss < best_miss) {
      best_miss = miss;
      r.scale = s;
      r.vertices = n;
      best = std::move(res);
    }
    if (std::abs(static_cast<double>(n) / target.vertices - 1.0) <= target.tolerance) {
      r.reached = true;
      break;
    }
  }
  if (report) *report = r;
  return std::move(*best);
}

}  // namespace bitemesh
