// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Shared by the fuzz targets (issue 9). A target feeds the bytes to one reader (or to the whole
// pipeline) and checks what comes back. Two outcomes are fine: a result whose invariants hold, or
// a refusal that bad input may get (InvalidInput and its kinds: InvalidDomain, InvalidMetric,
// BudgetExceeded), said in words. Anything else is a finding and aborts, so that libFuzzer (and
// the corpus replay under the sanitizers) reports it: an InternalError or UndefinedOperation (a
// bug, or an operation the input should have been refused before; issue 23), another exception
// type (a std::out_of_range from a container, a std::length_error from a giant allocation), a
// broken invariant, or a crash or leak that the sanitizers catch.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include "bitemesh/core/error.hpp"

namespace bitemesh::fuzz {

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

inline void check(bool ok, const std::string& what) {
  if (!ok) finding(what);
}

/// Runs `body`, accepting the deliberate errors of bitemesh and reporting anything else.
template <class Body>
int guarded(Body&& body) {
  try {
    body();
  } catch (const InvalidInput& e) {
    // A refusal of the input: the message must say something.
    check(std::string_view(e.what()).size() > 0, "an error without a message");
  } catch (const Error& e) {
    finding(std::string("a bitemesh error that no input should cause (") + user_message(classify(std::current_exception())) + ")");
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception (not a bitemesh::Error): ") + e.what());
  }
  return 0;
}

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace bitemesh::fuzz
