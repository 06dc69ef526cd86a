// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Internal to core/: the text writers' output (Medit, Gmsh, VTK, Triangle). Numbers are formatted
// with std::to_chars into one 1 MiB buffer that goes to the stream whole: no locale, no stream
// call per number. Doubles are written shortest round trip (std::to_chars without a precision), so
// that a mesh written and read back is the same bits, in fewer bytes than %.17g. Not installed.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <ostream>
#include <string_view>
#include <type_traits>
#include <vector>

namespace bitemesh::detail {

// A double to be written shortest round trip; `single`: as the float nearest to it, shortest
// (MeshVersionFormatted 1), unless that float overflows.
struct Real {
  double value;
  bool single = false;
};

class TextWriter {
 public:
  static constexpr std::size_t kBuffer = std::size_t{1} << 20;
  static constexpr std::size_t kLongest = 64;  // more than any number's characters

  explicit TextWriter(std::ostream& out) : out_(out), buf_(kBuffer) {}
  TextWriter(const TextWriter&) = delete;
  TextWriter& operator=(const TextWriter&) = delete;
  ~TextWriter() { flush(); }

  // Writes what is buffered to the stream (the writers call it at their end: the stream's state
  // then says whether the file was written).
  void flush() {
    if (used_ > 0) out_.write(buf_.data(), static_cast<std::streamsize>(used_));
    used_ = 0;
  }

  TextWriter& operator<<(std::string_view s) {
    if (s.size() > kBuffer - used_) {
      flush();
      if (s.size() > kBuffer) {
        out_.write(s.data(), static_cast<std::streamsize>(s.size()));
        return *this;
      }
    }
    std::copy(s.begin(), s.end(), buf_.begin() + static_cast<std::ptrdiff_t>(used_));
    used_ += s.size();
    return *this;
  }
  TextWriter& operator<<(const char* s) { return *this << std::string_view(s); }
  // N raw bytes (a binary word, N < kLongest): a fixed-size copy that inlines, where the
  // string_view path's variable-length copy kept the Gmsh binary writer near 500-700 MB/s at 10^7.
  template <std::size_t N>
  void bytes(const void* p) {
    static_assert(N < kLongest);
    room();
    std::memcpy(buf_.data() + used_, p, N);
    used_ += N;
  }
  TextWriter& operator<<(char c) {
    room();
    buf_[used_++] = c;
    return *this;
  }
  template <class I, std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, char> && !std::is_same_v<I, bool>, int> = 0>
  TextWriter& operator<<(I v) {
    room();
    used_ = static_cast<std::size_t>(std::to_chars(buf_.data() + used_, buf_.data() + buf_.size(), v).ptr - buf_.data());
    return *this;
  }
  TextWriter& operator<<(Real r) {
    room();
    char* const at = buf_.data() + used_;
    char* const end = buf_.data() + buf_.size();
    const float f = static_cast<float>(r.value);
    const bool single = r.single && (std::isfinite(f) || !std::isfinite(r.value));
    used_ = static_cast<std::size_t>((single ? std::to_chars(at, end, f) : std::to_chars(at, end, r.value)).ptr - buf_.data());
    return *this;
  }

 private:
  void room() {
    if (kBuffer - used_ < kLongest) flush();
  }

  std::ostream& out_;
  std::vector<char> buf_;
  std::size_t used_ = 0;
};

}  // namespace bitemesh::detail
