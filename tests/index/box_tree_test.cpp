// SPDX-License-Identifier: BSD-3-Clause
// Tests of the id R-tree (index/box_tree.hpp) against brute force.
#include "bitemesh/index/box_tree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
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
    // The buffer form: the count of all matches, and the first min(count, 4) of them stored,
    // each one a true match, none twice; with a buffer as large as the count, all of them.
    std::array<std::uint32_t, 4> buf;
    const std::size_t count = tree.query_point(x, y, buf);
    ASSERT_EQ(count, want.size());
    std::vector<std::uint32_t> stored(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(count, buf.size())));
    std::sort(stored.begin(), stored.end());
    ASSERT_TRUE(std::adjacent_find(stored.begin(), stored.end()) == stored.end());
    for (const std::uint32_t i : stored) ASSERT_TRUE(std::binary_search(want.begin(), want.end(), i)) << i;
    std::vector<std::uint32_t> large(want.size() + 1, 0xffffffffu);
    ASSERT_EQ(tree.query_point(x, y, std::span<std::uint32_t>(large)), want.size());
    large.resize(want.size());
    std::sort(large.begin(), large.end());
    ASSERT_EQ(large, want);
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
    // k = 5: the five smallest brute-force distances, in both forms.
    std::vector<double> all;
    for (const Box& b : boxes) all.push_back(distance2(b, x, y));
    std::sort(all.begin(), all.end());
    got.clear();
    tree.query_nearest(x, y, 5, got);
    std::array<std::uint32_t, 5> five;
    ASSERT_EQ(tree.query_nearest(x, y, five), 5u);
    for (const auto& ids : {got, std::vector<std::uint32_t>(five.begin(), five.end())}) {
      ASSERT_EQ(ids.size(), 5u);
      std::vector<double> d;
      for (const std::uint32_t i : ids) d.push_back(distance2(boxes[i], x, y));
      std::sort(d.begin(), d.end());
      for (int k = 0; k < 5; ++k) ASSERT_DOUBLE_EQ(d[k], all[k]) << "the " << k << "th nearest";
      ASSERT_EQ(std::set<std::uint32_t>(ids.begin(), ids.end()).size(), 5u);
    }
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
