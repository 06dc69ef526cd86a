// SPDX-License-Identifier: BSD-3-Clause
// The JSON reports (report.hpp), on nlohmann's JSON, which stays inside this file.
#include "bitemesh/parallel/report.hpp"

#include <nlohmann/json.hpp>

#include "bitemesh/core/version.hpp"

namespace bitemesh::parallel {

using Json = nlohmann::ordered_json;

namespace {

Json quality_object(const QualityReport& q) {
  return Json{{"vertices", q.vertices},
              {"triangles", q.triangles},
              {"ideal_triangles", q.ideal_triangles},
              {"edges", q.edges},
              {"length_min", q.length_min},
              {"length_mean", q.length_mean},
              {"length_max", q.length_max},
              {"edges_in_range", q.edges_in_range},
              {"q_min", q.q_min},
              {"q_mean", q.q_mean},
              {"q_max", q.q_max},
              {"bad_triangles", q.bad_triangles},
              {"min_angle_deg", q.min_angle_deg},
              {"nonconformity_mean", q.nonconformity_mean},
              {"nonconformity_max", q.nonconformity_max},
              {"efficiency_index", q.efficiency_index},
              {"q_histogram", q.q_histogram},
              {"length_histogram", q.length_histogram}};
}

}  // namespace

std::string quality_report_json(const QualityReport& q, int indent) { return quality_object(q).dump(indent); }

std::string mesh_report_json(const std::string& domain, const std::string& metric, const Result& r, const ParallelReport& pr,
                             const TargetSummary* target, int indent, const MeshSizes* sizes) {
  const MeshSizes size = sizes ? *sizes : MeshSizes::of(r.mesh);
  const Timings& t = r.timings;
  const BiteStats& b = r.biting;
  const CurveReport& cr = r.curves;
  Json parts = Json::array();
  for (const PartReport& q : pr.part)
    parts.push_back({{"estimated_vertices", q.estimated_vertices},
                     {"coherence", q.coherence},
                     {"boundary_points", q.boundary_points},
                     {"vertices", q.points},
                     {"triangles", q.triangles},
                     {"seconds", q.seconds}});
  Json j{
      {"bitemesh", version()},
      {"domain", domain},
      {"metric", metric},
      {"threads", pr.threads},
      {"processes", pr.processes},
      {"vertices", size.vertices},
      {"triangles", size.triangles},
      {"boundary_edges", size.boundary_edges},
      {"gap_points", r.gap_points},
      {"collapsed_points", r.collapsed_points},
      {"estimated_vertices", r.spacing.estimated_vertices},
      {"timings",
       {{"boundary", t.boundary}, {"spacing", t.spacing}, {"biting", t.biting}, {"triangulation", t.triangulation},
        {"flips", t.flips}, {"gaps", t.gaps}, {"smoothing", t.smoothing}, {"quality", t.quality}, {"total", t.total},
        {"decompose", pr.timings.decompose}, {"seams", pr.timings.seams}, {"parts", pr.timings.parts},
        {"stitch", pr.timings.stitch}}},
      {"biting",
       {{"vertices", b.vertices}, {"segment_points", b.segment_points}, {"interior", b.interior},
        {"rejected_boundary", b.rejected_boundary}, {"candidates", b.candidates}, {"stale", b.stale},
        {"tree_queries", b.tree_queries}, {"intersections", b.intersections}}},
      {"flips",
       {{"flips", r.flips.flips}, {"passes", r.flips.passes}, {"converged", r.flips.converged},
        {"rho_delaunay_edges", r.flips.rho_delaunay_edges}, {"interior_edges", r.flips.interior_edges}}},
      {"boundary",
       {{"merged_vertices", r.merged_vertices}, {"resampled", cr.applied}, {"corners", cr.corners}, {"curves", cr.curves},
        {"kept_curves", cr.kept_curves}, {"vertices_in", cr.input_vertices}, {"vertices_out", cr.output_vertices},
        {"hausdorff_tolerance", cr.hausdorff}, {"max_distance", cr.max_distance}, {"area_change", cr.area_change},
        {"hausdorff_splits", cr.hausdorff_splits}, {"refused", cr.refused}}},
      {"parallel",
       {{"parts", pr.parts}, {"seam_segments", pr.seam_segments}, {"seam_points", pr.seam_points},
        {"seam_edges", pr.seam_edges}, {"stitch_flips", pr.stitch_flips}, {"stitch_moves", pr.stitch_moves},
        {"nudged_cuts", pr.nudged_cuts}, {"frozen", pr.frozen}, {"dropped", pr.dropped}, {"per_part", parts}}},
      {"spacing",
       {{"nodes", r.spacing.nodes}, {"input_area", r.spacing.input_area}, {"geometry_area", r.spacing.geometry_area},
        {"limited_area", r.spacing.limited_area}, {"anisotropy_area", r.spacing.anisotropy_area},
        {"metric_area", r.spacing.metric_area}, {"smoothing_passes", r.spacing.smoothing_passes},
        {"pregraded_nodes", r.spacing.pregraded_nodes},
        {"smoothing_converged", r.spacing.smoothing_converged}, {"fidelity_samples", r.spacing.fidelity_samples},
        {"fidelity_within_5pct", r.spacing.fidelity_within}, {"fidelity_worst", r.spacing.fidelity_worst},
        {"fidelity_worst_at", {r.spacing.fidelity_worst_at.x(), r.spacing.fidelity_worst_at.y()}}}},
      // The headline: against the metric the user gave ("control spacing" for geometry only).
      {"quality_against", r.spacing.input_area > 0 ? "input metric" : "control spacing"},
      {"quality", quality_object(r.quality)},
      {"spacing_quality", quality_object(r.spacing_quality)}};
  if (target)
    j["target_vertices"] = {{"asked", target->asked}, {"vertices", target->report.vertices},
                            {"meshes", target->report.meshes}, {"scale", target->report.scale}, {"reached", target->report.reached}};
  return j.dump(indent);
}

}  // namespace bitemesh::parallel
