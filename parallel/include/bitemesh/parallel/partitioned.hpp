// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// A mesh that no process holds whole: the MPI driver's partitioned output (issue 28,
/// docs/parallel.md "Partitioned output").
///
/// Each process keeps the triangles of its own subregions (a contiguous run of them, so a
/// contiguous range of the whole mesh's triangles) and the vertices they use. The whole mesh's
/// numbering is the one a single process writes: the seams' and boundary's protection points
/// first (ids below `protection`), then every subregion's own vertices in subregion order, so that
/// each process's own vertices are one range of ids too. Every other vertex a process uses is
/// shared: a protection point on its seams or boundary, or a neighbour's vertex that a flip across
/// a seam brought into one of its triangles.
///
/// The two sides of a seam agree by construction (its points are protection points, computed
/// alike everywhere), and each neighbouring pair of subregions is stitched by the process holding
/// the lower one, which sends the other side's band back to its process (seam_band.hpp): no
/// process gathers the mesh.
#include <cstdint>
#include <string>
#include <vector>

#include "bitemesh/core/generate.hpp"
#include "bitemesh/parallel/generate.hpp"

namespace bitemesh::parallel {

/// One process's piece. mesh.vertices are its own (ids first_vertex, first_vertex + 1, ...), then
/// the others its triangles use, by increasing id (other_vertices). Its triangles are ids
/// first_triangle, first_triangle + 1, ... of the whole mesh, its boundary edges ids first_edge, ...
struct MeshPiece {
  int rank = 0;
  Mesh mesh;
  std::uint64_t first_vertex = 0, own_vertices = 0;
  std::vector<std::uint64_t> other_vertices;
  std::uint64_t first_triangle = 0, first_edge = 0;
  std::vector<std::uint32_t> subregions;  ///< the subregions it holds, in order
};

/// What the manifest says of a piece (no coordinates): every process's, on rank 0.
struct PieceSummary {
  int rank = 0;
  std::uint64_t vertices = 0, triangles = 0, edges = 0;
  std::uint64_t first_vertex = 0, own_vertices = 0, first_triangle = 0, first_edge = 0;
  std::vector<std::uint64_t> other_vertices;
  std::vector<std::uint32_t> subregions;
};

struct PartitionedResult {
  MeshPiece piece;                    ///< this process's
  /// The run's reports; its mesh is empty. On rank 0 the counts, the rho-Delaunay census and the
  /// quality summaries (quality, spacing_quality) are the whole mesh's, made by reductions: what a
  /// single process reports, to the bit. Elsewhere they are this piece's. Everywhere the quality
  /// reports' per-triangle arrays are the piece's triangles'.
  Result result;
  std::vector<PieceSummary> pieces;   ///< on rank 0, every process's, by rank; empty elsewhere
  std::uint64_t vertices = 0, triangles = 0, edges = 0, protection = 0;  ///< of the whole mesh
};

/// The manifest (`STEM.parts.json`, format in docs/parallel.md): the pieces with their files,
/// counts and id offsets, and for each pair of pieces that share vertices the shared ones (global
/// id, local index on each side, owner: the piece whose own range holds it, or for a protection
/// point the lowest piece that uses it). `files[r]` lists piece r's files.
std::string parts_manifest_json(const PartitionedResult& run, const std::vector<std::vector<std::string>>& files);

/// Reassembles the mesh that one process writes from a manifest and the pieces' `.mesh` (or
/// `.meshb`) files beside it, byte for byte when written in the same format.
/// \throws InvalidInput naming the manifest or piece file and what is wrong (a missing file, a
///         count that does not match, ids out of range, two pieces disagreeing on a vertex).
Mesh merge_pieces(const std::string& manifest_path);

/// The same from memory: `rank0` as rank 0 returned it (the summaries), `pieces` every process's,
/// by rank.
Mesh assemble_pieces(const PartitionedResult& rank0, std::vector<MeshPiece> pieces);

}  // namespace bitemesh::parallel
