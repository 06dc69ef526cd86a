#pragma once
/// \file
/// The local feature size of a PSLG (Section 3.1, after Ruppert): lfs(x) is the radius of the
/// smallest disc centred at x that meets two non-incident features. Features are the vertices and
/// the segments; a vertex and a segment are incident when the vertex is an endpoint, two segments
/// when they share an endpoint, and two distinct vertices never. lfs is 1-Lipschitz.
///
/// Evaluated pointwise and exactly up to rounding of the distances, through an R-tree of the
/// features' boxes: the k nearest boxes are examined, doubling k until the answer is certified (no
/// unexamined feature can be nearer than the answer).

#include <cstdint>
#include <vector>

#include "bitemesh/core/domain.hpp"
#include "bitemesh/index/box_tree.hpp"

namespace bitemesh {

class LocalFeatureSize {
 public:
  /// \pre domain passed validate_domain (at least two non-incident features exist then).
  explicit LocalFeatureSize(const Domain& domain);

  /// lfs(p). Positive everywhere for a valid PSLG: two non-incident features never touch.
  double at(const Vec2& p) const;

 private:
  double distance(std::uint32_t feature, const Vec2& p) const;
  double box_distance(std::uint32_t feature, const Vec2& p) const;
  bool incident(std::uint32_t f, std::uint32_t g) const;

  std::vector<Vec2> vertices_;
  std::vector<std::array<std::uint32_t, 2>> segments_;
  index::BoxTree tree_;  // features: vertex v is id v, segment s is id nv + s
};

}  // namespace bitemesh
