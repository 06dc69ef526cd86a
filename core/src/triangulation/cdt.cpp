// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/triangulation/cdt.hpp"

#include <algorithm>
#include <deque>
#include <string>

#include "bitemesh/core/error.hpp"
#include "triangulation/triangulation_editor.hpp"

namespace bitemesh {

ConstrainedTriangulation constrained_delaunay(std::span<const Vec2> points,
                                              std::span<const std::array<std::uint32_t, 2>> segments,
                                              std::span<const Vec2> holes, bool remove_exterior) {
  ConstrainedTriangulation ct;
  ct.tri = delaunay(points);
  ct.t2c.assign(ct.tri.t2v.size(), {0, 0, 0});
  detail::Editor ed(ct);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const auto [a0, b0] = segments[s];
    if (a0 >= points.size() || b0 >= points.size())
      throw InvalidInput("refers to point " + std::to_string(std::max(a0, b0)) + " of " + std::to_string(points.size()),
                         {{}, 0, "segment " + std::to_string(s)});
    const std::uint32_t a = ct.tri.merged_into[a0], b = ct.tri.merged_into[b0];
    if (a == b) throw InvalidInput("has zero length", {{}, 0, "segment " + std::to_string(s)});
    ed.recover(a, b);
  }
  ed.restore_delaunay();
  if (remove_exterior) ed.remove_exterior(holes);
  return ct;
}

}  // namespace bitemesh
