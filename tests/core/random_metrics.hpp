// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Seeded random metrics and points for the property tests: every test draws from its own seed, so a
// failure reproduces exactly.
#include <cmath>
#include <random>

#include "bitemesh/core/algebra/metric.hpp"

namespace bitemesh::test {

/// Condition number l_max / l_min: rounding in the entries of a metric moves its smaller eigenvalue
/// by about eps * cond relative, so tolerances of properties that depend on it scale with cond.
inline double cond(const Metric& m) {
  const SymEigen e = sym_eigen(m);
  return e.l_max / e.l_min;
}

/// A relative tolerance of k ulps amplified by the condition numbers given.
inline double tol(double k, double c1, double c2 = 1.0) { return k * 2.220446049250313e-16 * c1 * c2; }

class MetricSampler {
 public:
  explicit MetricSampler(unsigned long long seed) : gen_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen_); }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }

  /// A metric with radii between 1e-2 and 1e2 times each other at most `max_aniso` apart, at a
  /// uniformly random angle.
  Metric metric(double max_aniso) {
    const double r2 = log_uniform(1e-2, 1e2);
    const double r1 = r2 * log_uniform(1.0, max_aniso);
    return metric_from_radii(r1, r2, uniform(-M_PI, M_PI));
  }

  Vec2 point(double extent = 10.0) { return {uniform(-extent, extent), uniform(-extent, extent)}; }

 private:
  std::mt19937_64 gen_;
};

}  // namespace bitemesh::test
