// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// A test and diagnostics hook of the parallel driver (parallel/generate.hpp), not part of the API
/// users call.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bitemesh/parallel/generate.hpp"

namespace bitemesh::parallel {

/// Steps 2 to 4 without triangulation, for tests and diagnostics: the partition of `prepared` (a
/// domain from prepare()), the protection of the partitioned domain, and the packing of each
/// subregion, whose first points are its fixed points: fixed[p][i] is the protection point that
/// fixed point i of part p is.
struct PartitionedPacking {
  Partition partition;
  Packing protection;
  std::vector<Packing> parts;
  std::vector<std::vector<std::uint32_t>> fixed;
  std::size_t dropped = 0;  ///< points dropped by the conflict resolution across seams
};
PartitionedPacking bite_partitioned(const Domain& prepared, const ControlSpacing& spacing, const Options& options,
                                    const ParallelOptions& parallel = {});

}  // namespace bitemesh::parallel
