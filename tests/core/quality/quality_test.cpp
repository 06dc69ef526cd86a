// SPDX-License-Identifier: BSD-3-Clause
// Tests of the mesh quality measures (core/quality/quality.hpp) on hand-computed triangles.
#include "bitemesh/core/quality/quality.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "bitemesh/core/triangulation/cdt.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

// The unit equilateral triangle of metric m, mapped from the plane where m is the unit circle.
std::array<Vec2, 3> unit_triangle(const Metric& m, const Vec2& at, double scale = 1.0) {
  const Metric w = metric_inv_sqrt(m);
  return {at, at + scale * (w * Vec2(1, 0)), at + scale * (w * Vec2(0.5, std::sqrt(3.0) / 2))};
}

TEST(Quality, UnitEquilateralTriangleIsPerfect) {
  const Metric m = metric_from_radii(0.3, 0.01, 0.6);
  const auto [a, b, c] = unit_triangle(m, Vec2(2, -1));
  EXPECT_NEAR(triangle_quality(a, b, c, m), 1.0, 1e-10);
  EXPECT_NEAR(triangle_quality(b, a, c, m), -1.0, 1e-10);  // clockwise
  EXPECT_LT((unit_metric_of_triangle(a, b, c) - m).norm(), 1e-8 * m.norm());
  EXPECT_NEAR(nonconformity(a, b, c, m), 0.0, 1e-8);
  // Twice too large: still equilateral (Q = 1), but M_K = M / 4, so M_K-tilde = 2 M-tilde and the
  // nonconformity ||2 Mt - Mt|| / ||Mt|| is exactly 1.
  const auto [d, e, f] = unit_triangle(m, Vec2(0, 0), 2.0);
  EXPECT_NEAR(triangle_quality(d, e, f, m), 1.0, 1e-10);
  EXPECT_NEAR(nonconformity(d, e, f, m), 1.0, 1e-8);
}

TEST(Quality, SliversAndRightTriangles) {
  const Metric id = Metric::Identity();
  // Right isosceles triangle with legs 1: area 1/2, sum of squares 1 + 1 + 2 = 4: Q = sqrt3 / 2.
  EXPECT_NEAR(triangle_quality(Vec2(0, 0), Vec2(1, 0), Vec2(0, 1), id), std::sqrt(3.0) / 2, 1e-15);
  EXPECT_LT(triangle_quality(Vec2(0, 0), Vec2(1, 0), Vec2(0.5, 1e-6), id), 1e-5);
  // The same sliver is perfect in the metric that stretches y by 1e6 / (sqrt3 / 2).
  const double s = std::sqrt(3.0) / 2 / 1e-6;
  Metric m;
  m << 1, 0, 0, s * s;
  EXPECT_NEAR(triangle_quality(Vec2(0, 0), Vec2(1, 0), Vec2(0.5, 1e-6), m), 1.0, 1e-9);
}

TEST(Quality, ReportOnAStructuredMesh) {
  // A parallelogram of the equilateral lattice, triangulated by hand (a Delaunay triangulation of
  // these rounded coordinates would add flat slivers along the slightly bulging sides): unit
  // edges in the identity metric, all lengths 1, Q = 1.
  Triangulation t;
  const int n = 12;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) t.vertices.emplace_back(i + 0.5 * j, j * std::sqrt(3.0) / 2);
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * n + i); };
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      t.t2v.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
      t.t2v.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  const FunctionField unit([](const Vec2&) { return Metric(Metric::Identity()); });
  const QualityReport r = measure_quality(t.vertices, t.t2v, unit);
  EXPECT_NEAR(r.q_min, 1.0, 1e-9);
  EXPECT_NEAR(r.length_min, 1.0, 1e-9);
  EXPECT_NEAR(r.length_max, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.edges_in_range, 1.0);
  EXPECT_NEAR(r.efficiency_index, 1.0, 1e-9);
  EXPECT_NEAR(r.nonconformity_max, 0.0, 1e-7);
  EXPECT_NEAR(r.min_angle_deg, 60.0, 1e-6);
  EXPECT_NEAR(r.ideal_triangles, static_cast<double>(r.triangles), 1e-6 * static_cast<double>(r.triangles));
  EXPECT_EQ(r.q_histogram[9], r.triangles);
  // (n - 1) n edges along each lattice direction and (n - 1)^2 diagonals.
  EXPECT_EQ(r.edges, static_cast<std::size_t>(2 * (n - 1) * n + (n - 1) * (n - 1)));
  EXPECT_EQ(r.length_histogram[4], r.edges);  // [0.9, 1.3)
  // Half the size asked for: lengths 2, efficiency exp(1/2 - 1).
  const FunctionField half([](const Vec2&) { return metric_isotropic(0.5); });
  const QualityReport h = measure_quality(t.vertices, t.t2v, half);
  EXPECT_NEAR(h.length_mean, 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(h.edges_in_range, 0.0);
  EXPECT_NEAR(h.efficiency_index, std::exp(-0.5), 1e-9);
  EXPECT_NE(h.text().find("in [1/sqrt2, sqrt2]: 0.0%"), std::string::npos) << h.text();
}

TEST(Quality, UniqueEdgesMatchABruteForceSet) {
  // Random points (some repeated sides between many triangles): every side of every triangle,
  // once, in (smaller, larger) order, and the report's edge count and mean length agree with it.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec2> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(u(rng), u(rng));
  const Triangulation t = delaunay(pts);
  std::set<std::array<std::uint32_t, 2>> brute;
  for (const auto& k : t.t2v)
    for (int i = 0; i < 3; ++i) brute.insert({std::min(k[i], k[(i + 1) % 3]), std::max(k[i], k[(i + 1) % 3])});
  const auto edges = unique_edges(t.vertices.size(), t.t2v);
  const std::vector<std::array<std::uint32_t, 2>> expected(brute.begin(), brute.end());
  EXPECT_EQ(expected, edges);
  {  // the edge stars' counting runs in chunks of the triangles: the same lists on any executor
    const test::ReverseExecutor reverse;
    const test::ThreadExecutor threads;
    for (const Executor* e : {static_cast<const Executor*>(&reverse), static_cast<const Executor*>(&threads)}) {
      const EdgeStars stars(t.vertices.size(), t.t2v, e);
      std::vector<std::array<std::uint32_t, 2>> listed;
      for (std::uint32_t x = 0; x < t.vertices.size(); ++x)
        for (const std::uint32_t y : stars.larger(x)) listed.push_back({x, y});
      EXPECT_EQ(expected, listed);
    }
  }
  const FunctionField aniso([](const Vec2& p) { return metric_from_radii(0.02 + 0.05 * p.x(), 0.01, 0.3); });
  double sum = 0.0;
  for (const auto& [a, b] : edges)
    sum += edge_length(t.vertices[a], aniso.at(t.vertices[a]), t.vertices[b], aniso.at(t.vertices[b]));
  const QualityReport r = measure_quality(t.vertices, t.t2v, aniso);
  EXPECT_EQ(r.edges, brute.size());
  // The smallest metric angle, found without an atan2 per corner, is the minimum of metric_angle()
  // over every corner, to the bit.
  double smallest = M_PI;
  for (const auto& k : t.t2v)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t x = k[i], y = k[(i + 1) % 3], z = k[(i + 2) % 3];
      smallest = std::min(smallest, metric_angle(t.vertices[x], t.vertices[y], t.vertices[z], aniso.at(t.vertices[x])));
    }
  EXPECT_EQ(r.min_angle_deg, smallest * 180.0 / M_PI);
  EXPECT_NEAR(r.length_mean, sum / static_cast<double>(edges.size()), 1e-12 * r.length_mean);
  // The same report, to the bit, whoever runs its loops (fixed chunks, combined in order).
  const test::ReverseExecutor reverse;
  const test::ThreadExecutor threads;
  for (const Executor* e : {static_cast<const Executor*>(&reverse), static_cast<const Executor*>(&threads)}) {
    const QualityReport q = measure_quality(t.vertices, t.t2v, aniso, e);
    EXPECT_EQ(q.text(), r.text());
    EXPECT_EQ(q.q_histogram, r.q_histogram);
    EXPECT_EQ(q.length_histogram, r.length_histogram);
    EXPECT_EQ(q.quality, r.quality);
    EXPECT_EQ(q.nonconformity, r.nonconformity);
    EXPECT_EQ(q.q_min, r.q_min);
    EXPECT_EQ(q.q_mean, r.q_mean);
    EXPECT_EQ(q.nonconformity_mean, r.nonconformity_mean);
    EXPECT_EQ(q.edges_in_range, r.edges_in_range);
    EXPECT_EQ(q.length_mean, r.length_mean);
    EXPECT_EQ(q.efficiency_index, r.efficiency_index);
    EXPECT_EQ(q.ideal_triangles, r.ideal_triangles);
    EXPECT_EQ(q.q_mean, r.q_mean);
    EXPECT_EQ(q.quality, r.quality);
    EXPECT_EQ(q.nonconformity, r.nonconformity);
  }
}

// Every summary field of two reports, to the bit.
void expect_same_summary(const QualityReport& q, const QualityReport& r) {
  EXPECT_EQ(q.text(), r.text());
  EXPECT_EQ(q.vertices, r.vertices);
  EXPECT_EQ(q.triangles, r.triangles);
  EXPECT_EQ(q.edges, r.edges);
  for (const auto member : {&QualityReport::q_min, &QualityReport::q_mean, &QualityReport::q_max, &QualityReport::length_min,
                            &QualityReport::length_mean, &QualityReport::length_max, &QualityReport::edges_in_range,
                            &QualityReport::bad_triangles, &QualityReport::min_angle_deg, &QualityReport::nonconformity_mean,
                            &QualityReport::nonconformity_max, &QualityReport::efficiency_index, &QualityReport::ideal_triangles})
    EXPECT_EQ(std::bit_cast<std::uint64_t>(q.*member), std::bit_cast<std::uint64_t>(r.*member));
  EXPECT_EQ(q.q_histogram, r.q_histogram);
  EXPECT_EQ(q.length_histogram, r.length_histogram);
}

// A mesh cut into pieces of contiguous triangles, each numbered on its own (its vertices shuffled,
// ids the whole mesh's), measured piece by piece: the tallies, with the edges two pieces both
// hold taken once, summarise into the whole mesh's report to the bit. A piece's edges of one
// triangle are the whole mesh's boundary edges and the edges it shares with another piece.
TEST(Quality, PiecesTallyToTheWholeMeshsReport) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec2> pts;
  for (int i = 0; i < 4000; ++i) pts.emplace_back(u(rng), u(rng));
  const Triangulation t = delaunay(pts);
  const FunctionField aniso([](const Vec2& p) { return metric_from_radii(0.02 + 0.05 * p.x(), 0.01 + 0.02 * p.y(), 0.3 + p.x()); });
  const QualityReport whole = measure_quality(t.vertices, t.t2v, aniso);
  std::set<std::array<std::uint64_t, 2>> boundary;  // the whole mesh's edges of one triangle
  {
    std::map<std::array<std::uint64_t, 2>, int> uses;
    for (const auto& k : t.t2v)
      for (int i = 0; i < 3; ++i) ++uses[{std::min(k[i], k[(i + 1) % 3]), std::max(k[i], k[(i + 1) % 3])}];
    for (const auto& [e, n] : uses)
      if (n == 1) boundary.insert(e);
  }
  for (const std::size_t pieces : {1, 2, 5}) {
    QualityTally sum;
    std::map<std::array<std::uint64_t, 2>, std::vector<double>> open;
    for (std::size_t p = 0; p < pieces; ++p) {
      const std::size_t first = t.t2v.size() * p / pieces, last = t.t2v.size() * (p + 1) / pieces;
      std::vector<std::uint64_t> ids;  // the piece's vertices, whole-mesh ids, in a shuffled order
      for (std::size_t k = first; k < last; ++k) ids.insert(ids.end(), t.t2v[k].begin(), t.t2v[k].end());
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      std::shuffle(ids.begin(), ids.end(), rng);
      std::map<std::uint64_t, std::uint32_t> local;
      std::vector<Vec2> v;
      for (const std::uint64_t id : ids) {
        local[id] = static_cast<std::uint32_t>(v.size());
        v.push_back(t.vertices[id]);
      }
      std::vector<std::array<std::uint32_t, 3>> t2v;
      for (std::size_t k = first; k < last; ++k) t2v.push_back({local[t.t2v[k][0]], local[t.t2v[k][1]], local[t.t2v[k][2]]});
      const std::vector<Metric> vm = metrics_at(aniso, v);
      std::vector<OpenEdge> edges;
      sum.add(tally_edges(v, t2v, vm, nullptr, ids, &edges));
      std::vector<double> q(t2v.size()), nc(t2v.size());
      QualityTally tri = tally_triangles(v, t2v, aniso, vm, q, nc);
      tri.vertices = 0;  // the whole mesh's count is known apart
      sum.add(tri);
      for (std::size_t k = 0; k < t2v.size(); ++k) {
        EXPECT_EQ(q[k], whole.quality[first + k]);
        EXPECT_EQ(nc[k], whole.nonconformity[first + k]);
      }
      for (const OpenEdge& e : edges) {
        ASSERT_LT(e.a, e.b);
        open[{e.a, e.b}].push_back(e.length);
      }
    }
    std::size_t shared = 0;
    for (const auto& [e, lengths] : open) {
      ASSERT_LE(lengths.size(), 2U);
      EXPECT_EQ(lengths.size() == 1, boundary.count(e) == 1);  // open in one piece: the whole mesh's boundary
      if (lengths.size() == 2) {
        EXPECT_EQ(lengths[0], lengths[1]);  // measured alike from both sides
        sum.remove_duplicate_edge(lengths[1]);
        ++shared;
      }
    }
    EXPECT_EQ(shared > 0, pieces > 1);
    sum.vertices = t.vertices.size();
    QualityReport r;
    sum.summarise(r);
    expect_same_summary(r, whole);
  }
}

}  // namespace
}  // namespace bitemesh
