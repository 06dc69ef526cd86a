// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/io/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "bitemesh/core/error.hpp"

namespace bitemesh {
namespace {

// The names of the temporary files being written, for remove_partial_outputs(). A slot is free (0),
// being filled (1) or holds a name (2); a writer claims a free slot with a compare-exchange and
// fills it before creating the file, so a handler sees either no name or a whole one.
constexpr std::size_t kSlots = 64;
constexpr std::size_t kPathMax = 4096;
struct Slot {
  std::atomic<int> state{0};
  char path[kPathMax];
};
Slot g_slots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

// Claims a slot for `path`; the index, or kSlots if none is free or the name is too long.
std::size_t register_partial(const std::string& path) noexcept {
  if (path.size() >= kPathMax) return kSlots;
  for (std::size_t i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(2);
      return i;
    }
  }
  return kSlots;
}

// Frees the slot on every way out of a write.
struct PartialOutput {
  std::size_t slot;
  explicit PartialOutput(const std::string& path) : slot(register_partial(path)) {}
  ~PartialOutput() {
    if (slot < kSlots) g_slots[slot].state.store(0);
  }
  PartialOutput(const PartialOutput&) = delete;
  PartialOutput& operator=(const PartialOutput&) = delete;
};

}  // namespace

void remove_partial_outputs() noexcept {
  for (Slot& s : g_slots)
    if (s.state.load() == 2) ::unlink(s.path);
}

std::size_t partial_output_count() noexcept {
  std::size_t n = 0;
  for (const Slot& s : g_slots) n += s.state.load() == 2;
  return n;
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& body, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path + ": is a directory, not a file to write");
  if (!overwrite && fs::exists(path, ec)) throw Error(path + ": exists already (not overwritten)");
  // Unique per process and per write, so that two threads writing at once never share one.
  static std::atomic<unsigned> serial{0};
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(serial++);
  const PartialOutput registered(tmp);  // before the file exists: a signal may come at any time
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot write here (" + std::strerror(errno) + ")");
    try {
      body(out);
    } catch (...) {
      out.close();
      std::remove(tmp.c_str());  // an interrupted write leaves nothing behind
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw Error(path + ": writing failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(path + ": cannot replace the file (" + why + ")");
  }
}

}  // namespace bitemesh
