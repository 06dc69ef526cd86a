// SPDX-License-Identifier: BSD-3-Clause
// Delaunay triangulation of N uniform random points: points per second, and the predicates'
// exact-stage rate. (A CGAL side-by-side runs when libcgal-dev is installed: not yet written.)
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bitemesh/core/triangulation/metric_flips.hpp"
#include "bitemesh/core/triangulation/triangulation.hpp"

namespace {

using namespace bitemesh;

void BM_DelaunayUniform(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec2> p(n);
  for (Vec2& q : p) q = Vec2(u(g), u(g));
  DelaunayStats st;
  for (auto _ : state) {
    st = DelaunayStats{};
    const Triangulation t = delaunay(p, &st);
    benchmark::DoNotOptimize(t.t2v.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["points_per_second"] = benchmark::Counter(double(n) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["walk_steps_per_point"] = double(st.walk_steps) / double(n);
  state.counters["incircle_exact_rate"] = double(st.predicates.incircle_exact) / double(std::max<std::uint64_t>(1, st.predicates.incircle_calls));
  state.SetComplexityN(static_cast<benchmark::IterationCount>(n));
}
BENCHMARK(BM_DelaunayUniform)->Arg(100000)->Arg(400000)->Arg(1600000)->Arg(4000000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNLogN);

}  // namespace

namespace {

// The metric flip pass on the CDT of uniform points, in a thin rotating metric: flips per second.
void BM_MetricFlips(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 g(12);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec2> p(n);
  for (Vec2& q : p) q = Vec2(u(g), u(g));
  const bitemesh::ConstrainedTriangulation base = bitemesh::constrained_delaunay(p, {}, {}, false);
  std::vector<Metric> metrics;
  for (const Vec2& q : p) metrics.push_back(bitemesh::metric_from_radii(0.05, 0.005, 3.0 * q.x()));
  std::size_t flips = 0;
  for (auto _ : state) {
    state.PauseTiming();
    bitemesh::ConstrainedTriangulation ct = base;
    state.ResumeTiming();
    flips += bitemesh::metric_flips(ct, metrics).flips;
  }
  state.counters["flips_per_second"] = benchmark::Counter(double(flips), benchmark::Counter::kIsRate);
  state.counters["flips_per_pass_set"] = double(flips) / double(state.iterations());
}
BENCHMARK(BM_MetricFlips)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace
