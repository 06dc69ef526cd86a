// SPDX-License-Identifier: BSD-3-Clause
// CGAL's Delaunay_triangulation_2 on the same points as BM_DelaunayUniform, for a side-by-side
// reference. Built only when Debian's libcgal-dev is installed (it is optional for bitemesh).
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel>;

void BM_CgalDelaunayUniform(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 g(11);  // the same seed and draws as BM_DelaunayUniform
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Kernel::Point_2> p;
  p.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = u(g), y = u(g);
    p.emplace_back(x, y);
  }
  for (auto _ : state) {
    Delaunay dt;
    dt.insert(p.begin(), p.end());  // spatially sorted internally
    benchmark::DoNotOptimize(dt.number_of_faces());
  }
  state.counters["points_per_second"] = benchmark::Counter(double(n) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CgalDelaunayUniform)->Arg(100000)->Arg(400000)->Arg(1600000)->Arg(4000000)->Unit(benchmark::kMillisecond);

}  // namespace
