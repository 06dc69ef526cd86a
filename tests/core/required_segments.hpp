// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Required segments (Domain::required_segments, mmg2d's RequiredEdges) in the sequential and
// parallel tests: a domain that has them, and the check that a mesh kept them whole.
#include <gtest/gtest.h>

#include <cmath>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/mesh.hpp"

namespace bitemesh::test {

// The unit square with three required segments (Domain::required_segments, as mmg2d's
// RequiredEdges): the left half of the bottom side, whose right half is not required (the same
// line, so merging would join them), the top side, and an open segment inside, 25 to 30 unit edges
// long at a size of 0.02. Their ends are required vertices. (The open segment is beyond
// domain_area(): the tests measure the area of the triangles against 1 instead.)
inline Domain required_segments_domain() {
  Domain d;
  d.source = "required segments";
  d.vertices = {{0, 0}, {0.5, 0}, {1, 0}, {1, 1}, {0, 1}, {0.2, 0.45}, {0.8, 0.55}};
  d.segments = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}, {5, 6}};
  d.vertex_markers.assign(d.vertices.size(), 0);
  d.segment_markers = {1, 1, 2, 3, 4, 5};
  d.required_segments = {1, 0, 0, 1, 0, 1};
  d.required_vertices = {0, 1, 3, 4, 5, 6};
  return d;
}

// Checks that every required segment of `d` is one edge of `m`, listed in m.required_edges, with
// no vertex of m inside it, and that nothing else is listed.
inline void expect_required_segments_whole(const Domain& d, const Mesh& m) {
  std::size_t required = 0;
  for (std::size_t s = 0; s < d.segments.size(); ++s) {
    if (!d.segment_required(s)) continue;
    ++required;
    const Vec2 &a = d.vertices[d.segments[s][0]], &b = d.vertices[d.segments[s][1]];
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const Vec2& p = m.vertices[v];
      if (p == a || p == b) continue;
      const double t = (p - a).dot(b - a) / (b - a).squaredNorm();
      const double off = std::abs((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / (b - a).norm();
      EXPECT_FALSE(t > 0.0 && t < 1.0 && off < 1e-9) << "vertex " << v << " at " << p.transpose() << " splits segment " << s;
    }
    bool listed = false, in_triangles = false;
    for (const std::uint32_t e : m.required_edges) {
      const Vec2 &p = m.vertices[m.e2v[e][0]], &q = m.vertices[m.e2v[e][1]];
      listed = listed || (p == a && q == b) || (p == b && q == a);
    }
    for (const auto& t : m.t2v)
      for (int i = 0; i < 3; ++i) {
        const Vec2 &p = m.vertices[t[i]], &q = m.vertices[t[(i + 1) % 3]];
        in_triangles = in_triangles || (p == a && q == b) || (p == b && q == a);
      }
    EXPECT_TRUE(listed) << "segment " << s << " is not in the mesh's required edges";
    EXPECT_TRUE(in_triangles) << "segment " << s << " is no edge of the triangles";
  }
  EXPECT_EQ(m.required_edges.size(), required);
}

// The triangles' area, against the unit square's.
inline double triangles_area(const Mesh& m) {
  double a = 0.0;
  for (const auto& t : m.t2v) {
    const Vec2 &p = m.vertices[t[0]], &q = m.vertices[t[1]], &r = m.vertices[t[2]];
    a += 0.5 * ((q - p).x() * (r - p).y() - (q - p).y() * (r - p).x());
  }
  return a;
}

}  // namespace bitemesh::test
