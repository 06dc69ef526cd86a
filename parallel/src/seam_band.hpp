// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The stitch's band, one neighbouring pair of subregions at a time (stitch.hpp, step 5 of
// parallel/generate.hpp). Private to parallel/.
//
// Every pair (a, b) of subregions that share seams is stitched on its own: the triangles within
// two rings of its seams' interior points are flipped, smoothed and flipped again, and nothing
// else. The pairs are independent by construction, so they can run in any order, on any thread or
// on any process, and give the same mesh:
// - Each subregion labels its own triangles (label_side): a triangle within two rings of the
//   seam points of exactly one of its pairs, counted over the subregion's own triangles only,
//   gets that pair's label; one within reach of two pairs (at a junction, or in a subregion
//   thinner than the band) gets kManyPairs, and one outside every band kNoPair.
// - Pair p flips only edges between two triangles labelled p, and moves only vertices whose
//   every triangle, on every side, is labelled p: its seam points and its subregions' own
//   interior points. So no vertex that p reads (one of a p triangle) is moved by another pair,
//   and no triangle that p changes is read by another pair: the work of one pair never sees
//   another's.
// A side's labels depend on that subregion's triangles alone, which is what lets a process that
// holds one side compute them (the MPI driver's partitioned output).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "bitemesh/core/algebra/metric.hpp"
#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/pipeline.hpp"
#include "bitemesh/parallel/partition.hpp"

namespace bitemesh::parallel {

inline constexpr std::uint32_t kNoPair = 0xffffffffu;     // a triangle in no pair's band
inline constexpr std::uint32_t kManyPairs = 0xfffffffeu;  // in the bands of several pairs

inline std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(a < b ? a : b) << 32) | (a < b ? b : a);
}

struct SeamPair {
  std::uint32_t a = 0, b = 0;          // the two subregions, a < b
  std::vector<std::uint32_t> points;   // interior points of its seams' chains (protection ids)
  std::vector<std::uint64_t> edges;    // its seam edges (consecutive chain points), sorted keys
};

// The neighbouring pairs, ordered by (a, b), from the seams of the partitioned domain.
// \throws InternalError if a seam does not bound exactly two subregions.
std::vector<SeamPair> seam_pairs(const Partition& part, const Packing& guard);

// One subregion's side of the bands.
struct SideLabels {
  std::vector<std::uint32_t> triangle;  // label of each triangle given to label_side, in its order
  // For each vertex of the side's triangles that is in some band, or on one of its triangles that
  // is: the labels of its triangles on this side united (kManyPairs if they differ), by vertex id.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> star;
};

// Labels subregion `side`'s triangles (t2v in the ids of the whole mesh, before any seam is
// joined) for the pairs `pairs_here` (indices into `pairs`, each holding `side`). Its own vertices
// are ids own_begin..own_end-1; any other is a protection point.
SideLabels label_side(std::span<const std::array<std::uint32_t, 3>> t2v, const std::vector<SeamPair>& pairs,
                      std::span<const std::uint32_t> pairs_here, std::uint32_t own_begin, std::uint32_t own_end);

// One subregion's share of a pair's band, as the process that holds the subregion sees it before
// the seams are joined: its triangles labelled with the pair, and their vertices.
struct BandSide {
  std::vector<std::uint32_t> triangles;                 // ids in the whole mesh, increasing
  std::vector<std::array<std::uint32_t, 3>> t2v;        // vertex ids in the whole mesh
  std::vector<std::array<std::uint32_t, 3>> t2t;        // neighbours' ids; kNone on seams and the boundary
  std::vector<std::array<std::uint8_t, 3>> t2c;
  std::vector<std::uint32_t> vertices;                  // ids, increasing
  std::vector<Vec2> x;
  std::vector<Metric> metrics;
  std::vector<PointKind> kind;
  std::vector<std::int32_t> entity;   // in the partitioned domain's numbering
  std::vector<std::uint8_t> movable;  // its own interior point or the pair's seam point, every triangle on this side the pair's
};

// What one pair's stitch works on: its triangles (those labelled with it on both sides, in
// increasing id), their neighbours (kNone outside the set: such sides are never flipped), and
// their vertices.
struct PairBand {
  std::vector<std::uint32_t> triangles;                 // ids in the whole mesh, increasing
  std::vector<std::array<std::uint32_t, 3>> t2v;        // vertex ids in the whole mesh
  std::vector<std::array<std::uint32_t, 3>> t2t;        // indices into `triangles`, or kNone
  std::vector<std::array<std::uint8_t, 3>> t2c;
  std::vector<std::uint32_t> vertices;                  // ids, in order of first use by t2v
  std::vector<Vec2> x;
  std::vector<Metric> metrics;
  std::vector<PointKind> kind;
  std::vector<std::int32_t> entity;
  std::vector<std::uint8_t> movable;
};

// The pair's band from its two sides (a's triangles come first): neighbours within a side kept
// where both triangles are in the band, the seam edges joined across, and a vertex movable where
// every side that holds it says so.
PairBand join_sides(const BandSide& a, const BandSide& b, const SeamPair& pair);

struct PairReport {
  std::size_t flips = 0, moves = 0;
  bool converged = true;
};

// Flips the band from its seam edges outward (rho-Delaunay, Def 4.21), smooths its movable
// vertices, and flips again from the triangles with a moved vertex. Works on `band` in place.
PairReport stitch_pair(PairBand& band, const SeamPair& pair, const MetricField& spacing, const TriangulateOptions& options);

}  // namespace bitemesh::parallel
