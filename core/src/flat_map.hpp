// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A hash map from 64-bit keys to values, for the control spacing's lookups by grid position: open
// addressing with linear probing in one flat array (no node per entry, no pointer to chase), at
// most half full. The key ~0 is reserved: it marks an empty slot. Not thread-safe for insertion;
// concurrent finds are safe.
//
// It replaced std::unordered_map for the refinement's samples and the background's nodes (about
// 66k and 17k keys on the 1e6-triangle square), whose inserts and lookups are serial work
// between the parallel metric evaluations.

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace bitemesh::detail {

template <class V>
class FlatMap {
 public:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

  std::size_t size() const { return size_; }

  /// Room for n keys without growing.
  void reserve(std::size_t n) {
    if (2 * n > slots_.size()) rehash(std::bit_ceil(std::max<std::size_t>(2 * n, 16)));
  }

  const V* find(std::uint64_t key) const {
    if (slots_.empty()) return nullptr;
    for (std::size_t i = home(key);; i = (i + 1) & mask_) {
      if (slots_[i].key == key) return &slots_[i].value;
      if (slots_[i].key == kEmpty) return nullptr;
    }
  }
  bool contains(std::uint64_t key) const { return find(key) != nullptr; }

  /// Inserts (key, value) if key is absent. Returns the stored value and whether it was inserted.
  /// Pointers to values stay valid until the next insertion.
  std::pair<V*, bool> try_emplace(std::uint64_t key, const V& value) {
    reserve(size_ + 1);
    for (std::size_t i = home(key);; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.key == key) return {&s.value, false};
      if (s.key == kEmpty) {
        s.key = key;
        s.value = value;
        ++size_;
        return {&s.value, true};
      }
    }
  }

 private:
  struct Slot {
    std::uint64_t key = kEmpty;
    V value{};
  };
  // Fibonacci hashing: the top bits of key * 2^64 / phi.
  std::size_t home(std::uint64_t key) const { return static_cast<std::size_t>((key * 0x9e3779b97f4a7c15ull) >> shift_); }
  void rehash(std::size_t capacity) {
    std::vector<Slot> old(capacity);
    old.swap(slots_);
    mask_ = capacity - 1;
    shift_ = 64 - std::countr_zero(capacity);
    for (const Slot& s : old)
      if (s.key != kEmpty)
        for (std::size_t i = home(s.key);; i = (i + 1) & mask_)
          if (slots_[i].key == kEmpty) {
            slots_[i] = s;
            break;
          }
  }

  std::vector<Slot> slots_;
  std::size_t size_ = 0, mask_ = 0;
  int shift_ = 64;
};

}  // namespace bitemesh::detail
