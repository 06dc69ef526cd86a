// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The MPI driver: parallel::generate() with its subregions spread over the processes of an MPI
/// communicator, each process meshing its share on its own threads (parallel.threads, 0: all its
/// cores). Built when CMake finds MPI (target bitemesh::parallel_mpi, option BITEMESH_MPI).
///
/// Every process builds the same control spacing, partition and seam protection: they depend on
/// the input alone, so neighbours agree on the seam points without talking. Each process bites a
/// contiguous run of the subregions; their points near seams are exchanged so that every process resolves the
/// conflicts across seams identically; each meshes its run and sends it to rank 0, which stitches
/// and measures. The mesh on rank 0 is the one generate() makes on one process, byte for byte,
/// for any number of processes and threads (tests/parallel/mpi_test.sh).
///
/// Call it on every process of `comm` with the same arguments. Rank 0 returns the mesh and its
/// report; the other ranks return a Result with an empty mesh. An error in any process's share is
/// thrown on every process still waiting for it, as the same exception type and message, so no
/// process is left in a collective. What every process does alone (reading the input, the
/// spacing) fails the same way on all of them.
#include <mpi.h>

#include "bitemesh/parallel/generate.hpp"
#include "bitemesh/parallel/partitioned.hpp"

namespace bitemesh::parallel {

Result generate_mpi(MPI_Comm comm, const Domain& domain, const MetricField* metric, const Options& options,
                    const ParallelOptions& parallel = {}, ParallelReport* report = nullptr);

/// The partitioned run (bitemesh/parallel/partitioned.hpp): no process gathers the mesh; each
/// returns its piece, rank 0 every piece's summary too, and the report of the whole mesh by
/// reductions. Errors as generate_mpi()'s.
PartitionedResult generate_partitioned_mpi(MPI_Comm comm, const Domain& domain, const MetricField* metric, const Options& options,
                                           const ParallelOptions& parallel = {}, ParallelReport* report = nullptr);

}  // namespace bitemesh::parallel
