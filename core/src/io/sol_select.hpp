// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Which solution of a SolAtVertices section to read, shared by the text and binary .sol readers
// (medit_io.cpp, meshb.cpp). A section lists its solutions' types once (libMeshb: 1 scalar,
// 2 vector, 3 symmetric tensor, 4 full tensor); each vertex's line holds their values in that order.

#include <cstddef>
#include <span>
#include <string>

#include "bitemesh/core/io/medit_io.hpp"

namespace bitemesh::detail {

// Values per vertex of a solution of `type` in 2D; 0 for a type that libMeshb does not define.
inline std::size_t sol_width(long long type) {
  switch (type) {
    case 1: return 1;
    case 2: return 2;
    case 3: return 3;
    case 4: return 4;
    default: return 0;
  }
}

inline std::string sol_types_text(std::span<const int> types) {
  std::string s;
  for (std::size_t k = 0; k < types.size(); ++k) {
    if (k) s += ", ";
    s += std::to_string(types[k]);
  }
  return s;
}

// The 0-based position of the solution to read among `types` (all known), or a message saying why
// none can be read. An empty message means the returned position is valid.
inline std::size_t pick_solution(std::span<const int> types, const SolSelect& select, std::string& why) {
  if (select.want == SolSelect::Want::kAll) {  // every solution: the caller reads them all from the first
    if (select.index != 0) why = "every solution is read here: no solution index applies";
    return 0;
  }
  const bool metric = select.want == SolSelect::Want::kMetric, field = select.want == SolSelect::Want::kField;
  const auto fits = [&](int type) { return type == 1 || (metric && type == 3) || (field && type == 2); };
  const char* wanted = metric ? "a size (type 1) or a metric tensor (type 3)"
                       : field ? "a scalar (type 1) or a vector (type 2)"
                               : "a scalar (type 1)";
  if (select.index > 0) {
    const auto k = static_cast<std::size_t>(select.index - 1);
    if (k >= types.size()) {
      why = "solution " + std::to_string(select.index) + " was asked for, but the file has " + std::to_string(types.size());
      return 0;
    }
    if (!fits(types[k])) {
      why = "solution " + std::to_string(select.index) + " has type " + std::to_string(types[k]) + ", not " + wanted;
      return 0;
    }
    return k;
  }
  // Automatic, for a field: the only scalar or vector.
  if (field) {
    std::size_t found = 0, count = 0;
    for (std::size_t k = types.size(); k-- > 0;)
      if (fits(types[k])) found = k, ++count;
    if (count == 1) return found;
    why = count == 0 ? "holds solutions of types " + sol_types_text(types) + ", none of them " + wanted
                     : "holds " + std::to_string(types.size()) + " solutions of types " + sol_types_text(types) + ", " +
                           std::to_string(count) + " of them scalars or vectors: pick one by its position (--sol-field K)";
    return 0;
  }
  // Automatic: the only tensor (for a metric), else the only scalar.
  const int order[] = {metric ? 3 : 1, 1};
  for (int round = 0; round < (metric ? 2 : 1); ++round) {
    const int want = order[round];
    std::size_t found = 0, count = 0;
    for (std::size_t k = types.size(); k-- > 0;)
      if (types[k] == want) found = k, ++count;
    if (count == 1) return found;
    if (count > 1) {
      why = "holds " + std::to_string(types.size()) + " solutions of types " + sol_types_text(types) + ", " +
            std::to_string(count) + " of type " + std::to_string(want) + ": pick one by its position (--sol-field K)";
      return 0;
    }
  }
  if (metric && types.size() == 1 && types[0] == 2)
    why = "a vector solution (type 2) is not a metric: use type 1 (size) or 3 (tensor)";
  else
    why = "holds solutions of types " + sol_types_text(types) + ", none of them " + wanted;
  return 0;
}

// \throws InvalidInput naming `path` unless sol's types are known and its values fill sol.vertices
// lines of sol.width() (what the writers check first).
void check_sol_values(const SolValues& sol, const std::string& path);

// Where the solution picked starts within a vertex's values and how many values it has (kAll:
// every solution, from 0), and what `out` records of the types.
struct SolPick {
  std::size_t first = 0, per = 0;
};
inline SolPick pick_layout(std::span<const int> types, std::size_t pick, const SolSelect& select, SolValues& out) {
  SolPick p;
  if (select.want == SolSelect::Want::kAll) {
    for (const int t : types) p.per += sol_width(t);
    out.types.assign(types.begin(), types.end());
    out.type = types[0];
    return p;
  }
  for (std::size_t k = 0; k < pick; ++k) p.first += sol_width(types[k]);
  p.per = sol_width(types[pick]);
  out.type = types[pick];
  out.types.assign(1, types[pick]);
  return p;
}

}  // namespace bitemesh::detail
