// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A Gmsh file's node tags to vertex indices, shared by the text and the binary .msh readers: a
// vector for the tags up to a few times the nodes read so far (Gmsh numbers them 1..N), a map for
// the others. It grows as nodes come, never from a header's count.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <vector>

namespace bitemesh::detail {

class NodeIndex {
 public:
  static constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();

  // Node `tag` is vertex v; `vertices` nodes have been read so far.
  void set(std::int64_t tag, std::uint32_t v, std::size_t vertices) {
    if (tag >= 0 && static_cast<std::uint64_t>(tag) < 4 * vertices + 1024) {
      const auto k = static_cast<std::size_t>(tag);
      if (k >= dense_.size()) dense_.resize(std::max(k + 1, 2 * dense_.size()), kUnset);
      dense_[k] = v;
    } else {
      sparse_[tag] = v;
    }
  }
  // Room for the tags 0..n without a reallocation (n: a count already checked against the file).
  void reserve(std::size_t n) { dense_.reserve(n + 1); }
  // The vertex of node `tag`, or kUnset.
  std::uint32_t find(std::int64_t tag) const {
    if (tag >= 0 && static_cast<std::uint64_t>(tag) < dense_.size()) {
      const std::uint32_t v = dense_[static_cast<std::size_t>(tag)];
      if (v != kUnset) return v;
    }
    const auto it = sparse_.find(tag);
    return it == sparse_.end() ? kUnset : it->second;
  }

 private:
  std::vector<std::uint32_t> dense_;
  std::map<std::int64_t, std::uint32_t> sparse_;
};

}  // namespace bitemesh::detail
