// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The MPI driver's exchanges (distributed.hpp's PartTransport): the subregions spread over
// processes, each process's points near seams sent to every other, its meshes to rank 0, and a failure in
// any share carried to every process that waits for it. Private to parallel/.
#include <cstddef>
#include <functional>
#include <vector>

#include "arena.hpp"
#include "bitemesh/parallel/partition.hpp"
#include "distributed.hpp"
#include "subregions.hpp"

namespace bitemesh::parallel {

// The process that holds subregion p of k when they are spread over `ranks` processes:
// contiguous runs, in subregion order (the parts have about equal estimated counts), the same on
// every process.
int owner(std::size_t p, std::size_t k, int ranks);
// The subregions of process `rank`, in order.
std::vector<std::size_t> share(std::size_t k, int ranks, int rank);

using PartTask = std::function<void(std::size_t)>;

// Step 4's biting, spread over processes: this one bites its share on `arena` (bite_one(p)), then
// every process receives every other's points near seams (Piece::remote), which is all that
// Subregions::resolve_conflicts() reads of them; the packings stay where they were bitten. A
// failure anywhere is thrown on every process as the error of the lowest failing rank; processes
// that computed different seams are refused.
void exchange_packings(const Arena& arena, const PartTransport& t, const Partition& part, Subregions& sub,
                       const PartTask& bite_one);

// Step 4's meshing in a partitioned run: this one meshes its share (mesh_one(p)) and keeps it;
// every process gets every subregion's vertex and triangle counts (Piece::vertices, triangles),
// from which each numbers its share within the whole mesh. A failure anywhere is thrown on every
// process as the lowest failing rank's.
void mesh_and_count(const Arena& arena, const PartTransport& t, Subregions& sub, const PartTask& mesh_one);

// Step 4's meshing, spread over processes: this one meshes its share (mesh_one(p)) and sends it to
// rank 0. True on rank 0, which then holds every subregion's mesh; false elsewhere. A failure is
// thrown on rank 0 as the lowest failing rank's, and on the process where it happened.
bool gather_meshes(const Arena& arena, const PartTransport& t, Subregions& sub, const PartTask& mesh_one);

}  // namespace bitemesh::parallel
