#pragma once
// Internal to core/: a whitespace tokenizer for the text mesh formats (Medit, Gmsh) that keeps the
// line of every token for error messages and never trusts a header count for allocation.
// Not installed.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <istream>
#include <sstream>
#include <string>
#include <vector>

#include "bitemesh/core/error.hpp"

namespace bitemesh::detail {

inline constexpr long long kMaxCount = 1LL << 31;
inline constexpr std::size_t kMaxReserve = 1 << 16;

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
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size())
      throw InvalidInput(what + " '" + t + "' is not a number", {name_, at, ""});
    if (!std::isfinite(v)) throw InvalidInput(what + " '" + t + "' is not finite", {name_, at, ""});
    return v;
  }

  long long integer(const std::string& what) {
    const std::size_t at = line();
    const std::string t = word(what);
    long long v = 0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size())
      throw InvalidInput(what + " '" + t + "' is not an integer", {name_, at, ""});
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
