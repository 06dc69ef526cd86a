// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Internal to core/: a whitespace tokenizer for the text mesh formats (Medit, Gmsh) that keeps the
// line of every token for error messages and never trusts a header count for allocation.
// Not installed.

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "bitemesh/core/error.hpp"

namespace bitemesh::detail {

// Counts above kMaxCount are refused outright; below it, reservations follow a count only as far
// as the file's size could hold that many items (Tokens::reservation), or kMaxReserve where the
// size is not known, so that a lying header cannot make a reader allocate much before the data
// shows up.
inline constexpr long long kMaxCount = 1LL << 31;
inline constexpr std::size_t kMaxReserve = 1 << 16;

// A token from a file as it goes into a message: printable ASCII kept, other bytes as \xHH, cut
// after 32 characters, so that binary garbage still gives a readable one-line message.
inline std::string quoted(std::string_view t) {
  static const char* const hex = "0123456789abcdef";
  std::string out = "'";
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i == 32) return out + "...'";
    const auto c = static_cast<unsigned char>(t[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out + "'";
}

// A number for a message, as a reader would write it (%.9g).
inline std::string format_real(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

// Parses `t` as a finite double into v; on failure, says why (with the token quoted).
inline std::string real_problem(std::string_view t, double& v) {
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec == std::errc::result_out_of_range) return quoted(t) + " is out of the range of a double";
  if (ec != std::errc() || p != t.data() + t.size()) return quoted(t) + " is not a number";
  if (!std::isfinite(v)) return quoted(t) + " is not finite";
  return {};
}

// Parses `t` as an integer into v; on failure, says why.
inline std::string integer_problem(std::string_view t, long long& v) {
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec == std::errc::result_out_of_range) return quoted(t) + " is out of range";
  if (ec != std::errc() || p != t.data() + t.size()) return quoted(t) + " is not an integer";
  return {};
}

// What a reader expects next, for its messages, formatted only when one is needed (the hot loops
// pass one per number): "<label> <index> <detail>", e.g. {"vertex", 12, "y"} -> "vertex 12 y".
struct What {
  const char* label;
  long long index = -1;  // < 0: none
  const char* detail = "";
};
inline std::string describe(const std::string& what) { return what; }
inline std::string describe(const What& w) {
  std::string s = w.label;
  if (w.index >= 0) (s += ' ') += std::to_string(w.index);
  if (*w.detail) (s += ' ') += w.detail;
  return s;
}

// Whitespace-separated tokens, read from the stream through one bounded buffer (kBuffer bytes;
// no copy of the whole file, no string per token), each with its line for messages. '#' starts a
// comment to the end of the line, and a token that starts with '"' runs to the next '"' on its
// line, spaces included (BAMG's Identifier and Geometry strings). Numbers are parsed in place
// with std::from_chars. A token may not be longer than the buffer.
class Tokens {
 public:
  static constexpr std::size_t kBuffer = std::size_t{1} << 20;

  Tokens(std::istream& in, std::string name) : in_(in), name_(std::move(name)), buf_(kBuffer) {
    // The stream's size where it can seek (a file): reservations may then follow a header's count
    // as far as the file could hold that many items, and no further.
    const std::istream::pos_type here = in_.tellg();
    if (here != std::istream::pos_type(-1) && in_.seekg(0, std::ios::end)) {
      const std::istream::pos_type end = in_.tellg();
      if (end != std::istream::pos_type(-1) && end >= here) size_ = static_cast<std::size_t>(end - here);
    }
    in_.clear();
    in_.seekg(here);
  }

  // How many of `count` items to reserve room for, each at least `min_bytes` of text: what the
  // stream can hold, or kMaxReserve when its size is not known.
  std::size_t reservation(long long count, std::size_t min_bytes) const {
    const std::size_t fits = size_ > 0 ? size_ / min_bytes : kMaxReserve;
    return std::min(static_cast<std::size_t>(std::max(0LL, count)), fits);
  }

  bool done() {
    skip();
    return pos_ == end_;
  }
  // The line of the next token (the last line at the end of the file).
  std::size_t line() {
    skip();
    return pos_ == end_ && last_newline_ ? line_ - 1 : line_;
  }
  const std::string& name() const { return name_; }
  // The line of the token word() returned last.
  std::size_t last_line() const { return last_line_; }

  [[noreturn]] void fail(const std::string& reason, const std::string& entity = "") {
    throw InvalidInput(reason, {name_, line(), entity});
  }

  // The next token; valid until the next call. `what` (a std::string or a What) names it in the
  // message at the end of the file.
  template <class W>
  std::string_view word(const W& what) {
    skip();
    if (pos_ == end_) fail("unexpected end of file: expected " + describe(what));
    last_line_ = line_;
    std::size_t i = pos_;
    if (buf_[i] == '"') {  // a quoted string: to the next '"' on the line
      for (++i;; ++i) {
        if (i == end_) {
          const std::size_t offset = i - pos_;
          if (!refill()) break;
          i = pos_ + offset;
        }
        if (buf_[i] == '\n') break;
        if (buf_[i] == '"') {
          ++i;
          break;
        }
      }
    } else {
      for (;;) {
        while (i < end_ && kind(buf_[i]) == kToken) ++i;
        if (i < end_) break;
        const std::size_t offset = i - pos_;
        if (!refill()) break;
        i = pos_ + offset;
      }
    }
    const std::string_view t(buf_.data() + pos_, i - pos_);
    pos_ = i;
    return t;
  }

  template <class W>
  double real(const W& what) {
    // The common case in place: std::from_chars straight on the buffer (it stops where the number
    // does), accepted if a delimiter follows. Anything else (a number cut by the buffer's end, a
    // token with more after the number, a quoted string, nan, an error) takes the token path below,
    // which gives the same value or the message.
    if (ahead()) {
      const char* b = buf_.data() + pos_;
      const char* e = buf_.data() + end_;
      double v = 0.0;
      const auto [p, ec] = std::from_chars(b, e, v);
      if (ec == std::errc() && p != e && kind(*p) != kToken && std::isfinite(v)) {
        last_line_ = line_;
        pos_ = static_cast<std::size_t>(p - buf_.data());
        return v;
      }
    }
    const std::string_view t = word(what);
    double v = 0.0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc() && p == t.data() + t.size() && std::isfinite(v)) return v;
    const std::string why = real_problem(t, v);
    throw InvalidInput(describe(what) + " " + why, {name_, last_line_, ""});
  }

  template <class W>
  long long integer(const W& what) {
    if (ahead()) {  // in place, as real() does: up to 18 digits and a delimiter after them
      std::size_t i = pos_;
      long long v = 0;
      for (unsigned d; i < pos_ + 18 && (d = static_cast<unsigned>(buf_[i] - '0')) < 10; ++i) v = 10 * v + static_cast<long long>(d);
      if (i != pos_ && i < end_ && kind(buf_[i]) != kToken) {
        last_line_ = line_;
        pos_ = i;
        return v;
      }
    }
    const std::string_view t = word(what);
    // The common case by hand: up to 18 digits, no sign (cannot overflow).
    if (!t.empty() && t.size() <= 18) {
      long long v = 0;
      bool digits = true;
      for (const char c : t) {
        const auto d = static_cast<unsigned>(c - '0');
        digits = digits && d < 10;
        v = 10 * v + static_cast<long long>(d);
      }
      if (digits) return v;
    }
    long long v = 0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc() && p == t.data() + t.size()) return v;
    const std::string why = integer_problem(t, v);
    throw InvalidInput(describe(what) + " " + why, {name_, last_line_, ""});
  }

  template <class W>
  long long count(const W& what) {
    const long long v = integer(what);
    if (v < 0 || v > kMaxCount) throw InvalidInput(describe(what) + " " + std::to_string(v) + " is out of range", {name_, last_line_, ""});
    return v;
  }

 private:
  // Past whitespace and comments to a token with kAhead bytes of the buffer from it, which holds
  // every number as written; false at the end of the file, or where fewer bytes are left than that
  // (the last few numbers then take the token path).
  static constexpr std::size_t kAhead = 128;
  bool ahead() {
    skip();
    if (end_ - pos_ < kAhead && !eof_) refill();
    return end_ - pos_ >= kAhead;
  }

  // Keeps [pos_, end_) and reads more after it; false at the end of the stream.
  bool refill() {
    if (eof_) return false;
    if (pos_ > 0) {
      std::copy(buf_.begin() + static_cast<std::ptrdiff_t>(pos_), buf_.begin() + static_cast<std::ptrdiff_t>(end_), buf_.begin());
      end_ -= pos_;
      pos_ = 0;
    }
    if (end_ == buf_.size())
      throw InvalidInput("a token longer than " + std::to_string(kBuffer) + " bytes: not a text mesh file", {name_, line_, ""});
    in_.read(buf_.data() + end_, static_cast<std::streamsize>(buf_.size() - end_));
    const auto got = static_cast<std::size_t>(in_.gcount());
    end_ += got;
    if (got == 0) eof_ = true;
    return got > 0;
  }

  enum : std::uint8_t { kToken, kSpace, kNewline, kComment };
  static std::uint8_t kind(char c) {
    static const auto table = [] {
      std::array<std::uint8_t, 256> t{};
      for (const unsigned char s : {' ', '\t', '\r', '\f', '\v'}) t[s] = kSpace;
      t[static_cast<unsigned char>('\n')] = kNewline;
      t[static_cast<unsigned char>('#')] = kComment;
      return t;
    }();
    return table[static_cast<unsigned char>(c)];
  }

  // Past whitespace and comments, counting lines.
  void skip() {
    for (;;) {
      if (pos_ == end_ && !refill()) return;
      for (; pos_ < end_; ++pos_) {
        const std::uint8_t k = kind(buf_[pos_]);
        if (k == kToken) {
          last_newline_ = false;
          return;
        }
        if (k == kNewline) {
          ++line_;
          last_newline_ = true;
          continue;
        }
        last_newline_ = false;  // the last line has something on it (as std::getline counts lines)
        if (k == kComment) {
          while ((pos_ < end_ || refill()) && buf_[pos_] != '\n') ++pos_;
          if (pos_ == end_) return;
          --pos_;  // the newline is counted by the loop
        }
      }
    }
  }

  std::istream& in_;
  std::string name_;
  std::vector<char> buf_;
  std::size_t pos_ = 0, end_ = 0, line_ = 1, last_line_ = 0, size_ = 0;
  bool eof_ = false, last_newline_ = false;
};

inline std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Reads a 1-based vertex index and checks it against nv (known once the vertices were read).
template <class W>
std::uint32_t vertex_index(Tokens& t, long long nv, const W& what) {
  const long long v = t.integer(what);
  if (v < 1 || v > nv)
    throw InvalidInput(describe(what) + " " + std::to_string(v) + " is not a vertex (the mesh has " + std::to_string(nv) +
                           " vertices, numbered from 1)",
                       {t.name(), t.last_line(), ""});
  return static_cast<std::uint32_t>(v - 1);
}

}  // namespace bitemesh::detail
