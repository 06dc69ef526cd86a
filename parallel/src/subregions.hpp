// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Steps 3 and 4 of parallel/generate.hpp: the protection of the partitioned domain (its seams
// bitten first), each subregion's biting around its share of it, the resolution of conflicts
// across seams, and each subregion's triangulation. Private to parallel/.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bitemesh/core/biting/biter.hpp"
#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/algebra/ellipse.hpp"
#include "bitemesh/core/generate.hpp"
#include "bitemesh/core/pipeline.hpp"
#include "bitemesh/index/box_tree.hpp"
#include "bitemesh/parallel/partition.hpp"

namespace bitemesh::parallel {

// One subregion: its domain, which protection points it holds, and what it made.
struct Piece {
  Domain domain;
  std::vector<std::uint32_t> vertex_map, segment_map;
  std::vector<std::uint8_t> frozen;         // per segment of `domain`: 1 for a seam, which its neighbour shares
  std::vector<std::uint32_t> fixed_global;  // protection point (of the whole packing) of each fixed point
  Packing packing;
  std::vector<std::uint32_t> near_seam, drop;  // own points near a seam; those dropped by resolve_part()
  PackingMesh mesh;
  BiteStats stats;
  double seconds = 0, bite_seconds = 0;
  std::size_t vertices = 0, triangles = 0;  // of its mesh, kept when the merge frees it
  // Bitten by another process (the MPI driver): `packing` holds only its points near seams
  // (near_seam is 0, 1, ...), which is all that resolve_part() reads, and remote_own counts its
  // own points; that process drops the same points from its whole packing.
  bool remote = false;
  std::size_t remote_own = 0;

  std::size_t own_points() const { return remote ? remote_own : packing.size() - fixed_global.size(); }  // bitten here
};

// The box of the ellipse scale (x) m around x.
index::Box box_of(const Vec2& x, const Metric& m, double scale);

class Subregions {
 public:
  // Protects every vertex and segment of part.domain (the seams densely: no front will reach
  // them) and makes each subregion's domain and halo. \throws BudgetExceeded if the protection
  // alone is over the point budget.
  Subregions(const Partition& part, const ControlSpacing& spacing, const Options& options);

  // Bites subregion p into pieces[p].packing. Touches pieces[p] only, so tasks may run it
  // concurrently.
  void bite_piece(std::size_t p);
  // Makes the union of the packings a packing in subregion order (subregions.cpp): part p, once
  // it is bitten and parts 0..p-1 are resolved. Returns the number of points dropped from it.
  std::size_t resolve_part(std::size_t p);
  // resolve_part() for every part in order (all of them bitten).
  std::size_t resolve_conflicts();
  // Triangulates subregion p's packing into pieces[p].mesh (consumes the packing); touches
  // pieces[p] only.
  void mesh_piece(std::size_t p, const TriangulateOptions& options);
  // \throws BudgetExceeded if the subregions' own points (those of a prefix of them) exceed the
  // point budget less the protection.
  void check_total(std::size_t own_points) const;

  Packing guard;  // the protection of the partitioned domain
  std::vector<Piece> pieces;

 private:
  static void compact(Piece& pc);

  const Partition& part_;
  const ControlSpacing& spacing_;
  BiteOptions bite_;
  std::vector<std::uint32_t> point_of_vertex_;
  std::vector<std::vector<std::uint32_t>> halo_;
  std::size_t resolved_parts_ = 0;
  index::BoxTree kept_near_;             // the kept points near seams of the resolved parts
  std::vector<Ellipse> kept_ellipses_;  // their biting ellipses, by id in kept_near_
};

}  // namespace bitemesh::parallel
