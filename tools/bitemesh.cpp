// The bitemesh command line. Until the mesher lands, its main job is `bitemesh demo`: the metric
// algebra of Section 4 on two metrics, printed with radii and angles.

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

namespace po = boost::program_options;
using namespace bitemesh;

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  // the input was read but the work failed (bad metric, ...)
constexpr int kExitUsage = 2;    // the command line itself is wrong

double deg(double rad) { return rad * 180.0 / M_PI; }
double rad(double deg) { return deg * M_PI / 180.0; }

/// Parses "r1,r2,angle_deg".
Metric parse_ellipse(const std::string& text, const std::string& option) {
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
    if (used == 0 || used != item.size())
      throw InvalidInput("'" + item + "' is not a number; expected r1,r2,angle_deg", {{}, 0, "--" + option});
    v.push_back(x);
  }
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

int run_info() {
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
         "  demo    the metric algebra of Section 4 on two metrics (sum, intersection, union,\n"
         "          with radii and angles)\n"
         "  spacing read a domain and a metric, build the control spacing, print its budget\n"
         "  info    version, build options and dependency versions\n\n"
         "Run 'bitemesh <command> --help' for the options of a command.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(std::cerr);
    return kExitUsage;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  try {
    if (command == "demo") return run_demo(args);
    if (command == "info") return run_info();
    if (command == "spacing") return run_spacing(args);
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
  } catch (const InvalidInput& e) {
    std::cerr << "bitemesh " << command << ": " << e.what() << "\n";
    return kExitUsage;
  } catch (const Error& e) {
    std::cerr << "bitemesh " << command << ": " << e.what() << "\n";
    return kExitFailure;
  }
}
