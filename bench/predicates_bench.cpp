// SPDX-License-Identifier: BSD-3-Clause
// Micro benchmarks of the exact predicates: ns per call, and the rate at which the floating-point
// filter fails and the exact stage runs (counter exact_rate), on random and on near-degenerate input.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "bitemesh/core/algebra/predicates.hpp"

namespace {

using namespace bitemesh;

constexpr std::size_t kSize = 4096;  // a power of two

std::vector<std::array<Vec2, 4>> make_cases(bool degenerate) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::array<Vec2, 4>> cases;
  for (std::size_t i = 0; i < kSize; ++i) {
    if (!degenerate) {
      cases.push_back({Vec2(u(gen), u(gen)), Vec2(u(gen), u(gen)), Vec2(u(gen), u(gen)), Vec2(u(gen), u(gen))});
      continue;
    }
    // Points on one circle (rounded): nearly cocircular quadruples, whose first three are far
    // from collinear, and a nearly collinear triple made from the first two.
    const Vec2 c(u(gen) * 100, u(gen) * 100);
    auto on = [&] {
      const double t = M_PI * (u(gen) + 1.0);
      return Vec2(c + 3.0 * Vec2(std::cos(t), std::sin(t)));
    };
    cases.push_back({on(), on(), on(), on()});
  }
  return cases;
}

void run_orient(benchmark::State& state, bool degenerate) {
  auto cases = make_cases(degenerate);
  if (degenerate)  // c on the line ab, up to rounding
    for (auto& q : cases) q[2] = q[0] + 0.37 * (q[1] - q[0]);
  PredicateCounters counters;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = cases[i];
    benchmark::DoNotOptimize(orient2d(q[0], q[1], q[2], &counters));
    i = (i + 1) & (kSize - 1);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["exact_rate"] = double(counters.orient_exact) / double(counters.orient_calls);
}

void run_incircle(benchmark::State& state, bool degenerate) {
  const auto cases = make_cases(degenerate);
  PredicateCounters counters;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = cases[i];
    benchmark::DoNotOptimize(incircle(q[0], q[1], q[2], q[3], &counters));
    i = (i + 1) & (kSize - 1);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["exact_rate"] = double(counters.incircle_exact) / double(counters.incircle_calls);
}

void BM_Orient2dRandom(benchmark::State& s) { run_orient(s, false); }
void BM_Orient2dNearlyCollinear(benchmark::State& s) { run_orient(s, true); }
void BM_IncircleRandom(benchmark::State& s) { run_incircle(s, false); }
void BM_IncircleNearlyCocircular(benchmark::State& s) { run_incircle(s, true); }

}  // namespace

BENCHMARK(BM_Orient2dRandom);
BENCHMARK(BM_Orient2dNearlyCollinear);
BENCHMARK(BM_IncircleRandom);
BENCHMARK(BM_IncircleNearlyCocircular);
