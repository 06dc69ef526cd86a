// SPDX-License-Identifier: BSD-3-Clause
// The reports of the commands (report.hpp).
#include "report.hpp"

#include <algorithm>
#include <cstdio>

#include "bitemesh/core/version.hpp"

namespace bitemesh::cli {

void print_mesh_summary(const Domain& domain, const std::string& metric, const Result& r,
                        const parallel::ParallelReport& pr, double alpha, const parallel::MeshSizes& sizes) {
  const QualityReport& q = r.quality;
  const Timings& t = r.timings;
  std::printf("bitemesh mesh: %s (%zu vertices, %zu segments, %zu holes), metric %s\n", domain.source.c_str(),
              domain.vertices.size(), domain.segments.size(), domain.holes.size(), metric.c_str());
  const SpacingReport& sp = r.spacing;
  if (alpha > 0)
    std::printf("  spacing    %zu background nodes, %zu of them smoothed to gradation %.3g (Def 4.19) in %d passes\n",
                sp.nodes, sp.smoothed_nodes, 1.0 + alpha, sp.smoothing_passes);
  else
    std::printf("  spacing    %zu background nodes, gradation off\n", sp.nodes);
  if (sp.pregraded_nodes > 0)
    std::printf("             the input graded first on its own mesh: %zu of its vertices (SpacingOptions::pregrade)\n",
                sp.pregraded_nodes);
  const bool input = sp.input_area > 0;
  if (input) {
    // What each deliberate change did to the metric area, so to the triangle count.
    auto change = [](double from, double to) { return 100.0 * (to / from - 1.0); };
    std::printf("             metric area %+.1f %% of the input's: lfs and curves %+.1f %%, hmin/hmax %+.1f %%, "
                "anisotropy %+.1f %%, gradation %+.1f %%\n",
                change(sp.input_area, sp.metric_area), change(sp.input_area, sp.geometry_area),
                change(sp.geometry_area, sp.limited_area), change(sp.limited_area, sp.anisotropy_area),
                change(sp.anisotropy_area, sp.metric_area));
    std::printf("             reproduces it within 5 %% at %.2f %% of %zu points (the worst radius %.1f %% off, at %.4g, %.4g)\n",
                100.0 * static_cast<double>(sp.fidelity_within) / static_cast<double>(std::max<std::size_t>(sp.fidelity_samples, 1)),
                sp.fidelity_samples, 100.0 * sp.fidelity_worst, sp.fidelity_worst_at.x(), sp.fidelity_worst_at.y());
  }
  const CurveReport& cr = r.curves;
  if (cr.applied)
    std::printf("  boundary   %zu input vertices -> %zu (%zu corners, %zu merged); %zu of %zu curves resampled,\n"
                "             distance to the input %.3g (tolerance %.3g), area between them %.3g\n",
                cr.input_vertices + r.merged_vertices, cr.output_vertices, cr.corners, r.merged_vertices,
                cr.curves - cr.kept_curves, cr.curves, cr.max_distance, cr.hausdorff, cr.area_change);
  else if (r.merged_vertices > 0)
    std::printf("  boundary   %zu collinear vertices merged away; the rest kept as given\n", r.merged_vertices);
  std::printf("  mesh       %llu vertices, %llu triangles (ideal %.0f%s: ratio %.3f), %llu boundary edges\n",
              static_cast<unsigned long long>(sizes.vertices), static_cast<unsigned long long>(sizes.triangles),
              q.ideal_triangles, input ? " for the input metric" : "",
              static_cast<double>(sizes.triangles) / q.ideal_triangles, static_cast<unsigned long long>(sizes.boundary_edges));
  std::printf("  repair     %zu short edges collapsed, %zu gap points, %zu smoothing moves in %d passes, %zu flips\n",
              r.collapsed_points, r.gap_points,
              r.smoothing.moves, r.smoothing.passes, r.flips.flips);
  std::printf("  edges      %.2f %% in [1/sqrt2, sqrt2]%s, lengths %.3f to %.3f (mean %.3f)\n", 100.0 * q.edges_in_range,
              input ? " in the input metric" : "", q.length_min, q.length_max, q.length_mean);
  std::printf("  quality    Q mean %.3f, min %.3f; %.2f %% below 0.5; smallest metric angle %.1f deg\n", q.q_mean,
              q.q_min, 100.0 * q.bad_triangles, q.min_angle_deg);
  if (input) {
    const QualityReport& s = r.spacing_quality;
    std::printf("  (spacing)  against the control spacing: %.2f %% of edges in range (mean %.3f), Q mean %.3f, min %.3f;\n"
                "             ideal %.0f triangles\n",
                100.0 * s.edges_in_range, s.length_mean, s.q_mean, s.q_min, s.ideal_triangles);
  }
  std::printf("  time       boundary %.3f s, spacing %.3f s, biting %.3f s, triangulation %.3f s, flips %.3f s, gaps %.3f s,\n"
              "             smoothing %.3f s, quality %.3f s\n",
              t.boundary, t.spacing, t.biting, t.triangulation, t.flips, t.gaps, t.smoothing, t.quality);
  const parallel::ParallelTimings& p = pr.timings;
  if (pr.parts > 1 && pr.processes > 1)
    std::printf("  parallel   %d parts on %d processes x %d threads, %zu seam points; decompose %.3f s, seams %.3f s, "
                "parts %.3f s, stitch %.3f s\n",
                pr.parts, pr.processes, pr.threads, pr.seam_points, p.decompose, p.seams, p.parts, p.stitch);
  else if (pr.parts > 1)
    std::printf("  parallel   %d parts on %d threads, %zu seam points; decompose %.3f s, seams %.3f s, parts %.3f s, "
                "stitch %.3f s\n",
                pr.parts, pr.threads, pr.seam_points, p.decompose, p.seams, p.parts, p.stitch);
  std::printf("  total      %.3f s, %.0f triangles/s\n", t.total, static_cast<double>(sizes.triangles) / t.total);
}

}  // namespace bitemesh::cli
