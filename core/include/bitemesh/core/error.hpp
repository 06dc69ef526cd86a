#pragma once
/// \file
/// The exceptions bitemesh throws on purpose. Bad user input (a file, a metric, an option) is an
/// InvalidInput that says where it came from; an operation used outside the set where the paper
/// defines it is an UndefinedOperation. Broken internal invariants are assertions, not exceptions.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace bitemesh {

/// Base of every exception that bitemesh throws deliberately.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a piece of bad input came from. Every field is optional.
struct InputLocation {
  std::string file;      ///< path of the file the input was read from; empty if none
  std::size_t line = 0;  ///< 1-based line in `file`; 0 if unknown
  std::string entity;    ///< what was wrong, e.g. "vertex 17" or "metric at point 3"; may be empty
};

/// Input given by a user that bitemesh cannot accept. what() reads "file:line: entity: reason".
class InvalidInput : public Error {
 public:
  /// \param reason  what is wrong, without the location (e.g. "not positive definite")
  /// \param where   where the input came from
  explicit InvalidInput(std::string reason, InputLocation where = {});

  /// The location given at construction.
  const InputLocation& where() const noexcept { return where_; }
  /// The reason without the location prefix.
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::string reason_;
  InputLocation where_;
};

/// A matrix that is not a usable metric: not finite, not symmetric, not positive definite, or
/// so anisotropic that double precision cannot represent its ellipse.
class InvalidMetric : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

/// A request that is valid but larger than the size budget allows (too many vertices, cells or
/// points). Refused before the memory is allocated.
class BudgetExceeded : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

/// A broken invariant or a bounded loop that ran out of steps: a bug in bitemesh, not bad input
/// (the command line exits 4, the C API returns BITEMESH_INTERNAL). The message says which step
/// failed; a report should come with the input that caused it.
class InternalError : public Error {
 public:
  using Error::Error;
};

/// An operation asked for outside the set where it is defined, e.g. the subtraction of Def 4.8
/// when the first ellipse is not larger than the second in both reduced directions.
class UndefinedOperation : public Error {
 public:
  using Error::Error;
};

}  // namespace bitemesh
