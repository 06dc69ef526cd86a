// SPDX-License-Identifier: BSD-3-Clause
// Tests of the local feature size (core/domain/lfs.hpp) on shapes whose lfs is known by hand.
#include "bitemesh/core/domain/lfs.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <random>

#include "core/test_util.hpp"

namespace bitemesh {
namespace {

TEST(LocalFeatureSize, UnitSquare) {
  const LocalFeatureSize lfs(unit_square());
  EXPECT_DOUBLE_EQ(lfs.at(Vec2(0.5, 0.5)), 0.5);  // opposite sides
  EXPECT_DOUBLE_EQ(lfs.at(Vec2(0, 0)), 1.0);      // a corner: the far sides and corners
  EXPECT_DOUBLE_EQ(lfs.at(Vec2(0.5, 0.1)), 0.5);  // left and right sides; bottom+top is 0.9
  EXPECT_DOUBLE_EQ(lfs.at(Vec2(0.5, 0.0)), 0.5);  // on a side
  // Outside: the right side (1) touches only features incident to it; the corners (1,0) and (1,1),
  // two vertices, are non-incident at sqrt(1.25).
  EXPECT_DOUBLE_EQ(lfs.at(Vec2(2.0, 0.5)), std::sqrt(1.25));
}

TEST(LocalFeatureSize, LShapeReentrantCorner) {
  const LocalFeatureSize lfs(l_shape());
  EXPECT_DOUBLE_EQ(lfs.at(Vec2(1, 1)), 1.0);      // the reentrant vertex: the far sides at 1
  EXPECT_NEAR(lfs.at(Vec2(0.9, 0.9)), 0.9, 1e-15);  // corner vertex + bottom side
  EXPECT_DOUBLE_EQ(lfs.at(Vec2(0.5, 1.5)), 0.5);  // the upper arm, 1 wide
}

// 3000 random pairs of nearby points in [-r, r]^2: lfs positive, and 1-Lipschitz between them.
void expect_one_lipschitz(const LocalFeatureSize& lfs, unsigned seed, double r) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-r, r), s(-0.05, 0.05);
  for (int k = 0; k < 3000; ++k) {
    const Vec2 x(u(g), u(g)), y = x + Vec2(s(g), s(g));
    const double a = lfs.at(x), b = lfs.at(y);
    ASSERT_GT(a, 0.0);
    ASSERT_LE(std::abs(a - b), (x - y).norm() * (1 + 1e-12) + 1e-15) << x.transpose() << " | " << y.transpose();
  }
}

TEST(LocalFeatureSize, IsOneLipschitzAndPositive) {
  for (const Domain& d : {l_shape(), annulus(0.5, 1.0, 48), naca0012_in_box(30)}) {
    expect_one_lipschitz(LocalFeatureSize(d), 3, 1.5);
  }
}

TEST(LocalFeatureSize, AirfoilIsFineAtTheTrailingEdge) {
  const LocalFeatureSize lfs(naca0012_in_box(40));
  // Near the closed trailing edge the surfaces meet: lfs goes to the local panel size.
  EXPECT_LT(lfs.at(Vec2(1.0, 0.0)), 0.01);
  EXPECT_GT(lfs.at(Vec2(-1.0, 0.0)), 0.5);
}


// A thin wedge as one closed curve (tip (1, 0), half-angle atan 0.14 = 7.97 degrees, a straight
// back at x = 0), in chords of about 0.05.
Domain wedge_curve() {
  Domain d;
  d.source = "wedge";
  for (int i = 0; i < 20; ++i) d.vertices.emplace_back(1.0 - i / 20.0, 0.14 * i / 20.0);      // upper side
  for (int i = 0; i < 4; ++i) d.vertices.emplace_back(0.0, 0.14 - 0.07 * i);                  // back
  for (int i = 0; i < 20; ++i) d.vertices.emplace_back(i / 20.0, -0.14 * (1.0 - i / 20.0));   // lower side
  const auto n = static_cast<std::uint32_t>(d.vertices.size());
  for (std::uint32_t i = 0; i < n; ++i) d.segments.push_back({i, (i + 1) % n});
  d.segment_curves.assign(n, 0);
  return d;
}

// A corner is judged in the numerical metric when one is given (issue 22: the trailing edge under a
// boundary layer). The wedge's tip is 15.9 degrees in the plane; in a metric of ratio r along the
// wedge it is 2 atan(0.14 r), which is 60 degrees at r = tan(30 deg) / 0.14 = 4.12. Sharp, its two
// sides are separate features and the lfs at the tip is their distance; opened, they are one.
TEST(LocalFeatureSize, ACornerOpenedByTheMetricIsNoCorner) {
  const Domain d = wedge_curve();
  const Vec2 near_tip(0.95, 0.007);  // on the upper side, 0.05 from the tip
  const double across = 0.014 * std::cos(std::atan(0.14));  // to the lower side
  const LocalFeatureSize plain(d);
  EXPECT_NEAR(plain.at(near_tip), across, 1e-12);
  auto along = [](double ratio) {
    return [ratio](const Vec2&) { return metric_from_radii(0.034, 0.034 / ratio, 0.0); };
  };
  // Below the threshold the tip stays sharp; so does any metric that makes it sharper (long across
  // it) or keeps its angles (isotropic): the same lfs everywhere.
  const LocalFeatureSize sharp(d, LocalFeatureSize::kDefaultCurveTurn, along(3.9));
  const LocalFeatureSize sharper(d, LocalFeatureSize::kDefaultCurveTurn,
                                 [](const Vec2&) { return metric_from_radii(0.034, 0.002, M_PI / 2); });
  const LocalFeatureSize round(d, LocalFeatureSize::kDefaultCurveTurn,
                               [](const Vec2&) { return metric_isotropic(0.01); });
  const LocalFeatureSize opened(d, LocalFeatureSize::kDefaultCurveTurn, along(4.4));
  const LocalFeatureSize layer(d, LocalFeatureSize::kDefaultCurveTurn, along(17.0));
  std::mt19937_64 g(23);
  std::uniform_real_distribution<double> x(-0.1, 1.1), y(-0.2, 0.2);
  for (int k = 0; k < 300; ++k) {
    const Vec2 p(x(g), y(g));
    const double a = plain.at(p);
    ASSERT_EQ(sharp.at(p), a) << p.transpose();
    ASSERT_EQ(sharper.at(p), a) << p.transpose();
    ASSERT_EQ(round.at(p), a) << p.transpose();
    ASSERT_NEAR(layer.at(p), layer.at_brute_force(p), 1e-12) << p.transpose();
    ASSERT_NEAR(opened.at(p), opened.at_brute_force(p), 1e-12) << p.transpose();
  }
  // Opened, the sides near the tip are one feature with each other and with the back (a turn of
  // 98 degrees either way round), so no two features are apart: the lfs is the fallback, the
  // bounding box's diagonal.
  EXPECT_NEAR(opened.at(near_tip), std::hypot(1.0, 0.28), 1e-12);
  EXPECT_NEAR(layer.at(near_tip), std::hypot(1.0, 0.28), 1e-12);
}

// Curves (issue 10): with Domain::segment_curves, the chords of one curve are one feature within a
// 120-degree turn, so a fine circle has the lfs of a circle (R), not of its chords (their length).
Domain polygon_circle(int n, double r, bool as_curve) {
  Domain d;
  d.source = "circle";
  for (int i = 0; i < n; ++i) d.vertices.emplace_back(r * std::cos(2 * M_PI * i / n), r * std::sin(2 * M_PI * i / n));
  for (std::uint32_t i = 0; i < static_cast<std::uint32_t>(n); ++i) d.segments.push_back({i, (i + 1) % static_cast<std::uint32_t>(n)});
  if (as_curve) d.segment_curves.assign(d.segments.size(), 0);
  return d;
}

TEST(LocalFeatureSize, ACurveHasTheLfsOfItsGeometry) {
  const LocalFeatureSize chords(polygon_circle(300, 1.0, false)), curve(polygon_circle(300, 1.0, true));
  const Vec2 on(1.0, 0.0), inside(0.99, 0.0), centre(0.0, 0.0);
  // Ruppert's lfs of the polygon: its vertices, 2 pi / 300 = 0.021 apart.
  EXPECT_LT(chords.at(on), 0.03);
  // The curve's: the disc reaches the pieces 60 degrees round either way (120 apart), at the chord
  // R = 1; a segment's nearest point is a little nearer than its far end.
  EXPECT_GT(curve.at(on), 0.95);
  EXPECT_LE(curve.at(on), 1.0 + 1e-12);
  EXPECT_GT(curve.at(inside), 0.94);
  EXPECT_NEAR(curve.at(centre), chords.at(centre), 1e-12);  // every segment is R away from the centre
}

TEST(LocalFeatureSize, CurvesMeetingAtACornerAreOneFeatureThere) {
  // The unit square with each side split into 50 chords, one curve per side: as Ruppert's lfs of
  // the square itself, whose sides meet at the corners (issue 10).
  Domain d;
  d.source = "square of chords";
  const int n = 50;
  d.vertices = test::fine_square_points(n);
  for (std::uint32_t i = 0; i < 4 * n; ++i) {
    d.segments.push_back({i, (i + 1) % (4 * n)});
    d.segment_curves.push_back(i / n);
  }
  const LocalFeatureSize curves(d), square(unit_square());
  for (const Vec2& x : {Vec2(0.5, 0.5), Vec2(0.01, 0.01), Vec2(0.5, 0.0), Vec2(0.3, 0.1), Vec2(0.0, 0.02)})
    EXPECT_NEAR(curves.at(x), square.at(x), 1e-12) << x.transpose();
  // Without the curves, the chords' ends are features 0.02 apart.
  d.segment_curves.clear();
  EXPECT_LE(LocalFeatureSize(d).at(Vec2(0.5, 0.0)), 0.02 + 1e-12);
}

TEST(LocalFeatureSize, CurveLfsIsOneLipschitz) {
  Domain d = polygon_circle(200, 1.0, true);
  const Domain hole = polygon_circle(60, 0.3, true);
  const auto b = static_cast<std::uint32_t>(d.vertices.size());
  for (const Vec2& v : hole.vertices) d.vertices.push_back(v + Vec2(0.4, 0.1));
  for (const auto& s : hole.segments) {
    d.segments.push_back({b + s[0], b + s[1]});
    d.segment_curves.push_back(1);
  }
  expect_one_lipschitz(LocalFeatureSize(d), 5, 1.2);
}

// at() against the definition by brute force (every pair of features), on curves open and
// closed, with corners, a hole, and loose chords: the summary of earlier features by their turn
// extremes must give the same answer.
TEST(LocalFeatureSize, CurveSearchMatchesTheBruteForceDefinition) {
  Domain square;  // four open curves of 12 chords each, meeting at corners
  square.vertices = test::fine_square_points(12);
  for (std::uint32_t i = 0; i < 48; ++i) {
    square.segments.push_back({i, (i + 1) % 48});
    square.segment_curves.push_back(i / 12);
  }
  Domain ring = polygon_circle(60, 1.0, true);  // a closed curve, and a hole of 20 plain segments
  const auto b = static_cast<std::uint32_t>(ring.vertices.size());
  for (int i = 0; i < 20; ++i) ring.vertices.emplace_back(0.3 + 0.2 * std::cos(2 * M_PI * i / 20), 0.2 * std::sin(2 * M_PI * i / 20));
  for (std::uint32_t i = 0; i < 20; ++i) {
    ring.segments.push_back({b + i, b + (i + 1) % 20});
    ring.segment_curves.push_back(Domain::kNoCurve);
  }
  for (const Domain* d : {&square, &ring}) {
    const LocalFeatureSize lfs(*d);
    std::mt19937_64 g(17);
    std::uniform_real_distribution<double> u(-1.1, 1.1);
    for (int k = 0; k < 400; ++k) {
      const Vec2 x(u(g), u(g));
      const double exact = lfs.at_brute_force(x);
      ASSERT_NEAR(lfs.at(x), exact, 1e-12) << x.transpose();
      // A cap stops the search early but must give min(lfs, cap), on either side of the answer.
      for (const double cap : {0.5 * exact, exact, 1.5 * exact, 0.01})
        ASSERT_NEAR(lfs.at(x, cap), std::min(exact, cap), 1e-12) << x.transpose() << " cap " << cap;
    }
  }
}

// Ruppert's definition, written here from the paper and not from lfs.cpp: the radius of the
// smallest disk centred at x that touches two disjoint features of the PSLG (its vertices and
// segments; a segment touches its own end points and the segments that share one). On plain
// segments, with a hole and a vertex on no segment, at() must give it to rounding.
TEST(LocalFeatureSize, PlainSegmentsMatchRuppertsDefinitionWrittenApart) {
  Domain d;
  d.vertices = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.3, 0.3}, {0.6, 0.35}, {0.4, 0.6}, {0.8, 0.8}};
  d.segments = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 4}};
  d.holes = {{0.43, 0.42}};
  const LocalFeatureSize lfs(d);
  auto point_segment = [](const Vec2& x, const Vec2& a, const Vec2& b) {
    const Vec2 ab = b - a;
    const double t = std::clamp((x - a).dot(ab) / ab.dot(ab), 0.0, 1.0);
    return (a + t * ab - x).norm();
  };
  const std::size_t nv = d.vertices.size(), ns = d.segments.size();
  auto feature_distance = [&](std::size_t f, const Vec2& x) {
    return f < nv ? (d.vertices[f] - x).norm()
                  : point_segment(x, d.vertices[d.segments[f - nv][0]], d.vertices[d.segments[f - nv][1]]);
  };
  auto touch = [&](std::size_t f, std::size_t g) {
    if (f > g) std::swap(f, g);
    if (g < nv) return false;  // two distinct vertices
    const auto& t = d.segments[g - nv];
    if (f < nv) return t[0] == f || t[1] == f;
    const auto& s = d.segments[f - nv];
    return s[0] == t[0] || s[0] == t[1] || s[1] == t[0] || s[1] == t[1];
  };
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const Vec2 x(u(g), u(g));
    double want = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < nv + ns; ++f)
      for (std::size_t h = f + 1; h < nv + ns; ++h)
        if (!touch(f, h)) want = std::min(want, std::max(feature_distance(f, x), feature_distance(h, x)));
    ASSERT_NEAR(lfs.at(x), want, 1e-12) << x.transpose();
  }
}

}  // namespace
}  // namespace bitemesh
