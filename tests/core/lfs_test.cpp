// Tests of the local feature size (core/lfs.hpp) on shapes whose lfs is known by hand.
#include "bitemesh/core/lfs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

TEST(LocalFeatureSize, IsOneLipschitzAndPositive) {
  for (const Domain& d : {l_shape(), annulus(0.5, 1.0, 48), naca0012_in_box(30)}) {
    const LocalFeatureSize lfs(d);
    std::mt19937_64 g(3);
    std::uniform_real_distribution<double> u(-1.5, 1.5), s(-0.05, 0.05);
    for (int k = 0; k < 3000; ++k) {
      const Vec2 x(u(g), u(g)), y = x + Vec2(s(g), s(g));
      const double a = lfs.at(x), b = lfs.at(y);
      ASSERT_GT(a, 0.0);
      ASSERT_LE(std::abs(a - b), (x - y).norm() * (1 + 1e-12) + 1e-15) << x.transpose() << " | " << y.transpose();
    }
  }
}

TEST(LocalFeatureSize, AirfoilIsFineAtTheTrailingEdge) {
  const LocalFeatureSize lfs(naca0012_in_box(40));
  // Near the closed trailing edge the surfaces meet: lfs goes to the local panel size.
  EXPECT_LT(lfs.at(Vec2(1.0, 0.0)), 0.01);
  EXPECT_GT(lfs.at(Vec2(-1.0, 0.0)), 0.5);
}

}  // namespace
}  // namespace bitemesh
