// SPDX-License-Identifier: BSD-3-Clause
// bitemesh quality: judge any mesh, from any tool, against a metric.
#include <cstdio>
#include <iostream>
#include <memory>

#include "bitemesh/core/io/atomic_file.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/inputs.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "bitemesh/core/io/mesh_formats.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "bitemesh/parallel/report.hpp"
#include "common.hpp"
#include "report.hpp"

namespace bitemesh::cli {

int run_quality(const std::vector<std::string>& args) {
  po::options_description opts(
      "bitemesh quality MESH [options]: judge any triangle mesh (.mesh or .msh, from any tool) against a\n"
      "metric, with the same report as bitemesh mesh");
  std::string mesh_path, report, domain_spec;
  MetricSource ms;
  opts.add_options()("help,h", "show this help")("mesh", po::value(&mesh_path), "the mesh to judge (positional)")(
      "metric,m", po::value(&ms.preset), "a preset (scaled to the mesh's bounding box)")(
      "domain", po::value(&domain_spec),
      "the domain whose box and walls the presets follow, as bitemesh mesh took them (a built-in name, "
      ".poly or .mesh; default: the mesh's own boundary)")(
      "size", po::value(&ms.size), "isotropic size h(x, y)")("h1", po::value(&ms.h1), "anisotropic radius h1(x, y) ...")(
      "h2", po::value(&ms.h2), "... h2(x, y) ...")("theta", po::value(&ms.theta), "... and direction theta(x, y)")(
      "sol", po::value(&ms.sol), "a .sol at the vertices of --background (default: MESH itself)")(
      "sol-field", po::value(&ms.sol_field), "which solution of a .sol that holds several (1, 2, ...; default: the only metric in it)")(
      "background", po::value(&ms.background), "the .mesh that --sol lives on")(
      "report", po::value(&report), "write the report as JSON");
  po::variables_map vm = parse_mmg_style(args, opts, "mesh");
  if (vm.count("help")) {
    std::cout << opts << "\nExamples:\n"
              << "  bitemesh quality other.msh --metric wall\n"
              << "  bitemesh quality naca.msh --metric wall --domain naca0012   # the walls bitemesh mesh had\n"
              << "  bitemesh quality adapted.mesh -sol adapted.sol --report q.json\n";
    return kExitOk;
  }
  po::notify(vm);
  if (mesh_path.empty()) throw po::error("give the mesh to judge");
  Mesh mesh = ends_with(mesh_path, ".msh") ? read_gmsh(mesh_path) : read_medit_mesh(mesh_path);
  if (mesh.t2v.empty()) throw InvalidInput("the mesh has no triangles", {mesh_path, 0, ""});
  // For the presets: the domain the mesh bounds, whose box scales them and whose walls (the
  // segments marked 2) the wall preset follows, as bitemesh mesh gave them the domain it meshed.
  // With --domain, the domain itself: the mesh's boundary is the resampled one, a little off the
  // input's walls, and the wall preset's first layer (0.002 across) sees that.
  Domain frame;
  if (domain_spec.empty()) {
    frame = domain_from_mesh_boundary(mesh);
    frame.source = mesh_path;
  } else {
    frame = load_domain(domain_spec);
  }
  if (ms.background.empty() && !ms.sol.empty()) ms.background = mesh_path;
  const std::unique_ptr<MetricField> metric = load_metric(ms, frame, mesh_path);
  if (!metric) throw InvalidInput("give the metric to judge against", {{}, 0, "options"});
  const QualityReport q = measure_quality(mesh.vertices, mesh.t2v, *metric);
  if (!report.empty()) write_file_atomically(report, [&](std::ostream& f) { f << parallel::quality_report_json(q) << "\n"; });
  std::printf("bitemesh quality: %s against %s\n%s", mesh_path.c_str(), metric->describe().c_str(), q.text().c_str());
  return kExitOk;
}

}  // namespace bitemesh::cli
