// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Gmsh MSH 4.1 with binary data (Gmsh's -bin): parse_gmsh() hands a file whose $MeshFormat says
// file-type 1 to this reader.

#include <istream>
#include <string>

#include "bitemesh/core/mesh.hpp"

namespace bitemesh::detail {

// \pre `in` can seek (a file opened in binary mode, an istringstream).
// \throws InvalidInput naming the file and the byte where it is wrong.
Mesh parse_gmsh_binary(std::istream& in, const std::string& name);

}  // namespace bitemesh::detail
