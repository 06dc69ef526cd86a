// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Mesh file formats beyond Medit: Gmsh .msh (4.1 ASCII, and 2.2 as an option; writer and reader),
/// VTK .vtu (XML, ASCII, with cell fields), Triangle .node/.ele, and a writer that picks the format
/// from the extension (.mesh, .msh, .vtu, .node, .svg). Every writer is atomic.

#include <istream>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "bitemesh/core/mesh.hpp"

namespace bitemesh {

/// k41Binary: MSH 4.1 with binary data (Gmsh's -bin), in the machine's byte order.
enum class GmshVersion { k41, k22, k41Binary };

/// Writes a Gmsh mesh: the triangles (element type 2) and the edges (type 1), with their references
/// as physical tags (and, in 4.1, one entity per reference).
/// \throws Error if the file cannot be written, or exists and overwrite is false.
void write_gmsh(const Mesh& mesh, const std::string& path, GmshVersion version = GmshVersion::k41, bool overwrite = true);

/// Reads a .msh: Gmsh 2.2 or 4.1 (text, or 4.1 with binary data): its nodes, its 2-node lines (as
/// e2v) and 3-node triangles; references are the physical tags (or the entity tags where there are
/// none). Other element types are skipped. z must be 0. A file that starts with a number is
/// FreeFem's own .msh (savemesh's "nv nt nbe" header; vertex labels, triangle regions and boundary
/// edge labels as the references).
/// \throws InvalidInput naming the file and line (or byte).
Mesh read_gmsh(const std::string& path);
/// Reads Gmsh text from a stream; `name` is used in messages.
Mesh parse_gmsh(std::istream& in, const std::string& name);

/// Per-triangle values written as VTK cell data, by name (e.g. "quality", "nonconformity"). Views,
/// not copies: at 10^7 triangles two copied fields were 160 MB. The values must outlive the write.
using CellFields = std::map<std::string, std::span<const double>>;

/// Writes a VTK XML unstructured grid with the triangle references and the given cell fields.
/// \throws InvalidInput if a field does not have one value per triangle; Error if it cannot write.
void write_vtu(const Mesh& mesh, const CellFields& fields, const std::string& path, bool overwrite = true);

/// Writes Triangle's BASE.node and BASE.ele (1-based, with markers and triangle references).
void write_triangle_files(const Mesh& mesh, const std::string& base, bool overwrite = true);

/// How write_mesh() writes, beyond the format its extension names.
struct WriteOptions {
  bool overwrite = true;
  std::vector<double> svg_window;  ///< x0, x1, y0, y1 drawn by a .svg; empty: all
  int medit_version = 2;           ///< MeshVersionFormatted of a .mesh (1 or 2) or .meshb (1 to 4)
  bool msh_binary = false;         ///< a .msh as MSH 4.1 with binary data (Gmsh's -bin)
};

/// Writes `mesh` in the format named by the extension of `path`: .mesh (Medit), .meshb (binary
/// Medit), .msh (Gmsh 4.1), .vtu, .node (with .ele beside it), .svg (coloured by the "quality"
/// field if given).
/// \throws InvalidInput for an unknown extension or a version the format does not have.
void write_mesh(const Mesh& mesh, const std::string& path, const CellFields& fields = {}, const WriteOptions& options = {});

}  // namespace bitemesh
