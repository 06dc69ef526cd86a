// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The local feature size of a PSLG (Section 3.1, after Ruppert): lfs(x) is the radius of the
/// smallest disc centred at x that meets two non-incident features. Features are the vertices and
/// the segments; a vertex and a segment are incident when the vertex is an endpoint, two segments
/// when they share an endpoint, and two distinct vertices never. lfs is 1-Lipschitz.
///
/// Curves (issue 10): when the domain gives Domain::segment_curves (resample_curves does), the
/// chords of one curve are one feature where the curve turns little between them. Two segments of
/// a curve are incident when the curve turns by less than `curve_turn` from one to the other (the
/// sum of the absolute turns at the vertices between them, the shorter way round a closed curve);
/// a corner at a curve's end is incident to its segments within that turn; and the segments of
/// two curves that end at the same corner are incident when each is within that turn of it (the
/// pieces near the corner are one nearly straight feature each, through the corner, as two segments
/// sharing an endpoint are in Ruppert's lfs), unless the corner is sharp (the curves leave it less
/// than 60 degrees apart, a trailing edge): there the two sides stay separate features, so the lfs
/// shrinks to the distance between them, as Ruppert's lfs of a fine polyline did. Given the numerical
/// metric (corner_metric), a corner is judged in it as well, and the smaller turn counts: a corner
/// the metric opens (a trailing edge of 16 degrees under a 1:17 layer along it is 134 degrees in
/// the metric) joins its sides as any other corner does, while one that the metric makes sharp
/// keeps its sides as joined as the plane does. A vertex inside a
/// curve (two segments of the same curve meet there and turn by less than curve_turn) is no
/// feature. So the lfs of a curve is set by its curvature and by the distance to other curves and
/// corners, not by the length of its chords, which otherwise would feed back into the resampling.
/// The default turn, 120 degrees, gives a circle of radius R the lfs R on it, as its medial axis
/// does: the smallest disc at x that meets two pieces 120 degrees apart reaches 60 degrees either
/// way, a chord of R (60 degrees would give 0.52 R). Two pieces of a curve can come close only
/// after it has turned by about 180 degrees between them, so 120 keeps every real narrowing. Any incidence relation leaves lfs 1-Lipschitz (a minimum of
/// 1-Lipschitz distances).
///
/// Evaluated pointwise and exactly up to rounding of the distances, through an R-tree of the
/// features' boxes: the k nearest boxes are examined, doubling k until the answer is certified (no
/// unexamined feature can be nearer than the answer).

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/index/box_tree.hpp"

namespace bitemesh {

class LocalFeatureSize {
 public:
  /// \pre domain passed validate_domain (at least two non-incident features exist then).
  /// corner_metric, if given, is the numerical metric; it is evaluated at the corners only.
  using CornerMetric = std::function<Metric(const Vec2&)>;
  explicit LocalFeatureSize(const Domain& domain, double curve_turn = kDefaultCurveTurn,
                            const CornerMetric& corner_metric = {});

  static constexpr double kDefaultCurveTurn = 2.0943951023931957;  ///< 120 degrees

  /// lfs(p). Positive everywhere for a valid PSLG: two non-incident features never touch.
  double at(const Vec2& p) const { return at(p, std::numeric_limits<double>::infinity()); }

  /// min(lfs(p), cap), which stops the search at cap: a caller that needs no size above some
  /// radius (the numerical metric's largest, hmax) saves the far features' examination.
  double at(const Vec2& p, double cap) const;

  /// The definition itself, by brute force over all pairs of features (quadratic in their number):
  /// the reference that tests hold at() to.
  double at_brute_force(const Vec2& p) const;

 private:
  double distance(std::uint32_t feature, const Vec2& p) const;
  double box_distance(std::uint32_t feature, const Vec2& p) const;
  bool incident(std::uint32_t f, std::uint32_t g) const;

  double turn_between(std::uint32_t s, std::uint32_t t) const;  // same curve
  struct End {
    std::uint32_t vertex;
    double turn;  // from that end of the segment's curve to the segment
    Vec2 dir;     // the curve's unit direction at that end, pointing into the curve
    Vec2 dir_m;   // the same in the numerical metric at that end (dir without one)
  };
  std::array<End, 2> ends(std::uint32_t s) const;  // a segment on no curve: its endpoints, turn 0

  struct Curve {
    std::uint32_t first = 0, last = 0;  // end vertices (equal for a closed curve)
    bool closed = false;
    double last_tau = 0.0;  // tau of the last segment
    Vec2 first_dir{1.0, 0.0}, last_dir{1.0, 0.0};  // unit directions into the curve at its ends
    Vec2 first_dir_m{1.0, 0.0}, last_dir_m{1.0, 0.0};  // the same in the numerical metric there
    double total = 0.0;     // closed: the whole turn round it
  };
  std::vector<Vec2> vertices_;
  std::vector<std::array<std::uint32_t, 2>> segments_;
  std::vector<std::uint32_t> segment_curve_;  // index into curves_, or Domain::kNoCurve
  std::vector<double> tau_;                   // turn from the curve's first segment to this one
  std::vector<Curve> curves_;
  double curve_turn_;
  double fallback_ = 1.0;  // when every pair of features is incident: the bounding box's diagonal
  std::vector<std::uint32_t> features_;  // vertex v is v, segment s is nv + s; the tree holds indices
  index::BoxTree tree_;
};

}  // namespace bitemesh
