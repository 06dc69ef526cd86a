// SPDX-License-Identifier: BSD-3-Clause
// The biter's candidate queue (core/src/biting/candidate_queue.hpp) against a binary heap: the same pops
// in the same order, for random pushes and pops with integer keys, including keys below what was
// already popped (ends pushed again after being popped) and runs of equal keys.
#include "biting/candidate_queue.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <queue>
#include <random>
#include <vector>

namespace bitemesh::detail {
namespace {

void same_order_as_a_heap(bool integer_keys, unsigned seed) {
  std::mt19937_64 g(seed);
  CandidateQueue q(integer_keys);
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> ref;
  std::uint64_t seq = 0;
  double last = 0;  // the key popped last
  std::size_t late = 0, pops = 0;
  for (int step = 0; step < 200000; ++step) {
    const auto r = g() % 100;
    if (r < 55 || ref.empty()) {
      // Mostly at or just above the last key popped (as the biter's new ends are), some below it.
      const double base = last + static_cast<double>(g() % 4);
      double key = r < 3 && last >= 10 ? last - static_cast<double>(1 + g() % 10) : base;
      if (!integer_keys) key += std::uniform_real_distribution<double>(0, 1)(g);
      late += key < last;
      const Candidate c{key, seq++, static_cast<std::uint32_t>(g() % 1000), 0, 0, 0.0};
      q.push(c);
      ref.push(c);
    } else {
      ASSERT_FALSE(q.empty());
      const Candidate a = q.pop(), b = ref.top();
      ref.pop();
      ASSERT_EQ(a.key, b.key) << step;
      ASSERT_EQ(a.seq, b.seq) << step;
      ASSERT_EQ(a.e, b.e);
      last = a.key;
      ++pops;
    }
    ASSERT_EQ(q.empty(), ref.empty());
  }
  while (!ref.empty()) {
    ASSERT_EQ(q.pop().seq, ref.top().seq);
    ref.pop();
  }
  EXPECT_TRUE(q.empty());
  EXPECT_GT(late, 1000u);
  EXPECT_GT(pops, 50000u);
}

TEST(CandidateQueue, BucketsPopInHeapOrder) { same_order_as_a_heap(true, 1); }
TEST(CandidateQueue, BucketsPopInHeapOrderAgain) { same_order_as_a_heap(true, 2); }
TEST(CandidateQueue, RealKeysPopInHeapOrder) { same_order_as_a_heap(false, 3); }

}  // namespace
}  // namespace bitemesh::detail
