// SPDX-License-Identifier: BSD-3-Clause
// Tests of the PSLG domain (core/domain/domain.hpp): built-in domains and validation with exact predicates.
#include "bitemesh/core/domain/domain.hpp"

#include <gtest/gtest.h>

#include "core/test_util.hpp"

#include <cmath>
#include <string>

namespace bitemesh {
namespace {

// A domain from a list of points and segments (0-based), as if read from "test.poly" with the
// vertex i on line 10 + i and segment s on line 100 + s.
Domain make(std::vector<Vec2> v, std::vector<std::array<std::uint32_t, 2>> s, std::vector<Vec2> holes = {}) {
  Domain d;
  d.source = "test.poly";
  d.vertices = std::move(v);
  d.vertex_markers.assign(d.vertices.size(), 0);
  for (std::size_t i = 0; i < d.vertices.size(); ++i) d.vertex_lines.push_back(10 + i);
  d.segments = std::move(s);
  d.segment_markers.assign(d.segments.size(), 1);
  for (std::size_t i = 0; i < d.segments.size(); ++i) d.segment_lines.push_back(100 + i);
  d.holes = std::move(holes);
  for (std::size_t i = 0; i < d.holes.size(); ++i) d.hole_lines.push_back(200 + i);
  return d;
}

Domain square_with(std::vector<Vec2> extra_v = {}, std::vector<std::array<std::uint32_t, 2>> extra_s = {},
                   std::vector<Vec2> holes = {}) {
  std::vector<Vec2> v{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  std::vector<std::array<std::uint32_t, 2>> s{{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  v.insert(v.end(), extra_v.begin(), extra_v.end());
  s.insert(s.end(), extra_s.begin(), extra_s.end());
  return make(v, s, holes);
}

// Expects validate_domain to throw an InvalidDomain whose message contains every fragment.
void expect_invalid(const Domain& d, std::initializer_list<const char*> fragments) {
  try {
    validate_domain(d);
    ADD_FAILURE() << "no error; expected: " << *fragments.begin();
  } catch (const InvalidDomain& e) {
    for (const char* f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

TEST(Domain, BuiltinsAreValid) {
  for (auto name : builtin_domain_names()) {
    const Domain d = builtin_domain(name);
    EXPECT_NO_THROW(validate_domain(d)) << name;
    EXPECT_EQ(d.segments.size(), d.segment_markers.size());
    EXPECT_EQ(d.vertices.size(), d.vertex_markers.size());
  }
  EXPECT_THROW(builtin_domain("teapot"), InvalidInput);
}

TEST(Domain, AirfoilHasTwelvePercentThickness) {
  const Domain d = naca0012_in_box(80);
  double top = 0, bottom = 0, x_top = 0;
  for (std::size_t v = 4; v < d.vertices.size(); ++v) {
    if (d.vertices[v].y() > top) top = d.vertices[v].y(), x_top = d.vertices[v].x();
    bottom = std::min(bottom, d.vertices[v].y());
  }
  EXPECT_NEAR(top, 0.06, 2e-4);  // thickness 0.12 of the chord, symmetric
  EXPECT_NEAR(bottom, -top, 1e-15);
  EXPECT_NEAR(x_top, 0.3, 0.03);
  EXPECT_TRUE(enclosed_by_segments(d, Vec2(-1, 0)));
  EXPECT_EQ(d.holes.size(), 1u);
}

TEST(Domain, EnclosureOfConcaveAndHoledDomains) {
  const Domain l = l_shape();
  EXPECT_TRUE(enclosed_by_segments(l, Vec2(0.5, 1.5)));
  EXPECT_FALSE(enclosed_by_segments(l, Vec2(1.5, 1.5)));  // the notch
  EXPECT_FALSE(enclosed_by_segments(l, Vec2(3, 0.5)));
  const Domain a = annulus(0.5, 1.0, 32);
  EXPECT_TRUE(enclosed_by_segments(a, Vec2(0.75, 0)));
  EXPECT_TRUE(enclosed_by_segments(a, Vec2(0, 0)));  // inside the outer loop (the hole is a seed's job)
  EXPECT_FALSE(enclosed_by_segments(a, Vec2(1.2, 0)));
}

TEST(DomainInterior, HolesIslandsAndNotches) {
  // Square [0,4]^2 with a hole [1,3]^2 (seed at (1.5, 1.5)) holding an island [1.75,2.25]^2 with no
  // seed: the island is domain again.
  auto loop = [](double lo, double hi) {
    return std::vector<Vec2>{{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}};
  };
  std::vector<Vec2> v;
  std::vector<std::array<std::uint32_t, 2>> s;
  for (const auto& l : {loop(0, 4), loop(1, 3), loop(1.75, 2.25)}) {
    const auto base = static_cast<std::uint32_t>(v.size());
    for (std::uint32_t i = 0; i < 4; ++i) v.push_back(l[i]), s.push_back({base + i, base + (i + 1) % 4});
  }
  const Domain d = make(v, s, {{1.5, 1.5}});
  ASSERT_NO_THROW(validate_domain(d));
  const DomainInterior in(d);
  EXPECT_EQ(in.classify(Vec2(0.5, 0.5)), 1);
  EXPECT_EQ(in.classify(Vec2(1.5, 2.0)), 0);   // in the hole
  EXPECT_EQ(in.classify(Vec2(2.0, 2.0)), 1);   // on the island
  EXPECT_EQ(in.classify(Vec2(5.0, 2.0)), 0);   // outside
  EXPECT_EQ(in.classify(Vec2(1.0, 2.0)), -1);  // on the hole's boundary
  const DomainInterior l(l_shape());
  EXPECT_EQ(l.classify(Vec2(1.5, 1.5)), 0);  // the notch
  EXPECT_EQ(l.classify(Vec2(1.5, 0.5)), 1);
  const DomainInterior a(annulus(0.5, 1.0, 40));
  EXPECT_EQ(a.classify(Vec2(0, 0)), 0);
  EXPECT_EQ(a.classify(Vec2(0.75, 0.01)), 1);
  const DomainInterior f(naca0012_in_box(40));
  EXPECT_EQ(f.classify(Vec2(0.3, 0.0)), 0);  // inside the airfoil
  EXPECT_EQ(f.classify(Vec2(0.3, 0.2)), 1);
}

TEST(DomainValidation, EmptyDomains) {
  expect_invalid(make({}, {}), {"empty domain", "test.poly"});
  expect_invalid(make({{0, 0}, {1, 0}}, {}), {"empty domain"});
}

TEST(DomainValidation, ZeroLengthAndOutOfRangeSegments) {
  expect_invalid(square_with({}, {{2, 2}}), {"test.poly:104: segment 4", "zero length"});
  expect_invalid(square_with({}, {{2, 9}}), {"segment 4", "refers to vertex 9"});
}

TEST(DomainValidation, DuplicateVertices) {
  expect_invalid(square_with({{1, 1}}), {"test.poly:14: vertex 4", "duplicates vertex 2"});
}

TEST(DomainValidation, CrossingSegments) {
  // A bow tie: the loop 0 (0,0) -> 1 (1,0) -> 2 (0,1) -> 3 (1,1) -> 0, whose segments 1-2 and 3-0
  // cross at (0.5, 0.5).
  expect_invalid(make({{0, 0}, {1, 0}, {0, 1}, {1, 1}}, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}), {"cross"});
  // A diagonal that crosses another diagonal inside the square.
  expect_invalid(square_with({}, {{0, 2}, {1, 3}}), {"segments 4 and 5", "cross"});
}

TEST(DomainValidation, OverlappingSegments) {
  // A segment lying along part of the bottom side, sharing vertex 0.
  expect_invalid(square_with({{0.5, 0}}, {{0, 4}}), {"overlap"});
  expect_invalid(square_with({}, {{1, 0}}), {"join the same two vertices"});
}

TEST(DomainValidation, VertexInTheInteriorOfASegment) {
  // T-junction: a vertex on the bottom side that does not split it.
  //   3-----2
  //   |  4  |     4 = (0.5, 0.5) joined to 5 = (0.5, 0) on segment 0-1
  //   0--5--1
  expect_invalid(square_with({{0.5, 0.5}, {0.5, 0}}, {{4, 5}}), {"vertex 5", "interior of segment 0", "test.poly:15"});
  // An isolated vertex on a side.
  expect_invalid(square_with({{1, 0.25}}), {"vertex 4", "interior of segment 1"});
  // Near miss by one ulp is fine: the predicates are exact.
  EXPECT_NO_THROW(validate_domain(square_with({{std::nextafter(1.0, 0.0), 0.25}})));
}

TEST(DomainValidation, BoundaryThatDoesNotClose) {
  // An open polyline: no region.
  expect_invalid(make({{0, 0}, {1, 0}, {1, 1}}, {{0, 1}, {1, 2}}), {"does not close", "vertex"});
  // A tail sticking out of the square.
  expect_invalid(square_with({{2, 2}}, {{2, 4}}), {"does not close", "vertex 4"});
  // A crack inside the square is an internal constraint, not an error.
  EXPECT_NO_THROW(validate_domain(square_with({{0.25, 0.5}, {0.75, 0.5}}, {{4, 5}})));
  // A tail attached inside is a crack too.
  EXPECT_NO_THROW(validate_domain(square_with({{0.5, 0.5}}, {{0, 4}})));
}

TEST(DomainValidation, HoleSeeds) {
  // Square with a square hole.
  const std::vector<Vec2> inner{{0.25, 0.25}, {0.75, 0.25}, {0.75, 0.75}, {0.25, 0.75}};
  const std::vector<std::array<std::uint32_t, 2>> inner_s{{4, 5}, {5, 6}, {6, 7}, {7, 4}};
  EXPECT_NO_THROW(validate_domain(square_with(inner, inner_s, {{0.5, 0.5}})));
  expect_invalid(square_with(inner, inner_s, {{2, 2}}), {"test.poly:200: hole 0", "outside the domain"});
  expect_invalid(square_with(inner, inner_s, {{0.5, 0.25}}), {"hole 0", "on a segment"});
  // Outside but with a ray crossing the boundary twice (the notch of the L-shape).
  Domain l = l_shape();
  l.holes.emplace_back(1.5, 1.5);
  expect_invalid(l, {"outside the domain"});
}

TEST(DomainValidation, HoleSeedThatEatsAWholeComponent) {
  // A second square beside the first, its seed inside it: nothing of it would be meshed.
  const std::vector<Vec2> beside{{2, 0}, {3, 0}, {3, 1}, {2, 1}};
  const std::vector<std::array<std::uint32_t, 2>> beside_s{{4, 5}, {5, 6}, {6, 7}, {7, 4}};
  expect_invalid(square_with(beside, beside_s, {{2.5, 0.5}}), {"test.poly:10", "segment 4", "bounds no region"});
  // A seed between the outer square and an island eats the ring: the outer boundary bounds nothing.
  const std::vector<Vec2> inner{{0.25, 0.25}, {0.75, 0.25}, {0.75, 0.75}, {0.25, 0.75}};
  const std::vector<std::array<std::uint32_t, 2>> inner_s{{4, 5}, {5, 6}, {6, 7}, {7, 4}};
  expect_invalid(square_with(inner, inner_s, {{0.1, 0.1}}), {"segment 0", "bounds no region"});
  // The island's hole joined to the outer boundary by a slit: the seed eats only the island, and
  // the walk around the outer face alone would not see that.
  EXPECT_NO_THROW(validate_domain(square_with(inner, {{4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}}, {{0.5, 0.5}})));
}

TEST(DomainValidation, RegionOutside) {
  Domain d = unit_square();
  d.regions.push_back({Vec2(5, 5), 3, -1});
  expect_invalid(d, {"region 0", "outside"});
}

TEST(DomainValidation, ManySegmentsStayFast) {
  // A 20000-gon validates through the bucket grid (quadratic pair tests would take seconds), and
  // the grid still finds the one crossing among its 30000 segments: two neighbouring vertices of the
  // outer circle swapped make the segments before and after them cross.
  Domain d = annulus(0.5, 1.0, 20000);
  EXPECT_NO_THROW(validate_domain(d));
  std::swap(d.vertices[17000], d.vertices[17001]);
  expect_invalid(d, {"segment 1", "cross"});
}

// .poly's RequiredVertices (issue 10): a marker names them, and resampling keeps them as corners.
TEST(RequiredVertices, AMarkerMarksThemAndResamplingKeepsThem) {
  Domain d;
  d.source = "fine square";
  const int n = 40;
  d.vertices = test::fine_square_points(n);
  d.vertex_markers.assign(d.vertices.size(), 1);
  d.vertex_markers[13] = 5;
  for (std::uint32_t i = 0; i < 4 * n; ++i) {
    d.segments.push_back({i, (i + 1) % (4 * n)});
    d.segment_markers.push_back(1);
  }
  EXPECT_NE(test::error_of([&] { Domain e = d; require_vertices_with_marker(e, 9); }).find("no vertex has the marker 9"),
            std::string::npos);
  EXPECT_EQ(require_vertices_with_marker(d, 5), 1u);
  EXPECT_EQ(d.required_vertices, std::vector<std::uint32_t>{13});
  Domain merged = d;
  merge_collinear_segments(merged);  // the bottom side stays split at the required vertex
  EXPECT_EQ(merged.segments.size(), 5u);
  bool kept = false;
  for (const Vec2& x : merged.vertices) kept = kept || x == Vec2(13.0 / n, 0);
  EXPECT_TRUE(kept);
}

}  // namespace
}  // namespace bitemesh
