// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The triangles around every vertex of a triangulation, in one flat array (compressed rows): what
// the repairs after triangulation (gap filling, short-edge collapse) look up around an edge.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace bitemesh::detail {

class VertexStars {
 public:
  // The stars of vertices 0 .. n-1 in t2v; vertices >= n are left out.
  VertexStars(std::size_t n, std::span<const std::array<std::uint32_t, 3>> t2v) : offset_(n + 1, 0) {
    for (const auto& t : t2v)
      for (const std::uint32_t v : t)
        if (v < n) ++offset_[v + 1];
    for (std::size_t v = 0; v < n; ++v) offset_[v + 1] += offset_[v];
    triangles_.resize(offset_[n]);
    std::vector<std::uint32_t> fill(offset_.begin(), offset_.end() - 1);
    for (std::uint32_t t = 0; t < t2v.size(); ++t)
      for (const std::uint32_t v : t2v[t])
        if (v < n) triangles_[fill[v]++] = t;
  }

  // The triangles that have vertex v, in increasing order.
  std::span<const std::uint32_t> of(std::uint32_t v) const {
    return {triangles_.data() + offset_[v], triangles_.data() + offset_[v + 1]};
  }

 private:
  std::vector<std::uint32_t> offset_, triangles_;
};

}  // namespace bitemesh::detail
