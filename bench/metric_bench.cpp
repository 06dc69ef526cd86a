// SPDX-License-Identifier: BSD-3-Clause
// Micro benchmarks of the metric algebra (Section 4): nanoseconds per operation.
// Each benchmark cycles through a fixed, seeded table of 1024 metric pairs, so that neither the
// compiler nor the branch predictor sees one constant input.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/algebra/ellipse.hpp"
#include "bitemesh/core/algebra/metric_distance.hpp"

namespace {

using namespace bitemesh;

struct Table {
  static constexpr std::size_t kSize = 1024;  // a power of two: the index wraps with a mask
  std::vector<Metric> a, b, c;
  std::vector<Vec2> p, q;
  Table() {
    std::mt19937_64 gen(2026);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    auto metric = [&] {
      const double r2 = std::exp(std::log(0.01) + u(gen) * std::log(1e4));
      return metric_from_radii(r2 * std::exp(u(gen) * std::log(1e3)), r2, u(gen) * 2 * M_PI);
    };
    for (std::size_t i = 0; i < kSize; ++i) {
      a.push_back(metric());
      b.push_back(metric());
      c.push_back(metric());
      p.emplace_back(u(gen), u(gen));
      q.emplace_back(u(gen), u(gen));
    }
  }
};

const Table& table() {
  static const Table t;
  return t;
}

template <class Op>
void run_binary(benchmark::State& state, Op op) {
  const Table& t = table();
  std::size_t i = 0;
  for (auto _ : state) {
    auto r = op(t.a[i], t.b[i]);
    benchmark::DoNotOptimize(r);
    i = (i + 1) & (Table::kSize - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_SymEigen(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric&) { return sym_eigen(m); });
}
void BM_EllipseShape(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric&) { return ellipse_shape(m); });
}
void BM_Validate(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric&) { return is_valid_metric(m); });
}
void BM_FromRadii(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric&) { return metric_from_radii(1.0, 0.5, m(0, 1)); });
}
void BM_Scale(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric&) { return scale(m, 1.7); });
}
void BM_Expand(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric&) { return expand(m, 0.1); });
}
void BM_Rotate(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric&) { return rotate(m, 0.3); });
}
void BM_SimultaneousReduction(benchmark::State& s) { run_binary(s, simultaneous_reduction); }
void BM_Sum(benchmark::State& s) { run_binary(s, sum); }
void BM_Intersect(benchmark::State& s) { run_binary(s, intersect); }
void BM_Unite(benchmark::State& s) { run_binary(s, unite); }
void BM_Transform(benchmark::State& s) { run_binary(s, transform); }
void BM_Subtract(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric& n) { return subtract(sum(m, n), n); });
}

void BM_InterpolateTriangle(benchmark::State& state) {
  const Table& t = table();
  const std::array<double, 3> w{0.2, 0.3, 0.5};
  std::size_t i = 0;
  for (auto _ : state) {
    const std::array<Metric, 3> m{t.a[i], t.b[i], t.c[i]};
    auto r = interpolate(m, w);
    benchmark::DoNotOptimize(r);
    i = (i + 1) & (Table::kSize - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_InterpolateLogEuclideanTriangle(benchmark::State& state) {
  const Table& t = table();
  const std::array<double, 3> w{0.2, 0.3, 0.5};
  std::size_t i = 0;
  for (auto _ : state) {
    const std::array<Metric, 3> m{t.a[i], t.b[i], t.c[i]};
    auto r = interpolate_log_euclidean(m, w);
    benchmark::DoNotOptimize(r);
    i = (i + 1) & (Table::kSize - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_EdgeLength(benchmark::State& state) {
  const Table& t = table();
  std::size_t i = 0;
  for (auto _ : state) {
    double r = edge_length(t.p[i], t.a[i], t.q[i], t.b[i]);
    benchmark::DoNotOptimize(r);
    i = (i + 1) & (Table::kSize - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Angle(benchmark::State& state) {
  const Table& t = table();
  std::size_t i = 0;
  for (auto _ : state) {
    double r = metric_angle(t.p[i], t.q[i], t.p[(i + 1) & (Table::kSize - 1)], t.a[i]);
    benchmark::DoNotOptimize(r);
    i = (i + 1) & (Table::kSize - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_TriangleArea(benchmark::State& state) {
  const Table& t = table();
  std::size_t i = 0;
  for (auto _ : state) {
    double r = metric_triangle_area(t.p[i], t.q[i], t.p[(i + 1) & (Table::kSize - 1)], t.a[i], t.b[i], t.c[i]);
    benchmark::DoNotOptimize(r);
    i = (i + 1) & (Table::kSize - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Norm(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric&) { return metric_norm(m); });
}
void BM_FDistance(benchmark::State& s) { run_binary(s, f_distance); }
void BM_EllipseDistance(benchmark::State& s) {
  run_binary(s, [](const Metric& m, const Metric& n) { return ellipse_distance(m, n); });
}

// Two biting ellipses of random shapes whose centres are a typical biting distance apart.
void BM_EllipseIntersection(benchmark::State& state) {
  const Table& t = table();
  std::size_t i = 0, points = 0;
  for (auto _ : state) {
    const Ellipse a{Vec2(0, 0), t.a[i]};
    const Ellipse b{ellipse_point(a, 6.0 * t.p[i].x()) * (0.5 + t.q[i].x()), t.b[i]};
    points += intersect_ellipses(a, b).count;
    i = (i + 1) & (Table::kSize - 1);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["points_per_call"] = double(points) / double(state.iterations());
}

}  // namespace

BENCHMARK(BM_EllipseIntersection);
BENCHMARK(BM_SymEigen);
BENCHMARK(BM_EllipseShape);
BENCHMARK(BM_Validate);
BENCHMARK(BM_FromRadii);
BENCHMARK(BM_Scale);
BENCHMARK(BM_Expand);
BENCHMARK(BM_Rotate);
BENCHMARK(BM_SimultaneousReduction);
BENCHMARK(BM_Sum);
BENCHMARK(BM_Subtract);
BENCHMARK(BM_Intersect);
BENCHMARK(BM_Unite);
BENCHMARK(BM_Transform);
BENCHMARK(BM_InterpolateTriangle);
BENCHMARK(BM_InterpolateLogEuclideanTriangle);
BENCHMARK(BM_EdgeLength);
BENCHMARK(BM_Angle);
BENCHMARK(BM_TriangleArea);
BENCHMARK(BM_Norm);
BENCHMARK(BM_FDistance);
BENCHMARK(BM_EllipseDistance);
