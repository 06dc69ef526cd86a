// SPDX-License-Identifier: BSD-3-Clause
// The sequential driver: the stages of pipeline.hpp, chained.
#include "bitemesh/core/generate.hpp"

#include <chrono>

#include "bitemesh/core/pipeline.hpp"

namespace bitemesh {
namespace {

using clock = std::chrono::steady_clock;

double seconds_since(clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); }

}  // namespace

Result mesh_whole(PreparedDomain&& prepared, const ControlSpacing& spacing, const MetricField* input,
                  const Timings& timings_so_far, const Options& options, const Executor* executor) {
  Timings timings = timings_so_far;
  if (options.progress) options.progress("biting", 0.0);
  const auto t0 = clock::now();
  BiteOptions bite_options = options.bite;
  bite_options.max_points = point_budget(options.spacing, options.bite);
  Packing packing = bite(prepared.domain, spacing, bite_options);
  const BiteStats biting = packing.stats;
  timings.biting = seconds_since(t0);

  if (options.progress) options.progress("triangulation", 0.0);
  PackingMesh pm = triangulate(prepared.domain, std::move(packing), spacing, options.triangulation);
  timings.triangulation = pm.triangulation_seconds;
  timings.flips = pm.flip_seconds;
  timings.gaps = pm.gap_seconds;
  timings.smoothing = pm.smoothing.seconds;
  return conclude(std::move(prepared), spacing, input, nullptr, std::move(pm), biting, timings, options, executor);
}

Result generate(const Domain& input, const MetricField* metric, const Options& options) {
  const auto start = clock::now();
  Timings timings;
  PreparedDomain prepared = prepare(input, metric, options.prepare, options.spacing, options.bite.boundary_length,
                                    options.executor);
  timings.boundary = prepared.seconds;

  if (options.progress) options.progress("spacing", 0.0);
  const auto t0 = clock::now();
  const ControlSpacing spacing(prepared.domain, metric, options.spacing, options.executor);
  timings.spacing = seconds_since(t0);

  Result r = mesh_whole(std::move(prepared), spacing, metric, timings, options, options.executor);
  if (options.progress) options.progress("done", 1.0);
  r.timings.total = seconds_since(start);
  return r;
}

}  // namespace bitemesh
