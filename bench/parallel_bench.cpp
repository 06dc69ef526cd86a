// The parallel pipeline (issue 7): thread sweeps on about 10^6 triangles, with the time share of
// each stage as counters, so that a serial bottleneck shows.
//
// BM_ParallelSquare/T: the unit square, isotropic, ~1.04M triangles, parallel::generate() on T
//   threads (K from the size: the partition, and the mesh, are the same for every T).
// BM_ParallelWall/T: naca0012 with the boundary-layer preset refined to ~10^6 triangles.
// BM_SequentialSquare, BM_SequentialWall: core's generate() on the same cases, the purely
//   sequential path.
// Real time (wall clock) is what counts for threads: all use UseRealTime().
#include <benchmark/benchmark.h>

#include <cmath>

#include "bitemesh/core/metric_presets.hpp"
#include "bitemesh/parallel/generate.hpp"

namespace bitemesh {
namespace {

constexpr double kSquareH = 0.0016;  // 1.04M triangles on the unit square

void counters(benchmark::State& state, const Result& r, const parallel::ParallelReport* rep) {
  const double t = static_cast<double>(r.mesh.t2v.size());
  const Timings& s = r.timings;
  state.counters["triangles"] = t;
  state.counters["triangles_per_s"] = benchmark::Counter(t, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["s_spacing"] = s.spacing;
  state.counters["s_decompose"] = s.decompose;
  state.counters["s_seams"] = s.seams;
  state.counters["s_parts"] = s.parts;
  state.counters["s_stitch"] = s.stitch;
  state.counters["s_quality"] = s.quality;
  state.counters["s_total"] = s.total;
  state.counters["edges_in_range"] = r.quality.edges_in_range;
  state.counters["q_min"] = r.quality.q_min;
  if (rep) {
    state.counters["parts"] = rep->parts;
    state.counters["seam_points"] = static_cast<double>(rep->seam_points);
  }
}

void BM_ParallelSquare(benchmark::State& state) {
  const FunctionField f([](const Vec2&) { return metric_isotropic(kSquareH); });
  const Domain d = unit_square();
  Options o;
  o.threads = static_cast<int>(state.range(0));
  Result r;
  parallel::ParallelReport rep;
  for (auto _ : state) {
    r = Result{};
    r = parallel::generate(d, &f, o, {}, &rep);
    benchmark::DoNotOptimize(r.mesh.t2v.data());
  }
  counters(state, r, &rep);
}
BENCHMARK(BM_ParallelSquare)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SequentialSquare(benchmark::State& state) {
  const FunctionField f([](const Vec2&) { return metric_isotropic(kSquareH); });
  const Domain d = unit_square();
  Result r;
  for (auto _ : state) {
    r = Result{};
    r = generate(d, &f, {});
    benchmark::DoNotOptimize(r.mesh.t2v.data());
  }
  counters(state, r, nullptr);
}
BENCHMARK(BM_SequentialSquare)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ParallelWall(benchmark::State& state) {
  const Domain d = builtin_domain("naca0012");
  const auto wall = builtin_metric("wall", d);
  // The preset, 10x finer in both directions: about 100x its 9.6k triangles.
  const FunctionField fine([&](const Vec2& p) -> Metric { return 100.0 * wall->at(p); }, "wall / 10");
  Options o;
  o.threads = static_cast<int>(state.range(0));
  Result r;
  parallel::ParallelReport rep;
  for (auto _ : state) {
    r = Result{};
    r = parallel::generate(d, &fine, o, {}, &rep);
    benchmark::DoNotOptimize(r.mesh.t2v.data());
  }
  counters(state, r, &rep);
}
BENCHMARK(BM_ParallelWall)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SequentialWall(benchmark::State& state) {
  const Domain d = builtin_domain("naca0012");
  const auto wall = builtin_metric("wall", d);
  const FunctionField fine([&](const Vec2& p) -> Metric { return 100.0 * wall->at(p); }, "wall / 10");
  Result r;
  for (auto _ : state) {
    r = Result{};
    r = generate(d, &fine, {});
    benchmark::DoNotOptimize(r.mesh.t2v.data());
  }
  counters(state, r, nullptr);
}
BENCHMARK(BM_SequentialWall)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace bitemesh
