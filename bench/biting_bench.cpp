// SPDX-License-Identifier: BSD-3-Clause
// Benchmarks of the biter (issue 4) and of the whole pipeline on named cases (issue 8).
//
// BM_BiteConstantAniso/N: biting alone, the unit square for a constant 4:1 metric turned by 30
// degrees, about N points; counters: points per second, R-tree queries and ellipse intersections
// per point; an N log N complexity fit.
// BM_RTreeReplay/<variant>: the R-tree access pattern of a real biting run (insert the new
// ellipse's box, query the boxes it overlaps, in bite order), replayed on Boost.Geometry R-trees
// with different parameters: the measurement behind index/BoxTree's choice.
// BM_Pipeline/<case>: generate() end to end on the built-in cases, with per-stage seconds, triangles
// per second and the quality summary as counters.
// BM_PipelineSize/N: generate() on about N triangles, with a complexity fit and the peak resident
// memory per triangle.
#include <benchmark/benchmark.h>

#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/generate.hpp"
#include "mesh_hash.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "peak_rss.hpp"

namespace {

using namespace bitemesh;

// The metric whose packing of the unit square has about n points: a unit hexagonal packing has
// 2 / sqrt3 points per unit of metric area, and c_b shrinks the unit.
Metric metric_for(double n, double c_b) {
  const double r2 = std::sqrt(2.0 / (std::sqrt(3.0) * n * 4.0)) / c_b;  // radii 4 r2 and r2
  return metric_from_radii(4.0 * r2, r2, M_PI / 6.0);
}

void BM_BiteConstantAniso(benchmark::State& state) {
  const BiteOptions o;
  const Metric m = metric_for(static_cast<double>(state.range(0)), o.c_b);
  const FunctionField f([m](const Vec2&) { return m; });
  const Domain d = unit_square();
  std::size_t points = 0, queries = 0, intersections = 0;
  for (auto _ : state) {
    const Packing p = bite(d, f, o);
    points = p.size();
    queries = p.stats.tree_queries;
    intersections = p.stats.intersections;
    benchmark::DoNotOptimize(p.points.data());
  }
  state.SetComplexityN(static_cast<benchmark::IterationCount>(points));
  state.counters["points"] = static_cast<double>(points);
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["queries_per_point"] = static_cast<double>(queries) / static_cast<double>(points);
  state.counters["intersections_per_point"] = static_cast<double>(intersections) / static_cast<double>(points);
}
BENCHMARK(BM_BiteConstantAniso)->RangeMultiplier(10)->Range(10'000, 1'000'000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNLogN);

// The boxes of a biting run of about 2e5 points, in bite order.
const std::vector<std::array<double, 4>>& recorded_boxes() {
  static const std::vector<std::array<double, 4>> boxes = [] {
    const BiteOptions o;
    const Metric m = metric_for(2e5, o.c_b);
    const FunctionField f([m](const Vec2&) { return m; });
    const Packing p = bite(unit_square(), f, o);
    std::vector<std::array<double, 4>> out;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec2 h = ellipse_half_extents(p.metrics[i], p.scale[i]);
      out.push_back({p.points[i].x() - h.x(), p.points[i].y() - h.y(), p.points[i].x() + h.x(), p.points[i].y() + h.y()});
    }
    return out;
  }();
  return boxes;
}

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using BPoint = bg::model::point<double, 2, bg::cs::cartesian>;
using BBox = bg::model::box<BPoint>;

template <class Params>
void replay(benchmark::State& state) {
  const auto& boxes = recorded_boxes();
  std::vector<std::pair<BBox, std::uint32_t>> hits;
  std::size_t found = 0;
  for (auto _ : state) {
    bgi::rtree<std::pair<BBox, std::uint32_t>, Params> tree;
    found = 0;
    for (std::uint32_t i = 0; i < boxes.size(); ++i) {
      const BBox b(BPoint(boxes[i][0], boxes[i][1]), BPoint(boxes[i][2], boxes[i][3]));
      hits.clear();
      tree.query(bgi::intersects(b), std::back_inserter(hits));
      found += hits.size();
      tree.insert({b, i});
    }
    benchmark::DoNotOptimize(found);
  }
  state.counters["ns_per_point"] = benchmark::Counter(static_cast<double>(boxes.size()),
                                                      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["hits_per_query"] = static_cast<double>(found) / static_cast<double>(boxes.size());
}
void BM_RTreeReplay_rstar16(benchmark::State& s) { replay<bgi::rstar<16>>(s); }
void BM_RTreeReplay_rstar8(benchmark::State& s) { replay<bgi::rstar<8>>(s); }
void BM_RTreeReplay_rstar32(benchmark::State& s) { replay<bgi::rstar<32>>(s); }
void BM_RTreeReplay_quadratic16(benchmark::State& s) { replay<bgi::quadratic<16>>(s); }
void BM_RTreeReplay_quadratic32(benchmark::State& s) { replay<bgi::quadratic<32>>(s); }
void BM_RTreeReplay_linear16(benchmark::State& s) { replay<bgi::linear<16>>(s); }
void BM_RTreeReplay_linear8(benchmark::State& s) { replay<bgi::linear<8>>(s); }
void BM_RTreeReplay_linear32(benchmark::State& s) { replay<bgi::linear<32>>(s); }
void BM_RTreeReplay_quadratic8(benchmark::State& s) { replay<bgi::quadratic<8>>(s); }
BENCHMARK(BM_RTreeReplay_rstar16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RTreeReplay_rstar8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RTreeReplay_rstar32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RTreeReplay_quadratic16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RTreeReplay_quadratic32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RTreeReplay_linear16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RTreeReplay_linear8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RTreeReplay_linear32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RTreeReplay_quadratic8)->Unit(benchmark::kMillisecond);

// The pipeline on named cases: built-in domains with presets.
struct Case {
  const char* name;
  const char* domain;
  const char* metric;
};
constexpr Case kCases[] = {
    {"square_iso", "square", "iso"},       {"square_aniso", "square", "aniso"},
    {"lshape_rotated", "lshape", "rotated"}, {"square_layer", "square", "layer"},
    {"square_front", "square", "front"},   {"naca0012_wall", "naca0012", "wall"},
};

void BM_Pipeline(benchmark::State& state) {
  const Case& c = kCases[state.range(0)];
  const Domain d = builtin_domain(c.domain);
  const auto metric = builtin_metric(c.metric, d);
  Result r;
  for (auto _ : state) {
    r = generate(d, metric.get());
    benchmark::DoNotOptimize(r.mesh.t2v.data());
  }
  state.SetLabel(std::string(c.name) + " " + bench::mesh_hash(r.mesh));
  const double t = static_cast<double>(r.mesh.t2v.size());
  state.counters["triangles"] = t;
  state.counters["triangles_per_s"] = benchmark::Counter(t, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(r.mesh.vertices.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["s_boundary"] = r.timings.boundary;
  state.counters["s_spacing"] = r.timings.spacing;
  state.counters["s_biting"] = r.timings.biting;
  state.counters["s_triangulation"] = r.timings.triangulation;
  state.counters["s_flips"] = r.timings.flips;
  state.counters["s_gaps"] = r.timings.gaps;
  state.counters["s_smoothing"] = r.timings.smoothing;
  state.counters["s_quality"] = r.timings.quality;
  state.counters["edges_in_range"] = r.quality.edges_in_range;
  state.counters["q_min"] = r.quality.q_min;
  state.counters["q_mean"] = r.quality.q_mean;
}
BENCHMARK(BM_Pipeline)->DenseRange(0, static_cast<int>(std::size(kCases)) - 1)->Unit(benchmark::kMillisecond);

// The pipeline over sizes: the unit square, isotropic, about N triangles. Counters: triangles per
// second and the peak resident memory the run added, per triangle (issue 8's memory measure).
void BM_PipelineSize(benchmark::State& state) {
  const double n = static_cast<double>(state.range(0));
  // About 2 triangles per vertex and 1.23 vertices per unit-mesh vertex at c_b 0.9 (docs/biting.md).
  const double h = std::sqrt(2.0 / std::sqrt(3.0) * 1.23 * 2.0 / n);
  const FunctionField f([h](const Vec2&) { return metric_isotropic(h); });
  const Domain d = unit_square();
  Options o;
  o.spacing.max_vertices = 4.0 * n;
  Result r;
  double peak = 0.0;
  for (auto _ : state) {
    r = Result{};
    peak = std::max(peak, bench::peak_added_bytes([&] { r = generate(d, &f, o); }));
    benchmark::DoNotOptimize(r.mesh.t2v.data());
  }
  const double t = static_cast<double>(r.mesh.t2v.size());
  state.SetComplexityN(static_cast<benchmark::IterationCount>(t));
  state.SetLabel(bench::mesh_hash(r.mesh));
  state.counters["triangles"] = t;
  state.counters["triangles_per_s"] = benchmark::Counter(t, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["peak_bytes_per_triangle"] = peak / t;
}
BENCHMARK(BM_PipelineSize)->RangeMultiplier(10)->Range(10'000, 1'000'000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oNLogN);

}  // namespace
