// SPDX-License-Identifier: BSD-3-Clause
// Tests of the metric fields (core/fields/metric_field.hpp).
#include "bitemesh/core/fields/metric_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

#include "core/test_util.hpp"

namespace bitemesh {
namespace {

using test::error_of;

TEST(FunctionField, ReturnsAndValidates) {
  const FunctionField f([](const Vec2& p) { return metric_from_radii(1.0 + p.x(), 0.5, 0.3); }, "my field");
  EXPECT_EQ(f.at(Vec2(1, 0)), metric_from_radii(2.0, 0.5, 0.3));
  const FunctionField bad([](const Vec2& p) { return Metric(Metric::Identity() * p.x()); }, "ramp");
  EXPECT_NO_THROW(bad.at(Vec2(1, 0)));
  const std::string e = error_of([&] { bad.at(Vec2(-1, 2)); });
  EXPECT_NE(e.find("ramp at (-1, 2)"), std::string::npos) << e;
  EXPECT_NE(e.find("not positive definite"), std::string::npos) << e;
}

TEST(ExpressionField, SizesForm) {
  const ExpressionField f(ExpressionField::Form::kSizes, "0.1 + x", "0.05 * (1 + y^2)", "pi / 4");
  for (const Vec2& p : {Vec2(0, 0), Vec2(0.3, -2), Vec2(5, 1)}) {
    const Metric want = metric_from_radii(0.1 + p.x(), 0.05 * (1 + p.y() * p.y()), M_PI / 4);
    EXPECT_LT((f.at(p) - want).norm(), 1e-12 * want.norm()) << p.transpose();
  }
  EXPECT_NE(f.describe().find("h2 = 0.05 * (1 + y^2)"), std::string::npos);
}

TEST(ExpressionField, MatrixFormAndIsotropic) {
  const ExpressionField f(ExpressionField::Form::kMatrix, "100", "10 * x", "4");
  Metric want;
  want << 100, 5, 5, 4;
  EXPECT_EQ(f.at(Vec2(0.5, 7)), want);
  const ExpressionField iso = ExpressionField::isotropic("0.01 + 0.1 * sqrt(x^2 + y^2)");
  EXPECT_LT((iso.at(Vec2(3, 4)) - metric_isotropic(0.51)).norm(), 1e-10);
}

TEST(ExpressionField, SyntaxErrorsNameTheExpression) {
  const std::string e1 = error_of([] { ExpressionField(ExpressionField::Form::kSizes, "0.1", "0.1 +* x", "0"); });
  EXPECT_NE(e1.find("h2 = '0.1 +* x'"), std::string::npos) << e1;
  EXPECT_NE(e1.find("position"), std::string::npos) << e1;
  const std::string e2 = error_of([] { ExpressionField(ExpressionField::Form::kMatrix, "1", "0", "z"); });
  EXPECT_NE(e2.find("m22 = 'z'"), std::string::npos) << e2;
  const std::string e3 = error_of([] { ExpressionField(ExpressionField::Form::kSizes, "1, 2", "1", "0"); });
  EXPECT_NE(e3.find("single expression"), std::string::npos) << e3;
}

TEST(ExpressionField, BadValuesNameThePoint) {
  const ExpressionField neg(ExpressionField::Form::kSizes, "x", "1", "0");
  const std::string e = error_of([&] { neg.at(Vec2(-0.5, 2)); });
  EXPECT_NE(e.find("at (-0.5, 2)"), std::string::npos) << e;
  EXPECT_NE(e.find("h1 = -0.5"), std::string::npos) << e;
  EXPECT_THROW(ExpressionField(ExpressionField::Form::kSizes, "log(x)", "1", "0").at(Vec2(-1, 0)), InvalidMetric);
  EXPECT_THROW(ExpressionField(ExpressionField::Form::kMatrix, "1", "2", "1").at(Vec2(0, 0)), InvalidMetric);
  EXPECT_THROW(ExpressionField(ExpressionField::Form::kMatrix, "1", "0", "1/x").at(Vec2(0, 0)), InvalidMetric);
}

TEST(ExpressionField, ConcurrentEvaluationMatchesSequential) {
  const ExpressionField f(ExpressionField::Form::kSizes, "0.01 + 0.1 * abs(y - 0.3 * sin(5 * x))", "0.2", "atan(1.5 * cos(5 * x))");
  std::vector<Vec2> pts;
  for (int i = 0; i < 4000; ++i) pts.emplace_back(std::cos(i * 0.37), std::sin(i * 0.61));
  std::vector<Metric> seq(pts.size());
  f.at_many(pts, seq);
  std::vector<std::vector<Metric>> par(4, std::vector<Metric>(pts.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = 0; i < pts.size(); ++i) par[t][i] = f.at(pts[i]);
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t)
    for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(par[t][i], seq[i]);
}

}  // namespace
}  // namespace bitemesh
