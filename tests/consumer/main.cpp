// SPDX-License-Identifier: BSD-3-Clause
// Uses the installed bitemesh: the sum of two circles of radii 1 and 2 is the circle of radius 3.
#include <bitemesh/core/algebra/metric.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const bitemesh::Metric s = bitemesh::sum(bitemesh::metric_isotropic(1.0), bitemesh::metric_isotropic(2.0));
  const bitemesh::EllipseShape e = bitemesh::ellipse_shape(s);
  std::printf("radii %.15g %.15g\n", e.r1, e.r2);
  return std::abs(e.r1 - 3.0) < 1e-12 && std::abs(e.r2 - 3.0) < 1e-12 ? 0 : 1;
}
