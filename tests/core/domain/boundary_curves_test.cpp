// SPDX-License-Identifier: BSD-3-Clause
// Tests of resample_curves (issue 10): corners kept, chords on the input polyline, the Hausdorff
// bound, balanced metric spacing, and the fallback when chords would cross.
#include <gtest/gtest.h>

#include <cmath>

#include "bitemesh/core/domain/boundary_curves.hpp"
#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {
namespace {

Domain closed_polyline(const std::vector<Vec2>& v, const std::vector<int>& markers = {}) {
  Domain d;
  d.source = "test";
  const auto n = static_cast<std::uint32_t>(v.size());
  d.vertices = v;
  d.vertex_markers.assign(n, 1);
  for (std::uint32_t i = 0; i < n; ++i) {
    d.segments.push_back({i, (i + 1) % n});
    d.segment_markers.push_back(markers.empty() ? 1 : markers[i]);
  }
  return d;
}

double distance_to_polyline(const Vec2& x, const Domain& d) {
  double best = 1e300;
  for (const auto& s : d.segments) {
    const Vec2 &a = d.vertices[s[0]], &b = d.vertices[s[1]], v = b - a;
    const double u = std::clamp((x - a).dot(v) / v.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (x - a - u * v).norm());
  }
  return best;
}

TEST(ResampleCurves, CircleFollowsTheMetric) {
  std::vector<Vec2> v;
  for (int i = 0; i < 400; ++i) v.emplace_back(std::cos(2 * M_PI * i / 400), std::sin(2 * M_PI * i / 400));
  const Domain input = closed_polyline(v);
  Domain d = input;
  const FunctionField f([](const Vec2&) { return metric_isotropic(0.05); });
  const CurveReport r = resample_curves(d, f);
  ASSERT_TRUE(r.applied);
  EXPECT_EQ(r.corners, 1u);
  EXPECT_EQ(r.curves, 1u);
  // 2 pi / 0.05 = 125.7 unit edges.
  EXPECT_NEAR(static_cast<double>(d.segments.size()), 126.0, 1.0);
  for (const Vec2& x : d.vertices) EXPECT_LT(distance_to_polyline(x, input), 1e-12);
  for (const auto& s : d.segments) {
    const double l = (d.vertices[s[1]] - d.vertices[s[0]]).norm() / 0.05;
    EXPECT_GT(l, 0.95);
    EXPECT_LT(l, 1.05);
  }
  // Every input vertex is within the Hausdorff tolerance of the new boundary.
  for (const Vec2& x : input.vertices) EXPECT_LE(distance_to_polyline(x, d), r.hausdorff * (1 + 1e-9));
  validate_domain(d);
}

TEST(ResampleCurves, CornersAndMarkerChangesAreKept) {
  // A square whose sides are fine polylines, with the marker changing halfway along the bottom.
  std::vector<Vec2> v;
  std::vector<int> markers;
  const int n = 50;
  for (int side = 0; side < 4; ++side)
    for (int k = 0; k < n; ++k) {
      const double t = double(k) / n;
      v.push_back(side == 0 ? Vec2(t, 0) : side == 1 ? Vec2(1, t) : side == 2 ? Vec2(1 - t, 1) : Vec2(0, 1 - t));
      markers.push_back(side == 0 && k >= n / 2 ? 7 : 1);
    }
  Domain d = closed_polyline(v, markers);
  const FunctionField f([](const Vec2&) { return metric_isotropic(0.1); });
  const CurveReport r = resample_curves(d, f);
  ASSERT_TRUE(r.applied);
  EXPECT_EQ(r.corners, 5u);  // the four corners, and (0.5, 0) where the marker changes
  for (const Vec2& c : {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1), Vec2(0.5, 0)}) {
    bool found = false;
    for (const Vec2& x : d.vertices) found = found || x == c;
    EXPECT_TRUE(found) << c.transpose();
  }
  EXPECT_EQ(d.segments.size(), 40u);  // 10 per side
}

// A required chord of a polygonal circle (mmg2d's RequiredEdges) is a curve of its own, kept as
// given with its flag, though its ends are not listed as required vertices; the rest of the circle
// is resampled. Collinear merging keeps it too.
TEST(ResampleCurves, RequiredSegmentsAreKeptAsGiven) {
  std::vector<Vec2> v;
  for (int i = 0; i < 400; ++i) v.emplace_back(std::cos(2 * M_PI * i / 400), std::sin(2 * M_PI * i / 400));
  Domain d = closed_polyline(v);
  d.required_segments.assign(d.segments.size(), 0);
  d.required_segments[100] = 1;  // from vertex 100 to 101
  const Vec2 a = v[100], b = v[101];
  const FunctionField f([](const Vec2&) { return metric_isotropic(0.05); });
  const CurveReport r = resample_curves(d, f);
  ASSERT_TRUE(r.applied);
  ASSERT_EQ(d.required_segments.size(), d.segments.size());
  std::size_t flagged = 0;
  for (std::size_t s = 0; s < d.segments.size(); ++s) {
    if (!d.segment_required(s)) continue;
    ++flagged;
    const Vec2 &p = d.vertices[d.segments[s][0]], &q = d.vertices[d.segments[s][1]];
    EXPECT_TRUE((p == a && q == b) || (p == b && q == a));
  }
  EXPECT_EQ(flagged, 1u);
  EXPECT_NEAR(static_cast<double>(d.segments.size()), 127.0, 2.0);  // resampled elsewhere
  validate_domain(d);

  // Merging: a straight side split in two, the first half required, its middle vertex not listed
  // as required: not merged.
  Domain sq = closed_polyline({{0, 0}, {0.5, 0}, {1, 0}, {1, 1}, {0, 1}});
  sq.required_segments = {1, 0, 0, 0, 0};
  EXPECT_EQ(merge_collinear_segments(sq), 0u);
  EXPECT_EQ(sq.required_segments, (std::vector<std::uint8_t>{1, 0, 0, 0, 0}));
  sq.required_segments.clear();
  EXPECT_EQ(merge_collinear_segments(sq), 1u);
}

TEST(ResampleCurves, HausdorffToleranceRefinesWhereTheCurveBends) {
  // A wavy open bottom inside a box: y = 0.02 sin(20 pi x), 400 points, coarse metric.
  std::vector<Vec2> v;
  for (int i = 0; i <= 400; ++i) v.emplace_back(i / 400.0, 0.02 * std::sin(20 * M_PI * i / 400.0));
  v.emplace_back(1, 1);
  v.emplace_back(0, 1);
  const Domain input = closed_polyline(v);
  const FunctionField f([](const Vec2&) { return metric_isotropic(0.2); });
  CurveOptions o;
  o.feature_angle = M_PI / 2;  // the wave turns gently: no corners on it
  o.hausdorff = 0.002;
  Domain d = input;
  const CurveReport r = resample_curves(d, f, o);
  ASSERT_TRUE(r.applied);
  EXPECT_GT(r.hausdorff_splits, 0u);
  for (const Vec2& x : input.vertices) EXPECT_LE(distance_to_polyline(x, d), 0.002 * (1 + 1e-9));
  for (const Vec2& x : d.vertices) EXPECT_LT(distance_to_polyline(x, input), 1e-12);
  EXPECT_LT(d.vertices.size(), input.vertices.size());
}

TEST(ResampleCurves, CrossingChordsLeaveTheDomainAsItWas) {
  // A unit circle (400 points) and a small hole just inside it, in the middle of where a chord of the
  // coarse resampled circle (13 chords) will pass: the chord would cut through the hole.
  Domain d;
  d.source = "test";
  for (int i = 0; i < 400; ++i) d.vertices.emplace_back(std::cos(2 * M_PI * i / 400), std::sin(2 * M_PI * i / 400));
  const double a = M_PI / 13, rc = 0.95;
  for (int i = 0; i < 40; ++i)
    d.vertices.emplace_back(rc * std::cos(a) + 0.03 * std::cos(2 * M_PI * i / 40), rc * std::sin(a) + 0.03 * std::sin(2 * M_PI * i / 40));
  for (std::uint32_t i = 0; i < 400; ++i) d.segments.push_back({i, (i + 1) % 400});
  for (std::uint32_t i = 0; i < 40; ++i) d.segments.push_back({400 + i, 400 + (i + 1) % 40});
  d.vertex_markers.assign(d.vertices.size(), 1);
  d.segment_markers.assign(d.segments.size(), 1);
  d.holes.emplace_back(rc * std::cos(a), rc * std::sin(a));
  validate_domain(d);
  const Domain input = d;
  const FunctionField f([](const Vec2&) { return metric_isotropic(0.5); });
  CurveOptions o;
  o.hausdorff = 1.0;  // no refinement
  const CurveReport r = resample_curves(d, f, o);
  EXPECT_FALSE(r.applied);
  // and says why (the command line warns with it): validate_domain's message about the crossing
  EXPECT_NE(r.refused.find("test"), std::string::npos) << r.refused;
  EXPECT_NE(r.refused.find("segment"), std::string::npos) << r.refused;
  EXPECT_EQ(d.vertices.size(), input.vertices.size());
  EXPECT_EQ(d.segments, input.segments);
}

}  // namespace
}  // namespace bitemesh
