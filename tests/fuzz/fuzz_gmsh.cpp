// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the Gmsh .msh reader (2.2 and 4.1 ASCII).
#include <sstream>

#include "bitemesh/core/io/mesh_formats.hpp"
#include "fuzz_common.hpp"

using namespace bitemesh;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::guarded([&] {
    std::istringstream in(fuzz::text_of(data, size));
    const Mesh m = parse_gmsh(in, "fuzz.msh");
    const std::size_t nv = m.vertices.size();
    for (const auto& p : m.vertices) fuzz::check(std::isfinite(p.x()) && std::isfinite(p.y()), "a non-finite vertex");
    for (const auto& t : m.t2v) fuzz::check(t[0] < nv && t[1] < nv && t[2] < nv, "a triangle vertex out of range");
    for (const auto& e : m.e2v) fuzz::check(e[0] < nv && e[1] < nv, "an edge vertex out of range");
    fuzz::check(m.triangle_refs.size() == m.t2v.size() && m.edge_refs.size() == m.e2v.size(), "one reference per element");
  });
}
