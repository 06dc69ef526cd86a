// SPDX-License-Identifier: BSD-3-Clause
// The stages of pipeline.hpp, and conclude(), the tail that generate() and the parallel driver
// share.
#include "bitemesh/core/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <set>

#include "bitemesh/core/algebra/predicates.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/triangulation/cdt.hpp"
#include "bitemesh/core/triangulation/collapse.hpp"
#include "bitemesh/core/detail/triangulate_packing.hpp"

namespace bitemesh {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One triangulation of the packing's points: the constrained Delaunay triangulation, then metric
// flips, and with `smooth_spacing`, smoothing passes alternating with flips (the packing's interior
// and free gap points move, its boundary points do not).
struct Triangulated {
  ConstrainedTriangulation ct;
  std::vector<std::array<std::uint32_t, 2>> e2v;  // every input segment as the chain of its points
  std::vector<int> edge_refs;                     // tagged by the segment's marker
  std::vector<Metric> metrics;                    // the moved vertices' metrics; empty: packing.metrics
  FlipReport flips;
  SmoothReport smoothing;
  double flip_seconds = 0;
};

// Metric flips on out.ct (from the triangles `start`; empty: all), then with `smooth_spacing`
// smoothing passes alternating with flips. Adds to out's reports. The packing gives the metrics
// at out.ct's vertices and which of them move.
void improve(Triangulated& out, const Packing& packing, const FlipOptions& flips, const MetricField* smooth_spacing,
             const SmoothOptions& smooth, std::span<const std::uint32_t> first = {}) {
  ConstrainedTriangulation& ct = out.ct;
  const auto t0 = std::chrono::steady_clock::now();
  const double smoothing_before = out.smoothing.seconds;
  // Every flip round but the first starts from the triangles of the vertices that smoothing moved
  // (the other edges were checked at the last convergence and their quadrilaterals are
  // unchanged), and the rho-Delaunay edges are counted once, at the end: 2 sweeps over all edges
  // instead of 2 per round.
  FlipOptions quiet = flips;
  quiet.count_edges = false;
  FlipReport fr = metric_flips(ct, packing.metrics, quiet, first);
  fr.flips += out.flips.flips;
  std::vector<Metric>& metrics = out.metrics;
  metrics.clear();
  std::vector<std::uint32_t> start;
  if (smooth_spacing && smooth.passes > 0) {
    // Smoothing and flips in turn: a move can make a neighbouring edge flippable.
    metrics = packing.metrics;
    std::vector<std::uint8_t> movable(packing.size(), 0);
    for (std::size_t i = 0; i < packing.size(); ++i)
      movable[i] = packing.kind[i] == PointKind::kInterior || (packing.kind[i] == PointKind::kGap && packing.entity[i] < 0);
    SmoothOptions one = smooth;
    one.passes = 1;
    for (int pass = 0; pass < smooth.passes; ++pass) {
      const auto ts = std::chrono::steady_clock::now();
      const std::vector<Vec2> before_moves = ct.tri.vertices;
      const SmoothReport sr = smooth_vertices(ct.tri.vertices, metrics, ct.tri.t2v, movable, *smooth_spacing, one);
      out.smoothing.seconds += seconds_since(ts);
      out.smoothing.moves += sr.moves;
      ++out.smoothing.passes;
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
  }
  // Last, where smoothing ran: the max-min Q flips of the few triangles still below 0.8.
  if (smooth_spacing && smooth.passes > 0) fr.flips += quality_flips(ct, metrics);
  if (flips.count_edges) {
    const FlipReport c = count_rho_delaunay_edges(
        ct, metrics.empty() ? std::span<const Metric>(packing.metrics) : std::span<const Metric>(metrics), flips.rho);
    fr.interior_edges = c.interior_edges;
    fr.rho_delaunay_edges = c.rho_delaunay_edges;
  }
  out.flip_seconds += seconds_since(t0) - (out.smoothing.seconds - smoothing_before);
  out.flips = fr;
}

Triangulated triangulate_once(const Domain& domain, const Packing& packing, const FlipOptions& flips,
                              const MetricField* smooth_spacing = nullptr, const SmoothOptions& smooth = {}) {
  Triangulated out;
  for (std::size_t s = 0; s + 1 < packing.chain_offsets.size(); ++s)
    for (std::uint32_t i = packing.chain_offsets[s]; i + 1 < packing.chain_offsets[s + 1]; ++i) {
      out.e2v.push_back({packing.chain_points[i], packing.chain_points[i + 1]});
      out.edge_refs.push_back(s < domain.segment_markers.size() ? domain.segment_markers[s] : 0);
    }
  out.ct = constrained_delaunay(packing.points, out.e2v, domain.holes, true);
  improve(out, packing, flips, smooth_spacing, smooth);
  return out;
}

// The triangulation's mesh, without references (finish() adds them).
Mesh mesh_of(Triangulated&& t, const Domain& domain) {
  Mesh mesh;
  mesh.source = domain.source;
  mesh.vertices = std::move(t.ct.tri.vertices);
  mesh.t2v = std::move(t.ct.tri.t2v);
  mesh.e2v = std::move(t.e2v);
  mesh.edge_refs = std::move(t.edge_refs);
  return mesh;
}

}  // namespace

PreparedDomain prepare(const Domain& input, const MetricField* metric, const PrepareOptions& options,
                       const SpacingOptions& spacing, double boundary_length, const Executor* executor) {
  const auto t0 = std::chrono::steady_clock::now();
  PreparedDomain r;
  validate_domain(input);
  r.domain = input;
  if (options.merge_collinear) r.merged_vertices = merge_collinear_segments(r.domain);
  if (options.resample_curves && metric) {
    // The curves are resampled in the numerical metric, clamped as the spacing will clamp it: the
    // lfs of a fine polyline is the polyline's own resolution, which is what resampling removes.
    const FunctionField clamped([&](const Vec2& p) { return ControlSpacing::clamp(metric->at(p), spacing); },
                                "clamped metric");
    CurveOptions co = options.curves;
    co.boundary_length = boundary_length;
    Domain first = r.domain;
    const CurveReport first_report = resample_curves(first, clamped, co);
    if (first_report.applied) {
      // Again in the control spacing of that domain (numerical metric n its lfs, graded), which is
      // the spacing the mesh will follow.
      SpacingOptions provisional_options = spacing;
      provisional_options.report_input = false;  // it only shapes the curves
      const ControlSpacing provisional(first, metric, provisional_options, executor);
      r.curves = resample_curves(r.domain, provisional, co);
      // The sizes that the tolerance asked for on the first chords shaped the provisional spacing,
      // and so the final chords: the final spacing keeps them, or it would be coarser than the
      // chords where the curve bends.
      if (r.curves.applied)
        r.domain.size_points.insert(r.domain.size_points.end(), first.size_points.begin(), first.size_points.end());
    } else {
      r.curves = first_report;
      r.domain = std::move(first);  // as given, but with its curves named (resample_curves)
    }
  }
  r.seconds = seconds_since(t0);
  return r;
}

std::size_t point_budget(const SpacingOptions& spacing, const BiteOptions& bite) {
  return std::min<std::size_t>(bite.max_points, static_cast<std::size_t>(4.0 * spacing.max_vertices) + 1000);
}

PackingMesh triangulate(const Domain& domain, Packing&& packing_in, const MetricField& spacing,
                        const TriangulateOptions& options, const TriangulateConstraints& constraints) {
  const auto t0 = std::chrono::steady_clock::now();
  Packing packing = std::move(packing_in);
  PackingMesh out;
  double flip_seconds = 0.0, gap_seconds = 0.0;
  auto check_stop = [&] {
    if (options.stop && options.stop->load()) throw Cancelled("stopped between meshing passes at the caller's request");
  };
  // Gap filling needs a triangulation to find the long edges: triangulate, fill, and again, until
  // nothing is added; the last triangulation also smooths.
  for (int pass = 0; pass < options.gaps.max_passes; ++pass) {
    check_stop();
    const Triangulated trial = triangulate_once(domain, packing, options.flips);
    flip_seconds += trial.flip_seconds;
    const auto tg = std::chrono::steady_clock::now();
    const std::size_t added = fill_gaps(packing, domain, spacing, trial.ct.tri.t2v, options.gaps, constraints.frozen_segments);
    gap_seconds += seconds_since(tg);
    if (added == 0) break;
    out.gap_points += added;
    ++out.gap_passes;
  }
  check_stop();
  Triangulated last = triangulate_once(domain, packing, options.flips, &spacing, options.smooth);
  flip_seconds += last.flip_seconds;
  // Smoothing trades lengths for shapes, and biting measures an edge in its ends' metrics (Def
  // 4.1), which miss how the metric turns between them: the smoothed triangulation still has short
  // edges, and a few long ones. Each round collapses the short ones and fills the long ones on the
  // smoothed positions, then triangulates and smooths again (docs/conformity.md, "Collapse").
  for (int round = 0; round < options.collapse.rounds && options.collapse.min_length != 0.0; ++round) {
    check_stop();
    packing.points = last.ct.tri.vertices;  // vertex i is packing point i
    if (!last.metrics.empty()) packing.metrics = last.metrics;
    const auto tc = std::chrono::steady_clock::now();
    GapOptions round_gaps = options.gaps;
    round_gaps.min_distance = std::min(round_gaps.min_distance, options.collapse.gap_min_distance);
    const std::size_t added = fill_gaps(packing, domain, spacing, last.ct.tri.t2v, round_gaps, constraints.frozen_segments);
    std::size_t collapsed = 0;
    if (added > 0) {  // new points: triangulate again
      collapsed = collapse_short_edges(packing, domain, spacing, last.ct.tri.t2v, options.collapse).collapsed;
      gap_seconds += seconds_since(tc);
      const SmoothReport before = last.smoothing;
      last = triangulate_once(domain, packing, options.flips, &spacing, options.smooth);
      flip_seconds += last.flip_seconds;
      last.smoothing.moves += before.moves;
      last.smoothing.passes += before.passes;
      last.smoothing.seconds += before.seconds;
    } else {  // collapses only: in place, and flips from the stars that changed
      const std::vector<EdgeCollapse> plan =
          plan_edge_collapses(packing, domain, spacing, last.ct.tri.t2v, options.collapse);
      if (plan.empty()) {
        gap_seconds += seconds_since(tc);
        break;
      }
      collapsed = plan.size();
      std::vector<std::array<std::uint32_t, 2>> edges;
      std::vector<Vec2> to;
      for (const EdgeCollapse& c : plan) {
        edges.push_back({c.kept, c.gone});
        to.push_back(c.to);
        packing.metrics[c.kept] = c.metric;
      }
      const CollapsedTriangulation changed = collapse_edges(last.ct, edges, to);
      const std::vector<std::uint32_t>& index = changed.vertex_index;
      static_assert(Triangulation::kNone == Packing::kRemoved);
      packing.remove_points(index);  // free points: never on a chain
      packing.points = last.ct.tri.vertices;
      for (auto& e : last.e2v) e = {index[e[0]], index[e[1]]};
      gap_seconds += seconds_since(tc);
      const double flips_before = last.flip_seconds;
      improve(last, packing, options.flips, &spacing, options.smooth, changed.touched);
      flip_seconds += last.flip_seconds - flips_before;
    }
    out.gap_points += added;
    out.collapsed_points += collapsed;
    // Another round only where this one changed much (a turning or graded metric): on a uniform
    // metric a few points in a thousand change.
    if (static_cast<double>(added + collapsed) < options.collapse.further_rounds_above * static_cast<double>(packing.size()))
      break;
  }
  out.flips = last.flips;
  out.smoothing = last.smoothing;
  out.t2t = std::move(last.ct.tri.t2t);
  out.t2c = std::move(last.ct.t2c);
  out.metrics = last.metrics.empty() ? std::move(packing.metrics) : std::move(last.metrics);
  out.mesh = mesh_of(std::move(last), domain);
  out.kind = std::move(packing.kind);
  out.entity = std::move(packing.entity);
  packing = Packing{};  // its points are in the mesh now
  out.flip_seconds = flip_seconds;
  out.gap_seconds = gap_seconds;
  out.triangulation_seconds = seconds_since(t0) - flip_seconds - gap_seconds - out.smoothing.seconds;
  return out;
}

std::vector<std::uint32_t> region_seeds(const Mesh& mesh, std::span<const Domain::Region> regions) {
  constexpr std::uint32_t kNone = Triangulation::kNone;
  std::vector<std::uint32_t> by_x(regions.size());
  std::iota(by_x.begin(), by_x.end(), 0u);
  std::sort(by_x.begin(), by_x.end(), [&](std::uint32_t a, std::uint32_t b) {
    return regions[a].point.x() != regions[b].point.x() ? regions[a].point.x() < regions[b].point.x() : a < b;
  });
  std::vector<std::uint32_t> seed(regions.size(), kNone);
  for (std::uint32_t t = 0; t < mesh.t2v.size(); ++t) {
    const auto& v = mesh.t2v[t];
    const Vec2 &a = mesh.vertices[v[0]], &b = mesh.vertices[v[1]], &c = mesh.vertices[v[2]];
    const double x0 = std::min({a.x(), b.x(), c.x()}), x1 = std::max({a.x(), b.x(), c.x()});
    auto it = std::lower_bound(by_x.begin(), by_x.end(), x0, [&](std::uint32_t r, double x) { return regions[r].point.x() < x; });
    for (; it != by_x.end() && regions[*it].point.x() <= x1; ++it) {
      const Vec2& p = regions[*it].point;
      if (seed[*it] == kNone && orient2d(a, b, p) >= 0 && orient2d(b, c, p) >= 0 && orient2d(c, a, p) >= 0) seed[*it] = t;
    }
  }
  return seed;
}

namespace {

// Domain::regions as triangle references: each region point's tag on every triangle that can be
// reached from the triangle holding it without crossing a constrained edge (a segment's chain).
// A triangle that no region point reaches keeps 0; where two region points fall in one region,
// the first one's tag wins. Point location: the region points sorted by x, each triangle's x range
// looked up, exact orient2d on the hits.
void tag_regions(Mesh& mesh, std::span<const std::array<std::uint32_t, 3>> t2t,
                 std::span<const std::array<std::uint8_t, 3>> t2c, std::span<const Domain::Region> regions) {
  constexpr std::uint32_t kNone = Triangulation::kNone;
  const std::size_t nt = mesh.t2v.size();
  // Every tag 0 (a .mesh whose triangles carry no reference): the flood would write the zeros the
  // references already hold.
  if (nt == 0 || std::all_of(regions.begin(), regions.end(), [](const Domain::Region& r) { return r.tag == 0; })) return;
  if (t2t.size() != nt || t2c.size() != nt) throw InternalError("region tags need the triangles' neighbours");
  const std::vector<std::uint32_t> seed = region_seeds(mesh, regions);
  std::vector<std::uint8_t> done(nt, 0);
  std::vector<std::uint32_t> stack;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    if (seed[r] == kNone || done[seed[r]]) continue;
    stack.assign(1, seed[r]);
    done[seed[r]] = 1;
    while (!stack.empty()) {
      const std::uint32_t t = stack.back();
      stack.pop_back();
      mesh.triangle_refs[t] = regions[r].tag;
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t u = t2t[t][i];
        if (u == kNone || t2c[t][i] != 0 || done[u]) continue;
        done[u] = 1;
        stack.push_back(u);
      }
    }
  }
}

}  // namespace

Mesh finish(PackingMesh& pm, const Domain& domain, std::size_t input_vertices, bool tag) {
  Mesh mesh = std::move(pm.mesh);
  pm.mesh = Mesh{};
  mesh.triangle_refs.assign(mesh.t2v.size(), 0);
  if (tag) tag_regions(mesh, pm.t2t, pm.t2c, domain.regions);
  mesh.vertex_refs.assign(mesh.vertices.size(), 0);
  constexpr std::uint32_t kNone = Triangulation::kNone;
  std::vector<std::uint32_t> point_of(domain.required_vertices.empty() ? 0 : input_vertices, kNone);
  for (std::size_t i = 0; i < pm.kind.size(); ++i) {
    const std::int32_t e = pm.entity[i];
    if (e < 0) continue;
    const auto u = static_cast<std::size_t>(e);
    if (pm.kind[i] == PointKind::kVertex) {
      if (u < domain.vertex_markers.size()) mesh.vertex_refs[i] = domain.vertex_markers[u];
      if (u >= input_vertices) continue;  // a seam's junction: no corner of the input
      mesh.corners.push_back(static_cast<std::uint32_t>(i));
      if (u < point_of.size()) point_of[u] = static_cast<std::uint32_t>(i);
    } else if (u < domain.segment_markers.size()) {
      mesh.vertex_refs[i] = domain.segment_markers[u];
    }
  }
  for (const std::uint32_t v : domain.required_vertices)
    if (v < point_of.size() && point_of[v] != kNone) mesh.required_vertices.push_back(point_of[v]);
  // A required segment's edge joins the protection points of its two vertices (nothing is placed
  // on it): that edge of e2v is a required edge of the mesh.
  if (!domain.required_segments.empty()) {
    std::set<std::pair<std::int32_t, std::int32_t>> required;
    for (std::size_t s = 0; s < domain.segments.size(); ++s)
      if (domain.segment_required(s)) {
        const auto [a, b] = domain.segments[s];
        required.insert(std::minmax(static_cast<std::int32_t>(a), static_cast<std::int32_t>(b)));
      }
    for (std::size_t e = 0; e < mesh.e2v.size(); ++e) {
      const auto [a, b] = mesh.e2v[e];
      if (pm.kind[a] == PointKind::kVertex && pm.kind[b] == PointKind::kVertex &&
          required.count(std::minmax(pm.entity[a], pm.entity[b])))
        mesh.required_edges.push_back(static_cast<std::uint32_t>(e));
    }
  }
  return mesh;
}

QualityReport measure(const Mesh& mesh, const MetricField& spacing, std::span<const Metric> vertex_metrics,
                      const Executor* executor) {
  return measure_quality(mesh.vertices, mesh.t2v, spacing, executor, vertex_metrics);
}

Result conclude(PreparedDomain&& prepared, const ControlSpacing& spacing, const MetricField* input, const Domain* marked,
                PackingMesh&& pm, const BiteStats& biting, const Timings& timings, const Options& options,
                const Executor* executor) {
  Result r;
  r.timings = timings;
  r.mesh = finish(pm, marked ? *marked : prepared.domain, prepared.domain.vertices.size());
  r.spacing = spacing.report();
  r.biting = biting;
  r.flips = pm.flips;
  r.smoothing = pm.smoothing;
  r.collapsed_points = pm.collapsed_points;
  r.gap_points = pm.gap_points;
  r.gap_passes = pm.gap_passes;
  r.merged_vertices = prepared.merged_vertices;
  r.curves = prepared.curves;
  r.domain = std::move(prepared.domain);
  std::vector<Metric> vertex_metrics = std::move(pm.metrics);  // the spacing at every vertex
  pm = PackingMesh{};  // free the adjacency before the quality pass
  if (options.measure) {
    if (options.progress) options.progress("quality", 0.0);
    const auto t0 = std::chrono::steady_clock::now();
    r.spacing_quality = measure(r.mesh, spacing, vertex_metrics, executor);
    vertex_metrics = std::vector<Metric>{};
    // The headline: the field as the user gave it, evaluated at the vertices and barycentres as
    // `bitemesh quality` does, so that the two agree on the same mesh and metric.
    r.quality = input ? measure(r.mesh, *input, {}, executor) : r.spacing_quality;
    r.timings.quality = seconds_since(t0);
  }
  return r;
}

namespace detail {

Mesh triangulate_packing(const Domain& domain, const Packing& packing, const FlipOptions& flips) {
  PackingMesh pm;
  Triangulated t = triangulate_once(domain, packing, flips);
  pm.t2t = std::move(t.ct.tri.t2t);
  pm.t2c = std::move(t.ct.t2c);
  pm.mesh = mesh_of(std::move(t), domain);
  pm.kind = packing.kind;
  pm.entity = packing.entity;
  return finish(pm, domain, domain.vertices.size());
}

}  // namespace detail
}  // namespace bitemesh
