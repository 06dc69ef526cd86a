// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the Medit .mesh reader, then the boundary a mesh gives as a domain (mmg2d's input).
#include <sstream>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "fuzz_common.hpp"

using namespace bitemesh;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::guarded([&] {
    std::istringstream in(fuzz::text_of(data, size));
    const Mesh m = parse_medit_mesh(in, "fuzz.mesh");
    const std::size_t nv = m.vertices.size();
    for (const auto& p : m.vertices) fuzz::check(std::isfinite(p.x()) && std::isfinite(p.y()), "a non-finite vertex");
    for (const auto& t : m.t2v) fuzz::check(t[0] < nv && t[1] < nv && t[2] < nv, "a triangle vertex out of range");
    for (const auto& e : m.e2v) fuzz::check(e[0] < nv && e[1] < nv, "an edge vertex out of range");
    const Domain d = domain_from_mesh_boundary(m);
    for (const auto& s : d.segments)
      fuzz::check(s[0] < d.vertices.size() && s[1] < d.vertices.size(), "a boundary segment out of range");
    fuzz::check(d.vertex_markers.size() == d.vertices.size(), "one marker per boundary vertex");
  });
}
