// SPDX-License-Identifier: BSD-3-Clause
// Tests of the Delaunay triangulation (core/triangulation/triangulation.hpp), through the shared mesh validator
// and exact checks of the empty-circle property.
#include "bitemesh/core/triangulation/triangulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "bitemesh/core/quality/mesh_validator.hpp"

namespace bitemesh {
namespace {

constexpr std::uint32_t kNone = Triangulation::kNone;

// Area of the convex hull (Andrew's monotone chain with exact orientation).
double hull_area(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  std::vector<Vec2> h;
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t base = h.size();
    for (const Vec2& q : p) {
      while (h.size() >= base + 2 && orient2d(h[h.size() - 2], h.back(), q) <= 0) h.pop_back();
      h.push_back(q);
    }
    h.pop_back();
    std::reverse(p.begin(), p.end());
  }
  double a = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Vec2 &u = h[i], &w = h[(i + 1) % h.size()];
    a += u.x() * w.y() - w.x() * u.y();
  }
  return 0.5 * a;
}

// Every interior edge is locally Delaunay (exactly), the hull edges leave all points on one side,
// and Euler's count holds: T = 2 n - b - 2 for n vertices of which b are on the boundary.
void expect_delaunay(const Triangulation& t, std::size_t distinct) {
  MeshCheckOptions o;
  o.expected_area = hull_area(t.vertices);
  o.area_tolerance = 1e-11;
  const MeshCheck c = check_mesh(t.vertices, t.t2v, t.t2t, o);
  ASSERT_TRUE(c.ok) << c.problem;
  std::size_t boundary = 0;
  for (std::size_t k = 0; k < t.t2v.size(); ++k)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t n = t.t2t[k][i];
      const auto& tri = t.t2v[k];
      if (n == kNone) {
        ++boundary;
        continue;
      }
      std::uint32_t opposite = kNone;
      for (int j = 0; j < 3; ++j)
        if (t.t2t[n][j] == k) opposite = t.t2v[n][j];
      ASSERT_LE(incircle(t.vertices[tri[0]], t.vertices[tri[1]], t.vertices[tri[2]], t.vertices[opposite]), 0)
          << "edge " << i << " of triangle " << k << " is not locally Delaunay";
    }
  EXPECT_EQ(t.t2v.size(), 2 * distinct - boundary - 2);
}

std::vector<Vec2> random_points(std::size_t n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec2> p;
  for (std::size_t i = 0; i < n; ++i) p.emplace_back(u(g), u(g));
  return p;
}

TEST(Delaunay, RandomPoints) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto p = random_points(3000, seed);
    DelaunayStats st;
    const Triangulation t = delaunay(p, &st);
    expect_delaunay(t, p.size());
    EXPECT_EQ(st.duplicates, 0u);
    EXPECT_LT(double(st.walk_steps) / double(p.size()), 20.0);  // Hilbert order keeps walks short
  }
}

TEST(Delaunay, EmptyCircleByBruteForce) {
  const auto p = random_points(300, 9);
  const Triangulation t = delaunay(p);
  for (const auto& tri : t.t2v)
    for (const Vec2& q : p) ASSERT_LE(incircle(p[tri[0]], p[tri[1]], p[tri[2]], q), 0);
}

TEST(Delaunay, CocircularGrid) {
  // Every unit square of an integer grid is cocircular: the exact predicates must still give a
  // valid (non-unique) Delaunay triangulation.
  std::vector<Vec2> p;
  for (int j = 0; j < 30; ++j)
    for (int i = 0; i < 30; ++i) p.emplace_back(i, j);
  DelaunayStats st;
  const Triangulation t = delaunay(p, &st);
  expect_delaunay(t, p.size());
  EXPECT_EQ(t.t2v.size(), 2u * 29 * 29);
  EXPECT_GT(st.predicates.incircle_exact, 0u);
}

TEST(Delaunay, TinyGridFarFromTheOrigin) {
  // Spacing 2^-30 around (1e6, -1e6): differences are exact, determinants degenerate everywhere.
  std::mt19937_64 g(4);
  std::uniform_int_distribution<int> k(0, 40);
  std::vector<Vec2> p;
  for (int i = 0; i < 1500; ++i) p.emplace_back(1e6 + k(g) * 0x1p-30, -1e6 + k(g) * 0x1p-30);
  DelaunayStats st;
  const Triangulation t = delaunay(p, &st);
  std::vector<Vec2> u = p;
  std::sort(u.begin(), u.end(), [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  u.erase(std::unique(u.begin(), u.end()), u.end());
  expect_delaunay(t, u.size());
  EXPECT_EQ(st.duplicates, p.size() - u.size());
}

TEST(Delaunay, CollinearRunsAndDuplicates) {
  std::vector<Vec2> p;
  for (int i = 0; i < 50; ++i) p.emplace_back(0.02 * i, 0.0);         // a collinear run
  for (int i = 0; i < 50; ++i) p.emplace_back(0.0, 0.02 * i + 0.02);  // another
  p.emplace_back(0.5, 0.5);
  p.emplace_back(0.02 * 7, 0.0);  // a duplicate of point 7
  const Triangulation t = delaunay(p);
  EXPECT_EQ(t.merged_into[101], 7u);
  expect_delaunay(t, p.size() - 1);
}

TEST(Delaunay, DegenerateInputs) {
  EXPECT_TRUE(delaunay(std::vector<Vec2>{}).t2v.empty());
  EXPECT_TRUE(delaunay(std::vector<Vec2>{{0, 0}, {1, 1}}).t2v.empty());
  std::vector<Vec2> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(i, 2 * i);
  EXPECT_TRUE(delaunay(line).t2v.empty());
  const std::vector<Vec2> same(5, Vec2(1, 1));
  EXPECT_TRUE(delaunay(same).t2v.empty());
  EXPECT_THROW(delaunay(std::vector<Vec2>{{0, 0}, {1, std::nan("")}, {0, 1}}), InvalidInput);
}

TEST(Delaunay, Deterministic) {
  const auto p = random_points(2000, 5);
  const Triangulation a = delaunay(p), b = delaunay(p);
  EXPECT_EQ(a.t2v, b.t2v);
  EXPECT_EQ(a.t2t, b.t2t);
}

TEST(MeshValidator, CatchesBrokenMeshes) {
  const std::vector<Vec2> v{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<std::array<std::uint32_t, 3>> good{{0, 1, 2}, {0, 2, 3}};
  const std::vector<std::array<std::uint32_t, 3>> nbr{{kNone, 1, kNone}, {kNone, kNone, 0}};
  MeshCheckOptions o;
  o.expected_area = 1.0;
  o.segments = {{Vec2(0, 0), Vec2(1, 0)}, {Vec2(0, 0), Vec2(1, 1)}};
  EXPECT_TRUE(check_mesh(v, good, nbr, o).ok) << check_mesh(v, good, nbr, o).problem;
  const std::vector<std::array<std::uint32_t, 3>> flipped{{0, 2, 1}, {0, 2, 3}};
  EXPECT_NE(check_mesh(v, flipped, {}, {}).problem.find("not positively oriented"), std::string::npos);
  const std::vector<std::array<std::uint32_t, 3>> bad_nbr{{kNone, kNone, kNone}, {kNone, kNone, 0}};
  EXPECT_NE(check_mesh(v, good, bad_nbr, {}).problem.find("does not point back"), std::string::npos);
  MeshCheckOptions other = o;
  other.segments = {{Vec2(1, 0), Vec2(0, 1)}};  // the other diagonal is not an edge
  EXPECT_NE(check_mesh(v, good, nbr, other).problem.find("not a union of mesh edges"), std::string::npos);
  MeshCheckOptions area = o;
  area.expected_area = 2.0;
  EXPECT_NE(check_mesh(v, good, nbr, area).problem.find("area"), std::string::npos);
  // Two triangles that touch at (1,0) through two different vertices.
  const std::vector<Vec2> dup{{0, 0}, {1, 0}, {0, 1}, {1, 0}, {2, 0}, {1, 1}};
  const std::vector<std::array<std::uint32_t, 3>> apart{{0, 1, 2}, {3, 4, 5}};
  EXPECT_NE(check_mesh(dup, apart, {}, {}).problem.find("vertices 1 and 3 are at the same position"), std::string::npos)
      << check_mesh(dup, apart, {}, {}).problem;
  // A vertex index out of range, and a t2t of the wrong size.
  const std::vector<std::array<std::uint32_t, 3>> out_of_range{{0, 1, 7}};
  EXPECT_NE(check_mesh(v, out_of_range, {}, {}).problem.find("refers to vertex 7 of 4"), std::string::npos);
  EXPECT_NE(check_mesh(v, good, std::vector<std::array<std::uint32_t, 3>>(1), {}).problem.find("t2t has 1 rows for 2"),
            std::string::npos);
  // Folds that every triangle's orientation lets through: an edge in three triangles (a fan of
  // three over 0-1, each counter-clockwise), and two triangles stacked on the same side of an
  // edge (0-1 runs the same way in both).
  const std::vector<Vec2> fan{{0, 0}, {1, 0}, {0.5, 1}, {0.4, 2}, {0.6, 3}};
  const std::vector<std::array<std::uint32_t, 3>> three{{0, 1, 2}, {0, 1, 3}, {0, 1, 4}};
  EXPECT_NE(check_mesh(fan, three, {}, {}).problem.find("edge 0 - 1 is in 3 triangles"), std::string::npos)
      << check_mesh(fan, three, {}, {}).problem;
  const std::vector<std::array<std::uint32_t, 3>> stacked{{0, 1, 2}, {0, 1, 3}};
  EXPECT_NE(check_mesh(fan, stacked, {}, {}).problem.find("edge 0 - 1 runs the same way in both its triangles"),
            std::string::npos)
      << check_mesh(fan, stacked, {}, {}).problem;
}

// Issue 10: a mesh whose boundary is chords of an input polyline. The unit square's bottom side
// replaces a polyline that bulges down to (0.5, -0.01).
TEST(MeshValidator, ChecksTheBoundaryAgainstTheInputPolyline) {
  const std::vector<Vec2> v{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<std::array<std::uint32_t, 3>> t{{0, 1, 2}, {0, 2, 3}};
  MeshCheckOptions o;
  o.polyline = {{Vec2(0, 0), Vec2(0.5, -0.01)}, {Vec2(0.5, -0.01), Vec2(1, 0)}, {Vec2(1, 0), Vec2(1, 1)},
                {Vec2(1, 1), Vec2(0, 1)},       {Vec2(0, 1), Vec2(0, 0)}};
  o.on_polyline = v;
  o.hausdorff = 0.0101;
  EXPECT_TRUE(check_mesh(v, t, {}, o).ok) << check_mesh(v, t, {}, o).problem;
  MeshCheckOptions tight = o;
  tight.hausdorff = 0.009;  // the bulge is 0.01 from the chord
  EXPECT_NE(check_mesh(v, t, {}, tight).problem.find("further than 0.009"), std::string::npos)
      << check_mesh(v, t, {}, tight).problem;
  // The other way round: the mesh boundary follows the bulge, the polyline is the straight chord.
  const std::vector<Vec2> bulge{{0, 0}, {0.5, -0.01}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<std::array<std::uint32_t, 3>> tb{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  MeshCheckOptions flat;
  flat.polyline = {{Vec2(0, 0), Vec2(1, 0)}, {Vec2(1, 0), Vec2(1, 1)}, {Vec2(1, 1), Vec2(0, 1)}, {Vec2(0, 1), Vec2(0, 0)}};
  flat.hausdorff = 0.02;
  EXPECT_TRUE(check_mesh(bulge, tb, {}, flat).ok) << check_mesh(bulge, tb, {}, flat).problem;
  flat.hausdorff = 0.005;
  EXPECT_FALSE(check_mesh(bulge, tb, {}, flat).ok);
  MeshCheckOptions off = o;
  off.on_polyline.push_back(Vec2(0.5, 0));  // on the chord, not on the polyline
  EXPECT_NE(check_mesh(v, t, {}, off).problem.find("is not on the input polyline"), std::string::npos);
  // A boundary that strays outward: the polyline is the square, the mesh a wider quadrilateral.
  const std::vector<Vec2> wide{{0, 0}, {1.05, 0}, {1, 1}, {0, 1}};
  MeshCheckOptions square;
  square.polyline = {{Vec2(0, 0), Vec2(1, 0)}, {Vec2(1, 0), Vec2(1, 1)}, {Vec2(1, 1), Vec2(0, 1)}, {Vec2(0, 1), Vec2(0, 0)}};
  square.hausdorff = 0.02;
  EXPECT_NE(check_mesh(wide, t, {}, square).problem.find("strays further"), std::string::npos)
      << check_mesh(wide, t, {}, square).problem;
}

}  // namespace
}  // namespace bitemesh
