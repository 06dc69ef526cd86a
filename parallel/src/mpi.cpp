// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/parallel/mpi.hpp"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <new>
#include <string>

#include "bitemesh/core/error.hpp"
#include "distributed.hpp"

namespace bitemesh::parallel {
namespace {

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int n = 0;
    MPI_Error_string(rc, text, &n);
    throw Error(std::string("MPI: ") + what + " failed: " + std::string(text, static_cast<std::size_t>(n)));
  }
}

// Messages go in pieces of at most 1 GiB: MPI counts are int, and a subregion's mesh of 10^7
// triangles is about 0.9 GB.
constexpr std::size_t kPiece = std::size_t{1} << 30;

class MpiTransport final : public PartTransport {
 public:
  explicit MpiTransport(MPI_Comm comm) : comm_(comm) {
    check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  // Each rank in turn broadcasts its message (size first, then the bytes in pieces).
  std::vector<std::vector<std::byte>> all_gather(std::vector<std::byte> mine) const override {
    std::vector<std::vector<std::byte>> all(static_cast<std::size_t>(size_));
    for (int root = 0; root < size_; ++root) {
      std::vector<std::byte>& m = all[static_cast<std::size_t>(root)];
      if (root == rank_) m = std::move(mine);
      std::uint64_t n = m.size();
      check(MPI_Bcast(&n, 1, MPI_UINT64_T, root, comm_), "MPI_Bcast");
      m.resize(n);
      for (std::size_t at = 0; at < n; at += kPiece) {
        const int count = static_cast<int>(std::min<std::size_t>(kPiece, n - at));
        check(MPI_Bcast(m.data() + at, count, MPI_BYTE, root, comm_), "MPI_Bcast");
      }
    }
    return all;
  }

  // The sizes by MPI_Alltoall, then every message in pieces, received into place (non-blocking
  // sends and receives, waited for together, so no pair of processes waits on the other).
  std::vector<std::vector<std::byte>> all_to_all(std::vector<std::vector<std::byte>> to) const override {
    constexpr int kTag = 3;
    const auto n = static_cast<std::size_t>(size_);
    if (to.size() != n) throw Error("MPI: all_to_all needs one message per process");
    std::vector<std::uint64_t> out_sizes(n), in_sizes(n);
    for (std::size_t r = 0; r < n; ++r) out_sizes[r] = to[r].size();
    check(MPI_Alltoall(out_sizes.data(), 1, MPI_UINT64_T, in_sizes.data(), 1, MPI_UINT64_T, comm_), "MPI_Alltoall");
    std::vector<std::vector<std::byte>> from(n);
    std::vector<MPI_Request> requests;
    for (std::size_t r = 0; r < n; ++r) {
      if (static_cast<int>(r) == rank_) continue;
      from[r].resize(in_sizes[r]);
      for (std::size_t at = 0; at < in_sizes[r]; at += kPiece) {
        requests.emplace_back();
        check(MPI_Irecv(from[r].data() + at, static_cast<int>(std::min<std::size_t>(kPiece, in_sizes[r] - at)), MPI_BYTE,
                        static_cast<int>(r), kTag, comm_, &requests.back()),
              "MPI_Irecv");
      }
    }
    for (std::size_t r = 0; r < n; ++r) {
      if (static_cast<int>(r) == rank_) continue;
      for (std::size_t at = 0; at < out_sizes[r]; at += kPiece) {
        requests.emplace_back();
        check(MPI_Isend(to[r].data() + at, static_cast<int>(std::min<std::size_t>(kPiece, out_sizes[r] - at)), MPI_BYTE,
                        static_cast<int>(r), kTag, comm_, &requests.back()),
              "MPI_Isend");
      }
    }
    check(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
    from[static_cast<std::size_t>(rank_)] = std::move(to[static_cast<std::size_t>(rank_)]);
    return from;
  }

  // Rank 0 receives from rank 1, 2, ... in order.
  std::vector<std::vector<std::byte>> gather(std::vector<std::byte> mine) const override {
    constexpr int kSizeTag = 1, kDataTag = 2;
    if (rank_ != 0) {
      const std::uint64_t n = mine.size();
      check(MPI_Send(&n, 1, MPI_UINT64_T, 0, kSizeTag, comm_), "MPI_Send");
      for (std::size_t at = 0; at < n; at += kPiece)
        check(MPI_Send(mine.data() + at, static_cast<int>(std::min<std::size_t>(kPiece, n - at)), MPI_BYTE, 0, kDataTag, comm_),
              "MPI_Send");
      return {};
    }
    std::vector<std::vector<std::byte>> all(static_cast<std::size_t>(size_));
    all[0] = std::move(mine);
    for (int from = 1; from < size_; ++from) {
      std::uint64_t n = 0;
      check(MPI_Recv(&n, 1, MPI_UINT64_T, from, kSizeTag, comm_, MPI_STATUS_IGNORE), "MPI_Recv");
      std::vector<std::byte>& m = all[static_cast<std::size_t>(from)];
      m.resize(n);
      for (std::size_t at = 0; at < n; at += kPiece)
        check(MPI_Recv(m.data() + at, static_cast<int>(std::min<std::size_t>(kPiece, n - at)), MPI_BYTE, from, kDataTag, comm_,
                       MPI_STATUS_IGNORE),
              "MPI_Recv");
    }
    return all;
  }

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
};

// Runs `run`, and stops every process of comm where it fails in a way that only this process
// may know: a bug (InternalError) or memory running out in its share. The others would wait for
// it in their next collective forever (seen: an InternalError on one of 4 processes in the
// partitioned stitch left three in MPI_Bcast). Errors of the input are raised alike on every
// process, or carried to all of them (the shares' Failure), and are thrown as they are.
template <class Run>
auto or_abort(MPI_Comm comm, Run&& run) {
  auto stop = [&](const char* kind, const char* what, ErrorKind k) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    std::fprintf(stderr, "bitemesh: process %d: %s: %s; stopping every process\n", rank, kind, what);
    std::fflush(stderr);
    MPI_Abort(comm, exit_code(k));
  };
  try {
    return run();
  } catch (const InternalError& e) {
    stop("internal error (a bug: please report it)", e.what(), ErrorKind::kInternal);
    throw;
  } catch (const std::bad_alloc&) {
    stop("out of memory", "std::bad_alloc", ErrorKind::kMemory);
    throw;
  }
}

}  // namespace

Result generate_mpi(MPI_Comm comm, const Domain& domain, const MetricField* metric, const Options& options,
                    const ParallelOptions& parallel, ParallelReport* report) {
  const MpiTransport transport(comm);
  return or_abort(comm, [&] { return generate_distributed(domain, metric, options, parallel, report, &transport); });
}

PartitionedResult generate_partitioned_mpi(MPI_Comm comm, const Domain& domain, const MetricField* metric, const Options& options,
                                           const ParallelOptions& parallel, ParallelReport* report) {
  const MpiTransport transport(comm);
  return or_abort(comm, [&] { return generate_partitioned(domain, metric, options, parallel, report, transport); });
}

}  // namespace bitemesh::parallel
