// SPDX-License-Identifier: BSD-3-Clause
// Edge collapse in place (collapse.hpp).
#include "bitemesh/core/triangulation/collapse.hpp"

#include <algorithm>
#include <string>

#include "bitemesh/core/error.hpp"
#include "triangulation/triangulation_editor.hpp"

namespace bitemesh {

CollapsedTriangulation collapse_edges(ConstrainedTriangulation& ct, std::span<const std::array<std::uint32_t, 2>> edges,
                                      std::span<const Vec2> to) {
  using detail::kNone;
  auto& tv = ct.tri.t2v;
  auto& tt = ct.tri.t2t;
  auto& tc = ct.t2c;
  const std::size_t nv = ct.tri.vertices.size(), nt = tv.size();
  std::vector<std::uint8_t> dead(nt, 0), gone(nv, 0), changed(nt, 0);
  std::vector<std::uint32_t> fan, kept_fan;
  {
    const detail::Editor editor(ct);  // the stars, before any change (the collapses share none)
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const std::uint32_t a = edges[e][0], b = edges[e][1];
      editor.star(a, kept_fan);  // kept moves: its triangles change shape
      for (const std::uint32_t t : kept_fan) changed[t] = 1;
      editor.star(b, fan);
      std::size_t killed = 0;
      for (const std::uint32_t t : fan) {
        const int ia = editor.index_of(t, a);
        if (ia < 0) continue;
        const int ib = editor.index_of(t, b);
        // t = (a, b, c) dies; its neighbours across b-c and a-c face each other across a-c.
        const std::uint32_t na = tt[t][ia], nb = tt[t][ib];
        const std::uint8_t flag = tc[t][ia] | tc[t][ib];
        if (tc[t][3 - ia - ib]) throw InternalError("collapse_edges: edge " + std::to_string(a) + "-" + std::to_string(b) + " is constrained");
        for (const auto& [n, other] : {std::pair{na, nb}, std::pair{nb, na}}) {
          if (n == kNone) continue;
          for (int j = 0; j < 3; ++j)
            if (tt[n][j] == t) {
              tt[n][j] = other;
              tc[n][j] = flag;
            }
          changed[n] = 1;
        }
        dead[t] = 1;
        ++killed;
      }
      if (killed != 2) throw InternalError("collapse_edges: edge " + std::to_string(a) + "-" + std::to_string(b) + " has " +
                                           std::to_string(killed) + " triangles, not 2");
      for (const std::uint32_t t : fan) {
        if (dead[t]) continue;
        for (std::uint32_t& v : tv[t])
          if (v == b) v = a;
        changed[t] = 1;
      }
      ct.tri.vertices[a] = to[e];
      gone[b] = 1;
    }
  }
  CollapsedTriangulation out;
  out.vertex_index.assign(nv, kNone);
  std::uint32_t k = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (gone[v]) continue;
    out.vertex_index[v] = k;
    ct.tri.vertices[k++] = ct.tri.vertices[v];
  }
  ct.tri.vertices.resize(k);
  std::vector<std::uint32_t> triangle_index(nt, kNone);
  std::uint32_t w = 0;
  for (std::uint32_t t = 0; t < nt; ++t)
    if (!dead[t]) triangle_index[t] = w++;
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (dead[t]) continue;
    const std::uint32_t u = triangle_index[t];
    for (int i = 0; i < 3; ++i) {
      tv[u][i] = out.vertex_index[tv[t][i]];
      tt[u][i] = tt[t][i] == kNone ? kNone : triangle_index[tt[t][i]];
    }
    tc[u] = tc[t];
    if (changed[t]) out.touched.push_back(u);
  }
  tv.resize(w);
  tt.resize(w);
  tc.resize(w);
  return out;
}

}  // namespace bitemesh
