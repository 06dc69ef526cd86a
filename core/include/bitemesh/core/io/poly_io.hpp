// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Triangle's .poly (and .node) format: the PSLG of a domain.
///
/// Supported: comments (# to the end of a line), blank lines, 0- or 1-based numbering (taken from
/// the first vertex, as Triangle does), vertex attributes (skipped), vertex and segment boundary
/// markers, holes, and the optional regional attributes / area constraints. A vertex count of 0
/// means that the vertices are in the .node file of the same base name. Every error names the file
/// and line. Counts in headers are not trusted for allocation.

#include <istream>
#include <string>

#include "bitemesh/core/domain/domain.hpp"

namespace bitemesh {

/// Reads a .poly file. The result is not validated: call validate_domain.
/// \throws InvalidInput naming the file and line for a file that cannot be opened, a truncated
///         file, a wrong count or dimension, a non-number, a vertex index out of range.
Domain read_poly(const std::string& path);

/// Reads .poly text from a stream; `name` is used in messages (and to find a .node file when the
/// vertex count is 0, relative to `name`).
Domain parse_poly(std::istream& in, const std::string& name);

/// Writes the domain as a .poly file (1-based, with markers, holes and regions).
/// \throws Error if the file cannot be written.
void write_poly(const Domain& domain, const std::string& path);

}  // namespace bitemesh
