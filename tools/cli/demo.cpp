// SPDX-License-Identifier: BSD-3-Clause
// bitemesh demo: the metric algebra of Section 4 on two metrics.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/algebra/metric_distance.hpp"
#include "common.hpp"

namespace bitemesh::cli {
namespace {

/// Parses "r1,r2,angle_deg".
Metric parse_ellipse(const std::string& text, const std::string& option) {
  const std::vector<double> v = parse_numbers(text, option, "r1,r2,angle_deg");
  if (v.size() != 3)
    throw InvalidInput("expected three numbers r1,r2,angle_deg, got " + std::to_string(v.size()),
                       {{}, 0, "--" + option});
  return metric_from_radii(v[0], v[1], rad(v[2]));
}

void print_metric(const char* name, const Metric& m) {
  const EllipseShape e = ellipse_shape(m);
  const Metric p = m.array() + 0.0;  // prints -0 as 0
  std::printf("  %-16s [%11.5g %11.5g; %11.5g %11.5g]  radii %.6g, %.6g  angle %8.3f deg\n", name,
              p(0, 0), p(0, 1), p(1, 0), p(1, 1), e.r1, e.r2, deg(e.phi));
}

/// Largest value of x^T M x over the boundary of the ellipse of `inner`, sampled: <= 1 means the
/// sampled boundary of `inner` lies inside the ellipse of M.
double max_on_boundary(const Metric& inner, const Metric& m) {
  const Metric w = metric_inv_sqrt(inner);
  double worst = 0.0;
  for (int k = 0; k < 720; ++k) {
    const double t = 2.0 * M_PI * k / 720.0;
    const Vec2 x = w * Vec2(std::cos(t), std::sin(t));
    worst = std::max(worst, x.dot(m * x));
  }
  return worst;
}

}  // namespace

int run_demo(const std::vector<std::string>& args) {
  po::options_description opts("bitemesh demo: the metric algebra of Section 4 on two metrics");
  std::string m1_text, m2_text;
  opts.add_options()("help,h", "show this help")(
      "m1", po::value(&m1_text)->default_value("2,0.5,0"), "first metric as r1,r2,angle_deg")(
      "m2", po::value(&m2_text)->default_value("1.5,0.4,60"), "second metric as r1,r2,angle_deg");
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(opts).run(), vm);
  if (vm.count("help")) {
    std::cout << opts << "\nExamples:\n"
              << "  bitemesh demo\n"
              << "  bitemesh demo --m1 2,0.5,0 --m2 1,1,0    # an ellipse and the unit circle\n";
    return kExitOk;
  }
  po::notify(vm);

  const Metric m1 = parse_ellipse(m1_text, "m1");
  const Metric m2 = parse_ellipse(m2_text, "m2");

  std::printf("Metrics (matrix, radii, angle of the major axis):\n");
  print_metric("M1", m1);
  print_metric("M2", m2);

  const SimultaneousReduction r = simultaneous_reduction(m1, m2);
  std::printf("\nSimultaneous reduction (Lemma 4.1):\n");
  std::printf("  e1 = (%.6f, %.6f)  lambda1 = %.6g  mu1 = %.6g\n", r.e1.x(), r.e1.y(), r.lambda1, r.mu1);
  std::printf("  e2 = (%.6f, %.6f)  lambda2 = %.6g  mu2 = %.6g\n", r.e2.x(), r.e2.y(), r.lambda2, r.mu2);
  std::printf("  e1^T M1 e2 = %.3g   e1^T M2 e2 = %.3g\n", r.e1.dot(m1 * r.e2), r.e1.dot(m2 * r.e2));

  const Metric s = sum(m1, m2), i = intersect(m1, m2), u = unite(m1, m2);
  std::printf("\nOperations:\n");
  print_metric("M1 (+) M2  4.7", s);
  print_metric("M1 n M2    4.9", i);
  print_metric("M1 u M2    4.10", u);
  print_metric("2 (x) M1   4.4", scale(m1, 2.0));
  print_metric("M1 rot 45  4.6", rotate(m1, rad(45.0)));

  std::printf("\nLemma 4.2 on 720 boundary points (max x^T M x, <= 1 means inside):\n");
  std::printf("  boundary of M1 n M2 in M1: %.12f   in M2: %.12f\n", max_on_boundary(i, m1),
              max_on_boundary(i, m2));
  std::printf("  boundary of M1 in M1 u M2: %.12f   of M2: %.12f\n", max_on_boundary(m1, u),
              max_on_boundary(m2, u));

  std::printf("\nNorms and distances (Section 4.4):\n");
  std::printf("  norm (4.13)  M1 %.9f  M2 %.9f\n", metric_norm(m1), metric_norm(m2));
  std::printf("  F-norm (4.15)  M1 %.9f  M2 %.9f\n", f_norm(m1), f_norm(m2));
  std::printf("  ellipse distance (4.14) %.9f   F-distance (4.16) %.9f\n", ellipse_distance(m1, m2),
              f_distance(m1, m2));
  return kExitOk;
}

}  // namespace bitemesh::cli
