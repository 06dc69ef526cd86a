// SPDX-License-Identifier: BSD-3-Clause
// Tests of the subregions spread over processes (parallel/src/distributed.hpp, the MPI driver's
// logic) without MPI: each "process" is a thread, and a transport over shared memory stands in
// for MPI's. The mesh on rank 0 must be generate()'s, byte for byte, for 1, 2 and 3 processes; the
// other ranks get no mesh; an error in one process's share must reach every process as the same
// exception, so that none is left waiting. (tests/parallel/mpi_test.sh runs the real driver.)
#include <gtest/gtest.h>

#include <algorithm>
#include <barrier>
#include <bit>
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bitemesh/core/error.hpp"
#include "bitemesh/core/fields/metric_field.hpp"
#include "bitemesh/core/fields/metric_presets.hpp"
#include "bitemesh/parallel/detail/bite_partitioned.hpp"
#include "bitemesh/parallel/generate.hpp"
#include "distributed.hpp"
#include "fuzz_triangle.hpp"

namespace bitemesh::parallel {
namespace {

// `ranks` threads exchanging through slots; a barrier before and after each exchange.
class SharedMemory {
 public:
  explicit SharedMemory(int ranks)
      : ranks_(ranks), slots_(static_cast<std::size_t>(ranks)), boxes_(static_cast<std::size_t>(ranks * ranks)), sync_(ranks) {}
  int ranks() const { return ranks_; }
  std::vector<std::vector<std::byte>> exchange(int rank, std::vector<std::byte> mine, bool everyone) {
    slots_[static_cast<std::size_t>(rank)] = std::move(mine);
    sync_.arrive_and_wait();
    std::vector<std::vector<std::byte>> all;
    if (everyone || rank == 0) all = slots_;
    sync_.arrive_and_wait();
    return all;
  }
  std::vector<std::vector<std::byte>> all_to_all(int rank, std::vector<std::vector<std::byte>> to) {
    const auto n = static_cast<std::size_t>(ranks_);
    for (std::size_t r = 0; r < n; ++r) boxes_[static_cast<std::size_t>(rank) * n + r] = std::move(to[r]);
    sync_.arrive_and_wait();
    std::vector<std::vector<std::byte>> from(n);
    for (std::size_t r = 0; r < n; ++r) from[r] = std::move(boxes_[r * n + static_cast<std::size_t>(rank)]);
    sync_.arrive_and_wait();
    return from;
  }

 private:
  int ranks_;
  std::vector<std::vector<std::byte>> slots_;
  std::vector<std::vector<std::byte>> boxes_;  // [from * ranks + to]
  std::barrier<> sync_;
};

class ThreadTransport final : public PartTransport {
 public:
  ThreadTransport(SharedMemory& shared, int rank) : shared_(shared), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return shared_.ranks(); }
  std::vector<std::vector<std::byte>> all_gather(std::vector<std::byte> mine) const override {
    return shared_.exchange(rank_, std::move(mine), true);
  }
  std::vector<std::vector<std::byte>> gather(std::vector<std::byte> mine) const override {
    return shared_.exchange(rank_, std::move(mine), false);
  }
  std::vector<std::vector<std::byte>> all_to_all(std::vector<std::vector<std::byte>> to) const override {
    return shared_.all_to_all(rank_, std::move(to));
  }

 private:
  SharedMemory& shared_;
  int rank_;
};

std::string bytes_of(const Mesh& m) {
  std::string b;
  auto put = [&](const void* p, std::size_t n) { b.append(static_cast<const char*>(p), n); };
  for (const Vec2& v : m.vertices) put(v.data(), 2 * sizeof(double));
  for (const int r : m.vertex_refs) put(&r, sizeof r);
  for (const auto& t : m.t2v) put(t.data(), sizeof t);
  for (const auto& e : m.e2v) put(e.data(), sizeof e);
  for (const int r : m.edge_refs) put(&r, sizeof r);
  for (const std::uint32_t c : m.corners) put(&c, sizeof c);
  return b;
}

struct Ranks {
  std::vector<Result> results;
  std::vector<ParallelReport> reports;
  std::vector<std::exception_ptr> errors;
};

// Runs body(rank, transport) on `ranks` threads, one process each; returns what each threw.
template <class Body>
std::vector<std::exception_ptr> on_ranks(int ranks, Body&& body) {
  SharedMemory shared(ranks);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  for (int rank = 0; rank < ranks; ++rank)
    threads.emplace_back([&, rank] {
      try {
        const ThreadTransport transport(shared, rank);
        body(static_cast<std::size_t>(rank), transport);
      } catch (...) {
        errors[static_cast<std::size_t>(rank)] = std::current_exception();
      }
    });
  for (std::thread& t : threads) t.join();
  return errors;
}

// Rank r meshes domains[r] (the same domain for all, but in the test of disagreeing processes).
Ranks run_ranks(const std::vector<Domain>& domains, const MetricField* metric, const Options& o, const ParallelOptions& po) {
  Ranks run;
  run.results.resize(domains.size());
  run.reports.resize(domains.size());
  run.errors = on_ranks(static_cast<int>(domains.size()), [&](std::size_t i, const PartTransport& transport) {
    run.results[i] = generate_distributed(domains[i], metric, o, po, &run.reports[i], &transport);
  });
  return run;
}
Ranks run_ranks(int ranks, const Domain& d, const MetricField* metric, const Options& o, const ParallelOptions& po) {
  return run_ranks(std::vector<Domain>(static_cast<std::size_t>(ranks), d), metric, o, po);
}

std::string message_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const BudgetExceeded& x) {
    return std::string("BudgetExceeded: ") + x.what();
  } catch (const InvalidInput& x) {
    return std::string("InvalidInput: ") + x.what();
  } catch (const std::exception& x) {
    return std::string("other: ") + x.what();
  }
}

struct Case {
  const char* domain;
  const char* metric;
  int parts;
};
// Three cases: an anisotropic square, the airfoil's wall layer, the annulus (a hole).
constexpr Case kCases[] = {{"square", "aniso", 5}, {"naca0012", "wall", 6}, {"annulus", "wall", 4}};

// A case's domain, metric and options (1 thread, its part count).
struct CaseProblem {
  Domain d;
  std::unique_ptr<MetricField> metric;
  Options o;
  ParallelOptions po;
  explicit CaseProblem(const Case& c) : d(builtin_domain(c.domain)), metric(builtin_metric(c.metric, d)) {
    po.threads = 1;
    po.partition.parts = c.parts;
  }
};

TEST(Distributed, RankZeroHasTheSingleProcessMesh) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.domain) + " / " + c.metric);
    const CaseProblem setup(c);
    const Domain& d = setup.d;
    const auto& metric = setup.metric;
    const Options& o = setup.o;
    const ParallelOptions& po = setup.po;
    ParallelReport single_report;
    const Result single = generate(d, metric.get(), o, po, &single_report);
    ASSERT_EQ(single_report.parts, c.parts);
    const std::string reference = bytes_of(single.mesh);
    for (const int ranks : {1, 2, 3}) {
      SCOPED_TRACE(std::to_string(ranks) + " processes");
      const Ranks run = run_ranks(ranks, d, metric.get(), o, po);
      for (const auto& e : run.errors) ASSERT_FALSE(e) << message_of(e);
      EXPECT_TRUE(bytes_of(run.results[0].mesh) == reference) << "rank 0 has another mesh";
      EXPECT_EQ(run.results[0].quality.q_min, single.quality.q_min);
      EXPECT_EQ(run.results[0].quality.edges_in_range, single.quality.edges_in_range);
      EXPECT_EQ(run.reports[0].processes, ranks);
      ASSERT_EQ(run.reports[0].part.size(), single_report.part.size());
      for (std::size_t p = 0; p < single_report.part.size(); ++p) {
        EXPECT_EQ(run.reports[0].part[p].points, single_report.part[p].points) << "part " << p;
        EXPECT_EQ(run.reports[0].part[p].triangles, single_report.part[p].triangles) << "part " << p;
      }
      EXPECT_EQ(run.results[0].biting.interior, single.biting.interior);  // the parts' stats travel too
      for (int rank = 1; rank < ranks; ++rank) EXPECT_TRUE(run.results[static_cast<std::size_t>(rank)].mesh.t2v.empty());
    }
  }
}

// Points that a subregion bit inside an earlier one's ellipse across a seam are dropped by every
// process alike, though each holds only the others' points near seams (Piece::remote): the
// pipeline fuzzer's triangle, whose last part loses a point on a boundary segment.
TEST(Distributed, PointsDroppedAcrossSeamsAreTheSingleProcessOnes) {
  const Domain d = test::fuzz_triangle();
  const FunctionField iso = test::fuzz_triangle_metric();
  Options o;
  ParallelOptions po;
  po.threads = 1;
  po.min_parallel_vertices = 0;
  po.partition.parts = 3;
  ParallelReport single_report;
  const Result single = generate(d, &iso, o, po, &single_report);
  ASSERT_GE(single_report.dropped, 1u);  // else this case no longer tests the exchange
  for (const int ranks : {2, 3}) {
    SCOPED_TRACE(std::to_string(ranks) + " processes");
    const Ranks run = run_ranks(ranks, d, &iso, o, po);
    for (const auto& e : run.errors) ASSERT_FALSE(e) << message_of(e);
    EXPECT_EQ(run.reports[0].dropped, single_report.dropped);
    EXPECT_TRUE(bytes_of(run.results[0].mesh) == bytes_of(single.mesh)) << "rank 0 has another mesh";
  }
}

struct Pieces {
  std::vector<PartitionedResult> results;
  std::vector<std::exception_ptr> errors;
};

Pieces run_partitioned(int ranks, const Domain& d, const MetricField* metric, const Options& o, const ParallelOptions& po) {
  Pieces run;
  run.results.resize(static_cast<std::size_t>(ranks));
  run.errors = on_ranks(ranks, [&](std::size_t i, const PartTransport& transport) {
    run.results[i] = generate_partitioned(d, metric, o, po, nullptr, transport);
  });
  return run;
}

// The partitioned output (no process gathers the mesh): the pieces, put together by their ids,
// are the single-process mesh byte for byte, whatever the number of processes; each piece holds
// only its share; every vertex a piece uses beyond its own range is listed, by increasing id.
// (2 to 4 processes; mpirun -n 1 is in mpi_test.sh.)
TEST(Distributed, PartitionedPiecesMakeTheSingleProcessMesh) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.domain) + " / " + c.metric);
    const CaseProblem setup(c);
    const Domain& d = setup.d;
    const auto& metric = setup.metric;
    const Options& o = setup.o;
    const ParallelOptions& po = setup.po;
    const Result single = generate(d, metric.get(), o, po);
    const std::string reference = bytes_of(single.mesh);
    for (const int ranks : {2, 3, 4}) {
      SCOPED_TRACE(std::to_string(ranks) + " processes");
      Pieces run = run_partitioned(ranks, d, metric.get(), o, po);
      for (const auto& e : run.errors) ASSERT_FALSE(e) << message_of(e);
      const PartitionedResult& root = run.results[0];
      ASSERT_EQ(root.pieces.size(), static_cast<std::size_t>(ranks));
      EXPECT_EQ(root.vertices, single.mesh.vertices.size());
      EXPECT_EQ(root.triangles, single.mesh.t2v.size());
      // The report by reductions: rank 0's is the one-process report, to the bit, and each
      // piece's per-triangle measures are the one-process values of its triangles.
      for (const auto& [mine, theirs] : {std::pair{&root.result.quality, &single.quality},
                                         std::pair{&root.result.spacing_quality, &single.spacing_quality}}) {
        EXPECT_EQ(mine->text(), theirs->text());
        for (const auto member : {&QualityReport::q_mean, &QualityReport::q_min, &QualityReport::length_mean,
                                  &QualityReport::nonconformity_mean, &QualityReport::efficiency_index,
                                  &QualityReport::ideal_triangles, &QualityReport::min_angle_deg})
          EXPECT_EQ(std::bit_cast<std::uint64_t>(mine->*member), std::bit_cast<std::uint64_t>(theirs->*member));
        EXPECT_EQ(mine->edges, theirs->edges);
        EXPECT_EQ(mine->length_histogram, theirs->length_histogram);
      }
      EXPECT_EQ(root.result.flips.flips, single.flips.flips);
      EXPECT_EQ(root.result.flips.interior_edges, single.flips.interior_edges);
      EXPECT_EQ(root.result.flips.rho_delaunay_edges, single.flips.rho_delaunay_edges);
      EXPECT_EQ(root.result.smoothing.moves, single.smoothing.moves);
      EXPECT_EQ(root.result.gap_points, single.gap_points);
      EXPECT_EQ(root.result.collapsed_points, single.collapsed_points);
      for (const PartitionedResult& r : run.results) {
        const auto first = static_cast<std::ptrdiff_t>(r.piece.first_triangle);
        const auto n = static_cast<std::ptrdiff_t>(r.piece.mesh.t2v.size());
        EXPECT_TRUE(std::equal(r.result.quality.quality.begin(), r.result.quality.quality.end(),
                               single.quality.quality.begin() + first, single.quality.quality.begin() + first + n));
        EXPECT_EQ(r.result.quality.quality.size(), r.piece.mesh.t2v.size());
      }
      std::vector<MeshPiece> pieces;
      std::size_t triangles = 0;
      for (PartitionedResult& r : run.results) {
        EXPECT_TRUE(std::is_sorted(r.piece.other_vertices.begin(), r.piece.other_vertices.end()));
        EXPECT_EQ(r.piece.mesh.vertices.size(), r.piece.own_vertices + r.piece.other_vertices.size());
        if (ranks > 1) {
          EXPECT_LT(r.piece.mesh.t2v.size(), single.mesh.t2v.size());
        }
        triangles += r.piece.mesh.t2v.size();
        pieces.push_back(std::move(r.piece));
      }
      EXPECT_EQ(triangles, single.mesh.t2v.size());
      const Mesh whole = assemble_pieces(root, std::move(pieces));
      EXPECT_TRUE(bytes_of(whole) == reference) << "the pieces make another mesh";
      EXPECT_EQ(whole.required_vertices, single.mesh.required_vertices);
      EXPECT_EQ(whole.triangle_refs, single.mesh.triangle_refs);
    }
  }
}

TEST(Distributed, AFailureInOneShareReachesEveryProcess) {
  // The point budget runs out in the largest subregions only: some processes' shares fail and
  // others do not. Every process must throw, the same type with the same message.
  const Domain d = builtin_domain("naca0012");
  const auto metric = builtin_metric("wall", d);
  Options o;
  ParallelOptions po;
  po.threads = 1;
  po.partition.parts = 8;
  const PreparedDomain prepared = prepare(d, metric.get(), o.prepare, o.spacing, o.bite.boundary_length);
  const ControlSpacing spacing(prepared.domain, metric.get(), o.spacing);
  const PartitionedPacking pp = bite_partitioned(prepared.domain, spacing, o, po);
  std::size_t largest = 0;
  for (std::size_t k = 0; k < pp.parts.size(); ++k) largest = std::max(largest, pp.parts[k].size() - pp.fixed[k].size());
  o.bite.max_points = pp.protection.size() + largest * 9 / 10;
  std::size_t failing = 0;
  for (std::size_t k = 0; k < pp.parts.size(); ++k) failing += pp.parts[k].size() - pp.fixed[k].size() > largest * 9 / 10;
  ASSERT_GE(failing, 1u);
  ASSERT_LT(failing, pp.parts.size());  // so that some shares succeed
  for (const int ranks : {2, 3}) {
    SCOPED_TRACE(std::to_string(ranks) + " processes");
    const Ranks run = run_ranks(ranks, d, metric.get(), o, po);
    for (int rank = 0; rank < ranks; ++rank) {
      const auto& e = run.errors[static_cast<std::size_t>(rank)];
      ASSERT_TRUE(e) << "rank " << rank << " did not fail";
      EXPECT_EQ(message_of(e), message_of(run.errors[0])) << "rank " << rank;
    }
    EXPECT_EQ(message_of(run.errors[0]).rfind("BudgetExceeded: ", 0), 0u) << message_of(run.errors[0]);
  }
}

// Processes that computed different seams (here: one was given an airfoil vertex moved by 1e-9,
// as a machine whose libm rounds otherwise might compute) must refuse together, not stitch
// subregions bitten around different points, and not leave one waiting.
TEST(Distributed, ProcessesThatDisagreeOnTheSeamsRefuse) {
  const Domain d = builtin_domain("naca0012");
  const auto metric = builtin_metric("wall", d);
  Options o;
  ParallelOptions po;
  po.threads = 1;
  po.partition.parts = 4;
  Domain moved = d;
  moved.vertices[moved.vertices.size() - 3] += Vec2(1e-9, 0.0);
  const Ranks run = run_ranks({d, moved}, metric.get(), o, po);
  for (std::size_t rank = 0; rank < 2; ++rank) {
    ASSERT_TRUE(run.errors[rank]) << "rank " << rank << " did not refuse";
    EXPECT_NE(message_of(run.errors[rank]).find("computed different seams"), std::string::npos) << message_of(run.errors[rank]);
  }
}

}  // namespace
}  // namespace bitemesh::parallel
