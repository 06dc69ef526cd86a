// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// An R-tree of axis-aligned boxes that stores integer ids, not copies: the boxes live in one flat
/// array owned by the tree, and Boost.Geometry reaches them through an indexable getter.
///
/// index/ is a leaf of the dependency graph: it knows boxes and ids, nothing of metrics or meshes,
/// so core/ (the background-mesh field), the biter and parallel/ can all use it.
///
/// Parameters: Boost's linear split with at most 16 entries per node, bulk-loaded by packing when
/// built from an array. Chosen by bench_biting's BM_RTreeReplay, which replays the biter's pattern
/// (query the new ellipse's box, then insert it; 1.9e5 points, median of 3):
///   linear<16> 0.76 us/point, linear<8> 0.76, quadratic<16> 1.77, quadratic<8> 1.35,
///   rstar<8> 3.95, rstar<16> 6.08, rstar<32> 11.0.
/// R*'s overlap-minimising insertion costs more than its better nodes save. With linear<16> the
/// whole biter ran 2.3x faster (BM_BiteConstantAniso/1e5: 148k -> 315k points/s). The price is on
/// large static trees: BM_BoxTreeCoverage/524288 went from 1.07 to 1.60 us (262144: 0.94 -> 1.13);
/// background point location (BM_BackgroundFieldAt/256) stayed at 0.85 us.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace bitemesh::index {

/// An axis-aligned box [lo, hi]; a point is a box with lo == hi.
struct Box {
  double lo[2] = {0.0, 0.0};
  double hi[2] = {0.0, 0.0};
  static Box around(double x, double y) { return {{x, y}, {x, y}}; }
  /// The smallest box holding (ax, ay) and (bx, by): a segment's.
  static Box spanning(double ax, double ay, double bx, double by) {
    return {{bx < ax ? bx : ax, by < ay ? by : ay}, {ax < bx ? bx : ax, ay < by ? by : ay}};  // std::min, std::max
  }
};

/// A dynamic R-tree of boxes keyed by 32-bit ids. Not thread-safe for modification; concurrent
/// const queries are safe.
class BoxTree {
 public:
  BoxTree();
  /// Bulk-loads boxes[i] under id i (packing algorithm: better trees than one-by-one insertion).
  explicit BoxTree(std::span<const Box> boxes);
  ~BoxTree();
  BoxTree(BoxTree&&) noexcept;
  BoxTree& operator=(BoxTree&&) noexcept;

  /// Adds `box` under `id` (ids need not be dense; the box array grows to id + 1).
  void insert(std::uint32_t id, const Box& box);
  /// Removes id; returns false if it was not there.
  bool remove(std::uint32_t id);
  std::size_t size() const;

  /// Appends to `out` the ids of the boxes that contain (x, y) (closed boxes).
  void query_point(double x, double y, std::vector<std::uint32_t>& out) const;
  /// Appends to `out` the ids of the boxes that intersect `box`.
  void query_box(const Box& box, std::vector<std::uint32_t>& out) const;
  /// Appends to `out` the ids of the k boxes nearest to (x, y) (distance 0 for boxes containing it).
  void query_nearest(double x, double y, unsigned k, std::vector<std::uint32_t>& out) const;

  /// Allocation-free forms for hot paths: store at most out.size() ids and return how many matched
  /// (when that is more than out.size(), call again with a buffer that large).
  std::size_t query_point(double x, double y, std::span<std::uint32_t> out) const;
  std::size_t query_nearest(double x, double y, std::span<std::uint32_t> out) const;  ///< k = out.size()

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bitemesh::index
