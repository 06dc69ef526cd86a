// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Internal to core/: a whitespace tokenizer for the text mesh formats (Medit, Gmsh) that keeps the
// line of every token for error messages and never trusts a header count for allocation.
// Not installed.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <istream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "bitemesh/core/error.hpp"

namespace bitemesh::detail {

// Counts above kMaxCount are refused outright; below it, reservations are still capped at
// kMaxReserve, so that a lying header cannot make a reader allocate much before the data shows up.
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

// Whitespace-separated tokens with their line numbers; '#' starts a comment.
class Tokens {
 public:
  Tokens(std::istream& in, std::string name) : name_(std::move(name)) {
    std::string line;
    std::size_t n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
      std::istringstream ls(line);
      std::string t;
      while (ls >> t) {
        tok_.push_back(std::move(t));
        line_.push_back(n);
      }
    }
    last_line_ = n;
  }

  bool done() const { return i_ >= tok_.size(); }
  std::size_t line() const { return i_ < line_.size() ? line_[i_] : last_line_; }
  const std::string& name() const { return name_; }

  [[noreturn]] void fail(const std::string& reason, const std::string& entity = "") const {
    throw InvalidInput(reason, {name_, line(), entity});
  }

  std::string word(const std::string& what) {
    if (done()) fail("unexpected end of file: expected " + what);
    return tok_[i_++];
  }

  double real(const std::string& what) {
    const std::size_t at = line();
    const std::string t = word(what);
    double v = 0.0;
    if (const std::string why = real_problem(t, v); !why.empty()) throw InvalidInput(what + " " + why, {name_, at, ""});
    return v;
  }

  long long integer(const std::string& what) {
    const std::size_t at = line();
    const std::string t = word(what);
    long long v = 0;
    if (const std::string why = integer_problem(t, v); !why.empty()) throw InvalidInput(what + " " + why, {name_, at, ""});
    return v;
  }

  long long count(const std::string& what) {
    const std::size_t at = line();
    const long long v = integer(what);
    if (v < 0 || v > kMaxCount) throw InvalidInput(what + " " + std::to_string(v) + " is out of range", {name_, at, ""});
    return v;
  }

 private:
  std::string name_;
  std::vector<std::string> tok_;
  std::vector<std::size_t> line_;
  std::size_t i_ = 0, last_line_ = 0;
};

inline std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace bitemesh::detail
