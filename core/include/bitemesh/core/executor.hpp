// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// How core/ runs a data-parallel loop without owning a thread: the caller passes an Executor (the
/// parallel layer's runs tasks on oneTBB), or nothing, and the loop runs in the calling thread.
///
/// Loops are cut into chunks of a fixed size that does not depend on the executor, each chunk
/// writes only its own slots or its own partial result, and partial results are combined in chunk
/// order: so a loop gives the same bits with any executor and any thread count.

#include <algorithm>
#include <cstddef>
#include <exception>
#include <functional>
#include <vector>

namespace bitemesh {

class Executor {
 public:
  virtual ~Executor() = default;
  /// Calls task(i) once for each i in [0, n), in any order and possibly concurrently, and returns
  /// when all have returned. An exception thrown by a task reaches the caller.
  virtual void run(std::size_t n, const std::function<void(std::size_t)>& task) const = 0;
};

/// The chunks of [0, n) of `chunk` elements each (the last may be shorter).
inline std::size_t chunk_count(std::size_t n, std::size_t chunk) { return (n + chunk - 1) / chunk; }

/// body(c, begin, end) for every chunk c of [0, n), on `executor` if given, else in order here.
template <class Body>
void for_chunks(const Executor* executor, std::size_t n, std::size_t chunk, Body&& body) {
  const std::size_t chunks = chunk_count(n, chunk);
  auto task = [&](std::size_t c) { body(c, c * chunk, std::min(n, (c + 1) * chunk)); };
  if (executor && chunks > 1) {
    executor->run(chunks, task);
  } else {
    for (std::size_t c = 0; c < chunks; ++c) task(c);
  }
}

/// body(i) for every i in [0, n), in chunks of `chunk` on `executor` (if given). If some calls
/// throw, the exception of the smallest such i reaches the caller, whatever the executor: a chunk
/// stops at its first failure and the failures are looked at in chunk order. So an error message
/// (the first invalid metric sample, say) does not depend on the thread count.
template <class Body>
void for_each_ordered_errors(const Executor* executor, std::size_t n, std::size_t chunk, Body&& body) {
  std::vector<std::exception_ptr> failed(chunk_count(n, chunk));
  for_chunks(executor, n, chunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    try {
      for (std::size_t i = b; i < e; ++i) body(i);
    } catch (...) {
      failed[c] = std::current_exception();
    }
  });
  for (const std::exception_ptr& f : failed)
    if (f) std::rethrow_exception(f);
}

}  // namespace bitemesh
