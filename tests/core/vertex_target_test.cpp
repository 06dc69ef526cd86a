// SPDX-License-Identifier: BSD-3-Clause
// Tests of the target vertex count (core/vertex_target.hpp) and the scaled field it meshes for.
#include "bitemesh/core/vertex_target.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "core/test_util.hpp"

namespace bitemesh {
namespace {

TEST(ScaledField, IsTheBaseTimesTheScale) {
  const ExpressionField base(ExpressionField::Form::kSizes, "0.1 + x", "0.02", "y");
  const ScaledField f(base, 2.5);
  const std::vector<Vec2> p{Vec2(0.1, 0.2), Vec2(0.7, -0.3), Vec2(2, 3)};
  std::vector<Metric> many(p.size());
  f.at_many(p, many);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Metric want = 2.5 * base.at(p[k]);
    EXPECT_EQ(f.at(p[k]), want);
    EXPECT_EQ(many[k], want);
    std::uint32_t hint = MetricField::kNoHint;
    EXPECT_EQ(f.at_near(p[k], hint), want);
  }
  EXPECT_NE(f.describe().find("scaled by 2.5"), std::string::npos);
  EXPECT_THROW(ScaledField(base, 0.0), InvalidInput);
  EXPECT_THROW(ScaledField(base, std::nan("")), InvalidInput);
}

Result mesh(const Domain& d, const MetricField& m) {
  Options o;
  o.measure = false;
  return generate(d, &m, o);
}

TEST(VertexTarget, HitsTheCountWhereTheMetricAloneDecides) {
  const Domain square = builtin_domain("square");
  const ExpressionField iso = ExpressionField::isotropic("0.03 + 0.05 * x");
  for (const double n : {300.0, 2000.0, 9000.0}) {
    SCOPED_TRACE(n);
    VertexTargetReport r;
    const Result res = generate_to_vertex_count(iso, {n}, [&](const MetricField& m) { return mesh(square, m); }, &r);
    EXPECT_TRUE(r.reached);
    EXPECT_EQ(r.vertices, res.mesh.vertices.size());
    EXPECT_LE(std::abs(static_cast<double>(r.vertices) / n - 1.0), 0.02);
    EXPECT_LE(r.meshes, 4);
    // The mesh returned is the one for the scale reported: meshing s M again gives the same mesh.
    const ScaledField again(iso, r.scale);
    EXPECT_EQ(r.scale == 1.0 ? mesh(square, iso).mesh.vertices : mesh(square, again).mesh.vertices, res.mesh.vertices);
  }
}

TEST(VertexTarget, AnUnreachableCountGivesTheClosestMesh) {
  // hmin = the size: no scale makes the mesh finer, so 10 times the count cannot be reached.
  const Domain square = builtin_domain("square");
  const ExpressionField iso = ExpressionField::isotropic("0.05");
  Options o;
  o.measure = false;
  o.spacing.hmin = 0.05;
  const std::size_t base = generate(square, &iso, o).mesh.vertices.size();
  std::vector<std::size_t> counts;
  VertexTargetReport r;
  const Result res = generate_to_vertex_count(iso, {10.0 * static_cast<double>(base), 0.02, 4}, [&](const MetricField& m) {
    Result x = generate(square, &m, o);
    counts.push_back(x.mesh.vertices.size());
    return x;
  }, &r);
  EXPECT_FALSE(r.reached);
  EXPECT_EQ(r.meshes, 4);
  ASSERT_EQ(counts.size(), 4u);
  std::size_t closest = 0;
  for (std::size_t c : counts) closest = std::max(closest, c);
  EXPECT_EQ(res.mesh.vertices.size(), closest);
  EXPECT_EQ(r.vertices, closest);
}

TEST(VertexTarget, BadTargetsAreRefused) {
  const ExpressionField iso = ExpressionField::isotropic("0.1");
  const auto never = [](const MetricField&) -> Result {
    ADD_FAILURE() << "meshed";
    return {};
  };
  EXPECT_NE(test::error_of([&] { generate_to_vertex_count(iso, {0.0}, never); }).find("finite and positive"), std::string::npos);
  EXPECT_NE(test::error_of([&] { generate_to_vertex_count(iso, {100.0, 1.5}, never); }).find("tolerance"), std::string::npos);
  EXPECT_NE(test::error_of([&] { generate_to_vertex_count(iso, {100.0, 0.02, 0}, never); }).find("at least one mesh"),
            std::string::npos);
}

}  // namespace
}  // namespace bitemesh
