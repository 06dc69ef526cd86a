// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the whole pipeline, sequential or parallel, on a tiny PSLG and a metric made from the
// bytes, under a small size budget. Layout:
//   byte 0    flags: bit 0 parallel (2-4 parts), bits 1-2 the metric kind, bit 3 a second loop
//             (a hole, with its seed at the loop's vertex mean), bits 4-5 the part count - 2,
//             bit 6 mesh again on 1 thread and compare (the mesh must not depend on the threads)
//   byte 1    the size h in (0.02, 0.32)
//   byte 2    the anisotropy, 1 to 1000 (log scale)
//   byte 3    the angle of the major axis
//   byte 4    the outer loop's vertex count - 3 (mod 10); byte 5 the inner loop's (mod 6)
//   then (x, y) byte pairs on a 256 x 256 grid of the unit square.
// A self-intersecting loop or a seed outside the domain must be refused as InvalidDomain; too fine a
// metric as BudgetExceeded; every mesh that comes back must pass the shared validator with the
// area of the domain and every segment a union of mesh edges.
#include <cmath>
#include <memory>

#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/parallel/generate.hpp"
#include "core/test_util.hpp"
#include "fuzz_common.hpp"

using namespace bitemesh;


extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 6) return 0;
  const unsigned flags = data[0];
  const double h = 0.02 + 0.3 * data[1] / 255.0;
  const double ratio = std::pow(1000.0, data[2] / 255.0);
  const double angle = M_PI * data[3] / 255.0;
  const std::size_t n_outer = 3 + data[4] % 10, n_inner = flags & 8 ? 3 + data[5] % 6 : 0;
  if (size < 6 + 2 * (n_outer + n_inner)) return 0;
  Domain d;
  d.source = "fuzz";
  const std::uint8_t* xy = data + 6;
  auto loop = [&](std::size_t n) {
    const auto first = static_cast<std::uint32_t>(d.vertices.size());
    Vec2 mean(0, 0);
    for (std::size_t i = 0; i < n; ++i, xy += 2) {
      d.vertices.emplace_back(xy[0] / 255.0, xy[1] / 255.0);
      d.vertex_markers.push_back(0);
      mean += d.vertices.back() / static_cast<double>(n);
    }
    for (std::uint32_t i = 0; i < n; ++i) {
      d.segments.push_back({first + i, first + (i + 1) % static_cast<std::uint32_t>(n)});
      d.segment_markers.push_back(1);
    }
    return mean;
  };
  loop(n_outer);
  if (n_inner > 0) d.holes.push_back(loop(n_inner));

  const double h2 = h / ratio;
  std::unique_ptr<MetricField> metric;
  switch ((flags >> 1) & 3) {
    case 0: metric = std::make_unique<FunctionField>([=](const Vec2&) { return metric_from_radii(h, h, 0.0); }, "fuzz iso"); break;
    case 1: metric = std::make_unique<FunctionField>([=](const Vec2&) { return metric_from_radii(h, h2, angle); }, "fuzz aniso"); break;
    case 2:  // a layer along y = 0.5 that narrows to h2
      metric = std::make_unique<FunctionField>([=](const Vec2& p) {
        return metric_from_radii(h, h2 + 0.2 * std::abs(p.y() - 0.5), angle);
      }, "fuzz layer");
      break;
    default: break;  // geometry only (the local feature size)
  }
  Options o;
  // Small budgets: an input near them takes ~1 s in Release and up to 47 s under the fuzz build's
  // instrumentation (measured with 5000 / 20000), which starved the fuzzer (1146 inputs in 13 min).
  o.spacing.max_vertices = 2000;
  o.bite.max_points = 8000;
  parallel::ParallelOptions po;
  po.threads = 2;
  po.min_parallel_vertices = 0;
  po.partition.parts = flags & 1 ? 2 + static_cast<int>((flags >> 4) & 3) : 1;
  return fuzz::guarded([&] {
    const Result r = parallel::generate(d, metric.get(), o, po);
    const MeshCheck c = check_mesh(r.mesh.vertices, r.mesh.t2v, {}, test::pipeline_check(d, r, 1e-10, true));
    fuzz::check(c.ok, "the mesh fails the validator: " + c.problem);
    if (flags & 64) {
      parallel::ParallelOptions one = po;
      one.threads = 1;
      const Result r1 = parallel::generate(d, metric.get(), o, one);
      fuzz::check(r1.mesh.vertices == r.mesh.vertices && r1.mesh.t2v == r.mesh.t2v,
                  "the mesh on 1 thread differs from the mesh on 2");
    }
  });
}
