// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// The exceptions bitemesh throws on purpose. Bad user input (a file, a metric, an option) is an
/// InvalidInput that says where it came from; an operation used outside the set where the paper
/// defines it is an UndefinedOperation. Broken internal invariants are assertions, not exceptions.

#include <cstddef>
#include <cstdint>
#include <exception>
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

/// A domain that cannot be meshed: what is wrong and where (file, line, entity).
class InvalidDomain : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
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

/// A run stopped because its caller asked it to (BiteOptions::stop): not a failure of the input
/// or of bitemesh. The shell that asked knows why (the Python module: Ctrl-C) and says so.
class Cancelled : public Error {
 public:
  using Error::Error;
};

/// An operation asked for outside the set where it is defined, e.g. the subtraction of Def 4.8
/// when the first ellipse is not larger than the second in both reduced directions.
class UndefinedOperation : public Error {
 public:
  using Error::Error;
};

// --- One classification of failures, for every shell ----------------------------------------
// The command line (exit codes), the C API (status codes) and the MPI driver (which carries a
// failure from one process to the others) all ask these functions, so that they agree.

/// The kinds of failure, most specific first.
enum class ErrorKind : std::uint8_t {
  kNone = 0,
  kInvalidInput,   ///< InvalidInput (bad user input)
  kInvalidDomain,  ///< InvalidDomain
  kInvalidMetric,  ///< InvalidMetric
  kBudget,         ///< BudgetExceeded
  kUndefined,      ///< UndefinedOperation
  kError,          ///< another Error: deliberate, not about the input (a file that cannot be written)
  kInternal,       ///< InternalError: a bug
  kMemory,         ///< std::bad_alloc
  kOther,          ///< any other exception: a bug
};

/// A caught exception as data: its kind and everything that rebuilds it.
struct Failure {
  ErrorKind kind = ErrorKind::kNone;
  std::string what;        ///< what() of the exception
  std::string reason;      ///< InvalidInput::reason(), for the input kinds
  InputLocation where;     ///< InvalidInput::where(), for the input kinds
};

/// The failure `e` holds (kNone for a null pointer).
Failure classify(const std::exception_ptr& e);

/// Throws the exception `f` was made from again: the same type (an unknown exception as Error) with
/// the same message. \pre f.kind != kNone.
[[noreturn]] void rethrow(const Failure& f);

/// The outcome for a caller outside C++, the same numbers for the command line's exit code and the
/// C API's status: 0 ok, 2 bad input (the message names the file, line or entity), 3 the size
/// budget refused the request (or memory ran out), 4 internal error (a bug). (1, bad usage, is the
/// shells' own: an option they cannot parse.)
int exit_code(ErrorKind kind);

/// The message for a user: what() of the exception, prefixed with what to do where it is a bug.
std::string user_message(const Failure& f);

}  // namespace bitemesh
