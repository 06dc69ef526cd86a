// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/fields/mesh_locator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "bitemesh/core/triangulation/triangulation.hpp"

namespace bitemesh {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Barycentric weights of p in triangle abc (any orientation); false for a degenerate triangle.
bool barycentric(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& p, double (&w)[3]) {
  const double area = cross(b - a, c - a);
  if (area == 0.0) return false;
  w[0] = cross(b - p, c - p) / area;
  w[1] = cross(c - p, a - p) / area;
  w[2] = 1.0 - w[0] - w[1];
  return true;
}

// Closest point to p on segment ab, as the parameter t in [0, 1].
double closest_on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  return l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
}

}  // namespace

MeshLocator::MeshLocator(const Mesh& mesh, bool conforming) : conforming_(conforming) {
  std::vector<index::Box> boxes(mesh.t2v.size());
  for (std::size_t t = 0; t < mesh.t2v.size(); ++t) {
    index::Box& b = boxes[t];
    b.lo[0] = b.lo[1] = std::numeric_limits<double>::infinity();
    b.hi[0] = b.hi[1] = -std::numeric_limits<double>::infinity();
    for (std::uint32_t v : mesh.t2v[t])
      for (int k = 0; k < 2; ++k) {
        b.lo[k] = std::min(b.lo[k], mesh.vertices[v][k]);
        b.hi[k] = std::max(b.hi[k], mesh.vertices[v][k]);
      }
  }
  tree_ = index::BoxTree(boxes);
  if (!conforming) return;
  // Neighbours across each edge (opposite vertex i), for locate_near()'s walk (kNone is kNoHint).
  static_assert(Triangulation::kNone == kNoHint);
  t2t_ = triangle_neighbours(mesh.vertices.size(), mesh.t2v);
}

MeshLocator::Location MeshLocator::locate(const Mesh& mesh, const Vec2& p) const {
  // Candidates go to a stack buffer; a larger heap one only when more than 64 boxes cover p.
  std::array<std::uint32_t, 64> stack;
  std::vector<std::uint32_t> heap;
  std::span<std::uint32_t> candidates(stack);
  const std::size_t n = tree_.query_point(p.x(), p.y(), candidates);
  if (n > stack.size()) {
    heap.resize(n);
    candidates = heap;
    tree_.query_point(p.x(), p.y(), candidates);
  }
  candidates = candidates.first(n);
  std::sort(candidates.begin(), candidates.end());
  Location best;
  double best_min = -std::numeric_limits<double>::infinity();
  for (std::uint32_t t : candidates) {
    const auto& tri = mesh.t2v[t];
    double w[3];
    if (!barycentric(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]], p, w)) continue;
    const double m = std::min({w[0], w[1], w[2]});
    if (m > best_min) {
      best_min = m;
      best.triangle = t;
      std::copy(w, w + 3, best.weights);
    }
  }
  if (best_min >= -1e-12) {
    for (double& w : best.weights) w = std::max(w, 0.0);
    const double s = best.weights[0] + best.weights[1] + best.weights[2];
    for (double& w : best.weights) w /= s;
    return best;
  }
  // Outside: project onto the nearest edge of the nearest triangles.
  std::array<std::uint32_t, 8> near;
  const std::size_t k = std::min(tree_.query_nearest(p.x(), p.y(), near), near.size());
  // Insertion sort of at most 8 ids (std::sort here trips a false -Warray-bounds in GCC 12's
  // sanitizer builds, which look at its 16-element threshold).
  for (std::size_t i = 1; i < k; ++i)
    for (std::size_t j = i; j > 0 && near[j - 1] > near[j]; --j) std::swap(near[j - 1], near[j]);
  candidates = std::span<std::uint32_t>(near).first(k);
  double best_d = std::numeric_limits<double>::infinity();
  best.inside = false;
  for (std::uint32_t t : candidates) {
    const auto& tri = mesh.t2v[t];
    for (int e = 0; e < 3; ++e) {
      const Vec2 &a = mesh.vertices[tri[e]], &b = mesh.vertices[tri[(e + 1) % 3]];
      const double s = closest_on_segment(a, b, p);
      const double d = (a + s * (b - a) - p).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best.triangle = t;
        best.weights[e] = 1.0 - s;
        best.weights[(e + 1) % 3] = s;
        best.weights[(e + 2) % 3] = 0.0;
      }
    }
  }
  return best;
}

MeshLocator::Location MeshLocator::locate_near(const Mesh& mesh, const Vec2& p, std::uint32_t& hint) const {
  // locate() keeps the candidate with the largest smallest weight. Where a triangle holds p with
  // every weight above 1e-9, every other triangle of a conforming mesh has p outside or on its
  // boundary (a smallest weight of 0 up to rounding, far below 1e-9): locate() would choose it,
  // with the weights computed and normalised as below. So p walks from the hint's triangle
  // across the edge of its most negative weight, a few steps at most, and asks the tree only if
  // that does not end well inside a triangle.
  constexpr double kInside = 1e-9;
  constexpr int kSteps = 8;
  std::uint32_t t = conforming_ && hint < mesh.t2v.size() ? hint : kNoHint;
  for (int step = 0; step < kSteps && t != kNoHint; ++step) {
    const auto& tri = mesh.t2v[t];
    double w[3];
    if (!barycentric(mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]], p, w)) break;
    const std::size_t low = w[0] <= w[1] ? (w[0] <= w[2] ? 0 : 2) : (w[1] <= w[2] ? 1 : 2);
    if (w[low] > kInside) {
      Location loc;
      loc.triangle = t;
      const double s = w[0] + w[1] + w[2];
      for (int k = 0; k < 3; ++k) loc.weights[k] = w[k] / s;
      hint = t;
      return loc;
    }
    t = t2t_[t][low];
  }
  const Location loc = locate(mesh, p);
  hint = loc.triangle;
  return loc;
}

}  // namespace bitemesh
