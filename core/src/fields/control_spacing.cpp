// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/fields/control_spacing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "fields/control_spacing_steps.hpp"

namespace bitemesh {
namespace {

void check_options(const SpacingOptions& o) {
  auto bad = [](const std::string& what) { throw InvalidInput(what, {{}, 0, "spacing options"}); };
  if (!(std::isfinite(o.hmin) && o.hmin >= 0)) bad("hmin must be finite and >= 0");
  if (!(o.hmax > 0) || std::isnan(o.hmax)) bad("hmax must be positive");
  if (o.hmin > o.hmax) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "hmin (%.9g) exceeds hmax (%.9g)", o.hmin, o.hmax);
    bad(buf);
  }
  if (!(o.max_anisotropy >= 1) || !std::isfinite(o.max_anisotropy)) bad("the maximum anisotropy must be finite and >= 1");
  if (!std::isfinite(o.alpha)) bad("alpha must be finite");
  if (!(o.cell_factor > 0) || !std::isfinite(o.cell_factor)) bad("the background cell factor must be positive");
  if (!(o.cell_tolerance > 0) || !std::isfinite(o.cell_tolerance)) bad("the background cell tolerance must be positive");
  if (!(o.max_vertices > 0)) bad("the vertex budget must be positive");
  if (!std::isfinite(o.lfs_divisor)) bad("the lfs divisor must be finite");
}

}  // namespace

Metric ControlSpacing::clamp(const Metric& m, const SpacingOptions& o) {
  return clamp_radii(m, o.hmin, o.hmax, o.max_anisotropy);
}

// The steps are in control_spacing_steps.hpp, each testable alone.
ControlSpacing::ControlSpacing(const Domain& domain, const MetricField* numerical, const SpacingOptions& o,
                               const Executor* executor) {
  check_options(o);
  numerical_name_ = numerical ? numerical->describe() : "geometry only";
  if (!numerical && !(o.lfs_divisor > 0))
    throw InvalidInput("no numerical metric and no geometry metric", {{}, 0, "spacing options"});
  // Pre-grading (SpacingOptions::pregrade): Def 4.19 on the numerical metric's own mesh, then the
  // demand samples that copy; the report's areas are the input's. A field already graded there
  // is sampled as it is.
  std::unique_ptr<BackgroundMeshField> graded;
  if (numerical && o.alpha > 0 && o.pregrade) {
    const MetricField::Discretisation d = numerical->discretisation();
    if (d.mesh && !d.mesh->t2v.empty()) {
      std::vector<Metric> m(d.metrics.begin(), d.metrics.end());
      if (d.scale != 1.0)
        for (Metric& x : m) x *= d.scale;
      const detail::LipschitzSmoothing s = detail::smooth_lipschitz(*d.mesh, m, o.alpha, o.max_smoothing_passes, o.gradation_space);
      if (s.reduced > 0) {
        report_.pregraded_nodes = s.reduced;
        graded = std::make_unique<BackgroundMeshField>(
            *d.mesh, std::move(m), d.log_euclidean ? MetricInterpolation::kLogEuclidean : MetricInterpolation::kPaper);
      }
    }
  }
  const detail::Demand demand(domain, graded ? graded.get() : numerical, o, executor, numerical);
  detail::Samples sampled;
  detail::Quadtree qt = detail::refine(domain, demand, o, sampled, executor);
  detail::balance(qt, o, domain.source, executor);
  detail::Background bg = detail::triangulate_leaves(qt, domain.source, executor);
  std::vector<Metric> metrics = detail::node_metrics(bg, sampled, demand);
  sampled = detail::Samples{};
  const bool report_input = numerical && o.report_input;
  if (report_input) {
    // The areas of the demand's stages (SpacingReport): the numerical metric at the nodes once
    // more, the rest pointwise from it.
    const std::size_t n = metrics.size();
    std::vector<Metric> given(n), geometric(n), limited(n);
    demand.stages_all(bg.mesh.vertices, given, geometric, limited);
    report_.input_area = detail::metric_area(bg.mesh, given, domain, executor);
    report_.geometry_area = detail::metric_area(bg.mesh, geometric, domain, executor);
    report_.limited_area = detail::metric_area(bg.mesh, limited, domain, executor);
    if (graded) {  // the input's own, not the graded copy's
      for (Metric& m : limited) m = clamp(m, o);
      report_.anisotropy_area = detail::metric_area(bg.mesh, limited, domain, executor);
    } else {
      report_.anisotropy_area = detail::metric_area(bg.mesh, metrics, domain, executor);
    }
  }
  // Def 4.19 needs the metrics and is serial; the background's point-location index needs its
  // geometry alone: the two run side by side on the executor (the smoothing is 0.8 s of the wall
  // x100 case's spacing, the index of its 190k triangles tens of milliseconds).
  std::vector<Metric> unsmoothed;  // for the fidelity, measured once the index is built
  if (report_input) unsmoothed = metrics;
  auto smooth = [&] {
    if (!(o.alpha > 0)) return;
    const detail::LipschitzSmoothing s = detail::smooth_lipschitz(bg.mesh, metrics, o.alpha, o.max_smoothing_passes, o.gradation_space);
    report_.smoothing_passes = s.passes;
    report_.smoothing_converged = s.converged;
    report_.smoothed_nodes = s.reduced;
  };
  MeshLocator locator;
  auto build_index = [&] { locator = MeshLocator(bg.mesh, /*conforming=*/true); };
  if (executor) {
    executor->run(2, [&](std::size_t task) { task == 0 ? smooth() : build_index(); });
  } else {
    smooth();
    build_index();
  }
  // The size budget.
  const double area = detail::metric_area(bg.mesh, metrics, domain, executor);
  report_.cells = bg.cells;
  report_.nodes = bg.mesh.vertices.size();
  report_.triangles = bg.mesh.t2v.size();
  report_.metric_area = area;
  report_.estimated_vertices = area * 2.0 / std::sqrt(3.0);
  if (report_.estimated_vertices > o.max_vertices)
    throw BudgetExceeded("the size request needs about " + std::to_string(static_cast<long long>(report_.estimated_vertices)) +
                             " vertices, over the limit of " + std::to_string(static_cast<long long>(o.max_vertices)) +
                             " (raise the vertex limit, or coarsen the metric or hmin)",
                         {domain.source, 0, ""});
  field_ = std::make_unique<BackgroundMeshField>(std::move(bg.mesh), std::move(metrics), MetricInterpolation::kPaper,
                                                 std::move(locator));
  if (report_input) {
    const detail::Fidelity f = detail::fidelity(*field_, unsmoothed, demand, detail::fidelity_points(domain, numerical, 20000, 2000),
                                                0.05, executor);
    report_.fidelity_samples = f.samples;
    report_.fidelity_within = f.within;
    report_.fidelity_worst = f.worst;
    report_.fidelity_worst_at = f.worst_at;
  }
}

std::string ControlSpacing::describe() const {
  return "control spacing (" + numerical_name_ + ", " + std::to_string(report_.nodes) + " background nodes)";
}

}  // namespace bitemesh
