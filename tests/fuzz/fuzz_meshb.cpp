// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the binary Medit readers (.meshb, .solb). The first byte chooses the reader (bit 7)
// and the vertex count a .solb's mesh would have (bits 0 to 4); the rest is the file. What comes
// back must be a mesh whose indices are in range, or one valid metric per vertex.
#include <sstream>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "fuzz_common.hpp"

using namespace bitemesh;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool sol = (data[0] & 0x80) != 0;
  const std::size_t expected = data[0] % 32;
  return fuzz::guarded([&] {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data + 1), size - 1), std::ios::binary);
    if (sol) {
      const SolValues v = parse_solb_values(in, "fuzz.solb", expected);
      fuzz::check(v.vertices == expected, "the value count differs from the vertex count");
      fuzz::check(v.values.size() == expected * static_cast<std::size_t>(v.type), "values of the wrong width");
      fuzz::check(v.type == 1 || v.type == 3, "a solution of a type that is not a metric");
      return;
    }
    const Mesh m = parse_meshb(in, "fuzz.meshb");
    const std::size_t nv = m.vertices.size();
    for (const auto& p : m.vertices) fuzz::check(std::isfinite(p.x()) && std::isfinite(p.y()), "a non-finite vertex");
    for (const auto& t : m.t2v) fuzz::check(t[0] < nv && t[1] < nv && t[2] < nv, "a triangle vertex out of range");
    for (const auto& e : m.e2v) fuzz::check(e[0] < nv && e[1] < nv, "an edge vertex out of range");
    for (const auto* list : {&m.corners, &m.required_vertices})
      for (const std::uint32_t v : *list) fuzz::check(v < nv, "a corner or required vertex out of range");
    for (const std::uint32_t e : m.required_edges) fuzz::check(e < m.e2v.size(), "a required edge out of range");
    const Domain d = domain_from_mesh_boundary(m);
    for (const auto& s : d.segments)
      fuzz::check(s[0] < d.vertices.size() && s[1] < d.vertices.size(), "a boundary segment out of range");
  });
}
