// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A fingerprint of a mesh for the benchmarks' labels ("mesh=<16 hex digits>"): a run records
// which mesh it timed, so that a change in speed that is really a change in the mesh shows, and a
// restructuring that must not change behaviour can be checked on the in-process cases that the
// command line cannot spell (tools/mesh-hashes covers the others).
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "bitemesh/core/mesh.hpp"

namespace bitemesh::bench {

// FNV-1a over the bytes of the positions, triangles, edges and references, in order.
inline std::string mesh_hash(const Mesh& m) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&h](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  add(m.vertices.data(), m.vertices.size() * sizeof(Vec2));
  add(m.vertex_refs.data(), m.vertex_refs.size() * sizeof(int));
  add(m.t2v.data(), m.t2v.size() * sizeof(m.t2v[0]));
  add(m.triangle_refs.data(), m.triangle_refs.size() * sizeof(int));
  add(m.e2v.data(), m.e2v.size() * sizeof(m.e2v[0]));
  add(m.edge_refs.data(), m.edge_refs.size() * sizeof(int));
  add(m.corners.data(), m.corners.size() * sizeof(std::uint32_t));
  add(m.required_vertices.data(), m.required_vertices.size() * sizeof(std::uint32_t));
  char buf[32];
  std::snprintf(buf, sizeof buf, "mesh=%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace bitemesh::bench
