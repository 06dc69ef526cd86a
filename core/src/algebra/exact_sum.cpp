// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/core/algebra/exact_sum.hpp"

#include <cmath>
#include <limits>

namespace bitemesh {

void ExactSum::special(double x) noexcept {
  if (std::isnan(x))
    nan_ = 1;
  else if (x > 0)
    plus_inf_ = 1;
  else
    minus_inf_ = 1;
}

void ExactSum::normalise() noexcept {
  for (std::size_t k = 0; k + 1 < kDigits; ++k) {
    const std::int64_t carry = digit_[k] >> 32;  // floor(digit / 2^32)
    digit_[k] -= carry * (std::int64_t{1} << 32);
    digit_[k + 1] += carry;
  }
  pending_ = 0;
}

void ExactSum::add(const ExactSum& other) noexcept {
  ExactSum o = other;
  o.normalise();
  normalise();
  for (std::size_t k = 0; k < kDigits; ++k) digit_[k] += o.digit_[k];  // each below 2^33 in size
  pending_ = 2;  // as if two adds were pending: far below the bound
  plus_inf_ |= o.plus_inf_;
  minus_inf_ |= o.minus_inf_;
  nan_ |= o.nan_;
}

double ExactSum::value() const noexcept {
  if (nan_ || (plus_inf_ && minus_inf_)) return std::numeric_limits<double>::quiet_NaN();
  if (plus_inf_) return std::numeric_limits<double>::infinity();
  if (minus_inf_) return -std::numeric_limits<double>::infinity();
  ExactSum s = *this;
  s.normalise();
  const bool negative = s.digit_[kDigits - 1] < 0;
  if (negative) {
    for (std::int64_t& d : s.digit_) d = -d;
    s.normalise();
  }
  // Now every digit is in [0, 2^32) (the magnitude is below 2^2130 < 2^(32 (kDigits - 1))).
  std::size_t top = kDigits;
  while (top > 0 && s.digit_[top - 1] == 0) --top;
  if (top == 0) return 0.0;
  auto bit = [&](std::int64_t pos) { return (s.digit_[static_cast<std::size_t>(pos >> 5)] >> (pos & 31)) & 1; };
  const auto high = static_cast<std::int64_t>(top - 1);
  std::int64_t p = 32 * high + 63 - std::countl_zero(static_cast<std::uint64_t>(s.digit_[top - 1]));  // the top bit
  double magnitude;
  if (p < 53) {  // below 2^53 units of 2^-1074: exact (a subnormal or the smallest normals)
    const auto units = static_cast<std::uint64_t>(s.digit_[0]) | (static_cast<std::uint64_t>(s.digit_[1]) << 32);
    magnitude = std::ldexp(static_cast<double>(units), -1074);
  } else {
    std::uint64_t mant = 0;
    for (std::int64_t b = p; b > p - 53; --b) mant = (mant << 1) | static_cast<std::uint64_t>(bit(b));
    const std::int64_t round = p - 53;
    bool sticky = false;  // any bit below the rounding bit
    const std::int64_t whole = round >> 5;
    for (std::int64_t k = 0; k < whole && !sticky; ++k) sticky = s.digit_[static_cast<std::size_t>(k)] != 0;
    for (std::int64_t b = 32 * whole; b < round && !sticky; ++b) sticky = bit(b) != 0;
    if (bit(round) && (sticky || (mant & 1))) {
      if (++mant == std::uint64_t{1} << 53) mant >>= 1, ++p;
    }
    magnitude = std::ldexp(static_cast<double>(mant), static_cast<int>(p - 52 - 1074));  // inf past the largest
  }
  return negative ? -magnitude : magnitude;
}

}  // namespace bitemesh
