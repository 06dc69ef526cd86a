// SPDX-License-Identifier: BSD-3-Clause
// The control spacing's flat hash map (core/src/flat_map.hpp) against std::unordered_map: the same
// answers for every key, through growth from empty and with keys that collide in their low bits.
#include "flat_map.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <unordered_map>

namespace bitemesh::detail {
namespace {

TEST(FlatMap, AgreesWithUnorderedMap) {
  std::mt19937_64 rng(11);
  FlatMap<std::uint32_t> flat;
  std::unordered_map<std::uint64_t, std::uint32_t> reference;
  // Grid keys (ix << 32 | iy) as the spacing makes them, many sharing their low bits.
  auto key = [&] { return (rng() % 300) << 32 | (rng() % 300) * 1024; };
  for (std::uint32_t i = 0; i < 40000; ++i) {
    const std::uint64_t k = key();
    const auto [value, inserted] = flat.try_emplace(k, i);
    const auto [it, ref_inserted] = reference.try_emplace(k, i);
    ASSERT_EQ(inserted, ref_inserted) << "key " << k;
    ASSERT_EQ(*value, it->second) << "key " << k;
  }
  EXPECT_EQ(flat.size(), reference.size());
  for (int probe = 0; probe < 40000; ++probe) {
    const std::uint64_t k = key();
    const auto it = reference.find(k);
    const std::uint32_t* v = flat.find(k);
    ASSERT_EQ(v != nullptr, it != reference.end()) << "key " << k;
    if (v) {
      EXPECT_EQ(*v, it->second);
    }
    EXPECT_EQ(flat.contains(k), v != nullptr);
  }
  for (const auto& [k, v] : reference) ASSERT_EQ(*flat.find(k), v);
  const FlatMap<std::uint32_t> empty;
  EXPECT_EQ(empty.find(0), nullptr);
  EXPECT_EQ(empty.size(), 0u);
}

}  // namespace
}  // namespace bitemesh::detail
