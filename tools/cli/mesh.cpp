// SPDX-License-Identifier: BSD-3-Clause
// bitemesh mesh: the main job. Parses the request, meshes it through the parallel pipeline (or,
// in bitemesh-mpi, the MPI driver), writes the outputs and prints the summary.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "bitemesh/core/io/atomic_file.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/transfer.hpp"
#include "bitemesh/core/inputs.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "bitemesh/core/io/mesh_formats.hpp"
#include "bitemesh/core/vertex_target.hpp"
#include "bitemesh/parallel/generate.hpp"
#include "bitemesh/parallel/report.hpp"
#ifdef BITEMESH_MPI_DRIVER
#include "bitemesh/parallel/mpi.hpp"
#endif
#include "common.hpp"
#include "report.hpp"

namespace bitemesh::cli {
namespace {

// What `bitemesh mesh` was asked, parsed.
struct MeshRequest {
  std::string domain_spec = "naca0012", report, hgrad = "1.3", rule = "layer", svg_window, gradation_space = "physical";
  double feature_deg = 45.0;
  MetricSource metric;
  std::vector<std::string> outputs, mmg_outputs;  // -o and mmg2d's -out (one variable each: two options
                                                   // storing into one vector kept only the last's)
  std::string mmg_in, mmg_met;  // mmg2d's -in and -met, checked against DOMAIN and --sol
  std::string lp;               // --lp: a number >= 1, or inf
  double target_vertices = 0.0;  // --target-vertices
  double mmg_hsiz = 0.0;        // mmg2d's -hsiz: a constant size
  int mmg_verbosity = 1;        // mmg2d's -v: 0 or less prints nothing but errors
  Options options;
  parallel::ParallelOptions parallel;
  bool quiet = false, keep_boundary = false;
  bool partitioned = false;  // --partitioned: bitemesh-mpi's processes each write their piece
  bool ignore_parameter_file = false;  // --ignore-parameter-file: mesh although IN.mmg2d is beside IN.mesh
  std::vector<int> required_markers;
  std::vector<double> window;  // of the .svg outputs; empty: all
  int mesh_version = 2;        // MeshVersionFormatted of the Medit outputs
  bool msh_binary = false;     // .msh outputs as MSH 4.1 binary
  std::string sol_out = "auto";
  std::vector<std::string> sol_outputs;  // the metric at the output's vertices (mmg2d's out.sol)
  std::vector<std::string> transfer_specs;                      // --transfer IN=OUT, as given
  std::vector<std::pair<std::string, std::string>> transfers;  // ... split
  MeshRequest() { parallel.threads = 0; }
};

// The options as the library's: mmg2d's gradation, the candidate rule, the corner angle and the
// picture's window, each checked. \throws InvalidInput naming the option.
void translate(const po::variables_map& vm, MeshRequest& q) {
  Options& o = q.options;
  if (vm.count("hmax") == 0) o.spacing.hmax = std::numeric_limits<double>::infinity();
  double g = -1.0;
  if (q.hgrad != "off") {
    std::size_t used = 0;
    try {
      g = std::stod(q.hgrad, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != q.hgrad.size())
      throw InvalidInput("'" + q.hgrad + "' is not a gradation: give a number >= 1, or off", {{}, 0, "--hgrad"});
  }
  o.spacing.alpha = alpha_of_hgrad(g, "--hgrad");
  o.spacing.gradation_space = gradation_space_of(q.gradation_space, "--gradation-space");
  o.bite.rule = candidate_rule_of(q.rule, "--rule");
  if (q.parallel.threads < 0) throw InvalidInput("the thread count must be >= 0 (0: all cores)", {{}, 0, "--threads"});
  if (q.parallel.partition.parts < 0 || q.parallel.partition.parts > 4096)
    throw InvalidInput("the part count must be in [0, 4096] (0: automatic)", {{}, 0, "--parts"});
  if (!(q.feature_deg >= 0.0 && q.feature_deg <= 180.0)) throw InvalidInput("give an angle in [0, 180] degrees", {{}, 0, "-ar"});
  o.prepare.curves.feature_angle = rad(q.feature_deg);
  if (q.keep_boundary) o.prepare.merge_collinear = o.prepare.resample_curves = false;
  if (vm.count("hausd") && !(o.prepare.curves.hausdorff > 0.0 && std::isfinite(o.prepare.curves.hausdorff)))
    throw InvalidInput("the Hausdorff tolerance must be a positive length", {{}, 0, "-hausd"});
  if (!q.svg_window.empty()) {
    q.window = parse_numbers(q.svg_window, "svg-window", "x0,x1,y0,y1");
    if (q.window.size() != 4 || !(q.window[0] < q.window[1]) || !(q.window[2] < q.window[3]))
      throw InvalidInput("give x0,x1,y0,y1 with x0 < x1 and y0 < y1", {{}, 0, "--svg-window"});
  }
  std::vector<std::string> inputs{q.domain_spec, q.metric.sol, q.metric.background};
  inputs.insert(inputs.end(), q.metric.hessian.begin(), q.metric.hessian.end());
  for (const std::string& spec : q.transfer_specs) inputs.push_back(spec.substr(0, spec.find('=')));  // --transfer's INs
  // The target count: the metric scaled until the mesh has it; a Hessian metric is Lp-normalised to
  // it first.
  if (q.partitioned) {
#ifndef BITEMESH_MPI_DRIVER
    throw InvalidInput("a partitioned run is the MPI driver's: run bitemesh-mpi under mpirun", {{}, 0, "--partitioned"});
#endif
  }
  if (vm.count("target-vertices")) {
    if (!(q.target_vertices >= 1.0 && std::isfinite(q.target_vertices)))
      throw InvalidInput("give a vertex count >= 1", {{}, 0, "--target-vertices"});
#ifdef BITEMESH_MPI_DRIVER
    // Only rank 0 holds the mesh, so the other ranks could not follow the scales the count asks
    // for, and the processes would part ways.
    throw InvalidInput("not supported by bitemesh-mpi (only rank 0 would know the count): run bitemesh mesh", {{}, 0, "--target-vertices"});
#endif
    if (!q.metric.hessian.empty()) {
      if (!vm["hessian-error"].defaulted())
        throw InvalidInput("the Hessian metric is normalised to --target-vertices: give it or --hessian-error, not both",
                           {{}, 0, "--hessian-error"});
      q.metric.hessian_vertices = q.target_vertices;
    }
  }
  if (!q.lp.empty()) {
    if (q.metric.hessian.empty() || q.target_vertices <= 0.0)
      throw InvalidInput("--lp normalises a Hessian metric to a vertex count: give --hessian and --target-vertices", {{}, 0, "--lp"});
    if (q.lp == "inf" || q.lp == "infinity") {
      q.metric.lp = std::numeric_limits<double>::infinity();
    } else {
      double p = 0.0;
      const auto [end, ec] = std::from_chars(q.lp.data(), q.lp.data() + q.lp.size(), p);
      if (ec != std::errc() || end != q.lp.data() + q.lp.size() || !(p >= 1.0) || !std::isfinite(p))
        throw InvalidInput("'" + q.lp + "' is not an exponent: give a number >= 1, or inf", {{}, 0, "--lp"});
      q.metric.lp = p;
    }
  }
  for (const std::string& out : q.outputs) check_output(out, inputs);
  if (q.mesh_version < 1 || q.mesh_version > 4)
    throw InvalidInput("MeshVersionFormatted is 1, 2 (.mesh and .meshb), 3 or 4 (.meshb)", {{}, 0, "--mesh-version"});
  for (const std::string& out : q.outputs)
    if (ends_with(out, ".mesh") && q.mesh_version > 2)
      throw InvalidInput("a text .mesh is MeshVersionFormatted 1 or 2, not " + std::to_string(q.mesh_version), {out, 0, "--mesh-version"});
  // mmg2d's out.sol: with a metric from a file, each Medit output gets the metric at its vertices
  // beside it (STEM.sol, or STEM.solb beside a .meshb).
  if (q.sol_out != "auto" && q.sol_out != "none")
    throw InvalidInput("'" + q.sol_out + "': give auto or none", {{}, 0, "--sol-out"});
  if (q.sol_out == "auto" && (!q.metric.sol.empty() || !q.metric.hessian.empty()))
    for (const std::string& out : q.outputs) {
      std::string sol;
      if (ends_with(out, ".mesh")) sol = out.substr(0, out.size() - 5) + ".sol";
      if (ends_with(out, ".meshb")) sol = out.substr(0, out.size() - 6) + ".solb";
      if (sol.empty()) continue;
      check_writable(sol, inputs);
      q.sol_outputs.push_back(sol);
    }
  // --transfer IN=OUT: solutions at the background's vertices, interpolated at the new mesh's.
  for (const std::string& spec : q.transfer_specs) {
    const std::size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      throw InvalidInput("'" + spec + "': give IN=OUT, a .sol (.solb) at the background's vertices and the file to write",
                         {{}, 0, "--transfer"});
    const std::string in = spec.substr(0, eq), out = spec.substr(eq + 1);
    for (const std::string& f : {in, out})
      if (!ends_with(f, ".sol") && !ends_with(f, ".solb"))
        throw InvalidInput("'" + f + "' is not a .sol or .solb", {{}, 0, "--transfer"});
    if (ends_with(out, ".sol") && q.mesh_version > 2)
      throw InvalidInput("a text .sol is MeshVersionFormatted 1 or 2, not " + std::to_string(q.mesh_version), {out, 0, "--mesh-version"});
    check_writable(out, inputs);
    for (const auto& [other_in, other_out] : q.transfers)
      if (other_out == out) throw InvalidInput("two transfers write the same file", {out, 0, "--transfer"});
    for (const std::string& mesh_out : q.outputs)
      if (mesh_out == out) throw InvalidInput("-o writes the mesh there", {out, 0, "--transfer"});
    for (const std::string& sol : q.sol_outputs)
      if (sol == out) throw InvalidInput("the metric at the new vertices is written there (--sol-out none frees it)", {out, 0, "--transfer"});
    q.transfers.emplace_back(in, out);
  }
  if (!q.transfers.empty() && q.metric.background.empty() && !is_mesh_path(q.domain_spec))
    throw InvalidInput("a transfer needs the mesh the solutions live on: give --background, or a mesh as DOMAIN", {{}, 0, "--transfer"});
  if (!q.report.empty()) {
    if (!ends_with(q.report, ".json")) throw InvalidInput("the report is JSON: name it .json", {q.report, 0, "--report"});
    check_output(q.report.substr(0, q.report.size() - 5) + ".svg", inputs);  // the same directory checks
  }
}

// mmg2d's options that bitemesh does not take, each with why and what to use instead (the mmg2d
// form otherwise reads as mmg2d does: -in, -sol/-met, -out, -hmin, -hmax, -hsiz, -hgrad, -hausd,
// -ar, -nr, -v). Refused before the parse, so that an option's argument is not taken for DOMAIN.
void refuse_unsupported_mmg_options(const std::vector<std::string>& args) {
  static const std::map<std::string, std::string> unsupported = {
      {"-noinsert", "bitemesh places every point by biting; it has no mode that keeps the input's points"},
      {"-noswap", "bitemesh places every point by biting; it has no mode that keeps the input's connectivity"},
      {"-nomove", "bitemesh places every point by biting; it has no mode that keeps the input's points"},
      {"-nosurf", "the boundary is followed as curves; --keep-boundary protects every input boundary vertex"},
      {"-optim", "bitemesh has no optimisation-only mode: give the metric (-sol) to mesh for"},
      {"-ls", "level-set discretisation is not supported"},
      {"-lssurf", "level-set discretisation is not supported"},
      {"-lag", "Lagrangian motion is not supported"},
      {"-nsd", "subdomains are all kept, each with its reference; selecting one is not supported"},
      {"-3dMedit", "Dimension 3 files whose z are all 0 are read as 2D without it; bitemesh writes Dimension 2"},
      {"-opnbdy", "open boundaries (edges inside the domain that are not interfaces) are not supported"},
      {"-rmc", "removing small connected components is not supported"},
      {"-nreg", "normal regularisation is not supported"},
      {"-xreg", "boundary vertex relocation is not supported"},
      {"-hgradreq", "one gradation applies everywhere (-hgrad)"},
      {"-m", "there is no memory option: --max-vertices bounds the size (exit 3 above it)"},
      {"-octree", "there is no octree option"},
      {"-A", "an anisotropic metric is read from a type-3 .sol; there is no separate switch"},
      {"-val", "the defaults are in bitemesh mesh --help"},
      {"-default", "there is no parameter file; the defaults are in bitemesh mesh --help"},
      {"-d", "there is no debug mode; --report writes everything measured as JSON"},
      {"-f", "mmg2d's parameter file (hmin, hmax and hausd per reference) is not supported: give -hmin, -hmax and "
             "-hausd, which apply everywhere"},
  };
  for (const std::string& a : args) {
    const auto it = unsupported.find(a);
    if (it != unsupported.end())
      throw InvalidInput("mmg2d's option " + a + " is not supported: " + it->second, {{}, 0, a});
  }
}

// Parses the command line into `q`; false when it asked for the help, which is printed.
bool parse(const std::vector<std::string>& args, MeshRequest& q) {
  refuse_unsupported_mmg_options(args);
  po::options_description opts(
      "bitemesh mesh [DOMAIN] [options]: an anisotropic mesh of DOMAIN for a metric, by ellipse biting\n\n"
      "DOMAIN is a built-in name (square, rectangle, lshape, annulus, naca0012; default naca0012), a\n"
      "Triangle .poly, or a Medit .mesh whose boundary is the domain. Options also take mmg2d's\n"
      "single-dash spelling (-sol, -out, -hmin, -hmax, -hgrad)");
  opts.add_options()("help,h", "show this help")(
      "domain", po::value(&q.domain_spec), "the domain (also the first positional argument)")(
      "metric,m", po::value(&q.metric.preset), "a preset: iso, aniso, rotated, layer, front, wall (see docs)")(
      "size", po::value(&q.metric.size), "isotropic size h(x, y), e.g. '0.01 + 0.1*abs(y)'")(
      "h1", po::value(&q.metric.h1), "anisotropic: radius h1(x, y) along theta ...")(
      "h2", po::value(&q.metric.h2), "... radius h2(x, y) across it ...")(
      "theta", po::value(&q.metric.theta), "... and the direction theta(x, y) of h1, radians")(
      "sol", po::value(&q.metric.sol), "a .sol at the background vertices: sizes (type 1) or tensors (type 3)")(
      "sol-field", po::value(&q.metric.sol_field), "which solution of a .sol that holds several (1, 2, ...; default: the only metric in it)")(
      "hessian", po::value(&q.metric.hessian)->composing(),
      "a .sol at the background vertices, a scalar or a vector (each component a field): mesh for its Hessian; "
      "repeatable, the metrics intersected")(
      "hessian-error", po::value(&q.metric.hessian_error)->default_value(q.metric.hessian_error), "target interpolation error")(
      "lp", po::value(&q.lp), "with --hessian and --target-vertices: normalise the Hessian metric in Lp (a number >= 1, or inf; default 2)")(
      "target-vertices", po::value(&q.target_vertices),
      "mesh with this many vertices (within 2 %): the metric is scaled, and the domain meshed again, until the count holds")(
      "background", po::value(&q.metric.background), "the .mesh that --sol or --hessian lives on (default: DOMAIN)")(
      "transfer", po::value(&q.transfer_specs)->composing(),
      "IN=OUT, repeatable: the solutions of IN (a .sol or .solb at the vertices of --background, or of DOMAIN), "
      "every field as it is, P1-interpolated at the new mesh's vertices and written to OUT")(
      "output,o", po::value(&q.outputs)->composing(), "output file, repeatable; format by extension: .mesh .msh .vtu .node .svg")(
      "out", po::value(&q.mmg_outputs)->composing(),
      "the same as -o (mmg2d); without -o or -out, a DOMAIN in.mesh (in.meshb) writes in.o.mesh (in.o.meshb) beside it, as mmg2d does")(
      "in", po::value(&q.mmg_in), "the same as DOMAIN (mmg2d)")(
      "met", po::value(&q.mmg_met), "the same as --sol (mmg2d)")(
      "hsiz", po::value(&q.mmg_hsiz), "a constant size, the same as --size H (mmg2d)")(
      "nr", "no angle detection: the same as -ar 180 (mmg2d)")(
      "v", po::value(&q.mmg_verbosity)->default_value(1), "verbosity (mmg2d): 0 or less prints nothing but errors")(
      "report", po::value(&q.report), "write the quality report and the timings as JSON")(
      "partitioned", po::bool_switch(&q.partitioned),
      "bitemesh-mpi: each process writes its piece, -o STEM.EXT as STEM.RANK.EXT, and rank 0 STEM.parts.json (bitemesh merge "
      "puts them together); no process gathers the mesh")(
      "threads", po::value(&q.parallel.threads)->default_value(q.parallel.threads), "threads, 0: all cores (the mesh does not depend on it)")(
      "parts", po::value(&q.parallel.partition.parts)->default_value(0),
      "subregions bitten concurrently; 0: from the size (one per ~20k vertices, none below 100k)")(
      "hmin", po::value(&q.options.spacing.hmin)->default_value(q.options.spacing.hmin), "smallest edge length")(
      "hmax", po::value(&q.options.spacing.hmax), "largest edge length (default: none)")(
      "hgrad", po::value(&q.hgrad)->default_value(q.hgrad), "gradation g >= 1 (alpha = g - 1); 'off' or -1: none")(
      "gradation-space", po::value(&q.gradation_space)->default_value(q.gradation_space),
      "physical: Def 4.19, every radius grows by alpha d; metric: every radius times 1 + alpha d_M, so that "
      "ellipses keep their shape (thin layers of a Hessian metric); mixed: each radius the larger of the two "
      "(SpacingOptions::gradation_space, docs/adaptation.md)")(
      "max-vertices", po::value(&q.options.spacing.max_vertices)->default_value(q.options.spacing.max_vertices), "refuse larger requests (exit 3)")(
      "pregrade", po::bool_switch(&q.options.spacing.pregrade),
      "with the gradation on, grade a background or Hessian metric on its own mesh before sampling it "
      "(SpacingOptions::pregrade: a much smaller spacing for the Hessian of a layer; docs/adaptation.md)")(
      "max-anisotropy", po::value(&q.options.spacing.max_anisotropy)->default_value(q.options.spacing.max_anisotropy), "largest r1/r2")(
      "c-b", po::value(&q.options.bite.c_b)->default_value(q.options.bite.c_b), "biting radius c_b (Section 5.2)")(
      "c-uniform", po::value(&q.options.bite.c_uniform)->default_value(q.options.bite.c_uniform),
      "biting radius where the metric is locally uniform (BiteOptions::c_uniform)")(
      "uniform-tolerance", po::value(&q.options.bite.uniform_tolerance)->default_value(q.options.bite.uniform_tolerance),
      "how uniform: the parents' radii within this fraction of the point's")(
      "rule", po::value(&q.rule)->default_value(q.rule), "candidate rule: layer or closest")(
      "collapse", po::value(&q.options.triangulation.collapse.min_length)->default_value(q.options.triangulation.collapse.min_length),
      "collapse the edges shorter than this after smoothing (CollapseOptions; 0: off)")(
      "rho", po::value(&q.options.triangulation.flips.rho)->default_value(q.options.triangulation.flips.rho), "rho of the rho-Delaunay flips (Def 4.21)")(
      "required-marker", po::value(&q.required_markers),
      "vertices with this boundary marker are kept as corners (repeatable; .poly's RequiredVertices)")(
      "keep-boundary", po::bool_switch(&q.keep_boundary),
      "protect every input boundary vertex (no collinear merging, no curve resampling)")(
      "ar", po::value(&q.feature_deg)->default_value(45.0), "corner angle in degrees: a sharper turn is a corner (mmg2d)")(
      "hausd", po::value(&q.options.prepare.curves.hausdorff),
      "largest distance between a boundary edge and the input polyline (default 1e-3 x diagonal)")(
      "svg-window", po::value(&q.svg_window), "draw only x0,x1,y0,y1 in .svg outputs (zoom on a layer)")(
      "mesh-version", po::value(&q.mesh_version)->default_value(q.mesh_version),
      "MeshVersionFormatted of .mesh (1: single-precision reals, 2) and .meshb (1 to 4) outputs")(
      "msh-binary", po::bool_switch(&q.msh_binary), ".msh outputs as MSH 4.1 with binary data (as gmsh -bin writes them)")(
      "sol-out", po::value(&q.sol_out)->default_value(q.sol_out),
      "auto: with a metric from a file (-sol, --hessian), each .mesh (.meshb) output gets the metric at its vertices "
      "beside it, STEM.sol (STEM.solb), as mmg2d writes it; none: not written")(
      "ignore-parameter-file", po::bool_switch(&q.ignore_parameter_file),
      "mesh although mmg2d's parameter file IN.mmg2d lies beside IN.mesh (it is not read: its per-reference sizes are not supported)")(
      "quiet,q", po::bool_switch(&q.quiet), "print nothing but errors");
  po::variables_map vm = parse_mmg_style(args, opts, "domain");
  if (vm.count("help")) {
    std::cout << opts << "\nExamples:\n"
              << "  bitemesh mesh naca0012 --metric wall -o naca.msh -o naca.svg\n"
              << "  bitemesh mesh lshape --h1 0.05 --h2 '0.002 + 0.1*abs(y-1)' -o l.vtu --report l.json\n"
              << "  bitemesh mesh domain.poly --size '0.01 + 0.2*sqrt(x^2+y^2)' -o out.mesh\n"
              << "  bitemesh mesh bg.mesh --hessian u.sol --hessian-error 0.001 -o adapted.mesh\n"
              << "  bitemesh mesh bg.mesh --hessian u.sol -o new.mesh --transfer u.sol=u_new.sol   # adapt, carry u over\n"
              << "  bitemesh mesh bg.mesh --hessian u.sol --hessian v.sol --target-vertices 5000 --lp 4 -o new.mesh\n"
              << "  bitemesh mesh in.mesh -sol in.sol -out out.mesh -hmin 0.001 -hmax 0.1 -hgrad 1.3   # as mmg2d\n";
    return false;
  }
  po::notify(vm);
  auto alias = [&](const char* mmg, std::string& value, std::string& target, const char* ours, bool ours_given) {
    if (value.empty()) return;
    if (ours_given && target != value)
      throw InvalidInput(std::string("-") + mmg + " '" + value + "' and " + ours + " '" + target + "' name two different files",
                         {{}, 0, std::string("-") + mmg});
    target = value;
  };
  alias("in", q.mmg_in, q.domain_spec, "DOMAIN", vm.count("domain") > 0);
  alias("met", q.mmg_met, q.metric.sol, "--sol", vm.count("sol") > 0);
  if (vm.count("hsiz")) {
    if (!(q.mmg_hsiz > 0.0 && std::isfinite(q.mmg_hsiz))) throw InvalidInput("the size must be a positive length", {{}, 0, "-hsiz"});
    if (vm.count("size")) throw InvalidInput("give -hsiz or --size, not both", {{}, 0, "-hsiz"});
    char buf[32];
    q.metric.size.assign(buf, std::to_chars(buf, buf + sizeof buf, q.mmg_hsiz).ptr);  // shortest round trip
  }
  if (vm.count("nr")) {
    if (!vm["ar"].defaulted()) throw InvalidInput("give -nr or -ar, not both", {{}, 0, "-nr"});
    q.feature_deg = 180.0;
  }
  if (q.mmg_verbosity <= 0) q.quiet = true;
  q.outputs.insert(q.outputs.end(), q.mmg_outputs.begin(), q.mmg_outputs.end());
  // mmg2d's default output: in.mesh -> in.o.mesh beside it.
  if (q.outputs.empty() && ends_with(q.domain_spec, ".mesh"))
    q.outputs.push_back(q.domain_spec.substr(0, q.domain_spec.size() - 5) + ".o.mesh");
  if (q.outputs.empty() && ends_with(q.domain_spec, ".meshb"))
    q.outputs.push_back(q.domain_spec.substr(0, q.domain_spec.size() - 6) + ".o.meshb");
  // mmg2d reads IN.mmg2d beside IN.mesh (per-reference hmin, hmax, hausd): a mesh made without it
  // would silently differ from what that file asks for, so its presence is an error unless waived.
  for (const char* ext : {".mesh", ".meshb"})
    if (ends_with(q.domain_spec, ext) && !q.ignore_parameter_file) {
      const std::string param = q.domain_spec.substr(0, q.domain_spec.size() - std::string(ext).size()) + ".mmg2d";
      if (std::ifstream(param))
        throw InvalidInput("mmg2d's parameter file lies beside the input; its per-reference hmin, hmax and hausd are not "
                           "supported and would be ignored (give -hmin, -hmax and -hausd instead, or --ignore-parameter-file)",
                           {param, 0, ""});
    }
  translate(vm, q);
  return true;
}

// Every output of a run: the mesh in each -o format, the metric it was made for at its vertices
// (mmg2d's out.sol), each --transfer's field at its vertices; named by `name` (the piece's names
// in a partitioned run). The solutions' values are consumed.
template <class Name>
void write_outputs(const MeshRequest& q, const Mesh& mesh, const CellFields& fields, const MetricField* made_for,
                   const Mesh& transfer_mesh, std::vector<SolValues>& transfer_values, Name&& name) {
  WriteOptions wo;
  wo.svg_window = q.window;
  wo.medit_version = q.mesh_version;
  wo.msh_binary = q.msh_binary;
  for (const std::string& out : q.outputs) write_mesh(mesh, name(out), fields, wo);
  if (!q.sol_outputs.empty()) {  // the metric the user gave, at the new vertices
    std::vector<Metric> at_vertices(mesh.vertices.size());
    if (made_for) made_for->at_many(mesh.vertices, at_vertices);
    for (const std::string& sol : q.sol_outputs) {
      if (ends_with(sol, ".solb")) write_solb(at_vertices, name(sol), q.mesh_version);
      else write_medit_sol(at_vertices, name(sol), true, q.mesh_version);
    }
  }
  for (std::size_t k = 0; k < q.transfers.size(); ++k) {
    SolValues& sol = transfer_values[k];
    sol.values = transfer_p1(transfer_mesh, sol.values, sol.width(), mesh.vertices);
    sol.vertices = mesh.vertices.size();
    write_medit_sol_values(sol, name(q.transfers[k].second), true, q.mesh_version);
  }
}

// The warnings of a run whose mesh is valid but not all that was asked (to stderr).
void warn_of(const MeshRequest& q, const Result& r, std::uint64_t triangles) {
  if (!r.spacing.smoothing_converged)  // the mesh is valid, but the gradation asked for does not hold everywhere
    std::fprintf(stderr,
                 "bitemesh mesh: warning: the spacing's gradation smoothing stopped at its bound (%d passes) before "
                 "it converged; the metric varies faster than --hgrad allows in places\n",
                 r.spacing.smoothing_passes);
  // Biting's packing holds for an alpha-Lipschitz spacing with alpha c_b <= 0.5 (Theorem 5.1). With
  // the gradation off, a metric that varies faster lets one ellipse cover what finer ones needed
  // (the Hessian of a layer: 7 vertices where the spacing asked for 1328 triangles), and the mesh
  // comes out far coarser than its own spacing: say so rather than leave it silent.
  if (q.options.spacing.alpha <= 0.0 && r.spacing_quality.ideal_triangles > 20.0 &&
      static_cast<double>(triangles) < 0.5 * r.spacing_quality.ideal_triangles)
    std::fprintf(stderr,
                 "bitemesh mesh: warning: %llu triangles where the control spacing asks for about %.0f: with the gradation "
                 "off, the metric varies faster than biting can follow (Theorem 5.1 needs alpha c_b <= 0.5); give -hgrad, "
                 "e.g. 1.3\n",
                 static_cast<unsigned long long>(triangles), r.spacing_quality.ideal_triangles);
  if (!r.curves.refused.empty())
    std::fprintf(stderr,
                 "bitemesh mesh: warning: the boundary is meshed as given, every input vertex kept: its resampled "
                 "curves made an invalid domain (%s)\n",
                 r.curves.refused.c_str());
}

#ifdef BITEMESH_MPI_DRIVER
// STEM.EXT as STEM.RANK.EXT (a name without an extension gets .RANK).
std::string stem_of(const std::string& out) {
  const std::filesystem::path p(out);
  return (p.parent_path() / p.stem()).string();
}
std::string piece_path(const std::string& out, int rank) {
  return stem_of(out) + "." + std::to_string(rank) + std::filesystem::path(out).extension().string();
}
std::string base_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

// ParaView's index of the pieces of one .vtu output (the arrays write_vtu writes, with `fields`).
void write_pvtu(const std::string& path, const std::vector<std::string>& pieces, const CellFields& fields) {
  write_file_atomically(path, [&](std::ostream& f) {
    f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<PUnstructuredGrid GhostLevel=\"0\">\n<PPoints>\n<PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n"
      << "</PPoints>\n<PCellData>\n<PDataArray type=\"Int32\" Name=\"ref\"/>\n";
    for (const auto& [name, values] : fields) f << "<PDataArray type=\"Float64\" Name=\"" << name << "\"/>\n";
    f << "</PCellData>\n";
    for (const std::string& piece : pieces) f << "<Piece Source=\"" << piece << "\"/>\n";
    f << "</PUnstructuredGrid>\n</VTKFile>\n";
  });
}

// bitemesh-mpi --partitioned: every process writes its piece; rank 0 the manifests, the .pvtu
// indexes and the summary. A failure to write anywhere fails every process with the worst code.
int run_partitioned(const MeshRequest& q, const Domain& domain, const MetricField* metric, ProgressBar& bar,
                    const Mesh& transfer_mesh, std::vector<SolValues>& transfer_values) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  parallel::ParallelReport pr;
  const parallel::PartitionedResult run =
      parallel::generate_partitioned_mpi(MPI_COMM_WORLD, domain, metric, q.options, q.parallel, &pr);
  bar.finish();
  const auto written_from = std::chrono::steady_clock::now();
  const parallel::MeshSizes sizes{run.vertices, run.triangles, run.edges};
  int code = 0;
  try {
    // Every process read the solutions to transfer.
    CellFields fields;
    if (q.options.measure) {
      fields["quality"] = run.result.quality.quality;
      fields["nonconformity"] = run.result.quality.nonconformity;
    }
    write_outputs(q, run.piece.mesh, fields, metric, transfer_mesh, transfer_values,
                  [&](const std::string& out) { return piece_path(out, rank); });
    if (rank == 0) {
      std::map<std::string, std::vector<std::string>> by_stem;  // one manifest per stem, its outputs in order
      for (const std::string& out : q.outputs) by_stem[stem_of(out)].push_back(out);
      if (!q.report.empty())
        write_file_atomically(q.report, [&](std::ostream& f) {
          f << parallel::mesh_report_json(domain.source, metric ? metric->describe() : "geometry only (lfs)", run.result, pr,
                                          nullptr, 2, &sizes)
            << "\n";
        });
      for (const auto& [stem, outs] : by_stem) {
        std::vector<std::vector<std::string>> files(static_cast<std::size_t>(size));
        for (int r = 0; r < size; ++r)
          for (const std::string& out : outs) files[static_cast<std::size_t>(r)].push_back(base_name(piece_path(out, r)));
        write_file_atomically(stem + ".parts.json", [&](std::ostream& f) { f << parallel::parts_manifest_json(run, files) << "\n"; });
        for (const std::string& out : outs) {
          if (!ends_with(out, ".vtu")) continue;
          std::vector<std::string> pieces;
          for (int r = 0; r < size; ++r) pieces.push_back(base_name(piece_path(out, r)));
          write_pvtu(stem + ".pvtu", pieces, fields);
        }
      }
    }
  } catch (...) {
    const Failure f = classify(std::current_exception());
    std::fprintf(stderr, "bitemesh mesh: process %d: %s\n", rank, user_message(f).c_str());
    code = exit_code(f.kind);
  }
  const double writing = std::chrono::duration<double>(std::chrono::steady_clock::now() - written_from).count();
  int worst = 0;
  MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (worst != 0 || rank != 0 || q.quiet) return worst;
  std::uint64_t smallest = run.triangles, largest = 0;
  for (const parallel::PieceSummary& p : run.pieces) {
    smallest = std::min(smallest, p.triangles);
    largest = std::max(largest, p.triangles);
  }
  const Result& r = run.result;
  warn_of(q, r, run.triangles);
  const std::string metric_name = metric ? metric->describe() : "geometry only (lfs)";
  print_mesh_summary(domain, metric_name, r, pr, q.options.spacing.alpha, sizes);
  std::printf("  pieces     %d (%llu to %llu triangles), each pair of subregions stitched by the process of its lower one; "
              "times are rank 0's, writing %.3f s\n",
              size, static_cast<unsigned long long>(smallest), static_cast<unsigned long long>(largest), writing);
  for (const std::string& out : q.outputs) std::printf("  wrote      %s (one per process)\n", piece_path(out, 0).c_str());
  for (const std::string& sol : q.sol_outputs)
    std::printf("  wrote      %s (one per process: the input metric at its vertices)\n", piece_path(sol, 0).c_str());
  for (const auto& [in, out] : q.transfers)
    std::printf("  wrote      %s (one per process: %s at its vertices)\n", piece_path(out, 0).c_str(), in.c_str());
  std::set<std::string> stems;
  for (const std::string& out : q.outputs) stems.insert(stem_of(out));
  for (const std::string& stem : stems) std::printf("  wrote      %s.parts.json\n", stem.c_str());
  if (!q.report.empty()) std::printf("  wrote      %s\n", q.report.c_str());
  return kExitOk;
}
#endif

}  // namespace

int run_mesh(const std::vector<std::string>& args) {
  MeshRequest q;
  if (!parse(args, q)) return kExitOk;
  Mesh domain_mesh;  // the mmg2d form's input mesh, read once for the domain and the background
  Domain domain = load_domain(q.domain_spec, &domain_mesh);
  for (const int m : q.required_markers) require_vertices_with_marker(domain, m);
  // The mesh the transfers' solutions live on, and their values, read before meshing: a bad file
  // fails before the long part.
  Mesh transfer_mesh;
  std::vector<SolValues> transfer_values;
  if (!q.transfers.empty()) {
    transfer_mesh = !q.metric.background.empty() && q.metric.background != q.domain_spec ? read_mesh_path(q.metric.background)
                                                                                          : domain_mesh;
    for (const auto& [in, out] : q.transfers)
      transfer_values.push_back(read_medit_sol_values(in, transfer_mesh.vertices.size(), {SolSelect::Want::kAll, 0}));
  }
  const std::unique_ptr<MetricField> metric = load_metric(q.metric, domain, q.domain_spec, &domain_mesh);
  domain_mesh = Mesh{};
  if (q.target_vertices > 0.0 && !metric)
    throw InvalidInput("a target vertex count scales a metric: give one (--size, --sol, --hessian, ...)", {{}, 0, "--target-vertices"});
  // bitemesh-mpi: every process meshes its share; rank 0 gets the mesh, reports and writes.
#ifdef BITEMESH_MPI_DRIVER
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const bool root = rank == 0;
#else
  const bool root = true;
#endif
  ProgressBar bar(!q.quiet && root);
  q.options.progress = [&](std::string_view stage, double f) { bar.update(stage, f); };
#ifdef BITEMESH_MPI_DRIVER
  if (q.partitioned) return run_partitioned(q, domain, metric.get(), bar, transfer_mesh, transfer_values);
#endif
  parallel::ParallelReport pr;
  auto mesh_for = [&](const MetricField* m) {
#ifdef BITEMESH_MPI_DRIVER
    return parallel::generate_mpi(MPI_COMM_WORLD, domain, m, q.options, q.parallel, &pr);
#else
    return parallel::generate(domain, m, q.options, q.parallel, &pr);
#endif
  };
  VertexTargetReport target;
  const Result r = q.target_vertices > 0.0
                       ? generate_to_vertex_count(*metric, {q.target_vertices}, [&](const MetricField& m) { return mesh_for(&m); }, &target)
                       : mesh_for(metric.get());
  // The metric the mesh was made for: the one given, scaled where a target count asked for it.
  std::optional<ScaledField> scaled;
  if (metric && target.scale != 1.0) scaled.emplace(*metric, target.scale);
  const MetricField* made_for = scaled ? &*scaled : metric.get();
  bar.finish();
  if (!root) return kExitOk;

  warn_of(q, r, r.mesh.t2v.size());
  CellFields fields;
  fields["quality"] = r.quality.quality;
  fields["nonconformity"] = r.quality.nonconformity;
  write_outputs(q, r.mesh, fields, made_for, transfer_mesh, transfer_values, [](const std::string& out) { return out; });
  const std::string metric_name = made_for ? made_for->describe() : "geometry only (lfs)";
  if (!q.report.empty())
    write_file_atomically(q.report, [&](std::ostream& f) {
      const parallel::TargetSummary asked{q.target_vertices, target};
      f << parallel::mesh_report_json(domain.source, metric_name, r, pr, q.target_vertices > 0.0 ? &asked : nullptr) << "\n";
    });
  if (q.target_vertices > 0.0 && !target.reached)
    std::fprintf(stderr,
                 "bitemesh mesh: warning: %.0f vertices were asked for; the closest of %d meshes has %zu (hmin, hmax or the "
                 "domain's features bound the count)\n",
                 q.target_vertices, target.meshes, target.vertices);
  if (q.quiet) return kExitOk;
  print_mesh_summary(domain, metric_name, r, pr, q.options.spacing.alpha, parallel::MeshSizes::of(r.mesh));
  if (q.target_vertices > 0.0)
    std::printf("  target     %.0f vertices: %zu (%+.1f %%) after %d mesh%s, the metric scaled by %.4g\n", q.target_vertices,
                target.vertices, 100.0 * (static_cast<double>(target.vertices) / q.target_vertices - 1.0), target.meshes,
                target.meshes == 1 ? "" : "es", target.scale);
  for (const std::string& out : q.outputs) std::printf("  wrote      %s\n", out.c_str());
  for (const std::string& sol : q.sol_outputs) std::printf("  wrote      %s (the input metric at its vertices)\n", sol.c_str());
  for (const auto& [in, out] : q.transfers) std::printf("  wrote      %s (%s at its vertices)\n", out.c_str(), in.c_str());
  if (!q.report.empty()) std::printf("  wrote      %s\n", q.report.c_str());
  return kExitOk;
}

}  // namespace bitemesh::cli
