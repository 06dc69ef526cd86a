// SPDX-License-Identifier: BSD-3-Clause
// Benchmarks of mesh I/O (issue 24): writing and reading Medit .mesh and .sol and Gmsh .msh 4.1
// text files, and binary .meshb and .msh 4.1, of a jittered grid, in MB/s of file (the `MB_per_s` counter, from
// SetBytesProcessed). The files go to a scratch directory under TMPDIR (default /tmp), removed at
// the end. Coordinates are irrational-looking doubles, as a mesher's are: written in full
// precision they are 17-18 characters each, the costly case for both directions.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "bitemesh/core/fields/background_field.hpp"
#include "bitemesh/core/io/medit_io.hpp"
#include "bitemesh/core/io/mesh_formats.hpp"
#include "bitemesh/parallel/generate.hpp"

namespace {

using namespace bitemesh;

// A grid of about `triangles` triangles on the unit square, interior vertices jittered, with
// boundary edges and references.
Mesh jittered_grid(std::int64_t triangles) {
  const int n = std::max(2, static_cast<int>(std::sqrt(static_cast<double>(triangles) / 2.0)));
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const bool edge = i == 0 || j == 0 || i == n || j == n;
      m.vertices.emplace_back((i + (edge ? 0.0 : u(g))) / n, (j + (edge ? 0.0 : u(g))) / n);
      m.vertex_refs.push_back(edge ? 1 : 0);
    }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.t2v.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.t2v.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  m.triangle_refs.assign(m.t2v.size(), 3);
  for (int i = 0; i < n; ++i) {
    m.e2v.push_back({id(i, 0), id(i + 1, 0)});
    m.e2v.push_back({id(n, i), id(n, i + 1)});
    m.e2v.push_back({id(i + 1, n), id(i, n)});
    m.e2v.push_back({id(0, i + 1), id(0, i)});
  }
  m.edge_refs.assign(m.e2v.size(), 2);
  return m;
}

std::vector<Metric> metrics_of(const Mesh& m) {
  std::vector<Metric> out;
  for (const Vec2& p : m.vertices) out.push_back(metric_from_radii(0.01 + 0.1 * p.x(), 0.001 + 0.05 * p.y(), 3.0 * p.x()));
  return out;
}

// A scratch directory for the benchmarks' files, removed at exit.
const std::filesystem::path& scratch() {
  static const struct Dir {
    std::filesystem::path path;
    Dir() {
      const char* tmp = std::getenv("TMPDIR");
      std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/bitemesh_io_bench_XXXXXX";
      if (mkdtemp(pattern.data()) == nullptr) std::abort();
      path = pattern;
    }
    ~Dir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  } dir;
  return dir.path;
}

// GCC 12 warns (-Wrestrict, a false positive) on "a" + std::to_string(n) + "b".
std::filesystem::path file_in_scratch(const char* prefix, std::int64_t n, const char* extension) {
  std::string name = prefix;
  name += std::to_string(n);
  name += extension;
  return scratch() / name;
}

void rate(benchmark::State& state, const std::filesystem::path& file) {
  const auto bytes = static_cast<std::int64_t>(std::filesystem::file_size(file));
  state.SetBytesProcessed(state.iterations() * bytes);
  state.counters["MB_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * bytes) / 1e6, benchmark::Counter::kIsRate);
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
}

// 10^5 and 10^6 elements; 10^7 too with BITEMESH_BENCH_LARGE=1 (out of the CI smoke run: each
// 10^7 case writes a file of about 0.5 GB and takes seconds).
bool large() {
  const char* e = std::getenv("BITEMESH_BENCH_LARGE");
  return e && *e == '1';
}
void io_sizes(benchmark::internal::Benchmark* b) {
  b->Arg(100000)->Arg(1000000);
  if (large()) b->Arg(10000000);
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

void BM_WriteMedit(benchmark::State& state) {
  const Mesh m = jittered_grid(state.range(0));
  const auto file = file_in_scratch("w", state.range(0), ".mesh");
  for (auto _ : state) write_medit_mesh(m, file.string());
  rate(state, file);
}
BENCHMARK(BM_WriteMedit)->Apply(io_sizes);

void BM_ReadMedit(benchmark::State& state) {
  const auto file = file_in_scratch("r", state.range(0), ".mesh");
  write_medit_mesh(jittered_grid(state.range(0)), file.string());
  for (auto _ : state) benchmark::DoNotOptimize(read_medit_mesh(file.string()));
  rate(state, file);
}
BENCHMARK(BM_ReadMedit)->Apply(io_sizes);

void BM_WriteSol(benchmark::State& state) {
  const std::vector<Metric> metrics = metrics_of(jittered_grid(state.range(0)));
  const auto file = file_in_scratch("w", state.range(0), ".sol");
  for (auto _ : state) write_medit_sol(metrics, file.string());
  rate(state, file);
}
BENCHMARK(BM_WriteSol)->Apply(io_sizes);

void BM_ReadSol(benchmark::State& state) {
  const std::vector<Metric> metrics = metrics_of(jittered_grid(state.range(0)));
  const auto file = file_in_scratch("r", state.range(0), ".sol");
  write_medit_sol(metrics, file.string());
  for (auto _ : state) benchmark::DoNotOptimize(read_medit_sol(file.string(), metrics.size()));
  rate(state, file);
}
BENCHMARK(BM_ReadSol)->Apply(io_sizes);

void BM_WriteGmsh(benchmark::State& state) {
  const Mesh m = jittered_grid(state.range(0));
  const auto file = file_in_scratch("w", state.range(0), ".msh");
  for (auto _ : state) write_gmsh(m, file.string());
  rate(state, file);
}
BENCHMARK(BM_WriteGmsh)->Apply(io_sizes);

void BM_ReadGmsh(benchmark::State& state) {
  const auto file = file_in_scratch("r", state.range(0), ".msh");
  write_gmsh(jittered_grid(state.range(0)), file.string());
  for (auto _ : state) benchmark::DoNotOptimize(read_gmsh(file.string()));
  rate(state, file);
}
BENCHMARK(BM_ReadGmsh)->Apply(io_sizes);

void BM_WriteGmshBinary(benchmark::State& state) {
  const Mesh m = jittered_grid(state.range(0));
  const auto file = file_in_scratch("wb", state.range(0), ".msh");
  for (auto _ : state) write_gmsh(m, file.string(), GmshVersion::k41Binary);
  rate(state, file);
}
BENCHMARK(BM_WriteGmshBinary)->Apply(io_sizes);

void BM_ReadGmshBinary(benchmark::State& state) {
  const auto file = file_in_scratch("rb", state.range(0), ".msh");
  write_gmsh(jittered_grid(state.range(0)), file.string(), GmshVersion::k41Binary);
  for (auto _ : state) benchmark::DoNotOptimize(read_gmsh(file.string()));
  rate(state, file);
}
BENCHMARK(BM_ReadGmshBinary)->Apply(io_sizes);

void BM_WriteMeshb(benchmark::State& state) {
  const Mesh m = jittered_grid(state.range(0));
  const auto file = file_in_scratch("w", state.range(0), ".meshb");
  for (auto _ : state) write_meshb(m, file.string());
  rate(state, file);
}
BENCHMARK(BM_WriteMeshb)->Apply(io_sizes);

void BM_ReadMeshb(benchmark::State& state) {
  const auto file = file_in_scratch("r", state.range(0), ".meshb");
  write_meshb(jittered_grid(state.range(0)), file.string());
  for (auto _ : state) benchmark::DoNotOptimize(read_meshb(file.string()));
  rate(state, file);
}
BENCHMARK(BM_ReadMeshb)->Apply(io_sizes);

// The mmg2d form end to end, in process, on one thread (issue 24: reading plus writing at most 15 %
// of the wall time): a background of range(0) triangles (a jittered grid) with a constant 1:4
// metric at its vertices that asks for range(0) / 2 triangles, written once as .mesh + .sol; each iteration reads them, builds the
// domain and the background field, meshes (parallel::generate, 1 thread), and writes out.mesh and
// out.sol (the metric at the new vertices), as `bitemesh mesh bg.mesh -sol bg.sol -out out.mesh
// --threads 1 -hgrad -1` does. Counters: seconds per phase, and io_share = (read + write) / all.
// With BITEMESH_BENCH_LARGE=1 only (about 10 s an iteration at 2e6 background triangles).
void BM_MmgFormEndToEnd(benchmark::State& state) {
  const auto bg_path = file_in_scratch("e2e", state.range(0), ".mesh");
  const auto sol_path = file_in_scratch("e2e", state.range(0), ".sol");
  const auto out_path = file_in_scratch("e2e_out", state.range(0), ".mesh");
  const auto out_sol = file_in_scratch("e2e_out", state.range(0), ".sol");
  {
    const Mesh bg = jittered_grid(state.range(0));
    // Half as many output triangles as background ones (10^6 on a 10^6-vertex background): the
    // ideal count of radii 4 h and h on the unit square is 1 / (4 h^2) / (sqrt3 / 4) = 1 / (sqrt3 h^2).
    const double h2 = 1.0 / std::sqrt(std::sqrt(3.0) * static_cast<double>(state.range(0)) / 2.0);
    write_medit_mesh(bg, bg_path.string());
    write_medit_sol(std::vector<Metric>(bg.vertices.size(), metric_from_radii(4.0 * h2, h2, 0.5)), sol_path.string());
  }
  double read = 0, setup = 0, mesh = 0, write = 0;
  std::size_t triangles = 0;
  using clock = std::chrono::steady_clock;
  auto since = [](clock::time_point& t) {
    const auto now = clock::now();
    const double s = std::chrono::duration<double>(now - t).count();
    t = now;
    return s;
  };
  for (auto _ : state) {
    auto t = clock::now();
    Mesh bg = read_medit_mesh(bg_path.string());
    std::vector<Metric> metrics = read_medit_sol(sol_path.string(), bg.vertices.size());
    read += since(t);
    const Domain d = domain_from_mesh_boundary(bg);
    const BackgroundMeshField field(std::move(bg), std::move(metrics));
    Options o;
    o.spacing.alpha = 0.0;  // -hgrad -1
    parallel::ParallelOptions po;
    po.threads = 1;
    setup += since(t);
    const Result r = parallel::generate(d, &field, o, po);
    mesh += since(t);
    std::vector<Metric> at(r.mesh.vertices.size());
    field.at_many(r.mesh.vertices, at);
    setup += since(t);
    write_medit_mesh(r.mesh, out_path.string());
    write_medit_sol(at, out_sol.string());
    write += since(t);
    triangles = r.mesh.t2v.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["read_s"] = read / n;
  state.counters["setup_s"] = setup / n;  // the domain, the background field, the metric at the new vertices
  state.counters["mesh_s"] = mesh / n;
  state.counters["write_s"] = write / n;
  state.counters["io_share"] = (read + write) / (read + setup + mesh + write);
  state.counters["triangles"] = static_cast<double>(triangles);
}
const bool end_to_end_registered = large() && benchmark::RegisterBenchmark("BM_MmgFormEndToEnd", BM_MmgFormEndToEnd)
                                                    ->Arg(2000000)
                                                    ->Iterations(1)
                                                    ->Unit(benchmark::kSecond)
                                                    ->UseRealTime() != nullptr;

}  // namespace
