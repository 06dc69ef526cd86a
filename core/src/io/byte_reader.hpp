// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A binary file through one 1 MiB buffer, read with bounds checks against the file's size and in
// the file's byte order: what the binary readers share (meshb.cpp's Medit, gmsh_binary.cpp's
// Gmsh 4.1). A reader holds the arrays it returns and this buffer, never the whole file.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <istream>
#include <string>
#include <type_traits>
#include <vector>

#include "bitemesh/core/error.hpp"

namespace bitemesh::detail {

// A T (a 4- or 8-byte integer or real) from p, byte-swapped if Swap.
template <class T, bool Swap>
inline T load(const unsigned char* p) {
  static_assert(sizeof(T) == 4 || sizeof(T) == 8);
  using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  U u;
  std::memcpy(&u, p, sizeof u);
  if constexpr (Swap) {
    if constexpr (sizeof(T) == 4) u = __builtin_bswap32(u);
    else u = __builtin_bswap64(u);
  }
  T v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

class ByteReader {
 public:
  static constexpr std::size_t kBuffer = std::size_t{1} << 20;

  // Reads `in` (a file opened in binary mode, or any stream that can seek), named `name` in messages.
  ByteReader(std::istream& in, const std::string& name) : name_(name), in_(in), buf_(kBuffer) {
    if (!in_.seekg(0, std::ios::end)) throw InvalidInput("cannot read the file", {name, 0, ""});
    const std::streamoff size = in_.tellg();
    if (size < 0) throw InvalidInput("cannot read the file", {name, 0, ""});
    size_ = static_cast<std::size_t>(size);
    in_.seekg(0);
  }

  const std::string& name() const { return name_; }
  std::size_t size() const { return size_; }
  std::size_t position() const { return base_ + at_; }
  std::size_t left() const { return size_ - position(); }
  // Multi-byte words are swapped from here on (the file's byte order is not the machine's).
  void set_swap(bool swap) { swap_ = swap; }
  [[noreturn]] void fail(const std::string& why) const {
    throw InvalidInput(why + " (at byte " + std::to_string(position()) + ")", {name_, 0, ""});
  }

  // n more bytes in the buffer from at_, or a message.
  void need(std::size_t n, const char* what) {
    if (n > left())
      fail(std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes, the file has " + std::to_string(left()) + " left");
    if (at_ + n <= end_) return;
    std::copy(buf_.begin() + static_cast<std::ptrdiff_t>(at_), buf_.begin() + static_cast<std::ptrdiff_t>(end_), buf_.begin());
    base_ += at_;
    end_ -= at_;
    at_ = 0;
    const std::size_t want = std::min(buf_.size() - end_, size_ - base_ - end_);
    if (!in_.read(reinterpret_cast<char*>(buf_.data() + end_), static_cast<std::streamsize>(want)))
      throw InvalidInput("cannot read the file", {name_, 0, ""});
    end_ += want;
  }
  // One 32- or 64-bit word in the file's byte order.
  template <class U>
  U word(const char* what) {
    need(sizeof(U), what);
    const unsigned char* p = buf_.data() + at_;
    at_ += sizeof(U);
    return swap_ ? load<U, true>(p) : load<U, false>(p);
  }
  std::uint32_t u32(const char* what) { return word<std::uint32_t>(what); }
  std::uint64_t u64(const char* what) { return word<std::uint64_t>(what); }
  double f64(const char* what) {
    const std::uint64_t u = u64(what);
    double x;
    std::memcpy(&x, &u, 8);
    return x;
  }
  bool swapped() const { return swap_; }

  // Reads n items of `item_bytes` each in runs that the buffer holds whole: calls
  // f(p, first, k) for items [first, first + k), whose bytes are [p, p + k * item_bytes) (valid
  // during the call). Item i starts at byte position() + i * item_bytes of the position before the
  // call. The hot loops of the binary readers decode a run without a bounds check per word.
  template <class F>
  void items(std::size_t n, std::size_t item_bytes, const char* what, F&& f) {
    if (item_bytes == 0 || item_bytes > buf_.size()) fail(std::string(what) + ": an item of " + std::to_string(item_bytes) + " bytes");
    const std::size_t per_run = buf_.size() / item_bytes;
    for (std::size_t first = 0; first < n;) {
      const std::size_t k = std::min(n - first, per_run);
      need(k * item_bytes, what);
      f(buf_.data() + at_, first, k);
      at_ += k * item_bytes;
      first += k;
    }
  }
  // The message of fail(), at byte `at` of the file rather than the current position.
  [[noreturn]] void fail_at(std::size_t at, const std::string& why) const {
    throw InvalidInput(why + " (at byte " + std::to_string(at) + ")", {name_, 0, ""});
  }

  // One byte, without consuming it; -1 at the end of the file.
  int peek() {
    if (left() == 0) return -1;
    need(1, "a byte");
    return buf_[at_];
  }
  void skip_byte() {
    need(1, "a byte");
    ++at_;
  }
  // A text line (the ASCII headers between binary blocks), without its '\n' (or "\r\n"), at most
  // `longest` characters. \throws InvalidInput for a longer line or the end of the file.
  std::string line(const char* what, std::size_t longest = 256) {
    std::string s;
    for (;;) {
      if (left() == 0) fail(std::string("unexpected end of file: expected ") + what);
      need(1, what);
      const char c = static_cast<char>(buf_[at_++]);
      if (c == '\n') break;
      if (s.size() == longest) fail(std::string(what) + ": a line longer than " + std::to_string(longest) + " characters");
      s += c;
    }
    if (!s.empty() && s.back() == '\r') s.pop_back();
    return s;
  }

  // Moves to absolute byte `to`, at or after the current position.
  void seek(std::uint64_t to) {
    if (to <= base_ + end_) {  // still in the buffer
      at_ = static_cast<std::size_t>(to - base_);
      return;
    }
    base_ = static_cast<std::size_t>(to);
    at_ = end_ = 0;
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(to));
  }

 private:
  std::string name_;
  std::istream& in_;
  std::vector<unsigned char> buf_;
  std::size_t size_ = 0, base_ = 0, at_ = 0, end_ = 0;  // the buffer holds bytes [base_, base_ + end_)
  bool swap_ = false;
};

}  // namespace bitemesh::detail
