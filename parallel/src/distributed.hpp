// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// How generate() spreads its subregions over processes (the MPI driver, parallel/src/mpi.cpp).
// Private to parallel/: generate.cpp knows only this interface, so the library builds and runs
// without MPI, and mpi.cpp is the only file that includes <mpi.h>.
#include <cstddef>
#include <vector>

#include "bitemesh/parallel/generate.hpp"
#include "bitemesh/parallel/partitioned.hpp"

namespace bitemesh::parallel {

class PartTransport {
 public:
  virtual ~PartTransport() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Every process's message, in rank order, on every process (`mine` is this one's).
  virtual std::vector<std::vector<std::byte>> all_gather(std::vector<std::byte> mine) const = 0;
  /// Every process's message, in rank order, on rank 0; an empty list elsewhere.
  virtual std::vector<std::vector<std::byte>> gather(std::vector<std::byte> mine) const = 0;
  /// to[r] goes to process r (to.size() == size()); returns what each process sent this one, by
  /// rank. Empty messages cost a count each.
  virtual std::vector<std::vector<std::byte>> all_to_all(std::vector<std::vector<std::byte>> to) const = 0;
};

/// generate(), with the subregions spread over the processes of `transport` (null: this process
/// holds them all, as generate() does): each process builds the same spacing, partition and seam
/// protection (they depend on the input alone), bites its share of the subregions (contiguous
/// runs, in subregion order) on its own threads, receives every other process's points near seams so that
/// each resolves the conflicts across seams identically, meshes its share, and sends the meshes to
/// rank 0, which stitches and measures as generate() does. The mesh on rank 0 is therefore the
/// one generate() makes, byte for byte. Other ranks return a Result whose mesh is empty.
/// A failure in any process's share reaches every process that waits for it as the same error
/// (the one of the lowest failing rank), so no process is left waiting.
Result generate_distributed(const Domain& input, const MetricField* metric, const Options& options,
                            const ParallelOptions& po, ParallelReport* report_out, const PartTransport* transport);

/// generate_distributed() without the gather (bitemesh/parallel/partitioned.hpp): each process
/// keeps its share's mesh, each neighbouring pair of subregions is stitched by the process of the
/// lower one, and every process returns its piece; rank 0 also every piece's summary. The
/// result's mesh is empty; on rank 0 its reports are the whole mesh's, by reductions (the counts,
/// the rho-Delaunay census and both quality summaries of generate(), to the bit:
/// piece_report.hpp), elsewhere of this process's share; each process's quality arrays are its
/// piece's triangles'. Region tags are flooded across the pieces (tag_piece_regions()).
PartitionedResult generate_partitioned(const Domain& input, const MetricField* metric, const Options& options,
                                       const ParallelOptions& po, ParallelReport* report_out, const PartTransport& transport);

// Both: `partitioned` null for generate_distributed().
Result run_distributed(const Domain& input, const MetricField* metric, const Options& options, const ParallelOptions& po,
                       ParallelReport* report_out, const PartTransport* transport, PartitionedResult* partitioned);

}  // namespace bitemesh::parallel
