#include "bitemesh/parallel/generate.hpp"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/scalable_allocator.h>
#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>

#include <dlfcn.h>

#include <algorithm>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>

#include "bitemesh/core/cdt.hpp"
#include "bitemesh/core/ellipse.hpp"
#include "bitemesh/core/error.hpp"
#include "bitemesh/core/metric_flips.hpp"
#include "bitemesh/core/storage.hpp"
#include "bitemesh/index/box_tree.hpp"
#include "distributed.hpp"
#include "wire.hpp"

// Built with ThreadSanitizer (gcc defines the first, clang answers the second): see Arena.
#if defined(__SANITIZE_THREAD__)
#define BITEMESH_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define BITEMESH_TSAN 1
#endif
#endif
#ifndef BITEMESH_TSAN
#define BITEMESH_TSAN 0
#endif

namespace bitemesh::parallel {
namespace {

using clock = std::chrono::steady_clock;
constexpr std::uint32_t kNone = Triangulation::kNone;

double seconds_since(clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); }

// Hands memory freed between stages back to the system, so that the next stage's arrays do not
// add to the high-water mark: glibc keeps freed chunks of its thread arenas, and oneTBB's scalable
// allocator (when an executable links its proxy, BITEMESH_SCALABLE_MALLOC) caches freed blocks.
// At 1e6 triangles on 2 threads, with the one-array-at-a-time merge, the peak RSS went 126 -> 115
// MB (glibc) and 180 -> 156 MB (tbbmalloc) (docs/memory.md).
//
// oneTBB's allocator is cleaned only when its proxy has replaced malloc (the proxy library
// defines __TBB_malloc_proxy): otherwise it holds nothing of ours. Unconditionally, the call
// crashed inside libtbbmalloc under ThreadSanitizer when several threads meshed at once (the
// MPI driver's tests run one pipeline per thread), and a program calling generate() from two
// threads would have raced the same way.
void release_free_memory() {
  static const bool tbb_is_malloc = dlsym(RTLD_DEFAULT, "__TBB_malloc_proxy") != nullptr;
  if (tbb_is_malloc) scalable_allocation_command(TBBMALLOC_CLEAN_ALL_BUFFERS, nullptr);
#ifdef __GLIBC__
  malloc_trim(0);
#endif
}

// An exception of one process's share of the subregions, carried to the others (the MPI driver):
// its kind and what rebuilds it there as the same type with the same message.
struct Failure {
  enum Kind : std::uint8_t { kOk, kInvalidMetric, kBudget, kInvalidInput, kInternal, kUndefined, kOther, kMemory };
  std::uint8_t kind = kOk;
  std::string what, reason, file, entity;
  std::uint64_t line = 0;
};
Failure capture(const std::exception_ptr& e) {
  Failure f;
  try {
    std::rethrow_exception(e);
  } catch (const InvalidInput& x) {
    f.kind = dynamic_cast<const InvalidMetric*>(&x)    ? Failure::kInvalidMetric
             : dynamic_cast<const BudgetExceeded*>(&x) ? Failure::kBudget
                                                       : Failure::kInvalidInput;
    f.what = x.what();
    f.reason = x.reason();
    f.file = x.where().file;
    f.line = x.where().line;
    f.entity = x.where().entity;
  } catch (const InternalError& x) {
    f = {Failure::kInternal, x.what(), {}, {}, {}, 0};
  } catch (const UndefinedOperation& x) {
    f = {Failure::kUndefined, x.what(), {}, {}, {}, 0};
  } catch (const std::bad_alloc&) {
    f = {Failure::kMemory, "out of memory", {}, {}, {}, 0};
  } catch (const std::exception& x) {
    f = {Failure::kOther, x.what(), {}, {}, {}, 0};
  } catch (...) {
    f = {Failure::kOther, "unknown exception", {}, {}, {}, 0};
  }
  return f;
}
[[noreturn]] void rethrow(const Failure& f) {
  const InputLocation where{f.file, static_cast<std::size_t>(f.line), f.entity};
  switch (f.kind) {
    case Failure::kInvalidMetric: throw InvalidMetric(f.reason, where);
    case Failure::kBudget: throw BudgetExceeded(f.reason, where);
    case Failure::kInvalidInput: throw InvalidInput(f.reason, where);
    case Failure::kInternal: throw InternalError(f.what);
    case Failure::kUndefined: throw UndefinedOperation(f.what);
    case Failure::kMemory: throw std::bad_alloc();
    default: throw Error(f.what);
  }
}
void write(wire::Writer& w, const Failure& f) {
  w.value(f.kind);
  if (f.kind == Failure::kOk) return;
  w.text(f.what);
  w.text(f.reason);
  w.text(f.file);
  w.value(f.line);
  w.text(f.entity);
}
Failure read_failure(wire::Reader& r) {
  Failure f;
  f.kind = r.value<std::uint8_t>();
  if (f.kind == Failure::kOk) return f;
  f.what = r.text();
  f.reason = r.text();
  f.file = r.text();
  f.line = r.value<std::uint64_t>();
  f.entity = r.text();
  return f;
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

// One subregion: its domain, which protection points it holds, and what it made.
struct Piece {
  Domain domain;
  std::vector<std::uint32_t> vertex_map, segment_map;
  std::vector<std::uint32_t> fixed_global;  // protection point (of the whole packing) of each fixed point
  Packing packing;
  std::vector<std::uint32_t> near_seam, drop;  // own points near a seam; those dropped by resolve_part()
  PackingMesh mesh;
  BiteStats stats;
  double seconds = 0, bite_seconds = 0;
  std::size_t vertices = 0, triangles = 0;  // of its mesh, kept when the merge frees it

  std::size_t own_points() const { return packing.size() - fixed_global.size(); }  // bitten here
};

// {unconstrained interior edges, of which rho-locally-Delaunay} among the edges of the triangles
// of `band` (flags in_band), each once; as metric_flips counts them. Chunks on the executor (the
// counts are integers: any order gives the same sums).
std::array<std::size_t, 2> count_band(const ConstrainedTriangulation& ct, std::span<const Metric> metrics,
                                      std::span<const std::uint32_t> band, std::span<const std::uint8_t> in_band, double rho,
                                      const Executor* executor) {
  constexpr std::size_t kChunk = 2048;
  std::vector<std::array<std::size_t, 2>> partial(chunk_count(band.size(), kChunk), {0, 0});
  for_chunks(executor, band.size(), kChunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    std::array<std::size_t, 2>& n = partial[c];
    for (std::size_t k = b; k < e; ++k) {
      const std::uint32_t t = band[k];
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t u = ct.tri.t2t[t][i];
        if (u == kNone || ct.t2c[t][i] || (in_band[u] && u < t)) continue;
        int j = 0;
        while (ct.tri.t2t[u][j] != t) ++j;
        const std::uint32_t r = ct.tri.t2v[t][i], p = ct.tri.t2v[t][(i + 1) % 3], q = ct.tri.t2v[t][(i + 2) % 3],
                            s = ct.tri.t2v[u][j];
        const Metric avg = 0.25 * (metrics[p] + metrics[q] + metrics[r] + metrics[s]);
        ++n[0];
        n[1] += rho_locally_delaunay(ct.tri.vertices[p], ct.tri.vertices[q], ct.tri.vertices[r], ct.tri.vertices[s], avg, rho);
      }
    }
  });
  std::array<std::size_t, 2> n{0, 0};
  for (const auto& c : partial) n[0] += c[0], n[1] += c[1];
  return n;
}

index::Box box_of(const Vec2& x, const Metric& m, double scale) {
  const Vec2 h = ellipse_half_extents(m, scale);
  return {{x.x() - h.x(), x.y() - h.y()}, {x.x() + h.x(), x.y() + h.y()}};
}

// Steps 3 and 4 of the file comment, shared by generate() and bite_partitioned(): the protection
// of the partitioned domain, and each subregion's biting around its share of it.
class Subregions {
 public:
  Subregions(const Partition& part, const ControlSpacing& spacing, const Options& options)
      : part_(part), spacing_(spacing) {
    bite_ = options.bite;
    bite_.max_points = std::min<std::size_t>(bite_.max_points, static_cast<std::size_t>(4.0 * options.spacing.max_vertices) + 1000);
    bite_.progress = nullptr;
    bite_.dense_segments = part.seam;  // no front will reach a seam: cover it up to its ends
    guard = protect_boundary(part.domain, spacing, bite_);
    bite_.dense_segments.clear();
    point_of_vertex_.assign(part.domain.vertices.size(), kNone);
    for (std::uint32_t i = 0; i < guard.size(); ++i)
      if (guard.kind[i] == PointKind::kVertex) point_of_vertex_[static_cast<std::size_t>(guard.entity[i])] = i;
    pieces.resize(part.parts.size());
    for (std::size_t p = 0; p < pieces.size(); ++p) pieces[p].domain = part_domain(part, p, pieces[p].vertex_map, pieces[p].segment_map);
    // Each subregion also bites around the protection points of its neighbours whose ellipses
    // reach its bounding box (its halo): across a seam's junction, or across a thin hole such as
    // an airfoil's trailing edge, the sequential biter would have seen them too.
    std::vector<index::Box> boxes(guard.size());
    for (std::uint32_t i = 0; i < guard.size(); ++i) boxes[i] = box_of(guard.points[i], guard.metrics[i], guard.scale[i]);
    const index::BoxTree tree(boxes);
    // Only points whose ellipse box meets one of the subregion's segments: the biter takes an
    // ellipse that is far from every segment to be inside the domain.
    halo_.resize(pieces.size());
    std::vector<std::uint32_t> hits;
    for (std::size_t p = 0; p < pieces.size(); ++p) {
      const Domain& d = pieces[p].domain;
      for (const auto& sg : d.segments) {
        const Vec2 &a = d.vertices[sg[0]], &b = d.vertices[sg[1]];
        hits.clear();
        tree.query_box({{std::min(a.x(), b.x()), std::min(a.y(), b.y())}, {std::max(a.x(), b.x()), std::max(a.y(), b.y())}}, hits);
        halo_[p].insert(halo_[p].end(), hits.begin(), hits.end());
      }
      std::sort(halo_[p].begin(), halo_[p].end());
      halo_[p].erase(std::unique(halo_[p].begin(), halo_[p].end()), halo_[p].end());
    }
    // The budget: what protection left, for each subregion; their sum is checked after biting.
    bite_.boundary_given = true;
    if (guard.size() >= bite_.max_points)
      throw BudgetExceeded("the boundary and seams alone need " + std::to_string(guard.size()) + " points, over the limit of " +
                               std::to_string(bite_.max_points),
                           {part.domain.source, 0, ""});
    bite_.max_points -= guard.size();
  }

  // Bites subregion p into pieces[p].packing. Touches pieces[p] only, so tasks may run it
  // concurrently.
  void bite_piece(std::size_t p) {
    Piece& pc = pieces[p];
    std::vector<FixedPoint> fixed;
    pc.fixed_global.clear();
    for (std::uint32_t v = 0; v < pc.vertex_map.size(); ++v) {
      const std::uint32_t g = point_of_vertex_[pc.vertex_map[v]];
      if (g == kNone) continue;  // a loose vertex outside the domain (none reach a part)
      fixed.push_back({guard.points[g], guard.metrics[g], guard.scale[g], -1, static_cast<std::int32_t>(v)});
      pc.fixed_global.push_back(g);
    }
    for (std::uint32_t j = 0; j < pc.segment_map.size(); ++j) {
      const std::uint32_t s = pc.segment_map[j];
      for (std::uint32_t c = guard.chain_offsets[s] + 1; c + 1 < guard.chain_offsets[s + 1]; ++c) {
        const std::uint32_t g = guard.chain_points[c];
        fixed.push_back({guard.points[g], guard.metrics[g], guard.scale[g], static_cast<std::int32_t>(j), -1});
        pc.fixed_global.push_back(g);
      }
    }
    // The halo: protection points near it that are not its own (sorted, so the order is fixed).
    std::vector<std::uint32_t> own(pc.fixed_global);
    std::sort(own.begin(), own.end());
    for (const std::uint32_t g : halo_[p]) {
      if (std::binary_search(own.begin(), own.end(), g)) continue;
      fixed.push_back({guard.points[g], guard.metrics[g], guard.scale[g], -1, -1});
      pc.fixed_global.push_back(g);
    }
    BiteOptions options = bite_;
    options.frozen_segments = frozen(p);
    pc.packing = bite(pc.domain, spacing_, options, fixed);
    pc.stats = pc.packing.stats;
    // Its own points whose ellipse box meets one of its seams: the only ones that can conflict
    // with a neighbour's.
    std::vector<index::Box> seam_boxes;
    for (std::uint32_t j = 0; j < pc.segment_map.size(); ++j) {
      if (!part_.seam[pc.segment_map[j]]) continue;
      const Vec2 &a = pc.domain.vertices[pc.domain.segments[j][0]], &b = pc.domain.vertices[pc.domain.segments[j][1]];
      seam_boxes.push_back({{std::min(a.x(), b.x()), std::min(a.y(), b.y())}, {std::max(a.x(), b.x()), std::max(a.y(), b.y())}});
    }
    pc.near_seam.clear();
    if (seam_boxes.empty()) return;
    const index::BoxTree seams(seam_boxes);
    std::vector<std::uint32_t> hits;
    for (auto i = static_cast<std::uint32_t>(pc.fixed_global.size()); i < pc.packing.size(); ++i) {
      hits.clear();
      seams.query_box(box_of(pc.packing.points[i], pc.packing.metrics[i], pc.packing.scale[i]), hits);
      if (!hits.empty()) pc.near_seam.push_back(i);
    }
  }

  // The union of the subregions' packings must be a packing in the order protection, part 0,
  // part 1, ...: a point of part B inside the ellipse of a point of an earlier part A (possible
  // where a seam's protection leaves a gap, so that both fronts reach it) is dropped, B's biting
  // having placed it without knowing A's. Only points near seams can conflict. resolve_part(p)
  // takes part p, once it is bitten and parts 0..p-1 are resolved: its points near seams are
  // looked up among the kept ones of the earlier parts (copies: an earlier part's packing may be
  // in its meshing task by then), dropped or kept, and its packing compacted. Depends on the
  // packings alone, so it is deterministic. Returns the number of points dropped from part p.
  std::size_t resolve_part(std::size_t p) {
    if (p != resolved_parts_) throw InternalError("subregions resolved out of order");
    ++resolved_parts_;
    Piece& pc = pieces[p];
    Packing& pk = pc.packing;
    pc.drop.clear();
    std::vector<std::uint32_t> hits;
    for (const std::uint32_t j : pc.near_seam) {
      const Vec2& x = pk.points[j];
      hits.clear();
      kept_near_.query_point(x.x(), x.y(), hits);
      const bool conflict = std::any_of(hits.begin(), hits.end(),
                                        [&](std::uint32_t m) { return ellipse_level(kept_ellipses_[m], x) < 1.0 - 1e-10; });
      if (conflict) pc.drop.push_back(j);
    }
    // Part p's kept points near seams, for the later parts (within p they are a packing).
    std::size_t d = 0;
    for (const std::uint32_t j : pc.near_seam) {
      if (d < pc.drop.size() && pc.drop[d] == j) {
        ++d;
        continue;
      }
      const auto id = static_cast<std::uint32_t>(kept_ellipses_.size());
      kept_ellipses_.push_back(pk.ellipse(j));
      kept_near_.insert(id, box_of(pk.points[j], pk.metrics[j], pk.scale[j]));
    }
    if (!pc.drop.empty()) compact(pc);
    return pc.drop.size();
  }

  // resolve_part() for every part in order (all of them bitten).
  std::size_t resolve_conflicts() {
    std::size_t count = 0;
    for (std::size_t p = resolved_parts_; p < pieces.size(); ++p) count += resolve_part(p);
    return count;
  }

  // Removes pc.drop (own points, after the fixed ones) from pc's packing.
  static void compact(Piece& pc) {
    Packing& pk = pc.packing;
    // Old index -> new, kDropped for a dropped point. The segment chains hold indices too: a dropped
    // point on a segment leaves its chain, and every later index moves down (the pipeline fuzzer
    // found a mesh that lost part of a boundary segment when the chains kept the old indices).
    constexpr std::uint32_t kDropped = 0xffffffffu;
    std::vector<std::uint32_t> renumber(pk.size());
    std::size_t w = pc.drop.front(), d = 0;
    for (std::size_t i = 0; i < w; ++i) renumber[i] = static_cast<std::uint32_t>(i);
    for (std::size_t i = w; i < pk.size(); ++i) {
      if (d < pc.drop.size() && pc.drop[d] == i) {
        ++d;
        renumber[i] = kDropped;
        continue;
      }
      renumber[i] = static_cast<std::uint32_t>(w);
      pk.points[w] = pk.points[i];
      pk.metrics[w] = pk.metrics[i];
      pk.scale[w] = pk.scale[i];
      pk.kind[w] = pk.kind[i];
      pk.entity[w] = pk.entity[i];
      ++w;
    }
    pk.points.resize(w);
    pk.metrics.resize(w);
    pk.scale.resize(w);
    pk.kind.resize(w);
    pk.entity.resize(w);
    std::size_t c = 0;
    for (std::size_t seg = 0; seg + 1 < pk.chain_offsets.size(); ++seg) {
      const std::uint32_t begin = pk.chain_offsets[seg], end = pk.chain_offsets[seg + 1];
      pk.chain_offsets[seg] = static_cast<std::uint32_t>(c);
      for (std::uint32_t k = begin; k < end; ++k)
        if (renumber[pk.chain_points[k]] != kDropped) pk.chain_points[c++] = renumber[pk.chain_points[k]];
    }
    if (!pk.chain_offsets.empty()) pk.chain_offsets.back() = static_cast<std::uint32_t>(c);
    pk.chain_points.resize(c);
  }

  // Per segment of subregion p: 1 for a seam, on which it may add no point.
  std::vector<std::uint8_t> frozen(std::size_t p) const {
    std::vector<std::uint8_t> f;
    for (const std::uint32_t s : pieces[p].segment_map) f.push_back(part_.seam[s]);
    return f;
  }

  void check_total(std::size_t own_points) const {
    if (own_points > bite_.max_points)  // the limit less the protection points
      throw BudgetExceeded("biting needs more than " + std::to_string(bite_.max_points + guard.size()) +
                               " points (raise the point limit, or coarsen the metric)",
                           {part_.domain.source, 0, ""});
  }

  Packing guard;
  std::vector<Piece> pieces;

 private:
  const Partition& part_;
  const ControlSpacing& spacing_;
  BiteOptions bite_;
  std::vector<std::uint32_t> point_of_vertex_;
  std::vector<std::vector<std::uint32_t>> halo_;
  std::size_t resolved_parts_ = 0;
  index::BoxTree kept_near_;             // the kept points near seams of the resolved parts
  std::vector<Ellipse> kept_ellipses_;  // their biting ellipses, by id in kept_near_
};

// A TBB arena of `threads` threads (0: all cores), as core's Executor too.
class Arena final : public Executor {
 public:
  explicit Arena(int threads) : n_(threads > 0 ? threads : tbb::this_task_arena::max_concurrency()) {
    // More threads than cores (a determinism test, say) needs the process-wide limit raised, for
    // the arena's lifetime only.
    if (n_ > static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)))
      allow_.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(n_));
#if !BITEMESH_TSAN
    arena_.initialize(n_);
#endif
  }
  int threads() const { return n_; }
  void run(std::size_t k, const std::function<void(std::size_t)>& task) const override {
#if BITEMESH_TSAN
    graph_on_threads([&](const Spawn& spawn) {
      for (std::size_t p = 0; p < k; ++p) spawn([&task, p] { task(p); });
    });
#else
    arena_.execute([&] { tbb::parallel_for(std::size_t{0}, k, std::size_t{1}, [&](std::size_t p) { task(p); }); });
#endif
  }

  // Tasks that may start further tasks: start(spawn) runs here, spawn(f) queues f, which may call
  // spawn too; returns when every task has returned. The first exception reaches the caller and
  // the tasks not started by then are skipped. (A graph whose edges are the spawns: a task starts
  // what its result makes ready, with no barrier between stages.)
  using Spawn = std::function<void(std::function<void()>)>;
  void run_graph(const std::function<void(const Spawn&)>& start) const {
#if BITEMESH_TSAN
    graph_on_threads(start);
#else
    arena_.execute([&] {
      tbb::task_group group;
      const Spawn spawn = [&group](std::function<void()> f) { group.run(std::move(f)); };
      try {
        start(spawn);
      } catch (...) {
        group.cancel();
        group.wait();
        throw;
      }
      group.wait();
    });
#endif
  }

 private:
  // ThreadSanitizer cannot see the synchronisation inside libtbb, which Debian builds without it:
  // every hand-off of data to a TBB worker shows up as a race (630 reports on the parallel tests,
  // all in TBB's own partitioner and in whatever the tasks read). Under TSan run() and run_graph()
  // run the same tasks from a queue served by n_ std::threads (this one included) until it is
  // empty and no task is running: the tasks interleave as freely as under TBB, and every
  // happens-before edge is one TSan sees (thread start and join, the mutex). What TSan then checks
  // is bitemesh's own sharing between tasks. The first exception is kept and rethrown after the
  // join; the tasks not started by then are skipped, as TBB cancels its group.
  void graph_on_threads(const std::function<void(const Spawn&)>& start) const {
    std::mutex mutex;
    std::condition_variable changed;
    std::deque<std::function<void()>> queue;
    std::size_t unfinished = 0;  // queued or running
    std::exception_ptr failed;
    const Spawn spawn = [&](std::function<void()> f) {
      const std::lock_guard<std::mutex> lock(mutex);
      ++unfinished;
      queue.push_back(std::move(f));
      changed.notify_one();
    };
    auto worker = [&] {
      std::unique_lock<std::mutex> lock(mutex);
      for (;;) {
        changed.wait(lock, [&] { return !queue.empty() || unfinished == 0; });
        if (queue.empty()) return;
        std::function<void()> f = std::move(queue.front());
        queue.pop_front();
        const bool skip = failed != nullptr;
        lock.unlock();
        std::exception_ptr thrown;
        if (!skip) try {
            f();
          } catch (...) {
            thrown = std::current_exception();
          }
        lock.lock();
        if (thrown && !failed) failed = thrown;
        if (--unfinished == 0) changed.notify_all();
      }
    };
    {
      const std::lock_guard<std::mutex> lock(mutex);
      ++unfinished;  // start() itself, so that no worker leaves before it has spawned
    }
    std::vector<std::thread> pool;
    for (int i = 1; i < n_; ++i) pool.emplace_back(worker);
    try {
      start(spawn);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failed) failed = std::current_exception();
    }
    {
      const std::lock_guard<std::mutex> lock(mutex);
      if (--unfinished == 0) changed.notify_all();
    }
    worker();
    for (std::thread& t : pool) t.join();
    if (failed) std::rethrow_exception(failed);
  }

  int n_;
  std::optional<tbb::global_control> allow_;
  mutable tbb::task_arena arena_;
};

// The subregions of process `rank` when they are spread over `ranks` processes: contiguous runs,
// in subregion order (the parts have about equal estimated counts), the same on every process.
int owner(std::size_t p, std::size_t k, int ranks) { return static_cast<int>(p * static_cast<std::size_t>(ranks) / k); }
std::vector<std::size_t> share(std::size_t k, int ranks, int rank) {
  std::vector<std::size_t> out;
  for (std::size_t p = 0; p < k; ++p)
    if (owner(p, k, ranks) == rank) out.push_back(p);
  return out;
}

// Runs task(p) for this process's share on the arena; what it threw, captured for the others.
template <class Task>
Failure run_share(const Arena& arena, const std::vector<std::size_t>& mine, Task&& task) {
  try {
    arena.run(mine.size(), [&](std::size_t i) { task(mine[i]); });
  } catch (...) {
    return capture(std::current_exception());
  }
  return {};
}

// Step 4's biting, spread over processes: this one bites its share on `arena`, then every process
// receives every other's packings, so that each holds all of them for resolve_conflicts(). A
// failure anywhere is thrown on every process as the error of the lowest failing rank.
//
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

template <class Task>
void exchange_packings(const Arena& arena, const PartTransport& t, const Partition& part, Subregions& sub, Task&& bite_one) {
  const std::size_t k = sub.pieces.size();
  const std::vector<std::size_t> mine = share(k, t.size(), t.rank());
  const Failure failed = run_share(arena, mine, bite_one);
  std::vector<std::byte> message;
  wire::Writer w(message);
  const std::uint64_t own_hash = shared_state_hash(part, sub.guard);
  w.value(own_hash);
  write(w, failed);
  if (failed.kind == Failure::kOk)
    for (const std::size_t p : mine) {
      const Piece& pc = sub.pieces[p];
      w.value<std::uint64_t>(p);
      w.array(pc.fixed_global);
      wire::write(w, pc.packing);
      w.array(pc.near_seam);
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
  for (wire::Reader& rd : readers) failures.push_back(read_failure(rd));
  for (const Failure& f : failures)
    if (f.kind != Failure::kOk) rethrow(f);
  for (int rank = 0; rank < t.size(); ++rank) {
    if (rank == t.rank()) continue;
    wire::Reader& rd = readers[static_cast<std::size_t>(rank)];
    for (const std::size_t p : share(k, t.size(), rank)) {
      if (rd.value<std::uint64_t>() != p) throw InternalError("parallel transport: subregions arrived out of order");
      Piece& pc = sub.pieces[p];
      rd.array(pc.fixed_global);
      wire::read(rd, pc.packing);
      rd.array(pc.near_seam);
      pc.stats = rd.value<BiteStats>();
      pc.bite_seconds = rd.value<double>();
    }
    if (!rd.done()) throw InternalError("parallel transport: a packing message is longer than its subregions");
  }
}

// Step 4's meshing, spread over processes: this one meshes its share and sends it to rank 0.
// True on rank 0, which then holds every subregion's mesh; false elsewhere. A failure is thrown
// on rank 0 as the lowest failing rank's, and on the process where it happened.
template <class Task>
bool gather_meshes(const Arena& arena, const PartTransport& t, Subregions& sub, Task&& mesh_one) {
  const std::size_t k = sub.pieces.size();
  const std::vector<std::size_t> mine = share(k, t.size(), t.rank());
  for (std::size_t p = 0; p < k; ++p)  // resolve_conflicts() has run: others' packings are spent
    if (owner(p, k, t.size()) != t.rank()) sub.pieces[p].packing = Packing{};
  const Failure failed = run_share(arena, mine, mesh_one);
  std::vector<std::byte> message;
  if (t.rank() != 0) {
    wire::Writer w(message);
    write(w, failed);
    if (failed.kind == Failure::kOk)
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
    if (failed.kind != Failure::kOk) rethrow(failed);
    return false;
  }
  if (failed.kind != Failure::kOk) rethrow(failed);
  for (int rank = 1; rank < t.size(); ++rank) {
    wire::Reader rd(all[static_cast<std::size_t>(rank)]);
    const Failure f = read_failure(rd);
    if (f.kind != Failure::kOk) rethrow(f);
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

}  // namespace

PartitionedPacking bite_partitioned(const Domain& prepared, const ControlSpacing& spacing, const Options& options,
                                    const ParallelOptions& po) {
  PartitionedPacking out;
  out.partition = partition(prepared, spacing, po.partition);
  Subregions sub(out.partition, spacing, options);
  const Arena arena(options.threads);
  arena.run(sub.pieces.size(), [&](std::size_t p) { sub.bite_piece(p); });
  out.dropped = sub.resolve_conflicts();
  std::size_t own = 0;
  for (Piece& pc : sub.pieces) {
    out.fixed.push_back(pc.fixed_global);
    own += pc.own_points();
    out.parts.push_back(std::move(pc.packing));
  }
  sub.check_total(own);
  out.protection = std::move(sub.guard);
  return out;
}

Result generate(const Domain& input, const MetricField* metric, const Options& options, const ParallelOptions& po,
                ParallelReport* report_out) {
  return generate_distributed(input, metric, options, po, report_out, nullptr);
}

Result generate_distributed(const Domain& input, const MetricField* metric, const Options& options, const ParallelOptions& po,
                            ParallelReport* report_out, const PartTransport* transport) {
  const auto start = clock::now();
  auto progress = [&](std::string_view stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  if (options.threads < 0) throw InvalidInput("the thread count must be >= 0", {{}, 0, "options"});
  const Arena arena(options.threads);
  Options with_arena = options;  // core's loops (quality) on the arena too, unless the caller chose
  if (!with_arena.executor) with_arena.executor = &arena;
  ParallelReport rep;
  rep.threads = arena.threads();
  rep.processes = transport ? transport->size() : 1;
  Result r = prepare_domain(input, metric, with_arena);
  progress("spacing", 0.0);
  auto t0 = clock::now();
  const ControlSpacing spacing(r.domain, metric, options.spacing, with_arena.executor);
  r.timings.spacing = seconds_since(t0);

  const bool wanted = po.partition.parts > 1 ||
                      (po.partition.parts == 0 && spacing.report().estimated_vertices >= po.min_parallel_vertices);
  Partition part;
  if (wanted) {
    progress("decompose", 0.0);
    t0 = clock::now();
    part = partition(r.domain, spacing, po.partition);
    r.timings.decompose = seconds_since(t0);
  }
  if (!wanted || part.parts.size() <= 1) {
    mesh_prepared(r, spacing, with_arena);
    rep.part.push_back({spacing.report().estimated_vertices, 1.0, r.mesh.e2v.size(), r.mesh.vertices.size(),
                        r.mesh.t2v.size(), r.timings.biting + r.timings.triangulation + r.timings.flips +
                                               r.timings.gaps + r.timings.smoothing});
    if (report_out) *report_out = std::move(rep);
    progress("done", 1.0);
    r.timings.total = seconds_since(start);
    return r;
  }
  const Domain& pd = part.domain;
  rep.parts = static_cast<int>(part.parts.size());
  rep.cuts = part.cuts;
  rep.nudged_cuts = part.nudged;
  for (const std::uint8_t s : part.seam) rep.seam_segments += s;

  // Seams first: the protection of every vertex and segment of the partitioned domain.
  progress("seams", 0.0);
  t0 = clock::now();
  Subregions sub(part, spacing, options);
  const Packing& guard = sub.guard;
  std::vector<Piece>& pieces = sub.pieces;
  const std::size_t k = pieces.size();
  for (std::size_t s = 0; s < pd.segments.size(); ++s)
    if (part.seam[s]) rep.seam_points += guard.chain_offsets[s + 1] - guard.chain_offsets[s] - 2;
  r.timings.seams = seconds_since(t0);

  // The subregions, concurrently. Each task touches its own Piece only.
  progress("biting", 0.0);
  t0 = clock::now();
  Options part_options = options;
  part_options.progress = nullptr;
  auto bite_one = [&](std::size_t p) {
    const auto tp = clock::now();
    sub.bite_piece(p);
    pieces[p].bite_seconds = seconds_since(tp);
  };
  auto mesh_one = [&](std::size_t p) {
    const auto tp = clock::now();
    Piece& pc = pieces[p];
    Options po_p = part_options;
    po_p.gaps.frozen_segments = sub.frozen(p);
    pc.mesh = mesh_packing(pc.domain, std::move(pc.packing), spacing, po_p);
    pc.seconds = pc.bite_seconds + seconds_since(tp);
  };
  if (!transport) {
    // A subregion is meshed as soon as it is resolved, i.e. once it and every earlier one are
    // bitten: no barrier between biting and meshing, so the tail of one overlaps the other (two
    // barriers left a thread idle for 0.044 s of the 1e6-triangle square's 1.03 s of parts on
    // 2 threads). The tasks take the subregions to bite in order, whichever of them runs.
    std::mutex resolving;
    std::vector<std::uint8_t> bitten(k, 0);
    std::size_t resolved = 0, own = 0;
    std::atomic<std::size_t> next_bite{0};
    arena.run_graph([&](const Arena::Spawn& spawn) {
      for (std::size_t i = 0; i < k; ++i)
        spawn([&] {
          const std::size_t p = next_bite++;
          bite_one(p);
          std::vector<std::size_t> ready;
          {
            const std::lock_guard<std::mutex> lock(resolving);
            bitten[p] = 1;
            for (; resolved < k && bitten[resolved]; ++resolved) {
              rep.dropped += sub.resolve_part(resolved);
              own += pieces[resolved].own_points();
              sub.check_total(own);  // a prefix of the subregions is over the limit iff all are
              ready.push_back(resolved);
            }
          }
          for (const std::size_t q : ready) spawn([&mesh_one, q] { mesh_one(q); });
        });
    });
  } else {
    exchange_packings(arena, *transport, part, sub, bite_one);
    rep.dropped = sub.resolve_conflicts();
    std::size_t own = 0;
    for (const Piece& pc : pieces) own += pc.own_points();
    sub.check_total(own);
  }
  if (transport && !gather_meshes(arena, *transport, sub, mesh_one)) {  // not rank 0: its share is sent
    r.timings.parts = seconds_since(t0);
    r.spacing = spacing.report();
    rep.part.clear();
    if (report_out) *report_out = std::move(rep);
    r.timings.total = seconds_since(start);
    return r;
  }
  r.timings.parts = seconds_since(t0);

  // Stitch: merge in subregion order. Vertices: the protection points, then each subregion's own.
  progress("stitch", 0.0);
  t0 = clock::now();
  const auto ng = static_cast<std::uint32_t>(guard.size());
  // Where each subregion's own vertices and its triangles go (its counts are kept for the report,
  // as the merge frees its arrays).
  std::vector<std::uint32_t> first_own(k + 1, ng), first_triangle(k + 1, 0);
  for (std::size_t p = 0; p < k; ++p) {
    Piece& pc = pieces[p];
    pc.vertices = pc.mesh.mesh.vertices.size();
    pc.triangles = pc.mesh.mesh.t2v.size();
    first_own[p + 1] = first_own[p] + static_cast<std::uint32_t>(pc.vertices - pc.fixed_global.size());
    first_triangle[p + 1] = first_triangle[p] + static_cast<std::uint32_t>(pc.triangles);
  }
  const std::size_t nv = first_own[k], nt = first_triangle[k];
  ConstrainedTriangulation ct;
  std::vector<Metric> metrics;
  // Seam edges: consecutive points of a seam's chain.
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, int>> open;
  std::vector<std::uint8_t> is_seam_edge_point(ng, 0);
  for (std::size_t s = 0; s < pd.segments.size(); ++s) {
    if (!part.seam[s]) continue;
    for (std::uint32_t c = guard.chain_offsets[s]; c + 1 < guard.chain_offsets[s + 1]; ++c) {
      open.emplace(edge_key(guard.chain_points[c], guard.chain_points[c + 1]), std::make_pair(kNone, 0));
      is_seam_edge_point[guard.chain_points[c]] = is_seam_edge_point[guard.chain_points[c + 1]] = 1;
    }
  }
  // The boundary: each subregion's constrained edges but its seams (a subregion may have added
  // points on its own pieces of the input's segments, as the sequential biter does).
  std::vector<std::array<std::uint32_t, 2>> boundary_e2v;
  std::vector<int> boundary_refs, own_refs(nv - ng, 0);
  std::vector<std::uint8_t> own_on_boundary(nv - ng, 0);  // own points a subregion put on a segment: they stay
  auto global = [&](std::size_t p, std::uint32_t v) {
    const auto nfixed = static_cast<std::uint32_t>(pieces[p].fixed_global.size());
    return v < nfixed ? pieces[p].fixed_global[v] : first_own[p] + (v - nfixed);
  };
  // The copies go one array at a time, one task per subregion (disjoint ranges), and each
  // subregion's copy of an array is freed before the next array is allocated: the merge holds
  // the parts plus one merged array, never the mesh twice (docs/memory.md).
  auto merge = [&](auto& merged, std::size_t n, auto&& copy) {
    merged.resize(n);
    arena.run(k, [&](std::size_t p) { copy(p, merged); });
    release_free_memory();
  };
  merge(ct.tri.vertices, nv, [&](std::size_t p, std::vector<Vec2>& out) {
    if (p == 0) std::copy(guard.points.begin(), guard.points.end(), out.begin());
    Mesh& m = pieces[p].mesh.mesh;
    const std::size_t nfixed = pieces[p].fixed_global.size();
    std::copy(m.vertices.begin() + static_cast<std::ptrdiff_t>(nfixed), m.vertices.end(), out.begin() + first_own[p]);
    for (std::size_t v = nfixed; v < m.vertex_refs.size(); ++v) own_refs[first_own[p] + v - nfixed - ng] = m.vertex_refs[v];
    release_storage(m.vertices);
    release_storage(m.vertex_refs);
  });
  merge(metrics, nv, [&](std::size_t p, std::vector<Metric>& out) {
    if (p == 0) std::copy(guard.metrics.begin(), guard.metrics.end(), out.begin());
    std::vector<Metric>& pm = pieces[p].mesh.metrics;
    const std::size_t nfixed = pieces[p].fixed_global.size();
    std::copy(pm.begin() + static_cast<std::ptrdiff_t>(nfixed), pm.end(), out.begin() + first_own[p]);
    release_storage(pm);
  });
  merge(ct.tri.t2v, nt, [&](std::size_t p, std::vector<std::array<std::uint32_t, 3>>& out) {
    Mesh& m = pieces[p].mesh.mesh;
    const std::uint32_t tbase = first_triangle[p];
    for (std::size_t t = 0; t < m.t2v.size(); ++t)
      out[tbase + t] = {global(p, m.t2v[t][0]), global(p, m.t2v[t][1]), global(p, m.t2v[t][2])};
    release_storage(m.t2v);
    release_storage(m.triangle_refs);
  });
  merge(ct.tri.t2t, nt, [&](std::size_t p, std::vector<std::array<std::uint32_t, 3>>& out) {
    auto& pt = pieces[p].mesh.t2t;
    const std::uint32_t tbase = first_triangle[p];
    for (std::size_t t = 0; t < pt.size(); ++t) {
      std::array<std::uint32_t, 3> n = pt[t];
      for (auto& u : n)
        if (u != kNone) u += tbase;
      out[tbase + t] = n;
    }
    release_storage(pt);
  });
  merge(ct.t2c, nt, [&](std::size_t p, std::vector<std::array<std::uint8_t, 3>>& out) {
    auto& pc = pieces[p].mesh.t2c;
    std::copy(pc.begin(), pc.end(), out.begin() + first_triangle[p]);
    release_storage(pc);
  });
  std::vector<std::vector<std::array<std::uint32_t, 2>>> part_e2v(k);
  std::vector<std::vector<int>> part_refs(k);
  arena.run(k, [&](std::size_t p) {
    Mesh& m = pieces[p].mesh.mesh;
    for (std::size_t e = 0; e < m.e2v.size(); ++e) {
      const std::uint32_t a = global(p, m.e2v[e][0]), b = global(p, m.e2v[e][1]);
      if (a < ng && b < ng && open.count(edge_key(a, b))) continue;  // a seam (the map is read only here)
      part_e2v[p].push_back({a, b});
      for (const std::uint32_t w : {a, b})
        if (w >= ng) own_on_boundary[w - ng] = 1;  // w is this part's own
      part_refs[p].push_back(e < m.edge_refs.size() ? m.edge_refs[e] : 0);
    }
    m = Mesh{};
  });
  for (std::size_t p = 0; p < k; ++p) {
    boundary_e2v.insert(boundary_e2v.end(), part_e2v[p].begin(), part_e2v[p].end());
    boundary_refs.insert(boundary_refs.end(), part_refs[p].begin(), part_refs[p].end());
  }
  for (std::size_t p = 0; p < k; ++p) {
    Piece& pc = pieces[p];
    const auto nfixed = static_cast<std::uint32_t>(pc.fixed_global.size());
    rep.part.push_back({part.parts[p].estimated_vertices, part.parts[p].coherence, nfixed, pc.vertices, pc.triangles,
                        pc.seconds});
    r.biting.fixed += pc.stats.fixed;
    r.biting.interior += pc.stats.interior;
    r.biting.candidates += pc.stats.candidates;
    r.biting.stale += pc.stats.stale;
    r.biting.covered += pc.stats.covered;
    r.biting.tree_queries += pc.stats.tree_queries;
    r.biting.neighbours += pc.stats.neighbours;
    r.biting.intersections += pc.stats.intersections;
    r.biting.metric_evaluations += pc.stats.metric_evaluations;
    rep.frozen += pc.stats.frozen;
    r.gap_points += pc.mesh.gap_points;
    r.gap_passes = std::max(r.gap_passes, pc.mesh.gap_passes);
    r.flips.flips += pc.mesh.flips.flips;
    r.flips.interior_edges += pc.mesh.flips.interior_edges;  // corrected for the band below
    r.flips.rho_delaunay_edges += pc.mesh.flips.rho_delaunay_edges;
    r.flips.passes = std::max(r.flips.passes, pc.mesh.flips.passes);
    r.smoothing.moves += pc.mesh.smoothing.moves;
    r.smoothing.passes = std::max(r.smoothing.passes, pc.mesh.smoothing.passes);
    r.timings.biting += pc.bite_seconds;
    r.timings.triangulation += pc.mesh.triangulation_seconds;
    r.timings.flips += pc.mesh.flip_seconds;
    r.timings.gaps += pc.mesh.gap_seconds;
    r.timings.smoothing += pc.mesh.smoothing.seconds;
    pc.mesh = PackingMesh{};
  }
  r.biting.vertices = guard.stats.vertices;
  r.biting.segment_points = guard.stats.segment_points;
  r.biting.rejected_boundary = guard.stats.rejected_boundary;
  r.biting.shrunk_boundary = guard.stats.shrunk_boundary;

  // The passes over every triangle below run one task per subregion, over its own range of the
  // merged triangles; each task only reads what the others may read and writes its own list (or
  // its own triangles' slots), and the lists are joined in subregion order: the result is that of
  // one pass in triangle order, with any thread count. (Serial, the stitch's passes took 0.13 s
  // of the 1e6-triangle square's 2.7 s on 2 threads.)
  auto collect = [&](auto&& body) {
    std::vector<std::vector<std::uint32_t>> lists(k);
    arena.run(k, [&](std::size_t p) { body(first_triangle[p], first_triangle[p + 1], lists[p]); });
    std::vector<std::uint32_t> all;
    for (const auto& l : lists) all.insert(all.end(), l.begin(), l.end());
    return all;
  };
  // The band: vertices within two rings of a seam point; its triangles are those touching it.
  std::vector<std::uint8_t> ring(ct.tri.vertices.size(), 0);  // 1: seam point, 2/3: first/second ring
  for (std::size_t s = 0; s < pd.segments.size(); ++s) {
    if (!part.seam[s]) continue;
    for (std::uint32_t c = guard.chain_offsets[s] + 1; c + 1 < guard.chain_offsets[s + 1]; ++c) {
      ring[guard.chain_points[c]] = 1;
    }
  }
  for (std::uint8_t level = 1; level <= 2; ++level) {
    const std::vector<std::uint32_t> reached = collect([&](std::uint32_t b, std::uint32_t e, std::vector<std::uint32_t>& out) {
      for (std::uint32_t t = b; t < e; ++t) {
        const auto& tv = ct.tri.t2v[t];
        if (ring[tv[0]] != level && ring[tv[1]] != level && ring[tv[2]] != level) continue;
        for (const std::uint32_t v : tv)
          if (ring[v] == 0) out.push_back(v);
      }
    });
    for (const std::uint32_t v : reached) ring[v] = static_cast<std::uint8_t>(level + 1);
  }
  std::vector<std::uint8_t> in_band(ct.tri.t2v.size(), 0);
  std::vector<std::uint32_t> band_triangles = collect([&](std::uint32_t b, std::uint32_t e, std::vector<std::uint32_t>& out) {
    for (std::uint32_t t = b; t < e; ++t) {
      const auto& tv = ct.tri.t2v[t];
      if (!ring[tv[0]] && !ring[tv[1]] && !ring[tv[2]]) continue;
      out.push_back(t);
      in_band[t] = 1;
    }
  });
  // The parts counted their rho-Delaunay edges; only the band's can change (its flips stay in it,
  // checked below): take its edges' count out now and put it back after the stitch.
  const std::array<std::size_t, 2> band_before = count_band(ct, metrics, band_triangles, in_band, options.flips.rho, &arena);

  // Each seam edge is on the boundary of the two subregions beside it: join them across it and
  // lift the constraint.
  rep.seam_edges = open.size();
  std::vector<std::uint32_t> seam_triangles;
  // Open sides whose two ends are seam points, in triangle order: (t, i) pairs, flat.
  const std::vector<std::uint32_t> open_sides = collect([&](std::uint32_t b, std::uint32_t e, std::vector<std::uint32_t>& out) {
    for (std::uint32_t t = b; t < e; ++t)
      for (std::uint32_t i = 0; i < 3; ++i) {
        if (ct.tri.t2t[t][i] != kNone) continue;
        const std::uint32_t va = ct.tri.t2v[t][(i + 1) % 3], vb = ct.tri.t2v[t][(i + 2) % 3];
        if (va < ng && vb < ng && is_seam_edge_point[va] && is_seam_edge_point[vb]) out.insert(out.end(), {t, i});
      }
  });
  for (std::size_t side = 0; side < open_sides.size(); side += 2) {
    const std::uint32_t t = open_sides[side];
    const int i = static_cast<int>(open_sides[side + 1]);
    const std::uint32_t a = ct.tri.t2v[t][(i + 1) % 3], b = ct.tri.t2v[t][(i + 2) % 3];
    const auto it = open.find(edge_key(a, b));
    if (it == open.end()) continue;
    if (it->second.first == kNone) {
      it->second = {t, i};
      continue;
    }
    const auto [u, j] = it->second;
    ct.tri.t2t[t][i] = u;
    ct.tri.t2t[u][j] = t;
    ct.t2c[t][i] = ct.t2c[u][j] = 0;
    it->second.second = -1;  // joined
    seam_triangles.push_back(t);
    seam_triangles.push_back(u);
  }
  for (const auto& [key, side] : open)
    if (side.second != -1)
      throw InternalError("parallel stitch: seam edge (" + std::to_string(key >> 32) + ", " + std::to_string(key & 0xffffffffu) +
                  ") is not shared by two subregions");
  release_storage(open);

  FlipOptions stitch_flips = options.flips;
  stitch_flips.count_edges = false;
  std::vector<std::uint32_t> flipped;
  const FlipReport f1 = metric_flips(ct, metrics, stitch_flips, seam_triangles, nullptr, &flipped);
  auto escaped = [&] {
    for (const std::uint32_t t : flipped)
      if (!in_band[t]) return true;
    return false;
  };
  if (escaped()) {  // a flip left the band (not seen so far): take every triangle touching a ring vertex
    band_triangles.clear();
    for (std::uint32_t t = 0; t < ct.tri.t2v.size(); ++t) {
      const auto& tv = ct.tri.t2v[t];
      if (ring[tv[0]] || ring[tv[1]] || ring[tv[2]]) band_triangles.push_back(t);
    }
  }
  // The smoothing band, in local numbering: every triangle around a ring vertex is in it.
  std::vector<std::uint32_t> local(ct.tri.vertices.size(), kNone), band_vertices;
  std::vector<std::array<std::uint32_t, 3>> band_t2v;
  for (const std::uint32_t t : band_triangles) {
    std::array<std::uint32_t, 3> lt{};
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t v = ct.tri.t2v[t][i];
      if (local[v] == kNone) {
        local[v] = static_cast<std::uint32_t>(band_vertices.size());
        band_vertices.push_back(v);
      }
      lt[i] = local[v];
    }
    band_t2v.push_back(lt);
  }
  std::vector<Vec2> bx(band_vertices.size());
  std::vector<Metric> bm(band_vertices.size());
  std::vector<std::uint8_t> movable(band_vertices.size(), 0);
  for (std::size_t i = 0; i < band_vertices.size(); ++i) {
    const std::uint32_t v = band_vertices[i];
    bx[i] = ct.tri.vertices[v];
    bm[i] = metrics[v];
    // Seam points and the subregions' own points within the band move; junctions, boundary points
    // and the band's rim do not.
    const bool own = v >= ng && !own_on_boundary[v - ng];
    const bool seam_point = v < ng && ring[v] == 1;
    movable[i] = (ring[v] != 0) && (own || seam_point);
  }
  SmoothOptions band_smooth = options.smooth;
  band_smooth.passes = std::max(1, options.smooth.passes);
  SmoothReport sr;
  if (options.smooth.passes > 0) sr = smooth_vertices(bx, bm, band_t2v, movable, spacing, band_smooth);
  std::vector<std::uint8_t> moved(band_vertices.size(), 0);
  for (std::size_t i = 0; i < band_vertices.size(); ++i) {
    moved[i] = bx[i] != ct.tri.vertices[band_vertices[i]];
    ct.tri.vertices[band_vertices[i]] = bx[i];
    metrics[band_vertices[i]] = bm[i];
  }
  // After the first flips the band is rho-Delaunay; the smoothing can only have spoilt the edges
  // of triangles with a moved vertex (an edge's test reads the four points of its two triangles,
  // and their metrics), so those are the seeds (412 moves on the 1e6-triangle square: the flips
  // from every band triangle took 13.6 ms, serial, at the end of the stitch).
  std::vector<std::uint32_t> touched;
  for (std::size_t b = 0; b < band_triangles.size(); ++b) {
    const auto& lt = band_t2v[b];
    if (moved[lt[0]] || moved[lt[1]] || moved[lt[2]]) touched.push_back(band_triangles[b]);
  }
  FlipOptions final_flips = options.flips;
  final_flips.count_edges = false;
  FlipReport f2;  // nothing moved: nothing to flip (an empty start would mean every triangle)
  f2.converged = true;
  if (!touched.empty()) f2 = metric_flips(ct, metrics, final_flips, touched, nullptr, &flipped);
  rep.stitch_flips = f1.flips + f2.flips;
  rep.stitch_moves = sr.moves;
  r.flips.flips += rep.stitch_flips;
  r.flips.converged = f1.converged && f2.converged;
  if (!escaped()) {
    const std::array<std::size_t, 2> band_after = count_band(ct, metrics, band_triangles, in_band, options.flips.rho, &arena);
    r.flips.interior_edges += band_after[0] - band_before[0];
    r.flips.rho_delaunay_edges += band_after[1] - band_before[1];
  } else {  // the count of the whole mesh, on the arena
    FlipOptions count = options.flips;
    count.max_passes = 0;
    const FlipReport c = metric_flips(ct, metrics, count, {}, with_arena.executor);
    r.flips.interior_edges = c.interior_edges;
    r.flips.rho_delaunay_edges = c.rho_delaunay_edges;
  }
  r.smoothing.moves += sr.moves;

  // The mesh: boundary edges are the chains of the input's segments (pieces), not the seams.
  Mesh& mesh = r.mesh;
  mesh.source = r.domain.source;
  mesh.vertices = std::move(ct.tri.vertices);
  mesh.t2v = std::move(ct.tri.t2v);
  mesh.triangle_refs.assign(mesh.t2v.size(), 0);
  mesh.vertex_refs.assign(mesh.vertices.size(), 0);
  mesh.e2v = std::move(boundary_e2v);
  mesh.edge_refs = std::move(boundary_refs);
  std::copy(own_refs.begin(), own_refs.end(), mesh.vertex_refs.begin() + ng);
  for (std::size_t s = 0; s < pd.segments.size(); ++s) {
    if (part.seam[s]) continue;
    const int marker = s < pd.segment_markers.size() ? pd.segment_markers[s] : 0;
    for (std::uint32_t c = guard.chain_offsets[s] + 1; c + 1 < guard.chain_offsets[s + 1]; ++c)
      mesh.vertex_refs[guard.chain_points[c]] = marker;
  }
  const std::size_t input_vertices = r.domain.vertices.size();  // partition() appends its junctions
  std::vector<std::uint32_t> point_of_input(input_vertices, kNone);
  for (std::uint32_t i = 0; i < ng; ++i) {
    if (guard.kind[i] != PointKind::kVertex) continue;
    const auto v = static_cast<std::size_t>(guard.entity[i]);
    if (v < input_vertices) {
      mesh.vertex_refs[i] = v < pd.vertex_markers.size() ? pd.vertex_markers[v] : 0;
      mesh.corners.push_back(i);
      point_of_input[v] = i;
    } else {
      mesh.vertex_refs[i] = v < pd.vertex_markers.size() ? pd.vertex_markers[v] : 0;
    }
  }
  for (const std::uint32_t v : r.domain.required_vertices)
    if (v < input_vertices && point_of_input[v] != kNone) mesh.required_vertices.push_back(point_of_input[v]);
  r.timings.stitch = seconds_since(t0);
  ct = ConstrainedTriangulation{};  // the adjacency is not needed past the stitch
  release_free_memory();

  if (options.measure) {
    progress("quality", 0.0);
    t0 = clock::now();
    // The metrics are the spacing at the final positions (the band's smoothing updated its own),
    // so the report does not evaluate them again; they take the place of its own array.
    r.quality = measure_quality(mesh.vertices, mesh.t2v, spacing, with_arena.executor, metrics);
    r.timings.quality = seconds_since(t0);
  }
  metrics = std::vector<Metric>{};
  r.spacing = spacing.report();
  if (report_out) *report_out = std::move(rep);
  progress("done", 1.0);
  r.timings.total = seconds_since(start);
  return r;
}

}  // namespace bitemesh::parallel
