// SPDX-License-Identifier: BSD-3-Clause
// Tests of the constrained Delaunay triangulation (core/triangulation/cdt.hpp) through the shared mesh validator.
#include "bitemesh/core/triangulation/cdt.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/quality/mesh_validator.hpp"

namespace bitemesh {
namespace {

constexpr std::uint32_t kNone = Triangulation::kNone;

double loop_area(const std::vector<Vec2>& v, std::size_t first, std::size_t n) {
  double a = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 &p = v[first + i], &q = v[first + (i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * std::abs(a);
}

// Valid, conforming to the segments, with the given area, and constrained Delaunay: every
// unconstrained interior edge is locally Delaunay.
void expect_cdt(const ConstrainedTriangulation& c, const std::vector<Vec2>& pts,
                std::span<const std::array<std::uint32_t, 2>> segments, double area) {
  MeshCheckOptions o;
  o.expected_area = area;
  o.area_tolerance = 1e-10;
  for (const auto& s : segments) o.segments.push_back({pts[s[0]], pts[s[1]]});
  const MeshCheck check = check_mesh(c.tri.vertices, c.tri.t2v, c.tri.t2t, o);
  ASSERT_TRUE(check.ok) << check.problem;
  for (std::size_t t = 0; t < c.tri.t2v.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t u = c.tri.t2t[t][i];
      if (u == kNone || c.t2c[t][i]) continue;
      std::uint32_t opp = kNone;
      for (int j = 0; j < 3; ++j)
        if (c.tri.t2t[u][j] == t) opp = c.tri.t2v[u][j];
      const auto& tri = c.tri.t2v[t];
      ASSERT_LE(incircle(pts[tri[0]], pts[tri[1]], pts[tri[2]], pts[opp]), 0) << "triangle " << t << " edge " << i;
    }
}

// The domain's vertices and segments, plus n random points inside it.
std::vector<Vec2> with_interior(const Domain& d, int n, unsigned seed) {
  std::vector<Vec2> pts = d.vertices;
  const DomainInterior in(d);
  Vec2 lo = pts[0], hi = lo;
  for (const Vec2& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y());
  while (static_cast<int>(pts.size()) < static_cast<int>(d.vertices.size()) + n) {
    const Vec2 p(ux(g), uy(g));
    if (in.classify(p) == 1) pts.push_back(p);
  }
  return pts;
}

TEST(ConstrainedDelaunay, BuiltinDomainsWithHoles) {
  struct Case {
    Domain d;
    double area;
  };
  const Domain ann = annulus(0.5, 1.0, 48);
  const Domain foil = naca0012_in_box(40);
  const Case cases[] = {
      {l_shape(), 3.0},
      {ann, loop_area(ann.vertices, 0, 48) - loop_area(ann.vertices, 48, ann.vertices.size() - 48)},
      {foil, 20.0 - loop_area(foil.vertices, 4, foil.vertices.size() - 4)},
  };
  for (const Case& c : cases) {
    const auto pts = with_interior(c.d, 400, 3);
    const ConstrainedTriangulation ct = constrained_delaunay(pts, c.d.segments, c.d.holes);
    expect_cdt(ct, pts, c.d.segments, c.area);
  }
}

TEST(ConstrainedDelaunay, RecoversLongSegmentsThroughAGrid) {
  // A 20 x 20 grid (cocircular everywhere) with constraints that cross many edges, and one that
  // runs exactly through grid points (split there).
  std::vector<Vec2> pts;
  for (int j = 0; j <= 20; ++j)
    for (int i = 0; i <= 20; ++i) pts.emplace_back(i + 0.001 * ((i * 7 + j * 3) % 5), j + 0.001 * ((i * 3 + j * 11) % 7));
  pts.emplace_back(0.3, 10.6);  // 441
  pts.emplace_back(19.7, 9.4);  // 442
  pts.emplace_back(5.5, 0.5);   // 443
  pts.emplace_back(5.5, 9.0);   // 444: stops short of the first segment (y = 10.28 at x = 5.5)
  std::vector<Vec2> exact;
  for (int j = 0; j <= 8; ++j)
    for (int i = 0; i <= 8; ++i) exact.emplace_back(i, j);  // exactly collinear diagonals
  const std::vector<std::array<std::uint32_t, 2>> segs{{441, 442}, {443, 444}};
  const ConstrainedTriangulation ct = constrained_delaunay(pts, segs, {}, false);
  EXPECT_GT(ct.flips, 10u);
  MeshCheckOptions o;
  for (const auto& s : segs) o.segments.push_back({pts[s[0]], pts[s[1]]});
  const MeshCheck check = check_mesh(ct.tri.vertices, ct.tri.t2v, ct.tri.t2t, o);
  EXPECT_TRUE(check.ok) << check.problem;
  // The exact grid: the diagonal (0,0)-(8,8) passes through 7 vertices.
  const std::vector<std::array<std::uint32_t, 2>> diag{{0, 8 * 9 + 8}};
  const ConstrainedTriangulation cd = constrained_delaunay(exact, diag, {}, false);
  EXPECT_EQ(cd.split_segments, 7u);
  expect_cdt(cd, exact, diag, 64.0);
}

TEST(ConstrainedDelaunay, RandomNonCrossingSegments) {
  std::mt19937_64 g(8);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec2> pts;
  for (int i = 0; i < 600; ++i) pts.emplace_back(u(g), u(g));
  std::vector<std::array<std::uint32_t, 2>> segs;
  std::uniform_int_distribution<std::uint32_t> pick(0, 599);
  auto crosses = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    if (a == c || a == d || b == c || b == d) return false;
    return orient2d(pts[a], pts[b], pts[c]) * orient2d(pts[a], pts[b], pts[d]) < 0 &&
           orient2d(pts[c], pts[d], pts[a]) * orient2d(pts[c], pts[d], pts[b]) < 0;
  };
  while (segs.size() < 60) {
    const std::uint32_t a = pick(g), b = pick(g);
    if (a == b || (pts[a] - pts[b]).norm() > 0.5) continue;
    bool ok = true;
    for (const auto& s : segs) ok = ok && !crosses(a, b, s[0], s[1]);
    // No point may lie on the new segment's interior either (it would be split: also fine, but
    // keep this test about crossings).
    if (ok) segs.push_back({a, b});
  }
  const ConstrainedTriangulation ct = constrained_delaunay(pts, segs, {}, false);
  const Triangulation plain = delaunay(pts);
  double hull = 0;
  for (const auto& t : plain.t2v) {
    const Vec2 a = pts[t[1]] - pts[t[0]], b = pts[t[2]] - pts[t[0]];
    hull += 0.5 * (a.x() * b.y() - a.y() * b.x());
  }
  expect_cdt(ct, pts, segs, hull);
  EXPECT_GT(ct.flips, 50u);
}

TEST(ConstrainedDelaunay, BadSegments) {
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {0, 1}, {0, 0}};
  EXPECT_THROW(constrained_delaunay(pts, std::vector<std::array<std::uint32_t, 2>>{{0, 9}}), InvalidInput);
  EXPECT_THROW(constrained_delaunay(pts, std::vector<std::array<std::uint32_t, 2>>{{0, 3}}), InvalidInput);  // duplicates
  // Crossing segments are refused with a message, not looped on.
  const std::vector<Vec2> sq{{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5 + 1e-3}};
  try {
    constrained_delaunay(sq, std::vector<std::array<std::uint32_t, 2>>{{0, 2}, {1, 3}}, {}, false);
    ADD_FAILURE();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("crosses another segment"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bitemesh
