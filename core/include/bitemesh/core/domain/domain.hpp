// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The domain to mesh: a planar straight-line graph (PSLG, Section 3.1) with boundary markers, hole
/// seeds and region tags, the built-in domains, and its validation.
///
/// Semantics follow Triangle's .poly files: the segments bound the domain; everything that can be
/// reached from infinity without crossing a segment is outside; a hole seed removes the region around
/// it up to the segments; region points tag the region around them.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/algebra/metric.hpp"  // Vec2

namespace bitemesh {

/// A domain given by a user or built in. Flat arrays; indices are 0-based.
struct Domain {
  /// A point that tags the region around it (Triangle's regional attribute): the mesh's triangles
  /// there take `tag` as their reference (pipeline.hpp, finish()).
  struct Region {
    Vec2 point{0.0, 0.0};
    int tag = 0;
    double max_area = -1.0;  ///< area constraint from the file; < 0 if none (unused by biting)
  };

  std::vector<Vec2> vertices;                           ///< #V positions
  std::vector<int> vertex_markers;                      ///< #V boundary markers (0 if none given)
  std::vector<std::array<std::uint32_t, 2>> segments;   ///< #S pairs of vertex indices
  std::vector<int> segment_markers;                     ///< #S boundary references, as given
  std::vector<std::uint32_t> required_vertices;         ///< vertices the user marked as required
  /// #S or empty (none): a non-zero flag for a segment that is kept whole, as one mesh edge (Medit
  /// RequiredEdges, which mmg2d keeps). Its ends must be required vertices. Merging and curve
  /// resampling leave it as it is, biting puts no point on it, gap filling and collapse do not
  /// split or shorten it, the parallel partition's cuts cross it only at an end, and the output
  /// mesh lists its edge in Mesh::required_edges.
  std::vector<std::uint8_t> required_segments;
  bool segment_required(std::size_t s) const { return s < required_segments.size() && required_segments[s] != 0; }
  /// #S or empty: the boundary curve each segment is a chord of (resample_curves sets it; kNoCurve
  /// for a segment that is a feature of its own, a seam say). Empty: every segment is its own
  /// feature, as in Ruppert's lfs. The local feature size (lfs.hpp) treats the chords of one curve
  /// as one feature where the curve turns little between them, so that the lfs of a curve is its
  /// geometry (curvature, the distance to other curves), not the length of its chords.
  std::vector<std::uint32_t> segment_curves;
  static constexpr std::uint32_t kNoCurve = 0xffffffffu;
  /// Largest edge lengths wanted at points (the control spacing takes them, extended 1-Lipschitz,
  /// as a geometry size like the lfs). resample_curves adds the ends of the chords that the
  /// Hausdorff tolerance made shorter than the metric asks, so that the spacing follows the curve's
  /// bending there too.
  struct SizePoint {
    Vec2 at{0.0, 0.0};
    double size = 0.0;
  };
  std::vector<SizePoint> size_points;
  std::vector<Vec2> holes;                              ///< hole seed points
  std::vector<Region> regions;                          ///< region tag points

  /// Where the domain came from, for error messages: a file name, or "built-in NAME".
  std::string source;
  /// Line of the source file where each vertex / segment / hole was defined (empty when built in).
  std::vector<std::size_t> vertex_lines, segment_lines, hole_lines;

  /// Location of vertex v / segment s / hole h for error messages.
  InputLocation vertex_location(std::size_t v) const;
  InputLocation segment_location(std::size_t s) const;
  InputLocation hole_location(std::size_t h) const;
};

/// Checks a domain with exact predicates and throws InvalidDomain for the first problem found:
/// - no vertices or no segments (an empty domain);
/// - a segment whose index is out of range, or whose two ends are the same vertex;
/// - two vertices at the same position;
/// - two segments that cross, or that overlap along a piece of line;
/// - a vertex that lies in the interior of a segment (it must split the segment instead);
/// - a boundary that does not close: an open chain of segments that reaches outside the domain;
/// - a hole seed or region point outside the domain, or on a segment.
/// Runs in about O(n log n) for n segments of similar lengths (a uniform bucket grid).
void validate_domain(const Domain& domain);

/// True if p lies in the closed region enclosed by the segments (ignoring holes): inside some
/// connected component's outer boundary. Exact. Used by validation and by tests.
bool enclosed_by_segments(const Domain& domain, const Vec2& p);

/// Which points are in the domain (holes removed): fast repeated queries for a validated domain.
///
/// Each connected component of the segments has an outer boundary (its outer face walk). A point is
/// inside the domain when at least one outer boundary encloses it and the innermost one that does
/// (the one of least area) is not a hole boundary; a hole boundary is the innermost enclosing outer
/// boundary of some hole seed. So islands inside holes, and inner loops without a seed (material
/// interfaces), are part of the domain. Exact (orient2d); O(log n + k) per query with an R-tree of
/// the segments, k the segments to the right of the point at its height.
class DomainInterior {
 public:
  /// \pre domain passed validate_domain.
  explicit DomainInterior(const Domain& domain);
  ~DomainInterior();
  DomainInterior(DomainInterior&&) noexcept;
  DomainInterior& operator=(DomainInterior&&) noexcept;
  /// +1 inside the domain, 0 outside (or in a hole), -1 on a segment.
  int classify(const Vec2& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A domain with d's source, holes, regions and size points and no boundary yet: what a rewrite of
/// d's boundary (merging, curve resampling) starts from.
Domain empty_like(const Domain& d);

/// Merges consecutive boundary segments into one where the boundary is straight (issue 10): the
/// shared vertex joins exactly two segments, the three points are exactly collinear (orient2d) with
/// the vertex between the others, both segments carry the same marker, and the vertex is not
/// required. Such vertices are dropped (they were only the resolution of the input, e.g. the 200
/// edges of a side of a structured background), so edge protection can space the boundary by the
/// metric. Vertices on no segment are kept. Returns the number of vertices removed.
std::size_t merge_collinear_segments(Domain& domain);

/// Marks every vertex whose marker is `marker` as required (a corner that merging and curve
/// resampling keep): the .poly form of Medit's RequiredVertices (the command line's
/// --required-marker). Returns how many it marked.
/// \throws InvalidInput naming the domain if no vertex has that marker (a mistyped marker would
///         otherwise be ignored silently).
std::size_t require_vertices_with_marker(Domain& domain, int marker);

// ---------------------------------------------------------------------------------------------
// Built-in domains. Markers: 1 for the outer boundary, 2 for an inner one (hole or body).

/// [0,1]^2, counter-clockwise from the origin.
Domain unit_square();
/// [0,w] x [0,h]. \throws InvalidInput unless w, h are finite and positive.
Domain rectangle(double w, double h);
/// [0,2]^2 minus [1,2] x [1,2], with its reentrant corner at (1,1).
Domain l_shape();
/// The ring r_inner < |x| < r_outer, both circles as polygons: n_outer sides outside, and inside
/// as many as keep the sides about equally long (at least 3); a hole seed at the centre.
Domain annulus(double r_inner = 0.5, double r_outer = 1.0, int n_outer = 64);
/// A NACA 0012 airfoil of unit chord, leading edge at the origin, from the closed-trailing-edge
/// thickness formula y = 0.6 (0.2969 sqrt x - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - 0.1036 x^4), with
/// n_side points per surface on cosine spacing, inside the far-field box [-2,3] x [-2,2].
/// The airfoil is a hole (seed at (0.5, 0)) with marker 2; the box has marker 1.
Domain naca0012_in_box(int n_side = 40);

/// The names accepted by builtin_domain, e.g. for --help: square, rectangle, lshape, annulus, naca0012.
std::vector<std::string_view> builtin_domain_names();
/// A built-in domain by name, with its default parameters. \throws InvalidInput for an unknown name.
Domain builtin_domain(std::string_view name);

}  // namespace bitemesh
