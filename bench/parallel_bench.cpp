// SPDX-License-Identifier: BSD-3-Clause
// The parallel pipeline (issue 7): thread sweeps on about 10^6 triangles, with the time share of
// each stage as counters, so that a serial bottleneck shows.
//
// BM_ParallelSquare/T: the unit square, isotropic, ~1.04M triangles, parallel::generate() on T
//   threads (K from the size: the partition, and the mesh, are the same for every T).
// BM_ParallelWall/T: naca0012 with the boundary-layer preset refined to ~10^6 triangles.
// BM_SequentialSquare, BM_SequentialWall: core's generate() on the same cases, the purely
//   sequential path.
// Real time (wall clock) is what counts for threads: all use UseRealTime(). Every case reports the
// peak resident memory the run added per triangle (issue 8).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "bitemesh/core/fields/metric_presets.hpp"
#include "bitemesh/parallel/generate.hpp"
#include "mesh_hash.hpp"
#include "peak_rss.hpp"

namespace bitemesh {
namespace {

constexpr double kSquareH = 0.0016;  // 1.04M triangles on the unit square

void counters(benchmark::State& state, const Result& r, const parallel::ParallelReport* rep) {
  const double t = static_cast<double>(r.mesh.t2v.size());
  const Timings& s = r.timings;
  state.counters["triangles"] = t;
  state.counters["triangles_per_s"] = benchmark::Counter(t, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["s_spacing"] = s.spacing;
  const parallel::ParallelTimings p = rep ? rep->timings : parallel::ParallelTimings{};
  state.counters["s_decompose"] = p.decompose;
  state.counters["s_seams"] = p.seams;
  state.counters["s_parts"] = p.parts;
  state.counters["s_stitch"] = p.stitch;
  state.counters["s_quality"] = s.quality;
  state.counters["s_total"] = s.total;
  state.counters["edges_in_range"] = r.quality.edges_in_range;
  state.counters["q_min"] = r.quality.q_min;
  if (rep) {
    state.counters["parts"] = rep->parts;
    state.counters["seam_points"] = static_cast<double>(rep->seam_points);
  }
}

// The square's metric, and the airfoil's wall preset 10x finer in both directions (about 100x its
// 9.6k triangles).
struct Problem {
  Domain domain;
  std::unique_ptr<MetricField> metric;
};
Problem square() {
  return {unit_square(), std::make_unique<FunctionField>([](const Vec2&) { return metric_isotropic(kSquareH); })};
}
Problem wall() {
  Domain d = builtin_domain("naca0012");
  std::shared_ptr<const MetricField> preset = builtin_metric("wall", d);
  auto fine = std::make_unique<FunctionField>([preset](const Vec2& p) -> Metric { return 100.0 * preset->at(p); },
                                              "wall / 10");
  return {std::move(d), std::move(fine)};
}

// threads < 0: core's sequential generate(); else parallel::generate() on that many threads.
void run(benchmark::State& state, const Problem& pb, int threads) {
  const Options o;
  parallel::ParallelOptions po;
  po.threads = std::max(threads, 0);
  Result r;
  parallel::ParallelReport rep;
  double peak = 0.0;
  for (auto _ : state) {
    r = Result{};
    peak = std::max(peak, bench::peak_added_bytes([&] {
      r = threads < 0 ? generate(pb.domain, pb.metric.get(), o) : parallel::generate(pb.domain, pb.metric.get(), o, po, &rep);
    }));
    benchmark::DoNotOptimize(r.mesh.t2v.data());
  }
  counters(state, r, threads < 0 ? nullptr : &rep);
  state.SetLabel(bench::mesh_hash(r.mesh));
  state.counters["peak_bytes_per_triangle"] = peak / static_cast<double>(r.mesh.t2v.size());
}

void BM_ParallelSquare(benchmark::State& state) { run(state, square(), static_cast<int>(state.range(0))); }
BENCHMARK(BM_ParallelSquare)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_SequentialSquare(benchmark::State& state) { run(state, square(), -1); }
BENCHMARK(BM_SequentialSquare)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_ParallelWall(benchmark::State& state) { run(state, wall(), static_cast<int>(state.range(0))); }
BENCHMARK(BM_ParallelWall)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_SequentialWall(benchmark::State& state) { run(state, wall(), -1); }
BENCHMARK(BM_SequentialWall)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace bitemesh
