// SPDX-License-Identifier: BSD-3-Clause
// Tests of the parallel layer (parallel/): the partition covers the domain exactly with valid
// subregions; the union of the subregions' packings is a packing across seams (brute force); the
// stitched mesh is valid, has no seam constraint left, and is as good near the seams as away
// from them; the output is the same for 1, 2 and 8 threads; a failure inside a task reaches the
// caller typed.
#include "bitemesh/parallel/detail/bite_partitioned.hpp"
#include "bitemesh/parallel/generate.hpp"

#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <cmath>
#include <map>
#include <set>
#include <cstring>
#include <string>

#include "bitemesh/core/triangulation/cdt.hpp"
#include "fuzz_triangle.hpp"
#include "bitemesh/core/algebra/ellipse.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"
#include "bitemesh/core/triangulation/metric_flips.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "bitemesh/core/quality/quality.hpp"
#include "core/required_segments.hpp"
#include "core/test_util.hpp"

namespace bitemesh::parallel {
namespace {

using test::domain_area;

struct Case {
  const char* domain;
  const char* metric;
  int parts;
};
const Case kCases[] = {{"square", "aniso", 4}, {"naca0012", "wall", 8}, {"annulus", "aniso", 4}, {"lshape", "rotated", 4},
                       {"annulus", "wall", 6}};

struct Problem {
  Domain domain;
  std::unique_ptr<MetricField> metric;
  PreparedDomain prepared;
  std::unique_ptr<ControlSpacing> spacing;
  Options options;
  ParallelOptions po;
};

Problem problem(const Case& c) {
  Problem s;
  s.domain = builtin_domain(c.domain);
  s.metric = builtin_metric(c.metric, s.domain);
  s.prepared = prepare(s.domain, s.metric.get(), s.options.prepare, s.options.spacing, s.options.bite.boundary_length);
  s.spacing = std::make_unique<ControlSpacing>(s.prepared.domain, s.metric.get(), s.options.spacing);
  s.po.partition.parts = c.parts;
  return s;
}

TEST(Partition, SubregionsAreValidAndTileTheDomain) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.domain) + " / " + c.metric);
    const Problem s = problem(c);
    const Partition p = partition(s.prepared.domain, *s.spacing, s.po.partition);
    EXPECT_EQ(p.parts.size(), static_cast<std::size_t>(c.parts));
    EXPECT_NO_THROW(validate_domain(p.domain));
    // Every seam bounds exactly two subregions, every other segment exactly one.
    std::vector<int> uses(p.domain.segments.size(), 0);
    double area = 0.0;
    for (std::size_t k = 0; k < p.parts.size(); ++k) {
      std::vector<std::uint32_t> vm, sm;
      const Domain d = part_domain(p, k, vm, sm);
      ASSERT_NO_THROW(validate_domain(d)) << "part " << k;
      for (const std::uint32_t s2 : sm) ++uses[s2];
      area += domain_area(d);
      EXPECT_GE(p.parts[k].coherence, 0.0);
      EXPECT_LE(p.parts[k].coherence, 1.0 + 1e-12);
      EXPECT_GT(p.parts[k].estimated_vertices, 0.0);
    }
    for (std::size_t j = 0; j < uses.size(); ++j) EXPECT_EQ(uses[j], p.seam[j] ? 2 : 1) << "segment " << j;
    EXPECT_NEAR(area, domain_area(s.prepared.domain), 1e-12 * area);
  }
}

TEST(Partition, BalancedAndIndependentOfThreads) {
  // An isotropic metric on the square: the parts' estimated counts are within 25 % of each other
  // (cuts are nudged off earlier seams' junctions; measured 1.18).
  const Domain d = unit_square();
  const ExpressionField h = ExpressionField::isotropic("0.01");
  const ControlSpacing spacing(d, &h);
  PartitionOptions po;
  po.parts = 6;
  const Partition p = partition(d, spacing, po);
  ASSERT_EQ(p.parts.size(), 6u);
  double lo = 1e300, hi = 0;
  for (const Part& q : p.parts) lo = std::min(lo, q.estimated_vertices), hi = std::max(hi, q.estimated_vertices);
  EXPECT_LT(hi / lo, 1.25);
  // The thread count reaches the partition through the spacing (built on an executor in the
  // drivers): a spacing built on 4 threads gives the same seams and parts, to the bit.
  const test::ThreadExecutor threads;
  const ControlSpacing threaded(d, &h, {}, &threads);
  const Partition q = partition(d, threaded, po);
  ASSERT_EQ(q.parts.size(), p.parts.size());
  EXPECT_EQ(q.domain.vertices, p.domain.vertices);
  EXPECT_EQ(q.domain.segments, p.domain.segments);
  EXPECT_EQ(q.seam, p.seam);
  for (std::size_t k = 0; k < p.parts.size(); ++k) {
    EXPECT_EQ(q.parts[k].segments, p.parts[k].segments) << "part " << k;
    EXPECT_EQ(q.parts[k].estimated_vertices, p.parts[k].estimated_vertices) << "part " << k;
  }
  // The automatic K follows the size: estimate / points_per_part, rounded up.
  po.parts = 0;
  po.points_per_part = spacing.report().estimated_vertices / 3.5;
  EXPECT_EQ(partition(d, spacing, po).parts.size(), 4u);
}

// The union of all points is a packing: no point inside another's biting ellipse, across seams
// included (both ways, which is stronger than the sequential bite order asks).
// Each part's segment chains name its own points, in order along the segment, after the conflict
// resolution dropped and renumbered points (the pipeline fuzzer found stale chains).
void expect_chains_follow_their_segments(const PartitionedPacking& pp) {
  for (std::size_t k = 0; k < pp.parts.size(); ++k) {
    std::vector<std::uint32_t> vmap, smap;
    const Domain pd = part_domain(pp.partition, k, vmap, smap);
    const Packing& pk = pp.parts[k];
    ASSERT_EQ(pk.chain_offsets.size(), pd.segments.size() + 1);
    for (std::size_t sg = 0; sg < pd.segments.size(); ++sg) {
      const Vec2 &a = pd.vertices[pd.segments[sg][0]], &b = pd.vertices[pd.segments[sg][1]];
      double last = -1.0;
      for (std::uint32_t ci = pk.chain_offsets[sg]; ci < pk.chain_offsets[sg + 1]; ++ci) {
        ASSERT_LT(pk.chain_points[ci], pk.size());
        const Vec2 x = pk.points[pk.chain_points[ci]];
        const double u = (x - a).dot(b - a) / (b - a).squaredNorm();
        ASSERT_LT((a + u * (b - a) - x).norm(), 1e-12 * (b - a).norm()) << "part " << k << " segment " << sg;
        ASSERT_GT(u, last) << "part " << k << " segment " << sg;
        last = u;
      }
      ASSERT_NEAR(last, 1.0, 1e-12) << "part " << k << " segment " << sg;
    }
  }
}

TEST(Parallel, UnionOfSubregionPackingsIsAPacking) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.domain) + " / " + c.metric);
    const Problem s = problem(c);
    const PartitionedPacking pp = bite_partitioned(s.prepared.domain, *s.spacing, s.options, s.po);
    std::vector<Ellipse> ell;
    std::vector<int> owner;
    for (std::size_t i = 0; i < pp.protection.size(); ++i) {
      ell.push_back(pp.protection.ellipse(i));
      owner.push_back(-1);
    }
    for (std::size_t k = 0; k < pp.parts.size(); ++k)
      for (std::size_t i = pp.fixed[k].size(); i < pp.parts[k].size(); ++i) {
        ell.push_back(pp.parts[k].ellipse(i));
        owner.push_back(static_cast<int>(k));
      }
    ASSERT_GT(ell.size(), 800u);  // 896 on the smallest case, annulus / aniso
    std::size_t across = 0;
    double worst_reverse = 1e300;
    for (std::size_t i = 0; i < ell.size(); ++i)
      for (std::size_t j = i + 1; j < ell.size(); ++j) {
        if (owner[i] == owner[j] && owner[i] >= 0) continue;  // within one part: the biter's own tests
        if (owner[i] < 0 && owner[j] < 0) continue;           // protection: the biter's own tests
        const double lj = ellipse_level(ell[i], ell[j].centre), li = ellipse_level(ell[j], ell[i].centre);
        if (owner[i] != owner[j] && owner[i] >= 0 && owner[j] >= 0 && lj < 4.0) ++across;
        // A subregion's point is outside every protection ellipse (it was bitten after them) ...
        // ... and a point of a later subregion is outside the ellipses of an earlier one's: the
        // union is a packing in the order protection, part 0, part 1, ...
        ASSERT_GE(lj, 1.0 - 1e-9) << "point " << j << " of part " << owner[j] << " inside ellipse " << i << " (part "
                                  << owner[i] << ")";
        worst_reverse = std::min(worst_reverse, li);
      }
    EXPECT_GT(across, 0u);
    expect_chains_follow_their_segments(pp);
    // The other way round no packing holds (a later, larger ellipse may hold an earlier point),
    // but the seams must not make it worse than the biter does on its own: the smallest level of
    // an earlier point in a later ellipse, against the sequential packing of the same domain.
    const Packing whole = bite(s.prepared.domain, *s.spacing, s.options.bite);
    double sequential_reverse = 1e300;
    for (std::size_t j = 0; j < whole.size(); ++j) {
      const Ellipse ej = whole.ellipse(j);
      for (std::size_t i = 0; i < j; ++i)
        if (whole.kind[i] == PointKind::kInterior || whole.kind[j] == PointKind::kInterior)
          sequential_reverse = std::min(sequential_reverse, ellipse_level(ej, whole.points[i]));
    }
    std::printf("%s/%s: %zu points dropped; smallest level of an earlier point in a later ellipse %.3f (sequential %.3f)\n",
                c.domain, c.metric, pp.dropped, worst_reverse, sequential_reverse);
    // Measured (session 12): 0.919, 0.483, 0.356, 0.438, 0.583 sequential; the union the same but
    // on lshape/rotated, 0.042. There a part puts a point on the boundary x = 2 at y = 0.97778,
    // between the protection points at 0.96296 and 0.98148, whose scales protect_boundary()
    // shrank near the corner (2, 1): the gap between their ellipses is bitten, and the new,
    // larger ellipse holds the point at 0.98148. The sequential biter can do the same; it did not
    // on these cases. The floors catch a near-duplicate point (level 0) across a seam.
    EXPECT_GT(sequential_reverse, 0.3);
    EXPECT_GT(worst_reverse, 0.02);
  }
}

// The pipeline fuzzer's triangle (tests/fuzz/corpus/pipeline/crash-dropped-segment-point): three
// parts, and the conflict resolution drops a point of the last part that lies on a boundary
// segment. Its chain must lose it and renumber the rest, or the stitched mesh loses a piece of the
// boundary.
TEST(Parallel, DroppedSegmentPointsLeaveTheirChains) {
  const Domain d = test::fuzz_triangle();
  const FunctionField iso = test::fuzz_triangle_metric();
  Options o;
  ParallelOptions po;
  po.threads = 2;
  po.min_parallel_vertices = 0;
  po.partition.parts = 3;
  const PreparedDomain prepared = prepare(d, &iso, o.prepare, o.spacing, o.bite.boundary_length);
  const ControlSpacing spacing(prepared.domain, &iso, o.spacing);
  const PartitionedPacking pp = bite_partitioned(prepared.domain, spacing, o, po);
  ASSERT_GE(pp.dropped, 1u);  // else this case no longer tests the renumbering
  expect_chains_follow_their_segments(pp);
  const Result r = generate(d, &iso, o, po);
  const MeshCheck check = check_mesh(r.mesh.vertices, r.mesh.t2v, {}, test::pipeline_check(d, r));
  EXPECT_TRUE(check.ok) << check.problem;
}

struct SeamStats {
  double near_in_range = 0, away_in_range = 0, near_q = 0, away_q = 0;
  std::size_t near_edges = 0, near_triangles = 0;
};

// Quality within one ellipse of a seam against the rest.
SeamStats seam_stats(const Problem& s, const Result& r) {
  const Partition p = partition(s.prepared.domain, *s.spacing, s.po.partition);
  std::vector<std::array<Vec2, 2>> seams;
  for (std::size_t j = 0; j < p.domain.segments.size(); ++j)
    if (p.seam[j]) seams.push_back({p.domain.vertices[p.domain.segments[j][0]], p.domain.vertices[p.domain.segments[j][1]]});
  std::vector<std::uint8_t> near(r.mesh.vertices.size(), 0);
  for (std::size_t v = 0; v < near.size(); ++v) {
    const Vec2& x = r.mesh.vertices[v];
    const Metric m = s.spacing->at(x);
    for (const auto& [a, b] : seams) {
      const Vec2 e = b - a;
      const double u = std::clamp((x - a).dot(m * e) / e.dot(m * e), 0.0, 1.0);
      if (metric_length(m, x - a - u * e) <= 1.0) {
        near[v] = 1;
        break;
      }
    }
  }
  SeamStats st;
  std::size_t away_edges = 0, away_triangles = 0;
  const QualityReport& q = r.spacing_quality;  // the edges below are measured in the spacing too
  for (const auto& [a, b] : unique_edges(r.mesh.vertices.size(), r.mesh.t2v)) {
    const Vec2 &x = r.mesh.vertices[a], &y = r.mesh.vertices[b];
    const double l = edge_length(x, s.spacing->at(x), y, s.spacing->at(y));
    const bool in = l >= 1.0 / std::sqrt(2.0) && l <= std::sqrt(2.0);
    if (near[a] || near[b]) {
      ++st.near_edges;
      st.near_in_range += in;
    } else {
      ++away_edges;
      st.away_in_range += in;
    }
  }
  for (std::size_t t = 0; t < r.mesh.t2v.size(); ++t) {
    const auto& tv = r.mesh.t2v[t];
    if (near[tv[0]] || near[tv[1]] || near[tv[2]]) {
      ++st.near_triangles;
      st.near_q += q.quality[t];
    } else {
      ++away_triangles;
      st.away_q += q.quality[t];
    }
  }
  st.near_in_range /= static_cast<double>(st.near_edges);
  st.away_in_range /= static_cast<double>(away_edges);
  st.near_q /= static_cast<double>(st.near_triangles);
  st.away_q /= static_cast<double>(away_triangles);
  return st;
}

TEST(Parallel, StitchedMeshIsValidAndSeamless) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.domain) + " / " + c.metric);
    const Problem s = problem(c);
    ParallelReport rep;
    const Result r = generate(s.domain, s.metric.get(), s.options, s.po, &rep);
    EXPECT_EQ(rep.parts, c.parts);
    EXPECT_GT(rep.seam_edges, 0u);
    // Valid against the input: orientation, segments as unions of edges, the exact area.
    const Domain& d = s.prepared.domain;
    const MeshCheck check = check_mesh(r.mesh.vertices, r.mesh.t2v, {}, test::pipeline_check(s.domain, r));
    EXPECT_TRUE(check.ok) << check.problem;
    // The boundary edges are the input's only: no seam edge is left as a constraint (their lengths
    // add up to the boundary's).
    double boundary = 0, edges = 0;
    for (const auto& sg : d.segments) boundary += (d.vertices[sg[1]] - d.vertices[sg[0]]).norm();
    for (const auto& e : r.mesh.e2v) edges += (r.mesh.vertices[e[1]] - r.mesh.vertices[e[0]]).norm();
    EXPECT_NEAR(edges, boundary, 1e-10 * boundary);
    // Near the seams against the same region of the sequential mesh (where the metric may be harder
    // than on average), and against the rest of the parallel mesh.
    const SeamStats st = seam_stats(s, r);
    const SeamStats seq = seam_stats(s, bitemesh::generate(s.domain, s.metric.get(), s.options));
    std::printf("%s/%s: within one ellipse of a seam: %zu edges, %.4f in range (sequential %.4f, elsewhere %.4f); "
                "%zu triangles, Q %.4f (sequential %.4f, elsewhere %.4f)\n",
                c.domain, c.metric, st.near_edges, st.near_in_range, seq.near_in_range, st.away_in_range,
                st.near_triangles, st.near_q, seq.near_q, st.away_q);
    // Measured (in range near / sequential there / elsewhere): square/aniso 1.000/1.000/1.000,
    // naca0012/wall 0.999/1.000/0.999, annulus/aniso 0.984/1.000/0.997, lshape/rotated
    // 0.943/0.984/0.959, annulus/wall 0.995/0.999/0.994. A seam is protected like a boundary, and
    // costs what a boundary costs where the anisotropy turns (lshape/rotated).
    EXPECT_GT(st.near_triangles, 50u);
    EXPECT_GE(st.near_in_range, st.away_in_range - 0.03);
    EXPECT_GE(st.near_q, st.away_q - 0.03);
    EXPECT_GE(st.near_in_range, seq.near_in_range - 0.05);
    EXPECT_GE(st.near_q, seq.near_q - 0.03);
  }
}

std::string bytes_of(const Mesh& m) {
  std::string b;
  auto put = [&](const void* p, std::size_t n) { b.append(static_cast<const char*>(p), n); };
  for (const Vec2& v : m.vertices) put(v.data(), 2 * sizeof(double));
  for (const auto& t : m.t2v) put(t.data(), sizeof t);
  for (const auto& e : m.e2v) put(e.data(), sizeof e);
  for (const int r : m.edge_refs) put(&r, sizeof r);
  return b;
}

// The flip report's count of rho-locally-Delaunay edges (the parts' counts corrected over the
// stitched band) against a count over the whole final mesh.
TEST(Parallel, RhoDelaunayCountIsExact) {
  for (const Case& c : {kCases[1], kCases[3]}) {
    SCOPED_TRACE(std::string(c.domain) + " / " + c.metric);
    const Problem s = problem(c);
    const Result r = generate(s.domain, s.metric.get(), s.options, s.po);
    ConstrainedTriangulation ct;
    ct.tri.vertices = r.mesh.vertices;
    ct.tri.t2v = r.mesh.t2v;
    ct.tri.t2t.assign(r.mesh.t2v.size(), {Triangulation::kNone, Triangulation::kNone, Triangulation::kNone});
    ct.t2c.assign(r.mesh.t2v.size(), {0, 0, 0});
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<std::uint32_t, int>> open;
    std::set<std::pair<std::uint32_t, std::uint32_t>> boundary;
    for (const auto& e : r.mesh.e2v) boundary.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
    for (std::uint32_t t = 0; t < ct.tri.t2v.size(); ++t)
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t a = ct.tri.t2v[t][(i + 1) % 3], b = ct.tri.t2v[t][(i + 2) % 3];
        const std::pair<std::uint32_t, std::uint32_t> key{std::min(a, b), std::max(a, b)};
        ct.t2c[t][i] = boundary.count(key) ? 1 : 0;
        const auto it = open.find(key);
        if (it == open.end()) {
          open[key] = {t, i};
        } else {
          ct.tri.t2t[t][i] = it->second.first;
          ct.tri.t2t[it->second.first][it->second.second] = t;
        }
      }
    std::vector<Metric> metrics;
    for (const Vec2& v : r.mesh.vertices) metrics.push_back(s.spacing->at(v));
    FlipOptions count;
    count.max_passes = 0;
    const FlipReport full = metric_flips(ct, metrics, count);
    EXPECT_EQ(r.flips.interior_edges, full.interior_edges);
    EXPECT_EQ(r.flips.rho_delaunay_edges, full.rho_delaunay_edges);
    EXPECT_GT(full.rho_delaunay_edges, full.interior_edges * 9 / 10);
  }
}

// The quality report reads the metrics the pipeline kept with its vertices instead of evaluating
// the spacing again: they must be the spacing at the final positions (biting, gap filling, both
// smoothings, the stitch), or the report would drift. Checked against a report that evaluates the
// spacing itself, to the bit, on the parallel path and on the sequential one.
TEST(Parallel, QualityReportReadsTheSpacingAtTheFinalVertices) {
  for (const Case& c : kCases)
    for (const int parts : {c.parts, 1}) {
      SCOPED_TRACE(std::string(c.domain) + " / " + c.metric + ", parts " + std::to_string(parts));
      Problem s = problem(c);
      s.po.partition.parts = parts;
      const Result r = generate(s.domain, s.metric.get(), s.options, s.po);
      const QualityReport q = measure_quality(r.mesh.vertices, r.mesh.t2v, *s.spacing);
      // and the headline report is the preset's own, evaluated afresh (what `bitemesh quality` does)
      const QualityReport given = measure_quality(r.mesh.vertices, r.mesh.t2v, *s.metric);
      EXPECT_EQ(r.quality.edges_in_range, given.edges_in_range);
      EXPECT_EQ(r.quality.ideal_triangles, given.ideal_triangles);
      EXPECT_TRUE(r.quality.quality == given.quality);
      EXPECT_EQ(r.spacing_quality.edges, q.edges);
      EXPECT_EQ(r.spacing_quality.length_mean, q.length_mean);
      EXPECT_EQ(r.spacing_quality.length_min, q.length_min);
      EXPECT_EQ(r.spacing_quality.edges_in_range, q.edges_in_range);
      EXPECT_EQ(r.spacing_quality.efficiency_index, q.efficiency_index);
      EXPECT_EQ(r.spacing_quality.q_mean, q.q_mean);
      EXPECT_EQ(r.spacing_quality.q_min, q.q_min);
      EXPECT_EQ(r.spacing_quality.min_angle_deg, q.min_angle_deg);
      EXPECT_TRUE(r.spacing_quality.quality == q.quality);
      EXPECT_TRUE(r.spacing_quality.length_histogram == q.length_histogram);
    }
}

TEST(Parallel, SameMeshForAnyThreadCount) {
  for (const Case& c : {kCases[0], kCases[1], kCases[4]}) {
    SCOPED_TRACE(std::string(c.domain) + " / " + c.metric);
    Problem s = problem(c);
    std::string reference;
    for (const int threads : {1, 2, 8}) {
      s.po.threads = threads;
      const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
      const Result r = generate(s.domain, s.metric.get(), s.options, s.po);
      const std::string b = bytes_of(r.mesh);
      if (reference.empty()) reference = b;
      EXPECT_TRUE(b == reference) << threads << " threads gave another mesh";
    }
  }
}

// Meshes d in 4 parts on 1 and on 2 threads, runs check(result, threads) on each, and expects the
// same mesh from both.
template <class Check>
void in_four_parts_on_1_and_2_threads(const Domain& d, const MetricField& metric, Check&& check) {
  ParallelOptions po;
  po.partition.parts = 4;
  std::string reference;
  for (const int threads : {1, 2}) {
    po.threads = threads;
    ParallelReport rep;
    const Result r = generate(d, &metric, {}, po, &rep);
    ASSERT_EQ(rep.parts, 4);
    check(r, threads);
    const std::string b = bytes_of(r.mesh);
    if (reference.empty()) reference = b;
    EXPECT_TRUE(b == reference) << threads << " threads gave another mesh";
  }
}

// Region points tag the triangles on the parallel path too: the seams are constraints of the
// parts but not of the stitched mesh, so a region's tag floods across them; an inner square as an
// internal boundary keeps its own. The same tags on 1 and 2 threads.
TEST(Parallel, RegionTagsCrossSeamsAndStopAtSegments) {
  const FunctionField iso([](const Vec2&) { return metric_isotropic(0.01); });
  in_four_parts_on_1_and_2_threads(test::two_regions_domain(), iso, [](const Result& r, int threads) {
    for (std::size_t t = 0; t < r.mesh.t2v.size(); ++t) {
      const auto& v = r.mesh.t2v[t];
      const Vec2 c = (r.mesh.vertices[v[0]] + r.mesh.vertices[v[1]] + r.mesh.vertices[v[2]]) / 3.0;
      const bool in = c.x() > 0.3 && c.x() < 0.7 && c.y() > 0.3 && c.y() < 0.7;
      ASSERT_EQ(r.mesh.triangle_refs[t], in ? 22 : 11) << "triangle " << t << " on " << threads << " threads";
    }
  });
}

// Required segments on the parallel path: the cuts cross them only at an end, each part keeps
// them whole, and the stitched mesh lists them; the same mesh on 1 and 2 threads.
TEST(Parallel, RequiredSegmentsStayWholeAcrossParts) {
  const Domain d = test::required_segments_domain();
  const FunctionField iso([](const Vec2&) { return metric_isotropic(0.004); });
  in_four_parts_on_1_and_2_threads(d, iso, [&](const Result& r, int) {
    test::expect_required_segments_whole(d, r.mesh);
    const MeshCheck check = check_mesh(r.mesh.vertices, r.mesh.t2v, {});
    EXPECT_TRUE(check.ok) << check.problem;
    EXPECT_NEAR(test::triangles_area(r.mesh), 1.0, 1e-9);  // a missing triangle would be 1e-5
  });
}

TEST(Parallel, SmallProblemsTakeTheSequentialPath) {
  const Domain d = builtin_domain("naca0012");
  const auto metric = builtin_metric("wall", d);
  ParallelReport rep;
  const Result r = generate(d, metric.get(), {}, {}, &rep);
  const Result seq = bitemesh::generate(d, metric.get(), {});
  EXPECT_EQ(rep.parts, 1);
  EXPECT_TRUE(bytes_of(r.mesh) == bytes_of(seq.mesh));
}

TEST(Parallel, AFailureInsideATaskReachesTheCaller) {
  // The point budget runs out inside a subregion's biting task: the caller gets BudgetExceeded.
  Problem s = problem(kCases[1]);
  s.po.threads = 2;
  const PartitionedPacking pp = bite_partitioned(s.prepared.domain, *s.spacing, s.options, s.po);
  std::size_t largest = 0;
  for (std::size_t k = 0; k < pp.parts.size(); ++k) largest = std::max(largest, pp.parts[k].size() - pp.fixed[k].size());
  s.options.bite.max_points = pp.protection.size() + largest / 2;
  EXPECT_THROW(generate(s.domain, s.metric.get(), s.options, s.po), BudgetExceeded);
  EXPECT_THROW(bite_partitioned(s.prepared.domain, *s.spacing, s.options, s.po), BudgetExceeded);
  s.options.bite.max_points = 100;  // less than the protection itself
  EXPECT_THROW(generate(s.domain, s.metric.get(), s.options, s.po), BudgetExceeded);
  // Every subregion fits the budget, their sum is one point over it: the check of the running
  // sum (subregions are meshed as they are resolved) throws, on any thread count; at exactly the
  // sum it meshes.
  std::size_t own = 0;
  for (std::size_t k = 0; k < pp.parts.size(); ++k) own += pp.parts[k].size() - pp.fixed[k].size();
  ASSERT_GT(own - 1, largest);
  for (const int threads : {1, 2}) {
    s.po.threads = threads;
    s.options.bite.max_points = pp.protection.size() + own - 1;
    try {
      generate(s.domain, s.metric.get(), s.options, s.po);
      ADD_FAILURE() << "a budget one point short was accepted on " << threads << " threads";
    } catch (const BudgetExceeded& x) {
      EXPECT_NE(std::string(x.what()).find("biting needs more than " + std::to_string(pp.protection.size() + own - 1)),
                std::string::npos)
          << x.what();
    }
    s.options.bite.max_points = pp.protection.size() + own;
    EXPECT_NO_THROW(generate(s.domain, s.metric.get(), s.options, s.po));
  }
  s.po.threads = -1;
  EXPECT_THROW(generate(s.domain, s.metric.get(), s.options, s.po), InvalidInput);
}

}  // namespace
}  // namespace bitemesh::parallel
