// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/fields/transfer.hpp"

#include <cmath>
#include <string>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/mesh_locator.hpp"

namespace bitemesh {

std::vector<double> transfer_p1(const Mesh& from, std::span<const double> values, std::size_t width,
                                std::span<const Vec2> points) {
  if (from.t2v.empty()) throw InvalidInput("the mesh the values live on has no triangles", {from.source, 0, ""});
  if (width == 0) throw InvalidInput("a transfer needs at least one value per vertex", {from.source, 0, ""});
  if (values.size() != from.vertices.size() * width)
    throw InvalidInput("has " + std::to_string(values.size()) + " values for " + std::to_string(from.vertices.size()) +
                           " vertices of " + std::to_string(width) + " each",
                       {from.source, 0, ""});
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw InvalidInput("a value to transfer is not finite", {from.source, 0, "vertex " + std::to_string(i / width + 1)});
  // A mesh given to transfer from is a mesh, not a soup: its triangles do not overlap, so the walk
  // of locate_near() finds what locate() would.
  const MeshLocator locator(from, /*conforming=*/true);
  std::vector<double> out(points.size() * width);
  std::uint32_t hint = MeshLocator::kNoHint;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MeshLocator::Location loc = locator.locate_near(from, points[i], hint);
    const auto& tri = from.t2v[loc.triangle];
    for (std::size_t c = 0; c < width; ++c) {
      double v = 0.0;
      for (int k = 0; k < 3; ++k) v += loc.weights[k] * values[tri[k] * width + c];
      out[i * width + c] = v;
    }
  }
  return out;
}

}  // namespace bitemesh
