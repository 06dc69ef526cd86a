// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The biter's queue of front vertices (core/src/biting/biter.cpp), apart so that a test can hold it against
// a binary heap. Internal to core.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <queue>
#include <vector>

namespace bitemesh::detail {

// A front vertex: the end of a live arc of ellipse `e`, valid while e's arcs are unchanged.
struct Candidate {
  double key;
  std::uint64_t seq;
  std::uint32_t e, version;
  std::int32_t other;
  double t;
  bool operator>(const Candidate& o) const { return key != o.key ? key > o.key : seq > o.seq; }
};

// The front vertices waiting, popped in (key, seq) order. The layer rule's keys are point indices,
// so it keeps one FIFO per key (seq grows, so a bucket is in seq order) and a cursor below which
// every bucket is empty: push and pop in O(1) instead of a binary heap's O(log n) (the heap was 11 %
// of bite()'s instructions, callgrind, 10^5 points on a constant metric; 5.9 pushes per point).
// A push below the cursor (an end re-pushed after being popped, e.g. on a frozen seam) goes to a
// small heap that is drained first: its keys are all below every bucket's. Other rules, whose keys
// are real numbers, use the heap alone. Either way the order is exactly (key, seq).
// \pre with integer_keys, every key is a whole number in [0, 2^32); seq grows from push to push.
class CandidateQueue final {
 public:
  explicit CandidateQueue(bool integer_keys) : buckets_(integer_keys) {}
  bool empty() const { return size_ == 0; }
  void push(const Candidate& c) {
    ++size_;
    if (!buckets_ || c.key < static_cast<double>(cursor_)) {
      late_.push(c);
      return;
    }
    const auto k = static_cast<std::size_t>(c.key);
    if (k >= head_.size()) {
      const std::size_t n = std::max<std::size_t>(k + 1, 2 * head_.size());
      head_.resize(n, kNil);
      tail_.resize(n, kNil);
    }
    std::uint32_t slot;
    if (free_ != kNil) {
      slot = free_;
      free_ = nodes_[slot].next;
      nodes_[slot] = {c, kNil};
    } else {
      slot = static_cast<std::uint32_t>(nodes_.size());
      nodes_.push_back({c, kNil});
    }
    if (head_[k] == kNil) {
      head_[k] = slot;
    } else {
      nodes_[tail_[k]].next = slot;
    }
    tail_[k] = slot;
  }
  // \pre !empty()
  Candidate pop() {
    --size_;
    if (!late_.empty()) {
      const Candidate c = late_.top();
      late_.pop();
      return c;
    }
    while (head_[cursor_] == kNil) ++cursor_;
    const std::uint32_t slot = head_[cursor_];
    const Candidate c = nodes_[slot].c;
    head_[cursor_] = nodes_[slot].next;
    nodes_[slot].next = free_;
    free_ = slot;
    return c;
  }

 private:
  static constexpr std::uint32_t kNil = 0xffffffffu;
  struct Node {
    Candidate c;
    std::uint32_t next;
  };
  bool buckets_;
  std::size_t size_ = 0, cursor_ = 0;
  std::vector<std::uint32_t> head_, tail_;
  std::vector<Node> nodes_;
  std::uint32_t free_ = kNil;
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> late_;
};

}  // namespace bitemesh::detail
