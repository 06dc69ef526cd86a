// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Which triangle of a mesh holds a point, and its barycentric weights there: what a background
/// field interpolates with (background_field.hpp) and what a solution transfer does (transfer.hpp).
/// Triangles are found through an R-tree of their bounding boxes (index/BoxTree); on a conforming
/// mesh a run of nearby points walks from the last one's triangle instead. A point outside the
/// mesh snaps to the nearest point of the nearest triangle, so every point gets a location.

#include <array>
#include <cstdint>
#include <vector>

#include "bitemesh/core/mesh.hpp"
#include "bitemesh/index/box_tree.hpp"

namespace bitemesh {

class MeshLocator {
 public:
  /// The triangle used for p and the barycentric weights of the point interpolated: p itself, or
  /// its projection onto the nearest triangle.
  struct Location {
    std::uint32_t triangle = 0;
    double weights[3] = {1.0, 0.0, 0.0};
    bool inside = true;  ///< false if p was outside every triangle and was snapped
  };

  static constexpr std::uint32_t kNoHint = 0xffffffffu;  ///< the same value as MetricField::kNoHint

  MeshLocator() = default;
  /// It depends on the geometry alone: a caller can build it while it computes values at the
  /// vertices (the control spacing does, during its Def 4.19 smoothing).
  /// \param conforming  the triangles do not overlap (a mesh from a mesher; the control spacing's
  ///                    quadtree triangulation): lets locate_near() walk.
  MeshLocator(const Mesh& mesh, bool conforming);

  /// Inside: the triangle with the largest smallest weight (ties: the lowest index), so that points
  /// on shared edges choose deterministically. `mesh` is the one the locator was built from.
  Location locate(const Mesh& mesh, const Vec2& p) const;
  /// The same location as locate(), found on a conforming mesh by walking from `hint`'s triangle
  /// (kNoHint: none) to one that holds p well inside (every weight above 1e-9): no other triangle
  /// can then hold it, so locate() would choose it too. `hint` becomes the triangle found.
  Location locate_near(const Mesh& mesh, const Vec2& p, std::uint32_t& hint) const;

  std::size_t size() const { return tree_.size(); }  ///< triangles indexed
  bool conforming() const { return conforming_; }

 private:
  index::BoxTree tree_;
  std::vector<std::array<std::uint32_t, 3>> t2t_;  // conforming only: the neighbour opposite vertex i (or kNoHint)
  bool conforming_ = false;
};

}  // namespace bitemesh
