// SPDX-License-Identifier: BSD-3-Clause
// What a partitioned run computes across its pieces (piece_report.hpp).
#include "piece_report.hpp"

#include <algorithm>
#include <numeric>
#include <array>
#include <string>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/pipeline.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "bitemesh/core/storage.hpp"
#include "bitemesh/core/triangulation/metric_flips.hpp"
#include "bitemesh/core/triangulation/triangulation.hpp"
#include "wire.hpp"

namespace bitemesh::parallel {
namespace {

// The counts reduce_counts() combines, in one flat record.
struct Counts {
  std::uint64_t collapsed = 0, gap_points = 0, flips = 0, moves = 0;
  std::uint64_t stitch_flips = 0, stitch_moves = 0, seam_edges = 0;
  std::int32_t gap_passes = 0, flip_passes = 0, smoothing_passes = 0, converged = 1;
};

// One measure of the piece: its tally and its edges of one triangle.
struct Measured {
  QualityTally tally;
  std::vector<OpenEdge> open;
};

// With `keep`, out gets the per-triangle arrays (only the input metric's are written out).
Measured measure_one(const MeshPiece& piece, const MetricField& field, std::span<const Metric> vm,
                     std::span<const std::uint64_t> ids, const Executor* executor, bool keep, QualityReport& out) {
  const Mesh& mesh = piece.mesh;
  Measured m;
  m.tally = tally_edges(mesh.vertices, mesh.t2v, vm, executor, ids, &m.open);
  if (keep) {
    out.quality.resize(mesh.t2v.size());
    out.nonconformity.resize(mesh.t2v.size());
  }
  m.tally.add(tally_triangles(mesh.vertices, mesh.t2v, field, vm, out.quality, out.nonconformity, executor));
  return m;
}

// Rank 0's sum of every process's measure: each edge that two pieces hold is taken once.
QualityTally combine(std::vector<Measured>& all, std::uint64_t vertices) {
  QualityTally total;
  std::vector<OpenEdge> open;
  for (Measured& m : all) {
    total.add(m.tally);
    open.insert(open.end(), m.open.begin(), m.open.end());
    m.open = {};
  }
  std::sort(open.begin(), open.end(), [](const OpenEdge& x, const OpenEdge& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  for (std::size_t i = 0; i < open.size();) {
    std::size_t e = i + 1;
    while (e < open.size() && open[e].a == open[i].a && open[e].b == open[i].b) ++e;
    if (e - i > 2)
      throw InternalError("partitioned report: the edge (" + std::to_string(open[i].a) + ", " + std::to_string(open[i].b) +
                          ") is open in more than two pieces");
    if (e - i == 2) {
      if (open[i].length != open[i + 1].length)
        throw InternalError("partitioned report: two pieces measure the edge (" + std::to_string(open[i].a) + ", " +
                            std::to_string(open[i].b) + ") differently");
      total.remove_duplicate_edge(open[i].length);
    }
    i = e;
  }
  total.vertices = vertices;
  return total;
}

}  // namespace

void reduce_counts(Result& r, ParallelReport& rep, const PartTransport& transport) {
  Counts c;
  c.collapsed = r.collapsed_points;
  c.gap_points = r.gap_points;
  c.flips = r.flips.flips;
  c.moves = r.smoothing.moves;
  c.stitch_flips = rep.stitch_flips;
  c.stitch_moves = rep.stitch_moves;
  c.seam_edges = rep.seam_edges;
  c.gap_passes = r.gap_passes;
  c.flip_passes = r.flips.passes;
  c.smoothing_passes = r.smoothing.passes;
  c.converged = r.flips.converged ? 1 : 0;
  std::vector<std::byte> mine;
  wire::Writer(mine).value(c);
  const std::vector<std::vector<std::byte>> all = transport.gather(std::move(mine));
  if (all.empty()) return;  // not rank 0
  Counts t;
  for (const std::vector<std::byte>& m : all) {
    wire::Reader rd(m);
    const auto x = rd.value<Counts>();
    t.collapsed += x.collapsed;
    t.gap_points += x.gap_points;
    t.flips += x.flips;
    t.moves += x.moves;
    t.stitch_flips += x.stitch_flips;
    t.stitch_moves += x.stitch_moves;
    t.seam_edges += x.seam_edges;
    t.gap_passes = std::max(t.gap_passes, x.gap_passes);
    t.flip_passes = std::max(t.flip_passes, x.flip_passes);
    t.smoothing_passes = std::max(t.smoothing_passes, x.smoothing_passes);
    t.converged = t.converged && x.converged;
  }
  r.collapsed_points = t.collapsed;
  r.gap_points = t.gap_points;
  r.flips.flips = t.flips;
  r.smoothing.moves = t.moves;
  rep.stitch_flips = t.stitch_flips;
  rep.stitch_moves = t.stitch_moves;
  rep.seam_edges = t.seam_edges;
  r.gap_passes = t.gap_passes;
  r.flips.passes = t.flip_passes;
  r.smoothing.passes = t.smoothing_passes;
  r.flips.converged = t.converged != 0;
}

namespace {

// A side of a piece's triangle that no other triangle of the piece has, and no constraint: the
// whole mesh's edge between this piece and another. The triangle (its id in the whole mesh) is
// (r, p, q), the side pq; a < b are the ids of p and q.
struct InterfaceSide {
  std::uint64_t a = 0, b = 0, triangle = 0;
  std::array<std::array<double, 2>, 3> x;  // p, q, r (plain arrays: the record is sent as bytes)
  std::array<std::array<double, 4>, 3> m;  // their metrics, row by row
  InterfaceSide() = default;
  InterfaceSide(std::uint64_t a_, std::uint64_t b_, std::uint64_t t, const std::array<Vec2, 3>& at,
                const std::array<Metric, 3>& metric)
      : a(a_), b(b_), triangle(t) {
    for (int k = 0; k < 3; ++k) {
      x[k] = {at[k].x(), at[k].y()};
      m[k] = {metric[k](0, 0), metric[k](0, 1), metric[k](1, 0), metric[k](1, 1)};
    }
  }
  Vec2 point(int k) const { return {x[k][0], x[k][1]}; }
  Metric metric(int k) const {
    Metric out;
    out << m[k][0], m[k][1], m[k][2], m[k][3];
    return out;
  }
};

}  // namespace

void count_pieces_rho_delaunay(const MeshPiece& piece, std::span<const std::array<std::uint32_t, 3>> t2t,
                               std::span<const std::array<std::uint8_t, 3>> t2c, std::span<const Metric> metrics, double rho,
                               const PartTransport& transport, FlipReport& flips) {
  const Mesh& mesh = piece.mesh;
  auto id = [&](std::uint32_t v) { return piece_vertex_id(piece, v); };
  // As count_rho_delaunay_edges(): each edge from its lower triangle (the piece's triangles are a
  // run of the whole mesh's, in order, so local order is the whole mesh's).
  std::uint64_t interior = 0, delaunay = 0;
  std::vector<InterfaceSide> sides;
  for (std::uint32_t t = 0; t < mesh.t2v.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t r = mesh.t2v[t][i], p = mesh.t2v[t][(i + 1) % 3], q = mesh.t2v[t][(i + 2) % 3];
      const std::uint32_t u = t2t[t][i];
      if (u != Triangulation::kNone && u < t) continue;
      if (t2c[t][i]) continue;
      if (u == Triangulation::kNone) {
        sides.emplace_back(std::min(id(p), id(q)), std::max(id(p), id(q)), piece.first_triangle + t,
                           std::array<Vec2, 3>{mesh.vertices[p], mesh.vertices[q], mesh.vertices[r]},
                           std::array<Metric, 3>{metrics[p], metrics[q], metrics[r]});
        continue;
      }
      int j = 0;
      while (j < 3 && t2t[u][j] != t) ++j;
      if (j == 3) throw InternalError("partitioned census: a triangle's neighbour does not have it as a neighbour");
      const std::uint32_t s = mesh.t2v[u][j];
      ++interior;
      delaunay += rho_delaunay_edge(mesh.vertices[p], mesh.vertices[q], mesh.vertices[r], mesh.vertices[s], metrics[p], metrics[q],
                                    metrics[r], metrics[s], rho);
    }
  std::vector<std::byte> mine;
  wire::Writer w(mine);
  w.value(interior);
  w.value(delaunay);
  w.array(sides);
  const std::vector<std::vector<std::byte>> all = transport.gather(std::move(mine));
  flips.interior_edges = interior;
  flips.rho_delaunay_edges = delaunay;
  if (all.empty()) return;  // not rank 0: the piece's own edges only
  interior = delaunay = 0;
  sides.clear();
  for (const std::vector<std::byte>& message : all) {
    wire::Reader rd(message);
    interior += rd.value<std::uint64_t>();
    delaunay += rd.value<std::uint64_t>();
    std::vector<InterfaceSide> more;
    rd.array(more);
    sides.insert(sides.end(), more.begin(), more.end());
  }
  // A side that two pieces hold is an edge of the whole mesh between them, counted from its lower
  // triangle; one that only one piece holds is on the boundary (another piece's constrained edge).
  std::sort(sides.begin(), sides.end(), [](const InterfaceSide& x, const InterfaceSide& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.triangle < y.triangle;
  });
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t e = i + 1;
    while (e < sides.size() && sides[e].a == sides[i].a && sides[e].b == sides[i].b) ++e;
    if (e - i > 2) throw InternalError("partitioned census: an edge on more than two pieces' triangles");
    if (e - i == 2) {
      const InterfaceSide &lo = sides[i], &hi = sides[i + 1];
      ++interior;
      delaunay += rho_delaunay_edge(lo.point(0), lo.point(1), lo.point(2), hi.point(2), lo.metric(0), lo.metric(1),
                                    lo.metric(2), hi.metric(2), rho);
    }
    i = e;
  }
  flips.interior_edges = interior;
  flips.rho_delaunay_edges = delaunay;
}

namespace {

struct ComponentSide {  // a side between pieces: its ends' ids (a < b) and its triangle's component
  std::uint64_t a = 0, b = 0;
  std::uint32_t component = 0;
};
struct Seed {  // a region point's lowest triangle in a piece (kNoSeed: none holds it)
  std::uint64_t triangle = 0;
  std::uint32_t component = 0;
};
constexpr std::uint64_t kNoSeed = ~std::uint64_t{0};

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

void tag_piece_regions(MeshPiece& piece, std::span<const std::array<std::uint32_t, 3>> t2t,
                       std::span<const std::array<std::uint8_t, 3>> t2c, std::span<const Domain::Region> regions,
                       const PartTransport& transport) {
  Mesh& mesh = piece.mesh;
  const std::size_t nt = mesh.t2v.size();
  mesh.triangle_refs.assign(nt, 0);
  if (std::all_of(regions.begin(), regions.end(), [](const Domain::Region& r) { return r.tag == 0; })) return;
  constexpr std::uint32_t kNone = Triangulation::kNone;
  // The piece's components: finish()'s flood, from every triangle.
  std::vector<std::uint32_t> component(nt, kNone), stack;
  std::uint32_t components = 0;
  for (std::uint32_t t0 = 0; t0 < nt; ++t0) {
    if (component[t0] != kNone) continue;
    component[t0] = components;
    stack.assign(1, t0);
    while (!stack.empty()) {
      const std::uint32_t t = stack.back();
      stack.pop_back();
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t u = t2t[t][i];
        if (u == kNone || t2c[t][i] != 0 || component[u] != kNone) continue;
        component[u] = components;
        stack.push_back(u);
      }
    }
    ++components;
  }
  std::vector<Seed> seeds;
  for (const std::uint32_t t : region_seeds(mesh, regions))
    seeds.push_back(t == kNone ? Seed{kNoSeed, 0} : Seed{piece.first_triangle + t, component[t]});
  std::vector<ComponentSide> sides;
  for (std::uint32_t t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i)
      if (t2t[t][i] == kNone && t2c[t][i] == 0) {
        const std::uint64_t p = piece_vertex_id(piece, mesh.t2v[t][(i + 1) % 3]), q = piece_vertex_id(piece, mesh.t2v[t][(i + 2) % 3]);
        sides.push_back({std::min(p, q), std::max(p, q), component[t]});
      }
  std::vector<std::byte> mine;
  wire::Writer w(mine);
  w.value(components);
  w.array(seeds);
  w.array(sides);
  const std::vector<std::vector<std::byte>> all = transport.gather(std::move(mine));
  // Rank 0: the components of every piece as one list, joined across the sides two pieces hold;
  // each joined set takes the tag of the first region whose seed is in it.
  std::vector<std::vector<std::byte>> to(static_cast<std::size_t>(transport.size()));
  if (!all.empty()) {
    std::vector<std::uint32_t> first(all.size() + 1, 0);
    std::vector<Seed> best(regions.size(), Seed{kNoSeed, 0});
    struct Side {
      ComponentSide side;
      std::uint32_t node;
    };
    std::vector<Side> all_sides;
    for (std::size_t r = 0; r < all.size(); ++r) {
      wire::Reader rd(all[r]);
      first[r + 1] = first[r] + rd.value<std::uint32_t>();
      std::vector<Seed> their_seeds;
      std::vector<ComponentSide> their_sides;
      rd.array(their_seeds);
      rd.array(their_sides);
      if (their_seeds.size() != regions.size() || !rd.done())
        throw InternalError("partitioned regions: a piece's message does not fit the regions");
      for (std::size_t k = 0; k < regions.size(); ++k)
        if (their_seeds[k].triangle < best[k].triangle) best[k] = {their_seeds[k].triangle, first[r] + their_seeds[k].component};
      for (const ComponentSide& c : their_sides) all_sides.push_back({c, first[r] + c.component});
    }
    std::vector<std::uint32_t> parent(first.back());
    std::iota(parent.begin(), parent.end(), 0u);
    std::sort(all_sides.begin(), all_sides.end(), [](const Side& x, const Side& y) {
      return x.side.a != y.side.a ? x.side.a < y.side.a : x.side.b < y.side.b;
    });
    for (std::size_t i = 0; i + 1 < all_sides.size(); ++i)
      if (all_sides[i].side.a == all_sides[i + 1].side.a && all_sides[i].side.b == all_sides[i + 1].side.b)
        parent[find_root(parent, all_sides[i].node)] = find_root(parent, all_sides[i + 1].node);
    std::vector<int> tag(parent.size(), 0);
    std::vector<std::uint8_t> done(parent.size(), 0);
    for (std::size_t k = 0; k < regions.size(); ++k) {
      if (best[k].triangle == kNoSeed) continue;
      const std::uint32_t root = find_root(parent, best[k].component);
      if (done[root]) continue;
      done[root] = 1;
      tag[root] = regions[k].tag;
    }
    for (std::size_t r = 0; r < all.size(); ++r) {
      std::vector<int> tags;
      for (std::uint32_t c = first[r]; c < first[r + 1]; ++c) tags.push_back(tag[find_root(parent, c)]);
      wire::Writer(to[r]).array(tags);
    }
  }
  const std::vector<std::vector<std::byte>> from = transport.all_to_all(std::move(to));
  std::vector<int> tags;
  wire::Reader rd(from[0]);
  rd.array(tags);
  if (tags.size() != components || !rd.done()) throw InternalError("partitioned regions: the tags do not fit the piece's components");
  for (std::uint32_t t = 0; t < nt; ++t) mesh.triangle_refs[t] = tags[component[t]];
}

void measure_pieces(const MeshPiece& piece, std::vector<Metric>&& spacing_metrics, const ControlSpacing& spacing,
                    const MetricField* input, std::uint64_t vertices, const Executor* executor,
                    const PartTransport& transport, Result& r) {
  const std::size_t n = piece.mesh.vertices.size();
  if (spacing_metrics.size() != n)
    throw InternalError("partitioned report: " + std::to_string(spacing_metrics.size()) + " spacing metrics for " +
                        std::to_string(n) + " vertices");
  std::vector<std::uint64_t> ids(n);  // the whole mesh's
  for (std::size_t i = 0; i < n; ++i) ids[i] = piece_vertex_id(piece, static_cast<std::uint32_t>(i));
  // One measure at a time, each with its vertex metrics alone (32 bytes a vertex): at 1.28M
  // triangles a piece, the spacing's per-triangle arrays and both measures' metrics held together
  // were 36 % of a process's peak.
  std::vector<Measured> measures;
  measures.push_back(measure_one(piece, spacing, spacing_metrics, ids, executor, !input, r.spacing_quality));
  release_storage(spacing_metrics);
  if (input) {
    const std::vector<Metric> at_vertices = metrics_at(*input, piece.mesh.vertices, executor);
    measures.push_back(measure_one(piece, *input, at_vertices, ids, executor, true, r.quality));
  }
  std::vector<std::byte> mine;
  wire::Writer w(mine);
  for (const Measured& m : measures) {
    w.value(m.tally);
    w.array(m.open);
  }
  std::vector<std::vector<std::byte>> all = transport.gather(std::move(mine));
  std::vector<std::vector<Measured>> by_kind(measures.size());
  for (std::vector<std::byte>& message : all) {
    wire::Reader rd(message);
    for (std::vector<Measured>& kind : by_kind) {
      Measured m;
      m.tally = rd.value<QualityTally>();
      rd.array(m.open);
      kind.push_back(std::move(m));
    }
    if (!rd.done()) throw InternalError("partitioned report: a measure message is longer than its measures");
    message = {};
  }
  std::vector<QualityTally> totals;
  for (std::size_t k = 0; k < measures.size(); ++k)  // rank 0: the whole mesh's; elsewhere the piece's own
    totals.push_back(all.empty() ? measures[k].tally : combine(by_kind[k], vertices));
  totals[0].summarise(r.spacing_quality);
  if (input) {
    totals[1].summarise(r.quality);
  } else {  // the spacing is the metric: its per-triangle arrays are the headline's
    r.quality = std::move(r.spacing_quality);
    r.spacing_quality = QualityReport{};
    totals[0].summarise(r.spacing_quality);
  }
}

}  // namespace bitemesh::parallel
