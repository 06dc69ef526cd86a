#include "bitemesh/core/generate.hpp"

#include <chrono>

#include "bitemesh/core/cdt.hpp"

namespace bitemesh {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Mesh triangulate_packing(const Domain& domain, const Packing& packing, const FlipOptions& flips, FlipReport* report,
                         double* flip_seconds, const MetricField* smooth_spacing, const SmoothOptions& smooth,
                         SmoothReport* smooth_report) {
  return triangulate_packing(domain, packing, flips, report, flip_seconds, smooth_spacing, smooth, smooth_report, nullptr);
}

Mesh triangulate_packing(const Domain& domain, const Packing& packing, const FlipOptions& flips, FlipReport* report,
                         double* flip_seconds, const MetricField* smooth_spacing, const SmoothOptions& smooth,
                         SmoothReport* smooth_report, PackingMesh* out) {
  Mesh mesh;
  mesh.source = domain.source;
  // Constraints: every input segment as the chain of its protection points, tagged by its marker.
  std::vector<std::array<std::uint32_t, 2>> constraints;
  for (std::size_t s = 0; s + 1 < packing.chain_offsets.size(); ++s)
    for (std::uint32_t i = packing.chain_offsets[s]; i + 1 < packing.chain_offsets[s + 1]; ++i) {
      constraints.push_back({packing.chain_points[i], packing.chain_points[i + 1]});
      mesh.edge_refs.push_back(s < domain.segment_markers.size() ? domain.segment_markers[s] : 0);
    }
  ConstrainedTriangulation ct = constrained_delaunay(packing.points, constraints, domain.holes, true);
  const auto t0 = std::chrono::steady_clock::now();
  // Every flip round but the first starts from the triangles of the vertices that smoothing moved
  // (the other edges were checked at the last convergence and their quadrilaterals are
  // unchanged), and the rho-Delaunay edges are counted once, at the end: 2 sweeps over all edges
  // instead of 2 per round.
  FlipOptions quiet = flips;
  quiet.count_edges = false;
  FlipReport fr = metric_flips(ct, packing.metrics, quiet);
  std::vector<Metric> metrics;
  std::vector<std::uint32_t> start;
  if (smooth_spacing && smooth.passes > 0) {
    // Smoothing and flips in turn: a move can make a neighbouring edge flippable.
    metrics = packing.metrics;
    std::vector<std::uint8_t> movable(packing.size(), 0);
    for (std::size_t i = 0; i < packing.size(); ++i)
      movable[i] = packing.kind[i] == PointKind::kInterior || (packing.kind[i] == PointKind::kGap && packing.entity[i] < 0);
    SmoothOptions one = smooth;
    one.passes = 1;
    SmoothReport total;
    for (int pass = 0; pass < smooth.passes; ++pass) {
      const auto ts = std::chrono::steady_clock::now();
      const std::vector<Vec2> before_moves = ct.tri.vertices;
      const SmoothReport sr = smooth_vertices(ct.tri.vertices, metrics, ct.tri.t2v, movable, *smooth_spacing, one);
      total.seconds += seconds_since(ts);
      total.moves += sr.moves;
      ++total.passes;
      if (sr.moves == 0) break;
      start.clear();
      for (std::uint32_t t = 0; t < ct.tri.t2v.size(); ++t)
        for (const std::uint32_t v : ct.tri.t2v[t])
          if (ct.tri.vertices[v] != before_moves[v]) {
            start.push_back(t);
            break;
          }
      const std::size_t before = fr.flips;
      fr = metric_flips(ct, metrics, quiet, start);
      fr.flips += before;  // the report counts the flips of every round
    }
    if (smooth_report) *smooth_report = total;
  }
  if (flips.count_edges) {  // the count alone: no pass, one sweep
    FlipOptions count = flips;
    count.max_passes = 0;
    const FlipReport c = metric_flips(ct, metrics.empty() ? std::span<const Metric>(packing.metrics) : std::span<const Metric>(metrics), count);
    fr.interior_edges = c.interior_edges;
    fr.rho_delaunay_edges = c.rho_delaunay_edges;
  }
  if (flip_seconds) *flip_seconds = seconds_since(t0) - (smooth_report ? smooth_report->seconds : 0.0);
  if (report) *report = fr;
  if (out) {
    out->t2t = std::move(ct.tri.t2t);
    out->t2c = std::move(ct.t2c);
    out->metrics = metrics.empty() ? packing.metrics : std::move(metrics);
  }
  mesh.vertices = std::move(ct.tri.vertices);
  mesh.t2v = std::move(ct.tri.t2v);
  mesh.triangle_refs.assign(mesh.t2v.size(), 0);
  mesh.e2v = std::move(constraints);
  mesh.vertex_refs.assign(mesh.vertices.size(), 0);
  for (std::size_t i = 0; i < packing.size(); ++i) {
    const std::int32_t e = packing.entity[i];
    if (e < 0) continue;
    const auto u = static_cast<std::size_t>(e);
    if (packing.kind[i] == PointKind::kVertex) {
      if (u < domain.vertex_markers.size()) mesh.vertex_refs[i] = domain.vertex_markers[u];
      mesh.corners.push_back(static_cast<std::uint32_t>(i));
    } else if (u < domain.segment_markers.size()) {
      mesh.vertex_refs[i] = domain.segment_markers[u];
    }
  }
  if (!domain.required_vertices.empty()) {
    std::vector<std::uint32_t> point_of(domain.vertices.size(), Triangulation::kNone);  // input vertex -> point
    for (std::size_t i = 0; i < packing.size(); ++i)
      if (packing.kind[i] == PointKind::kVertex && packing.entity[i] >= 0)
        point_of[static_cast<std::size_t>(packing.entity[i])] = static_cast<std::uint32_t>(i);
    for (const std::uint32_t v : domain.required_vertices)
      if (v < point_of.size() && point_of[v] != Triangulation::kNone) mesh.required_vertices.push_back(point_of[v]);
  }
  return mesh;
}

PackingMesh mesh_packing(const Domain& domain, Packing&& packing_in, const MetricField& spacing, const Options& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Packing packing = std::move(packing_in);
  PackingMesh out;
  double flip_seconds = 0.0, gap_seconds = 0.0;
  // Gap filling needs a triangulation to find the long edges: triangulate, fill, and again, until
  // nothing is added; the last triangulation also smooths.
  for (int pass = 0; pass < options.gaps.max_passes; ++pass) {
    double f = 0.0;
    const Mesh trial = triangulate_packing(domain, packing, options.flips, nullptr, &f);
    flip_seconds += f;
    const auto tg = std::chrono::steady_clock::now();
    const std::size_t added = fill_gaps(packing, domain, spacing, trial.t2v, options.gaps);
    gap_seconds += seconds_since(tg);
    if (added == 0) break;
    out.gap_points += added;
    ++out.gap_passes;
  }
  double f = 0.0;
  out.mesh = triangulate_packing(domain, packing, options.flips, &out.flips, &f, &spacing, options.smooth,
                                 &out.smoothing, &out);
  flip_seconds += f;
  packing = Packing{};  // its points are in the mesh now
  out.flip_seconds = flip_seconds;
  out.gap_seconds = gap_seconds;
  out.triangulation_seconds = seconds_since(t0) - flip_seconds - gap_seconds - out.smoothing.seconds;
  return out;
}

Result prepare_domain(const Domain& input, const MetricField* metric, const Options& options) {
  const auto t0 = std::chrono::steady_clock::now();
  Result r;
  validate_domain(input);
  r.domain = input;
  if (options.merge_collinear) r.merged_vertices = merge_collinear_segments(r.domain);
  if (options.resample_curves && metric) {
    // The curves are resampled in the numerical metric, clamped as the spacing will clamp it: the
    // lfs of a fine polyline is the polyline's own resolution, which is what resampling removes.
    const SpacingOptions& so = options.spacing;
    const FunctionField clamped([&](const Vec2& p) { return ControlSpacing::clamp(metric->at(p), so); }, "clamped metric");
    CurveOptions co = options.curves;
    co.boundary_length = options.bite.boundary_length;
    Domain first = r.domain;
    const CurveReport first_report = resample_curves(first, clamped, co);
    if (first_report.applied) {
      // Again in the control spacing of that domain (numerical metric n its lfs, graded), which is
      // the spacing the mesh will follow.
      const ControlSpacing provisional(first, metric, options.spacing, options.executor);
      r.curves = resample_curves(r.domain, provisional, co);
      // The sizes that the tolerance asked for on the first chords shaped the provisional spacing,
      // and so the final chords: the final spacing keeps them, or it would be coarser than the
      // chords where the curve bends.
      if (r.curves.applied)
        r.domain.size_points.insert(r.domain.size_points.end(), first.size_points.begin(), first.size_points.end());
    } else {
      r.curves = first_report;
    }
  }
  r.timings.boundary = seconds_since(t0);
  return r;
}

void mesh_prepared(Result& r, const ControlSpacing& spacing, const Options& options) {
  using clock = std::chrono::steady_clock;
  auto progress = [&](std::string_view stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  const Domain& domain = r.domain;
  r.spacing = spacing.report();
  progress("biting", 0.0);
  auto t0 = clock::now();
  BiteOptions bite_options = options.bite;
  // The spacing's estimate bounds the packing: refuse a runaway long before memory runs out.
  bite_options.max_points = std::min<std::size_t>(
      bite_options.max_points, static_cast<std::size_t>(4.0 * options.spacing.max_vertices) + 1000);
  Packing packing = bite(domain, spacing, bite_options);
  r.biting = packing.stats;
  r.timings.biting = seconds_since(t0);

  progress("triangulation", 0.0);
  PackingMesh pm = mesh_packing(domain, std::move(packing), spacing, options);
  r.mesh = std::move(pm.mesh);
  r.flips = pm.flips;
  r.smoothing = pm.smoothing;
  r.gap_points = pm.gap_points;
  r.gap_passes = pm.gap_passes;
  r.timings.flips = pm.flip_seconds;
  r.timings.smoothing = pm.smoothing.seconds;
  r.timings.gaps = pm.gap_seconds;
  r.timings.triangulation = pm.triangulation_seconds;
  std::vector<Metric> vertex_metrics = std::move(pm.metrics);  // the spacing at every vertex
  pm = PackingMesh{};  // free the adjacency before the quality pass

  if (options.measure) {
    progress("quality", 0.0);
    t0 = clock::now();
    r.quality = measure_quality(r.mesh.vertices, r.mesh.t2v, spacing, options.executor, vertex_metrics);
    r.timings.quality = seconds_since(t0);
  }
}

Result generate(const Domain& input, const MetricField* metric, const Options& options) {
  const auto start = std::chrono::steady_clock::now();
  Result r = prepare_domain(input, metric, options);
  if (options.progress) options.progress("spacing", 0.0);
  const auto t0 = std::chrono::steady_clock::now();
  const ControlSpacing spacing(r.domain, metric, options.spacing, options.executor);
  r.timings.spacing = seconds_since(t0);
  mesh_prepared(r, spacing, options);
  if (options.progress) options.progress("done", 1.0);
  r.timings.total = seconds_since(start);
  return r;
}

}  // namespace bitemesh
