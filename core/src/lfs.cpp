#include "bitemesh/core/lfs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bitemesh {

LocalFeatureSize::LocalFeatureSize(const Domain& d) : vertices_(d.vertices), segments_(d.segments) {
  std::vector<index::Box> boxes;
  boxes.reserve(vertices_.size() + segments_.size());
  for (const Vec2& v : vertices_) boxes.push_back(index::Box::around(v.x(), v.y()));
  for (const auto& s : segments_) {
    const Vec2 &a = vertices_[s[0]], &b = vertices_[s[1]];
    boxes.push_back({{std::min(a.x(), b.x()), std::min(a.y(), b.y())}, {std::max(a.x(), b.x()), std::max(a.y(), b.y())}});
  }
  tree_ = index::BoxTree(boxes);
}

double LocalFeatureSize::distance(std::uint32_t f, const Vec2& p) const {
  const auto nv = static_cast<std::uint32_t>(vertices_.size());
  if (f < nv) return (vertices_[f] - p).norm();
  const Vec2 &a = vertices_[segments_[f - nv][0]], &b = vertices_[segments_[f - nv][1]];
  const Vec2 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

bool LocalFeatureSize::incident(std::uint32_t f, std::uint32_t g) const {
  const auto nv = static_cast<std::uint32_t>(vertices_.size());
  if (f == g) return true;
  if (f < nv && g < nv) return false;
  if (f >= nv && g >= nv) {
    const auto &s = segments_[f - nv], &t = segments_[g - nv];
    return s[0] == t[0] || s[0] == t[1] || s[1] == t[0] || s[1] == t[1];
  }
  const std::uint32_t v = f < nv ? f : g;
  const auto& s = segments_[(f < nv ? g : f) - nv];
  return s[0] == v || s[1] == v;
}

double LocalFeatureSize::box_distance(std::uint32_t f, const Vec2& p) const {
  const auto nv = static_cast<std::uint32_t>(vertices_.size());
  const Vec2 a = f < nv ? vertices_[f] : vertices_[segments_[f - nv][0]];
  const Vec2 b = f < nv ? vertices_[f] : vertices_[segments_[f - nv][1]];
  const Vec2 lo = a.cwiseMin(b), hi = a.cwiseMax(b);
  const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()});
  const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()});
  return std::hypot(dx, dy);
}

double LocalFeatureSize::at(const Vec2& p) const {
  const std::size_t total = vertices_.size() + segments_.size();
  struct Near {
    double d;
    std::uint32_t f;
  };
  std::vector<std::uint32_t> ids;
  std::vector<Near> near;
  for (std::size_t k = 16;; k *= 2) {
    k = std::min(k, total);
    ids.clear();
    tree_.query_nearest(p.x(), p.y(), static_cast<unsigned>(k), ids);
    near.clear();
    double frontier = 0.0;  // the largest box distance examined: no unexamined feature is nearer
    for (std::uint32_t f : ids) {
      near.push_back({distance(f, p), f});
      frontier = std::max(frontier, box_distance(f, p));
    }
    std::sort(near.begin(), near.end(), [](const Near& a, const Near& b) { return a.d < b.d || (a.d == b.d && a.f < b.f); });
    // The first j with a non-incident i < j gives lfs = d_j.
    double answer = std::numeric_limits<double>::infinity();
    for (std::size_t j = 1; j < near.size() && !std::isfinite(answer); ++j)
      for (std::size_t i = 0; i < j; ++i)
        if (!incident(near[i].f, near[j].f)) {
          answer = near[j].d;
          break;
        }
    if (k == total || answer <= frontier) return answer;
  }
}

}  // namespace bitemesh
