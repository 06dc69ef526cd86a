// SPDX-License-Identifier: BSD-3-Clause
// bitemesh spacing: the input side alone (domain, metric, control spacing, budget).
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/inputs.hpp"
#include "common.hpp"

namespace bitemesh::cli {

int run_spacing(const std::vector<std::string>& args) {
  po::options_description opts(
      "bitemesh spacing: read and validate a domain and a metric, build the control spacing\n"
      "(numerical metric n lfs, clamped, smoothed by Def 4.19) and print its report");
  std::string domain_spec;
  MetricSource ms;
  SpacingOptions so;
  opts.add_options()("help,h", "show this help")(
      "domain", po::value(&domain_spec)->default_value("naca0012"),
      "built-in name (square, rectangle, lshape, annulus, naca0012), a .poly, or a .mesh (its boundary)")(
      "size", po::value(&ms.size), "isotropic size h(x, y), e.g. '0.01 + 0.1*abs(y)'")(
      "h1", po::value(&ms.h1), "anisotropic sizes: radius h1(x, y) along theta ...")(
      "h2", po::value(&ms.h2), "... radius h2(x, y) across it ...")(
      "theta", po::value(&ms.theta)->default_value("0"), "... and theta(x, y) in radians")(
      "background", po::value(&ms.background), "a background .mesh carrying the metric of --sol")(
      "sol", po::value(&ms.sol), "a .sol at the background vertices: type 1 (sizes) or 3 (m11 m12 m22)")(
      "sol-field", po::value(&ms.sol_field), "which solution of a .sol that holds several (1, 2, ...; default: the only metric in it)")(
      "hmin", po::value(&so.hmin)->default_value(so.hmin), "smallest radius")(
      "hmax", po::value(&so.hmax), "largest radius (default: none)")(
      "alpha", po::value(&so.alpha)->default_value(so.alpha), "Lipschitz coefficient (about hgrad - 1); 0: no smoothing")(
      "max-anisotropy", po::value(&so.max_anisotropy)->default_value(so.max_anisotropy), "largest r1/r2")(
      "lfs-divisor", po::value(&so.lfs_divisor)->default_value(so.lfs_divisor), "geometry metric lfs/k; 0: off")(
      "max-vertices", po::value(&so.max_vertices)->default_value(so.max_vertices), "refuse larger requests");
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(opts).run(), vm);
  if (vm.count("help")) {
    std::cout << opts << "\nExamples:\n"
              << "  bitemesh spacing                                   # lfs of the NACA 0012 far field\n"
              << "  bitemesh spacing --domain lshape --size '0.02 + 0.2*sqrt((x-1)^2+(y-1)^2)'\n"
              << "  bitemesh spacing --domain square --h1 0.1 --h2 '0.001 + 0.05*y'\n"
              << "  bitemesh spacing --domain bg.mesh --background bg.mesh --sol bg.sol\n";
    return kExitOk;
  }
  po::notify(vm);

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const Domain domain = load_domain(domain_spec);
  validate_domain(domain);
  const std::unique_ptr<MetricField> field = load_metric(ms, domain, domain_spec);
  const auto t1 = Clock::now();
  const ControlSpacing spacing(domain, field.get(), so);
  const auto t2 = Clock::now();
  const SpacingReport& r = spacing.report();
  auto ms_between = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::printf("domain      %s: %zu vertices, %zu segments, %zu holes (valid)\n", domain.source.c_str(),
              domain.vertices.size(), domain.segments.size(), domain.holes.size());
  std::printf("metric      %s\n", field ? field->describe().c_str() : "geometry only (lfs)");
  std::printf("background  %zu quadtree cells, %zu nodes, %zu triangles\n", r.cells, r.nodes, r.triangles);
  std::printf("smoothing   alpha %.3g: %zu nodes reduced in %d passes\n", so.alpha, r.smoothed_nodes, r.smoothing_passes);
  std::printf("budget      metric area %.6g, about %.0f vertices (%.0f triangles) in a unit mesh\n", r.metric_area,
              r.estimated_vertices, 2 * r.estimated_vertices);
  std::printf("time        read and validate %.1f ms, spacing %.1f ms\n", ms_between(t0, t1), ms_between(t1, t2));
  return kExitOk;
}

}  // namespace bitemesh::cli
