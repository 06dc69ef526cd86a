// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Where parallel/ runs its tasks: a oneTBB arena of a fixed thread count, which is also core's
// Executor (the spacing's samples, the quality pass), and the memory hand-back between stages.
// Private to parallel/.
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include <cstddef>
#include <functional>
#include <optional>

#include "bitemesh/core/executor.hpp"

namespace bitemesh::parallel {

// A TBB arena of `threads` threads (0: all cores), as core's Executor too.
class Arena final : public Executor {
 public:
  explicit Arena(int threads);
  int threads() const { return n_; }
  void run(std::size_t k, const std::function<void(std::size_t)>& task) const override;

  // Tasks that may start further tasks: start(spawn) runs here, spawn(f) queues f, which may call
  // spawn too; returns when every task has returned. The first exception reaches the caller and
  // the tasks not started by then are skipped. (A graph whose edges are the spawns: a task starts
  // what its result makes ready, with no barrier between stages.)
  using Spawn = std::function<void(std::function<void()>)>;
  void run_graph(const std::function<void(const Spawn&)>& start) const;

 private:
  void graph_on_threads(const std::function<void(const Spawn&)>& start) const;

  int n_;
  std::optional<tbb::global_control> allow_;
  mutable tbb::task_arena arena_;
};

// Hands memory freed between stages back to the system, so that the next stage's arrays do not
// add to the high-water mark (arena.cpp says why and what it measured).
void release_free_memory();

}  // namespace bitemesh::parallel
