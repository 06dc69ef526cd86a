// SPDX-License-Identifier: BSD-3-Clause
// Benchmarks of the input side: R-tree queries (index/), point location in a background mesh,
// metric field evaluation, the local feature size, and building the control spacing.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "bitemesh/core/fields/background_field.hpp"
#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/pipeline.hpp"
#include "bitemesh/core/domain/lfs.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "bitemesh/index/box_tree.hpp"

namespace {

using namespace bitemesh;

std::vector<Vec2> random_points(std::size_t n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec2> p;
  for (std::size_t i = 0; i < n; ++i) p.emplace_back(u(g), u(g));
  return p;
}

Mesh grid(int n) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(double(i) / n, double(j) / n), m.vertex_refs.push_back(0);
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.t2v.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.t2v.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  m.triangle_refs.assign(m.t2v.size(), 0);
  return m;
}

// Coverage queries on N boxes of size ~ 1/sqrt(N): O(1) answers each, O(log N) cost.
void BM_BoxTreeCoverage(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto centres = random_points(n, 1);
  const double r = 1.0 / std::sqrt(static_cast<double>(n));
  std::vector<index::Box> boxes;
  for (const Vec2& c : centres) boxes.push_back({{c.x() - r, c.y() - r}, {c.x() + r, c.y() + r}});
  const index::BoxTree tree(boxes);
  const auto queries = random_points(4096, 2);
  std::array<std::uint32_t, 64> out;
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    found += tree.query_point(queries[i].x(), queries[i].y(), out);
    i = (i + 1) & 4095;
  }
  benchmark::DoNotOptimize(found);
  state.SetItemsProcessed(state.iterations());
  state.counters["hits_per_query"] = double(found) / double(state.iterations());
  state.SetComplexityN(static_cast<benchmark::IterationCount>(n));
}
BENCHMARK(BM_BoxTreeCoverage)->RangeMultiplier(8)->Range(1 << 10, 1 << 19)->Complexity(benchmark::oLogN);

void BM_BoxTreeBulkLoad(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto centres = random_points(n, 1);
  std::vector<index::Box> boxes;
  for (const Vec2& c : centres) boxes.push_back({{c.x(), c.y()}, {c.x() + 1e-3, c.y() + 1e-3}});
  for (auto _ : state) {
    index::BoxTree tree(boxes);
    benchmark::DoNotOptimize(tree.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}
BENCHMARK(BM_BoxTreeBulkLoad)->Arg(1 << 16);

void BM_BackgroundFieldAt(benchmark::State& state) {
  const Mesh m = grid(static_cast<int>(state.range(0)));
  std::vector<Metric> metrics;
  for (const Vec2& p : m.vertices) metrics.push_back(metric_from_radii(0.1 + p.x(), 0.02 + 0.01 * p.y(), 3 * p.x()));
  const BackgroundMeshField f(m, metrics);
  const auto q = random_points(4096, 3);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.at(q[i]));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BackgroundFieldAt)->Arg(32)->Arg(256);

void BM_ExpressionFieldAt(benchmark::State& state) {
  const ExpressionField f(ExpressionField::Form::kSizes, "0.01 + 0.1 * abs(y - 0.3 * sin(5 * x))", "0.2", "atan(1.5 * cos(5 * x))");
  const auto q = random_points(4096, 4);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.at(q[i]));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ExpressionFieldAt);

void BM_LocalFeatureSize(benchmark::State& state) {
  const LocalFeatureSize lfs(annulus(0.5, 1.0, static_cast<int>(state.range(0))));
  auto q = random_points(4096, 5);
  for (Vec2& p : q) p = 2.0 * p - Vec2(1, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(lfs.at(q[i]));
    i = (i + 1) & 4095;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LocalFeatureSize)->Arg(64)->Arg(4096);

// Building the whole control spacing for a 1:100 boundary layer on the unit square.
void BM_ControlSpacingBoundaryLayer(benchmark::State& state) {
  const ExpressionField layer(ExpressionField::Form::kSizes, "0.1", "0.001 + 0.05 * y", "0");
  const Domain square = unit_square();
  std::size_t nodes = 0;
  for (auto _ : state) {
    const ControlSpacing s(square, &layer);
    nodes = s.report().nodes;
  }
  state.counters["background_nodes"] = double(nodes);
  state.counters["nodes_per_second"] = benchmark::Counter(double(nodes) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ControlSpacingBoundaryLayer)->Unit(benchmark::kMillisecond);

void BM_ControlSpacingAirfoilGeometry(benchmark::State& state) {
  const Domain foil = naca0012_in_box(100);
  std::size_t nodes = 0;
  for (auto _ : state) {
    const ControlSpacing s(foil, nullptr);
    nodes = s.report().nodes;
  }
  state.counters["background_nodes"] = double(nodes);
}
BENCHMARK(BM_ControlSpacingAirfoilGeometry)->Unit(benchmark::kMillisecond);

// The spacing of bench_parallel's wall case (naca0012, the wall preset 10x finer: ~95k background
// nodes), serially: its Def 4.19 smoothing is the serial part of the parallel pipeline's spacing
// stage (docs/parallel.md), so this tracks it.
void BM_ControlSpacingWall(benchmark::State& state) {
  const Domain d = builtin_domain("naca0012");
  std::shared_ptr<const MetricField> preset = builtin_metric("wall", d);
  const FunctionField fine([preset](const Vec2& p) -> Metric { return 100.0 * preset->at(p); }, "wall / 10");
  const Options o;
  const PreparedDomain prepared = prepare(d, &fine, o.prepare, o.spacing, o.bite.boundary_length);
  SpacingReport rep;
  for (auto _ : state) {
    const ControlSpacing s(prepared.domain, &fine, o.spacing);
    rep = s.report();
  }
  state.counters["background_nodes"] = double(rep.nodes);
  state.counters["smoothing_passes"] = double(rep.smoothing_passes);
  state.counters["nodes_per_second"] = benchmark::Counter(double(rep.nodes) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ControlSpacingWall)->Unit(benchmark::kMillisecond);

// The boundary stage (issue 10): validation, merging and the two resampling passes of a fine
// polygon (an N-gon circle in a constant isotropic metric, h = 0.02 on radius 1), input vertices
// per second.
void BM_PrepareDomainCircle(benchmark::State& state) {
  const auto n = static_cast<std::uint32_t>(state.range(0));
  Domain d;
  d.source = "circle";
  for (std::uint32_t i = 0; i < n; ++i) {
    const double t = 2.0 * M_PI * i / n;
    d.vertices.emplace_back(std::cos(t), std::sin(t));
    d.segments.push_back({i, (i + 1) % n});
  }
  d.vertex_markers.assign(n, 1);
  d.segment_markers.assign(n, 1);
  const FunctionField h([](const Vec2&) { return metric_isotropic(0.02); });
  const Options o;
  std::size_t out = 0;
  for (auto _ : state) {
    const PreparedDomain r = prepare(d, &h, o.prepare, o.spacing, o.bite.boundary_length);
    out = r.domain.vertices.size();
  }
  state.counters["vertices_out"] = double(out);
  state.counters["input_vertices_per_s"] = benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PrepareDomainCircle)->Arg(300)->Arg(3000)->Unit(benchmark::kMillisecond);

}  // namespace
