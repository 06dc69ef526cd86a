// SPDX-License-Identifier: BSD-3-Clause
// Tests of the id R-tree (index/box_tree.hpp) against brute force.
#include "bitemesh/index/box_tree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace bitemesh::index {
namespace {

bool covers(const Box& b, double x, double y) { return b.lo[0] <= x && x <= b.hi[0] && b.lo[1] <= y && y <= b.hi[1]; }
bool intersects(const Box& a, const Box& b) {
  return a.lo[0] <= b.hi[0] && b.lo[0] <= a.hi[0] && a.lo[1] <= b.hi[1] && b.lo[1] <= a.hi[1];
}
double distance2(const Box& b, double x, double y) {
  const double dx = std::max({b.lo[0] - x, 0.0, x - b.hi[0]}), dy = std::max({b.lo[1] - y, 0.0, y - b.hi[1]});
  return dx * dx + dy * dy;
}

std::vector<Box> random_boxes(int n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0, 1), s(0, 0.02);
  std::vector<Box> boxes;
  for (int i = 0; i < n; ++i) {
    const double x = u(g), y = u(g), w = s(g), h = s(g);
    boxes.push_back({{x, y}, {x + w, y + h}});
  }
  return boxes;
}

TEST(BoxTree, QueriesMatchBruteForce) {
  const auto boxes = random_boxes(5000, 1);
  const BoxTree tree(boxes);
  EXPECT_EQ(tree.size(), boxes.size());
  std::mt19937_64 g(2);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  for (int q = 0; q < 500; ++q) {
    const double x = u(g), y = u(g);
    std::vector<std::uint32_t> got, want;
    tree.query_point(x, y, got);
    for (std::uint32_t i = 0; i < boxes.size(); ++i)
      if (covers(boxes[i], x, y)) want.push_back(i);
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, want);
    std::array<std::uint32_t, 4> buf;
    ASSERT_EQ(tree.query_point(x, y, buf), want.size());
    const Box window{{x, y}, {x + 0.05, y + 0.05}};
    got.clear(), want.clear();
    tree.query_box(window, got);
    for (std::uint32_t i = 0; i < boxes.size(); ++i)
      if (intersects(boxes[i], window)) want.push_back(i);
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, want);
    // The nearest box is at the brute-force minimum distance.
    got.clear();
    tree.query_nearest(x, y, 1, got);
    ASSERT_EQ(got.size(), 1u);
    double best = 1e300;
    for (const Box& b : boxes) best = std::min(best, distance2(b, x, y));
    ASSERT_DOUBLE_EQ(distance2(boxes[got[0]], x, y), best);
  }
}

TEST(BoxTree, InsertAndRemoveById) {
  BoxTree tree;
  tree.insert(10, {{0, 0}, {1, 1}});
  tree.insert(3, {{2, 2}, {3, 3}});
  std::vector<std::uint32_t> out;
  tree.query_point(0.5, 0.5, out);
  EXPECT_EQ(out, std::vector<std::uint32_t>{10});
  EXPECT_TRUE(tree.remove(10));
  EXPECT_FALSE(tree.remove(10));
  out.clear();
  tree.query_point(0.5, 0.5, out);
  EXPECT_TRUE(out.empty());
  tree.insert(3, {{5, 5}, {6, 6}});  // re-inserting an id moves it
  EXPECT_EQ(tree.size(), 1u);
  out.clear();
  tree.query_point(5.5, 5.5, out);
  EXPECT_EQ(out, std::vector<std::uint32_t>{3});
}

}  // namespace
}  // namespace bitemesh::index
