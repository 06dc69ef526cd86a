// SPDX-License-Identifier: BSD-3-Clause
// Tests of the P1 solution transfer (core/fields/transfer.hpp) and the locator it walks with.
#include "bitemesh/core/fields/transfer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/mesh_locator.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

// Three linear components: what P1 reproduces exactly.
std::array<double, 3> linear(const Vec2& p) { return {2.0 * p.x() - 3.0 * p.y() + 1.0, p.x() + p.y(), 5.0 * p.y() - 0.5}; }

std::vector<double> linear_values(const Mesh& m) {
  std::vector<double> v;
  for (const Vec2& p : m.vertices)
    for (double x : linear(p)) v.push_back(x);
  return v;
}

TEST(Transfer, ExactOnLinearFieldsInsideAnUnstructuredMesh) {
  const Mesh from = test::grid_mesh(17, 0.3, 4);
  std::mt19937_64 g(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec2> points(5000);
  for (Vec2& p : points) p = Vec2(u(g), u(g));
  const std::vector<double> out = transfer_p1(from, linear_values(from), 3, points);
  ASSERT_EQ(out.size(), 3 * points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(out[3 * i + c], linear(points[i])[c], 1e-12) << i << " " << c;
}

TEST(Transfer, TheOldVerticesKeepTheirValues) {
  // At the old mesh's own vertices the transfer gives back the values, whatever they are.
  const Mesh from = test::grid_mesh(9, 0.3, 2);
  std::mt19937_64 g(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> values(from.vertices.size() * 2);
  for (double& x : values) x = n(g);
  const std::vector<double> out = transfer_p1(from, values, 2, from.vertices);
  for (std::size_t i = 0; i < values.size(); ++i) ASSERT_NEAR(out[i], values[i], 1e-13 * (1 + std::abs(values[i]))) << i;
}

TEST(Transfer, APointOutsideTakesTheValueAtTheNearestPoint) {
  const Mesh from = test::grid_mesh(6);
  const std::vector<double> values = linear_values(from);
  // Beyond the side x = 1 (the nearest point is (1, y)), and beyond the corner (1, 1).
  const std::vector<Vec2> points{Vec2(1.2, 0.37), Vec2(-0.05, 0.61), Vec2(1.3, 1.4), Vec2(0.52, -0.01)};
  const std::vector<Vec2> nearest{Vec2(1.0, 0.37), Vec2(0.0, 0.61), Vec2(1.0, 1.0), Vec2(0.52, 0.0)};
  const std::vector<double> out = transfer_p1(from, values, 3, points);
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[3 * i + c], linear(nearest[i])[c], 1e-12) << i << " " << c;
}

TEST(Transfer, TheSameValuesInAnyOrderOfThePoints) {
  // The walk from the previous point's triangle must land where the tree's search lands: each
  // point's values do not depend on which points came before it.
  const Mesh from = test::grid_mesh(20, 0.35, 7);
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> values(from.vertices.size());
  for (double& x : values) x = n(g);
  std::vector<Vec2> points(3000);
  for (Vec2& p : points) p = Vec2(u(g), u(g));
  for (int k = 0; k < 50; ++k) points.push_back(from.vertices[static_cast<std::size_t>(k) * 7]);  // on vertices and edges
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return points[a].x() < points[b].x(); });
  std::vector<Vec2> sorted;
  for (std::size_t i : order) sorted.push_back(points[i]);
  const std::vector<double> a = transfer_p1(from, values, 1, points), b = transfer_p1(from, values, 1, sorted);
  const MeshLocator locator(from, false);  // the tree alone
  for (std::size_t k = 0; k < order.size(); ++k) {
    ASSERT_EQ(a[order[k]], b[k]) << order[k];
    const MeshLocator::Location loc = locator.locate(from, points[order[k]]);
    double v = 0.0;
    for (int j = 0; j < 3; ++j) v += loc.weights[j] * values[from.t2v[loc.triangle][j]];
    ASSERT_EQ(a[order[k]], v) << order[k];
  }
}

TEST(Transfer, BadInputsAreRefusedByName) {
  Mesh from = test::grid_mesh(3);
  const std::vector<Vec2> p{Vec2(0.5, 0.5)};
  std::vector<double> values(from.vertices.size(), 1.0);
  EXPECT_NE(test::error_of([&] { transfer_p1(from, values, 2, p); }).find("values for 16 vertices of 2 each"), std::string::npos);
  EXPECT_NE(test::error_of([&] { transfer_p1(from, values, 0, p); }).find("at least one value"), std::string::npos);
  values[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(test::error_of([&] { transfer_p1(from, values, 1, p); }).find("grid: vertex 6: a value to transfer is not finite"),
            std::string::npos);
  from.t2v.clear();
  EXPECT_NE(test::error_of([&] { transfer_p1(from, values, 1, p); }).find("no triangles"), std::string::npos);
}

}  // namespace
}  // namespace bitemesh
