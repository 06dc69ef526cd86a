// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/quality/mesh_validator.hpp"

#include <algorithm>
#include <string>
#include <limits>
#include <numeric>

#include "bitemesh/core/algebra/predicates.hpp"
#include "bitemesh/index/box_tree.hpp"

namespace bitemesh {
namespace {

std::string tri_name(std::size_t t) { return "triangle " + std::to_string(t); }

}  // namespace

namespace {

double distance_to_segment(const Vec2& x, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double u = d.squaredNorm() > 0 ? std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - a - u * d).norm();
}

// Segments indexed by their boxes: the distance from a point to the nearest one, if within r.
class SegmentIndex {
 public:
  explicit SegmentIndex(std::vector<std::array<Vec2, 2>> s) : s_(std::move(s)) {
    std::vector<index::Box> boxes;
    for (const auto& [a, b] : s_)
      boxes.push_back(index::Box::spanning(a.x(), a.y(), b.x(), b.y()));
    tree_ = index::BoxTree(boxes);
  }
  // The distance to the nearest segment when it is at most r, else +inf.
  double within(const Vec2& x, double r) const {
    ids_.clear();
    tree_.query_box({{x.x() - r, x.y() - r}, {x.x() + r, x.y() + r}}, ids_);
    double best = std::numeric_limits<double>::infinity();
    for (const std::uint32_t i : ids_) best = std::min(best, distance_to_segment(x, s_[i][0], s_[i][1]));
    return best <= r ? best : std::numeric_limits<double>::infinity();
  }

 private:
  std::vector<std::array<Vec2, 2>> s_;
  index::BoxTree tree_;
  mutable std::vector<std::uint32_t> ids_;
};

template <class Fail>
void check_polyline(std::span<const Vec2> v, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges,
                    const MeshCheckOptions& o, Fail&& fail) {
  // Mesh boundary edges: the edges that appear once in the sorted list of all triangle edges.
  std::vector<std::array<Vec2, 2>> boundary;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) boundary.push_back({v[edges[i].first], v[edges[i].second]});
    i = j;
  }
  Vec2 lo = o.polyline[0][0], hi = lo;
  for (const auto& [a, b] : o.polyline) lo = lo.cwiseMin(a).cwiseMin(b), hi = hi.cwiseMax(a).cwiseMax(b);
  const double on = o.on_segment_tolerance * std::max((hi - lo).norm(), 1e-300);
  const double tol = o.hausdorff * (1.0 + 1e-12) + on;
  const SegmentIndex poly(o.polyline), mesh(boundary);
  auto name = [](const Vec2& x) {  // appended piece by piece: GCC 12's -Wrestrict misfires on "(" + ...
    std::string n = "(";
    n += std::to_string(x.x());
    n += ", ";
    n += std::to_string(x.y());
    n += ")";
    return n;
  };
  for (const Vec2& x : o.on_polyline)
    if (!(poly.within(x, on) <= on)) {
      fail("chord end " + name(x) + " is not on the input polyline");
      return;
    }
  for (const auto& [a, b] : boundary) {
    for (int t = 0; t <= 10; ++t) {
      const Vec2 x = a + (t / 10.0) * (b - a);
      if (!(poly.within(x, tol) <= tol)) {
        fail("boundary edge " + name(a) + " - " + name(b) + " strays further than " + std::to_string(o.hausdorff) +
             " from the input polyline");
        return;
      }
    }
  }
  for (const auto& [a, b] : o.polyline)
    for (int t = 0; t <= 10; ++t) {
      const Vec2 x = a + (t / 10.0) * (b - a);
      if (!(mesh.within(x, tol) <= tol)) {
        fail("the input polyline at " + name(x) + " is further than " + std::to_string(o.hausdorff) +
             " from the mesh boundary");
        return;
      }
    }
}

}  // namespace

MeshCheck check_mesh(std::span<const Vec2> v, std::span<const std::array<std::uint32_t, 3>> t2v,
                     std::span<const std::array<std::uint32_t, 3>> t2t, const MeshCheckOptions& o) {
  MeshCheck r;
  auto fail = [&](std::string what) {
    if (r.ok) {
      r.ok = false;
      r.problem = std::move(what);
    }
  };
  constexpr std::uint32_t kNone = 0xffffffffu;
  // Orientation, by the exact predicate, and the area sum (Neumaier-compensated).
  double sum = 0.0, comp = 0.0;
  for (std::size_t t = 0; t < t2v.size(); ++t) {
    const auto& tri = t2v[t];
    for (std::uint32_t i : tri)
      if (i >= v.size()) {
        fail(tri_name(t) + " refers to vertex " + std::to_string(i) + " of " + std::to_string(v.size()));
        return r;
      }
    if (orient2d(v[tri[0]], v[tri[1]], v[tri[2]]) <= 0) fail(tri_name(t) + " is not positively oriented");
    const Vec2 a = v[tri[1]] - v[tri[0]], b = v[tri[2]] - v[tri[0]];
    const double area = 0.5 * (a.x() * b.y() - a.y() * b.x());
    const double s = sum + area;
    comp += std::abs(sum) >= std::abs(area) ? (sum - s) + area : (area - s) + sum;
    sum = s;
  }
  r.area = sum + comp;
  // Neighbour symmetry: t2t[t][i] = u means u's neighbour across the same edge is t.
  if (!t2t.empty()) {
    if (t2t.size() != t2v.size()) fail("t2t has " + std::to_string(t2t.size()) + " rows for " + std::to_string(t2v.size()) + " triangles");
    for (std::size_t t = 0; t < t2t.size() && r.ok; ++t)
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t u = t2t[t][i];
        if (u == kNone) continue;
        const std::uint32_t a = t2v[t][(i + 1) % 3], b = t2v[t][(i + 2) % 3];
        bool back = false;
        for (int j = 0; j < 3; ++j)
          back = back || (t2t[u][j] == t && t2v[u][(j + 1) % 3] == b && t2v[u][(j + 2) % 3] == a);
        if (!back) fail(tri_name(t) + ": its neighbour " + std::to_string(u) + " across edge " + std::to_string(i) + " does not point back");
      }
  }
  // No duplicate vertices among those used.
  std::vector<std::uint32_t> used;
  for (const auto& tri : t2v) used.insert(used.end(), tri.begin(), tri.end());
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  std::vector<std::uint32_t> by_pos = used;
  std::sort(by_pos.begin(), by_pos.end(), [&](std::uint32_t a, std::uint32_t b) {
    return v[a].x() < v[b].x() || (v[a].x() == v[b].x() && v[a].y() < v[b].y());
  });
  for (std::size_t k = 0; k + 1 < by_pos.size(); ++k)
    if (v[by_pos[k]] == v[by_pos[k + 1]])
      fail("vertices " + std::to_string(by_pos[k]) + " and " + std::to_string(by_pos[k + 1]) + " are at the same position");
  // Every edge in one triangle, or in two that run it in opposite directions: an edge in three
  // triangles, or twice the same way, is a fold (the orientations and the area may still pass).
  {
    std::vector<std::array<std::uint32_t, 3>> directed;  // (low, high, 1 if low -> high)
    for (const auto& tri : t2v)
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t a = tri[i], b = tri[(i + 1) % 3];
        directed.push_back({std::min(a, b), std::max(a, b), a < b ? 1u : 0u});
      }
    std::sort(directed.begin(), directed.end());
    for (std::size_t k = 0; k < directed.size() && r.ok;) {
      std::size_t e = k;
      while (e < directed.size() && directed[e][0] == directed[k][0] && directed[e][1] == directed[k][1]) ++e;
      const std::string edge = "edge " + std::to_string(directed[k][0]) + " - " + std::to_string(directed[k][1]);
      if (e - k > 2) fail(edge + " is in " + std::to_string(e - k) + " triangles");
      else if (e - k == 2 && directed[k][2] == directed[k + 1][2]) fail(edge + " runs the same way in both its triangles");
      k = e;
    }
  }
  // Segments: the mesh vertices on each segment, in order along it, must be joined by mesh edges.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (const auto& tri : t2v)
    for (int i = 0; i < 3; ++i) edges.emplace_back(std::min(tri[i], tri[(i + 1) % 3]), std::max(tri[i], tri[(i + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  for (std::size_t s = 0; s < o.segments.size() && r.ok; ++s) {
    const Vec2 &a = o.segments[s][0], &b = o.segments[s][1];
    std::vector<std::pair<double, std::uint32_t>> on;
    for (std::uint32_t w : used) {
      const Vec2& p = v[w];
      // On the segment: exactly, or within the rounding of a point computed on it (p + u (q - p)).
      if (orient2d(a, b, p) != 0) {
        const Vec2 d = b - a;
        const double cross = d.x() * (p - a).y() - d.y() * (p - a).x();
        if (std::abs(cross) > o.on_segment_tolerance * d.squaredNorm()) continue;
      }
      if (p.x() < std::min(a.x(), b.x()) || p.x() > std::max(a.x(), b.x()) || p.y() < std::min(a.y(), b.y()) ||
          p.y() > std::max(a.y(), b.y()))
        continue;
      on.emplace_back((p - a).dot(b - a), w);
    }
    std::sort(on.begin(), on.end());
    if (on.size() < 2 || v[on.front().second] != a || v[on.back().second] != b) {
      fail("segment " + std::to_string(s) + ": its end points are not both mesh vertices");
      break;
    }
    for (std::size_t k = 0; k + 1 < on.size(); ++k) {
      const auto e = std::pair{std::min(on[k].second, on[k + 1].second), std::max(on[k].second, on[k + 1].second)};
      if (!std::binary_search(edges.begin(), edges.end(), e)) {
        fail("segment " + std::to_string(s) + " is not a union of mesh edges: vertices " + std::to_string(e.first) +
             " and " + std::to_string(e.second) + " on it are not joined");
        break;
      }
    }
  }
  if (!o.polyline.empty() && r.ok) check_polyline(v, edges, o, fail);
  if (!std::isnan(o.expected_area) &&
      std::abs(r.area - o.expected_area) > o.area_tolerance * std::max(1.0, std::abs(o.expected_area)) + 1e-15 * static_cast<double>(t2v.size()))
    fail("the triangles' area is " + std::to_string(r.area) + ", not " + std::to_string(o.expected_area));
  return r;
}

}  // namespace bitemesh
