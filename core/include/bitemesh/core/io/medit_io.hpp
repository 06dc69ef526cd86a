// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Medit (INRIA / MMG) ASCII files: the 2D `.mesh` and the `.sol` of values at its vertices.
///
/// .mesh: MeshVersionFormatted, Dimension (2, or 3 with every z = 0), Vertices, Edges, Triangles,
/// Corners, RequiredVertices, RequiredEdges (Mesh::required_edges: segments of the domain kept
/// whole, Domain::required_segments, their ends required vertices) and End are
/// read. The other keywords of the dialects that users bring are skipped by their known layouts:
/// mmg2d's (Ridges, RequiredTriangles, Normals,
/// Tangents, NormalAtVertices, TangentAtVertices), BAMG's as FreeFem's savemesh and ffbamg write
/// them (the quoted strings Identifier, Geometry, MeshSupportOfVertices, IdentityOfMeshSupport, and
/// SubDomainFromMesh, SubDomainFromGeom, VertexOnGeometricVertex/Edge, EdgeOnGeometricEdge,
/// VertexOnSupportVertex/Edge/Triangle), Quadrilaterals and Tetrahedra. A keyword whose layout is
/// not known is refused, naming it and its line. Tokens may be spread over lines freely, and `#`
/// starts a comment (outside a quoted string). .sol: SolAtVertices with one solution of type 1 (a
/// scalar: the isotropic size h) or 3 (a symmetric tensor in MMG's order m11 m12 m22).
///
/// Read through one bounded buffer (text_tokens.hpp). Every error names the file and line. Header
/// counts are not trusted for allocation.

#include <cstdint>
#include <istream>
#include <span>
#include <string>
#include <vector>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/mesh.hpp"

namespace bitemesh {

/// Reads a 2D Medit mesh. Indices in the file are 1-based; the Mesh is 0-based.
/// \throws InvalidInput naming the file and line.
Mesh read_medit_mesh(const std::string& path);
Mesh parse_medit_mesh(std::istream& in, const std::string& name);

/// The raw values of a .sol: `type` 1 (one scalar per vertex) or 3 (m11 m12 m22 per vertex), with
/// the file line of each vertex's values for messages. Read with SolSelect::Want::kAll, every
/// solution of the file: `types` lists them (libMeshb's 1 scalar, 2 vector, 3 symmetric tensor,
/// 4 full tensor) and each vertex has their values in that order.
struct SolValues {
  int type = 1;                ///< the solution read (kAll: the first)
  std::vector<int> types;      ///< every solution read: {type}, or the file's list for kAll
  std::vector<double> values;  ///< #V * width() values
  std::size_t vertices = 0;    ///< #V
  /// Where vertex k's values start, for messages: lines[k] if `lines` is not empty; otherwise
  /// first_line + k (a vertex a line, as every writer does, so no array of #V lines is kept), and 0
  /// (no line) where first_line is 0, as in a binary file.
  std::size_t first_line = 0;
  std::vector<std::size_t> lines;
  std::size_t line(std::size_t k) const { return !lines.empty() ? lines[k] : first_line == 0 ? 0 : first_line + k; }
  /// Values per vertex: the sum of the solutions' widths (1, 2, 3 or 4 each).
  std::size_t width() const;
};

/// Which solution to read from a .sol whose SolAtVertices holds several (its types line lists more
/// than one, e.g. a metric and the fields it came from): `index` (1-based, in the file's order)
/// picks one; 0 takes the only one that fits `want`. For a metric that is the only tensor (type
/// 3), or where there is none, the only size (type 1); for a scalar, the only type 1. Where
/// several fit, the reader refuses and asks for an index. kAll reads every solution as it is (a
/// solution transfer's input); `index` must then be 0.
struct SolSelect {
  enum class Want : std::uint8_t {
    kMetric,  ///< a size (type 1) or a tensor (type 3)
    kScalar,  ///< type 1
    kField,   ///< a scalar (type 1) or a vector (type 2), for the Hessian: the only one of either
    kAll,     ///< every solution
  };
  Want want = Want::kMetric;
  int index = 0;
};

/// Reads the values of a .sol without interpreting them (e.g. a scalar solution for the Hessian):
/// the one solution that `select` picks, of type 1 or 3.
/// \throws InvalidInput naming the file and line (wrong count, type, non-number, truncation, no
///         solution or several that fit).
SolValues read_medit_sol_values(const std::string& path, std::size_t expected_vertices, const SolSelect& select = {});
SolValues parse_medit_sol_values(std::istream& in, const std::string& name, std::size_t expected_vertices,
                                 const SolSelect& select = {});

/// Reads the metric at each vertex from a .sol. A scalar h becomes I / h^2.
/// \param expected_vertices  the vertex count of the mesh the .sol belongs to; a different count in
///                           the file is an error
/// \throws InvalidInput / InvalidMetric naming the file, line and vertex.
/// \param index  which solution (SolSelect::index; 0: the only tensor, else the only size)
std::vector<Metric> read_medit_sol(const std::string& path, std::size_t expected_vertices, int index = 0);
std::vector<Metric> parse_medit_sol(std::istream& in, const std::string& name, std::size_t expected_vertices, int index = 0);

/// Writes a 2D Medit mesh: Vertices, Edges, Triangles with their references, Corners,
/// RequiredVertices and RequiredEdges. Atomic (see atomic_file.hpp).
/// \param version  MeshVersionFormatted: 2 (the default) writes each real shortest round trip, 1
///                 as the nearest float, shortest (as single-precision readers take it)
/// \throws Error if the file cannot be written, or exists and overwrite is false; InvalidInput for
///         a version other than 1 or 2.
void write_medit_mesh(const Mesh& mesh, const std::string& path, bool overwrite = true, int version = 2);

/// Writes the metrics at the vertices as a .sol of type 3 (m11 m12 m22), as MMG reads it. Atomic.
/// `version` as for write_medit_mesh.
void write_medit_sol(std::span<const Metric> metrics, const std::string& path, bool overwrite = true, int version = 2);
/// Writes solutions of any types (sol.types, sol.values; sol.vertices of them) as a text .sol, or
/// a binary one for a .solb path (write_solb_values). Atomic. `version` as for write_medit_mesh
/// (text) or write_solb (binary).
/// \throws Error as write_medit_mesh; InvalidInput if the values do not match the types.
void write_medit_sol_values(const SolValues& sol, const std::string& path, bool overwrite = true, int version = 2);

/// Binary Medit files (.meshb, .solb: the Gamma Mesh Format of libMeshb, versions 1 to 4, either
/// byte order): the same keywords as the text form. read_medit_mesh() and read_medit_sol*() take a
/// .meshb / .solb path by its extension; write_mesh() (mesh_formats.hpp) writes .meshb.
/// \throws InvalidInput naming the file and the byte where it is wrong (truncation, a count the
///         file cannot hold, a version or keyword out of range).
Mesh read_meshb(const std::string& path);
SolValues read_solb_values(const std::string& path, std::size_t expected_vertices, const SolSelect& select = {});
/// The same from a stream that can seek (a file opened in binary mode, an istringstream of the
/// bytes); `name` names it in messages.
Mesh parse_meshb(std::istream& in, const std::string& name);
SolValues parse_solb_values(std::istream& in, const std::string& name, std::size_t expected_vertices,
                            const SolSelect& select = {});
/// \param version  1 (32-bit reals), 2 (the default: 64-bit reals, files under 4 GB), 3 (64-bit
///                 offsets), 4 (64-bit integers too)
void write_meshb(const Mesh& mesh, const std::string& path, int version = 2, bool overwrite = true);
void write_solb(std::span<const Metric> metrics, const std::string& path, int version = 2, bool overwrite = true);
void write_solb_values(const SolValues& sol, const std::string& path, int version = 2, bool overwrite = true);

/// The domain bounded by a mesh, as mmg2d takes it: its Edges with their references if it has any,
/// otherwise the triangle edges that belong to one triangle only (reference 0). Subdomains are
/// kept: an edge between two triangles of different references is a segment too (reference 0
/// unless Edges lists it), and each connected subdomain gets a region point (the incentre of its
/// triangle with the largest inscribed circle) with its triangles' reference, which the output's
/// triangles take. Corners and RequiredVertices become Domain::required_vertices (corners for the
/// boundary resampling), kept where no segment uses them too (loose vertices, protected like any
/// input vertex, as mmg2d keeps them); RequiredEdges become Domain::required_segments, kept whole.
/// Other vertices that no segment uses are dropped.
/// \throws InvalidInput if the mesh has neither edges nor triangles.
Domain domain_from_mesh_boundary(const Mesh& mesh);

}  // namespace bitemesh
