// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/fields/metric_presets.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/algebra/metric.hpp"

namespace bitemesh {
namespace {

struct Frame {
  Vec2 lo, hi;
  double diag() const { return (hi - lo).norm(); }
  Vec2 centre() const { return 0.5 * (lo + hi); }
};

Frame frame_of(const Domain& d) {
  Frame f{d.vertices.front(), d.vertices.front()};
  for (const Vec2& v : d.vertices) {
    f.lo = f.lo.cwiseMin(v);
    f.hi = f.hi.cwiseMax(v);
  }
  return f;
}

// Sizes h_n across a curve and h_t along it, with the curve's tangent direction t.
Metric layer_metric(double h_n, double h_t, const Vec2& tangent) {
  h_n = std::min(h_n, h_t);
  return metric_from_radii(h_t, h_n, std::atan2(tangent.y(), tangent.x()));
}

// A preset is a FunctionField named after it (a pure function of the point: safe to share).
std::unique_ptr<MetricField> preset(const std::string& name, FunctionField::Function f) {
  return std::make_unique<FunctionField>(std::move(f), "preset " + name);
}

}  // namespace

std::vector<std::string_view> builtin_metric_names() { return {"iso", "aniso", "rotated", "layer", "front", "wall"}; }

std::unique_ptr<MetricField> builtin_metric(std::string_view name, const Domain& domain) {
  if (domain.vertices.empty()) throw InvalidInput("the domain has no vertices", {domain.source, 0, "metric preset"});
  const Frame f = frame_of(domain);
  const double D = f.diag();
  const Vec2 c = f.centre();
  const std::string n(name);
  if (name == "iso") return preset(n, [D](const Vec2&) { return metric_isotropic(D / 50); });
  if (name == "aniso")
    return preset(n, [D](const Vec2&) { return metric_from_radii(D / 15, D / 150, 0.0); });
  if (name == "rotated") {
    const double x0 = f.lo.x(), w = std::max(f.hi.x() - f.lo.x(), 1e-300);
    return preset(n, [=](const Vec2& p) { return metric_from_radii(D / 15, D / 150, M_PI * (p.x() - x0) / w); });
  }
  if (name == "layer")
    return preset(n, [=](const Vec2& p) {
      return layer_metric(D / 2000 + 0.2 * std::abs(p.y() - c.y()), D / 40, Vec2(1, 0));
    });
  if (name == "front")
    return preset(n, [=](const Vec2& p) {
      const Vec2 r = p - c;
      const double rho = r.norm();
      const Vec2 t = rho > 0 ? Vec2(-r.y(), r.x()) / rho : Vec2(1, 0);
      return layer_metric(D / 1000 + 0.2 * std::abs(rho - D / 5), D / 50, t);
    });
  if (name == "wall") {
    std::vector<std::array<Vec2, 2>> walls;
    for (std::size_t s = 0; s < domain.segments.size(); ++s)
      if (s < domain.segment_markers.size() && domain.segment_markers[s] == 2)
        walls.push_back({domain.vertices[domain.segments[s][0]], domain.vertices[domain.segments[s][1]]});
    if (walls.empty())
      for (const auto& s : domain.segments) walls.push_back({domain.vertices[s[0]], domain.vertices[s[1]]});
    return preset(n, [=](const Vec2& p) {
      double best = 1e300;
      Vec2 tangent(1, 0);
      for (const auto& [a, b] : walls) {
        const Vec2 v = b - a;
        const double u = std::clamp((p - a).dot(v) / v.squaredNorm(), 0.0, 1.0);
        const double d = (p - a - u * v).norm();
        if (d < best) {
          best = d;
          tangent = v.normalized();
        }
      }
      return layer_metric(D / 3000 + 0.15 * best, D / 60, tangent);
    });
  }
  std::string names;
  for (const auto& k : builtin_metric_names()) {
    if (!names.empty()) names += ", ";
    names += k;
  }
  throw InvalidInput("unknown metric preset '" + n + "' (known: " + names + ")", {{}, 0, "metric"});
}

}  // namespace bitemesh
