// SPDX-License-Identifier: BSD-3-Clause
// Domains, metrics and size options from what a user names (inputs.hpp).
#include "bitemesh/core/inputs.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

#include "bitemesh/core/fields/background_field.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/hessian_field.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "bitemesh/core/io/mesh_formats.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "bitemesh/core/io/poly_io.hpp"

namespace bitemesh {
namespace {

InputLocation options_entity() { return {{}, 0, "options"}; }

}  // namespace

bool is_mesh_path(const std::string& path) {
  return path.ends_with(".mesh") || path.ends_with(".meshb") || path.ends_with(".msh");
}

Mesh read_mesh_path(const std::string& path) { return path.ends_with(".msh") ? read_gmsh(path) : read_medit_mesh(path); }

Domain load_domain(const std::string& spec, Mesh* mesh) {
  if (spec.ends_with(".poly")) return read_poly(spec);
  if (is_mesh_path(spec)) {
    Mesh m = read_mesh_path(spec);
    Domain d = domain_from_mesh_boundary(m);
    if (mesh) *mesh = std::move(m);
    return d;
  }
  return builtin_domain(spec);
}

std::unique_ptr<MetricField> load_metric(const MetricSource& c, const Domain& domain, const std::string& domain_spec,
                                         Mesh* domain_mesh) {
  const int given = int(!c.preset.empty()) + int(!c.size.empty()) + int(!c.h1.empty() || !c.h2.empty()) +
                    int(!c.sol.empty()) + int(!c.hessian.empty());
  if (given > 1)
    throw InvalidInput("give one metric: --metric, --size, --h1/--h2/--theta, --sol or --hessian", options_entity());
  if (c.h1.empty() != c.h2.empty()) throw InvalidInput("--h1 and --h2 go together", options_entity());
  if (c.sol_field < 0) throw InvalidInput("--sol-field counts from 1", options_entity());
  if (c.sol_field > 0 && c.sol.empty() && c.hessian.empty())
    throw InvalidInput("--sol-field picks a solution of --sol or --hessian: give one of them", options_entity());
  if (!c.background.empty() && c.sol.empty() && c.hessian.empty())
    throw InvalidInput("--background carries the metric of --sol or --hessian: give one of them", options_entity());
  if (!c.preset.empty()) return builtin_metric(c.preset, domain);
  if (!c.size.empty()) return std::make_unique<ExpressionField>(ExpressionField::isotropic(c.size));
  if (!c.h1.empty()) return std::make_unique<ExpressionField>(ExpressionField::Form::kSizes, c.h1, c.h2, c.theta);
  if (c.sol.empty() && c.hessian.empty()) return nullptr;  // geometry only
  const std::string bg_path = !c.background.empty() ? c.background : (is_mesh_path(domain_spec) ? domain_spec : "");
  if (bg_path.empty())
    throw InvalidInput("a .sol needs the mesh it lives on: give --background, or a .mesh domain", options_entity());
  const bool have = domain_mesh && bg_path == domain_spec && !domain_mesh->vertices.empty();
  Mesh bg = have ? std::move(*domain_mesh) : read_mesh_path(bg_path);
  if (!c.sol.empty()) {
    std::vector<Metric> metrics = read_medit_sol(c.sol, bg.vertices.size(), c.sol_field);
    return std::make_unique<BackgroundMeshField>(std::move(bg), std::move(metrics));
  }
  // Every field of every file, a vector's components one by one.
  std::vector<std::vector<double>> fields;
  for (const std::string& path : c.hessian) {
    const SolValues u = read_medit_sol_values(path, bg.vertices.size(), {SolSelect::Want::kField, c.sol_field});
    const std::size_t width = u.width();
    for (std::size_t k = 0; k < width; ++k) {
      std::vector<double>& f = fields.emplace_back(u.vertices);
      for (std::size_t v = 0; v < u.vertices; ++v) f[v] = u.values[v * width + k];
    }
  }
  HessianOptions ho;
  ho.error = c.hessian_error;
  ho.target_vertices = c.hessian_vertices;
  ho.lp = c.lp;
  return std::make_unique<HessianField>(std::move(bg), fields, ho);
}

double alpha_of_hgrad(double g, const std::string& option) {
  if (g == -1.0 || g == 0.0) return 0.0;
  if (!(g >= 1.0) || !std::isfinite(g)) {
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, g).ptr;  // shortest: '0.5', 'nan'
    throw InvalidInput("'" + std::string(text, end) + "' is not a gradation: give a number >= 1, or off", {{}, 0, option});
  }
  return g - 1.0;
}

double hmax_of(double hmax) { return hmax > 0.0 ? hmax : std::numeric_limits<double>::infinity(); }

CandidateRule candidate_rule_of(const std::string& name, const std::string& option) {
  if (name == "layer") return CandidateRule::kLayer;
  if (name == "closest") return CandidateRule::kClosestPair;
  throw InvalidInput("unknown rule '" + name + "' (layer or closest)", {{}, 0, option});
}

SpacingOptions::GradationSpace gradation_space_of(const std::string& name, const std::string& option) {
  using Space = SpacingOptions::GradationSpace;
  if (name == "physical") return Space::kPhysical;
  if (name == "metric") return Space::kMetric;
  if (name == "mixed") return Space::kMixed;
  throw InvalidInput("unknown space '" + name + "' (physical, metric or mixed)", {{}, 0, option});
}

}  // namespace bitemesh
