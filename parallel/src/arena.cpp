// SPDX-License-Identifier: BSD-3-Clause
// The arena of parallel/ (arena.hpp): oneTBB, or std::threads under ThreadSanitizer.
#include "arena.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/scalable_allocator.h>
#include <oneapi/tbb/task_group.h>

#include <dlfcn.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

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

Arena::Arena(int threads) : n_(threads > 0 ? threads : tbb::this_task_arena::max_concurrency()) {
  // More threads than cores (a determinism test, say) needs the process-wide limit raised, for
  // the arena's lifetime only.
  if (n_ > static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)))
    allow_.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(n_));
#if !BITEMESH_TSAN
  arena_.initialize(n_);
#endif
}

void Arena::run(std::size_t k, const std::function<void(std::size_t)>& task) const {
#if BITEMESH_TSAN
  graph_on_threads([&](const Spawn& spawn) {
    for (std::size_t p = 0; p < k; ++p) spawn([&task, p] { task(p); });
  });
#else
  arena_.execute([&] { tbb::parallel_for(std::size_t{0}, k, std::size_t{1}, [&](std::size_t p) { task(p); }); });
#endif
}

void Arena::run_graph(const std::function<void(const Spawn&)>& start) const {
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

// ThreadSanitizer cannot see the synchronisation inside libtbb, which Debian builds without it:
// every hand-off of data to a TBB worker shows up as a race (630 reports on the parallel tests,
// all in TBB's own partitioner and in whatever the tasks read). Under TSan run() and run_graph()
// run the same tasks from a queue served by n_ std::threads (this one included) until it is
// empty and no task is running: the tasks interleave as freely as under TBB, and every
// happens-before edge is one TSan sees (thread start and join, the mutex). What TSan then checks
// is bitemesh's own sharing between tasks. The first exception is kept and rethrown after the
// join; the tasks not started by then are skipped, as TBB cancels its group.
void Arena::graph_on_threads(const std::function<void(const Spawn&)>& start) const {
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

}  // namespace bitemesh::parallel
