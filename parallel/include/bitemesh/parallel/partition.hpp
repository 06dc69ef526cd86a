// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Decomposition of a domain into metric-coherent subregions (issue 7), for concurrent biting.
///
/// The domain is cut recursively by straight lines into K leaves of about equal estimated vertex
/// count (the integral of sqrt(det M) of the control spacing over each leaf). Each cut runs along a
/// principal direction of the mean metric of the region it cuts (for a boundary layer: along the
/// wall or across it), at the weighted quantile that balances the two sides, nudged so that it
/// stays `vertex_clearance` metric units away from every vertex of the region and crosses every
/// segment at `min_crossing_angle` or more. Of the two directions, the one with the smaller cost
/// wins: the metric length of the seam (its point count) times (1 + the incoherence of the two
/// sides), where the coherence of a region is the length of the weighted mean of the doubled angle
/// of its metrics' major axes, weighted by their anisotropy (1: every ellipse points the same way,
/// or the metric is isotropic; 0: directions spread evenly).
///
/// The pieces of each cut inside the domain become seam segments of the partition's domain: the
/// input with its segments split where the cuts cross them. A leaf is the region between its
/// segments (input pieces and seams); part_domain() makes it a Domain of its own.
///
/// K depends on the problem size alone (estimated vertices / points_per_part), never on the
/// thread count, so the partition, and hence the mesh, is the same for any number of threads.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bitemesh/core/fields/control_spacing.hpp"
#include "bitemesh/core/domain/domain.hpp"

namespace bitemesh::parallel {

struct PartitionOptions {
  /// K = ceil(estimated vertices / points_per_part). The default keeps the seams' share of the
  /// points near 1 % at 10^6 triangles and gives the scheduler several parts per core.
  double points_per_part = 20000;
  int parts = 0;                  ///< > 0: exactly this K (the command line's --parts)
  /// Metric distance from a cut to a corner it passes (a vertex where the boundary turns by more
  /// than corner_angle, where other than two segments meet, or a seam's junction) ...
  double corner_clearance = 2.5;
  double corner_angle = 0.3490658503988659;  ///< 20 degrees
  /// ... and to any other vertex: outside its protection ellipse (c_b 0.9). A smooth polygon's
  /// vertices may be closer than that to each other: snap_length lets the seam start at one.
  double vertex_clearance = 1.0;
  /// A cut that crosses a segment closer than this (metric) to one of its ends starts its seam
  /// from that end instead, so that no boundary piece shorter than an edge appears (a boundary
  /// given as a fine polygon has no room between its vertices' protection ellipses).
  double snap_length = 0.7;
  double min_crossing_angle = 0.5235987755982988;  ///< 30 degrees
};

/// One straight cut, for reports and pictures: the segment of the line across the region it split.
struct Cut {
  Vec2 a{0, 0}, b{0, 0};
  int depth = 0;
};

struct Part {
  std::vector<std::uint32_t> segments;  ///< segments of Partition::domain bounding it
  std::vector<std::uint32_t> loose;     ///< vertices of Partition::domain on no segment, inside it
  std::vector<Vec2> holes;              ///< hole seeds of the input inside it
  double estimated_vertices = 0.0;      ///< its share of the spacing's estimate
  double coherence = 1.0;               ///< see the file comment
};

struct Partition {
  Domain domain;                         ///< the input with seams added and crossed segments split
  std::vector<std::uint8_t> seam;        ///< per segment of `domain`: 1 for a seam
  std::vector<Part> parts;               ///< the K leaves, in a fixed (depth-first) order
  std::vector<Cut> cuts;
  std::size_t nudged = 0;                ///< cuts moved off their balancing position
};

/// \pre domain passed validate_domain; spacing was built on it.
/// \throws InvalidInput if options are out of range.
Partition partition(const Domain& domain, const ControlSpacing& spacing, const PartitionOptions& options = {});

/// Leaf k as a domain of its own: its segments with their markers, its loose vertices and holes.
/// vertex_map[i] / segment_map[j] give the vertex / segment of Partition::domain that its vertex i /
/// segment j is.
Domain part_domain(const Partition& partition, std::size_t k, std::vector<std::uint32_t>& vertex_map,
                   std::vector<std::uint32_t>& segment_map);

}  // namespace bitemesh::parallel
