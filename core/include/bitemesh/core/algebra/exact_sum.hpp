// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// A sum of doubles that rounds once, at the end: the same bits whatever the order of the terms
/// and however they were split between threads or processes. The quality report's means are such
/// sums, so that a mesh measured in pieces (a partitioned MPI run, issue 28) reports what the
/// whole mesh does in one process, to the bit.
///
/// Every finite double is an integer multiple of 2^-1074 below 2^1024, so the exact sum of up to
/// 2^31 of them is an integer of at most 2130 bits: it is kept in 67 signed 64-bit digits of 32
/// bits each (a carry-save form), an add touching three of them. value() is that integer rounded
/// to the nearest double, ties to even (IEEE's rounding of the exact sum).
#include <array>
#include <bit>
#include <cstdint>

namespace bitemesh {

class ExactSum {
 public:
  void add(double x) noexcept {
    const auto bits = std::bit_cast<std::uint64_t>(x);
    const auto biased = static_cast<unsigned>(bits >> 52) & 0x7ffU;
    if (biased == 0x7ffU) return special(x);
    std::uint64_t m = bits & ((std::uint64_t{1} << 52) - 1);
    if (biased != 0) m |= std::uint64_t{1} << 52;
    // x = +-m 2^(shift - 1074): bits shift .. shift + 52 of the integer, in digits i .. i + 2.
    const unsigned shift = biased == 0 ? 0 : biased - 1, i = shift >> 5, r = shift & 31U;
    const std::uint64_t up = m >> (32 - r);  // the bits of m << r above the lowest digit
    const auto lo = static_cast<std::int64_t>((m << r) & kMask), mid = static_cast<std::int64_t>(up & kMask),
               hi = static_cast<std::int64_t>(up >> 32);
    if (bits >> 63) {
      digit_[i] -= lo, digit_[i + 1] -= mid, digit_[i + 2] -= hi;
    } else {
      digit_[i] += lo, digit_[i + 1] += mid, digit_[i + 2] += hi;
    }
    if (++pending_ == kNormaliseEvery) normalise();
  }
  /// Adds another sum's terms (exactly).
  void add(const ExactSum& other) noexcept;
  /// The exact sum rounded to the nearest double (ties to even); +-inf past the largest double or
  /// if an infinite term was added, NaN if a NaN or both infinities were.
  double value() const noexcept;

 private:
  static constexpr std::size_t kDigits = 67;
  static constexpr std::uint64_t kMask = 0xffffffffULL;
  // Each add moves a digit by less than 2^32: 2^30 of them keep |digit| < 2^63 from a normal form.
  static constexpr std::uint32_t kNormaliseEvery = std::uint32_t{1} << 30;
  void special(double x) noexcept;
  void normalise() noexcept;  // every digit but the last in [0, 2^32); the last carries the sign

  std::array<std::int64_t, kDigits> digit_{};
  std::uint32_t pending_ = 0;
  std::uint8_t plus_inf_ = 0, minus_inf_ = 0, nan_ = 0;
};

}  // namespace bitemesh
