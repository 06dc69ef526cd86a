// The bitemesh command line: `bitemesh mesh` runs the pipeline (control spacing, biting,
// triangulation, quality); `spacing`, `quality`, `demo` and `info` expose its parts.
//
// Exit codes: 0 ok; 1 bad usage; 2 bad input (the message names the file, line or entity); 3 the
// size budget refused the request; 4 internal error.

#include <Eigen/Core>
#include <boost/program_options.hpp>
#include <boost/version.hpp>

#include <chrono>
#include <cmath>
#include <memory>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "bitemesh/core/background_field.hpp"
#include "bitemesh/core/control_spacing.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/medit_io.hpp"
#include "bitemesh/core/metric.hpp"
#include "bitemesh/core/metric_distance.hpp"
#include "bitemesh/core/metric_field.hpp"
#include "bitemesh/core/poly_io.hpp"
#include "bitemesh/core/atomic_file.hpp"
#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/hessian_field.hpp"
#include "bitemesh/core/mesh_formats.hpp"
#include "bitemesh/core/metric_presets.hpp"
#include "bitemesh/parallel/generate.hpp"
#ifdef BITEMESH_MPI_DRIVER
#include "bitemesh/parallel/mpi.hpp"
#endif

#include <csignal>
#include <signal.h>
#include <unistd.h>
#include <sys/stat.h>
#include <fstream>
#include <limits>

namespace po = boost::program_options;
using namespace bitemesh;

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 1;     // the command line itself is wrong

double deg(double rad) { return rad * 180.0 / M_PI; }
double rad(double deg) { return deg * M_PI / 180.0; }

/// Parses a comma-separated list of finite numbers given to --option; `expected` names the form.
std::vector<double> parse_numbers(const std::string& text, const std::string& option, const std::string& expected) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(x))
      throw InvalidInput("'" + item + "' is not a number; expected " + expected, {{}, 0, "--" + option});
    v.push_back(x);
  }
  return v;
}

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

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// A domain from a built-in name, a .poly file or the boundary of a .mesh file.
Domain load_domain(const std::string& spec) {
  if (ends_with(spec, ".poly")) return read_poly(spec);
  if (ends_with(spec, ".mesh")) return domain_from_mesh_boundary(read_medit_mesh(spec));
  return builtin_domain(spec);
}

int run_spacing(const std::vector<std::string>& args) {
  po::options_description opts(
      "bitemesh spacing: read and validate a domain and a metric, build the control spacing\n"
      "(numerical metric n lfs, clamped, smoothed by Def 4.19) and print its report");
  std::string domain_spec, size_expr, h1, h2, theta, background, sol;
  SpacingOptions so;
  opts.add_options()("help,h", "show this help")(
      "domain", po::value(&domain_spec)->default_value("naca0012"),
      "built-in name (square, rectangle, lshape, annulus, naca0012), a .poly, or a .mesh (its boundary)")(
      "size", po::value(&size_expr), "isotropic size h(x, y), e.g. '0.01 + 0.1*abs(y)'")(
      "h1", po::value(&h1), "anisotropic sizes: radius h1(x, y) along theta ...")(
      "h2", po::value(&h2), "... radius h2(x, y) across it ...")(
      "theta", po::value(&theta)->default_value("0"), "... and theta(x, y) in radians")(
      "background", po::value(&background), "a background .mesh carrying the metric of --sol")(
      "sol", po::value(&sol), "a .sol at the background vertices: type 1 (sizes) or 3 (m11 m12 m22)")(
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
  if (vm.count("h1") != vm.count("h2")) throw InvalidInput("--h1 and --h2 go together", {{}, 0, "options"});
  if (vm.count("background") != vm.count("sol")) throw InvalidInput("--background and --sol go together", {{}, 0, "options"});
  if (int(vm.count("size")) + int(vm.count("h1")) + int(vm.count("sol")) > 1)
    throw InvalidInput("give one metric: --size, --h1/--h2/--theta, or --background/--sol", {{}, 0, "options"});

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const Domain domain = load_domain(domain_spec);
  validate_domain(domain);
  std::unique_ptr<MetricField> field;
  if (vm.count("size")) field = std::make_unique<ExpressionField>(ExpressionField::isotropic(size_expr));
  if (vm.count("h1")) field = std::make_unique<ExpressionField>(ExpressionField::Form::kSizes, h1, h2, theta);
  if (vm.count("sol")) {
    Mesh bg = read_medit_mesh(background);
    std::vector<Metric> metrics = read_medit_sol(sol, bg.vertices.size());
    field = std::make_unique<BackgroundMeshField>(std::move(bg), std::move(metrics));
  }
  const auto t1 = Clock::now();
  const ControlSpacing spacing(domain, field.get(), so);
  const auto t2 = Clock::now();
  const SpacingReport& r = spacing.report();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::printf("domain      %s: %zu vertices, %zu segments, %zu holes (valid)\n", domain.source.c_str(),
              domain.vertices.size(), domain.segments.size(), domain.holes.size());
  std::printf("metric      %s\n", field ? field->describe().c_str() : "geometry only (lfs)");
  std::printf("background  %zu quadtree cells, %zu nodes, %zu triangles\n", r.cells, r.nodes, r.triangles);
  std::printf("smoothing   alpha %.3g: %zu nodes reduced in %d passes\n", so.alpha, r.smoothed_nodes, r.smoothing_passes);
  std::printf("budget      metric area %.6g, about %.0f vertices (%.0f triangles) in a unit mesh\n", r.metric_area,
              r.estimated_vertices, 2 * r.estimated_vertices);
  std::printf("time        read and validate %.1f ms, spacing %.1f ms\n", ms(t0, t1), ms(t1, t2));
  return kExitOk;
}

/// Fails early, before any meshing, if `path` cannot be an output: an unknown extension, a
/// directory, a missing or unwritable parent directory, or one of the input files.
void check_output(const std::string& path, const std::vector<std::string>& inputs) {
  static const char* kExtensions[] = {".mesh", ".msh", ".vtu", ".node", ".svg"};
  bool known = false;
  for (const char* e : kExtensions) known = known || ends_with(path, e);
  if (!known) throw InvalidInput("unknown output format (use .mesh, .msh, .vtu, .node or .svg)", {path, 0, "output"});
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw InvalidInput("is a directory", {path, 0, "output"});
  for (const std::string& in : inputs) {
    struct stat si {};
    if (!in.empty() && stat(in.c_str(), &si) == 0 && stat(path.c_str(), &st) == 0 && si.st_ino == st.st_ino &&
        si.st_dev == st.st_dev)
      throw InvalidInput("is also an input file: bitemesh never overwrites its input", {path, 0, "output"});
  }
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (access(dir.c_str(), W_OK) != 0) throw InvalidInput("the directory '" + dir + "' does not exist or is not writable", {path, 0, "output"});
}

/// Where the metric comes from, as parsed from the command line.
struct MetricChoice {
  std::string preset, size, h1, h2, theta = "0", background, sol, hessian;
  double hessian_error = 0.01;
};

std::unique_ptr<MetricField> load_metric(const MetricChoice& c, const Domain& domain, const std::string& domain_spec) {
  const int given = int(!c.preset.empty()) + int(!c.size.empty()) + int(!c.h1.empty()) + int(!c.sol.empty()) +
                    int(!c.hessian.empty());
  if (given > 1)
    throw InvalidInput("give one metric: --metric, --size, --h1/--h2/--theta, --sol or --hessian", {{}, 0, "options"});
  if (c.h1.empty() != c.h2.empty()) throw InvalidInput("--h1 and --h2 go together", {{}, 0, "options"});
  if (!c.preset.empty()) return builtin_metric(c.preset, domain);
  if (!c.size.empty()) return std::make_unique<ExpressionField>(ExpressionField::isotropic(c.size));
  if (!c.h1.empty()) return std::make_unique<ExpressionField>(ExpressionField::Form::kSizes, c.h1, c.h2, c.theta);
  if (!c.sol.empty() || !c.hessian.empty()) {
    const std::string bg_path = !c.background.empty() ? c.background : (ends_with(domain_spec, ".mesh") ? domain_spec : "");
    if (bg_path.empty())
      throw InvalidInput("a .sol needs the mesh it lives on: give --background, or a .mesh domain", {{}, 0, "options"});
    Mesh bg = read_medit_mesh(bg_path);
    if (!c.sol.empty()) {
      std::vector<Metric> metrics = read_medit_sol(c.sol, bg.vertices.size());
      return std::make_unique<BackgroundMeshField>(std::move(bg), std::move(metrics));
    }
    const SolValues u = read_medit_sol_values(c.hessian, bg.vertices.size());
    if (u.type != 1) throw InvalidInput("the Hessian needs a scalar .sol (type 1)", {c.hessian, 0, "solution"});
    HessianOptions ho;
    ho.error = c.hessian_error;
    return std::make_unique<HessianField>(std::move(bg), u.values, ho);
  }
  return nullptr;  // geometry only
}

/// A progress bar on stderr, shown only on a terminal and only once a run has taken a second.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()) {}
  ~ProgressBar() { finish(); }
  void update(std::string_view stage, double fraction) {
    if (!enabled_) return;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (t < 1.0) return;
    const int pct = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0 + 0.5);
    const int bar = pct / 5;
    std::fprintf(stderr, "\r  %-13.*s [%.*s%*s] %3d%%", static_cast<int>(stage.size()), stage.data(), bar,
                 "####################", 20 - bar, "", pct);
    std::fflush(stderr);
    shown_ = true;
  }
  void finish() {
    if (shown_) std::fprintf(stderr, "\r%60s\r", "");
    shown_ = false;
  }

 private:
  bool enabled_, shown_ = false;
  std::chrono::steady_clock::time_point start_;
};

std::string report_json(const std::string& domain, const std::string& metric, const Result& r,
                        const parallel::ParallelReport& pr) {
  char buf[1024];
  std::string out = "{\n  \"bitemesh\": \"" BITEMESH_VERSION "\",\n";
  auto quoted = [](const std::string& s) {
    std::string q = "\"";
    for (const char ch : s) {
      if (ch == '"' || ch == '\\') q += '\\';
      q += ch;
    }
    return q + "\"";
  };
  out += "  \"domain\": " + quoted(domain) + ",\n  \"metric\": " + quoted(metric) + ",\n";
  const Timings& t = r.timings;
  std::snprintf(buf, sizeof buf,
                "  \"threads\": %d,\n  \"processes\": %d,\n  \"vertices\": %zu,\n  \"triangles\": %zu,\n  \"boundary_edges\": %zu,\n"
                "  \"gap_points\": %zu,\n  \"estimated_vertices\": %.1f,\n"
                "  \"timings\": {\"boundary\": %.6f, \"spacing\": %.6f, \"biting\": %.6f, \"triangulation\": %.6f, \"flips\": %.6f, "
                "\"gaps\": %.6f, \"smoothing\": %.6f, \"quality\": %.6f, \"total\": %.6f, "
                "\"decompose\": %.6f, \"seams\": %.6f, \"parts\": %.6f, \"stitch\": %.6f},\n"
                "  \"biting\": {\"vertices\": %zu, \"segment_points\": %zu, \"interior\": %zu, \"rejected_boundary\": %zu, "
                "\"candidates\": %zu, \"stale\": %zu, \"tree_queries\": %zu, \"intersections\": %zu},\n"
                "  \"flips\": {\"flips\": %zu, \"passes\": %d, \"converged\": %s, \"rho_delaunay_edges\": %zu, \"interior_edges\": %zu},\n",
                pr.threads, pr.processes, r.mesh.vertices.size(), r.mesh.t2v.size(), r.mesh.e2v.size(), r.gap_points,
                r.spacing.estimated_vertices, t.boundary, t.spacing, t.biting, t.triangulation, t.flips, t.gaps, t.smoothing, t.quality, t.total,
                t.decompose, t.seams, t.parts, t.stitch,
                r.biting.vertices, r.biting.segment_points, r.biting.interior, r.biting.rejected_boundary,
                r.biting.candidates, r.biting.stale, r.biting.tree_queries, r.biting.intersections, r.flips.flips,
                r.flips.passes, r.flips.converged ? "true" : "false", r.flips.rho_delaunay_edges, r.flips.interior_edges);
  out += buf;
  const CurveReport& cr = r.curves;
  std::snprintf(buf, sizeof buf,
                "  \"boundary\": {\"merged_vertices\": %zu, \"resampled\": %s, \"corners\": %zu, \"curves\": %zu, "
                "\"kept_curves\": %zu, \"vertices_in\": %zu, \"vertices_out\": %zu, \"hausdorff_tolerance\": %.6g, "
                "\"max_distance\": %.6g, \"area_change\": %.6g, \"hausdorff_splits\": %zu},\n",
                r.merged_vertices, cr.applied ? "true" : "false", cr.corners, cr.curves, cr.kept_curves, cr.input_vertices,
                cr.output_vertices, cr.hausdorff, cr.max_distance, cr.area_change, cr.hausdorff_splits);
  out += buf;
  std::snprintf(buf, sizeof buf,
                "  \"parallel\": {\"parts\": %d, \"seam_segments\": %zu, \"seam_points\": %zu, \"seam_edges\": %zu, "
                "\"stitch_flips\": %zu, \"stitch_moves\": %zu, \"nudged_cuts\": %zu, \"frozen\": %zu, \"dropped\": %zu, "
                "\"per_part\": [",
                pr.parts, pr.seam_segments, pr.seam_points, pr.seam_edges, pr.stitch_flips, pr.stitch_moves, pr.nudged_cuts,
                pr.frozen, pr.dropped);
  out += buf;
  for (std::size_t p = 0; p < pr.part.size(); ++p) {
    const parallel::PartReport& q = pr.part[p];
    std::snprintf(buf, sizeof buf,
                  "%s\n    {\"estimated_vertices\": %.1f, \"coherence\": %.4f, \"boundary_points\": %zu, \"vertices\": %zu, "
                  "\"triangles\": %zu, \"seconds\": %.6f}",
                  p ? "," : "", q.estimated_vertices, q.coherence, q.boundary_points, q.points, q.triangles, q.seconds);
    out += buf;
  }
  out += "]},\n";
  out += "  \"quality\": " + r.quality.json() + "\n}\n";
  return out;
}

/// Parses the options of a subcommand that also takes mmg2d's single-dash spellings (-sol, -out,
/// -hmin): long options may be given with one dash, and abbreviations are not guessed (so that -o
/// stays -o). `positional` names the option that a bare first argument fills.
po::variables_map parse_mmg_style(const std::vector<std::string>& args, const po::options_description& opts,
                                  const char* positional) {
  po::positional_options_description pos;
  pos.add(positional, 1);
  po::variables_map vm;
  const int style = (po::command_line_style::default_style & ~po::command_line_style::allow_guessing) |
                    po::command_line_style::allow_long_disguise;
  po::store(po::command_line_parser(args).options(opts).positional(pos).style(style).run(), vm);
  return vm;
}

int run_mesh(const std::vector<std::string>& args) {
  po::options_description opts(
      "bitemesh mesh [DOMAIN] [options]: an anisotropic mesh of DOMAIN for a metric, by ellipse biting\n\n"
      "DOMAIN is a built-in name (square, rectangle, lshape, annulus, naca0012; default naca0012), a\n"
      "Triangle .poly, or a Medit .mesh whose boundary is the domain. Options also take mmg2d's\n"
      "single-dash spelling (-sol, -out, -hmin, -hmax, -hgrad)");
  std::string domain_spec = "naca0012", report, hgrad = "1.3", rule = "layer", svg_window;
  double feature_deg = 45.0;
  MetricChoice mc;
  std::vector<std::string> outputs;
  Options o;
  parallel::ParallelOptions par;
  par.threads = 0;
  bool quiet = false, keep_boundary = false;
  std::vector<int> required_markers;
  opts.add_options()("help,h", "show this help")(
      "domain", po::value(&domain_spec), "the domain (also the first positional argument)")(
      "metric,m", po::value(&mc.preset), "a preset: iso, aniso, rotated, layer, front, wall (see docs)")(
      "size", po::value(&mc.size), "isotropic size h(x, y), e.g. '0.01 + 0.1*abs(y)'")(
      "h1", po::value(&mc.h1), "anisotropic: radius h1(x, y) along theta ...")(
      "h2", po::value(&mc.h2), "... radius h2(x, y) across it ...")(
      "theta", po::value(&mc.theta), "... and the direction theta(x, y) of h1, radians")(
      "sol", po::value(&mc.sol), "a .sol at the background vertices: sizes (type 1) or tensors (type 3)")(
      "hessian", po::value(&mc.hessian), "a scalar .sol at the background vertices: mesh for its Hessian")(
      "hessian-error", po::value(&mc.hessian_error)->default_value(mc.hessian_error), "target interpolation error")(
      "background", po::value(&mc.background), "the .mesh that --sol or --hessian lives on (default: DOMAIN)")(
      "output,o", po::value(&outputs)->composing(), "output file, repeatable; format by extension: .mesh .msh .vtu .node .svg")(
      "out", po::value(&outputs)->composing(), "the same as -o (mmg2d)")(
      "report", po::value(&report), "write the quality report and the timings as JSON")(
      "threads", po::value(&par.threads)->default_value(par.threads), "threads, 0: all cores (the mesh does not depend on it)")(
      "parts", po::value(&par.partition.parts)->default_value(0),
      "subregions bitten concurrently; 0: from the size (one per ~20k vertices, none below 100k)")(
      "hmin", po::value(&o.spacing.hmin)->default_value(o.spacing.hmin), "smallest edge length")(
      "hmax", po::value(&o.spacing.hmax), "largest edge length (default: none)")(
      "hgrad", po::value(&hgrad)->default_value(hgrad), "gradation g >= 1 (alpha = g - 1); 'off' or -1: none")(
      "max-vertices", po::value(&o.spacing.max_vertices)->default_value(o.spacing.max_vertices), "refuse larger requests (exit 3)")(
      "max-anisotropy", po::value(&o.spacing.max_anisotropy)->default_value(o.spacing.max_anisotropy), "largest r1/r2")(
      "c-b", po::value(&o.bite.c_b)->default_value(o.bite.c_b), "biting radius c_b (Section 5.2)")(
      "rule", po::value(&rule)->default_value(rule), "candidate rule: layer or closest")(
      "rho", po::value(&o.triangulation.flips.rho)->default_value(o.triangulation.flips.rho), "rho of the rho-Delaunay flips (Def 4.21)")(
      "required-marker", po::value(&required_markers),
      "vertices with this boundary marker are kept as corners (repeatable; .poly's RequiredVertices)")(
      "keep-boundary", po::bool_switch(&keep_boundary),
      "protect every input boundary vertex (no collinear merging, no curve resampling)")(
      "ar", po::value(&feature_deg)->default_value(45.0), "corner angle in degrees: a sharper turn is a corner (mmg2d)")(
      "hausd", po::value(&o.prepare.curves.hausdorff),
      "largest distance between a boundary edge and the input polyline (default 1e-3 x diagonal)")(
      "svg-window", po::value(&svg_window), "draw only x0,x1,y0,y1 in .svg outputs (zoom on a layer)")(
      "quiet,q", po::bool_switch(&quiet), "print nothing but errors");
  po::variables_map vm = parse_mmg_style(args, opts, "domain");
  if (vm.count("help")) {
    std::cout << opts << "\nExamples:\n"
              << "  bitemesh mesh naca0012 --metric wall -o naca.msh -o naca.svg\n"
              << "  bitemesh mesh lshape --h1 0.05 --h2 '0.002 + 0.1*abs(y-1)' -o l.vtu --report l.json\n"
              << "  bitemesh mesh domain.poly --size '0.01 + 0.2*sqrt(x^2+y^2)' -o out.mesh\n"
              << "  bitemesh mesh bg.mesh --hessian u.sol --hessian-error 0.001 -o adapted.mesh\n"
              << "  bitemesh mesh in.mesh -sol in.sol -out out.mesh -hmin 0.001 -hmax 0.1 -hgrad 1.3   # as mmg2d\n";
    return kExitOk;
  }
  po::notify(vm);
  if (vm.count("hmax") == 0) o.spacing.hmax = std::numeric_limits<double>::infinity();
  if (hgrad == "off" || hgrad == "-1") {
    o.spacing.alpha = 0.0;
  } else {
    std::size_t used = 0;
    double g = 0.0;
    try {
      g = std::stod(hgrad, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != hgrad.size() || !(g >= 1.0) || !std::isfinite(g))
      throw InvalidInput("'" + hgrad + "' is not a gradation: give a number >= 1, or off", {{}, 0, "--hgrad"});
    o.spacing.alpha = g - 1.0;
  }
  if (rule == "layer") {
    o.bite.rule = CandidateRule::kLayer;
  } else if (rule == "closest") {
    o.bite.rule = CandidateRule::kClosestPair;
  } else {
    throw InvalidInput("unknown rule '" + rule + "' (layer or closest)", {{}, 0, "--rule"});
  }
  if (par.threads < 0) throw InvalidInput("the thread count must be >= 0 (0: all cores)", {{}, 0, "--threads"});
  if (par.partition.parts < 0 || par.partition.parts > 4096)
    throw InvalidInput("the part count must be in [0, 4096] (0: automatic)", {{}, 0, "--parts"});
  if (!(feature_deg >= 0.0 && feature_deg <= 180.0)) throw InvalidInput("give an angle in [0, 180] degrees", {{}, 0, "-ar"});
  o.prepare.curves.feature_angle = rad(feature_deg);
  if (keep_boundary) o.prepare.merge_collinear = o.prepare.resample_curves = false;
  if (vm.count("hausd") && !(o.prepare.curves.hausdorff > 0.0 && std::isfinite(o.prepare.curves.hausdorff)))
    throw InvalidInput("the Hausdorff tolerance must be a positive length", {{}, 0, "-hausd"});
  std::vector<double> window;
  if (!svg_window.empty()) {
    window = parse_numbers(svg_window, "svg-window", "x0,x1,y0,y1");
    if (window.size() != 4 || !(window[0] < window[1]) || !(window[2] < window[3]))
      throw InvalidInput("give x0,x1,y0,y1 with x0 < x1 and y0 < y1", {{}, 0, "--svg-window"});
  }
  const std::vector<std::string> inputs{domain_spec, mc.sol, mc.hessian, mc.background};
  for (const std::string& out : outputs) check_output(out, inputs);
  if (!report.empty()) {
    if (!ends_with(report, ".json")) throw InvalidInput("the report is JSON: name it .json", {report, 0, "--report"});
    check_output(report.substr(0, report.size() - 5) + ".svg", inputs);  // the same directory checks
  }

  Domain domain = load_domain(domain_spec);
  for (const int m : required_markers) require_vertices_with_marker(domain, m);
  const std::unique_ptr<MetricField> metric = load_metric(mc, domain, domain_spec);
  // bitemesh-mpi: every process meshes its share; rank 0 gets the mesh, reports and writes.
#ifdef BITEMESH_MPI_DRIVER
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const bool root = rank == 0;
#else
  const bool root = true;
#endif
  ProgressBar bar(!quiet && root);
  o.progress = [&](std::string_view stage, double f) { bar.update(stage, f); };
  parallel::ParallelReport pr;
#ifdef BITEMESH_MPI_DRIVER
  const Result r = parallel::generate_mpi(MPI_COMM_WORLD, domain, metric.get(), o, par, &pr);
#else
  const Result r = parallel::generate(domain, metric.get(), o, par, &pr);
#endif
  bar.finish();
  if (!root) return kExitOk;

  if (!r.spacing.smoothing_converged)  // the mesh is valid, but the gradation asked for does not hold everywhere
    std::fprintf(stderr,
                 "bitemesh mesh: warning: the spacing's gradation smoothing stopped at its bound (%d passes) before "
                 "it converged; the metric varies faster than --hgrad allows in places\n",
                 r.spacing.smoothing_passes);
  CellFields fields;
  fields["quality"] = r.quality.quality;
  fields["nonconformity"] = r.quality.nonconformity;
  for (const std::string& out : outputs) write_mesh(r.mesh, out, fields, true, window);
  const std::string metric_name = metric ? metric->describe() : "geometry only (lfs)";
  if (!report.empty())
    write_file_atomically(report, [&](std::ostream& f) { f << report_json(domain.source, metric_name, r, pr); });
  if (quiet) return kExitOk;
  const QualityReport& q = r.quality;
  const Timings& t = r.timings;
  std::printf("bitemesh mesh: %s (%zu vertices, %zu segments, %zu holes), metric %s\n", domain.source.c_str(),
              domain.vertices.size(), domain.segments.size(), domain.holes.size(), metric_name.c_str());
  const SpacingReport& sp = r.spacing;
  if (o.spacing.alpha > 0)
    std::printf("  spacing    %zu background nodes, %zu of them smoothed to gradation %.3g (Def 4.19) in %d passes\n",
                sp.nodes, sp.smoothed_nodes, 1.0 + o.spacing.alpha, sp.smoothing_passes);
  else
    std::printf("  spacing    %zu background nodes, gradation off\n", sp.nodes);
  const CurveReport& cr = r.curves;
  if (cr.applied)
    std::printf("  boundary   %zu input vertices -> %zu (%zu corners, %zu merged); %zu of %zu curves resampled,\n"
                "             distance to the input %.3g (tolerance %.3g), area between them %.3g\n",
                cr.input_vertices + r.merged_vertices, cr.output_vertices, cr.corners, r.merged_vertices,
                cr.curves - cr.kept_curves, cr.curves, cr.max_distance, cr.hausdorff, cr.area_change);
  else if (r.merged_vertices > 0)
    std::printf("  boundary   %zu collinear vertices merged away; the rest kept as given\n", r.merged_vertices);
  std::printf("  mesh       %zu vertices, %zu triangles (ideal %.0f), %zu boundary edges\n", r.mesh.vertices.size(),
              r.mesh.t2v.size(), q.ideal_triangles, r.mesh.e2v.size());
  std::printf("  repair     %zu gap points, %zu smoothing moves in %d passes, %zu flips\n", r.gap_points,
              r.smoothing.moves, r.smoothing.passes, r.flips.flips);
  std::printf("  edges      %.2f %% in [1/sqrt2, sqrt2], lengths %.3f to %.3f (mean %.3f)\n", 100.0 * q.edges_in_range,
              q.length_min, q.length_max, q.length_mean);
  std::printf("  quality    Q mean %.3f, min %.3f; %.2f %% below 0.5; smallest metric angle %.1f deg\n", q.q_mean,
              q.q_min, 100.0 * q.bad_triangles, q.min_angle_deg);
  std::printf("  time       boundary %.3f s, spacing %.3f s, biting %.3f s, triangulation %.3f s, flips %.3f s, gaps %.3f s,\n"
              "             smoothing %.3f s, quality %.3f s\n",
              t.boundary, t.spacing, t.biting, t.triangulation, t.flips, t.gaps, t.smoothing, t.quality);
  if (pr.parts > 1 && pr.processes > 1)
    std::printf("  parallel   %d parts on %d processes x %d threads, %zu seam points; decompose %.3f s, seams %.3f s, "
                "parts %.3f s, stitch %.3f s\n",
                pr.parts, pr.processes, pr.threads, pr.seam_points, t.decompose, t.seams, t.parts, t.stitch);
  else if (pr.parts > 1)
    std::printf("  parallel   %d parts on %d threads, %zu seam points; decompose %.3f s, seams %.3f s, parts %.3f s, "
                "stitch %.3f s\n",
                pr.parts, pr.threads, pr.seam_points, t.decompose, t.seams, t.parts, t.stitch);
  std::printf("  total      %.3f s, %.0f triangles/s\n", t.total, static_cast<double>(r.mesh.t2v.size()) / t.total);
  for (const std::string& out : outputs) std::printf("  wrote      %s\n", out.c_str());
  if (!report.empty()) std::printf("  wrote      %s\n", report.c_str());
  return kExitOk;
}

int run_quality(const std::vector<std::string>& args) {
  po::options_description opts(
      "bitemesh quality MESH [options]: judge any triangle mesh (.mesh or .msh, from any tool) against a\n"
      "metric, with the same report as bitemesh mesh");
  std::string mesh_path, report;
  MetricChoice mc;
  opts.add_options()("help,h", "show this help")("mesh", po::value(&mesh_path), "the mesh to judge (positional)")(
      "metric,m", po::value(&mc.preset), "a preset (scaled to the mesh's bounding box)")(
      "size", po::value(&mc.size), "isotropic size h(x, y)")("h1", po::value(&mc.h1), "anisotropic radius h1(x, y) ...")(
      "h2", po::value(&mc.h2), "... h2(x, y) ...")("theta", po::value(&mc.theta), "... and direction theta(x, y)")(
      "sol", po::value(&mc.sol), "a .sol at the vertices of --background (default: MESH itself)")(
      "background", po::value(&mc.background), "the .mesh that --sol lives on")(
      "report", po::value(&report), "write the report as JSON");
  po::variables_map vm = parse_mmg_style(args, opts, "mesh");
  if (vm.count("help")) {
    std::cout << opts << "\nExamples:\n"
              << "  bitemesh quality other.msh --metric wall\n"
              << "  bitemesh quality adapted.mesh -sol adapted.sol --report q.json\n";
    return kExitOk;
  }
  po::notify(vm);
  if (mesh_path.empty()) throw po::error("give the mesh to judge");
  Mesh mesh = ends_with(mesh_path, ".msh") ? read_gmsh(mesh_path) : read_medit_mesh(mesh_path);
  if (mesh.t2v.empty()) throw InvalidInput("the mesh has no triangles", {mesh_path, 0, ""});
  Domain frame;  // for the presets' scale: the mesh's vertices
  frame.vertices = mesh.vertices;
  frame.source = mesh_path;
  if (mc.background.empty() && !mc.sol.empty()) mc.background = mesh_path;
  const std::unique_ptr<MetricField> metric = load_metric(mc, frame, mesh_path);
  if (!metric) throw InvalidInput("give the metric to judge against", {{}, 0, "options"});
  const QualityReport q = measure_quality(mesh.vertices, mesh.t2v, *metric);
  if (!report.empty()) write_file_atomically(report, [&](std::ostream& f) { f << q.json() << "\n"; });
  std::printf("bitemesh quality: %s against %s\n%s", mesh_path.c_str(), metric->describe().c_str(), q.text().c_str());
  return kExitOk;
}

int run_info(const std::vector<std::string>& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << "bitemesh info: the version, the build options and the versions of the libraries bitemesh was\n"
                 "built with (for bug reports and for checking an installation).\n\nExample:\n  bitemesh info\n";
    return kExitOk;
  }
  if (!args.empty()) throw po::error("bitemesh info takes no arguments");
  std::printf("bitemesh %s\n", BITEMESH_VERSION);
  std::printf("  build type   %s\n", BITEMESH_BUILD_TYPE);
  std::printf("  compiler     %s\n", BITEMESH_COMPILER);
  std::printf("  sanitizers   %s\n", *BITEMESH_SANITIZE_FLAGS ? BITEMESH_SANITIZE_FLAGS : "none");
  std::printf("  Eigen        %d.%d.%d\n", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
  std::printf("  Boost        %d.%d.%d\n", BOOST_VERSION / 100000, BOOST_VERSION / 100 % 1000,
              BOOST_VERSION % 100);
  return kExitOk;
}

void usage(std::ostream& out) {
  out << "usage: bitemesh <command> [options]\n\n"
         "Anisotropic triangle meshes by ellipse biting.\n\n"
         "Commands:\n"
         "  mesh    mesh a domain for a metric: the main job (try: bitemesh mesh naca0012 --metric wall\n"
         "          -o naca.msh -o naca.svg)\n"
         "  quality judge any mesh against a metric\n"
         "  demo    the metric algebra of Section 4 on two metrics (sum, intersection, union,\n"
         "          with radii and angles)\n"
         "  spacing read a domain and a metric, build the control spacing, print its budget\n"
         "  info    version, build options and dependency versions\n\n"
         "Run 'bitemesh <command> --help' for the options of a command.\n";
}

}  // namespace

namespace {

// SIGINT / SIGTERM: remove the temporary files of the outputs being written, then die of the
// signal as if unhandled (exit status 128 + signal for the shell). Outputs are renamed into place
// only once complete (atomic_file.hpp), so what exists under a final name is whole.
extern "C" void on_terminating_signal(int sig) {
  remove_partial_outputs();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_signal_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = on_terminating_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

#ifdef BITEMESH_MPI_DRIVER
// MPI for the whole run; only rank 0 speaks: the others' messages would repeat its own (every
// error in a process's share reaches rank 0, see parallel/mpi.hpp).
struct MpiSession {
  MpiSession(int* argc, char*** argv) {
    MPI_Init(argc, argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank != 0) std::cerr.setstate(std::ios::badbit);
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};
#endif

int main(int argc, char** argv) {
#ifdef BITEMESH_MPI_DRIVER
  const MpiSession mpi(&argc, &argv);
#endif
  install_signal_cleanup();
  if (argc < 2) {
    usage(std::cerr);
    return kExitUsage;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  try {
    if (command == "demo") return run_demo(args);
    if (command == "info") return run_info(args);
    if (command == "spacing") return run_spacing(args);
    if (command == "mesh") return run_mesh(args);
    if (command == "quality") return run_quality(args);
    if (command == "--help" || command == "-h" || command == "help") {
      usage(std::cout);
      return kExitOk;
    }
    std::cerr << "bitemesh: unknown command '" << command << "'\n\n";
    usage(std::cerr);
    return kExitUsage;
  } catch (const po::error& e) {
    std::cerr << "bitemesh " << command << ": " << e.what() << "\n";
    return kExitUsage;
  } catch (...) {
    // error.hpp's classification, shared with the C API and the MPI driver.
    const Failure failure = classify(std::current_exception());
    std::cerr << "bitemesh " << command << ": " << user_message(failure) << "\n";
    return exit_code(failure.kind);
  }
}
