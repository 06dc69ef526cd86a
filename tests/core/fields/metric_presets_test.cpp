// SPDX-License-Identifier: BSD-3-Clause
// Tests of the metric presets (core/fields/metric_presets.hpp) against their definitions in closed
// form on the unit square (diagonal D = sqrt 2, centre (0.5, 0.5)): the radii and directions at
// points where each is known exactly, the wall preset's choice of walls, and the refusals.
#include "bitemesh/core/fields/metric_presets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/error.hpp"

namespace bitemesh {
namespace {

const double D = std::sqrt(2.0);

// M = diag(1 / hx^2, 1 / hy^2): the radius hx along x and hy along y.
void expect_axes(const Metric& m, double hx, double hy, const char* where) {
  EXPECT_NEAR(m(0, 0) * hx * hx, 1.0, 1e-12) << where;
  EXPECT_NEAR(m(1, 1) * hy * hy, 1.0, 1e-12) << where;
  EXPECT_NEAR(m(0, 1) / std::sqrt(m(0, 0) * m(1, 1)), 0.0, 1e-12) << where;
}

TEST(MetricPresets, EachPresetIsItsFormula) {
  const Domain sq = unit_square();
  const auto at = [&](const char* name, double x, double y) { return builtin_metric(name, sq)->at(Vec2(x, y)); };
  expect_axes(at("iso", 0.3, 0.9), D / 50, D / 50, "iso");
  expect_axes(at("aniso", 0.1, 0.7), D / 15, D / 150, "aniso");
  // rotated: the long axis turns by pi across x, so it is along y at x = 0.5 and along x again at 1.
  expect_axes(at("rotated", 0.0, 0.2), D / 15, D / 150, "rotated at x = 0");
  expect_axes(at("rotated", 0.5, 0.2), D / 150, D / 15, "rotated at x = 0.5");
  expect_axes(at("rotated", 1.0, 0.2), D / 15, D / 150, "rotated at x = 1");
  // layer: D / 2000 across the line y = 0.5, growing by 0.2 per unit distance, D / 40 along x.
  expect_axes(at("layer", 0.8, 0.5), D / 40, D / 2000, "layer on its line");
  expect_axes(at("layer", 0.8, 0.55), D / 40, D / 2000 + 0.2 * 0.05, "layer 0.05 off");
  expect_axes(at("layer", 0.8, 1.0), D / 40, D / 40, "layer far: isotropic at D / 40");
  // front: a circle of radius D / 5 round the centre, D / 1000 across it, D / 50 along it; on the
  // circle's rightmost point the tangent is y.
  expect_axes(at("front", 0.5 + D / 5, 0.5), D / 1000, D / 50, "front on its circle");
  expect_axes(at("front", 0.5, 0.5 + D / 5 + 0.02), D / 50, D / 1000 + 0.2 * 0.02, "front 0.02 outside, at the top");
  for (const auto& name : builtin_metric_names())
    EXPECT_EQ(builtin_metric(name, sq)->describe(), "preset " + std::string(name));
}

TEST(MetricPresets, WallFollowsTheMarkedWallsOrEverySegment) {
  // Marker 2 on the top side only: near the bottom the wall is still the top.
  Domain d = unit_square();
  d.segment_markers = {1, 1, 2, 1};  // bottom, right, top, left (counter-clockwise from the origin)
  const auto wall = builtin_metric("wall", d);
  expect_axes(wall->at(Vec2(0.5, 0.9)), D / 60, D / 3000 + 0.15 * 0.1, "0.1 below the top wall");
  expect_axes(wall->at(Vec2(0.5, 0.1)), D / 60, D / 60, "0.9 below it: isotropic at D / 60");
  // No marker 2: every segment is a wall; 0.1 from the left side, the tangent is y.
  Domain plain = unit_square();
  plain.segment_markers.assign(4, 1);
  expect_axes(builtin_metric("wall", plain)->at(Vec2(0.1, 0.5)), D / 3000 + 0.15 * 0.1, D / 60, "0.1 from the left side");
}

TEST(MetricPresets, RefusalsNameWhatIsWrong) {
  try {
    builtin_metric("isotropic", unit_square());
    FAIL() << "an unknown preset was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("unknown metric preset 'isotropic' (known: iso, aniso, rotated, layer, front, wall)"),
              std::string::npos)
        << e.what();
  }
  Domain empty;
  empty.source = "nothing";
  EXPECT_THROW(builtin_metric("iso", empty), InvalidInput);
}

}  // namespace
}  // namespace bitemesh
