// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Giving a container's memory back. `v = {}` does not: for a std::vector it picks
/// operator=(initializer_list), which clears and keeps the capacity (the parallel merge held every
/// subregion's adjacency and metrics through the stitch because of it; docs/memory.md).

namespace bitemesh {

/// Empties `c` and frees its storage.
template <class Container>
void release_storage(Container& c) noexcept {
  Container().swap(c);
}

}  // namespace bitemesh
