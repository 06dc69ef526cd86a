// SPDX-License-Identifier: BSD-3-Clause
// The MPI driver's exchanges (exchange.hpp).
#include "exchange.hpp"

#include <cstring>
#include <string>

#include "bitemesh/core/error.hpp"
#include "wire.hpp"

namespace bitemesh::parallel {
namespace {

// Runs task(p) for this process's share on the arena; what it threw, captured for the others.
Failure run_share(const Arena& arena, const std::vector<std::size_t>& mine, const PartTask& task) {
  try {
    arena.run(mine.size(), [&](std::size_t i) { task(mine[i]); });
  } catch (...) {
    return classify(std::current_exception());
  }
  return {};
}

// Every process also sends a hash of what it computed alone: the partitioned domain's vertices and
// the protection points with their metrics. On one machine (one CPU model, one libm) they agree to
// the bit. Across unlike machines glibc's libm can take other code paths for sin, cos and atan2
// (the CPU's features pick them), and then the seams may differ: the processes would stitch
// subregions bitten around different seam points. That is refused with a message, not meshed.
std::uint64_t shared_state_hash(const Partition& part, const Packing& guard) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bits
  auto add = [&](const double* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint64_t b;
      std::memcpy(&b, v + i, sizeof b);
      for (int byte = 0; byte < 8; ++byte) h = (h ^ ((b >> (8 * byte)) & 0xffu)) * 1099511628211ull;
    }
  };
  for (const Vec2& v : part.domain.vertices) add(v.data(), 2);
  for (const Vec2& x : guard.points) add(x.data(), 2);
  for (const Metric& m : guard.metrics) add(m.data(), 4);
  return h;
}

// Meshes this process's share; the others' packings, spent by resolve_conflicts(), are freed.
Failure mesh_share(const Arena& arena, const PartTransport& t, Subregions& sub, const std::vector<std::size_t>& mine,
                   const PartTask& mesh_one) {
  const std::size_t k = sub.pieces.size();
  for (std::size_t p = 0; p < k; ++p)
    if (owner(p, k, t.size()) != t.rank()) sub.pieces[p].packing = Packing{};
  return run_share(arena, mine, mesh_one);
}

}  // namespace

int owner(std::size_t p, std::size_t k, int ranks) { return static_cast<int>(p * static_cast<std::size_t>(ranks) / k); }
std::vector<std::size_t> share(std::size_t k, int ranks, int rank) {
  std::vector<std::size_t> out;
  for (std::size_t p = 0; p < k; ++p)
    if (owner(p, k, ranks) == rank) out.push_back(p);
  return out;
}

void exchange_packings(const Arena& arena, const PartTransport& t, const Partition& part, Subregions& sub,
                       const PartTask& bite_one) {
  const std::size_t k = sub.pieces.size();
  const std::vector<std::size_t> mine = share(k, t.size(), t.rank());
  const Failure failed = run_share(arena, mine, bite_one);
  std::vector<std::byte> message;
  wire::Writer w(message);
  const std::uint64_t own_hash = shared_state_hash(part, sub.guard);
  w.value(own_hash);
  wire::write(w, failed);
  if (failed.kind == ErrorKind::kNone)
    for (const std::size_t p : mine) {
      // What resolve_part() reads: the points near seams (a few per cent of the part's), not the
      // packing, which stays here.
      const Piece& pc = sub.pieces[p];
      Packing near;
      for (const std::uint32_t j : pc.near_seam) {
        near.points.push_back(pc.packing.points[j]);
        near.metrics.push_back(pc.packing.metrics[j]);
        near.scale.push_back(pc.packing.scale[j]);
      }
      w.value<std::uint64_t>(p);
      w.array(pc.fixed_global);
      w.value<std::uint64_t>(pc.own_points());
      w.array(near.points);
      w.array(near.metrics);
      w.array(near.scale);
      w.value(pc.stats);
      w.value(pc.bite_seconds);
    }
  const std::vector<std::vector<std::byte>> all = t.all_gather(std::move(message));
  // Each message's header (hash, failure) once, in rank order: a disagreement first, then the
  // lowest failing rank's error, the same on every process.
  std::vector<wire::Reader> readers(all.begin(), all.end());
  std::vector<Failure> failures;
  for (std::size_t rank = 0; rank < readers.size(); ++rank)
    if (readers[rank].value<std::uint64_t>() != own_hash)
      throw Error("the MPI processes computed different seams (process " + std::to_string(rank) +
                  " differs from process " + std::to_string(t.rank()) +
                  "): run them on machines with the same CPU model and the same build");
  for (wire::Reader& rd : readers) failures.push_back(wire::read_failure(rd));
  for (const Failure& f : failures)
    if (f.kind != ErrorKind::kNone) rethrow(f);
  for (int rank = 0; rank < t.size(); ++rank) {
    if (rank == t.rank()) continue;
    wire::Reader& rd = readers[static_cast<std::size_t>(rank)];
    for (const std::size_t p : share(k, t.size(), rank)) {
      if (rd.value<std::uint64_t>() != p) throw InternalError("parallel transport: subregions arrived out of order");
      Piece& pc = sub.pieces[p];
      rd.array(pc.fixed_global);
      pc.remote = true;
      pc.remote_own = rd.value<std::uint64_t>();
      rd.array(pc.packing.points);
      rd.array(pc.packing.metrics);
      rd.array(pc.packing.scale);
      pc.near_seam.resize(pc.packing.points.size());
      for (std::uint32_t j = 0; j < pc.near_seam.size(); ++j) pc.near_seam[j] = j;
      pc.stats = rd.value<BiteStats>();
      pc.bite_seconds = rd.value<double>();
    }
    if (!rd.done()) throw InternalError("parallel transport: a packing message is longer than its subregions");
  }
}

void mesh_and_count(const Arena& arena, const PartTransport& t, Subregions& sub, const PartTask& mesh_one) {
  const std::size_t k = sub.pieces.size();
  const std::vector<std::size_t> mine = share(k, t.size(), t.rank());
  const Failure failed = mesh_share(arena, t, sub, mine, mesh_one);
  std::vector<std::byte> message;
  wire::Writer w(message);
  wire::write(w, failed);
  if (failed.kind == ErrorKind::kNone)
    for (const std::size_t p : mine) {
      const Piece& pc = sub.pieces[p];
      w.value<std::uint64_t>(pc.mesh.mesh.vertices.size());
      w.value<std::uint64_t>(pc.mesh.mesh.t2v.size());
      w.value(pc.seconds);
    }
  const std::vector<std::vector<std::byte>> all = t.all_gather(std::move(message));
  std::vector<wire::Reader> readers(all.begin(), all.end());
  for (wire::Reader& rd : readers) {
    const Failure f = wire::read_failure(rd);
    if (f.kind != ErrorKind::kNone) rethrow(f);
  }
  for (int rank = 0; rank < t.size(); ++rank) {
    wire::Reader& rd = readers[static_cast<std::size_t>(rank)];
    for (const std::size_t p : share(k, t.size(), rank)) {
      Piece& pc = sub.pieces[p];
      pc.vertices = rd.value<std::uint64_t>();
      pc.triangles = rd.value<std::uint64_t>();
      pc.seconds = rd.value<double>();
    }
    if (!rd.done()) throw InternalError("parallel transport: a count message is longer than its subregions");
  }
}

bool gather_meshes(const Arena& arena, const PartTransport& t, Subregions& sub, const PartTask& mesh_one) {
  const std::size_t k = sub.pieces.size();
  const std::vector<std::size_t> mine = share(k, t.size(), t.rank());
  const Failure failed = mesh_share(arena, t, sub, mine, mesh_one);
  std::vector<std::byte> message;
  if (t.rank() != 0) {
    wire::Writer w(message);
    wire::write(w, failed);
    if (failed.kind == ErrorKind::kNone)
      for (const std::size_t p : mine) {
        Piece& pc = sub.pieces[p];
        w.value<std::uint64_t>(p);
        wire::write(w, pc.mesh);
        w.value(pc.seconds);
        pc.mesh = PackingMesh{};
      }
  }
  const std::vector<std::vector<std::byte>> all = t.gather(std::move(message));
  if (t.rank() != 0) {
    if (failed.kind != ErrorKind::kNone) rethrow(failed);
    return false;
  }
  if (failed.kind != ErrorKind::kNone) rethrow(failed);
  for (int rank = 1; rank < t.size(); ++rank) {
    wire::Reader rd(all[static_cast<std::size_t>(rank)]);
    const Failure f = wire::read_failure(rd);
    if (f.kind != ErrorKind::kNone) rethrow(f);
    for (const std::size_t p : share(k, t.size(), rank)) {
      if (rd.value<std::uint64_t>() != p) throw InternalError("parallel transport: subregion meshes arrived out of order");
      Piece& pc = sub.pieces[p];
      wire::read(rd, pc.mesh);
      pc.seconds = rd.value<double>();
    }
    if (!rd.done()) throw InternalError("parallel transport: a mesh message is longer than its subregions");
  }
  return true;
}

}  // namespace bitemesh::parallel
