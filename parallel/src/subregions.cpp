// SPDX-License-Identifier: BSD-3-Clause
// Steps 3 and 4 of parallel/generate.hpp (subregions.hpp).
#include "subregions.hpp"

#include <algorithm>
#include <string>

#include "bitemesh/core/error.hpp"

namespace bitemesh::parallel {
namespace {

constexpr std::uint32_t kNone = Triangulation::kNone;

}  // namespace

index::Box box_of(const Vec2& x, const Metric& m, double scale) {
  const Vec2 h = ellipse_half_extents(m, scale);
  return {{x.x() - h.x(), x.y() - h.y()}, {x.x() + h.x(), x.y() + h.y()}};
}

Subregions::Subregions(const Partition& part, const ControlSpacing& spacing, const Options& options)
    : part_(part), spacing_(spacing) {
  bite_ = options.bite;
  bite_.max_points = point_budget(options.spacing, options.bite);
  bite_.progress = nullptr;
  guard = protect_boundary(part.domain, spacing, bite_, part.seam);  // no front will reach a seam: cover it up to its ends
  point_of_vertex_.assign(part.domain.vertices.size(), kNone);
  for (std::uint32_t i = 0; i < guard.size(); ++i)
    if (guard.kind[i] == PointKind::kVertex) point_of_vertex_[static_cast<std::size_t>(guard.entity[i])] = i;
  pieces.resize(part.parts.size());
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    Piece& pc = pieces[p];
    pc.domain = part_domain(part, p, pc.vertex_map, pc.segment_map);
    for (const std::uint32_t s : pc.segment_map) pc.frozen.push_back(part.seam[s]);
  }
  // Each subregion also bites around the protection points of its neighbours whose ellipses
  // reach its bounding box (its halo): across a seam's junction, or across a thin hole such as
  // an airfoil's trailing edge, the sequential biter would have seen them too.
  std::vector<index::Box> boxes(guard.size());
  for (std::uint32_t i = 0; i < guard.size(); ++i) boxes[i] = box_of(guard.points[i], guard.metrics[i], guard.scale[i]);
  const index::BoxTree tree(boxes);
  // Only points whose ellipse box meets one of the subregion's segments: the biter takes an
  // ellipse that is far from every segment to be inside the domain.
  halo_.resize(pieces.size());
  std::vector<std::uint32_t> hits;
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    const Domain& d = pieces[p].domain;
    for (const auto& sg : d.segments) {
      const Vec2 &a = d.vertices[sg[0]], &b = d.vertices[sg[1]];
      hits.clear();
      tree.query_box(index::Box::spanning(a.x(), a.y(), b.x(), b.y()), hits);
      halo_[p].insert(halo_[p].end(), hits.begin(), hits.end());
    }
    std::sort(halo_[p].begin(), halo_[p].end());
    halo_[p].erase(std::unique(halo_[p].begin(), halo_[p].end()), halo_[p].end());
  }
  // The budget: what protection left, for each subregion; their sum is checked after biting.
  if (guard.size() >= bite_.max_points)
    throw BudgetExceeded("the boundary and seams alone need " + std::to_string(guard.size()) + " points, over the limit of " +
                             std::to_string(bite_.max_points),
                         {part.domain.source, 0, ""});
  bite_.max_points -= guard.size();
}

void Subregions::bite_piece(std::size_t p) {
  Piece& pc = pieces[p];
  std::vector<FixedPoint> fixed;
  pc.fixed_global.clear();
  for (std::uint32_t v = 0; v < pc.vertex_map.size(); ++v) {
    const std::uint32_t g = point_of_vertex_[pc.vertex_map[v]];
    if (g == kNone) continue;  // a loose vertex outside the domain (none reach a part)
    fixed.push_back({guard.points[g], guard.metrics[g], guard.scale[g], -1, static_cast<std::int32_t>(v)});
    pc.fixed_global.push_back(g);
  }
  for (std::uint32_t j = 0; j < pc.segment_map.size(); ++j) {
    const std::uint32_t s = pc.segment_map[j];
    for (std::uint32_t c = guard.chain_offsets[s] + 1; c + 1 < guard.chain_offsets[s + 1]; ++c) {
      const std::uint32_t g = guard.chain_points[c];
      fixed.push_back({guard.points[g], guard.metrics[g], guard.scale[g], static_cast<std::int32_t>(j), -1});
      pc.fixed_global.push_back(g);
    }
  }
  // The halo: protection points near it that are not its own (sorted, so the order is fixed).
  std::vector<std::uint32_t> own(pc.fixed_global);
  std::sort(own.begin(), own.end());
  for (const std::uint32_t g : halo_[p]) {
    if (std::binary_search(own.begin(), own.end(), g)) continue;
    fixed.push_back({guard.points[g], guard.metrics[g], guard.scale[g], -1, -1});
    pc.fixed_global.push_back(g);
  }
  pc.packing = bite(pc.domain, spacing_, bite_, {.fixed = fixed, .boundary_given = true, .frozen_segments = pc.frozen});
  pc.stats = pc.packing.stats;
  // Its own points whose ellipse box meets one of its seams: the only ones that can conflict
  // with a neighbour's.
  std::vector<index::Box> seam_boxes;
  for (std::uint32_t j = 0; j < pc.segment_map.size(); ++j) {
    if (!part_.seam[pc.segment_map[j]]) continue;
    const Vec2 &a = pc.domain.vertices[pc.domain.segments[j][0]], &b = pc.domain.vertices[pc.domain.segments[j][1]];
    seam_boxes.push_back(index::Box::spanning(a.x(), a.y(), b.x(), b.y()));
  }
  pc.near_seam.clear();
  if (seam_boxes.empty()) return;
  const index::BoxTree seams(seam_boxes);
  std::vector<std::uint32_t> hits;
  for (auto i = static_cast<std::uint32_t>(pc.fixed_global.size()); i < pc.packing.size(); ++i) {
    hits.clear();
    seams.query_box(box_of(pc.packing.points[i], pc.packing.metrics[i], pc.packing.scale[i]), hits);
    if (!hits.empty()) pc.near_seam.push_back(i);
  }
}

// The union of the subregions' packings must be a packing in the order protection, part 0,
// part 1, ...: a point of part B inside the ellipse of a point of an earlier part A (possible
// where a seam's protection leaves a gap, so that both fronts reach it) is dropped, B's biting
// having placed it without knowing A's. Only points near seams can conflict. resolve_part(p)
// takes part p, once it is bitten and parts 0..p-1 are resolved: its points near seams are
// looked up among the kept ones of the earlier parts (copies: an earlier part's packing may be
// in its meshing task by then), dropped or kept, and its packing compacted. Depends on the
// packings alone, so it is deterministic. Returns the number of points dropped from part p.
std::size_t Subregions::resolve_part(std::size_t p) {
  if (p != resolved_parts_) throw InternalError("subregions resolved out of order");
  ++resolved_parts_;
  Piece& pc = pieces[p];
  Packing& pk = pc.packing;
  pc.drop.clear();
  std::vector<std::uint32_t> hits;
  for (const std::uint32_t j : pc.near_seam) {
    const Vec2& x = pk.points[j];
    hits.clear();
    kept_near_.query_point(x.x(), x.y(), hits);
    const bool conflict = std::any_of(hits.begin(), hits.end(),
                                      [&](std::uint32_t m) { return ellipse_level(kept_ellipses_[m], x) < 1.0 - 1e-10; });
    if (conflict) pc.drop.push_back(j);
  }
  // Part p's kept points near seams, for the later parts (within p they are a packing).
  std::size_t d = 0;
  for (const std::uint32_t j : pc.near_seam) {
    if (d < pc.drop.size() && pc.drop[d] == j) {
      ++d;
      continue;
    }
    const auto id = static_cast<std::uint32_t>(kept_ellipses_.size());
    kept_ellipses_.push_back(pk.ellipse(j));
    kept_near_.insert(id, box_of(pk.points[j], pk.metrics[j], pk.scale[j]));
  }
  if (!pc.remote && !pc.drop.empty()) compact(pc);  // a remote part's process compacts its own
  if (pc.remote) pc.remote_own -= pc.drop.size();
  return pc.drop.size();
}

std::size_t Subregions::resolve_conflicts() {
  std::size_t count = 0;
  for (std::size_t p = resolved_parts_; p < pieces.size(); ++p) count += resolve_part(p);
  return count;
}

// Removes pc.drop (own points, after the fixed ones) from pc's packing.
void Subregions::compact(Piece& pc) {
  Packing& pk = pc.packing;
  // Old index -> new. The segment chains hold indices too: a dropped point on a segment leaves its
  // chain, and every later index moves down (the pipeline fuzzer found a mesh that lost part of a
  // boundary segment when the chains kept the old indices).
  std::vector<std::uint32_t> renumber(pk.size());
  std::size_t w = 0, d = 0;
  for (std::size_t i = 0; i < pk.size(); ++i) {
    if (d < pc.drop.size() && pc.drop[d] == i) {
      ++d;
      renumber[i] = Packing::kRemoved;
      continue;
    }
    renumber[i] = static_cast<std::uint32_t>(w++);
  }
  pk.remove_points(renumber);
}

void Subregions::mesh_piece(std::size_t p, const TriangulateOptions& options) {
  Piece& pc = pieces[p];
  // The rho-Delaunay census is the stitched mesh's, taken once after the stitch (stitch.hpp).
  TriangulateOptions uncounted = options;
  uncounted.flips.count_edges = false;
  pc.mesh = triangulate(pc.domain, std::move(pc.packing), spacing_, uncounted, {.frozen_segments = pc.frozen});
}

void Subregions::check_total(std::size_t own_points) const {
  if (own_points > bite_.max_points)  // the limit less the protection points
    throw BudgetExceeded("biting needs more than " + std::to_string(bite_.max_points + guard.size()) +
                             " points (raise the point limit, or coarsen the metric)",
                         {part_.domain.source, 0, ""});
}

}  // namespace bitemesh::parallel
